// Types of `shardkit/core`: the fracture layer without three.js (typed arrays in and out).

/** The `name` of an error that shardkit throws for bad input. */
export type ShardkitErrorName = 'MeshError' | 'InvariantError' | 'FractureError' | 'OptionsError' | 'WorldError';

/**
 * An error for bad input. `name` says its kind: `MeshError` (buffers that make no mesh:
 * NaN, an index out of range, a length that is not a multiple of its item size, no
 * triangle), `InvariantError` (not a solid: open, non-manifold, inconsistently oriented,
 * a degenerate triangle), `FractureError` (the core could not break it), `OptionsError`
 * (an option unknown, of the wrong type or out of range), `WorldError` (the destruction
 * world refused a call: no object has the id, no collider fits the mesh). `message` is
 * the Rust error's.
 */
export class ShardkitError extends Error {
  constructor(name: ShardkitErrorName, message: string);
  name: ShardkitErrorName;
}

/** The `name`s a ShardkitError may have. */
export const ERROR_NAMES: readonly ShardkitErrorName[];
/** The material of inside (cap) triangles in packed draw groups: 0xFFFFFFFF. */
export const INSIDE_MATERIAL: number;
/** The most fragments (or Voronoi sites) one call may ask for: 10,000. */
export const MAX_FRAGMENTS: number;
/** The names `builtinPacked` (and `builtin`) know. */
export const BUILTIN_NAMES: readonly string[];

/** A point as an array or as a three.js-like vector. */
export type Point3 = readonly [number, number, number] | { x: number; y: number; z: number };
export type Point2 = readonly [number, number] | { x: number; y: number };

/**
 * A mesh as flat arrays: 3 floats per position and normal, 2 per UV, 3 indices per
 * triangle (counter-clockwise seen from outside), one material per triangle. Plain arrays
 * are accepted too (indices must then be integers from 0 to 2^32 − 1).
 */
export interface MeshArrays {
  positions: Float32Array | ArrayLike<number>;
  normals?: Float32Array | ArrayLike<number> | null;
  uvs?: Float32Array | ArrayLike<number> | null;
  indices: Uint32Array | Uint16Array | ArrayLike<number>;
  materials?: Uint32Array | ArrayLike<number> | null;
}

/** Glass pattern options (`fractureMethod: 'glass'`). */
export interface GlassOptions {
  /** Sites per ring: the radial cracks (1 to 4,096; default from `fragmentCount`). */
  rays?: number;
  /** Rings: the concentric cracks (1 to 4,096; default from `fragmentCount`). */
  rings?: number;
  /** Ring k has radius (k / rings)^growth; above 1 the rings crowd the impact (default 1.6). */
  growth?: number;
  /** Random displacement of each site, 0 to 0.5 of its ring's spacing (default 0.25). */
  jitter?: number;
  /** Turn of the pattern about the pane's normal, in radians (default 0). */
  rotation?: number;
  /** The pane's normal (default: its thin direction, the axis of largest inertia). */
  paneNormal?: Point3;
}

/** three-pinata's `VoronoiOptions`; only the 3D mode exists (use 'glass' for panes). */
export interface VoronoiOptions {
  mode?: '3D';
  seedPoints?: readonly Point3[] | ArrayLike<number>;
  impactPoint?: Point3;
  impactRadius?: number;
  falloff?: number;
  /** Accepted and ignored: shardkit's cells are exact. */
  useApproximation?: boolean;
  /** Accepted and ignored. */
  approximationNeighborCount?: number;
}

/**
 * Fracture options, in three-pinata's names where it has them. Unknown names throw an
 * OptionsError. The defaults are three-pinata's: 50 Voronoi fragments; the seed is 0.
 */
export interface RawFractureOptions {
  /** 'planar' (alias 'simple'): repeated plane cuts; 'voronoi': 3D Voronoi cells;
   * 'glass': a radial and concentric crack pattern through a pane. Default 'voronoi'. */
  fractureMethod?: 'planar' | 'simple' | 'voronoi' | 'glass';
  /** Planar: at least this many fragments; Voronoi: this many sites; glass: about this
   * many pattern sites. 1 to MAX_FRAGMENTS; default 50. */
  fragmentCount?: number;
  /** Seed of the random planes or sites: the same input, options and seed give the same
   * fragments. An integer from 0 to 2^53 − 1; default 0. */
  seed?: number;
  /** Planar: the planes pass through it (or within `impactRadius` of it). Voronoi: the
   * sites cluster within `impactRadius` of it. Glass: the pattern's centre (default:
   * the centre of mass). In the mesh's own coordinates. */
  impactPoint?: Point3;
  /** See `impactPoint`. Voronoi and glass default to half the mesh's largest extent. */
  impactRadius?: number;
  /** Planar: which axes the plane normals may use (all three booleans). */
  fracturePlanes?: { x: boolean; y: boolean; z: boolean };
  /** Voronoi with `impactPoint`: how strongly sites cluster at it (0 or more; default 1). */
  falloff?: number;
  /** Voronoi: the sites themselves (then `fragmentCount` is not used). */
  seedPoints?: readonly Point3[] | ArrayLike<number>;
  voronoiOptions?: VoronoiOptions;
  glassOptions?: GlassOptions;
  /** Inside faces' UVs are the in-plane coordinates times this (uniform; default 1). */
  textureScale?: number | Point2;
  /** Added to the inside faces' UVs (default 0, 0). */
  textureOffset?: Point2;
  /** Planar: plane draws per piece before its centre is used (1 to 1,000; default 8). */
  maxAttempts?: number;
}

/**
 * Meshes packed in shared buffers. Mesh i owns vertices vertexOffsets[i] to
 * vertexOffsets[i + 1] (3 floats per position and normal, 2 per UV), indices
 * indexOffsets[i] to indexOffsets[i + 1] (local to its vertices, ordered by material)
 * and groups groupOffsets[i] to groupOffsets[i + 1], each group 3 numbers: first index,
 * index count, material (INSIDE_MATERIAL for inside faces).
 */
export interface PackedMeshes {
  count: number;
  positions: Float32Array;
  normals: Float32Array | null;
  uvs: Float32Array | null;
  indices: Uint32Array;
  groups: Uint32Array;
  vertexOffsets: Uint32Array;
  indexOffsets: Uint32Array;
  groupOffsets: Uint32Array;
  /** Signed volume of each mesh. */
  volumes: Float64Array;
  /** Centre of mass of each mesh, 3 per mesh. */
  centroids: Float64Array;
  /** Inertia tensor about the centroid for unit density, 9 per mesh, row-major. */
  inertia: Float64Array;
  /** Fragment ids (0 for an unbroken mesh). */
  ids: BigUint64Array;
  parents: BigUint64Array;
  /** 0 for an unbroken mesh, 1 for a first fracture's fragments. */
  depths: Uint32Array;
}

/** What `inspectArrays` found (the core's MeshReport). */
export interface MeshReport {
  vertices: number;
  points: number;
  triangles: number;
  boundaryEdges: number;
  nonManifoldEdges: number;
  inconsistentEdges: number;
  degenerateTriangles: number;
  components: number;
  /** Pairs of triangles that pass through each other (counted up to 1,000). */
  selfIntersections: number;
  volume: number;
  closed: boolean;
  oriented: boolean;
}

/**
 * How a mesh is welded when a Solid is made (`new Solid`, `prepare`, the one-call
 * `fracture`, `World.add`): positions that are one point in all but rounding become one
 * point (one position, bit for bit, in every output), and the triangles that welding
 * collapses, duplicates or flattens go; each vertex keeps its own normal and UV, so seams
 * stay split. three.js's Sphere, Torus, Cylinder, Cone and Capsule need it.
 */
export interface SolidOptions {
  /** `true` (default): within 2 · f32 epsilon · the largest |coordinate| per coordinate
   * (-0 and +0 are one point); a number of 0 or more: within that absolute distance per
   * coordinate (0: equal positions only); `false`: no welding and no clean-up, the mesh
   * must be a solid as it is. Anything else (negative, NaN, infinite, another type)
   * throws OptionsError. */
  weld?: boolean | number;
}

/** What welding changed when a Solid was made (`solid.welding`); all 0 for a mesh it left as it was. */
export interface WeldReport {
  /** Points joined into another (their positions were within the tolerance). */
  readonly pointsWelded: number;
  /** Triangles removed because two of their corners became one point. */
  readonly collapsedRemoved: number;
  /** Triangles removed because another used the same three points (or the same three in
   * reverse: both go). */
  readonly duplicatesRemoved: number;
  /** Zero-area triangles of three distinct collinear points, removed by splitting the
   * neighbour across their long edge. */
  readonly sliversSplit: number;
}

/** A mesh welded and checked once to be a solid, then broken as often as needed. */
export class Solid {
  /** Welds the mesh (SolidOptions) and checks it: throws MeshError, OptionsError or
   * InvariantError (open, non-manifold, … once welded). */
  constructor(mesh: MeshArrays, options?: SolidOptions);
  readonly vertexCount: number;
  readonly triangleCount: number;
  /** What welding changed. */
  readonly welding: WeldReport;
  /** Throws OptionsError (also for `weld`: the solid was welded when it was made) or
   * FractureError. */
  fracture(options?: RawFractureOptions): PackedMeshes;
  /**
   * The part below the plane through `point` with `normal` (the side the normal points
   * away from), closed by a cap in INSIDE_MATERIAL, as a new Solid. Throws OptionsError
   * for a zero normal, FractureError when nothing lies below.
   */
  cutBelow(point: ArrayLike<number>, normal: ArrayLike<number>): Solid;
  /** The solid's mesh, packed as one mesh. */
  packed(): PackedMeshes;
  /** Frees the wasm memory; the solid cannot be used after. */
  dispose(): void;
}

/** Welds, checks and breaks a mesh in one call (`weld` as `new Solid`'s). */
export function fractureArrays(mesh: MeshArrays, options?: RawFractureOptions & SolidOptions): PackedMeshes;
/** Throws InvariantError unless the mesh is closed and consistently oriented as it is (unwelded). */
export function checkClosedArrays(mesh: Pick<MeshArrays, 'positions' | 'indices'>): void;
/** Every kind of problem of a mesh at once. */
export function inspectArrays(mesh: Pick<MeshArrays, 'positions' | 'indices'>): MeshReport;
/** A built-in mesh, packed as one mesh with normals and UVs. Throws OptionsError. */
export function builtinPacked(name: string): PackedMeshes;
/** Mesh i of a packed result as views into its buffers. */
export function meshOf(packed: PackedMeshes, i: number): MeshArrays;
/** The options that reach Rust (without `insideMaterialIndex`). */
export function rawOptions<T extends object>(options: T | undefined): Omit<T, 'insideMaterialIndex'> | undefined;
/** The distinct ArrayBuffers of a packed result, for a transfer list. */
export function transferables(packed: PackedMeshes): ArrayBuffer[];
/**
 * Breaks the built-in bunny once and throws the result away, so that the engine has
 * optimised the hot wasm code before the first real fracture. Returns its time in ms.
 */
export function warmUp(): number;
