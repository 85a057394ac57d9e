// Scene "damage" (thesis 2, damaged models): a crate with three damage states, made
// ahead of time by plane cuts of the built-in cube (the core's cut, through
// `cutBelow`): each hit of at least its strength takes force / strength of its 3 health
// and swaps in the next model at 2 and 1; at 0 it breaks by the panel's method.
import { builtin, cutBelow } from 'shardkit';

export const title = 'Damage states';
export const view = { eye: [0.6, 1.4, 4], target: [0, 0.45, 0] };
export const fields = ['method', 'pieces', 'impact radius', 'axes', 'strength', 're-fracture depth'];
// A 33 kg ball at 35 m/s presses on the fixed crate with about 70 kN: 1.2 units a shot.
export const defaults = { method: 'planar', pieces: 12, radius: 0.1, strength: 60000, depth: 0 };
export const damage = true;

/** The intact crate, and two models with corners and an edge knocked off. */
export function crateModels(size = 0.8) {
  const h = size / 2;
  const intact = builtin('cube').scale(size, size, size);
  // Outside faces in group 0, every cut face in group 1 (the inside material).
  const cut = (g, point, normal) => cutBelow(g, point, normal, { insideMaterialIndex: 1 });
  const chipped = cut(intact, [0.7 * h, 0.7 * h, 0.7 * h], [1, 1, 1]);
  const broken = cut(cut(chipped, [-0.65 * h, 0.65 * h, 0.65 * h], [-1, 1, 1]), [0.75 * h, -0.75 * h, 0], [1, -1, 0]);
  return [intact, chipped, broken];
}

export async function build({ World, materials, material, seed }) {
  const world = await World.create({
    seed,
    materials: { outside: materials.wood, inside: materials.insideWood, static: materials.floor, projectile: materials.projectile },
  });
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [12, 0.5, 12] });
  world.addDamageable(crateModels(), {
    health: 3,
    thresholds: [2, 1],
    position: [0, 0.4, 0],
    motion: 'fixed',
    material: { density: 600, ...material },
  });
  return world;
}
