// The bad-input corpus (corpus/, made by scripts/make-corpus.py) through the npm package
// in Node: every mesh-level entry (an OBJ with a "wasm" outcome in corpus/expected.json)
// is read here into typed arrays and broken, in a worker under a time limit (a hang fails
// the test instead of blocking it) and then on this thread. It must throw the expected
// ShardkitError (name and message), or give fragments that the core's checker finds
// closed and whose volumes add up; never a wasm trap (a RuntimeError), and the module
// keeps working after each file.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import {
  ShardkitError,
  ShardkitWorker,
  checkClosed,
  fractureArrays,
  fragmentInfo,
  inspect,
  packedToGeometries,
  rawOptions,
} from '../src/index.js';
import { tetrahedron } from './helpers.mjs';

const corpus = new URL('../../../corpus/', import.meta.url);
const expected = JSON.parse(readFileSync(new URL('expected.json', corpus), 'utf8'));
const TIME_LIMIT_MS = 30_000;
const OPTIONS = [
  { fractureMethod: 'planar', fragmentCount: 4, seed: 0 },
  { fractureMethod: 'voronoi', fragmentCount: 4, seed: 0 },
];

/** A number as the corpus writes it (Rust's parser also takes nan and inf). */
function number(token) {
  const t = token.toLowerCase();
  if (t === 'nan') return NaN;
  if (t === 'inf' || t === '+inf') return Infinity;
  if (t === '-inf') return -Infinity;
  return Number(token);
}

/**
 * The vertices and triangles of a plain OBJ: `v x y z` and `f a b c` (1-based, fanned),
 * faces of fewer than three corners skipped (as tobj does). Indices stay plain numbers,
 * so that a 0 in the file becomes -1 and reaches the package's own check.
 */
function readObj(text) {
  const positions = [];
  const indices = [];
  for (const line of text.split('\n')) {
    const [kind, ...rest] = line.trim().split(/\s+/);
    if (kind === 'v') positions.push(...rest.slice(0, 3).map(number));
    if (kind === 'f' && rest.length >= 3) {
      const ids = rest.map((r) => Number(r.split('/')[0]) - 1);
      for (let k = 1; k + 1 < ids.length; k++) indices.push(ids[0], ids[k], ids[k + 1]);
    }
  }
  return { positions: Float32Array.from(positions), indices };
}

function assertStillWorks() {
  const packed = fractureArrays(tetrahedron(), { fractureMethod: 'planar', fragmentCount: 4, seed: 1 });
  assert.ok(packed.count >= 4);
}

/** Checks an outcome against the expected one; returns the fragment volumes, if any. */
function check(file, want, outcome) {
  if (want === 'ok') {
    assert.ok(!outcome.error, `${file}: ${outcome.error?.name}: ${outcome.error?.message}`);
    const geometries = packedToGeometries(outcome.packed, 1);
    assert.ok(geometries.length >= 1, `${file}: no fragments`);
    for (const g of geometries) checkClosed(g);
    return geometries.map((g) => fragmentInfo(g).volume);
  }
  const e = outcome.error;
  assert.ok(e, `${file}: expected ${want.error}, got ${outcome.packed?.count} fragments`);
  assert.ok(e instanceof ShardkitError, `${file}: not a ShardkitError (a trap?): ${e?.constructor?.name}: ${e?.message}`);
  assert.equal(e.name, want.error, `${file}: ${e.message}`);
  assert.ok(e.message.includes(want.message), `${file}: "${e.message}" lacks "${want.message}"`);
  return null;
}

async function inWorker(worker, mesh, options) {
  let timer;
  const limit = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`no answer within ${TIME_LIMIT_MS} ms (a hang)`)), TIME_LIMIT_MS);
  });
  try {
    const r = await Promise.race([worker.request({ op: 'fracture', mesh, options: rawOptions(options) }), limit]);
    return { packed: r.packed };
  } catch (error) {
    if (/a hang/.test(error.message)) throw error;
    return { error };
  } finally {
    clearTimeout(timer);
  }
}

const entries = expected.files.filter((e) => e.wasm !== undefined);

test('the corpus has mesh-level entries for the wasm package', () => {
  assert.ok(entries.length >= 15, `${entries.length} entries`);
  assert.ok(entries.some((e) => e.wasm === 'ok') && entries.some((e) => e.wasm.error));
});

/** The outcome `e` expects of a method: one for both, or one each. */
function outcomeOf(e, method) {
  return e.wasm.planar !== undefined ? e.wasm[method] : e.wasm;
}

function describe(want) {
  return want === 'ok' ? 'checked fragments' : want.error;
}

for (const e of entries) {
  const title = OPTIONS.map((o) => `${o.fractureMethod} ${describe(outcomeOf(e, o.fractureMethod))}`).join(', ');
  test(`corpus ${e.file} (${e.what}) in wasm: ${title}`, async () => {
    const mesh = readObj(readFileSync(new URL(e.file, corpus), 'utf8'));
    const worker = new ShardkitWorker();
    try {
      for (const options of OPTIONS) {
        const want = outcomeOf(e, options.fractureMethod);
        const start = performance.now();
        const there = check(e.file, want, await inWorker(worker, mesh, options));
        let here;
        try {
          here = { packed: fractureArrays(mesh, options) };
        } catch (error) {
          here = { error };
        }
        const volumes = check(e.file, want, here);
        assert.ok(performance.now() - start < TIME_LIMIT_MS, `${e.file}: too slow`);
        if (volumes) {
          // The worker and this thread agree, and the fragments hold the input's volume.
          assert.deepEqual(volumes, there);
          const total = volumes.reduce((a, b) => a + b, 0);
          const input = inspect({ positions: mesh.positions, indices: Uint32Array.from(mesh.indices) }).volume;
          assert.ok(Math.abs(total - input) <= 1e-4 * Math.abs(input), `${e.file}: volume ${total} vs ${input}`);
        }
      }
    } finally {
      worker.terminate();
    }
    assertStillWorks();
  });
}
