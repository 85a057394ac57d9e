// The named scenes of crates/shardkit-rapier/src/scenes.rs (shared with its tests, the
// benchmarks and `shardkit scene`), as demo scenes: the same objects and materials, the
// seed from the panel. Their scripted shots are left out unless `?scripted=1`, so that
// the click is the impact.
const PANEL_NOTE = 'Objects and materials: the named scene in crates/shardkit-rapier/src/scenes.rs (structures: structure_scenes.rs).';

/**
 * A demo scene for the named scene `name`, drawn with `look(materials)`; `defaults` are
 * the panel's (`ball`: the click's ball radius, `speed`).
 */
export function named(name, title, view, look, defaults = {}) {
  return {
    title,
    view,
    defaults,
    fields: [],
    fieldsNote: PANEL_NOTE,
    async build({ World, materials, seed, params }) {
      return World.scene(name, { seed, scripted: params.get('scripted') === '1', materials: { ...look(materials), static: materials.floor, projectile: materials.projectile, decal: materials.decal } });
    },
  };
}

export const glass = named('glass-pane', 'Glass pane', { eye: [0.6, 1.4, 3], target: [0, 1.2, 0] }, (m) => ({ outside: m.glass, inside: m.insideGlass }));
export const voronoi = named('wall-shot', '3D Voronoi wall', { eye: [1.5, 1.6, 6], target: [0, 1, 0] }, (m) => ({ outside: m.concrete, inside: m.inside }));
export const tower = named('tower', 'Tower', { eye: [2.5, 2.2, 5.5], target: [0, 1.4, 0] }, (m) => ({ outside: m.wood, inside: m.insideWood }));
export const stress = named('stress', 'Stress', { eye: [3.5, 3.5, 6], target: [0, 0.4, 0] }, (m) => ({ outside: m.stone, inside: m.inside }));
export const bunnyDrop = named('bunny-drop', 'Bunny drop', { eye: [2, 2.2, 5.5], target: [0, 1.4, 0] }, (m) => ({ outside: m.stone, inside: m.inside }));
// Masonry takes the scripted shots' balls (0.25 m, 0.35 m for the house): the default
// 0.1 m ball brings a sixteenth of the momentum, under the bricks' impact strength.
export const wallCollapse = named('wall-collapse', 'Wall collapse (bonds)', { eye: [1.5, 1.8, 7], target: [0, 1.2, 0] }, (m) => ({ outside: m.concrete, inside: m.inside }), { ball: 0.25, speed: 30 });
export const bridge = named('bridge', 'Bridge (bonds)', { eye: [2, 3.5, 9], target: [0, 1.8, 0] }, (m) => ({ outside: m.concrete, inside: m.inside }), { ball: 0.25, speed: 30 });
export const house = named('house', 'House (bonds)', { eye: [6, 4.5, 8], target: [0, 1.5, 0] }, (m) => ({ outside: m.stone, inside: m.inside }), { ball: 0.35, speed: 30 });
export const glassFrame = named('glass-frame', 'Glass in a frame (bonds)', { eye: [0.6, 1.4, 3], target: [0, 1.2, 0] }, (m) => ({ outside: m.glass, inside: m.insideGlass }));
