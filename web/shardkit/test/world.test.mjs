// The world layer in Node: named scenes stepped with finite poses, fragments as Object3Ds
// after an impact, Object3Ds following the pose buffer (also after wasm memory grows),
// determinism, damage states, pre-fractured swaps, decals, structures (addStructure,
// addStructureOnHit), and bad input throwing the Rust message with the world still
// working after it.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Quaternion, Vector3 } from 'three';
import { SCENE_NAMES, ShardkitError, World, builtin, cutBelow, fracture, fragmentInfo, inspect } from '../src/index.js';
import { wasmMemory } from '../wasm/shardkit_wasm.js';
import { random } from './helpers.mjs';

/** Every Object3D's pose is finite; returns how many there are. */
function assertFinite(world) {
  for (const o of world.root.children) {
    for (const x of [...o.position.toArray(), ...o.quaternion.toArray()]) {
      assert.ok(Number.isFinite(x), `${o.name}: ${o.position.toArray()} ${o.quaternion.toArray()}`);
    }
  }
  return world.root.children.length;
}

/** Asserts that each Object3D stands where the world says its object is. */
function assertPosesMatch(world) {
  assert.equal(world.root.children.length, world.objectCount, 'one Object3D per object');
  for (const id of world.ids()) {
    const o = world.get(id);
    assert.ok(o, `object ${id} has an Object3D`);
    assert.equal(world.idOf(o.children[0]), id);
    const info = world.info(id);
    assert.deepEqual(o.position.toArray(), info.position.map(Math.fround), `object ${id}'s position`);
    assert.deepEqual(o.quaternion.toArray(), info.rotation.map(Math.fround), `object ${id}'s rotation`);
  }
}

test('every named scene runs 120 steps in Node with finite poses', async () => {
  assert.deepEqual([...SCENE_NAMES], ['bunny-drop', 'wall-shot', 'glass-pane', 'tower', 'stress', 'wall-collapse', 'bridge', 'house', 'glass-frame']);
  for (const name of SCENE_NAMES) {
    const world = await World.scene(name, { seed: 1 });
    try {
      for (let i = 0; i < 120; i++) world.step();
      assert.ok(assertFinite(world) > 1, name);
      assertPosesMatch(world);
    } finally {
      world.dispose();
    }
  }
});

test('a shot breaks the wall: fragments appear as Object3Ds with inside faces', async () => {
  const world = await World.scene('wall-shot', { seed: 2 });
  const added = [];
  const removed = [];
  const fractures = [];
  world.on('added', (e) => added.push(e));
  world.on('removed', (e) => removed.push(e.id));
  world.on('fracture', (f) => fractures.push(f));
  const wall = world.ids().find((id) => world.info(id).kind === 'destructible');
  assert.ok(wall, 'the wall');
  let before = 0;
  for (let i = 0; i < 60; i++) {
    const r = world.step();
    if (i === 5) before = r.fragments;
  }
  assert.equal(before, 0, 'nothing broke before the shot');
  assert.ok(fractures.length >= 1, 'the wall broke');
  assert.equal(fractures[0].object, wall);
  assert.ok(removed.includes(wall));
  assert.equal(world.get(wall), undefined, 'its Object3D is gone');
  const fragments = added.filter((e) => e.kind === 'fragment');
  assert.ok(fragments.length >= 10, `${fragments.length} fragments`);
  for (const e of fragments.slice(0, 10)) {
    assert.equal(e.depth, 1);
    assert.ok(fractures[0].fragments.includes(e.id));
    const mesh = e.object.children.find((c) => c.name === 'mesh');
    const groups = mesh.geometry.groups.map((g) => g.materialIndex);
    assert.ok(groups.includes(1), `fragment ${e.id} has inside faces (groups ${groups})`);
    assert.equal(mesh.material.length, 2);
    assert.ok(inspect(mesh.geometry).closed, `fragment ${e.id} is closed`);
  }
  assert.ok(fractures[0].fractureMs > 0 && fractures[0].massAfter > 0);
  assertPosesMatch(world);
  world.dispose();
});

test('an unscripted scene waits; breakAt breaks it at the next step', async () => {
  const world = await World.scene('glass-pane', { seed: 3, scripted: false });
  for (let i = 0; i < 30; i++) assert.equal(world.step().fractures.length, 0);
  const pane = world.ids().find((id) => world.info(id).kind === 'destructible');
  world.breakAt(pane, new Vector3(0.2, 1.3, 0), [0, 0, -10]);
  const r = world.step();
  assert.equal(r.fractures.length, 1);
  assert.ok(r.fragments > 10, `${r.fragments} glass fragments`);
  world.dispose();
});

test('the same seed gives the same stateHash; another seed another', async () => {
  async function run(seed) {
    const world = await World.scene('tower', { seed });
    for (let i = 0; i < 100; i++) world.step();
    const hash = world.stateHash();
    world.dispose();
    return hash;
  }
  const a = await run(7);
  assert.match(a, /^[0-9a-f]{16}$/);
  assert.equal(await run(7), a);
  assert.notEqual(await run(8), a);
});

test('fragmentsCollide: false gives another world than the default, and the same each run', async () => {
  async function run(options) {
    const world = await World.create({ seed: 3, ...options });
    world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [20, 0.5, 20] });
    const cube = world.add(builtin('cube'), { position: [0, 1, 0], motion: 'fixed', material: { method: 'planar', pieces: 12, strength: 1e9 } });
    world.breakAt(cube, [0, 1, 0]);
    for (let i = 0; i < 90; i++) world.step();
    const hash = world.stateHash();
    world.dispose();
    return hash;
  }
  const apart = await run({ fragmentsCollide: false });
  assert.equal(await run({ fragmentsCollide: false }), apart);
  assert.notEqual(await run({ fragmentsCollide: true }), apart);
  assert.equal(await run({}), await run({ fragmentsCollide: true }));
});

test('Object3Ds follow the pose buffer, also after wasm memory grows', async () => {
  const world = await World.create({ seed: 1, budgets: { maxFragments: 2000, removeAfterSleep: false, tiny: 'keep' } });
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [20, 0.5, 20] });
  const sphere = builtin('sphere');
  const ids = [];
  for (let i = 0; i < 6; i++) {
    ids.push(world.add(sphere, { position: [i - 3, 2 + i * 0.2, 0], rotation: new Quaternion().setFromAxisAngle(new Vector3(0, 1, 0), i), material: { strength: 1e9 } }));
  }
  for (let i = 0; i < 20; i++) world.step();
  assertPosesMatch(world);
  const o = world.get(ids[0]);
  assert.ok(o.position.y < 2, 'it falls');
  // Grow the memory: a big fracture far away, then more steps.
  const bytes = wasmMemory().buffer.byteLength;
  const bunny = builtin('bunny');
  const far = world.add(bunny, { position: [10, 0.5, 10], motion: 'fixed', material: { method: 'planar', pieces: 300, strength: 1 } });
  world.breakAt(far, [10, 0.6, 10]);
  for (let i = 0; i < 10; i++) world.step();
  assert.ok(world.step().fragments >= 300);
  assert.ok(wasmMemory().buffer.byteLength > bytes, 'the memory grew');
  assertPosesMatch(world);
  world.dispose();
});

test('damage states swap models (made by cutBelow), then the object breaks', async () => {
  const world = await World.create();
  const cube = builtin('cube');
  const chipped = cutBelow(cube, [0.3, 0.3, 0.3], [1, 1, 1]);
  const broken = cutBelow(chipped, [-0.3, 0.3, -0.3], [-1, 1, -1]);
  assert.ok(inspect(chipped).volume < inspect(cube).volume);
  assert.ok(inspect(broken).volume < inspect(chipped).volume);
  assert.ok(chipped.groups.some((g) => g.materialIndex === 1), 'the cut face is inside material');
  const id = world.addDamageable([cube, chipped, broken], { health: 3, thresholds: [2, 1], motion: 'fixed', material: { strength: 1000, method: 'planar', pieces: 6 } });
  const changes = [];
  world.on('meshchanged', (e) => changes.push(e.model));
  const triangles = () => world.get(id).children[0].geometry.index.count / 3;
  const t0 = triangles();
  world.breakAt(id, [0, 0.5, 0]);
  world.step();
  assert.deepEqual(changes, [1]);
  assert.notEqual(triangles(), t0, 'the model swapped');
  world.breakAt(id, [0, 0.5, 0]);
  world.step();
  assert.deepEqual(changes, [1, 2]);
  world.breakAt(id, [0, 0.5, 0]);
  const r = world.step();
  assert.equal(r.fractures.length, 1);
  assert.ok(r.fragments >= 6);
  world.dispose();
});

test('a pre-fractured object swaps to the given fragments', async () => {
  const world = await World.create();
  const torus = builtin('torus');
  const pieces = fracture(torus, { fractureMethod: 'voronoi', fragmentCount: 12, seed: 4 });
  const id = world.addPrefractured(torus, pieces, { position: [0, 1, 0] });
  world.breakAt(id, [0, 1, 0]);
  const r = world.step();
  assert.equal(r.fractures[0].fragments.length, pieces.length);
  const volumes = r.fractures[0].fragments.map((f) => inspect(world.get(f).children[0].geometry).volume).sort();
  const want = pieces.map((g) => fragmentInfo(g).volume).sort();
  for (let i = 0; i < want.length; i++) assert.ok(Math.abs(volumes[i] - want[i]) < 1e-5, `${volumes[i]} vs ${want[i]}`);
  world.dispose();
});

/** A 2 × 1 × 0.25 slab broken into `pieces` planar pieces, as geometries. */
function slabPieces(pieces) {
  const slab = builtin('cube');
  slab.scale(2, 1, 0.25);
  return fracture(slab, { fractureMethod: 'planar', fragmentCount: pieces, seed: 3 });
}

test('addStructure: fragments bonded where their inside faces meet stand on the floor, and a hard shot breaks bonds', async () => {
  const world = await World.create();
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [5, 0.5, 5] });
  const pieces = slabPieces(12);
  const added = [];
  world.on('added', (e) => added.push(e));
  const id = world.addStructure(pieces, { position: [0, 0.5, 0] });
  assert.ok(Number.isInteger(id) && id >= 1);
  assert.ok(added.length >= 1 && added.every((e) => e.kind === 'structure'), 'its islands are structure objects');
  let r = world.step();
  assert.ok(r.bonds > pieces.length - 1, `${r.bonds} bonds hold`);
  assert.equal(r.bondsBroken, 0);
  assert.equal(world.bondSegments().length, 6 * r.bonds);
  const heights = () => world.ids().filter((o) => world.info(o).kind === 'structure').map((o) => world.info(o).position[1]);
  const before = heights();
  for (let i = 0; i < 60; i++) r = world.step();
  assert.equal(r.bondsBroken, 0, 'it stands under its own weight');
  const after = heights();
  for (let i = 0; i < before.length; i++) assert.ok(Math.abs(after[i] - before[i]) < 1e-3, `no creep: ${before[i]} to ${after[i]}`);
  world.spawnProjectile({ origin: [0, 0.4, 3], velocity: [0, 0, -60], radius: 0.2 });
  let broken = 0;
  for (let i = 0; i < 120; i++) broken = world.step().bondsBroken;
  assert.ok(broken > 0, 'the shot broke bonds');
  assertFinite(world);
  assertPosesMatch(world);
  world.dispose();
});

test('addStructure: no bond between fragments that do not touch; anchors hold a part in the air', async () => {
  const world = await World.create({ gravity: [0, -9.81, 0] });
  const [a, b] = [builtin('cube'), builtin('cube')];
  b.translate(3, 0, 0);
  world.addStructure([a, b], { position: [0, 5, 0], anchors: [{ box: { min: [-1, -1, -1], max: [1, 1, 1] } }] });
  const r = world.step();
  assert.equal(r.bonds, 1, 'one anchor bond, no bond between the cubes');
  for (let i = 0; i < 30; i++) world.step();
  const ys = world.ids().map((o) => world.info(o).position[1]).sort((x, y) => x - y);
  assert.equal(ys.length, 2);
  assert.ok(ys[0] < 4.5, `the free cube falls: ${ys[0]}`);
  assert.ok(Math.abs(ys[1] - 5) < 1e-6, `the anchored cube stays: ${ys[1]}`);
  world.dispose();
});

test('addStructureOnHit: one object until a hard hit, then bonded fragments', async () => {
  const world = await World.create();
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [5, 0.5, 5] });
  const wall = builtin('cube');
  wall.scale(2, 1, 0.25);
  const id = world.addStructureOnHit(wall, {
    position: [0, 0.5, 0],
    fracture: { fractureMethod: 'voronoi', fragmentCount: 20, seed: 2 },
    material: { impactStrength: 1e3 },
  });
  assert.equal(world.info(id).kind, 'structure');
  for (let i = 0; i < 10; i++) assert.equal(world.step().bonds, 0, 'whole: no bonds yet');
  assert.equal(world.objectCount, 2);
  world.spawnProjectile({ origin: [0, 0.5, 3], velocity: [0, 0, -40], radius: 0.15 });
  let r;
  for (let i = 0; i < 30; i++) r = world.step();
  assert.ok(world.get(id) === undefined, 'the whole object is gone');
  assert.ok(r.bonds + r.bondsBroken > 20, `bonds: ${r.bonds} hold, ${r.bondsBroken} broken`);
  assertFinite(world);
  world.dispose();
});

test('structure options are checked and named', async () => {
  const world = await World.create();
  const pieces = slabPieces(4);
  const cube = builtin('cube');
  throwsShardkit(() => world.addStructure([], {}), 'OptionsError', 'fragments must be a non-empty array of geometries');
  throwsShardkit(() => world.addStructure(pieces, { motion: 'fixed' }), 'OptionsError', /^unknown addStructure option "motion"/);
  throwsShardkit(() => world.addStructure(pieces, { material: { densty: 1 } }), 'OptionsError', /^unknown option "densty"/);
  throwsShardkit(() => world.addStructure(pieces, { material: { tension: { elastic: 5, fatal: 4 } } }), 'OptionsError', /tension.fatal/);
  throwsShardkit(() => world.addStructure(pieces, { anchors: [{ below: { point: [0, 0, 0], normal: [0, 0, 0] } }] }), 'OptionsError', /^anchors\[0\].below/);
  throwsShardkit(() => world.addStructure(pieces, { bonds: [{ pieces: [0, 9], area: 1, centroid: [0, 0, 0], normal: [1, 0, 0] }] }), 'OptionsError', /^bonds\[0\].pieces\[1\]/);
  throwsShardkit(() => world.addStructure(pieces, { bonds: [{ pieces: [0, 1], area: -1, centroid: [0, 0, 0], normal: [1, 0, 0] }] }), 'OptionsError', /^the structure's bonds: bond 0 has a non-positive/);
  throwsShardkit(() => world.addStructureOnHit(cube, { fracture: { fractureMethod: 'shatter' } }), 'OptionsError', /shatter/);
  throwsShardkit(() => world.addStructureOnHit(cube, { bonds: [] }), 'OptionsError', /^unknown addStructureOnHit option "bonds"/);
  // Still working.
  world.addStructure(pieces, { anchors: [{ below: { point: [0, -0.4, 0], normal: [0, 1, 0] } }] });
  assert.ok(world.step().bonds > 3);
  world.dispose();
});

test('decals appear on the object where they are placed', async () => {
  const world = await World.create();
  const wall = world.add(builtin('cube'), { position: [0, 1, 0], motion: 'fixed', material: { strength: 1e6, decals: { size: 0.3, maxPerObject: 2 } } });
  const seen = [];
  world.on('decal', (e) => seen.push(e.decals));
  assert.equal(world.addDecal(wall, [0, 1, 0.5], [0, 0, 1]), true);
  assert.equal(world.addDecal(wall, [0.2, 1.2, 0.5], [0, 0, 1]), true);
  assert.equal(world.addDecal(wall, [0.0, 0.8, 0.5], [0, 0, 1]), true);
  assert.equal(world.addDecal(wall, [5, 5, 5], [0, 0, 1]), false, 'nothing there');
  assert.deepEqual(seen, [1, 2, 2]);
  const decals = world.get(wall).getObjectByName('decals');
  assert.ok(decals.geometry.index.count >= 6);
  assert.equal(world.info(wall).decals, 2);
  world.dispose();
});

/** Asserts that `f` throws a ShardkitError named `name` whose message matches. */
function throwsShardkit(f, name, message) {
  assert.throws(f, (e) => {
    assert.ok(e instanceof ShardkitError, `not a ShardkitError: ${e?.constructor?.name}: ${e?.message}`);
    assert.equal(e.name, name);
    if (message instanceof RegExp) assert.match(e.message, message);
    else assert.equal(e.message, message);
    return true;
  });
}

test('bad input throws the Rust message, and the world keeps working', async () => {
  await assert.rejects(World.create({ dt: 0 }), (e) => e.name === 'OptionsError' && /^dt must be more than 0/.test(e.message));
  await assert.rejects(World.create({ gravty: [0, 0, 0] }), (e) => e.name === 'OptionsError' && /^unknown option "gravty"/.test(e.message));
  await assert.rejects(World.create({ fragmentsCollide: 'no' }), (e) => e.name === 'OptionsError' && /^fragmentsCollide must be a boolean/.test(e.message));
  await assert.rejects(World.scene('bunny-jump'), (e) => e.name === 'OptionsError' && /^unknown scene "bunny-jump" \(known: bunny-drop/.test(e.message));
  const world = await World.scene('tower', { seed: 1, scripted: false });
  const box = world.ids().find((id) => world.info(id).kind === 'destructible');
  const cube = builtin('cube');
  throwsShardkit(() => world.breakAt(999, [0, 0, 0]), 'WorldError', 'no object has id 999');
  throwsShardkit(() => world.breakAt(1.5, [0, 0, 0]), 'OptionsError', 'an object id must be a positive integer, got 1.5');
  throwsShardkit(() => world.breakAt(box, [0, NaN, 0]), 'OptionsError', 'point[1] must be finite and within ±100000, got NaN');
  throwsShardkit(() => world.breakAt(box, [0, 0]), 'OptionsError', 'point must hold 3 numbers, got 2');
  throwsShardkit(() => world.breakAt(box, 'here'), 'OptionsError', /^point must be 3 numbers/);
  throwsShardkit(() => world.add(cube, { material: { method: 'shatter' } }), 'OptionsError', /got "shatter"$/);
  throwsShardkit(() => world.add(cube, { material: { densty: 1 } }), 'OptionsError', /^unknown option "densty"/);
  throwsShardkit(() => world.add(cube, { motion: 'floating' }), 'OptionsError', 'motion must be "dynamic" or "fixed", got "floating"');
  throwsShardkit(() => world.add(cube, { rotation: [0, 0, 0, 0] }), 'OptionsError', 'rotation must be a rotation quaternion (x, y, z, w), not zero');
  throwsShardkit(() => world.add(cube, { position: [1e30, 0, 0] }), 'OptionsError', /^position\[0\] must be finite and within/);
  throwsShardkit(() => world.add(cube, { material: { strength: () => 1 } }), 'OptionsError', /^material may hold only/);
  const open = { positions: cube.getAttribute('position').array, indices: cube.index.array.slice(0, cube.index.count - 3) };
  throwsShardkit(() => world.add(open), 'InvariantError', /the mesh is open$/);
  throwsShardkit(() => world.spawnProjectile({ origin: [0, 1, 5], velocity: [0, 0, -1e9] }), 'OptionsError', /^velocity\[2\] must be finite and within ±10000/);
  throwsShardkit(() => world.addDamageable([cube, cube], { thresholds: [1, 0.5] }), 'OptionsError', 'invalid option: damage states need one threshold fewer than models');
  throwsShardkit(() => world.addPrefractured(cube, [cube], { material: { method: 'planar' } }), 'OptionsError', /method must be "prefractured" or absent/);
  throwsShardkit(() => world.on('boom', () => {}), 'OptionsError', /^unknown event "boom"/);
  // Still working: an object added, shot and broken.
  const count = world.objectCount;
  const id = world.add(cube, { position: [3, 0.5, 0], motion: 'fixed', material: { method: 'planar', pieces: 5, strength: 10 } });
  assert.equal(world.objectCount, count + 1);
  world.breakAt(id, [3, 0.5, 0]);
  assert.ok(world.step().fractures.length >= 1);
  assertFinite(world);
  world.dispose();
  assert.throws(() => world.step(), /this World was disposed/);
});

test('random calls with random arguments never trap the module', async () => {
  const rand = random(99);
  const special = [NaN, Infinity, -Infinity, 1e30, -1e30, 1e5, 1e-30, 0];
  const x = () => (rand() < 0.2 ? special[Math.floor(rand() * special.length)] : rand() * 20 - 10);
  const v = () => (rand() < 0.1 ? [x(), x()] : [x(), x(), x()]);
  const world = await World.scene('stress', { seed: 5 });
  const cube = builtin('cube');
  const pieces = slabPieces(4);
  let ok = 0;
  let refused = 0;
  for (let i = 0; i < 200; i++) {
    const ids = world.ids();
    const id = rand() < 0.1 ? 0 : ids[Math.floor(rand() * ids.length)];
    const calls = [
      () => world.spawnProjectile({ origin: v(), velocity: v(), radius: x(), density: x() }),
      () => world.breakAt(id, v(), v()),
      () => world.hit(id, v(), v(), x()),
      () => world.addDecal(id, v(), v(), { size: x() }),
      () => world.setVelocity(id, v(), v()),
      () => world.add(cube, { position: v(), material: { strength: x(), pieces: Math.floor(x()) } }),
      () => world.remove(id),
      () => world.addStructure(pieces, { position: v(), material: { density: x(), toughness: x(), impactRadius: x() }, anchors: [{ box: { min: v(), max: v() } }] }),
      () => world.addStructureOnHit(cube, { position: v(), material: { impactStrength: x(), tension: { elastic: x() } }, fracture: { fragmentCount: Math.floor(x()) } }),
    ];
    try {
      calls[Math.floor(rand() * calls.length)]();
      ok++;
    } catch (e) {
      assert.ok(e instanceof ShardkitError, `call ${i}: ${e?.constructor?.name}: ${e?.message}`);
      refused++;
    }
    world.step();
  }
  assert.ok(ok > 20 && refused > 20, `ok ${ok}, refused ${refused}`);
  assertFinite(world);
  assertPosesMatch(world);
  world.dispose();
});
