// Typed arrays in and out of the wasm: the type checks made before a call (lengths and
// values are checked in Rust) and the moving of packed results into plain objects. Used
// by the fracture layer (core.js) and the world layer (world.js); loads no wasm.
import { ShardkitError } from './errors.js';

function meshError(message) {
  return new ShardkitError('MeshError', message);
}

export function floats(value, name, required) {
  if (value === undefined || value === null) {
    if (required) throw meshError(`${name} is missing`);
    return undefined;
  }
  if (value instanceof Float32Array) return value;
  if (Array.isArray(value) || (ArrayBuffer.isView(value) && !(value instanceof DataView))) {
    if (value instanceof BigInt64Array || value instanceof BigUint64Array) {
      throw meshError(`${name} must hold numbers, not BigInts`);
    }
    return Float32Array.from(value);
  }
  throw meshError(`${name} must be a Float32Array or an array of numbers`);
}

export function integers(value, name, required) {
  if (value === undefined || value === null) {
    if (required) throw meshError(`${name} is missing`);
    return undefined;
  }
  if (value instanceof Uint32Array) return value;
  if (value instanceof Uint16Array || value instanceof Uint8Array) return Uint32Array.from(value);
  if (Array.isArray(value) || (ArrayBuffer.isView(value) && !(value instanceof DataView))) {
    const out = new Uint32Array(value.length);
    for (let i = 0; i < value.length; i++) {
      const x = value[i];
      if (typeof x !== 'number' || !Number.isInteger(x) || x < 0 || x > 0xffffffff) {
        throw meshError(`${name}[${i}] is ${String(x)}, not an integer from 0 to 4294967295`);
      }
      out[i] = x;
    }
    return out;
  }
  throw meshError(`${name} must be a Uint32Array or an array of integers`);
}

/** Checks the types of a MeshArrays object; the lengths and values are checked in Rust. */
export function meshArrays(mesh) {
  if (mesh === null || typeof mesh !== 'object') throw meshError('the mesh must be an object of typed arrays');
  return {
    positions: floats(mesh.positions, 'positions', true),
    normals: floats(mesh.normals, 'normals', false),
    uvs: floats(mesh.uvs, 'uvs', false),
    indices: integers(mesh.indices, 'indices', true),
    materials: integers(mesh.materials, 'materials', false),
  };
}

/** Moves every buffer of a wasm PackedMeshes into a plain object and frees it. */
export function unpack(p) {
  try {
    return {
      count: p.count,
      positions: p.takePositions(),
      normals: p.hasNormals ? p.takeNormals() : null,
      uvs: p.hasUvs ? p.takeUvs() : null,
      indices: p.takeIndices(),
      groups: p.takeGroups(),
      vertexOffsets: p.takeVertexOffsets(),
      indexOffsets: p.takeIndexOffsets(),
      groupOffsets: p.takeGroupOffsets(),
      volumes: p.takeVolumes(),
      centroids: p.takeCentroids(),
      inertia: p.takeInertia(),
      ids: p.takeIds(),
      parents: p.takeParents(),
      depths: p.takeDepths(),
    };
  } finally {
    p.free();
  }
}

