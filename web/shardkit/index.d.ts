// Types of `shardkit`: fracture for three.js.
import type { BufferGeometry } from 'three';
import type { MeshArrays, MeshReport, PackedMeshes, RawFractureOptions } from './core.js';

export * from './core.js';

/** Fracture options: RawFractureOptions and where the inside faces go. */
export interface FractureOptions extends RawFractureOptions {
  /** The draw group (material index) of the inside faces. Default: one more than the
   * input's largest group material, so 1 for a geometry without groups. */
  insideMaterialIndex?: number;
}

/** `geometry.userData.shardkit` of a fragment geometry. */
export interface FragmentInfo {
  /** The fragment's id (a u64, in decimal). */
  id: string;
  /** Its parent's id ("0" for a first fracture). */
  parent: string;
  depth: number;
  /** Signed volume (positive: the faces point outward). */
  volume: number;
  /** Centre of mass, in the input's coordinates. */
  centroid: [number, number, number];
  /** Inertia tensor about the centroid for unit density, row-major. */
  inertia: number[];
}

/**
 * Breaks a closed BufferGeometry into fragment geometries: outside faces in the input's
 * material groups (0 without groups), inside faces in `insideMaterialIndex` (1), and
 * `userData.shardkit` (FragmentInfo). Attributes of all fragments share one buffer each.
 * Throws a ShardkitError for bad input.
 */
export function fracture(geometry: BufferGeometry, options?: FractureOptions): BufferGeometry[];

/** A geometry checked once, to break it again and again. */
export class PreparedGeometry {
  constructor(geometry: BufferGeometry);
  readonly vertexCount: number;
  readonly triangleCount: number;
  fracture(options?: FractureOptions): BufferGeometry[];
  dispose(): void;
}

/** Checks a geometry once (throws MeshError or InvariantError). */
export function prepare(geometry: BufferGeometry): PreparedGeometry;

/** Throws InvariantError unless the geometry (or arrays) is closed and consistently oriented. */
export function checkClosed(mesh: BufferGeometry | Pick<MeshArrays, 'positions' | 'indices'>): void;
/** Every kind of problem of a geometry (or arrays) at once. */
export function inspect(mesh: BufferGeometry | Pick<MeshArrays, 'positions' | 'indices'>): MeshReport;
/** A built-in mesh (one of `builtinNames`) as a BufferGeometry, about one unit across. */
export function builtin(name: string): BufferGeometry;
/** The fragment info of a geometry made by `fracture`. */
export function fragmentInfo(geometry: BufferGeometry): FragmentInfo | undefined;
export const builtinNames: readonly string[];
export const maxFragments: number;

/** The flat arrays of a geometry (Float32 attributes shared unless `copy`). */
export function geometryToArrays(
  geometry: BufferGeometry,
  options?: { copy?: boolean },
): MeshArrays & { positions: Float32Array; indices: Uint32Array };
/** One geometry per packed mesh (views into its buffers), inside faces at `insideMaterialIndex`. */
export function packedToGeometries(packed: PackedMeshes, insideMaterialIndex?: number): BufferGeometry[];
/** One more than the geometry's largest group material (1 without groups). */
export function defaultInsideMaterialIndex(geometry: BufferGeometry): number;

/** A geometry prepared in a worker. */
export class WorkerSolid {
  readonly vertexCount: number;
  readonly triangleCount: number;
  /** The worker's time for the last fracture, in ms. */
  lastMs?: number;
  fracture(options?: FractureOptions): Promise<BufferGeometry[]>;
  fractureArrays(options?: RawFractureOptions): Promise<PackedMeshes>;
  dispose(): Promise<void>;
}

/**
 * A worker (a module Web Worker, or a Node worker thread) that fractures off this thread.
 * Geometries are sent as copies; fragments come back as transferred buffers.
 */
export class ShardkitWorker {
  constructor();
  prepare(geometry: BufferGeometry): Promise<WorkerSolid>;
  fracture(geometry: BufferGeometry, options?: FractureOptions): Promise<BufferGeometry[]>;
  /** `warmUp()` in the worker; resolves with its time in ms. */
  warmUp(): Promise<number>;
  terminate(): void;
}

/** `fracture` in a worker shared by every call. */
export function fractureInWorker(geometry: BufferGeometry, options?: FractureOptions): Promise<BufferGeometry[]>;
