// Scene "fracture": a built-in mesh (the bunny by default; `?mesh=NAME`) fixed on the
// floor. A shot, or a click in "break at cursor" mode, breaks it at the impact in real
// time with the panel's method, pieces, radius, axes, strength and re-fracture depth;
// its fragments fall, and break again down to that depth.
import { builtin, builtinNames } from 'shardkit';

export const title = 'Real-time fracture';
export const view = { eye: [0.4, 1.3, 3.1], target: [0, 0.55, 0] };
export const fields = ['method', 'pieces', 'impact radius', 'axes', 'strength', 're-fracture depth'];
export const defaults = { method: 'planar', pieces: 30, radius: 0.15, strength: 1500, depth: 1 };

export function panel(p, params) {
  const mesh = params.get('mesh') ?? 'bunny';
  if (!builtinNames.includes(mesh)) throw new Error(`unknown mesh "${mesh}" (built-in: ${builtinNames.join(', ')})`);
  p.select('mesh', [...builtinNames], mesh);
}

export async function build({ World, materials, material, seed, panel }) {
  const world = await World.create({
    seed,
    // Fragments stay until reset, up to 1,500, each a body that can break again.
    budgets: { removeAfterSleep: false, maxFragments: 1500, tiny: 'keep' },
    materials: { outside: materials.stone, inside: materials.inside, static: materials.floor, projectile: materials.projectile },
  });
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [12, 0.5, 12] });
  const geometry = builtin(panel.value('mesh'));
  geometry.computeBoundingBox();
  world.add(geometry, {
    position: [0, -geometry.boundingBox.min.y, 0],
    motion: 'fixed',
    material: { density: 800, cooldown: 0.1, ...material },
  });
  return world;
}
