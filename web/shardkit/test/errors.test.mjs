// Bad input throws a ShardkitError carrying the Rust error's message, never a wasm trap,
// and the module keeps working after it (in a page, a trap would kill the module).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { BufferAttribute, BufferGeometry } from 'three';
import {
  MAX_FRAGMENTS,
  ShardkitError,
  ShardkitWorker,
  Solid,
  builtin,
  checkClosed,
  fracture,
  fractureArrays,
  inspect,
} from '../src/index.js';
import { random, tetrahedron } from './helpers.mjs';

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

/** The module still works: a fracture of the tetrahedron succeeds. */
function assertStillWorks() {
  const packed = fractureArrays(tetrahedron(), { fractureMethod: 'planar', fragmentCount: 4, seed: 1 });
  assert.ok(packed.count >= 4);
}

const good = tetrahedron();
const planar = { fractureMethod: 'planar', fragmentCount: 3 };

const BAD_MESHES = [
  ['NaN position', { ...good, positions: Float32Array.from([0, 0, 0, 1, 0, 0, 0, NaN, 0, 0, 0, 1]) }, 'MeshError', 'vertex 2 has a NaN or infinite coordinate'],
  ['infinite position', { ...good, positions: Float32Array.from([0, 0, 0, Infinity, 0, 0, 0, 1, 0, 0, 0, 1]) }, 'MeshError', 'vertex 1 has a NaN or infinite coordinate'],
  ['index out of range', { ...good, indices: Uint32Array.from([0, 2, 1, 0, 1, 7, 0, 3, 2, 1, 2, 3]) }, 'MeshError', 'triangle 1 refers to vertex 7, but there are only 4 vertices'],
  ['positions not a multiple of 3', { ...good, positions: good.positions.subarray(0, 11) }, 'MeshError', 'positions holds 11 numbers, not a multiple of 3'],
  ['indices not a multiple of 3', { ...good, indices: good.indices.subarray(0, 10) }, 'MeshError', 'index count 10 is not a multiple of 3'],
  ['empty', { positions: new Float32Array(0), indices: new Uint32Array(0) }, 'MeshError', 'the mesh has no triangles'],
  ['normals of the wrong length', { ...good, normals: new Float32Array(9) }, 'MeshError', 'normals has 3 entries, expected 4'],
  ['NaN normal', { ...good, normals: Float32Array.from({ length: 12 }, (_, i) => (i === 4 ? NaN : 0)) }, 'MeshError', 'vertex 1 has a NaN or infinite normal'],
  ['uvs not a multiple of 2', { ...good, uvs: new Float32Array(7) }, 'MeshError', 'uvs holds 7 numbers, not a multiple of 2'],
  ['materials of the wrong length', { ...good, materials: new Uint32Array(2) }, 'MeshError', 'materials has 2 entries, expected 4'],
  ['negative index in an array', { ...good, indices: [0, 2, 1, 0, 1, -1, 0, 3, 2, 1, 2, 3] }, 'MeshError', 'indices[5] is -1, not an integer from 0 to 4294967295'],
  ['fractional index in an array', { ...good, indices: [0, 2, 1.5, 0, 1, 3, 0, 3, 2, 1, 2, 3] }, 'MeshError', 'indices[2] is 1.5, not an integer from 0 to 4294967295'],
  ['positions of the wrong type', { ...good, positions: 'abc' }, 'MeshError', 'positions must be a Float32Array or an array of numbers'],
  ['no indices', { positions: good.positions }, 'MeshError', 'indices is missing'],
  ['open (a face missing)', { ...good, indices: good.indices.subarray(0, 9) }, 'InvariantError', /^edge \d+-\d+ is a boundary: the mesh is open$/],
  ['inconsistent orientation', { ...good, indices: Uint32Array.from([0, 1, 2, 0, 1, 3, 0, 3, 2, 1, 2, 3]) }, 'InvariantError', /is used twice in the same direction: orientation is inconsistent$/],
  // Two tetrahedra on one edge (a fin of two opposite triangles would be welded away).
  ['non-manifold', { positions: Float32Array.from([...good.positions, 0, -1, 0, 0, 0, -1]), indices: Uint32Array.from([...good.indices, 0, 4, 1, 0, 1, 5, 0, 5, 4, 1, 4, 5]) }, 'InvariantError', /^edge 0-1 is shared by 4 triangles \(non-manifold\)$/],
];

for (const [what, mesh, name, message] of BAD_MESHES) {
  test(`bad mesh: ${what} throws ${name}, then the module still works`, () => {
    throwsShardkit(() => fractureArrays(mesh, planar), name, message);
    throwsShardkit(() => new Solid(mesh), name, message);
    assertStillWorks();
  });
}

const BAD_OPTIONS = [
  ['not an object', 7, /^options must be an object/],
  ['unknown option', { fragmentcount: 3 }, /^unknown option "fragmentcount" \(known: fractureMethod, fragmentCount/],
  ['no fragments', { fragmentCount: 0 }, `fragmentCount must be an integer from 1 to ${MAX_FRAGMENTS}, got 0`],
  ['too many fragments', { fragmentCount: MAX_FRAGMENTS + 1 }, /^fragmentCount must be an integer from 1 to 10000/],
  ['fractional fragments', { fragmentCount: 2.5 }, /got 2.5$/],
  ['a string count', { fragmentCount: '8' }, 'fragmentCount must be a number, got a string'],
  ['negative seed', { seed: -1 }, /^seed must be an integer from 0 to 9007199254740991/],
  ['unknown method', { fractureMethod: 'shatter' }, /got "shatter"$/],
  ['NaN impact point', { fractureMethod: 'planar', impactPoint: [0, NaN, 0] }, /^impactPoint must be 3 finite numbers/],
  ['radius without impact', { fractureMethod: 'planar', impactRadius: 1 }, 'impactRadius needs impactPoint'],
  ['negative radius', { impactPoint: [0, 0, 0], impactRadius: -1 }, 'impactRadius must be positive and finite, got -1'],
  ['2.5D Voronoi', { voronoiOptions: { mode: '2.5D' } }, /^voronoiOptions.mode must be "3D"/],
  ['no planes', { fractureMethod: 'planar', fracturePlanes: { x: false, y: false, z: false } }, 'fracturePlanes must allow at least one of x, y and z'],
  ['a function', { seed: () => 1 }, /^options may hold only numbers, booleans, strings, arrays and objects \(/],
  ['a proxy', { voronoiOptions: new Proxy({}, {}) }, /^options may hold only/],
  ['a BigInt', { seed: 1n }, /not a BigInt$/],
  ['too deep', { voronoiOptions: { seedPoints: [[[[[[1]]]]]] } }, /^options nest deeper than 6 levels$/],
  ['bad glass growth', { fractureMethod: 'glass', glassOptions: { growth: 0 } }, /growth must lie in \(0, 8\]/, 'FractureError'],
  ['negative weld tolerance', { weld: -1 }, 'weld must be a finite tolerance of 0 or more (or true, or false), got -1'],
  ['NaN weld tolerance', { weld: NaN }, 'weld must be a finite tolerance of 0 or more (or true, or false), got NaN'],
  ['a string weld', { weld: 'auto' }, 'weld must be true, false or a tolerance (a number of 0 or more), got a string'],
];

for (const [what, options, message, name = 'OptionsError'] of BAD_OPTIONS) {
  test(`bad options: ${what} throws ${name}, then the module still works`, () => {
    throwsShardkit(() => fractureArrays(tetrahedron(), options), name, message);
    assertStillWorks();
  });
}

test("an options getter's own exception passes through in JS, before the wasm", () => {
  const options = {
    get seed() {
      throw new RangeError('boom');
    },
  };
  assert.throws(() => fractureArrays(tetrahedron(), options), { name: 'RangeError', message: 'boom' });
  assertStillWorks();
});

test('three.js-level errors: not a geometry, no positions, an open geometry', () => {
  throwsShardkit(() => fracture({}, planar), 'MeshError', 'expected a three.js BufferGeometry');
  throwsShardkit(() => fracture(new BufferGeometry(), planar), 'MeshError', 'the geometry has no position attribute');
  const open = new BufferGeometry();
  open.setAttribute('position', new BufferAttribute(tetrahedron().positions, 3));
  open.setIndex(new BufferAttribute(tetrahedron().indices.subarray(0, 9), 1));
  throwsShardkit(() => checkClosed(open), 'InvariantError', /the mesh is open$/);
  assert.equal(inspect(open).boundaryEdges, 3);
  throwsShardkit(() => builtin('teapot'), 'OptionsError', /^unknown built-in mesh "teapot"/);
  assertStillWorks();
});

test('a worker reports errors as ShardkitErrors and keeps working', async () => {
  const worker = new ShardkitWorker();
  try {
    const open = new BufferGeometry();
    open.setAttribute('position', new BufferAttribute(tetrahedron().positions, 3));
    open.setIndex(new BufferAttribute(tetrahedron().indices.subarray(0, 9), 1));
    await assert.rejects(worker.fracture(open, planar), (e) => e instanceof ShardkitError && e.name === 'InvariantError');
    await assert.rejects(worker.fracture(builtin('cube'), { fragmentCount: -3 }), (e) => e instanceof ShardkitError && e.name === 'OptionsError' && /fragmentCount/.test(e.message));
    const fragments = await worker.fracture(builtin('cube'), planar);
    assert.ok(fragments.length >= 3);
  } finally {
    worker.terminate();
  }
});

test('random garbage and random options never trap the module', () => {
  const rand = random(20240);
  const special = [NaN, Infinity, -Infinity, 1e38, -1e38, 1e-38, 0, -0];
  const methods = ['planar', 'voronoi', 'glass'];
  let rejected = 0;
  let broken = 0;
  for (let round = 0; round < 300; round++) {
    let mesh;
    if (round % 3 === 0) {
      // Random buffers: lengths, values and indices all over the place.
      const n = Math.floor(rand() * 40);
      const positions = Float32Array.from({ length: n }, () => (rand() < 0.1 ? special[Math.floor(rand() * special.length)] : rand() * 2 - 1));
      const indices = Uint32Array.from({ length: Math.floor(rand() * 40) }, () => Math.floor(rand() * (n / 3 + 3)));
      mesh = { positions, indices };
    } else {
      // A valid solid, scaled and moved far, with random options.
      const base = builtin(['cube', 'sphere', 'torus', 'box-with-hole'][round % 4]);
      const scale = 10 ** (rand() * 12 - 6);
      const arrays = { positions: Float32Array.from(base.getAttribute('position').array, (x) => x * scale + 1e3 * scale), indices: base.index.array };
      mesh = arrays;
    }
    const far = rand() < 0.5 ? 1e30 : rand();
    const options = {
      fractureMethod: methods[Math.floor(rand() * 3)],
      fragmentCount: 1 + Math.floor(rand() * 12),
      seed: Math.floor(rand() * 1e6),
      ...(rand() < 0.5 ? { impactPoint: [far, rand(), -far], impactRadius: rand() < 0.2 ? 1e-30 : rand() * 2 } : {}),
      ...(rand() < 0.3 ? { glassOptions: { rays: 1 + Math.floor(rand() * 20), rings: 1 + Math.floor(rand() * 5), paneNormal: [rand(), rand(), rand()] } } : {}),
    };
    try {
      fractureArrays(mesh, options);
      broken++;
    } catch (e) {
      assert.ok(e instanceof ShardkitError, `round ${round}: ${e?.constructor?.name}: ${e?.message}`);
      rejected++;
    }
  }
  assert.ok(rejected > 0 && broken > 0, `rejected ${rejected}, broken ${broken}`);
  assertStillWorks();
});
