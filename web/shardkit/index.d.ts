// Types of `shardkit`: fracture for three.js.
import type { BufferGeometry, Euler, Group, Material, Object3D, Quaternion, Vector3 } from 'three';
import type { MeshArrays, MeshReport, PackedMeshes, Point3, RawFractureOptions, SolidOptions, WeldReport } from './core.js';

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
 * The geometry is welded first (`weld`, see SolidOptions). Throws a ShardkitError for
 * bad input.
 */
export function fracture(geometry: BufferGeometry, options?: FractureOptions & SolidOptions): BufferGeometry[];

/** A geometry welded and checked once, to break it again and again. */
export class PreparedGeometry {
  constructor(geometry: BufferGeometry, options?: SolidOptions);
  readonly vertexCount: number;
  readonly triangleCount: number;
  /** What welding changed. */
  readonly welding: WeldReport;
  /** Throws OptionsError for `weld` (the geometry was welded when prepared). */
  fracture(options?: FractureOptions): BufferGeometry[];
  dispose(): void;
}

/** Welds and checks a geometry once (throws MeshError, OptionsError or InvariantError). */
export function prepare(geometry: BufferGeometry, options?: SolidOptions): PreparedGeometry;

/** Throws InvariantError unless the geometry (or arrays) is closed and consistently
 * oriented as it is (unwelded: `prepare(geometry).welding` says what welding changes). */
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
  /** What welding changed, in the worker. */
  readonly welding: WeldReport;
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
  prepare(geometry: BufferGeometry, options?: SolidOptions): Promise<WorkerSolid>;
  fracture(geometry: BufferGeometry, options?: FractureOptions & SolidOptions): Promise<BufferGeometry[]>;
  /** `warmUp()` in the worker; resolves with its time in ms. */
  warmUp(): Promise<number>;
  terminate(): void;
}

/** `fracture` in a worker shared by every call. */
export function fractureInWorker(geometry: BufferGeometry, options?: FractureOptions & SolidOptions): Promise<BufferGeometry[]>;

/**
 * The part of a closed geometry below the plane through `point` with `normal`, closed by
 * a cap in the group `insideMaterialIndex` (default: one more than the input's largest
 * material). Throws OptionsError for a zero normal, FractureError when nothing is below.
 */
export function cutBelow(
  geometry: BufferGeometry,
  point: Point3Like,
  normal: Point3Like,
  options?: { insideMaterialIndex?: number } & SolidOptions,
): BufferGeometry;

/** A point or vector: an array, a typed array, or { x, y, z } (as THREE.Vector3). */
export type Point3Like = readonly [number, number, number] | ArrayLike<number> | Vector3 | { x: number; y: number; z: number };
/** A rotation: a quaternion [x, y, z, w] or { x, y, z, w } (as THREE.Quaternion), or a THREE.Euler. */
export type RotationLike = readonly [number, number, number, number] | ArrayLike<number> | Quaternion | Euler | { x: number; y: number; z: number; w: number };

/** The named scenes World.scene knows: bunny-drop, wall-shot, glass-pane, tower, stress. */
export const SCENE_NAMES: readonly string[];

/** Limits of a destruction world (shardkit-rapier's Budgets). */
export interface Budgets {
  /** Fractures carried out per step (0 to 256; default 2); later impacts wait in a queue. */
  fracturesPerStep?: number;
  /** Most fragment bodies alive at once (default 400): the oldest go first. */
  maxFragments?: number;
  /** Remove a fragment after this many seconds at rest (default 5), or false for never. */
  removeAfterSleep?: number | false;
  /** Speed (units/s) below which a fragment counts as at rest (default 0.05). */
  restSpeed?: number;
  /** Angular speed (rad/s) below which a fragment counts as at rest (default 0.5). */
  restSpin?: number;
  /** Remove a fragment this many seconds after it was made, or false (default). */
  lifetime?: number | false;
  /** Fragments below this share of their parent's volume are tiny (default 0.001). */
  tinyVolume?: number;
  /** What becomes of tiny fragments: merged into a sibling (default), kept, or culled. */
  tiny?: 'keep' | 'merge' | 'cull';
}

/** The materials of the Object3Ds a World makes (each defaults to a MeshStandardMaterial). */
export interface WorldMaterials {
  /** Outside faces of destructibles and fragments: one material, or one per input group. */
  outside?: Material | Material[];
  /** Inside (cut) faces. */
  inside?: Material;
  /** Static boxes. */
  static?: Material | Material[];
  /** Projectiles. */
  projectile?: Material | Material[];
  /** Decals. */
  decal?: Material;
}

/** Options of `World.create`. */
export interface WorldOptions {
  /** Default [0, -9.81, 0]. */
  gravity?: Point3;
  /** Seconds per step, in (0, 1]; default 1/60. */
  dt?: number;
  /** Seed of every fracture (an integer from 0 to 2^53 − 1; default 0). */
  seed?: number;
  budgets?: Budgets;
  /**
   * Whether fragments collide with one another (default true). False: they touch only
   * static boxes, whole objects and projectiles, so a pile of debris costs far less a step.
   */
  fragmentsCollide?: boolean;
  materials?: WorldMaterials;
}

/** A damage decal's look. */
export interface DecalStyle {
  /** Width and height of the quad (default 0.3). */
  size?: number | readonly [number, number];
  /** Depth of the projection box (default 0.2). */
  depth?: number;
  /** Decals kept per object; the oldest goes (default 16). */
  maxPerObject?: number;
}

/** What a destructible object is made of and how it breaks (shardkit-rapier's Material). */
export interface MaterialOptions {
  /** Mass per unit volume (default 1). */
  density?: number;
  /** Contact force at which it breaks (default 100); decals from half of it. */
  strength?: number;
  /** 'planar': plane cuts near the impact; 'voronoi' (default): 3D Voronoi cells clustered
   * at it; 'glass': a radial pattern made ahead of time placed at it. ('prefractured' is
   * what `addPrefractured` gives.) */
  method?: 'planar' | 'voronoi' | 'glass' | 'prefractured';
  /** Fragments per fracture (default 16; glass: pattern sites, default 60). */
  pieces?: number;
  /** Planar: cuts within this distance of the impact (default 0: through it); Voronoi:
   * the sites' spread (default 1); glass: the pattern's size (default 1). */
  radius?: number;
  /** Planar: the axes plane normals may use (default all). */
  axes?: { x: boolean; y: boolean; z: boolean };
  /** Voronoi: how strongly sites cluster at the impact (0 to 100; default 1). */
  falloff?: number;
  /** Glass: the pattern. */
  glass?: { rays?: number; rings?: number; growth?: number; jitter?: number; seed?: number };
  /** Fragments of this depth stay whole (0 to 16; default 2: fragments break once more). */
  maxDepth?: number;
  /** Fragments of a smaller volume stay whole. */
  minVolume?: number;
  /** Fragments whose largest side is smaller stay whole. */
  minSize?: number;
  /** One convex hull per fragment (default), or a convex decomposition (V-HACD). */
  collider?: 'hull' | 'decomposition';
  /** Hull points (4 to 1024; default 64). */
  hullPoints?: number;
  /** Share of the impact's impulse given to the fragments (0 to 10; default 0.5). */
  impulseTransfer?: number;
  /** Seconds a fragment must live before it breaks again (default 0.25). */
  cooldown?: number;
  friction?: number;
  restitution?: number;
  /** Damage decals at impacts of at least half the strength: true for the default style. */
  decals?: boolean | DecalStyle;
}

/** Where an object goes, and how its geometry is welded (`weld`, as `prepare`'s). */
export interface Placement extends SolidOptions {
  position?: Point3Like;
  /** Also accepted as `quaternion`. */
  rotation?: RotationLike;
  quaternion?: RotationLike;
  /** 'dynamic' (default), or 'fixed' until it breaks (its fragments move). */
  motion?: 'dynamic' | 'fixed';
  material?: MaterialOptions;
  /** This object's own materials; its fragments inherit them. */
  materials?: Pick<WorldMaterials, 'outside' | 'inside'>;
}

/** A bond stress limit, in pascals: wear starts past `elastic`, and the bond breaks at `fatal`. */
export interface StressLimits {
  elastic?: number;
  fatal?: number;
}

/** What a structure is made of and how its bonds break (shardkit-rapier's StructureMaterial; defaults: concrete). */
export interface StructureMaterialOptions {
  /** Mass per unit volume (default 2400). */
  density?: number;
  /** Default 15e6 / 30e6. */
  compression?: StressLimits;
  /** Default 1.5e6 / 3e6. */
  tension?: StressLimits;
  /** Default 2e6 / 4e6. */
  shear?: StressLimits;
  /** Coulomb friction of the joints: compression across a bond raises its shear limits by this times it (default 0). */
  bondFriction?: number;
  /** The stress solver's budget. */
  solver?: {
    /** Conjugate-gradient iterations per step, at most (default 25). */
    maxIterations?: number;
    /** A solve stops below this share of the loads left unbalanced (default 1e-6). */
    tolerance?: number;
    /** Whether a bond's share of the load grows with its area (default true). */
    areaWeighted?: boolean;
    /** Bonds broken by stress per step, at most (default 0: no limit). */
    maxBreaks?: number;
    /** Bonds wear only on a solve at most this far from balance (default 1e-2). */
    wearResidual?: number;
  };
  /** One hull per fragment (default), or a convex decomposition. */
  collider?: 'hull' | 'decomposition';
  /** Hull points (4 to 1024; default 32). */
  hullPoints?: number;
  friction?: number;
  restitution?: number;
  /** Contact force from which a contact is an impact that wears the bonds near it (default 1e4). */
  impactStrength?: number;
  /** Impulse per m² of bond area that breaks the bonds at an impact (default 1000). */
  toughness?: number;
  /** Impacts wear the bonds within this distance (default 0.5). */
  impactRadius?: number;
}

/** A volume that holds the fragments reaching into it: everything below a plane (the side its normal points away from), or a box. */
export type StructureAnchor =
  | { below: { point: Point3Like; normal: Point3Like } }
  | { box: { min: Point3Like; max: Point3Like } };

/** A bond given with fragments made ahead of time (as `shardkit fracture --bonds` writes them, by fragment index). */
export interface StructureBond {
  pieces: [number, number | 'world'];
  area: number;
  centroid: Point3Like;
  /** Unit normal, from the first piece towards the second. */
  normal: Point3Like;
}

/** Options of `World.addStructure` and `World.addStructureOnHit`. */
export interface StructureOptions extends SolidOptions {
  position?: Point3Like;
  rotation?: RotationLike;
  quaternion?: RotationLike;
  material?: StructureMaterialOptions;
  /** Anchor volumes, in the structure's frame. */
  anchors?: StructureAnchor[];
  /** Whether the static boxes it touches hold it (default true). */
  anchorToStatics?: boolean;
  /** The group material of the fragments' inside faces (default: each geometry's largest). */
  insideMaterialIndex?: number;
  /** `addStructure`: the bonds (default: found where the fragments' inside faces meet). */
  bonds?: StructureBond[];
  /** `addStructureOnHit`: how it breaks at its first hit (`fracture()`'s options). */
  fracture?: RawFractureOptions;
  /** `addStructureOnHit`: the whole object's own materials. */
  materials?: Pick<WorldMaterials, 'outside' | 'inside'>;
}

/** One fracture of a step. */
export interface FractureEvent {
  /** The id of what broke (now removed). */
  object: number;
  /** The ids of its fragment bodies. */
  fragments: number[];
  /** Fragments merged into a sibling or culled. */
  tiny: number;
  massBefore: number;
  massAfter: number;
  /** Milliseconds in the core's fracture. */
  fractureMs: number;
  /** Milliseconds building colliders and bodies. */
  colliderMs: number;
}

/** What one step did. */
export interface StepReport {
  step: number;
  physicsMs: number;
  /** Milliseconds in fractures, colliders included. */
  fractureMs: number;
  /** Impacts waiting for a fracture. */
  queued: number;
  /** Fractures refused (fragment cap) or failed. */
  refused: number;
  /** Fragments removed by the budgets. */
  removed: number;
  culledMass: number;
  bodies: number;
  /** Fragment bodies alive. */
  fragments: number;
  activeFragments: number;
  /** Triangles over all objects. */
  triangles: number;
  /** Bonds that hold, over all structures. */
  bonds: number;
  /** Bonds broken so far. */
  bondsBroken: number;
  /** Structure islands with a body. */
  islands: number;
  /** Structure islands split in this step. */
  splits: number;
  /** Milliseconds in the structures' stress solves. */
  stressMs: number;
  /** The largest share of the loads the stress solves left unbalanced. */
  residual: number;
  fractures: FractureEvent[];
}

/** `world.info(id)`. */
export interface ObjectInfo {
  id: number;
  kind: 'static' | 'dynamic' | 'projectile' | 'destructible' | 'fragment' | 'structure';
  /** 0 unbroken, 1 for a first fragment. */
  depth: number;
  mass: number;
  sleeping: boolean;
  /** Health left (damage states only). */
  health?: number;
  /** The damaged model shown, 0 intact (damage states only). */
  model?: number;
  meshes: number;
  triangles: number;
  decals: number;
  position: number[];
  /** Quaternion x, y, z, w. */
  rotation: number[];
  linvel: number[];
  centerOfMass: number[];
}

/** The events of a World and what their listeners get. */
export interface WorldEvents {
  added: { id: number; kind: ObjectInfo['kind']; depth: number; object: Group };
  removed: { id: number; object: Group };
  meshchanged: { id: number; object: Group; model?: number; health?: number };
  decal: { id: number; object: Group; decals: number };
  fracture: FractureEvent;
  step: StepReport;
}

/**
 * A destruction world (Rapier and shardkit in wasm) whose objects are Object3Ds under
 * `root`, moved from one pose buffer in wasm memory each step. Bad input throws a
 * ShardkitError with the Rust message; the world keeps working after it.
 */
export class World {
  private constructor();
  /** An empty world. */
  static create(options?: WorldOptions): Promise<World>;
  /** A named scene (SCENE_NAMES); `scripted: false` leaves out its scripted shots. */
  static scene(name: string, options?: { seed?: number; scripted?: boolean; materials?: WorldMaterials }): Promise<World>;
  /** Every object's Object3D (a Group named "KIND ID" of its meshes and decals). */
  readonly root: Group;
  readonly dt: number;
  readonly time: number;
  readonly objectCount: number;
  on<K extends keyof WorldEvents>(type: K, listener: (event: WorldEvents[K]) => void): () => void;
  off<K extends keyof WorldEvents>(type: K, listener: (event: WorldEvents[K]) => void): void;
  addStaticBox(options: { center: Point3Like; halfExtents: Point3Like; materials?: Pick<WorldMaterials, 'outside'> }): number;
  /** A destructible object: a closed geometry in its own frame. Returns its id. */
  add(geometry: BufferGeometry | MeshArrays, options?: Placement): number;
  /** Damage states: models (intact first) swap in as health falls past each threshold. */
  addDamageable(models: (BufferGeometry | MeshArrays)[], options?: Placement & { health?: number; thresholds?: ArrayLike<number> }): number;
  /** Swaps to fragments made ahead of time (in its frame) when it breaks. */
  addPrefractured(whole: BufferGeometry | MeshArrays, fragments: (BufferGeometry | MeshArrays)[], options?: Placement): number;
  /** A structure: fragments held by bonds that break under load. Returns the structure's id (its islands are objects of kind 'structure'). */
  addStructure(fragments: (BufferGeometry | MeshArrays)[], options?: Omit<StructureOptions, 'fracture' | 'materials'>): number;
  /** One object that becomes a structure at its first hard hit. Returns its object id. */
  addStructureOnHit(geometry: BufferGeometry | MeshArrays, options?: Omit<StructureOptions, 'bonds' | 'insideMaterialIndex'>): number;
  spawnProjectile(options: { origin: Point3Like; velocity: Point3Like; radius?: number; density?: number }): number;
  breakAt(id: number, point: Point3Like, impulse?: Point3Like): void;
  hit(id: number, point: Point3Like, impulse: Point3Like, force: number): void;
  addDecal(id: number, point: Point3Like, normal: Point3Like, style?: DecalStyle): boolean;
  remove(id: number): void;
  setVelocity(id: number, linvel: Point3Like, angvel?: Point3Like): void;
  get(id: number): Group | undefined;
  /** The world object id of `object` or its nearest ancestor that is one. */
  idOf(object: Object3D): number | undefined;
  ids(): number[];
  info(id: number): ObjectInfo;
  /** The structures' bonds that hold, as line segments (six numbers each: one end, then the other; world frame). */
  bondSegments(): Float32Array;
  /** 16 hex digits. */
  stateHash(): string;
  step(): StepReport;
  /** Steps as `seconds` of real time need, at most `maxSteps` (default 4). */
  advance(seconds: number, maxSteps?: number): StepReport[];
  dispose(): void;
}
