#!/usr/bin/env node
// Writes corpus/real/threejs-*.obj and the hand-made real-mesh cases (issue 18): three.js's
// own primitives as its OBJExporter writes them (positions, normals, UVs), a flat-shaded
// (non-indexed) sphere, the sphere at 1e-4 and 1e4, and an octahedron whose zero
// coordinates alternate between -0 and +0. These are meshes a user would call closed
// solids, whose seams differ by rounding and whose poles carry collapsed triangles.
//
//   node scripts/make-real-corpus.mjs           # writes the files
//   node scripts/make-real-corpus.mjs --check   # exit 1 if a file would change
//
// Needs web/shardkit's npm packages (three); scripts/setup-web.sh installs them. The
// Blender exports beside these are made by scripts/make-blender-corpus.py.
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const modules = join(root, 'web/shardkit/node_modules/three');
if (!existsSync(modules)) {
  console.error('make-real-corpus: three is missing; run (cd web/shardkit && npm ci)');
  process.exit(2);
}
const THREE = await import(join(modules, 'build/three.module.js'));
const { OBJExporter } = await import(join(modules, 'examples/jsm/exporters/OBJExporter.js'));

const out = join(root, 'corpus/real');
const check = process.argv.includes('--check');

function exportObj(geometry, comment) {
  const text = new OBJExporter().parse(new THREE.Mesh(geometry));
  return `# ${comment}\n# made by scripts/make-real-corpus.mjs with three ${THREE.REVISION}\n${text}`;
}

const cases = [
  ['threejs-sphere-32x16', new THREE.SphereGeometry(1, 32, 16), 'SphereGeometry(1, 32, 16)'],
  ['threejs-sphere-7x5', new THREE.SphereGeometry(0.6, 7, 5), 'SphereGeometry(0.6, 7, 5)'],
  ['threejs-torus-12x48', new THREE.TorusGeometry(1, 0.4, 12, 48), 'TorusGeometry(1, 0.4, 12, 48)'],
  ['threejs-torus-5x9', new THREE.TorusGeometry(1, 0.3, 5, 9), 'TorusGeometry(1, 0.3, 5, 9)'],
  ['threejs-cylinder-32', new THREE.CylinderGeometry(1, 1, 2, 32), 'CylinderGeometry(1, 1, 2, 32)'],
  ['threejs-cylinder-7x3', new THREE.CylinderGeometry(0.5, 0.8, 1.5, 7, 3), 'CylinderGeometry(0.5, 0.8, 1.5, 7, 3)'],
  ['threejs-cone-32', new THREE.ConeGeometry(1, 2, 32), 'ConeGeometry(1, 2, 32)'],
  ['threejs-cone-5x4', new THREE.ConeGeometry(0.7, 1.2, 5, 4), 'ConeGeometry(0.7, 1.2, 5, 4)'],
  ['threejs-capsule-4x8', new THREE.CapsuleGeometry(0.5, 1, 4, 8), 'CapsuleGeometry(0.5, 1, 4, 8)'],
  ['threejs-capsule-6x16x2', new THREE.CapsuleGeometry(0.4, 0.8, 6, 16, 2), 'CapsuleGeometry(0.4, 0.8, 6, 16, 2)'],
  ['threejs-box-2x3x1', new THREE.BoxGeometry(1, 1.5, 0.7, 2, 3, 1), 'BoxGeometry(1, 1.5, 0.7, 2, 3, 1): UV and normal seams at every edge'],
  ['threejs-icosahedron-1', new THREE.IcosahedronGeometry(1, 1), 'IcosahedronGeometry(1, 1), non-indexed'],
  ['threejs-dodecahedron', new THREE.DodecahedronGeometry(1, 0), 'DodecahedronGeometry(1, 0), non-indexed'],
  ['threejs-torusknot', new THREE.TorusKnotGeometry(1, 0.3, 64, 8), 'TorusKnotGeometry(1, 0.3, 64, 8)'],
  ['threejs-sphere-flat', new THREE.SphereGeometry(1, 16, 8).toNonIndexed(), 'SphereGeometry(1, 16, 8).toNonIndexed(): flat-shaded, every triangle its own three vertices'],
  ['threejs-sphere-1e-4', new THREE.SphereGeometry(1e-4, 24, 12), 'SphereGeometry(1e-4, 24, 12)'],
  ['threejs-sphere-1e4', new THREE.SphereGeometry(1e4, 24, 12), 'SphereGeometry(1e4, 24, 12)'],
];

/** An octahedron whose zero coordinates are written -0 on half its faces' vertices. */
function signedZeros() {
  const corners = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]];
  const faces = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
  const lines = ['# An octahedron, one vertex per face corner; faces 0-3 write their zero coordinates as -0', '# made by scripts/make-real-corpus.mjs'];
  const fmt = (c, negative) => (c === 0 ? (negative ? '-0' : '0') : String(c));
  faces.forEach((f, i) => {
    for (const v of f) lines.push(`v ${corners[v].map((c) => fmt(c, i < 4)).join(' ')}`);
  });
  faces.forEach((_, i) => lines.push(`f ${3 * i + 1} ${3 * i + 2} ${3 * i + 3}`));
  return `${lines.join('\n')}\n`;
}

const files = cases.map(([name, geometry, comment]) => [`${name}.obj`, exportObj(geometry, comment)]);
files.push(['signed-zeros-octahedron.obj', signedZeros()]);

let stale = 0;
if (!check) mkdirSync(out, { recursive: true });
for (const [name, text] of files) {
  const path = join(out, name);
  const same = existsSync(path) && readFileSync(path, 'utf8') === text;
  if (check) {
    if (!same) {
      console.error(`make-real-corpus: ${name} is not up to date`);
      stale++;
    }
  } else if (!same) {
    writeFileSync(path, text);
  }
}
console.log(`make-real-corpus: ${files.length} files${check ? (stale ? `, ${stale} stale` : ', all current') : ''}`);
process.exit(stale ? 1 : 0);
