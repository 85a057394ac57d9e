// The loop every scene shares: the scene builds a World (shardkit's physics); each frame
// steps it; a click shoots a ball from the camera (default) or breaks what is under the
// cursor; the panel sets the options, the HUD and `window.__shardkit` show the counts.
import { Box3, BufferAttribute, BufferGeometry, LineBasicMaterial, LineSegments, Raycaster, Vector2, Vector3 } from 'three';
import { World } from 'shardkit';
import { createStage, demoMaterials } from './stage.js';

/** Pointer travel (px) under which a press and release is a click, not an orbit drag. */
const CLICK_SLOP = 5;
/** The ball a click shoots: steel, of the panel's radius (a scene may give its own default). */
const BALL_DENSITY = 7800;
/** Frames kept for the frame-time figures the browser tests print. */
const FRAME_LOG = 600;

/** The panel's material fields, and their defaults unless a scene gives its own. */
const FIELDS = ['method', 'pieces', 'impact radius', 'axes', 'strength', 're-fracture depth'];

function addPanel(panel, params, module) {
  const d = module.defaults ?? {};
  const p = (name, fallback) => params.get(name) ?? fallback;
  panel.select('click', ['shoot', 'break at cursor'], p('click', 'shoot') === 'break' ? 'break at cursor' : 'shoot');
  panel.number('ball speed', Number(p('speed', d.speed ?? 35)), { min: 1, max: 500 });
  panel.number('ball radius', Number(p('ball', d.ball ?? 0.1)), { min: 0.05, max: 1, step: 0.05 });
  panel.number('seed', Number(p('seed', 1)), { min: 0 });
  panel.select('method', ['planar', 'voronoi', 'glass'], p('method', d.method ?? 'voronoi'));
  panel.number('pieces', Number(p('pieces', d.pieces ?? 20)), { min: 1, max: 2000 });
  panel.number('impact radius', Number(p('radius', d.radius ?? 0.3)), { min: 0, step: 0.05 });
  for (const axis of ['x', 'y', 'z']) panel.checkbox(`${axis} planes`, !(p('axes', 'xyz').indexOf(axis) < 0));
  panel.number('strength', Number(p('strength', d.strength ?? 2000)), { min: 1, step: 100 });
  panel.number('re-fracture depth', Number(p('depth', d.depth ?? 1)), { min: 0, max: 8 });
  const uses = new Set(module.fields ?? []);
  for (const f of FIELDS) {
    if (uses.has(f)) continue;
    if (f === 'axes') for (const a of ['x', 'y', 'z']) panel.hide(`${a} planes`);
    else panel.hide(f);
  }
  if (module.fieldsNote) panel.note(module.fieldsNote);
}

/** The panel's material options, for the fields the scene uses. */
function panelMaterial(panel, fields) {
  const m = {};
  const uses = new Set(fields ?? []);
  if (uses.has('method')) m.method = panel.value('method');
  if (uses.has('pieces')) m.pieces = panel.value('pieces');
  if (uses.has('impact radius')) m.radius = panel.value('impact radius');
  if (uses.has('axes') && m.method === 'planar') m.axes = { x: panel.value('x planes'), y: panel.value('y planes'), z: panel.value('z planes') };
  if (uses.has('strength')) m.strength = panel.value('strength');
  if (uses.has('re-fracture depth')) m.maxDepth = panel.value('re-fracture depth') + 1;
  return m;
}

/**
 * Runs the scene `module` ({ title, view, fields, defaults, build }): `build({ World,
 * materials, material, seed, params, panel })` returns its World.
 */
export async function runScene(module, { renderer, canvas, panel, status, params, showMessage }) {
  const stage = createStage(canvas, module.view);
  const { scene, camera, controls } = stage;
  const materials = demoMaterials();
  addPanel(panel, params, module);
  module.panel?.(panel, params);
  let world = null;
  const kinds = new Map();
  const decals = new Map();

  Object.assign(status, {
    fragments: 0,
    fragmentsMade: 0,
    triangles: 0,
    fractures: 0,
    lastFractureMs: null,
    lastColliderMs: null,
    decals: 0,
    damageModel: null,
    projectiles: 0,
    clicks: 0,
    intact: 0,
    steps: 0,
    builds: 0,
    frameLog: [],
    worstFractureFrameMs: null,
    hudGraph: null,
    hudLines: [],
    bonds: null,
    bondsBroken: 0,
    islands: 0,
  });

  function say(e) {
    console.warn(e);
    showMessage(`${e.name}: ${e.message}`);
    setTimeout(() => (document.getElementById('message').hidden = true), 4000);
  }

  function countKinds() {
    let intact = 0;
    for (const k of kinds.values()) if (k === 'destructible') intact++;
    status.intact = intact;
    status.decals = [...decals.values()].reduce((a, b) => a + b, 0);
    status.hudLines = [
      ...(module.showsDecals ? [`decals     ${status.decals}`] : []),
      ...(status.damageModel !== null ? [`damage     model ${status.damageModel} of 2`] : []),
      ...(status.bonds !== null ? [`bonds      ${status.bonds} hold, ${status.bondsBroken} broken, ${status.islands} islands`] : []),
      ...(module.hudLines?.() ?? []),
    ];
  }

  async function reset() {
    const material = panelMaterial(panel, module.fields);
    const seed = panel.value('seed');
    let next;
    try {
      next = await module.build({ World, materials, material, seed, params, panel });
    } catch (e) {
      say(e);
      return;
    }
    if (world) {
      scene.remove(world.root);
      world.dispose();
    }
    world = next;
    kinds.clear();
    decals.clear();
    status.triangles = 0;
    for (const id of world.ids()) {
      const info = world.info(id);
      kinds.set(id, info.kind);
      status.triangles += info.triangles;
    }
    status.fragments = [...kinds.values()].filter((k) => k === 'fragment').length;
    world.on('added', (e) => kinds.set(e.id, e.kind));
    world.on('removed', (e) => {
      kinds.delete(e.id);
      decals.delete(e.id);
    });
    world.on('decal', (e) => decals.set(e.id, e.decals));
    world.on('meshchanged', (e) => {
      status.damageModel = e.model ?? null;
      decals.set(e.id, 0);
    });
    world.on('fracture', (f) => {
      status.fractures++;
      status.fragmentsMade += f.fragments.length;
      status.lastFractureMs = f.fractureMs;
      status.lastColliderMs = f.colliderMs;
    });
    status.damageModel = module.damage ? 0 : null;
    status.bonds = null;
    scene.add(world.root);
    countKinds();
    status.builds++;
  }
  panel.button('reset', () => reset());
  // The structures' bonds that hold, drawn as lines from fragment to fragment (and to the
  // anchor for a bond to the world) when toggled on (or `?bonds=1`).
  const bondLines = new LineSegments(new BufferGeometry(), new LineBasicMaterial({ color: 0xffd040, depthTest: false }));
  bondLines.renderOrder = 10;
  bondLines.visible = params.get('bonds') === '1';
  scene.add(bondLines);
  status.bondSegments = 0;
  function drawBonds() {
    if (!bondLines.visible || !world) return;
    const segments = world.bondSegments();
    bondLines.geometry.setAttribute('position', new BufferAttribute(segments, 3));
    bondLines.geometry.computeBoundingSphere();
    status.bondSegments = segments.length / 6;
  }
  panel.button('bonds', () => {
    bondLines.visible = !bondLines.visible;
    status.bondSegments = 0;
    drawBonds();
  });
  panel.onChange((label) => {
    if (label !== 'click' && label !== 'ball speed' && label !== 'ball radius') reset();
  });

  const raycaster = new Raycaster();
  const pointer = new Vector2();
  /** What world object is under a screen point: { id, kind, point } or null. */
  function pick(clientX, clientY) {
    const r = canvas.getBoundingClientRect();
    pointer.set(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(pointer, camera);
    for (const hit of raycaster.intersectObject(world.root, true)) {
      const id = world.idOf(hit.object);
      if (id !== undefined) return { id, kind: kinds.get(id), point: hit.point };
    }
    return null;
  }

  function click(clientX, clientY) {
    if (!world) return;
    status.clicks++;
    const r = canvas.getBoundingClientRect();
    pointer.set(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(pointer, camera);
    const dir = raycaster.ray.direction.clone();
    const speed = panel.value('ball speed');
    const ball = { radius: panel.value('ball radius'), density: BALL_DENSITY };
    try {
      if (panel.value('click') === 'shoot') {
        const origin = camera.position.clone().addScaledVector(dir, 0.3);
        world.spawnProjectile({ origin, velocity: dir.multiplyScalar(speed), ...ball });
        status.projectiles++;
      } else {
        const hit = pick(clientX, clientY);
        if (hit && (hit.kind === 'destructible' || hit.kind === 'fragment')) {
          const mass = (4 / 3) * Math.PI * ball.radius ** 3 * ball.density;
          world.breakAt(hit.id, hit.point, dir.multiplyScalar(mass * speed * 0.2));
        }
      }
    } catch (e) {
      say(e);
    }
  }

  let down = null;
  canvas.addEventListener('pointerdown', (e) => (down = e.button === 0 ? [e.clientX, e.clientY] : null));
  canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > CLICK_SLOP) return;
    down = null;
    click(e.clientX, e.clientY);
  });

  // For the browser tests: a screen point over an object of one of `kinds`, what is under
  // a screen point, and the rendered pixels' spread.
  status.targetPoint = (wanted = ['destructible']) => {
    const r = canvas.getBoundingClientRect();
    const box = new Box3();
    const c = new Vector3();
    const at = (id, p) => {
      p.project(camera);
      const x = r.left + ((p.x + 1) / 2) * r.width;
      const y = r.top + ((1 - p.y) / 2) * r.height;
      if (x < r.left + 2 || x > r.right - 2 || y < r.top + 2 || y > r.bottom - 2) return null;
      const hit = pick(x, y);
      return hit?.id === id && document.elementFromPoint(x, y) === canvas ? { x, y, id, kind: hit.kind } : null;
    };
    for (const id of world.ids()) {
      if (!wanted.includes(kinds.get(id))) continue;
      const object = world.get(id);
      // Its bounding box's centre, else points of its surface pulled towards it (a
      // torus's centre is its hole).
      const centre = box.setFromObject(object).getCenter(new Vector3());
      const found = at(id, c.copy(centre));
      if (found) return found;
      const mesh = object.children.find((m) => m.name === 'mesh');
      const positions = mesh.geometry.getAttribute('position');
      for (let i = 0; i < positions.count; i += Math.max(1, Math.floor(positions.count / 24))) {
        c.fromBufferAttribute(positions, i).applyMatrix4(mesh.matrixWorld).lerp(centre, 0.2);
        const hit = at(id, c);
        if (hit) return hit;
      }
    }
    return null;
  };
  status.pieceAt = (x, y) => pick(x, y)?.kind ?? null;
  status.pixelStats = () => {
    renderer.render(scene, camera);
    const gl = renderer.getContext();
    const [w, h] = [gl.drawingBufferWidth, gl.drawingBufferHeight];
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let sum = 0;
    let sum2 = 0;
    const colours = new Set();
    for (let i = 0; i < px.length; i += 4) {
      const l = 0.2126 * px[i] + 0.7152 * px[i + 1] + 0.0722 * px[i + 2];
      sum += l;
      sum2 += l * l;
      colours.add((px[i] >> 3) | ((px[i + 1] >> 3) << 5) | ((px[i + 2] >> 3) << 10));
    }
    const n = w * h;
    return { width: w, height: h, mean: sum / n, std: Math.sqrt(Math.max(0, sum2 / n - (sum / n) ** 2)), colours: colours.size };
  };

  await reset();
  if (!world) throw new Error(`the scene "${module.title}" could not be built`);
  return {
    scene,
    camera,
    resize(w, h) {
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
    },
    update(now, dt) {
      const reports = world.advance(dt / 1000);
      let stepMs = 0;
      let fractured = false;
      for (const r of reports) {
        stepMs += r.physicsMs + r.fractureMs;
        fractured ||= r.fractures.length > 0 || r.splits > 0;
        status.fragments = r.fragments;
        status.triangles = r.triangles;
        if (r.bonds > 0 || r.bondsBroken > 0) {
          status.bonds = r.bonds;
          status.bondsBroken = r.bondsBroken;
          status.islands = r.islands;
        }
      }
      drawBonds();
      status.steps += reports.length;
      status.frameLog.push({ dt, stepMs, steps: reports.length, fragments: status.fragments, fractured });
      if (fractured) status.worstFractureFrameMs = Math.max(status.worstFractureFrameMs ?? 0, dt);
      if (status.frameLog.length > FRAME_LOG) status.frameLog.shift();
      countKinds();
      controls.update();
    },
  };
}
