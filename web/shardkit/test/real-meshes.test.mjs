// Real meshes: three.js's own primitives, generated here with two settings each, indexed
// and flat-shaded (`toNonIndexed()`: every triangle with its own three vertices), and
// scaled to 1e-4 and 1e4. Their UV seams differ by rounding (sin 2π is not 0), their poles
// hold -0 and +0 and their apexes collapsed triangles, so only welding (on by default in
// `prepare`, `fracture` and `World.add`) makes solids of them. Each breaks by planar,
// Voronoi and glass fracture into fragments that the package's checker finds closed and
// consistently oriented, with positive volumes adding up to the welded input's within
// 1e-6, and the seams still split in the fragments' attributes. With `weld: false` they get
// the open-mesh error they got before; truly open and non-manifold meshes keep theirs.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  BoxGeometry,
  CapsuleGeometry,
  ConeGeometry,
  CylinderGeometry,
  DodecahedronGeometry,
  ExtrudeGeometry,
  IcosahedronGeometry,
  LatheGeometry,
  OctahedronGeometry,
  PlaneGeometry,
  Shape,
  SphereGeometry,
  TetrahedronGeometry,
  TorusGeometry,
  TorusKnotGeometry,
  Vector2,
} from 'three';
import { mergeGeometries, mergeVertices } from 'three/addons/utils/BufferGeometryUtils.js';
import {
  ShardkitError,
  ShardkitWorker,
  Solid,
  World,
  checkClosed,
  defaultInsideMaterialIndex,
  fracture,
  fractureArrays,
  fragmentInfo,
  geometryToArrays,
  packedToGeometries,
  prepare,
} from '../src/index.js';

const PIECES = 12;
const METHODS = ['planar', 'voronoi', 'glass'];

/** A closed vase profile for the lathe: on the axis at both ends. */
function vase() {
  return [
    [0, -0.5],
    [0.3, -0.5],
    [0.4, -0.3],
    [0.25, 0],
    [0.3, 0.3],
    [0.2, 0.5],
    [0, 0.5],
  ].map(([x, y]) => new Vector2(x, y));
}

function star(points) {
  const shape = new Shape();
  for (let i = 0; i < 2 * points; i++) {
    const r = i % 2 ? 0.2 : 0.5;
    const a = (i / (2 * points)) * 2 * Math.PI;
    if (i === 0) shape.moveTo(r * Math.cos(a), r * Math.sin(a));
    else shape.lineTo(r * Math.cos(a), r * Math.sin(a));
  }
  return shape;
}

/** Every closed three.js primitive, two settings each: [name, () => geometry]. */
const PRIMITIVES = [
  ['Box 1×1×1', () => new BoxGeometry(1, 1, 1)],
  ['Box 3×2×4 segments', () => new BoxGeometry(1.2, 0.8, 0.6, 3, 2, 4)],
  ['Sphere 16×8', () => new SphereGeometry(0.5, 16, 8)],
  ['Sphere 32×16', () => new SphereGeometry(0.5)],
  ['Torus 8×24', () => new TorusGeometry(0.5, 0.2, 8, 24)],
  ['Torus 12×48', () => new TorusGeometry(0.5, 0.2)],
  ['Cylinder 8', () => new CylinderGeometry(0.5, 0.5, 1, 8)],
  ['Cylinder 32×3 tapered', () => new CylinderGeometry(0.4, 0.6, 1.2, 32, 3)],
  ['Cone 8', () => new ConeGeometry(0.5, 1, 8)],
  ['Cone 32×4', () => new ConeGeometry(0.5, 1, 32, 4)],
  ['Capsule 4×8', () => new CapsuleGeometry(0.3, 0.6, 4, 8)],
  ['Capsule 8×16×2', () => new CapsuleGeometry(0.5, 1, 8, 16, 2)],
  ['Icosahedron 0', () => new IcosahedronGeometry(0.6, 0)],
  ['Icosahedron 2', () => new IcosahedronGeometry(0.6, 2)],
  ['Dodecahedron 0', () => new DodecahedronGeometry(0.6, 0)],
  ['Dodecahedron 1', () => new DodecahedronGeometry(0.6, 1)],
  ['Octahedron 0', () => new OctahedronGeometry(0.6, 0)],
  ['Octahedron 2', () => new OctahedronGeometry(0.6, 2)],
  ['Tetrahedron 0', () => new TetrahedronGeometry(0.6, 0)],
  ['Tetrahedron 1', () => new TetrahedronGeometry(0.6, 1)],
  ['TorusKnot 64×8', () => new TorusKnotGeometry(0.5, 0.2, 64, 8)],
  ['TorusKnot 128×12', () => new TorusKnotGeometry(0.5, 0.2, 128, 12)],
  ['Lathe default 12', () => new LatheGeometry(undefined, 12)],
  ['Lathe vase 24', () => new LatheGeometry(vase(), 24)],
  ['Extrude square, bevelled', () => new ExtrudeGeometry(undefined, { depth: 0.5, bevelThickness: 0.1, bevelSize: 0.05 })],
  ['Extrude star', () => new ExtrudeGeometry(star(5), { depth: 0.3, bevelEnabled: false })],
];

/**
 * Both forms of a primitive: indexed (three.js's polyhedra and extrusions come without an
 * index: merged by three's `mergeVertices`) and flat-shaded (no index: every triangle
 * with its own vertices).
 */
function variants(make) {
  const g = make();
  return g.index ? { indexed: g, 'non-indexed': g.toNonIndexed() } : { indexed: mergeVertices(g), 'non-indexed': g };
}

/** The welded input's volume and what welding changed (the package's Solid). */
function welded(geometry, options) {
  const solid = new Solid(geometryToArrays(geometry), options);
  try {
    return { volume: solid.packed().volumes[0], welding: solid.welding };
  } finally {
    solid.dispose();
  }
}

/**
 * Fragments closed (the package's checker), outward, with inside faces in `inside` (one
 * more than the input's largest group), volumes adding up to `volume`.
 */
function assertFragments(what, fragments, volume, inside = 1) {
  assert.ok(fragments.length >= (what.includes('planar') ? PIECES : 2), `${what}: ${fragments.length} fragments`);
  let total = 0;
  for (const [i, g] of fragments.entries()) {
    checkClosed(g); // throws InvariantError naming the edge: open or inconsistently oriented
    const { volume: v } = fragmentInfo(g);
    assert.ok(v > 0, `${what}: fragment ${i} has volume ${v}`);
    total += v;
    assert.equal(g.groups.at(-1).materialIndex, inside, `${what}: fragment ${i} has inside faces`);
  }
  assert.ok(Math.abs(total - volume) <= 1e-6 * volume, `${what}: volumes add up to ${total}, not ${volume}`);
}

/** Vertices whose position (bit for bit) another vertex has with a different UV. */
function seamVertices(geometries) {
  let n = 0;
  for (const g of geometries) {
    const bits = new Uint32Array(g.getAttribute('position').array.slice().buffer);
    const uv = g.getAttribute('uv');
    const seen = new Map();
    for (let i = 0; i < uv.count; i++) {
      const key = `${bits[3 * i]},${bits[3 * i + 1]},${bits[3 * i + 2]}`;
      const uvKey = `${uv.getX(i)},${uv.getY(i)}`;
      if (!seen.has(key)) seen.set(key, new Set());
      seen.get(key).add(uvKey);
    }
    for (const uvs of seen.values()) if (uvs.size > 1) n += uvs.size;
  }
  return n;
}

/** Asserts that `f` throws a ShardkitError named `name` whose message matches. */
function throwsShardkit(f, name, message) {
  assert.throws(f, (e) => {
    assert.ok(e instanceof ShardkitError, `not a ShardkitError: ${e?.constructor?.name}: ${e?.message}`);
    assert.equal(e.name, name, e.message);
    assert.match(e.message, message);
    return true;
  });
}

const OPEN = /^edge \d+-\d+ is a boundary: the mesh is open$/;

for (const [name, make] of PRIMITIVES) {
  test(`three.js ${name}, indexed and flat-shaded: planar, Voronoi and glass fragments closed, volumes exact`, (t) => {
    for (const [form, geometry] of Object.entries(variants(make))) {
      const { volume, welding } = welded(geometry);
      assert.ok(volume > 0, `${name} ${form}: welded volume ${volume}`);
      t.diagnostic(`${name} ${form}: ${geometry.getAttribute('position').count} vertices; welding ${JSON.stringify(welding)}`);
      const prepared = prepare(geometry);
      try {
        assert.deepEqual(prepared.welding, welding);
        for (const [k, fractureMethod] of METHODS.entries()) {
          const fragments = prepared.fracture({ fractureMethod, fragmentCount: PIECES, seed: 7 + k });
          assertFragments(`${name} ${form} ${fractureMethod}`, fragments, volume, defaultInsideMaterialIndex(geometry));
        }
      } finally {
        prepared.dispose();
      }
    }
  });
}

test('the poles, seams and apexes that welding joins: what it changed', () => {
  // A sphere: its seam's two columns of vertices, at φ = 0 and φ = 2π (sin 2π is not 0),
  // but for the poles, whose -0 and +0 exact welding joins already.
  const sphere = welded(new SphereGeometry(0.5, 16, 8)).welding;
  assert.deepEqual(sphere, { pointsWelded: 8 - 1, collapsedRemoved: 0, duplicatesRemoved: 0, sliversSplit: 0 });
  // A torus: the seams at 0 and 2π both ways.
  const torus = welded(new TorusGeometry(0.5, 0.2, 8, 24)).welding;
  assert.ok(torus.pointsWelded > 0, JSON.stringify(torus));
  // Already welded by three.js (a box's corners are computed once per face, equally):
  // nothing but points of equal position.
  const box = welded(new BoxGeometry(1, 1, 1)).welding;
  assert.deepEqual(box, { pointsWelded: 0, collapsedRemoved: 0, duplicatesRemoved: 0, sliversSplit: 0 });
  // The capsule's pole rings collapse: triangles go.
  const capsule = welded(new CapsuleGeometry(0.3, 0.6, 4, 8)).welding;
  assert.ok(capsule.pointsWelded > 0 && capsule.collapsedRemoved > 0, JSON.stringify(capsule));
  assert.ok(Object.isFrozen(capsule));
});

test('scaled to 1e-4 and 1e4: welded at the mesh scale, fragments closed, volumes exact', () => {
  for (const scale of [1e-4, 1e4]) {
    for (const [name, make] of [
      ['Sphere', () => new SphereGeometry(0.5, 24, 12)],
      ['Capsule', () => new CapsuleGeometry(0.3, 0.6, 4, 8)],
      ['Torus', () => new TorusGeometry(0.5, 0.2, 8, 24)],
    ]) {
      for (const [form, geometry] of Object.entries(variants(() => make().scale(scale, scale, scale)))) {
        const what = `${name} ×${scale} ${form}`;
        const { volume, welding } = welded(geometry);
        assert.ok(welding.pointsWelded > 0, `${what}: ${JSON.stringify(welding)}`);
        for (const fractureMethod of METHODS) {
          const fragments = fracture(geometry, { fractureMethod, fragmentCount: PIECES, seed: 3 });
          assertFragments(`${what} ${fractureMethod}`, fragments, volume);
        }
      }
    }
  }
});

test("a sphere's and a torus's UV seams stay split in the fragments' attributes", () => {
  for (const geometry of [new SphereGeometry(0.5, 16, 8), new TorusGeometry(0.5, 0.2, 8, 24)]) {
    const input = welded(geometry);
    // In the welded input the seam's two columns are one position, bit for bit, with
    // two UVs (u = 0 and u = 1).
    const solid = new Solid(geometryToArrays(geometry));
    const [mesh] = packedToGeometries(solid.packed());
    solid.dispose();
    assert.ok(seamVertices([mesh]) >= 4, `${geometry.type}: the welded input has its seam`);
    for (const fractureMethod of METHODS) {
      const fragments = fracture(geometry, { fractureMethod, fragmentCount: PIECES, seed: 1 });
      assertFragments(`${geometry.type} ${fractureMethod}`, fragments, input.volume);
      const seams = seamVertices(fragments);
      assert.ok(seams >= 4, `${geometry.type} ${fractureMethod}: ${seams} seam vertices in the fragments`);
      for (const g of fragments) assert.ok(g.getAttribute('uv') && g.getAttribute('normal'), 'attributes kept');
    }
  }
});

test('welded vertices share one position bit for bit; their normals and UVs stay their own', () => {
  const geometry = new SphereGeometry(0.5, 16, 8);
  const solid = new Solid(geometryToArrays(geometry));
  const p = solid.packed();
  solid.dispose();
  const input = geometry.getAttribute('position');
  assert.equal(p.vertexOffsets[1], input.count, 'every vertex kept');
  const bits = new Uint32Array(p.positions.slice().buffer);
  const tol = 1e-6;
  let pairs = 0;
  for (let i = 0; i < input.count; i++) {
    for (let j = i + 1; j < input.count; j++) {
      const near = [0, 1, 2].every((k) => Math.abs(p.positions[3 * i + k] - p.positions[3 * j + k]) <= tol);
      if (!near) continue;
      pairs++;
      for (let k = 0; k < 3; k++) assert.equal(bits[3 * i + k], bits[3 * j + k], `vertices ${i} and ${j}`);
    }
  }
  assert.ok(pairs > 16, `${pairs} welded pairs`);
  // The UVs and normals are the input's own, vertex by vertex.
  assert.deepEqual(Array.from(p.uvs), Array.from(geometry.getAttribute('uv').array));
  assert.deepEqual(Array.from(p.normals), Array.from(geometry.getAttribute('normal').array));
});

test('weld: false refuses the sphere with the open-mesh error it got before; a tolerance welds it', () => {
  const sphere = new SphereGeometry(0.5, 16, 8);
  throwsShardkit(() => fracture(sphere, { weld: false, fragmentCount: 4 }), 'InvariantError', OPEN);
  throwsShardkit(() => prepare(sphere, { weld: false }), 'InvariantError', OPEN);
  throwsShardkit(() => new Solid(geometryToArrays(sphere), { weld: false }), 'InvariantError', OPEN);
  throwsShardkit(() => fractureArrays(geometryToArrays(sphere), { weld: false }), 'InvariantError', OPEN);
  throwsShardkit(() => fracture(new TorusGeometry(0.5, 0.2, 8, 24), { weld: false }), 'InvariantError', OPEN);
  // Equal positions only (0) is not enough for the seam's rounding; 1e-6 is.
  throwsShardkit(() => prepare(sphere, { weld: 0 }), 'InvariantError', OPEN);
  const p = prepare(sphere, { weld: 1e-6 });
  assert.ok(p.welding.pointsWelded > 0);
  assertFragments('sphere weld 1e-6 planar', p.fracture({ fractureMethod: 'planar', fragmentCount: PIECES }), welded(sphere, { weld: 1e-6 }).volume);
  p.dispose();
  // true is the default.
  assert.deepEqual(prepare(sphere, { weld: true }).welding, prepare(sphere).welding);
  // A mesh valid as it is breaks the same without welding.
  const box = new BoxGeometry(1, 1, 1);
  assert.equal(fracture(box, { weld: false, fragmentCount: 5, seed: 2 }).length, fracture(box, { fragmentCount: 5, seed: 2 }).length);
});

test('bad weld values and weld on a prepared solid throw OptionsError', () => {
  const sphere = new SphereGeometry(0.5, 16, 8);
  const bad = [
    [-1, /^weld must be a finite tolerance of 0 or more \(or true, or false\), got -1$/],
    [NaN, /got NaN$/],
    [Infinity, /got inf$/],
    ['auto', /^weld must be true, false or a tolerance \(a number of 0 or more\), got a string$/],
    [[0.1], /got an array$/],
    [{ tolerance: 1 }, /got an object$/],
  ];
  for (const [weld, message] of bad) {
    throwsShardkit(() => prepare(sphere, { weld }), 'OptionsError', message);
    throwsShardkit(() => fracture(sphere, { weld, fragmentCount: 4 }), 'OptionsError', message);
  }
  throwsShardkit(() => prepare(sphere, { wield: 1 }), 'OptionsError', /^unknown option "wield" \(known: weld\)$/);
  throwsShardkit(() => prepare(sphere, 1e-6), 'OptionsError', /must be an object/);
  const p = prepare(sphere);
  throwsShardkit(() => p.fracture({ weld: false }), 'OptionsError', /^weld is an option of the solid, which is welded once when it is made/);
  p.dispose();
});

test('truly open and non-manifold meshes keep their errors, welded or not', () => {
  const open = [
    ['a plane', new PlaneGeometry(1, 1, 2, 2)],
    ['a sphere without its lower half (thetaLength π/2)', new SphereGeometry(0.5, 16, 8, 0, 2 * Math.PI, 0, Math.PI / 2)],
    ['a sphere with a slice out (phiLength 3π/2)', new SphereGeometry(0.5, 16, 8, 0, 1.5 * Math.PI)],
    ['an open-ended cylinder', new CylinderGeometry(0.5, 0.5, 1, 8, 1, true)],
    ['a lathe of half a turn', new LatheGeometry(undefined, 12, 0, Math.PI)],
  ];
  for (const [what, geometry] of open) {
    // Really open: as given (the package's checker; the lathe's pole, a ring of vertices
    // at one position, also has edges of three triangles there), and still after welding
    // generously.
    throwsShardkit(() => checkClosed(geometry), 'InvariantError', /is a boundary: the mesh is open$|\(non-manifold\)$/);
    for (const weld of [undefined, 1e-3]) {
      throwsShardkit(() => fracture(geometry, { weld, fragmentCount: 4 }), 'InvariantError', OPEN);
      throwsShardkit(() => prepare(geometry, { weld }), 'InvariantError', OPEN);
    }
  }
  // Two boxes that share an edge: four triangles at it.
  const a = new BoxGeometry(1, 1, 1).toNonIndexed();
  const b = new BoxGeometry(1, 1, 1).toNonIndexed().translate(1, 1, 0);
  const both = mergeGeometries([a, b]);
  throwsShardkit(() => fracture(both, { fragmentCount: 4 }), 'InvariantError', /shared by 4 triangles \(non-manifold\)$/);
});

test('a zero-thickness fin on a solid is welded away and reported; without welding it is non-manifold', () => {
  const tetrahedron = {
    positions: new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1]),
    indices: new Uint32Array([0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]),
  };
  const fin = { ...tetrahedron, indices: Uint32Array.from([...tetrahedron.indices, 0, 1, 2, 0, 2, 1]) };
  const solid = new Solid(fin);
  assert.deepEqual(solid.welding, { pointsWelded: 0, collapsedRemoved: 0, duplicatesRemoved: 2, sliversSplit: 0 });
  assert.equal(solid.triangleCount, 4);
  solid.dispose();
  throwsShardkit(() => new Solid(fin, { weld: false }), 'InvariantError', /shared by 4 triangles \(non-manifold\)$/);
});

test('the worker welds as this thread does', async () => {
  const worker = new ShardkitWorker();
  try {
    const capsule = new CapsuleGeometry(0.3, 0.6, 4, 8);
    const s = await worker.prepare(capsule);
    assert.deepEqual(s.welding, welded(capsule).welding);
    const there = await s.fracture({ fractureMethod: 'voronoi', fragmentCount: PIECES, seed: 2 });
    const here = fracture(capsule, { fractureMethod: 'voronoi', fragmentCount: PIECES, seed: 2 });
    assert.deepEqual(there.map((g) => fragmentInfo(g).volume), here.map((g) => fragmentInfo(g).volume));
    await assert.rejects(s.fracture({ weld: 1 }), (e) => e instanceof ShardkitError && e.name === 'OptionsError');
    await s.dispose();
    await assert.rejects(worker.prepare(capsule, { weld: false }), (e) => e instanceof ShardkitError && e.name === 'InvariantError');
    await assert.rejects(worker.prepare(capsule, { weld: -1 }), (e) => e instanceof ShardkitError && e.name === 'OptionsError');
    const fragments = await worker.fracture(new SphereGeometry(0.5, 16, 8), { fractureMethod: 'planar', fragmentCount: PIECES });
    assert.ok(fragments.length >= PIECES);
  } finally {
    worker.terminate();
  }
});

test('a World takes the three.js sphere and capsule and breaks them; weld: false refuses them', async () => {
  const world = await World.create({ seed: 1 });
  try {
    world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [10, 0.5, 10] });
    const ids = [new SphereGeometry(0.5, 16, 8), new CapsuleGeometry(0.3, 0.6, 4, 8)].map((g, i) =>
      world.add(g, { position: [2 * i, 0.8, 0], motion: 'fixed', material: { method: 'voronoi', pieces: 8, strength: 10 } }),
    );
    for (const id of ids) world.breakAt(id, world.info(id).position, [0, -1, 0]);
    const fractures = world.step().fractures;
    assert.equal(fractures.length, 2);
    for (const f of fractures) assert.ok(f.fragments.length >= 2 && Math.abs(f.massAfter - f.massBefore) <= 1e-6 * f.massBefore, JSON.stringify(f));
    throwsShardkit(() => world.add(new SphereGeometry(0.5, 16, 8), { weld: false }), 'InvariantError', OPEN);
    throwsShardkit(() => world.add(new SphereGeometry(0.5, 16, 8), { weld: 'yes' }), 'OptionsError', /^weld must be/);
    // It still works after the refusals.
    world.add(new TorusGeometry(0.5, 0.2, 8, 24), { position: [-2, 1, 0] });
    world.step();
  } finally {
    world.dispose();
  }
});
