// The demo's shell: a renderer, a scene switcher (`?scene=NAME`), the options panel and
// the HUD. Each scene is a module under ./scenes with { title, view, fields, build }, run
// by ./physics.js.
import { checkClosed, fracture as fractureHere, fractureInWorker } from 'shardkit';
import { WebGLRenderer } from 'three';
import { Hud } from './hud.js';
import { meshGeometry } from './meshes.js';
import { Panel } from './panel.js';
import { runScene } from './physics.js';
import * as damage from './scenes/damage.js';
import * as decals from './scenes/decals.js';
import * as fracture from './scenes/fracture.js';
import { bridge, bunnyDrop, glass, glassFrame, house, stress, tower, voronoi, wallCollapse } from './scenes/named.js';
import * as prefractured from './scenes/prefractured.js';

/** The scenes, by the name `?scene=` takes; the first is the default. */
const SCENES = {
  fracture,
  decals,
  damage,
  prefractured,
  glass,
  voronoi,
  tower,
  stress,
  'bunny-drop': bunnyDrop,
  'wall-collapse': wallCollapse,
  bridge,
  house,
  'glass-frame': glassFrame,
};

/** What the browser tests read: counts, timings and errors (see test/browser.test.mjs). */
const status = {
  scene: null,
  ready: false,
  errors: [],
};
window.__shardkit = status;

/**
 * For the browser tests: breaks mesh `name` (of ./meshes.js) with `options` in the package's Web
 * Worker and on this thread; checks every fragment closed; returns both counts and the
 * worker's time. (The World fractures inside its step, on this thread; large meshes
 * broken outside a world go to the worker.)
 */
status.fractureInWorker = async (name, options) => {
  const geometry = meshGeometry(name);
  const t = performance.now();
  const inWorker = await fractureInWorker(geometry, options);
  const ms = performance.now() - t;
  for (const g of inWorker) checkClosed(g);
  const here = fractureHere(geometry, options);
  const triangles = (gs) => gs.reduce((n, g) => n + g.index.count / 3, 0);
  return { fragments: inWorker.length, triangles: triangles(inWorker), ms, hereFragments: here.length, hereTriangles: triangles(here) };
};

function showMessage(text) {
  const el = document.getElementById('message');
  el.textContent = text;
  el.hidden = false;
}

/** Whether WebGL is drawn in software here (SwiftShader, llvmpipe). */
function softwareRenderer() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return false;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(name);
}

function sceneLinks(current) {
  const nav = document.getElementById('scenes');
  for (const [name, scene] of Object.entries(SCENES)) {
    const a = document.createElement('a');
    a.href = `?scene=${name}`;
    a.textContent = scene.title;
    if (name === current) a.setAttribute('aria-current', 'page');
    nav.append(a);
  }
}

async function start() {
  const params = new URLSearchParams(location.search);
  const name = params.get('scene') ?? Object.keys(SCENES)[0];
  sceneLinks(name);
  const module = SCENES[name];
  if (!module) {
    showMessage(`Unknown scene "${name}". Scenes: ${Object.keys(SCENES).join(', ')}.`);
    status.errors.push(`unknown scene ${name}`);
    return;
  }
  status.scene = name;
  const canvas = document.getElementById('view');
  // Multisampling costs a software renderer (SwiftShader, as in headless browsers) about
  // as much as drawing several times: leave it out there (or with `?aa=0`).
  const antialias = params.get('aa') !== '0' && !softwareRenderer();
  const renderer = new WebGLRenderer({ canvas, antialias });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  const hud = new Hud(document.getElementById('hud'));
  const panel = new Panel(document.getElementById('panel'));
  const scene = await runScene(module, { renderer, canvas, panel, status, params, showMessage });

  const resize = () => {
    renderer.setSize(window.innerWidth, window.innerHeight, false);
    scene.resize(window.innerWidth, window.innerHeight);
  };
  window.addEventListener('resize', resize);
  resize();

  let last = performance.now();
  renderer.setAnimationLoop((now) => {
    const dt = now - last;
    last = now;
    scene.update(now, dt);
    renderer.render(scene.scene, scene.camera);
    hud.frame(dt, status);
  });
  status.ready = true;
}

start().catch((e) => {
  console.error(e);
  status.errors.push(String(e?.message ?? e));
  showMessage(`The demo failed to start: ${e?.message ?? e}`);
});
