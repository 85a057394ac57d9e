// Scene "fracture": the built-in bunny on a ground plane. A click raycasts the pieces and
// breaks the one hit at the hit point, with the panel's options; its fragments fly apart
// along their centroids' offsets (an exploded view eased in, not a simulation), inside
// faces in their own material. In a worker by default (`?worker=0`: on this thread).
import {
  Color,
  DirectionalLight,
  GridHelper,
  Group,
  HemisphereLight,
  Mesh,
  MeshStandardMaterial,
  PerspectiveCamera,
  PlaneGeometry,
  Raycaster,
  Scene,
  Vector2,
  Vector3,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { ShardkitWorker, builtin, builtinNames, fragmentInfo, prepare, warmUp } from 'shardkit';

export const title = 'Real-time fracture';

const EXPLODE_MS = 700;
/** Pointer travel (px) under which a press and release is a click, not an orbit drag. */
const CLICK_SLOP = 5;
const BACKGROUND = 0x2a3038;

const easeOutCubic = (t) => 1 - (1 - t) ** 3;

export async function create({ renderer, canvas, panel, status, params, showMessage }) {
  const scene = new Scene();
  scene.background = new Color(BACKGROUND);
  const camera = new PerspectiveCamera(45, 1, 0.05, 100);
  camera.position.set(0.4, 1.3, 3.1);
  const controls = new OrbitControls(camera, canvas);
  controls.target.set(0, 0.55, 0);
  controls.update();

  scene.add(new HemisphereLight(0xdde6ff, 0x3a3228, 1.6));
  const sun = new DirectionalLight(0xffffff, 2.2);
  sun.position.set(2, 4, 3);
  scene.add(sun);
  const ground = new Mesh(new PlaneGeometry(12, 12).rotateX(-Math.PI / 2), new MeshStandardMaterial({ color: 0x59606a, roughness: 1 }));
  scene.add(ground, new GridHelper(12, 24, 0x6c737d, 0x4a5058));

  const materials = [
    new MeshStandardMaterial({ color: 0xd9d3c5, roughness: 0.55 }), // outside (group 0)
    new MeshStandardMaterial({ color: 0xe0562b, roughness: 0.85 }), // inside (group 1)
  ];
  const meshName = params.get('mesh') ?? 'bunny';
  if (!builtinNames.includes(meshName)) throw new Error(`unknown mesh "${meshName}" (built-in: ${builtinNames.join(', ')})`);
  const source = builtin(meshName);

  // Check the source once, here and in the worker; fragments are prepared when clicked.
  const local = prepare(source);
  const worker = new ShardkitWorker();
  const remote = await worker.prepare(source);
  // Let the engine optimise the wasm before the first click (in the worker, off this
  // thread; on this thread only when it is the one that fractures).
  worker.warmUp().catch((e) => console.warn(e));
  if (params.get('worker') === '0') warmUp();

  panel.select('method', ['planar', 'voronoi', 'glass'], params.get('method') ?? 'planar');
  panel.number('pieces', Number(params.get('pieces') ?? 30), { min: 1, max: 2000 });
  panel.number('seed', Number(params.get('seed') ?? 1), { min: 0 });
  panel.number('radius', 0.15, { min: 0, step: 0.05 });
  panel.number('spread', 0.4, { min: 0, step: 0.1 });
  panel.checkbox('at the click point', true);
  panel.checkbox('x planes', true);
  panel.checkbox('y planes', true);
  panel.checkbox('z planes', true);
  panel.checkbox('in a worker', params.get('worker') !== '0');
  panel.button('reset', () => reset());

  const pieces = new Group();
  scene.add(pieces);
  /** Animation state per piece mesh: from, to, start time. */
  const motion = new Map();

  function count() {
    status.fragments = pieces.children.length;
    status.triangles = pieces.children.reduce((n, m) => n + m.geometry.index.count / 3, 0);
  }

  function reset() {
    for (const m of pieces.children) if (m.geometry !== source) m.geometry.dispose();
    pieces.clear();
    motion.clear();
    const intact = new Mesh(source, materials);
    intact.name = meshName;
    pieces.add(intact);
    count();
  }

  function options(point) {
    const o = {
      fractureMethod: panel.value('method'),
      fragmentCount: panel.value('pieces'),
      seed: panel.value('seed'),
      fracturePlanes: { x: panel.value('x planes'), y: panel.value('y planes'), z: panel.value('z planes') },
    };
    if (o.fractureMethod !== 'planar') delete o.fracturePlanes;
    if (panel.value('at the click point')) {
      o.impactPoint = point;
      const r = panel.value('radius');
      if (r > 0) o.impactRadius = r;
    }
    return o;
  }

  /** Breaks `target` (a piece mesh) at `point` (in its geometry's coordinates). */
  async function breakPiece(target, point) {
    if (status.busy) return;
    status.busy = true;
    const o = options([point.x, point.y, point.z]);
    try {
      let fragments;
      if (panel.value('in a worker')) {
        const solid = target.geometry === source ? remote : await worker.prepare(target.geometry);
        fragments = await solid.fracture(o);
        status.lastFractureMs = solid.lastMs;
        if (solid !== remote) await solid.dispose();
      } else {
        const solid = target.geometry === source ? local : prepare(target.geometry);
        const t = performance.now();
        fragments = solid.fracture(o);
        status.lastFractureMs = performance.now() - t;
        if (solid !== local) solid.dispose();
      }
      explode(target, fragments);
      status.fractures++;
    } catch (e) {
      // Bad options typed into the panel: say so, keep the scene.
      console.warn(e);
      showMessage(`${e.name}: ${e.message}`);
      setTimeout(() => (document.getElementById('message').hidden = true), 3000);
    } finally {
      status.busy = false;
    }
  }

  /** Replaces `target` by its fragments, each easing out along its centroid's offset. */
  function explode(target, fragments) {
    const centre = new Vector3().fromArray(fragmentInfo(target.geometry).centroid);
    const spread = panel.value('spread');
    const now = performance.now();
    pieces.remove(target);
    if (target.geometry !== source) target.geometry.dispose();
    motion.delete(target);
    for (const g of fragments) {
      const m = new Mesh(g, materials);
      m.name = `fragment ${fragmentInfo(g).id}`;
      m.position.copy(target.position);
      const to = new Vector3().fromArray(fragmentInfo(g).centroid).sub(centre).multiplyScalar(spread).add(target.position);
      g.computeBoundingBox();
      to.y = Math.max(to.y, -g.boundingBox.min.y); // stay above the ground
      motion.set(m, { from: target.position.clone(), to, start: now });
      pieces.add(m);
    }
    count();
  }

  // Click (not drag) to break.
  const raycaster = new Raycaster();
  const pointer = new Vector2();
  let down = null;
  function hitAt(clientX, clientY) {
    const r = canvas.getBoundingClientRect();
    pointer.set(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    raycaster.setFromCamera(pointer, camera);
    return raycaster.intersectObjects(pieces.children, false)[0] ?? null;
  }
  canvas.addEventListener('pointerdown', (e) => (down = e.button === 0 ? [e.clientX, e.clientY] : null));
  canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > CLICK_SLOP) return;
    down = null;
    const hit = hitAt(e.clientX, e.clientY);
    if (hit) breakPiece(hit.object, hit.object.worldToLocal(hit.point.clone()));
  });

  // For the browser tests: what is under a screen point, a screen point over a piece, and
  // the rendered pixels' spread.
  status.pieceAt = (x, y) => hitAt(x, y)?.object.name ?? null;
  status.pickablePoint = () => {
    const r = canvas.getBoundingClientRect();
    for (const m of pieces.children) {
      const c = new Vector3().fromArray(fragmentInfo(m.geometry).centroid).add(m.position).project(camera);
      const x = r.left + ((c.x + 1) / 2) * r.width;
      const y = r.top + ((1 - c.y) / 2) * r.height;
      if (hitAt(x, y)?.object === m) return { x, y, name: m.name };
    }
    return null;
  };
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

  reset();
  return {
    scene,
    camera,
    resize(w, h) {
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
    },
    update(now) {
      let animating = false;
      for (const [m, { from, to, start }] of motion) {
        const t = Math.min(1, (now - start) / EXPLODE_MS);
        m.position.lerpVectors(from, to, easeOutCubic(t));
        if (t < 1) animating = true;
        else motion.delete(m);
      }
      status.animating = animating;
      controls.update();
    },
  };
}
