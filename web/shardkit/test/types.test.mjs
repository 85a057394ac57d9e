// The hand-written types (index.d.ts, core.d.ts) compile against three's types and
// describe the package's use in test/types/usage.ts.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

test('index.d.ts and core.d.ts type-check a typical use', () => {
  const tsc = createRequire(import.meta.url).resolve('typescript/bin/tsc');
  const project = fileURLToPath(new URL('./types/tsconfig.json', import.meta.url));
  const r = spawnSync(process.execPath, [tsc, '-p', project], { encoding: 'utf8' });
  assert.equal(r.status, 0, `tsc failed:\n${r.stdout}${r.stderr}`);
});

/** The names a .d.ts file declares with `export function|class|const`. */
function declared(file) {
  const text = readFileSync(new URL(`../${file}`, import.meta.url), 'utf8');
  return [...text.matchAll(/^export (?:function|class|const) (\w+)/gm)].map((m) => m[1]);
}

test('the types declare exactly what the modules export', async () => {
  const core = Object.keys(await import('../src/core.js')).sort();
  assert.deepEqual(declared('core.d.ts').sort(), core);
  const index = Object.keys(await import('../src/index.js')).sort();
  assert.deepEqual([...declared('core.d.ts'), ...declared('index.d.ts')].sort(), index);
});
