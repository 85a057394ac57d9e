// Compiled (not run) by types.test.mjs: the hand-written index.d.ts must describe this
// use of the package, and reject the misuse marked @ts-expect-error.
import { BoxGeometry, BufferGeometry, Vector3 } from 'three';
import {
  ShardkitError,
  ShardkitWorker,
  Solid,
  builtin,
  checkClosed,
  fracture,
  fractureArrays,
  fragmentInfo,
  inspect,
  prepare,
  type FractureOptions,
  type MeshReport,
  type PackedMeshes,
} from 'shardkit';
import { fractureArrays as coreFracture, INSIDE_MATERIAL } from 'shardkit/core';

const options: FractureOptions = {
  fractureMethod: 'voronoi',
  fragmentCount: 20,
  seed: 1,
  impactPoint: new Vector3(0, 0.5, 0),
  impactRadius: 0.2,
  voronoiOptions: { mode: '3D', useApproximation: false },
  textureScale: { x: 2, y: 2 },
  insideMaterialIndex: 1,
};
const pieces: BufferGeometry[] = fracture(new BoxGeometry(), options);
const info = fragmentInfo(pieces[0]);
const volume: number | undefined = info?.volume;
const report: MeshReport = inspect(pieces[0]);
checkClosed(builtin('bunny'));
const prepared = prepare(builtin('bunny'));
prepared.fracture({ fractureMethod: 'planar', fracturePlanes: { x: true, y: false, z: true } });
prepared.dispose();

const solid = new Solid({ positions: new Float32Array(9), indices: [0, 1, 2] });
const packed: PackedMeshes = solid.fracture({ fractureMethod: 'glass', glassOptions: { rays: 8 } });
const ids: BigUint64Array = packed.ids;
const inside: boolean = packed.groups[2] === INSIDE_MATERIAL;
coreFracture({ positions: [0, 0, 0], indices: new Uint32Array(3) }, { seedPoints: [[0, 0, 0]] });
fractureArrays({ positions: packed.positions, indices: packed.indices });

async function inWorker(): Promise<number> {
  const worker = new ShardkitWorker();
  const s = await worker.prepare(builtin('torus'));
  const fs = await s.fracture({ fractureMethod: 'planar' });
  worker.terminate();
  return fs.length + (s.lastMs ?? 0);
}

try {
  fracture(builtin('cube'));
} catch (e) {
  if (e instanceof ShardkitError) {
    const name: 'MeshError' | 'InvariantError' | 'FractureError' | 'OptionsError' = e.name;
    void name;
  }
}

// @ts-expect-error: not a method
fracture(builtin('cube'), { fractureMethod: 'shatter' });
// @ts-expect-error: unknown option
fracture(builtin('cube'), { fragmentcount: 3 });

void [volume, report, ids, inside, inWorker];
