// shardkit for three.js: fracture BufferGeometries into closed fragments with outside and
// inside draw groups, on this thread or in a worker; and a destruction world (physics)
// whose objects are Object3Ds.
import {
  BUILTIN_NAMES,
  MAX_FRAGMENTS,
  Solid,
  builtinPacked,
  checkClosedArrays,
  inspectArrays,
} from './core.js';
import { geometryToArrays, insideIndexOf, packedToGeometries } from './geometry.js';
import { splitOptions } from './options.js';

export { INSIDE_MATERIAL, ERROR_NAMES, ShardkitError } from './errors.js';
export {
  BUILTIN_NAMES,
  MAX_FRAGMENTS,
  Solid,
  builtinPacked,
  checkClosedArrays,
  fractureArrays,
  inspectArrays,
  meshOf,
  rawOptions,
  transferables,
  warmUp,
} from './core.js';
export { geometryToArrays, packedToGeometries, defaultInsideMaterialIndex } from './geometry.js';
export { ShardkitWorker, WorkerSolid, fractureInWorker } from './worker-client.js';
export { SCENE_NAMES, World } from './world.js';

function arraysOf(mesh) {
  return mesh?.isBufferGeometry ? geometryToArrays(mesh) : mesh;
}

/**
 * A geometry welded and checked once to be a solid, to be broken as often as needed (the
 * check is a pass over every edge: do it at load, not in the frame that breaks it).
 * `options.weld` as `Solid`'s: `true` (default), `false` or a tolerance.
 */
export class PreparedGeometry {
  #solid;
  #geometry;

  constructor(geometry, options) {
    this.#solid = new Solid(geometryToArrays(geometry), options);
    this.#geometry = geometry;
  }

  /** What welding changed: { pointsWelded, collapsedRemoved, duplicatesRemoved, sliversSplit }. */
  get welding() {
    return this.#solid.welding;
  }

  get vertexCount() {
    return this.#solid.vertexCount;
  }

  get triangleCount() {
    return this.#solid.triangleCount;
  }

  /** Fragment geometries, as `fracture` gives them. */
  fracture(options) {
    const inside = insideIndexOf(options, this.#geometry);
    return packedToGeometries(this.#solid.fracture(options), inside);
  }

  dispose() {
    this.#solid.dispose();
  }
}

/** Welds and checks a geometry once (`options.weld`), to break it again and again. */
export function prepare(geometry, options) {
  return new PreparedGeometry(geometry, options);
}

/**
 * Breaks a closed BufferGeometry into fragment BufferGeometries. Each has the outside
 * faces in the input's material groups (index 0 for a geometry without groups) and the
 * inside faces in the group `options.insideMaterialIndex` (default: one more than the
 * largest input material, so 1), and `userData.shardkit` = { id, parent, depth, volume,
 * centroid, inertia }. `options.weld` is `prepare`'s.
 */
export function fracture(geometry, options) {
  const [solidOptions, fractureOptions] = splitOptions(options);
  const prepared = prepare(geometry, solidOptions);
  try {
    return prepared.fracture(fractureOptions);
  } finally {
    prepared.dispose();
  }
}

/** Throws an InvariantError unless the geometry (or MeshArrays) is closed and oriented as it is (unwelded). */
export function checkClosed(mesh) {
  checkClosedArrays(arraysOf(mesh));
}

/** Counts every kind of problem of a geometry (or MeshArrays) at once. */
export function inspect(mesh) {
  return inspectArrays(arraysOf(mesh));
}

/** A built-in mesh as a BufferGeometry (with normals and UVs, about one unit across). */
export function builtin(name) {
  const [g] = packedToGeometries(builtinPacked(name), 1);
  g.name = name;
  return g;
}

/**
 * The part of a closed geometry below the plane through `point` with `normal` (the side
 * the normal points away from), closed by a cap in the group `insideMaterialIndex`
 * (default: one more than the input's largest material): the core's plane cut, for
 * damaged models made ahead of time. `weld` is `prepare`'s.
 */
export function cutBelow(geometry, point, normal, { insideMaterialIndex, weld } = {}) {
  const inside = insideIndexOf({ insideMaterialIndex }, geometry);
  const solid = new Solid(geometryToArrays(geometry), weld === undefined ? undefined : { weld });
  try {
    const vec = (v) => (v?.isVector3 ? [v.x, v.y, v.z] : v);
    const below = solid.cutBelow(vec(point), vec(normal));
    try {
      return packedToGeometries(below.packed(), inside)[0];
    } finally {
      below.dispose();
    }
  } finally {
    solid.dispose();
  }
}

/** The fragment info of a geometry made by `fracture`, or undefined. */
export function fragmentInfo(geometry) {
  return geometry?.userData?.shardkit;
}

export const builtinNames = BUILTIN_NAMES;
export const maxFragments = MAX_FRAGMENTS;
