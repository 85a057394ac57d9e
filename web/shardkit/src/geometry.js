// three.js BufferGeometry <-> flat arrays. Loads no wasm, so the worker client can use it.
import { BufferAttribute, BufferGeometry } from 'three';
import { INSIDE_MATERIAL, ShardkitError } from './errors.js';

function meshError(message) {
  return new ShardkitError('MeshError', message);
}

/** An attribute's contents as a Float32Array: the array itself when it is one. */
function floatsOf(attribute, itemSize, name, copy) {
  if (!attribute) return undefined;
  if (attribute.itemSize !== itemSize) {
    throw meshError(`the ${name} attribute has item size ${attribute.itemSize}, expected ${itemSize}`);
  }
  const n = attribute.count * itemSize;
  const plain = !attribute.isInterleavedBufferAttribute && !attribute.normalized;
  if (plain && attribute.array instanceof Float32Array) {
    const a = attribute.array.length === n ? attribute.array : attribute.array.subarray(0, n);
    return copy ? a.slice() : a;
  }
  // Interleaved, normalized or not float: read through the accessors, which decode.
  const get = [attribute.getX, attribute.getY, attribute.getZ];
  const out = new Float32Array(n);
  for (let i = 0; i < attribute.count; i++) {
    for (let k = 0; k < itemSize; k++) out[i * itemSize + k] = get[k].call(attribute, i);
  }
  return out;
}

/** One material index per triangle from the geometry's groups, or undefined for none. */
function materialsOf(geometry, triangleCount) {
  if (!geometry.groups.length) return undefined;
  const materials = new Uint32Array(triangleCount);
  for (const g of geometry.groups) {
    const m = g.materialIndex ?? 0;
    if (!Number.isInteger(m) || m < 0 || m >= INSIDE_MATERIAL) {
      throw meshError(`a group's materialIndex is ${m}, not an integer from 0 to ${INSIDE_MATERIAL - 1}`);
    }
    const t0 = Math.floor(g.start / 3);
    const t1 = Math.min(triangleCount, Math.floor((g.start + g.count) / 3));
    if (t1 > t0) materials.fill(m, t0, t1);
  }
  return materials;
}

/**
 * The flat arrays of a BufferGeometry: positions, normals and UVs (when present),
 * indices (0, 1, 2, … for a non-indexed geometry) and one material per triangle from
 * its groups. Float32 attributes are shared, not copied, unless `copy` is set.
 */
export function geometryToArrays(geometry, { copy = false } = {}) {
  if (!geometry || !geometry.isBufferGeometry) {
    throw meshError('expected a three.js BufferGeometry');
  }
  const position = geometry.getAttribute('position');
  if (!position) throw meshError('the geometry has no position attribute');
  const positions = floatsOf(position, 3, 'position', copy);
  const normals = floatsOf(geometry.getAttribute('normal'), 3, 'normal', copy);
  const uvs = floatsOf(geometry.getAttribute('uv'), 2, 'uv', copy);
  let indices;
  if (geometry.index) {
    const a = geometry.index.array;
    const n = geometry.index.count;
    indices = a instanceof Uint32Array && !copy ? a.subarray(0, n) : Uint32Array.from(a.subarray(0, n));
  } else {
    indices = new Uint32Array(position.count);
    for (let i = 0; i < indices.length; i++) indices[i] = i;
  }
  const materials = materialsOf(geometry, Math.floor(indices.length / 3));
  return { positions, normals, uvs, indices, materials };
}

/**
 * The material index inside faces get by default: one more than the geometry's largest
 * group material, or 1 for a geometry without groups (outside 0, inside 1).
 */
export function defaultInsideMaterialIndex(geometry) {
  let max = 0;
  for (const g of geometry?.groups ?? []) max = Math.max(max, g.materialIndex ?? 0);
  return max + 1;
}

/** The inside material index of options, checked. */
export function insideIndexOf(options, geometry) {
  const m = options?.insideMaterialIndex;
  if (m === undefined || m === null) return defaultInsideMaterialIndex(geometry);
  if (!Number.isInteger(m) || m < 0) {
    throw new ShardkitError('OptionsError', `insideMaterialIndex must be an integer of 0 or more, got ${m}`);
  }
  return m;
}

/**
 * One BufferGeometry per packed mesh, its attributes views into the shared buffers (no
 * copy per fragment), one draw group per material with inside faces at
 * `insideMaterialIndex`, and `userData.shardkit` = { id, parent, depth, volume,
 * centroid, inertia }.
 */
export function packedToGeometries(packed, insideMaterialIndex = 1) {
  const out = [];
  const { vertexOffsets: vo, indexOffsets: io, groupOffsets: go, groups } = packed;
  for (let i = 0; i < packed.count; i++) {
    const g = new BufferGeometry();
    g.setAttribute('position', new BufferAttribute(packed.positions.subarray(3 * vo[i], 3 * vo[i + 1]), 3));
    if (packed.normals) {
      g.setAttribute('normal', new BufferAttribute(packed.normals.subarray(3 * vo[i], 3 * vo[i + 1]), 3));
    }
    if (packed.uvs) {
      g.setAttribute('uv', new BufferAttribute(packed.uvs.subarray(2 * vo[i], 2 * vo[i + 1]), 2));
    }
    g.setIndex(new BufferAttribute(packed.indices.subarray(io[i], io[i + 1]), 1));
    for (let j = go[i]; j < go[i + 1]; j++) {
      const m = groups[3 * j + 2];
      g.addGroup(groups[3 * j], groups[3 * j + 1], m === INSIDE_MATERIAL ? insideMaterialIndex : m);
    }
    g.userData.shardkit = {
      id: String(packed.ids[i]),
      parent: String(packed.parents[i]),
      depth: packed.depths[i],
      volume: packed.volumes[i],
      centroid: Array.from(packed.centroids.subarray(3 * i, 3 * i + 3)),
      inertia: Array.from(packed.inertia.subarray(9 * i, 9 * i + 9)),
    };
    out.push(g);
  }
  return out;
}
