// Scene "fracture": a mesh (the built-in bunny by default; `?mesh=NAME`, any built-in or
// three.js primitive of ../meshes.js) fixed on the floor. A shot, or a click in "break at
// cursor" mode, breaks it at the impact in real time with the panel's method, pieces,
// radius, axes, strength and re-fracture depth; its fragments fall, and break again down
// to that depth. three.js's primitives are welded as the World adds them (the package's
// default); the HUD says what welding changed.
import { prepare } from 'shardkit';
import { MESH_NAMES, meshGeometry } from '../meshes.js';

export const title = 'Real-time fracture';
export const view = { eye: [0.4, 1.3, 3.1], target: [0, 0.55, 0] };
export const fields = ['method', 'pieces', 'impact radius', 'axes', 'strength', 're-fracture depth'];
export const defaults = { method: 'planar', pieces: 30, radius: 0.15, strength: 1500, depth: 1 };

let weldLine = null;

export function panel(p, params) {
  const mesh = params.get('mesh') ?? 'bunny';
  if (!MESH_NAMES.includes(mesh)) throw new Error(`unknown mesh "${mesh}" (known: ${MESH_NAMES.join(', ')})`);
  p.select('mesh', MESH_NAMES, mesh);
}

/** The HUD's line on what welding changed in the mesh (none for a mesh it left as it was). */
export function hudLines() {
  return weldLine ? [weldLine] : [];
}

/** What welding changes in `geometry`, in a few words. */
function welding(geometry) {
  const prepared = prepare(geometry);
  try {
    const w = prepared.welding;
    const removed = w.collapsedRemoved + w.duplicatesRemoved;
    if (w.pointsWelded + removed + w.sliversSplit === 0) return null;
    return `welded     ${w.pointsWelded} points` + (removed ? `, ${removed} triangles removed` : '') + (w.sliversSplit ? `, ${w.sliversSplit} slivers split` : '');
  } finally {
    prepared.dispose();
  }
}

export async function build({ World, materials, material, seed, panel }) {
  const world = await World.create({
    seed,
    // Fragments stay until reset, up to 1,500, each a body that can break again.
    budgets: { removeAfterSleep: false, maxFragments: 1500, tiny: 'keep' },
    materials: { outside: materials.stone, inside: materials.inside, static: materials.floor, projectile: materials.projectile },
  });
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [12, 0.5, 12] });
  const geometry = meshGeometry(panel.value('mesh'));
  geometry.computeBoundingBox();
  weldLine = welding(geometry);
  world.add(geometry, {
    position: [0, -geometry.boundingBox.min.y, 0],
    motion: 'fixed',
    material: { density: 800, cooldown: 0.1, ...material },
  });
  return world;
}
