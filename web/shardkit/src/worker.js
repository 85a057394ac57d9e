// The worker side of ShardkitWorker: keeps prepared solids and fractures on request,
// sending the packed buffers back as transferables. The port is imported first, so that
// it listens before the wasm (awaited by core.js) has loaded.
import { onMessage, reply } from '#worker-port';
import { Solid, fractureArrays, rawOptions, transferables, warmUp } from './core.js';

const solids = new Map();
let nextHandle = 1;

function solidOf(handle) {
  const solid = solids.get(handle);
  if (!solid) throw new Error(`shardkit worker: no prepared solid ${handle}`);
  return solid;
}

onMessage((msg) => {
  const { id, op } = msg;
  try {
    if (op === 'prepare') {
      const solid = new Solid(msg.mesh, msg.options);
      const handle = nextHandle++;
      solids.set(handle, solid);
      reply({ id, ok: true, handle, vertexCount: solid.vertexCount, triangleCount: solid.triangleCount, welding: solid.welding });
    } else if (op === 'fracture') {
      const options = rawOptions(msg.options);
      const start = performance.now();
      const packed = msg.handle !== undefined ? solidOf(msg.handle).fracture(options) : fractureArrays(msg.mesh, options);
      const ms = performance.now() - start;
      reply({ id, ok: true, packed, ms }, transferables(packed));
    } else if (op === 'warmUp') {
      reply({ id, ok: true, ms: warmUp() });
    } else if (op === 'release') {
      solids.get(msg.handle)?.dispose();
      solids.delete(msg.handle);
      reply({ id, ok: true });
    } else {
      throw new Error(`shardkit worker: unknown request ${String(op)}`);
    }
  } catch (e) {
    reply({ id, ok: false, error: { name: e?.name ?? 'Error', message: e?.message ?? String(e) } });
  }
});
