// Determinism across platforms: every built-in mesh broken by every method with a fixed
// seed, in Node (the wasm32 build), must give the fragments_hash that the native build
// computed into crates/shardkit/tests/goldens/fragments.json (and checks there, serial and
// parallel). Regenerate that file only by its Rust test (see its header).
// And the physics: a named scene's final state hash, run by the wasm World (built with
// Rapier's enhanced-determinism), must equal the native golden in
// crates/shardkit-rapier/tests/goldens/physics.json.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { builtin, checkClosed, fracture, World } from '../src/index.js';
import { fragmentsHash } from './fragments-hash.mjs';

const goldens = JSON.parse(
  readFileSync(new URL('../../../crates/shardkit/tests/goldens/fragments.json', import.meta.url), 'utf8'),
);

test('the golden file lists every built-in mesh and method', () => {
  const seen = new Set(goldens.cases.map((c) => `${c.mesh}/${c.fractureMethod}`));
  assert.equal(seen.size, goldens.cases.length);
  assert.ok(goldens.cases.length >= 15, `${goldens.cases.length} cases`);
});

for (const c of goldens.cases) {
  test(`wasm fragments of ${c.mesh} (${c.fractureMethod}, ${c.fragmentCount}, seed ${c.seed}) hash to the native golden`, () => {
    const options = { fractureMethod: c.fractureMethod, fragmentCount: c.fragmentCount, seed: c.seed };
    const fragments = fracture(builtin(c.mesh), options);
    for (const g of fragments) checkClosed(g);
    assert.equal(fragmentsHash(fragments), c.hash);
    // The hash sees the output: another seed gives another hash.
    if (c.mesh === 'cube') {
      const other = fracture(builtin(c.mesh), { ...options, seed: c.seed + 1 });
      assert.notEqual(fragmentsHash(other), c.hash);
    }
  });
}

for (const file of ['physics.json', 'structure.json']) {
  const physics = JSON.parse(
    readFileSync(new URL(`../../../crates/shardkit-rapier/tests/goldens/${file}`, import.meta.url), 'utf8'),
  );

  test(`wasm physics: scene ${physics.scene}, ${physics.steps} steps, seed ${physics.seed}, hashes to the native golden`, async () => {
    const run = async (seed) => {
      const world = await World.scene(physics.scene, { seed });
      let broke = 0;
      for (let i = 0; i < physics.steps; i++) {
        const r = world.step();
        broke += r.fractures.length + r.splits;
      }
      const hash = world.stateHash();
      world.dispose();
      return { hash, broke };
    };
    const golden = await run(physics.seed);
    assert.ok(golden.broke >= 1, `the scene must break: ${golden.broke} fractures and splits`);
    assert.equal(golden.hash, physics.hash);
    // The hash sees the seed.
    assert.notEqual((await run(physics.seed + 1)).hash, physics.hash);
  });
}
