// What every scene shares: a three.js scene with lights, a camera with orbit controls, a
// ground, and the materials (the inside faces have their own).
import {
  CanvasTexture,
  Color,
  SRGBColorSpace,
  DirectionalLight,
  GridHelper,
  HemisphereLight,
  MeshStandardMaterial,
  PerspectiveCamera,
  Scene,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const BACKGROUND = 0x2a3038;

/** The materials of the demo's objects, by role. */
export function demoMaterials() {
  return {
    stone: new MeshStandardMaterial({ color: 0xd9d3c5, roughness: 0.55 }),
    wood: new MeshStandardMaterial({ color: 0xb0824f, roughness: 0.8 }),
    concrete: new MeshStandardMaterial({ color: 0xa9adb2, roughness: 0.95 }),
    glass: new MeshStandardMaterial({ color: 0x9fd8ee, roughness: 0.05, metalness: 0.1, transparent: true, opacity: 0.45 }),
    // Inside (cut) faces: their own material, one per look.
    inside: new MeshStandardMaterial({ color: 0xe0562b, roughness: 0.85 }),
    insideWood: new MeshStandardMaterial({ color: 0xe8c690, roughness: 0.9 }),
    insideGlass: new MeshStandardMaterial({ color: 0xd6f3ff, roughness: 0.2, transparent: true, opacity: 0.7 }),
    floor: new MeshStandardMaterial({ color: 0x59606a, roughness: 1 }),
    projectile: new MeshStandardMaterial({ color: 0x30343a, metalness: 0.7, roughness: 0.35 }),
    decal: new MeshStandardMaterial({
      map: holeTexture(),
      transparent: true,
      depthWrite: false,
      roughness: 1,
      polygonOffset: true,
      polygonOffsetFactor: -2,
      polygonOffsetUnits: -2,
    }),
  };
}

/** A bullet hole with cracks, drawn once: the decals' texture (UVs span its square). */
function holeTexture() {
  const size = 128;
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = size;
  const g = canvas.getContext('2d');
  const c = size / 2;
  const glow = g.createRadialGradient(c, c, 0, c, c, c);
  glow.addColorStop(0, 'rgba(10, 10, 12, 1)');
  glow.addColorStop(0.22, 'rgba(20, 20, 24, 1)');
  glow.addColorStop(0.3, 'rgba(60, 58, 56, 0.85)');
  glow.addColorStop(1, 'rgba(60, 58, 56, 0)');
  g.fillStyle = glow;
  g.fillRect(0, 0, size, size);
  g.strokeStyle = 'rgba(25, 25, 28, 0.9)';
  g.lineWidth = 2;
  for (let k = 0; k < 9; k++) {
    const a = (k / 9) * Math.PI * 2 + (k % 3) * 0.3;
    g.beginPath();
    g.moveTo(c + Math.cos(a) * 14, c + Math.sin(a) * 14);
    g.lineTo(c + Math.cos(a + 0.15) * 38, c + Math.sin(a + 0.15) * 38);
    g.lineTo(c + Math.cos(a - 0.05) * (52 + (k % 4) * 3), c + Math.sin(a - 0.05) * (52 + (k % 4) * 3));
    g.stroke();
  }
  const t = new CanvasTexture(canvas);
  t.colorSpace = SRGBColorSpace;
  return t;
}

/**
 * A scene, a camera at `eye` looking at `target` (orbit controls; a drag orbits, a click
 * acts), lights, and a grid `size` metres across on the floor (the world's static box,
 * whose top is at y = 0).
 */
export function createStage(canvas, { eye, target, size = 24 }) {
  const scene = new Scene();
  scene.background = new Color(BACKGROUND);
  const camera = new PerspectiveCamera(45, 1, 0.05, 200);
  camera.position.fromArray(eye);
  const controls = new OrbitControls(camera, canvas);
  controls.target.fromArray(target);
  controls.update();
  scene.add(new HemisphereLight(0xdde6ff, 0x3a3228, 1.6));
  const sun = new DirectionalLight(0xffffff, 2.2);
  sun.position.set(3, 6, 4);
  scene.add(sun);
  const grid = new GridHelper(size, size * 2, 0x6c737d, 0x4a5058);
  grid.position.y = 0.003;
  scene.add(grid);
  return { scene, camera, controls };
}
