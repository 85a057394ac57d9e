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
  World,
  SCENE_NAMES,
  cutBelow,
  type StepReport,
  type FractureOptions,
  type MeshReport,
  type PackedMeshes,
  type SolidOptions,
  type WeldReport,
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

// Welding: true (default), false or a tolerance, when a solid is made; what it changed.
const welded = prepare(builtin('sphere'), { weld: 1e-6 });
const weldReport: WeldReport = welded.welding;
const changed: number = weldReport.pointsWelded + weldReport.collapsedRemoved + weldReport.duplicatesRemoved + weldReport.sliversSplit;
const asIs: SolidOptions = { weld: false };
fracture(builtin('sphere'), { fragmentCount: 4, weld: true });
prepare(builtin('sphere'), asIs);
// @ts-expect-error: weld is true, false or a number
prepare(builtin('sphere'), { weld: 'auto' });
// @ts-expect-error: the prepared geometry is welded already
welded.fracture({ weld: false });

const solid = new Solid({ positions: new Float32Array(9), indices: [0, 1, 2] }, { weld: 0 });
const points: number = solid.welding.pointsWelded;
const packed: PackedMeshes = solid.fracture({ fractureMethod: 'glass', glassOptions: { rays: 8 } });
const ids: BigUint64Array = packed.ids;
const inside: boolean = packed.groups[2] === INSIDE_MATERIAL;
coreFracture({ positions: [0, 0, 0], indices: new Uint32Array(3) }, { seedPoints: [[0, 0, 0]] });
fractureArrays({ positions: packed.positions, indices: packed.indices });

async function inWorker(): Promise<number> {
  const worker = new ShardkitWorker();
  const s = await worker.prepare(builtin('torus'), { weld: true });
  const fs = await s.fracture({ fractureMethod: 'planar' });
  const w: WeldReport = s.welding;
  void w;
  worker.terminate();
  return fs.length + (s.lastMs ?? 0);
}

try {
  fracture(builtin('cube'));
} catch (e) {
  if (e instanceof ShardkitError) {
    const name: 'MeshError' | 'InvariantError' | 'FractureError' | 'OptionsError' | 'WorldError' = e.name;
    void name;
  }
}

async function physics(): Promise<string> {
  const world = await World.create({ gravity: [0, -9.81, 0], budgets: { maxFragments: 200, removeAfterSleep: false, tiny: 'cull' } });
  world.addStaticBox({ center: [0, -0.5, 0], halfExtents: new Vector3(10, 0.5, 10) });
  const id: number = world.add(builtin('bunny'), {
    position: new Vector3(0, 1, 0),
    motion: 'fixed',
    weld: 1e-5,
    material: { method: 'planar', pieces: 20, axes: { x: true, y: false, z: true }, strength: 500, maxDepth: 1, decals: { size: 0.2 } },
  });
  const chipped = cutBelow(new BoxGeometry(), [0.3, 0.3, 0.3], new Vector3(1, 1, 1));
  world.addDamageable([new BoxGeometry(), chipped], { health: 2, thresholds: [1] });
  world.addPrefractured(builtin('torus'), fracture(builtin('torus'), { fragmentCount: 8 }));
  world.spawnProjectile({ origin: [0, 1, 5], velocity: [0, 0, -30], radius: 0.1 });
  const structure: number = world.addStructure(fracture(new BoxGeometry(2, 1, 0.25), { fragmentCount: 12 }), {
    position: [0, 0.5, 0],
    anchors: [{ below: { point: [0, 0.01, 0], normal: [0, 1, 0] } }, { box: { min: [-1, 0, -1], max: [1, 0.1, 1] } }],
    material: { density: 1800, tension: { elastic: 2e4, fatal: 2e4 }, bondFriction: 0.7, solver: { maxIterations: 12 } },
  });
  world.addStructureOnHit(new BoxGeometry(), { fracture: { fractureMethod: 'voronoi', fragmentCount: 20 }, anchorToStatics: false });
  const segments: Float32Array = world.bondSegments();
  void [structure, segments];
  const stop = world.on('fracture', (f) => void f.fragments.map((n: number) => world.get(n)));
  world.on('added', (e) => {
    e.object.castShadow = e.kind === 'fragment';
  });
  world.breakAt(id, [0, 1, 0]);
  const r: StepReport = world.step();
  const reports: StepReport[] = world.advance(1 / 30);
  stop();
  const scene = await World.scene(SCENE_NAMES[0], { seed: 2, scripted: false });
  scene.dispose();
  // @ts-expect-error: not a method
  world.add(builtin('cube'), { material: { method: 'shatter' } });
  return world.stateHash() + r.fragments + reports.length;
}

// @ts-expect-error: not a method
fracture(builtin('cube'), { fractureMethod: 'shatter' });
// @ts-expect-error: unknown option
fracture(builtin('cube'), { fragmentcount: 3 });

void [volume, report, ids, inside, inWorker, physics, changed, points];
