// Makes the demo's pre-fractured fragments, public/generated/prefractured.glb, and
// prefractured.json saying what they were made from: the npm package breaks a built-in
// mesh in Node (the same wasm the page runs), and three's GLTFExporter writes one node
// per fragment, as `shardkit fracture` writes them (fragment info in the node's extras,
// the inside material marked `extras.shardkit = "inside"`). The native CLI is not needed,
// so the demo builds without it (issue 17).
//
//   node scripts/make-prefractured.mjs      (from web/demo, after scripts/build-web.sh)
import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Group, Mesh, MeshStandardMaterial } from 'three';
import { GLTFExporter } from 'three/addons/exporters/GLTFExporter.js';
import { builtin, fracture, fragmentInfo } from 'shardkit';

const MESH = 'torus';
const OPTIONS = { fractureMethod: 'voronoi', fragmentCount: 24, seed: 7 };

// GLTFExporter reads its binary chunks with the browser's FileReader, which Node lacks;
// this is the one method it calls, on Node's own Blob.
globalThis.FileReader ??= class {
  readAsArrayBuffer(blob) {
    blob.arrayBuffer().then((buffer) => {
      this.result = buffer;
      this.onloadend?.();
    });
  }
};

const out = join(dirname(fileURLToPath(import.meta.url)), '../public/generated');
const fragments = fracture(builtin(MESH), OPTIONS);
const outside = new MeshStandardMaterial({ name: 'outside', color: 0x9a9a9a });
const inside = new MeshStandardMaterial({ name: 'inside', color: 0xc0603a });
inside.userData.shardkit = 'inside';
const root = new Group();
root.name = 'prefractured';
fragments.forEach((geometry, i) => {
  const info = fragmentInfo(geometry);
  const [cx, cy, cz] = info.centroid;
  // The node sits at the fragment's centroid, its vertices around it.
  geometry.translate(-cx, -cy, -cz);
  const node = new Mesh(geometry, [outside, inside]);
  node.name = `${MESH}_${i}`;
  node.position.set(cx, cy, cz);
  node.userData = { id: info.id, parent: info.parent, depth: info.depth, volume: info.volume, centroid: info.centroid };
  root.add(node);
});
const glb = await new GLTFExporter().parseAsync(root, { binary: true });
mkdirSync(out, { recursive: true });
writeFileSync(join(out, 'prefractured.glb'), Buffer.from(glb));
const manifest = { mesh: MESH, file: 'prefractured.glb', pieces: fragments.length, made: `fracture(builtin('${MESH}'), ${JSON.stringify(OPTIONS)})` };
writeFileSync(join(out, 'prefractured.json'), `${JSON.stringify(manifest, null, 2)}\n`);
console.error(`make-prefractured: ${join(out, 'prefractured.glb')}: ${glb.byteLength} bytes, ${fragments.length} fragments`);
