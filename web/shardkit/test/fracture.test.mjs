// Fracture in Node through the npm package: piece counts, closed fragments (by the core's
// checker), volumes that add up, draw groups, determinism, and the worker.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { BoxGeometry } from 'three';
import {
  INSIDE_MATERIAL,
  ShardkitWorker,
  builtin,
  builtinNames,
  checkClosed,
  fracture,
  fractureArrays,
  fragmentInfo,
  geometryToArrays,
  inspect,
  meshOf,
  prepare,
  warmUp,
} from '../src/index.js';
import { signedVolume } from './helpers.mjs';

/** Asserts what every fragment set must satisfy; returns the fragments' total volume. */
function assertFragments(input, fragments, { outsideMaterials = [0], inside = 1 } = {}) {
  const volume = inspect(input).volume;
  let total = 0;
  let outsideFaces = 0;
  for (const [i, g] of fragments.entries()) {
    checkClosed(g); // throws InvariantError with the core's message if not closed
    const info = fragmentInfo(g);
    assert.ok(info.volume > 0, `fragment ${i} has volume ${info.volume}`);
    const v = signedVolume(g);
    assert.ok(Math.abs(v - info.volume) <= 1e-4 * Math.abs(info.volume), `fragment ${i}: ${v} vs ${info.volume}`);
    total += v;
    // Groups cover the index buffer in order, one per material, the inside one last.
    let next = 0;
    for (const group of g.groups) {
      assert.equal(group.start, next, `fragment ${i}: groups are contiguous`);
      next += group.count;
      assert.ok(group.materialIndex === inside || outsideMaterials.includes(group.materialIndex), `fragment ${i}: material ${group.materialIndex}`);
      if (group.materialIndex !== inside) outsideFaces += group.count / 3;
    }
    assert.equal(next, g.index.count, `fragment ${i}: groups cover every triangle`);
    assert.equal(g.groups.at(-1).materialIndex, inside, `fragment ${i} has inside faces`);
    assert.equal(new Set(g.groups.map((x) => x.materialIndex)).size, g.groups.length);
    assert.equal(info.depth, 1);
    assert.equal(info.parent, '0');
  }
  assert.ok(outsideFaces > 0);
  assert.ok(Math.abs(total - volume) <= 1e-4 * volume, `volumes add up: ${total} vs ${volume}`);
  assert.equal(new Set(fragments.map((g) => fragmentInfo(g).id)).size, fragments.length, 'ids are distinct');
}

test('every built-in mesh loads closed, with normals and UVs', () => {
  assert.deepEqual([...builtinNames], ['cube', 'sphere', 'torus', 'box-with-hole', 'bunny']);
  for (const name of builtinNames) {
    const g = builtin(name);
    checkClosed(g);
    const r = inspect(g);
    assert.ok(r.closed && r.oriented && r.volume > 0, name);
    assert.ok(g.getAttribute('normal') && g.getAttribute('uv'), name);
  }
});

test('planar fracture of the bunny: at least the pieces asked, closed, volumes add up', () => {
  const bunny = builtin('bunny');
  for (const fragmentCount of [1, 2, 30]) {
    const fragments = fracture(bunny, { fractureMethod: 'planar', fragmentCount, seed: 4 });
    assert.ok(fragments.length >= fragmentCount, `${fragments.length} < ${fragmentCount}`);
    if (fragmentCount > 1) assertFragments(bunny, fragments);
  }
});

test('planar fracture at an impact point with axis limits', () => {
  const bunny = builtin('bunny');
  const fragments = fracture(bunny, {
    fractureMethod: 'planar',
    fragmentCount: 12,
    impactPoint: { x: 0, y: 0.6, z: 0 },
    impactRadius: 0.1,
    fracturePlanes: { x: true, y: false, z: true },
  });
  assert.ok(fragments.length >= 12);
  assertFragments(bunny, fragments);
});

test('Voronoi fracture (the default method): one fragment or more per site', () => {
  const bunny = builtin('bunny');
  const fragments = fracture(bunny, { fragmentCount: 20, seed: 2 });
  assert.ok(fragments.length >= 20, `${fragments.length}`);
  assertFragments(bunny, fragments);
  const clustered = fracture(bunny, { voronoiOptions: { mode: '3D', impactPoint: [0, 0.6, 0], impactRadius: 0.3 }, fragmentCount: 15 });
  assert.ok(clustered.length >= 15);
  assertFragments(bunny, clustered);
});

test('glass fracture of a three.js box pane keeps its six materials', () => {
  const pane = new BoxGeometry(1, 1, 0.02); // six groups, materials 0 to 5
  const fragments = fracture(pane, { fractureMethod: 'glass', fragmentCount: 40, impactPoint: [0.1, -0.1, 0] });
  assert.ok(fragments.length >= 20, `${fragments.length}`);
  assertFragments(pane, fragments, { outsideMaterials: [0, 1, 2, 3, 4, 5], inside: 6 });
  const custom = fracture(pane, { fractureMethod: 'glass', fragmentCount: 10, insideMaterialIndex: 9 });
  assertFragments(pane, custom, { outsideMaterials: [0, 1, 2, 3, 4, 5], inside: 9 });
});

test('a non-indexed geometry breaks like its indexed form', () => {
  const bunny = builtin('bunny');
  const soup = bunny.toNonIndexed();
  const a = fracture(bunny, { fractureMethod: 'planar', fragmentCount: 6, seed: 1 });
  const b = fracture(soup, { fractureMethod: 'planar', fragmentCount: 6, seed: 1 });
  assert.equal(a.length, b.length);
  assertFragments(soup, b);
});

test('the same seed gives the same fragments, another seed others', () => {
  const torus = builtin('torus');
  const key = (fs) => fs.map((g) => Array.from(g.getAttribute('position').array).join(',')).join('|');
  const options = { fractureMethod: 'planar', fragmentCount: 8, seed: 11 };
  assert.equal(key(fracture(torus, options)), key(fracture(torus, options)));
  assert.notEqual(key(fracture(torus, options)), key(fracture(torus, { ...options, seed: 12 })));
});

test('a prepared geometry breaks again and again; the attributes share one buffer', () => {
  const prepared = prepare(builtin('sphere'));
  try {
    assert.ok(prepared.triangleCount > 0);
    for (const seed of [1, 2, 3]) {
      const fragments = prepared.fracture({ fractureMethod: 'planar', fragmentCount: 5, seed });
      assert.ok(fragments.length >= 5);
      const buffers = new Set(fragments.map((g) => g.getAttribute('position').array.buffer));
      assert.equal(buffers.size, 1, 'no copy per fragment');
    }
  } finally {
    prepared.dispose();
  }
});

test('warmUp breaks the built-in bunny and leaves the module working', () => {
  assert.ok(warmUp() > 0);
  assert.ok(fracture(builtin('cube'), { fractureMethod: 'planar', fragmentCount: 3 }).length >= 3);
});

test('fractureArrays packs consistent offsets; each mesh re-checks closed', () => {
  const cube = geometryToArrays(builtin('cube'));
  const packed = fractureArrays(cube, { fractureMethod: 'planar', fragmentCount: 10, seed: 5 });
  assert.equal(packed.vertexOffsets.length, packed.count + 1);
  assert.equal(packed.vertexOffsets[packed.count] * 3, packed.positions.length);
  assert.equal(packed.indexOffsets[packed.count], packed.indices.length);
  assert.equal(packed.groupOffsets[packed.count] * 3, packed.groups.length);
  assert.equal(packed.centroids.length, 3 * packed.count);
  assert.equal(packed.inertia.length, 9 * packed.count);
  assert.ok(packed.groups.includes(INSIDE_MATERIAL));
  for (let i = 0; i < packed.count; i++) {
    const m = meshOf(packed, i);
    checkClosed(m);
    const n = m.positions.length / 3;
    assert.ok(m.indices.every((x) => x < n));
  }
});

test('ShardkitWorker gives the same fragments as this thread', async () => {
  const worker = new ShardkitWorker();
  try {
    const bunny = builtin('bunny');
    const options = { fractureMethod: 'planar', fragmentCount: 10, seed: 3 };
    const here = fracture(bunny, options);
    const there = await worker.fracture(bunny, options);
    assert.equal(there.length, here.length);
    for (let i = 0; i < here.length; i++) {
      assert.deepEqual(there[i].getAttribute('position').array, here[i].getAttribute('position').array);
      assert.deepEqual(there[i].groups, here[i].groups);
    }
    // The caller's geometry is not detached by the transfer.
    assert.ok(bunny.getAttribute('position').array.length > 0);
    assert.ok((await worker.warmUp()) > 0);
    const solid = await worker.prepare(bunny);
    const again = await solid.fracture({ ...options, fractureMethod: 'voronoi' });
    assert.ok(again.length >= 10 && solid.lastMs >= 0);
    assertFragments(bunny, again);
    await solid.dispose();
  } finally {
    worker.terminate();
  }
});
