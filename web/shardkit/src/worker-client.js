// ShardkitWorker: the same fracture in a worker (a Web Worker, or a Node worker thread),
// so that breaking a large mesh never blocks this thread. Meshes go over as copies,
// fragments come back as transferred buffers.
import { spawnWorker } from '#spawn-worker';
import { toShardkitError } from './errors.js';
import { plainOptions, rawOptions } from './options.js';
import { geometryToArrays, insideIndexOf, packedToGeometries } from './geometry.js';

/** A geometry prepared (checked once) in the worker; `fracture` as often as needed. */
export class WorkerSolid {
  #worker;
  #handle;
  #geometry;

  constructor(worker, handle, geometry, counts) {
    this.#worker = worker;
    this.#handle = handle;
    this.#geometry = geometry;
    this.vertexCount = counts.vertexCount;
    this.triangleCount = counts.triangleCount;
    /** What welding changed in the worker (as `Solid`'s `welding`). */
    this.welding = Object.freeze(counts.welding);
  }

  /** Fragment geometries, as `fracture` gives them; `lastMs` is the worker's fracture time. */
  async fracture(options) {
    const inside = insideIndexOf(options, this.#geometry);
    const r = await this.#worker.request({ op: 'fracture', handle: this.#handle, options: rawOptions(options) });
    this.lastMs = r.ms;
    return packedToGeometries(r.packed, inside);
  }

  /** The packed fragments (typed arrays), as `fractureArrays` gives them. */
  async fractureArrays(options) {
    const r = await this.#worker.request({ op: 'fracture', handle: this.#handle, options: rawOptions(options) });
    this.lastMs = r.ms;
    return r.packed;
  }

  async dispose() {
    await this.#worker.request({ op: 'release', handle: this.#handle });
  }
}

/** A worker that fractures. Requests are answered in order; `terminate()` ends it. */
export class ShardkitWorker {
  #port;
  #pending = new Map();
  #next = 1;
  #failed = null;

  constructor() {
    this.#port = spawnWorker();
    this.#port.onMessage((msg) => {
      const p = this.#pending.get(msg.id);
      if (!p) return;
      this.#pending.delete(msg.id);
      this.#port.setBusy(this.#pending.size > 0);
      if (msg.ok) p.resolve(msg);
      else p.reject(toShardkitError(Object.assign(new Error(msg.error.message), { name: msg.error.name })));
    });
    this.#port.onError((e) => {
      this.#failed ??= e;
      for (const p of this.#pending.values()) p.reject(e);
      this.#pending.clear();
      this.#port.setBusy(false);
    });
  }

  /** Sends one request; resolves with the worker's reply. */
  request(message, transfer = []) {
    if (this.#failed) return Promise.reject(this.#failed);
    const id = this.#next++;
    return new Promise((resolve, reject) => {
      this.#pending.set(id, { resolve, reject });
      this.#port.setBusy(true);
      this.#port.post({ ...message, id }, transfer);
    });
  }

  /** Sends a geometry (as a copy) and welds and checks it there once (`options.weld`). */
  async prepare(geometry, options) {
    const mesh = geometryToArrays(geometry, { copy: true });
    const solidOptions = plainOptions(options, "the solid's options");
    const r = await this.request({ op: 'prepare', mesh, options: solidOptions }, buffersOf(mesh));
    return new WorkerSolid(this, r.handle, geometry, r);
  }

  /** Welds, checks and breaks a geometry in the worker: fragment geometries, as `fracture`. */
  async fracture(geometry, options) {
    const inside = insideIndexOf(options, geometry);
    const mesh = geometryToArrays(geometry, { copy: true });
    const r = await this.request({ op: 'fracture', mesh, options: rawOptions(options) }, buffersOf(mesh));
    return packedToGeometries(r.packed, inside);
  }

  /** `warmUp()` in the worker; resolves with its time in ms. */
  async warmUp() {
    return (await this.request({ op: 'warmUp' })).ms;
  }

  terminate() {
    this.#failed ??= new Error('shardkit worker: terminated');
    for (const p of this.#pending.values()) p.reject(this.#failed);
    this.#pending.clear();
    this.#port.terminate();
  }
}

function buffersOf(mesh) {
  const out = [];
  for (const v of Object.values(mesh)) if (v && !out.includes(v.buffer)) out.push(v.buffer);
  return out;
}

let shared = null;

/** `fracture` in a worker shared by every call (started on first use). */
export function fractureInWorker(geometry, options) {
  shared ??= new ShardkitWorker();
  return shared.fracture(geometry, options);
}
