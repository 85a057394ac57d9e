// The core's `fragments_hash` (crates/shardkit/src/fragment_hash.rs) recomputed in JS from
// `fracture()`'s BufferGeometries: FNV-1a/64 (BigInt) over the same little-endian byte
// layout, so that a golden computed natively can be checked on the wasm build.
import { INSIDE_MATERIAL } from '../src/index.js';

const OFFSET = 0xcbf29ce484222325n;
const PRIME = 0x100000001b3n;
const MASK = (1n << 64n) - 1n;
const BYTE = Array.from({ length: 256 }, (_, i) => BigInt(i));

/** FNV-1a, 64 bits, fed little-endian numbers. */
class Fnv1a64 {
  h = OFFSET;
  #buf = new DataView(new ArrayBuffer(8));

  bytes(u8) {
    let h = this.h;
    for (let i = 0; i < u8.length; i++) h = ((h ^ BYTE[u8[i]]) * PRIME) & MASK;
    this.h = h;
  }

  u32(v) {
    this.#buf.setUint32(0, v, true);
    this.bytes(new Uint8Array(this.#buf.buffer, 0, 4));
  }

  u64(v) {
    this.#buf.setBigUint64(0, BigInt.asUintN(64, v), true);
    this.bytes(new Uint8Array(this.#buf.buffer, 0, 8));
  }

  /** A Float32Array (or Uint32Array) as its bytes, little-endian on every JS engine we run. */
  words(typed) {
    const out = new Uint8Array(typed.length * 4);
    const view = new DataView(out.buffer);
    const bits = typed instanceof Float32Array ? new Uint32Array(typed.buffer, typed.byteOffset, typed.length) : typed;
    for (let i = 0; i < bits.length; i++) view.setUint32(4 * i, bits[i], true);
    this.bytes(out);
  }

  f64s(numbers) {
    const out = new Uint8Array(numbers.length * 8);
    const view = new DataView(out.buffer);
    numbers.forEach((x, i) => view.setFloat64(8 * i, x, true));
    this.bytes(out);
  }
}

/**
 * The hash of fragment geometries made by `fracture(geometry, options)`. Inside faces are
 * those of the group `insideMaterialIndex` (default 1, as `fracture` uses for an input
 * without groups); they count as the core's INSIDE_MATERIAL, as in Rust.
 */
export function fragmentsHash(geometries, insideMaterialIndex = 1) {
  const h = new Fnv1a64();
  h.u32(geometries.length);
  for (const g of geometries) {
    const info = g.userData.shardkit;
    const positions = g.getAttribute('position').array;
    const normals = g.getAttribute('normal')?.array;
    const uvs = g.getAttribute('uv')?.array;
    const index = g.index.array;
    h.u64(BigInt(info.id));
    h.u64(BigInt(info.parent));
    h.u32(info.depth);
    h.u32(positions.length / 3);
    h.u32(index.length / 3);
    h.u32((normals ? 1 : 0) | (uvs ? 2 : 0));
    h.words(positions);
    if (normals) h.words(normals);
    if (uvs) h.words(uvs);
    // The index buffer is already ordered by material (one group per material, in
    // ascending order of the core's material numbers).
    const tris = new Uint32Array(index.length / 3 * 4);
    for (const group of g.groups) {
      const m = group.materialIndex === insideMaterialIndex ? INSIDE_MATERIAL : group.materialIndex;
      for (let i = group.start; i < group.start + group.count; i += 3) {
        const t = i / 3;
        tris.set([m, index[i], index[i + 1], index[i + 2]], 4 * t);
      }
    }
    h.words(tris);
    h.f64s([info.volume, ...info.centroid, ...info.inertia]);
  }
  return h.h.toString(16).padStart(16, '0');
}
