// The demo's shell: a renderer, a scene switcher (`?scene=NAME`), the options panel and
// the HUD. Each scene is a module under ./scenes with { title, create(context) }.
import { WebGLRenderer } from 'three';
import { Hud } from './hud.js';
import { Panel } from './panel.js';
import * as fracture from './scenes/fracture.js';

/** The scenes, by the name `?scene=` takes; the first is the default. */
const SCENES = { fracture };

/** What the browser tests read: counts, timings and errors (see test/browser.test.mjs). */
const status = {
  scene: null,
  ready: false,
  fragments: 0,
  triangles: 0,
  fractures: 0,
  lastFractureMs: null,
  busy: false,
  animating: false,
  errors: [],
};
window.__shardkit = status;

function showMessage(text) {
  const el = document.getElementById('message');
  el.textContent = text;
  el.hidden = false;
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
  const renderer = new WebGLRenderer({ canvas, antialias: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  const hud = new Hud(document.getElementById('hud'));
  const panel = new Panel(document.getElementById('panel'));
  const scene = await module.create({ renderer, canvas, hud, panel, status, params, showMessage });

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
