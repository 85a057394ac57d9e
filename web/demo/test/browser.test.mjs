// The demo in a real browser: Vite builds it and serves it on 127.0.0.1 (a free port);
// Debian's Chromium (headless, SwiftShader WebGL) opens each scene; a real mouse click on
// the canvas shoots a ball from the camera or breaks what is under the cursor; the test
// waits, then checks that fragments appeared, that the console and the page had no
// error, and that the canvas is not blank. Screenshots go to target/web-demo/ at the
// repository's root; the stress scene's frame time is printed.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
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
const WAIT = { timeout: 60_000 };
const SCENES = ['fracture', 'decals', 'damage', 'prefractured', 'glass', 'voronoi', 'tower', 'stress', 'bunny-drop', 'wall-collapse', 'bridge', 'house', 'glass-frame'];

let server;
let context;
let profile;

before(async () => {
  assert.ok(existsSync(CHROMIUM), `${CHROMIUM} is missing: run scripts/setup-web.sh`);
  assert.ok(existsSync(join(root, 'public/generated/prefractured.glb')), 'the pre-fractured GLB is missing: run scripts/build-web.sh');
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

/** Opens a demo URL (of `base`, the preview by default) and waits until it is ready. */
async function open(query, base = server.resolvedUrls.local[0]) {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => m.type() === 'error' && errors.push(`console: ${m.text()}`));
  page.on('pageerror', (e) => errors.push(`page: ${e.message}`));
  await page.goto(new URL(query, base).href);
  await page.waitForFunction(() => window.__shardkit?.ready === true || window.__shardkit?.errors.length > 0, null, WAIT);
  assert.deepEqual(await page.evaluate(() => window.__shardkit.errors), [], 'the scene started');
  return { page, errors };
}

const status = (page) =>
  page.evaluate(() => {
    const { targetPoint, pixelStats, pieceAt, frameLog, ...rest } = window.__shardkit;
    return rest;
  });

/** Waits until `predicate(status)` holds (it runs in the page), at most `timeout` ms. */
function until(page, predicate, arg, timeout = WAIT.timeout) {
  return page.waitForFunction(([p, a]) => new Function('s', 'a', `return (${p})(s, a)`)(window.__shardkit, a), [predicate.toString(), arg], { timeout });
}

/** Clicks with the real mouse over an object of one of `kinds`; returns the point. */
async function clickOn(page, kinds = ['destructible']) {
  // Objects move: look for one under a screen point for a while.
  const found = await page
    .waitForFunction((k) => window.__shardkit.targetPoint(k), kinds, { timeout: 10_000 })
    .then((h) => h.jsonValue(), () => null);
  const point = found ?? (await page.evaluate((k) => window.__shardkit.targetPoint(k), kinds));
  assert.ok(point, `some ${kinds.join(' or ')} is under a screen point`);
  await page.mouse.click(point.x, point.y);
  return point;
}

/** Asserts that the canvas shows a scene, not one flat colour. */
async function assertNotBlank(page) {
  const px = await page.evaluate(() => window.__shardkit.pixelStats());
  assert.ok(px.width > 100 && px.height > 100, JSON.stringify(px));
  assert.ok(px.std > 8, `luminance spread ${px.std.toFixed(2)}: the canvas looks blank`);
  assert.ok(px.colours > 16, `${px.colours} distinct colours: the canvas looks blank`);
}

async function finish(page, errors, name) {
  await assertNotBlank(page);
  // The HUD redraws four times a second: wait for the redraw after the fracture.
  await page
    .waitForFunction(() => /fracture\s+[\d.]+ ms/.test(document.getElementById('hud').textContent), null, { timeout: 10_000 })
    .catch(() => {});
  const hud = await page.textContent('#hud');
  assert.match(hud, /frame\s+[\d.]+ ms/);
  assert.match(hud, /fracture\s+[\d.]+ ms/);
  assert.match(hud, /fragments\s+\d+/);
  await page.screenshot({ path: join(shots, `${name}.png`) });
  assert.deepEqual(errors, []);
  await page.close();
}

/** Shoots at an intact object; waits until it broke; returns the status before and after. */
async function shootAndBreak(page, kinds) {
  const start = await status(page);
  await clickOn(page, kinds);
  await until(page, (s, n) => s.fractures > n, start.fractures);
  const after = await status(page);
  assert.equal(after.projectiles, start.projectiles + 1, 'the click shot a ball');
  assert.ok(after.fragmentsMade > start.fragmentsMade, `${after.fragmentsMade} fragments made`);
  assert.ok(after.fragments > start.fragments, `${after.fragments} > ${start.fragments} fragments`);
  return { start, after };
}

test('fracture: a shot breaks the bunny, then a click at the cursor breaks a fragment', async () => {
  const { page, errors } = await open('?scene=fracture&pieces=30&seed=3');
  const start = await status(page);
  assert.equal(start.scene, 'fracture');
  assert.equal(start.intact, 1, 'the intact bunny');
  assert.equal(start.fragments, 0);
  assert.ok(start.triangles > 1000);
  await assertNotBlank(page);

  // A click on the sky (over the canvas, under no panel) hits nothing.
  const sky = { x: 120, y: 160 };
  assert.equal(await page.evaluate(({ x, y }) => window.__shardkit.pieceAt(x, y), sky), null);
  assert.equal(await page.evaluate(({ x, y }) => document.elementFromPoint(x, y).id, sky), 'view');

  const { after } = await shootAndBreak(page);
  assert.equal(after.intact, 0, 'the bunny is gone');
  assert.ok(after.fragments >= 30, `${after.fragments} fragments after the first shot`);
  assert.ok(after.triangles > start.triangles, 'cut faces add triangles');
  assert.ok(after.lastFractureMs > 0);

  // Let the fragments land, then break one where the cursor is.
  await until(page, (s, n) => s.steps > n, after.steps + 90);
  await page.selectOption('#opt-click', 'break at cursor');
  const before = await status(page);
  // A fragment may still roll out from under the point between finding it and the click:
  // try again, a few times.
  let point;
  for (let attempt = 0; attempt < 4; attempt++) {
    point = await clickOn(page, ['fragment']);
    const broke = await until(page, (s, n) => s.fractures > n, before.fractures, 8000).then(() => true, () => false);
    if (broke) break;
  }
  const second = await status(page);
  assert.ok(second.fractures > before.fractures, 'a click broke a fragment');
  assert.equal(second.projectiles, before.projectiles, 'no ball this time');
  assert.ok(second.fragments > before.fragments, `${second.fragments} > ${before.fragments}`);
  assert.equal(await page.evaluate(() => location.search), '?scene=fracture&pieces=30&seed=3', 'no navigation happened');
  assert.equal(point.kind, 'fragment');
  await finish(page, errors, 'fracture');
});

test('fracture: the panel picks three.js meshes, welded; a shot breaks the Sphere, a click at the cursor the Capsule', async () => {
  const { page, errors } = await open('?scene=fracture&pieces=20&seed=3');
  const names = await page.$$eval('#opt-mesh option', (os) => os.map((o) => o.value));
  for (const m of ['three:sphere', 'three:torus', 'three:cylinder', 'three:cone', 'three:capsule', 'three:torus-knot']) {
    assert.ok(names.includes(m), `the panel offers ${m}: ${names.join(', ')}`);
  }
  assert.ok(names.includes('bunny') && names.includes('cube'), 'beside the built-ins');

  /** Picks `mesh` in the panel; waits until the scene was rebuilt with it, intact. */
  async function pick(mesh) {
    const { builds } = await status(page);
    await page.selectOption('#opt-mesh', mesh);
    await until(page, (s, n) => s.builds > n && s.intact === 1, builds);
    const start = await status(page);
    assert.equal(start.fragments, 0, `${mesh}: no fragments yet`);
    // three.js's sphere has its seam, the capsule its pole rings: welding changed them.
    assert.ok(start.hudLines.some((l) => /^welded\s+[1-9]\d* points/.test(l)), `${mesh}: ${start.hudLines.join(' | ')}`);
    await assertNotBlank(page);
    return start;
  }

  const sphere = await pick('three:sphere');
  const { after } = await shootAndBreak(page);
  assert.equal(after.intact, 0, 'the sphere is gone');
  assert.ok(after.fragments >= 20, `${after.fragments} fragments of the sphere`);
  assert.ok(after.triangles > sphere.triangles, 'cut faces add triangles');
  await page.waitForFunction(() => /welded\s+\d+ points/.test(document.getElementById('hud').textContent), null, { timeout: 10_000 });
  await page.screenshot({ path: join(shots, 'fracture-three-sphere.png') });

  const capsule = await pick('three:capsule');
  await page.selectOption('#opt-click', 'break at cursor');
  const point = await clickOn(page);
  await until(page, (s, n) => s.fractures > n, capsule.fractures);
  const broke = await status(page);
  assert.equal(point.kind, 'destructible');
  assert.equal(broke.projectiles, capsule.projectiles, 'no ball: a break at the cursor');
  assert.equal(broke.intact, 0, 'the capsule is gone');
  assert.ok(broke.fragments > capsule.fragments && broke.fragments >= 20, `${broke.fragments} fragments of the capsule`);
  assert.ok(broke.fragmentsMade > capsule.fragmentsMade);
  await finish(page, errors, 'fracture-three-capsule');
});

test('decals: a shot leaves a decal on the wall; a click at the cursor breaks it', async () => {
  const { page, errors } = await open('?scene=decals&seed=1');
  const start = await status(page);
  assert.equal(start.decals, 0);
  await clickOn(page);
  await until(page, (s) => s.decals > 0);
  const shot = await status(page);
  assert.equal(shot.fractures, 0, 'a decal, not a fracture');
  assert.equal(shot.intact, 1);
  await page.waitForFunction(() => /decals\s+[1-9]/.test(document.getElementById('hud').textContent), null, WAIT);
  await page.screenshot({ path: join(shots, 'decals-shot.png') });
  await page.selectOption('#opt-click', 'break at cursor');
  await clickOn(page);
  await until(page, (s) => s.fractures > 0);
  const broke = await status(page);
  assert.ok(broke.fragments > 10, `${broke.fragments} fragments`);
  await finish(page, errors, 'decals');
});

test('damage: a shot and a click swap the crate to its damaged models; a third click breaks it', async () => {
  const { page, errors } = await open('?scene=damage&seed=1');
  assert.equal((await status(page)).damageModel, 0);
  await clickOn(page);
  await until(page, (s) => s.damageModel === 1);
  await page.screenshot({ path: join(shots, 'damage-1.png') });
  await page.selectOption('#opt-click', 'break at cursor');
  await clickOn(page);
  await until(page, (s) => s.damageModel === 2);
  assert.equal((await status(page)).fractures, 0);
  await page.screenshot({ path: join(shots, 'damage-2.png') });
  await clickOn(page);
  await until(page, (s) => s.fractures > 0);
  const broke = await status(page);
  // 12 planar pieces or more, near the impact; the tiny ones merge into their
  // neighbours' bodies.
  assert.ok(broke.fragments >= 2 && broke.fragmentsMade === broke.fragments, `${broke.fragments} fragments`);
  await finish(page, errors, 'damage');
});

test('prefractured: a shot swaps the torus to the fragments the build made', async () => {
  const manifest = JSON.parse(readFileSync(join(root, 'public/generated/prefractured.json'), 'utf8'));
  const pieces = manifest.pieces;
  assert.ok(Number.isInteger(pieces) && pieces > 1, `the manifest says ${pieces} pieces`);
  const { page, errors } = await open('?scene=prefractured&seed=1');
  const { after } = await shootAndBreak(page);
  assert.equal(after.fragmentsMade, pieces, `the ${pieces} fragments of the GLB`);
  await finish(page, errors, 'prefractured');
});

for (const name of ['glass', 'voronoi', 'tower']) {
  test(`${name}: a shot breaks the named scene's object (its scripted shot left out)`, async () => {
    const { page, errors } = await open(`?scene=${name}&seed=2`);
    await until(page, (s) => s.steps >= 60);
    const quiet = await status(page);
    if (name !== 'tower') assert.equal(quiet.fractures, 0, 'nothing breaks by itself');
    await shootAndBreak(page);
    await finish(page, errors, name);
  });
}

for (const name of ['stress', 'bunny-drop']) {
  test(`${name}: the drop breaks things, a click shoots a ball; frame time`, async () => {
    const { page, errors } = await open(`?scene=${name}&seed=2`);
    // These scenes break as they land; the shot flies into what is left.
    await clickOn(page, ['destructible', 'fragment']);
    await until(page, (s) => s.projectiles === 1 && s.fractures > 0);
    await until(page, (s, n) => s.steps > n, 150);
    const after = await status(page);
    assert.ok(after.fragmentsMade > 0 && after.fragments > 0, `${after.fragments} fragments`);
    if (name === 'stress') {
      // The frame time after the drop, over 4 s of frames.
      await page.waitForTimeout(4000);
      const log = await page.evaluate(() => window.__shardkit.frameLog.slice(-240));
      const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
      const p90 = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length * 0.9)];
      const dts = log.map((f) => f.dt);
      const steps = log.map((f) => f.stepMs);
      console.log(
        `stress scene under SwiftShader (960×640): frame ${median(dts).toFixed(1)} ms median, ${p90(dts).toFixed(1)} ms p90; ` +
          `physics + fracture ${median(steps).toFixed(1)} ms a frame; ${log.at(-1).fragments} fragments, ${log.length} frames`,
      );
      assert.ok(log.length > 10, 'frames were drawn');
      // Issue 14: the HUD graphs the last seconds of frames and shows the worst frame and
      // the worst frame with a fracture.
      const hud = await page.evaluate(() => {
        const s = window.__shardkit;
        const c = document.getElementById('hud-graph');
        const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let lit = 0;
        for (let i = 3; i < px.length; i += 4) if (px[i] > 0) lit++;
        const hits = s.frameLog.filter((f) => f.fractured).map((f) => f.dt);
        return { text: document.getElementById('hud').textContent, graph: s.hudGraph, lit, area: c.width * c.height, worstHit: s.worstFractureFrameMs, hits };
      });
      assert.ok(hud.graph && hud.graph.frames > 10, `the graph shows frames: ${JSON.stringify(hud.graph)}`);
      assert.ok(hud.lit > 0.05 * hud.area, `the graph has bars: ${hud.lit} of ${hud.area} pixels drawn`);
      assert.match(hud.text, /worst 5 s +\d+\.\d ms/);
      assert.match(hud.text, /worst hit +\d+\.\d ms/);
      assert.ok(hud.worstHit > 0 && hud.hits.every((dt) => dt <= hud.worstHit), `worst hit ${hud.worstHit} ms covers the logged fracture frames`);
      console.log(
        `stress scene: worst frame with a fracture ${hud.worstHit.toFixed(1)} ms, ${(hud.worstHit / median(dts)).toFixed(1)}× the median frame ` +
          '(the fracture runs on the page\'s thread: issue 14 item 5 is open)',
      );
    }
    await finish(page, errors, name);
  });
}

test('wall-collapse: a click shoots the scene\'s own ball (0.25 m), which knocks bricks free (issue 15)', async () => {
  const { page, errors } = await open('?scene=wall-collapse&seed=1');
  await until(page, (s) => s.bonds > 0);
  const start = await status(page);
  assert.equal(start.bondsBroken, 0, 'unscripted: nothing broke before the click');
  assert.equal(await page.evaluate(() => Number(document.getElementById('opt-ball-radius').value)), 0.25, 'the scene\'s ball radius');
  await clickOn(page, ['structure']);
  // The default 0.1 m ball breaks 2 bonds of 237 here and frees no brick.
  await until(page, (s) => s.islands > 1);
  const after = await status(page);
  assert.equal(after.projectiles, start.projectiles + 1, 'the click shot a ball');
  await assertNotBlank(page);
  await page.screenshot({ path: join(shots, 'wall-collapse-click.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('wall-collapse: the bonds toggle draws the bonds, and the shot breaks some (issue 15)', async () => {
  const { page, errors } = await open('?scene=wall-collapse&seed=2&scripted=1&bonds=1');
  await until(page, (s) => s.bondSegments > 0);
  const first = await status(page);
  await until(page, (s) => s.bondsBroken > 0);
  await until(page, (s, n) => s.bondSegments < n, first.bondSegments);
  const after = await status(page);
  assert.ok(after.bondSegments < first.bondSegments, `${first.bondSegments} bonds drawn, then ${after.bondSegments}`);
  await page.waitForFunction(() => /bonds\s+\d+ hold/.test(document.getElementById('hud').textContent), null, { timeout: 10_000 });
  await assertNotBlank(page);
  await page.screenshot({ path: join(shots, 'wall-collapse.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('the package fractures in a Web Worker in the built page, as on the main thread', async () => {
  const { page, errors } = await open('?scene=fracture&seed=1');
  const r = await page.evaluate(() =>
    window.__shardkit.fractureInWorker('bunny', { fractureMethod: 'voronoi', fragmentCount: 24, seed: 5 }),
  );
  assert.ok(r.fragments >= 24, `${r.fragments} fragments`);
  // The same wasm in the worker: the same fragments as on the page's thread.
  assert.equal(r.fragments, r.hereFragments);
  assert.equal(r.triangles, r.hereTriangles);
  console.log(`# worker fracture of the bunny into ${r.fragments} Voronoi cells: ${r.ms.toFixed(1)} ms, round trip`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the dev server serves the linked package, its wasm and the scenes', async () => {
  const dev = await createServer({ root, logLevel: 'warn', server: { host: '127.0.0.1', port: 0 } });
  await dev.listen();
  try {
    const { page, errors } = await open('?scene=fracture&method=voronoi&pieces=12', dev.resolvedUrls.local[0]);
    const { after } = await shootAndBreak(page);
    assert.ok(after.fragments >= 12, `${after.fragments} fragments`);
    assert.deepEqual(errors, []);
    await page.close();
  } finally {
    await dev.close();
  }
});

test('an unknown scene says which scenes exist', async () => {
  const page = await context.newPage();
  await page.goto(new URL('?scene=nope', server.resolvedUrls.local[0]).href);
  await page.waitForSelector('#message:not([hidden])');
  assert.equal(await page.textContent('#message'), `Unknown scene "nope". Scenes: ${SCENES.join(', ')}.`);
  await page.close();
});
