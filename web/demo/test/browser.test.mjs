// The demo in a real browser: Vite builds it and serves it on 127.0.0.1 (a free port);
// Debian's Chromium (headless, SwiftShader WebGL) opens the "fracture" scene; real mouse
// clicks break the bunny and then a fragment, in the worker and on the main thread.
// Screenshots go to target/web-demo/ at the repository's root.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { build, createServer, preview } from 'vite';

const root = fileURLToPath(new URL('..', import.meta.url));
const shots = resolve(root, '../../target/web-demo');
const CHROMIUM = '/usr/bin/chromium';
const ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
];

let server;
let context;
let profile;

before(async () => {
  assert.ok(existsSync(CHROMIUM), `${CHROMIUM} is missing: run scripts/setup-web.sh`);
  await build({ root, logLevel: 'warn' });
  server = await preview({ root, logLevel: 'warn', preview: { host: '127.0.0.1', port: 0, strictPort: false } });
  profile = mkdtempSync(join(tmpdir(), 'shardkit-demo-'));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: ARGS,
    viewport: { width: 960, height: 640 },
  });
  mkdirSync(shots, { recursive: true });
});

after(async () => {
  await context?.close();
  await server?.close();
  if (profile) rmSync(profile, { recursive: true, force: true });
});

/** Opens a demo URL (of `base`, the preview by default); collects console and page errors. */
async function open(query, base = server.resolvedUrls.local[0]) {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => m.type() === 'error' && errors.push(`console: ${m.text()}`));
  page.on('pageerror', (e) => errors.push(`page: ${e.message}`));
  await page.goto(new URL(query, base).href);
  return { page, errors };
}

const status = (page) =>
  page.evaluate(() => {
    const { pickablePoint, pixelStats, pieceAt, ...rest } = window.__shardkit;
    return rest;
  });

/** Clicks with the real mouse over a piece; waits until that fracture is done. */
async function clickPiece(page) {
  const before = await status(page);
  const point = await page.evaluate(() => window.__shardkit.pickablePoint());
  assert.ok(point, 'some piece is under a screen point');
  await page.mouse.click(point.x, point.y);
  await page.waitForFunction((n) => window.__shardkit.fractures > n && !window.__shardkit.animating, before.fractures, { timeout: 60_000 });
  return { before, after: await status(page), point };
}

/** Asserts that the canvas shows a scene, not one flat colour. */
async function assertNotBlank(page) {
  const px = await page.evaluate(() => window.__shardkit.pixelStats());
  assert.ok(px.width > 100 && px.height > 100, JSON.stringify(px));
  assert.ok(px.std > 8, `luminance spread ${px.std.toFixed(2)}: the canvas looks blank`);
  assert.ok(px.colours > 50, `${px.colours} distinct colours: the canvas looks blank`);
}

for (const [mode, query, inWorker] of [
  ['in a worker', '?scene=fracture&pieces=30&seed=3', true],
  ['on the main thread', '?scene=fracture&pieces=30&seed=3&worker=0', false],
]) {
  test(`fracture scene ${mode}: clicks break the bunny, then a fragment`, async () => {
    const { page, errors } = await open(query);
    await page.waitForFunction(() => window.__shardkit?.ready === true, null, { timeout: 60_000 });
    const start = await status(page);
    assert.equal(start.scene, 'fracture');
    assert.equal(start.fragments, 1, 'the intact bunny');
    assert.ok(start.triangles > 1000);
    assert.equal(await page.isChecked('#opt-in-a-worker'), inWorker);
    await assertNotBlank(page);

    // A click on the sky (over the canvas, under no panel) breaks nothing.
    const sky = { x: 120, y: 160 };
    assert.equal(await page.evaluate(({ x, y }) => window.__shardkit.pieceAt(x, y), sky), null);
    assert.equal(await page.evaluate(({ x, y }) => document.elementFromPoint(x, y).id, sky), 'view');
    await page.mouse.click(sky.x, sky.y);
    await page.waitForTimeout(300);
    assert.equal((await status(page)).fractures, 0);

    const first = await clickPiece(page);
    assert.equal(first.point.name, 'bunny');
    assert.ok(first.after.fragments >= 30, `${first.after.fragments} fragments after the first click`);
    assert.ok(first.after.triangles > start.triangles, 'cut faces add triangles');
    assert.ok(first.after.lastFractureMs > 0);
    await assertNotBlank(page);
    await page.screenshot({ path: join(shots, `fracture-${mode.replaceAll(' ', '-')}.png`) });

    const second = await clickPiece(page);
    assert.match(second.point.name, /^fragment /);
    assert.equal(await page.evaluate(() => location.search), query, 'no navigation happened');
    assert.ok(second.after.fragments > first.after.fragments, `${second.after.fragments} > ${first.after.fragments}`);

    const hud = await page.textContent('#hud');
    assert.match(hud, /fragments\s+\d+/);
    assert.match(hud, /fracture\s+[\d.]+ ms/);
    assert.deepEqual(errors, []);
    await page.close();
  });
}

test('the dev server serves the linked package, its wasm and its worker', async () => {
  const dev = await createServer({ root, logLevel: 'warn', server: { host: '127.0.0.1', port: 0 } });
  await dev.listen();
  try {
    const { page, errors } = await open('?scene=fracture&method=voronoi&pieces=12', dev.resolvedUrls.local[0]);
    await page.waitForFunction(() => window.__shardkit?.ready === true, null, { timeout: 60_000 });
    const { after } = await clickPiece(page);
    assert.ok(after.fragments >= 12, `${after.fragments} fragments`);
    assert.deepEqual(errors, []);
    await page.close();
  } finally {
    await dev.close();
  }
});

test('an unknown scene says which scenes exist', async () => {
  const { page } = await open('?scene=nope');
  await page.waitForSelector('#message:not([hidden])');
  assert.match(await page.textContent('#message'), /Unknown scene "nope"\. Scenes: fracture\./);
  await page.close();
});
