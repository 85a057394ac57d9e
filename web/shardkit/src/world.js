// The world layer: a destruction world (crates/shardkit-rapier, in the wasm) whose
// objects are three.js Object3Ds. `step()` runs one physics step in wasm, follows its
// events (objects added, removed, their meshes swapped, decals) and moves every Object3D
// from one pose buffer in wasm memory, read through typed-array views (no copy per body).
import '#load-wasm';
import * as wasm from '../wasm/shardkit_wasm.js';
import {
  BufferAttribute,
  BufferGeometry,
  Group,
  Mesh,
  MeshStandardMaterial,
  Quaternion,
} from 'three';
import { floats, meshArrays, unpack } from './arrays.js';
import { INSIDE_MATERIAL, ShardkitError, toShardkitError } from './errors.js';
import { geometryToArrays, packedToGeometries } from './geometry.js';
import { plainOptions } from './options.js';

/** The named scenes `World.scene` knows. */
export const SCENE_NAMES = Object.freeze(wasm.sceneNames());

const memory = wasm.wasmMemory();
const EVENTS = ['added', 'removed', 'meshchanged', 'decal'];
const LISTENED = new Set([...EVENTS, 'fracture', 'step']);
const IDENTITY = Float32Array.of(0, 0, 0, 1);

function call(f) {
  try {
    return f();
  } catch (e) {
    throw toShardkitError(e);
  }
}

function optionsError(message) {
  return new ShardkitError('OptionsError', message);
}

/** A vector as a Float32Array: from an array, a typed array or an { x, y, z } object. */
function vector(v, name, n = 3) {
  if (v !== null && typeof v === 'object' && !ArrayBuffer.isView(v) && !Array.isArray(v)) {
    if (typeof v.x === 'number') {
      return n === 3 ? Float32Array.of(v.x, v.y, v.z) : Float32Array.of(v.x, v.y, v.z, v.w);
    }
  } else if (Array.isArray(v) || (ArrayBuffer.isView(v) && !(v instanceof DataView) && !(v instanceof BigInt64Array) && !(v instanceof BigUint64Array))) {
    return Float32Array.from(v, Number);
  }
  const names = ['x', 'y', 'z', 'w'].slice(0, n).join(', ');
  throw optionsError(`${name} must be ${n} numbers, as [${names}] or { ${names} }`);
}

/** A rotation: a quaternion (array or { x, y, z, w }, as THREE.Quaternion) or a THREE.Euler. */
function rotation(r) {
  if (r === undefined || r === null) return IDENTITY;
  if (r.isEuler) return vector(new Quaternion().setFromEuler(r), 'rotation', 4);
  return vector(r, 'rotation', 4);
}

function number(x, name) {
  if (typeof x !== 'number') throw optionsError(`${name} must be a number, got ${typeof x}`);
  return x;
}

/** A world object id: the numbers `add*` return. */
function idOf(id) {
  return number(id, 'the object id');
}

const STRUCTURE_PLACEMENT_KEYS = ['position', 'rotation', 'quaternion', 'materials', 'weld', 'insideMaterialIndex'];

/**
 * The structure options that go to wasm (`material`, `anchors`, `anchorToStatics` and
 * `extra`), as plain data; a key of neither kind is refused.
 */
function structureOptions(options, name, extra) {
  const o = options ?? {};
  const known = ['material', 'anchors', 'anchorToStatics', ...extra];
  const out = {};
  for (const [k, v] of Object.entries(o)) {
    if (known.includes(k)) out[k] = v;
    else if (!STRUCTURE_PLACEMENT_KEYS.includes(k)) {
      throw optionsError(`unknown ${name} option "${k}" (known: ${[...STRUCTURE_PLACEMENT_KEYS, ...known].join(', ')})`);
    }
  }
  return plainOptions(out, `${name} options`);
}

/** The group material of a fragment's inside faces: `given`, or its largest group's. */
function insideIndexOfFragment(fragment, given) {
  if (given !== undefined) {
    if (!Number.isInteger(given) || given < 0) throw optionsError(`insideMaterialIndex must be an integer of 0 or more, got ${given}`);
    return given;
  }
  if (!fragment?.isBufferGeometry || !fragment.groups.length) return undefined;
  return Math.max(...fragment.groups.map((g) => g.materialIndex ?? 0));
}

/**
 * A wasm Solid from a BufferGeometry or MeshArrays, welded as `weld` says (undefined: the
 * default) and checked: throws MeshError, OptionsError or InvariantError.
 */
function wasmSolid(mesh, name, weld, insideIndex) {
  if (mesh === null || typeof mesh !== 'object') throw new ShardkitError('MeshError', `${name} must be a BufferGeometry or MeshArrays`);
  // Only the materials change below, and they are copied there: the other arrays are the
  // geometry's own.
  const a = meshArrays(mesh.isBufferGeometry ? geometryToArrays(mesh) : mesh);
  if (insideIndex !== undefined && a.materials) {
    // The group of a fragment's inside faces back to the core's inside material, so that
    // the world finds bonds where two fragments' inside faces meet.
    const m = Uint32Array.from(a.materials);
    for (let i = 0; i < m.length; i++) if (m[i] === insideIndex) m[i] = INSIDE_MATERIAL;
    a.materials = m;
  }
  const options = weld === undefined ? undefined : plainOptions({ weld }, 'the placement');
  return call(() => new wasm.Solid(a.positions, a.normals, a.uvs, a.indices, a.materials, options));
}

function plainReport(r) {
  try {
    const fractures = r.fractures.map((f) => {
      try {
        return {
          object: f.object,
          fragments: Array.from(f.fragments),
          tiny: f.tiny,
          massBefore: f.massBefore,
          massAfter: f.massAfter,
          fractureMs: f.fractureMs,
          colliderMs: f.colliderMs,
        };
      } finally {
        f.free();
      }
    });
    return {
      step: r.step,
      physicsMs: r.physicsMs,
      fractureMs: r.fractureMs,
      queued: r.queued,
      refused: r.refused,
      removed: r.removed,
      culledMass: r.culledMass,
      bodies: r.bodies,
      fragments: r.fragments,
      activeFragments: r.activeFragments,
      triangles: r.triangles,
      bonds: r.bonds,
      bondsBroken: r.bondsBroken,
      islands: r.islands,
      splits: r.splits,
      stressMs: r.stressMs,
      residual: r.residual,
      fractures,
    };
  } finally {
    r.free();
  }
}

function plainInfo(i) {
  try {
    return {
      id: i.id,
      kind: i.kind,
      depth: i.depth,
      mass: i.mass,
      sleeping: i.sleeping,
      health: i.health,
      model: i.model,
      meshes: i.meshes,
      triangles: i.triangles,
      decals: i.decals,
      position: Array.from(i.position),
      rotation: Array.from(i.rotation),
      linvel: Array.from(i.linvel),
      centerOfMass: Array.from(i.centerOfMass),
    };
  } finally {
    i.free();
  }
}

/** The default materials: created once per World, disposed with it. */
function defaultMaterials() {
  return {
    outside: new MeshStandardMaterial({ color: 0xd9d3c5, roughness: 0.6 }),
    inside: new MeshStandardMaterial({ color: 0xe0562b, roughness: 0.85 }),
    static: new MeshStandardMaterial({ color: 0x59606a, roughness: 1 }),
    projectile: new MeshStandardMaterial({ color: 0x30343a, metalness: 0.7, roughness: 0.35 }),
    decal: new MeshStandardMaterial({ color: 0x15171a, roughness: 1, polygonOffset: true, polygonOffsetFactor: -2, polygonOffsetUnits: -2 }),
  };
}

const MATERIAL_KEYS = ['outside', 'inside', 'static', 'projectile', 'decal'];

/** An object's material array: its outside material(s), then the inside one. */
function materialArray(outside, inside) {
  return [...(Array.isArray(outside) ? outside : [outside]), inside];
}

const TOKEN = Symbol('shardkit World');

/**
 * A destruction world whose objects are three.js Object3Ds under `root`. Create it with
 * `await World.create(options)` or `await World.scene(name, options)`; add objects; call
 * `step()` (or `advance(seconds)`) once a frame; `dispose()` when done.
 */
export class World {
  /** The Group holding every object's Object3D: add it to your scene. */
  root = new Group();
  #world;
  #objects = new Map();
  #listeners = new Map();
  #materials;
  #owned = [];
  #objectMaterials = new Map();
  #accumulator = 0;
  #views = { buffer: null, poses: 0, ids: 0, count: -1, poseView: null, idView: null };

  constructor(token, inner, materials) {
    if (token !== TOKEN) throw new TypeError('use World.create() or World.scene()');
    this.#world = inner;
    const defaults = defaultMaterials();
    for (const [k, m] of Object.entries(defaults)) {
      if (materials?.[k] === undefined) this.#owned.push(m);
    }
    this.#materials = { ...defaults, ...materials };
    this.root.name = 'shardkit world';
    this.#sync();
  }

  /**
   * An empty world. `options`: `{ gravity, dt, seed, budgets }` (see WorldOptions), and
   * `materials` for the Object3Ds (`{ outside, inside, static, projectile, decal }`).
   * Throws OptionsError for a bad option.
   */
  static async create(options = {}) {
    const { materials, ...rest } = options ?? {};
    checkMaterials(materials);
    const raw = plainOptions(rest, 'world options');
    return new World(TOKEN, call(() => new wasm.World(raw)), materials);
  }

  /**
   * The named scene `name` (one of SCENE_NAMES), fractures seeded by `seed` (default 0).
   * With `scripted` (default true) its scripted shots are fired; without, nothing
   * happens until you shoot or break something.
   */
  static async scene(name, { seed = 0, scripted = true, materials } = {}) {
    if (typeof name !== 'string') throw optionsError('the scene name must be a string');
    checkMaterials(materials);
    return new World(TOKEN, call(() => wasm.World.scene(name, number(seed, 'seed'), Boolean(scripted))), materials);
  }

  #inner() {
    if (!this.#world) throw new Error('shardkit: this World was disposed');
    return this.#world;
  }

  /** Seconds per step. */
  get dt() {
    return this.#inner().dt;
  }

  /** Seconds simulated so far. */
  get time() {
    return this.#inner().time;
  }

  /** How many objects the world holds. */
  get objectCount() {
    return this.#inner().objectCount;
  }

  /** Listens to `added`, `removed`, `meshchanged`, `decal`, `fracture` or `step`; returns a function that stops. */
  on(type, listener) {
    if (!LISTENED.has(type)) throw optionsError(`unknown event "${type}" (known: ${[...LISTENED].join(', ')})`);
    if (typeof listener !== 'function') throw optionsError('the listener must be a function');
    if (!this.#listeners.has(type)) this.#listeners.set(type, new Set());
    this.#listeners.get(type).add(listener);
    return () => this.off(type, listener);
  }

  off(type, listener) {
    this.#listeners.get(type)?.delete(listener);
  }

  #emit(type, event) {
    for (const l of this.#listeners.get(type) ?? []) l(event);
  }

  #placement(options, name) {
    const o = options ?? {};
    if (typeof o !== 'object') throw optionsError(`${name} options must be an object`);
    checkMaterials(o.materials);
    const motion = o.motion ?? 'dynamic';
    if (typeof motion !== 'string') throw optionsError('motion must be "dynamic" or "fixed"');
    return [vector(o.position ?? [0, 0, 0], 'position'), rotation(o.rotation ?? o.quaternion), motion];
  }

  #added(id, materials) {
    if (materials) this.#objectMaterials.set(id, materials);
    this.#sync();
    return id;
  }

  /** Adds a fixed box (`center`, `halfExtents`) that never breaks; returns its id. */
  addStaticBox({ center, halfExtents, materials } = {}) {
    checkMaterials(materials);
    const c = vector(center, 'center');
    const h = vector(halfExtents, 'halfExtents');
    return this.#added(call(() => this.#inner().addStaticBox(c, h)), materials);
  }

  /**
   * Adds a destructible object: `geometry` (a closed BufferGeometry or MeshArrays, in its
   * own frame) at `position`, `rotation` (quaternion or Euler), `motion` ('dynamic' or
   * 'fixed' until it breaks), with `material` (MaterialOptions) and, optionally, its own
   * `materials` ({ outside, inside }) that its fragments inherit. It is welded first as
   * `weld` says (`prepare`'s option: true by default, false, or a tolerance). Returns its
   * id.
   */
  add(geometry, options = {}) {
    const [p, q, motion] = this.#placement(options, 'add');
    const material = plainOptions(options.material, 'material');
    const solid = wasmSolid(geometry, 'the geometry', options.weld);
    try {
      return this.#added(call(() => this.#inner().addDestructible(solid, p, q, motion, material)), options.materials);
    } finally {
      solid.free();
    }
  }

  /**
   * Adds an object with damage states: `models` (geometries, intact first) swap in as its
   * `health` (default: the number of models) falls past each of `thresholds` (default:
   * health − 1, health − 2, …); at 0 it breaks by `material`. Returns its id.
   */
  addDamageable(models, options = {}) {
    if (!Array.isArray(models) || models.length === 0) throw optionsError('models must be a non-empty array of geometries');
    const [p, q, motion] = this.#placement(options, 'addDamageable');
    const health = number(options.health ?? models.length, 'health');
    const thresholds = floats(options.thresholds ?? models.slice(1).map((_, i) => health - i - 1), 'thresholds', true);
    const material = plainOptions(options.material, 'material');
    const solids = [];
    try {
      for (const [i, m] of models.entries()) solids.push(wasmSolid(m, `models[${i}]`, options.weld));
    } catch (e) {
      for (const s of solids) s.free();
      throw e;
    }
    // The solids move into the world (freed by it, even when the call throws).
    return this.#added(call(() => this.#inner().addDamageable(solids, health, thresholds, p, q, motion, material)), options.materials);
  }

  /**
   * Adds an object (`whole`) that swaps to `fragments` (geometries made ahead of time, in
   * its frame) when it breaks. Returns its id.
   */
  addPrefractured(whole, fragments, options = {}) {
    if (!Array.isArray(fragments) || fragments.length === 0) throw optionsError('fragments must be a non-empty array of geometries');
    const [p, q, motion] = this.#placement(options, 'addPrefractured');
    const material = plainOptions(options.material, 'material');
    const solid = wasmSolid(whole, 'the whole geometry', options.weld);
    const parts = [];
    try {
      for (const [i, f] of fragments.entries()) parts.push(wasmSolid(f, `fragments[${i}]`, options.weld));
      return this.#added(call(() => this.#inner().addPrefractured(solid, parts, p, q, motion, material)), options.materials);
    } catch (e) {
      if (parts.length < fragments.length) for (const s of parts) s.free();
      throw e;
    } finally {
      solid.free();
    }
  }

  /**
   * Adds a structure: `fragments` (geometries in its frame that touch along shared inside
   * faces, as `fracture` makes them) held together by bonds where their inside faces
   * (the group `insideMaterialIndex`; default: each geometry's largest group material)
   * meet, or by the `bonds` given. Options: `position`, `rotation`, `material`
   * (StructureMaterialOptions), `anchors` (volumes in its frame that hold the fragments
   * reaching into them), `anchorToStatics` (default true: static boxes it touches hold
   * it), `weld`. Each island of bonded fragments is one object of kind 'structure',
   * fixed while anchored; islands split as bonds break under load or impacts. Returns the
   * structure's id (not an object id).
   */
  addStructure(fragments, options = {}) {
    if (!Array.isArray(fragments) || fragments.length === 0) throw optionsError('fragments must be a non-empty array of geometries');
    const [p, q] = this.#placement(options, 'addStructure');
    const rest = structureOptions(options, 'addStructure', ['bonds']);
    const solids = [];
    try {
      for (const [i, f] of fragments.entries()) {
        solids.push(wasmSolid(f, `fragments[${i}]`, options.weld, insideIndexOfFragment(f, options.insideMaterialIndex)));
      }
    } catch (e) {
      for (const s of solids) s.free();
      throw e;
    }
    // The solids move into the world (freed by it, even when the call throws).
    const id = call(() => this.#inner().addStructure(solids, p, q, rest));
    this.#sync();
    return id;
  }

  /**
   * Adds `geometry` as one object (kind 'structure') that becomes a structure at its first
   * hit of at least `material.impactStrength`: broken then by `fracture` (`fracture()`'s
   * options), its fragments bonded where they meet. Options as `addStructure`'s, with
   * `fracture` instead of `bonds`. Returns the object's id.
   */
  addStructureOnHit(geometry, options = {}) {
    const [p, q] = this.#placement(options, 'addStructureOnHit');
    const rest = structureOptions(options, 'addStructureOnHit', ['fracture']);
    const solid = wasmSolid(geometry, 'the geometry', options.weld);
    try {
      return this.#added(call(() => this.#inner().addStructureOnHit(solid, p, q, rest)), options.materials);
    } finally {
      solid.free();
    }
  }

  /** Fires a ball (CCD) from `origin` at `velocity`; returns its id. */
  spawnProjectile({ origin, velocity, radius = 0.1, density = 7800 } = {}) {
    const o = vector(origin, 'origin');
    const v = vector(velocity, 'velocity');
    return this.#added(call(() => this.#inner().spawnProjectile(o, v, number(radius, 'radius'), number(density, 'density'))));
  }

  /** Breaks object `id` at `point` (world frame) at the next step, or takes one unit of its health. */
  breakAt(id, point, impulse = [0, 0, 0]) {
    const p = vector(point, 'point');
    const j = vector(impulse, 'impulse');
    call(() => this.#inner().breakAt(idOf(id), p, j));
  }

  /** Hits object `id` at `point` with `impulse` and contact force `force`, as a contact would. */
  hit(id, point, impulse, force) {
    const p = vector(point, 'point');
    const j = vector(impulse, 'impulse');
    call(() => this.#inner().hit(idOf(id), p, j, number(force, 'force')));
  }

  /** Leaves a decal on object `id` at `point` facing `normal`; returns whether it hit its surface. */
  addDecal(id, point, normal, style) {
    const p = vector(point, 'point');
    const n = vector(normal, 'normal');
    const s = plainOptions(style, 'the decal style');
    const hit = call(() => this.#inner().addDecal(idOf(id), p, n, s));
    this.#sync();
    return hit;
  }

  /** Removes object `id`. */
  remove(id) {
    call(() => this.#inner().remove(idOf(id)));
    this.#sync();
  }

  /** Sets object `id`'s linear and angular velocity. */
  setVelocity(id, linvel, angvel = [0, 0, 0]) {
    const v = vector(linvel, 'linvel');
    const w = vector(angvel, 'angvel');
    call(() => this.#inner().setVelocity(idOf(id), v, w));
  }

  /** The Object3D of object `id` (a Group of its meshes and decals), or undefined. */
  get(id) {
    return this.#objects.get(id);
  }

  /** The id of the world object that `object3d` (or one of its ancestors) is, or undefined. */
  idOf(object3d) {
    for (let o = object3d; o; o = o.parent) {
      const id = o.userData?.shardkit?.world === this ? o.userData.shardkit.id : undefined;
      if (id !== undefined) return id;
    }
    return undefined;
  }

  /** Every object's id, in id order. */
  ids() {
    return Array.from(this.#inner().objectIds());
  }

  /** Object `id`'s kind, depth, mass, pose, velocity, damage, mesh and decal counts. */
  info(id) {
    return plainInfo(call(() => this.#inner().objectInfo(idOf(id))));
  }

  /** A hash of every object's id, kind, pose and velocities, as 16 hex digits. */
  /**
   * The structures' bonds that hold, as line segments (a Float32Array of six numbers per
   * bond: one end, then the other, world frame), for drawing.
   */
  bondSegments() {
    return this.#inner().bondSegments();
  }

  stateHash() {
    return this.#inner().stateHash().toString(16).padStart(16, '0');
  }

  /**
   * One physics step (`dt` seconds): fractures within the budgets, the Object3Ds added,
   * removed and moved. Returns the step's report (StepReport).
   */
  step() {
    const report = plainReport(this.#inner().step());
    for (const f of report.fractures) {
      const own = this.#objectMaterials.get(f.object);
      if (own) for (const id of f.fragments) this.#objectMaterials.set(id, own);
    }
    this.#sync();
    for (const f of report.fractures) this.#emit('fracture', f);
    this.#emit('step', report);
    return report;
  }

  /**
   * Steps as often as `seconds` of real time need (carrying the remainder), at most
   * `maxSteps` times (the rest is dropped, so a slow frame slows the simulation rather
   * than piling up). Returns the steps' reports.
   */
  advance(seconds, maxSteps = 4) {
    this.#accumulator += Math.max(0, Math.min(number(seconds, 'seconds'), 1));
    const dt = this.dt;
    const reports = [];
    while (this.#accumulator >= dt && reports.length < maxSteps) {
      this.#accumulator -= dt;
      reports.push(this.step());
    }
    if (reports.length === maxSteps) this.#accumulator = Math.min(this.#accumulator, dt);
    return reports;
  }

  /** Follows the world's events, then moves every Object3D from the pose buffer. */
  #sync() {
    const world = this.#inner();
    const events = world.drainEvents();
    // An object removed later in the same batch (a damaged model swapped, then broken in
    // one step) is gone from the world already: only its removal is followed.
    const removedAt = new Map();
    for (let i = 0; i < events.length; i += 2) if (EVENTS[events[i]] === 'removed') removedAt.set(events[i + 1], i);
    for (let i = 0; i < events.length; i += 2) {
      const type = EVENTS[events[i]];
      const id = events[i + 1];
      if (type !== 'removed' && removedAt.get(id) > i) continue;
      if (type === 'added') this.#create(id);
      else if (type === 'removed') this.#destroy(id);
      else if (type === 'meshchanged') this.#rebuild(id);
      else this.#decals(id);
    }
    this.#poses();
  }

  #poses() {
    const world = this.#inner();
    const n = world.writePoses();
    const v = this.#views;
    const posesAt = world.posesPointer;
    const idsAt = world.idsPointer;
    if (v.buffer !== memory.buffer || v.poses !== posesAt || v.ids !== idsAt || v.count !== n) {
      // The buffers moved, or the memory grew (which detaches the old views): new views.
      v.buffer = memory.buffer;
      v.poses = posesAt;
      v.ids = idsAt;
      v.count = n;
      v.poseView = new Float32Array(v.buffer, posesAt, 7 * n);
      v.idView = new BigUint64Array(v.buffer, idsAt, n);
    }
    const p = v.poseView;
    const ids = v.idView;
    for (let i = 0; i < n; i++) {
      const o = this.#objects.get(Number(ids[i]));
      if (!o) continue;
      const k = 7 * i;
      o.position.set(p[k], p[k + 1], p[k + 2]);
      o.quaternion.set(p[k + 3], p[k + 4], p[k + 5], p[k + 6]);
    }
  }

  #materialsOf(id, kind) {
    const own = this.#objectMaterials.get(id);
    const m = this.#materials;
    if (kind === 'projectile') return materialArray(own?.outside ?? m.projectile, own?.inside ?? m.inside);
    if (kind === 'static') return materialArray(own?.outside ?? m.static, own?.inside ?? m.inside);
    return materialArray(own?.outside ?? m.outside, own?.inside ?? m.inside);
  }

  /** The object's meshes as Mesh children of `group` (replacing the old ones). */
  #fill(group, id, kind) {
    for (const c of group.children.filter((c) => c.name === 'mesh')) {
      c.geometry.dispose();
      group.remove(c);
    }
    const materials = this.#materialsOf(id, kind);
    const packed = unpack(this.#inner().objectMeshes(id));
    const inside = materials.length - 1;
    for (const g of packedToGeometries(packed, inside)) {
      // Outside groups beyond the outside materials given take the last one.
      for (const group of g.groups) if (group.materialIndex > inside) group.materialIndex = Math.max(0, inside - 1);
      const mesh = new Mesh(g, materials);
      mesh.name = 'mesh';
      group.add(mesh);
    }
  }

  #create(id) {
    const info = plainInfo(this.#inner().objectInfo(id));
    const group = new Group();
    group.name = `${info.kind} ${id}`;
    group.userData.shardkit = { world: this, id, kind: info.kind, depth: info.depth };
    this.#fill(group, id, info.kind);
    this.#objects.set(id, group);
    this.root.add(group);
    this.#emit('added', { id, kind: info.kind, depth: info.depth, object: group });
  }

  #destroy(id) {
    const group = this.#objects.get(id);
    this.#objects.delete(id);
    this.#objectMaterials.delete(id);
    if (!group) return;
    group.removeFromParent();
    for (const c of group.children) c.geometry?.dispose();
    this.#emit('removed', { id, object: group });
  }

  #rebuild(id) {
    const group = this.#objects.get(id);
    if (!group) return;
    this.#fill(group, id, group.userData.shardkit.kind);
    this.#decals(id);
    const { model, health } = this.info(id);
    this.#emit('meshchanged', { id, object: group, model, health });
  }

  #decals(id) {
    const group = this.#objects.get(id);
    if (!group) return;
    const old = group.getObjectByName('decals');
    if (old) {
      old.geometry.dispose();
      group.remove(old);
    }
    const d = this.#inner().objectDecals(id);
    let count;
    const g = new BufferGeometry();
    try {
      count = d.count;
      g.setAttribute('position', new BufferAttribute(d.takePositions(), 3));
      g.setAttribute('normal', new BufferAttribute(d.takeNormals(), 3));
      g.setAttribute('uv', new BufferAttribute(d.takeUvs(), 2));
      g.setIndex(new BufferAttribute(d.takeIndices(), 1));
    } finally {
      d.free();
    }
    if (g.index.count > 0) {
      const mesh = new Mesh(g, this.#materials.decal);
      mesh.name = 'decals';
      mesh.renderOrder = 1;
      group.add(mesh);
    } else {
      g.dispose();
    }
    this.#emit('decal', { id, object: group, decals: count });
  }

  /** Frees the wasm world, the geometries, and the materials the World made itself. */
  dispose() {
    if (!this.#world) return;
    for (const group of this.#objects.values()) for (const c of group.children) c.geometry?.dispose();
    this.#objects.clear();
    this.root.clear();
    for (const m of this.#owned) m.dispose();
    this.#world.free();
    this.#world = undefined;
  }
}

function checkMaterials(materials) {
  if (materials === undefined) return;
  if (materials === null || typeof materials !== 'object') throw optionsError('materials must be an object');
  for (const k of Object.keys(materials)) {
    if (!MATERIAL_KEYS.includes(k)) throw optionsError(`unknown material "${k}" (known: ${MATERIAL_KEYS.join(', ')})`);
  }
}
