// The meshes the fracture scene can break: shardkit's built-ins and three.js's own
// primitives, as three.js makes them (UV seams computed twice, poles at -0 and +0, rings of
// vertices at a pole or an apex), which the package welds when the World adds them.
import { builtin, builtinNames } from 'shardkit';
import {
  CapsuleGeometry,
  ConeGeometry,
  CylinderGeometry,
  IcosahedronGeometry,
  LatheGeometry,
  SphereGeometry,
  TorusGeometry,
  TorusKnotGeometry,
  Vector2,
} from 'three';

/** A vase's profile for the lathe, on the axis at both ends (so the lathe is closed). */
const VASE = [
  [0, 0],
  [0.3, 0],
  [0.42, 0.25],
  [0.25, 0.6],
  [0.3, 0.9],
  [0.22, 1],
  [0, 1],
].map(([x, y]) => new Vector2(x, y));

/** three.js primitives by the name the panel and `?mesh=` use, each about one unit across. */
export const THREE_MESHES = {
  'three:sphere': () => new SphereGeometry(0.5, 48, 24),
  'three:torus': () => new TorusGeometry(0.4, 0.16, 16, 64),
  'three:cylinder': () => new CylinderGeometry(0.4, 0.4, 1, 32, 2),
  'three:cone': () => new ConeGeometry(0.45, 1, 32, 3),
  'three:capsule': () => new CapsuleGeometry(0.3, 0.5, 8, 24),
  'three:torus-knot': () => new TorusKnotGeometry(0.35, 0.12, 128, 16),
  'three:icosahedron': () => new IcosahedronGeometry(0.5, 1),
  'three:lathe': () => new LatheGeometry(VASE, 32),
};

/** Every name the fracture scene takes: the built-ins, then the three.js primitives. */
export const MESH_NAMES = [...builtinNames, ...Object.keys(THREE_MESHES)];

/** The geometry of a mesh name (a new one each call). */
export function meshGeometry(name) {
  const make = THREE_MESHES[name];
  if (make) {
    const g = make();
    g.name = name;
    return g;
  }
  if (!builtinNames.includes(name)) throw new Error(`unknown mesh "${name}" (known: ${MESH_NAMES.join(', ')})`);
  return builtin(name);
}
