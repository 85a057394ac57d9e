// Scene "prefractured" (thesis 2.1): an object that swaps to fragments made ahead of
// time when it is hit. The fragments come from a GLB that the build wrote with the npm
// package in Node (web/demo/scripts/make-prefractured.mjs; generated/prefractured.json
// says from what; `shardkit fracture` writes the same layout),
// loaded with three's GLTFLoader: one node per fragment at its centroid, one primitive
// per material, the inside material marked `extras.shardkit = "inside"`.
import { BufferGeometry } from 'three';
import { builtin } from 'shardkit';
import { mergeGeometries } from 'three/addons/utils/BufferGeometryUtils.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

export const title = 'Pre-fractured swap';
export const view = { eye: [0.8, 1.3, 3.2], target: [0, 0.5, 0] };
export const fields = ['strength'];
export const fieldsNote = 'Fragments: made ahead of time in the build (generated/prefractured.json).';
export const defaults = { strength: 1500 };

/**
 * One fragment geometry per fragment node (the nodes whose extras hold a fragment's
 * `depth`), in the object's frame, inside faces in group 1.
 */
function fragmentGeometries(gltf) {
  const nodes = [];
  gltf.scene.traverse((o) => o.userData?.depth !== undefined && nodes.push(o));
  gltf.scene.updateMatrixWorld(true);
  return nodes.map((node) => {
    // GLTFLoader makes a node of one primitive a Mesh, of several a Group of Meshes.
    const parts = node.isMesh ? [node] : node.children.filter((c) => c.isMesh);
    const inside = (m) => (m.material.userData?.shardkit === 'inside' ? 1 : 0);
    let geometry;
    const shared = parts.every((m) => m.geometry.attributes.position === parts[0].geometry.attributes.position);
    if (shared) {
      // The primitives share their vertices (as the CLI writes them): one index buffer.
      geometry = new BufferGeometry();
      for (const [name, a] of Object.entries(parts[0].geometry.attributes)) geometry.setAttribute(name, a.clone());
      const indices = [];
      for (const m of parts) {
        geometry.addGroup(indices.length, m.geometry.index.count, inside(m));
        indices.push(...m.geometry.index.array);
      }
      geometry.setIndex(indices);
    } else {
      geometry = mergeGeometries(parts.map((m) => m.geometry), true);
      for (const [i, group] of geometry.groups.entries()) group.materialIndex = inside(parts[i]);
    }
    return geometry.applyMatrix4(node.matrixWorld);
  });
}

let cached = null;
async function load() {
  cached ??= (async () => {
    const manifest = await (await fetch(new URL('generated/prefractured.json', document.baseURI))).json();
    const gltf = await new GLTFLoader().loadAsync(new URL(`generated/${manifest.file}`, document.baseURI).href);
    return { manifest, fragments: fragmentGeometries(gltf) };
  })();
  return cached;
}

export async function build({ World, materials, material, seed }) {
  const { manifest, fragments } = await load();
  const world = await World.create({
    seed,
    budgets: { removeAfterSleep: false },
    materials: { outside: materials.stone, inside: materials.inside, static: materials.floor, projectile: materials.projectile },
  });
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [12, 0.5, 12] });
  const whole = builtin(manifest.mesh);
  whole.computeBoundingBox();
  world.addPrefractured(whole, fragments, {
    position: [0, -whole.boundingBox.min.y, 0],
    motion: 'fixed',
    material: { density: 800, ...material },
  });
  return world;
}
