// Scene "decals" (thesis 1, damage textures): a concrete wall takes a decal where a ball
// hits it at half its strength or more; a stronger hit (a faster ball, or "break at
// cursor") breaks it into Voronoi cells clustered at the impact.
import { builtin } from 'shardkit';

export const title = 'Damage decals';
export const view = { eye: [0, 1.5, 6], target: [0, 1.2, 0] };
export const fields = ['method', 'pieces', 'impact radius', 'axes', 'strength', 're-fracture depth'];
// A 33 kg ball at 35 m/s presses on the wall with about 75 kN: a decal, not a fracture.
export const defaults = { method: 'voronoi', pieces: 40, radius: 0.6, strength: 120000, depth: 0 };
export const showsDecals = true;

export async function build({ World, materials, material, seed }) {
  const world = await World.create({
    seed,
    materials: { outside: materials.concrete, inside: materials.inside, static: materials.floor, projectile: materials.projectile, decal: materials.decal },
  });
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: [12, 0.5, 12] });
  const wall = builtin('cube').scale(4, 2.5, 0.3);
  world.add(wall, {
    position: [0, 1.25, 0],
    motion: 'fixed',
    // The decal box is deep: an impact's point lies up to a step's travel in front of
    // the surface (see the report on Hit.point in web/README.md).
    material: { density: 2400, ...material, decals: { size: 0.35, depth: 1.5, maxPerObject: 24 } },
  });
  return world;
}
