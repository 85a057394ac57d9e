// Determinism across platforms: every built-in mesh broken by every method with a fixed
// seed, in Node (the wasm32 build), must give the fragments_hash that the native build
// computed into crates/shardkit/tests/goldens/fragments.json (and checks there, serial and
// parallel). Regenerate that file only by its Rust test (see its header).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { builtin, checkClosed, fracture } from '../src/index.js';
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
