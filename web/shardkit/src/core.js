// The fracture layer without three.js: flat typed arrays in, packed typed arrays out.
// Every check that could make the wasm trap is made first (here or in Rust), so that bad
// input throws a ShardkitError and the module keeps working.
import '#load-wasm';
import * as wasm from '../wasm/shardkit_wasm.js';
import { INSIDE_MATERIAL, ShardkitError, toShardkitError } from './errors.js';
import { floats, integers, meshArrays, unpack } from './arrays.js';
import { plainOptions, rawOptions, splitOptions } from './options.js';

export { INSIDE_MATERIAL, ERROR_NAMES, ShardkitError } from './errors.js';
export { rawOptions } from './options.js';

if (wasm.insideMaterial() !== INSIDE_MATERIAL) {
  throw new Error('shardkit: the wasm does not match this package (inside material)');
}

/** The most fragments one call may ask for. */
export const MAX_FRAGMENTS = wasm.maxFragments();

/** The names `builtin` knows. */
export const BUILTIN_NAMES = Object.freeze(wasm.builtinNames());

function call(f) {
  try {
    return f();
  } catch (e) {
    throw toShardkitError(e);
  }
}

/** The buffers of a packed result, for a worker's transfer list. */
export function transferables(packed) {
  const out = [];
  for (const v of Object.values(packed)) {
    if (ArrayBuffer.isView(v) && !out.includes(v.buffer)) out.push(v.buffer);
  }
  return out;
}

/** A plain copy of what welding changed (a wasm WeldReport, freed). */
function weldReport(r) {
  try {
    return Object.freeze({
      pointsWelded: r.pointsWelded,
      collapsedRemoved: r.collapsedRemoved,
      duplicatesRemoved: r.duplicatesRemoved,
      sliversSplit: r.sliversSplit,
    });
  } finally {
    r.free();
  }
}

/**
 * A mesh welded and checked once to be a solid (closed, consistently oriented, no
 * degenerate triangle), then broken as often as needed. `options.weld`: `true` (the
 * default) joins positions equal to within rounding at the mesh's scale (so UV seams that
 * differ by rounding, -0 and +0, and the collapsed triangles they leave are fine), `false`
 * takes the mesh as it is, a number of 0 or more joins positions within that distance.
 * `welding` says what it changed. Call `dispose()` to free its wasm memory.
 */
export class Solid {
  #inner;
  #welding;

  constructor(mesh, options) {
    if (mesh instanceof wasm.Solid) {
      this.#inner = mesh;
      return;
    }
    const a = meshArrays(mesh);
    const o = plainOptions(options, "the solid's options");
    this.#inner = call(() => new wasm.Solid(a.positions, a.normals, a.uvs, a.indices, a.materials, o));
  }

  #solid() {
    if (!this.#inner) throw new Error('shardkit: this Solid was disposed');
    return this.#inner;
  }

  get vertexCount() {
    return this.#solid().vertexCount;
  }

  get triangleCount() {
    return this.#solid().triangleCount;
  }

  /** What welding changed: { pointsWelded, collapsedRemoved, duplicatesRemoved, sliversSplit }. */
  get welding() {
    this.#welding ??= weldReport(this.#solid().welding);
    return this.#welding;
  }

  /** Breaks the solid: fragments packed in shared buffers (see PackedMeshes). */
  fracture(options) {
    const raw = rawOptions(options);
    return unpack(call(() => this.#solid().fracture(raw)));
  }

  /**
   * The part below the plane through `point` with `normal` (the side the normal points
   * away from), closed by a cap in INSIDE_MATERIAL: a new Solid (the core's plane cut).
   */
  cutBelow(point, normal) {
    const p = floats(point, 'point', true);
    const n = floats(normal, 'normal', true);
    return new Solid(call(() => this.#solid().cutBelow(Float64Array.from(p), Float64Array.from(n))));
  }

  /** The solid's mesh, packed as one mesh (as `fracture` packs fragments). */
  packed() {
    return unpack(call(() => this.#solid().mesh()));
  }

  dispose() {
    this.#inner?.free();
    this.#inner = undefined;
  }
}

/** Welds, checks and breaks a mesh in one call (`options.weld` as `new Solid`'s). */
export function fractureArrays(mesh, options) {
  const [solidOptions, fractureOptions] = splitOptions(options);
  const solid = new Solid(mesh, solidOptions);
  try {
    return solid.fracture(fractureOptions);
  } finally {
    solid.dispose();
  }
}

/**
 * Throws an InvariantError (the core's `check_closed` message) unless the mesh is closed
 * and consistently oriented, judged on distinct positions (so UV seams are not holes), as
 * it is: without the welding a Solid does.
 */
export function checkClosedArrays(mesh) {
  const positions = floats(mesh?.positions, 'positions', true);
  const indices = integers(mesh?.indices, 'indices', true);
  call(() => wasm.checkClosed(positions, indices));
}

/** Counts every kind of problem of a mesh at once (the core's `inspect`). */
export function inspectArrays(mesh) {
  const positions = floats(mesh?.positions, 'positions', true);
  const indices = integers(mesh?.indices, 'indices', true);
  const r = call(() => wasm.inspect(positions, indices));
  try {
    return {
      vertices: r.vertices,
      points: r.points,
      triangles: r.triangles,
      boundaryEdges: r.boundaryEdges,
      nonManifoldEdges: r.nonManifoldEdges,
      inconsistentEdges: r.inconsistentEdges,
      degenerateTriangles: r.degenerateTriangles,
      components: r.components,
      selfIntersections: r.selfIntersections,
      volume: r.volume,
      closed: r.closed,
      oriented: r.oriented,
    };
  } finally {
    r.free();
  }
}

/** A built-in mesh (one of BUILTIN_NAMES), packed as one mesh with normals and UVs. */
export function builtinPacked(name) {
  if (typeof name !== 'string') throw new ShardkitError('OptionsError', 'the built-in name must be a string');
  return unpack(call(() => wasm.builtin(name)));
}

/** Mesh `i` of a packed result as MeshArrays (views into the shared buffers, no copy). */
export function meshOf(packed, i) {
  const v0 = packed.vertexOffsets[i];
  const v1 = packed.vertexOffsets[i + 1];
  return {
    positions: packed.positions.subarray(3 * v0, 3 * v1),
    normals: packed.normals ? packed.normals.subarray(3 * v0, 3 * v1) : undefined,
    uvs: packed.uvs ? packed.uvs.subarray(2 * v0, 2 * v1) : undefined,
    indices: packed.indices.subarray(packed.indexOffsets[i], packed.indexOffsets[i + 1]),
  };
}

/**
 * Breaks the built-in bunny (planar and Voronoi, 16 pieces each) and throws the result
 * away, so that the engine has compiled the hot wasm code with its optimising tier
 * before the first real fracture, which otherwise runs several times slower. Call it
 * once at load (in the worker, it costs this thread nothing). Returns its time in ms.
 */
export function warmUp() {
  const start = performance.now();
  const b = builtinPacked('bunny');
  const solid = new Solid({ positions: b.positions, indices: b.indices });
  try {
    for (const fractureMethod of ['planar', 'voronoi']) solid.fracture({ fractureMethod, fragmentCount: 16, seed: 1 });
  } finally {
    solid.dispose();
  }
  return performance.now() - start;
}
