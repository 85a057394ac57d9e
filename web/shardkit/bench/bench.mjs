// Fracture of bunny-small (35,032 triangles) into 100 planar pieces: the wasm in Node, the
// wasm in headless Chromium (cold, and after `warmUp()`), and the native core, with the
// ratio to native. "first" is the first call (the rest follow one warm-up call). Prints numbers;
// asserts nothing.
//
//   node bench/bench.mjs [--pieces 100] [--repeat 5] [--no-native] [--no-browser]
//
// The mesh is ../shared/meshes/bunny-small.obj beside the repository (or SHARDKIT_MESHES);
// without it the benchmark says so and stops. The native figure comes from
// `cargo run --release -p shardkit-wasm --example native_fracture` (same options).
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { Solid } from '../src/core.js';
import { readObj } from './obj.mjs';
import { timeFracture } from './time.mjs';
import { serve } from './serve.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const pkg = resolve(here, '..');
const repo = resolve(pkg, '../..');
const { values: args } = parseArgs({
  options: {
    pieces: { type: 'string', default: '100' },
    repeat: { type: 'string', default: '5' },
    'no-native': { type: 'boolean', default: false },
    'no-browser': { type: 'boolean', default: false },
  },
});
const pieces = Number(args.pieces);
const repeat = Number(args.repeat);
const meshes = process.env.SHARDKIT_MESHES ?? resolve(repo, '../shared/meshes');
const meshPath = join(meshes, 'bunny-small.obj');
const chromiumPath = '/usr/bin/chromium';
const scene = `bunny-small/planar/${pieces}`;

if (!existsSync(meshPath)) {
  console.log(`bench: skipped: ${meshPath} is absent (set SHARDKIT_MESHES to the meshes folder)`);
  process.exit(0);
}

const rows = [];
const mesh = readObj(readFileSync(meshPath, 'utf8'));
rows.push(['wasm, Node ' + process.version, timeFracture(Solid, mesh, { pieces, repeat })]);

if (!args['no-browser']) {
  if (!existsSync(chromiumPath)) {
    console.log(`bench: browser case skipped: ${chromiumPath} is absent (scripts/setup-web.sh installs it)`);
  } else {
    rows.push(['wasm, Chromium (headless)', await inBrowser(false)]);
    rows.push(['wasm, Chromium, after warmUp()', await inBrowser(true)]);
  }
}

let native = null;
if (!args['no-native']) {
  const r = spawnSync(
    'cargo',
    ['run', '--quiet', '--release', '-p', 'shardkit-wasm', '--example', 'native_fracture', '--', meshPath, String(pieces), String(repeat + 1)],
    { cwd: repo, encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] },
  );
  if (r.status === 0) {
    native = JSON.parse(r.stdout.trim().split('\n').pop());
    rows.push(['native (release, 1 thread)', native]);
  } else {
    console.log(`bench: native case failed (exit ${r.status})`);
  }
}

const fmt = (x) => (typeof x === 'number' ? x.toFixed(1) : '—');
console.log(`\n${scene}: ${mesh.indices.length / 3} triangles in, seed 1, ${repeat} timed runs after one warm-up`);
console.log('| case | fragments | first ms | median ms | min ms | median / native | min / native |');
console.log('|---|---|---|---|---|---|---|');
for (const [name, r] of rows) {
  if (r.error) {
    console.log(`| ${name} | error: ${r.error} | | | | |`);
    continue;
  }
  const ratio = (key) => (native && r !== native ? `${(r[key] / native[key]).toFixed(2)}×` : '—');
  console.log(`| ${name} | ${r.fragments} | ${fmt(r.first_ms)} | ${fmt(r.median_ms)} | ${fmt(r.min_ms)} | ${ratio('median_ms')} | ${ratio('min_ms')} |`);
}

/** The case in a fresh headless Chromium page; `warm`: after `warmUp()`. */
async function inBrowser(warm) {
  const { chromium } = await import('playwright-core');
  const server = await serve(pkg, { '/mesh.obj': meshPath });
  const profile = mkdtempSync(join(tmpdir(), 'shardkit-bench-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
    ],
  });
  try {
    const page = await context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(`${server.url}/bench/page.html?pieces=${pieces}&repeat=${repeat}&warm=${warm ? 1 : 0}`);
    await page.waitForFunction(() => window.__result !== undefined, null, { timeout: 120_000 });
    const result = await page.evaluate(() => window.__result);
    return errors.length ? { error: errors.join('; ') } : result;
  } finally {
    await context.close();
    await server.close();
    rmSync(profile, { recursive: true, force: true });
  }
}
