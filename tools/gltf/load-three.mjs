// Loads a GLB with three.js's GLTFLoader under Node (no DOM) and checks it: the number
// of glTF nodes three.js built, every fragment node's extras (userData: volume, mass,
// centroid, depth, parent), and an "inside" material on some mesh.
// Usage: node load-three.mjs FILE.glb EXPECTED_NODES
import fs from 'node:fs';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const [file, expectedArg] = process.argv.slice(2);
const expected = Number(expectedArg);
if (!file || !Number.isInteger(expected)) {
  console.error('usage: node load-three.mjs FILE.glb EXPECTED_NODES');
  process.exit(2);
}
const data = fs.readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));

const problems = [];
let nodes = 0;
let fragments = 0;
let inside = false;
gltf.scene.traverse((object) => {
  const assoc = gltf.parser.associations.get(object);
  if (assoc && assoc.nodes !== undefined) {
    nodes += 1;
    const u = object.userData;
    if (u.volume !== undefined) {
      fragments += 1;
      const ok = u.volume > 0 && u.mass > 0 && Array.isArray(u.centroid) && u.centroid.length === 3
        && Number.isInteger(u.depth) && typeof u.parent === 'string' && typeof u.id === 'string';
      if (!ok) problems.push(`node ${object.name}: bad extras ${JSON.stringify(u)}`);
      const p = object.position;
      const dist = Math.hypot(p.x - u.centroid[0], p.y - u.centroid[1], p.z - u.centroid[2]);
      if (dist > 1e-5 * (1 + Math.hypot(...u.centroid))) problems.push(`node ${object.name}: not at its centroid`);
    }
  }
  if (object.isMesh) {
    const mats = Array.isArray(object.material) ? object.material : [object.material];
    if (mats.some((m) => m && m.name === 'inside')) inside = true;
    if (!object.geometry.attributes.position || object.geometry.attributes.position.count === 0) {
      problems.push(`mesh ${object.name}: no positions`);
    }
  }
});
if (nodes !== expected) problems.push(`${nodes} nodes, expected ${expected}`);
if (fragments === 0) problems.push('no fragment node has extras');
if (!inside) problems.push('no mesh uses the "inside" material');
if (problems.length > 0) {
  console.log(`FAIL ${file}:\n  ${problems.slice(0, 10).join('\n  ')}`);
  process.exit(1);
}
console.log(`ok   ${file}: three.js GLTFLoader built ${nodes} nodes (${fragments} fragments with extras)`);
