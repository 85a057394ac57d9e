//! Named headless scenes, shared by tests, benchmarks, the CLI and the demo.
//!
//! Units are metres, kilograms and seconds; +y is up and the floor's top is at y = 0.

use crate::budget::Budgets;
use crate::material::{Breakage, DecalStyle, Material};
use crate::structure_scenes::structure_scene;
use crate::world::{DestructionWorld, Motion, ObjectId, StepReport, WorldError, WorldOptions};
use shardkit::{builtin, BreakPolicy, GlassPattern, Mesh, PatternOptions, Solid};
use std::sync::Arc;

/// The named scenes.
pub const SCENE_NAMES: &[&str] = &[
    "bunny-drop",
    "wall-shot",
    "glass-pane",
    "tower",
    "stress",
    "wall-collapse",
    "bridge",
    "house",
    "glass-frame",
];

/// What a scene does at a given step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Action {
    /// Fire a ball from `origin` at `velocity`.
    Fire {
        origin: [f32; 3],
        velocity: [f32; 3],
        radius: f32,
        density: f32,
    },
}

/// A scene: a world and what happens in it at given steps.
pub struct Scene {
    /// The world.
    pub world: DestructionWorld,
    script: Vec<(u64, Action)>,
    steps: u64,
}

impl Scene {
    /// One step: the scene's actions for it, then the world's step.
    pub fn step(&mut self) -> StepReport {
        self.steps += 1;
        for (at, action) in &self.script {
            if *at == self.steps {
                match *action {
                    Action::Fire {
                        origin,
                        velocity,
                        radius,
                        density,
                    } => {
                        let _ = self
                            .world
                            .spawn_projectile(origin, velocity, radius, density);
                    }
                }
            }
        }
        self.world.step()
    }
}

/// One step's figures in a [`SceneRun`].
#[derive(Clone, Debug, PartialEq)]
pub struct SceneStep {
    /// The world's report.
    pub report: StepReport,
    /// Total moving mass after the step (culled mass excluded).
    pub mass: f64,
}

/// A scene run for a number of steps.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneRun {
    /// The scene's name.
    pub name: String,
    /// Every step's figures.
    pub steps: Vec<SceneStep>,
    /// [`DestructionWorld::state_hash`] after the last step.
    pub hash: u64,
}

pub(crate) fn floor(world: &mut DestructionWorld) -> Result<ObjectId, WorldError> {
    world.add_static_box([0.0, -0.5, 0.0], [20.0, 0.5, 20.0])
}

fn solid(mesh: Result<Mesh, shardkit::MeshError>) -> Result<Solid, WorldError> {
    let mesh = mesh.map_err(|_| WorldError::InvalidOption("scene mesh"))?;
    Solid::new(mesh).map_err(WorldError::Mesh)
}

/// An axis-aligned box of the given size, centred at the origin.
fn box_solid(size: [f32; 3]) -> Result<Solid, WorldError> {
    solid(builtin::cube(1.0).map_positions(|p| [p[0] * size[0], p[1] * size[1], p[2] * size[2]]))
}

/// The built-in bunny scaled to `height`, its feet at y = 0 of its frame and its middle
/// on the y axis.
pub(crate) fn bunny(height: f32) -> Result<Solid, WorldError> {
    let m = builtin::bunny();
    let (lo, hi) = m.bounds();
    let s = height / (hi[1] - lo[1]);
    let c = [(lo[0] + hi[0]) * 0.5, lo[1], (lo[2] + hi[2]) * 0.5];
    solid(m.map_positions(|p| [(p[0] - c[0]) * s, (p[1] - c[1]) * s, (p[2] - c[2]) * s]))
}

const IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// The scene called `name`, with fractures seeded by `seed`.
///
/// - `bunny-drop`: a 0.5 m bunny falls 3 m onto the floor and shatters (Voronoi, 32
///   pieces at the contact, breaking again down to depth 2).
/// - `wall-shot`: a 110 kg steel ball at 25 m/s hits a fixed concrete wall (3 × 2 ×
///   0.3 m), which breaks around the impact (Voronoi, 40 pieces) and takes a decal.
/// - `glass-pane`: a ball at 30 m/s through a fixed 1.5 × 1 m pane, 1 cm thick, which
///   breaks along a radial glass pattern.
/// - `tower`: a stack of 12 wooden crates (0.5 m) hit at the base by a heavy ball; each
///   crate breaks by plane cuts.
/// - `stress`: 20 crates and bunnies dropped at once, 20 pieces each (plane cuts for
///   crates, Voronoi cells for bunnies), under the default budgets (2 fractures a step,
///   400 fragments).
/// - `wall-collapse`: a 4 × 2.5 m brick wall (80 bricks in running bond, bonded by their
///   joints) anchored on the floor, its lower middle shot out by four balls; the bonds
///   near the shots break, the stress solver decides what the part above does.
/// - `bridge`: an 8 m span of 48 bonded pieces anchored at both ends, hit at its middle
///   from above.
/// - `house`: a floor slab, four walls and a roof, bonded where they meet, anchored on
///   the floor; a ball knocks out a corner.
/// - `glass-frame`: the glass pane broken ahead of time into 60 shards held by bonds and by
///   the four bars of its frame; a ball shoots through it.
///
/// # Errors
/// [`WorldError::InvalidOption`] for an unknown name.
pub fn scene(name: &str, seed: u64) -> Result<Scene, WorldError> {
    scene_with_delay(name, seed, 0)
}

/// [`scene`] with fracture jobs swapped in `fracture_delay` steps after the hit
/// ([`WorldOptions::fracture_delay`]; 0 is [`scene`]).
///
/// # Errors
/// Those of [`scene`], and [`WorldError::InvalidOption`] for a delay over 3.
pub fn scene_with_delay(name: &str, seed: u64, fracture_delay: u32) -> Result<Scene, WorldError> {
    let mut options = WorldOptions {
        seed,
        fracture_delay,
        ..Default::default()
    };
    let mut script = Vec::new();
    let world = match name {
        "bunny-drop" => {
            let mut w = DestructionWorld::new(options)?;
            floor(&mut w)?;
            let material = Material {
                density: 1000.0,
                strength: 3000.0,
                breakage: Breakage::Voronoi {
                    pieces: 32,
                    radius: 0.3,
                    falloff: 1.0,
                },
                policy: BreakPolicy {
                    max_depth: 2,
                    min_size: 0.08,
                    ..Default::default()
                },
                ..Default::default()
            };
            let rot = [0.0, 0.38268343, 0.0, 0.9238795];
            w.add_destructible(bunny(0.5)?, [0.0, 3.0, 0.0], rot, Motion::Dynamic, material)?;
            w
        }
        "wall-shot" => {
            let mut w = DestructionWorld::new(options)?;
            floor(&mut w)?;
            let material = Material {
                density: 2400.0,
                strength: 20_000.0,
                breakage: Breakage::Voronoi {
                    pieces: 40,
                    radius: 0.8,
                    falloff: 1.5,
                },
                policy: BreakPolicy {
                    max_depth: 1,
                    ..Default::default()
                },
                decals: Some(DecalStyle {
                    size: [0.4, 0.4],
                    depth: 0.2,
                    max_per_object: 8,
                }),
                ..Default::default()
            };
            w.add_destructible(
                box_solid([3.0, 2.0, 0.3])?,
                [0.0, 1.0, 0.0],
                IDENTITY,
                Motion::Fixed,
                material,
            )?;
            script.push((
                10,
                Action::Fire {
                    origin: [0.3, 1.1, 4.0],
                    velocity: [0.0, 0.0, -25.0],
                    radius: 0.15,
                    density: 7800.0,
                },
            ));
            w
        }
        "glass-pane" => {
            let mut w = DestructionWorld::new(options)?;
            floor(&mut w)?;
            let pattern = GlassPattern::radial(&PatternOptions::with_sites(60))
                .map_err(|_| WorldError::InvalidOption("glass pattern"))?;
            let material = Material {
                density: 2500.0,
                strength: 500.0,
                breakage: Breakage::Glass {
                    pattern: Arc::new(pattern),
                    radius: 0.6,
                },
                policy: BreakPolicy {
                    max_depth: 1,
                    ..Default::default()
                },
                restitution: 0.2,
                ..Default::default()
            };
            w.add_destructible(
                box_solid([1.5, 1.0, 0.01])?,
                [0.0, 1.2, 0.0],
                IDENTITY,
                Motion::Fixed,
                material,
            )?;
            script.push((
                10,
                Action::Fire {
                    origin: [0.2, 1.3, 3.0],
                    velocity: [0.0, 0.0, -30.0],
                    radius: 0.05,
                    density: 7800.0,
                },
            ));
            w
        }
        "tower" => {
            let mut w = DestructionWorld::new(options)?;
            floor(&mut w)?;
            // Strong enough to carry the five crates above (3.7 kN on the lowest) and
            // the stack's settling, not the ball.
            let material = Material {
                density: 600.0,
                strength: 15_000.0,
                breakage: Breakage::Planar {
                    pieces: 8,
                    radius: 0.1,
                    axes: [true, true, true],
                },
                policy: BreakPolicy {
                    max_depth: 1,
                    ..Default::default()
                },
                ..Default::default()
            };
            for level in 0..6 {
                for col in 0..2 {
                    let x = col as f32 * 0.52 - 0.26;
                    let y = 0.25 + level as f32 * 0.501;
                    w.add_destructible(
                        box_solid([0.5, 0.5, 0.5])?,
                        [x, y, 0.0],
                        IDENTITY,
                        Motion::Dynamic,
                        material.clone(),
                    )?;
                }
            }
            script.push((
                30,
                Action::Fire {
                    origin: [0.0, 0.3, 4.0],
                    velocity: [0.0, 0.0, -20.0],
                    radius: 0.2,
                    density: 7800.0,
                },
            ));
            w
        }
        "stress" => {
            options.budgets = Budgets::default();
            let mut w = DestructionWorld::new(options)?;
            floor(&mut w)?;
            // Crates break by plane cuts (thesis 3.4), bunnies into Voronoi cells.
            let crates = Material {
                density: 1000.0,
                strength: 2000.0,
                breakage: Breakage::Planar {
                    pieces: 20,
                    radius: 0.1,
                    axes: [true; 3],
                },
                policy: BreakPolicy {
                    max_depth: 1,
                    ..Default::default()
                },
                ..Default::default()
            };
            let bunnies = Material {
                breakage: Breakage::Voronoi {
                    pieces: 20,
                    radius: 0.3,
                    falloff: 0.5,
                },
                ..crates.clone()
            };
            let crate_box = box_solid([0.4, 0.4, 0.4])?;
            let bunny = bunny(0.45)?;
            for i in 0..20 {
                let (x, z) = ((i % 5) as f32 * 0.9 - 1.8, (i / 5) as f32 * 0.9 - 1.35);
                let y = 2.0 + (i % 3) as f32 * 0.3;
                let (s, m) = if i % 2 == 0 {
                    (&crate_box, &crates)
                } else {
                    (&bunny, &bunnies)
                };
                w.add_destructible(s.clone(), [x, y, z], IDENTITY, Motion::Dynamic, m.clone())?;
            }
            w
        }
        _ => structure_scene(name, options, &mut script)
            .ok_or(WorldError::InvalidOption("unknown scene name"))??,
    };
    Ok(Scene {
        world,
        script,
        steps: 0,
    })
}

/// Runs the scene `name` for `steps` steps.
///
/// # Errors
/// Those of [`scene`].
pub fn run_scene(name: &str, steps: u64, seed: u64) -> Result<SceneRun, WorldError> {
    run_scene_with_delay(name, steps, seed, 0)
}

/// [`run_scene`] with fracture jobs ([`scene_with_delay`]).
///
/// # Errors
/// Those of [`scene_with_delay`].
pub fn run_scene_with_delay(
    name: &str,
    steps: u64,
    seed: u64,
    fracture_delay: u32,
) -> Result<SceneRun, WorldError> {
    let mut s = scene_with_delay(name, seed, fracture_delay)?;
    let mut out = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        let report = s.step();
        out.push(SceneStep {
            report,
            mass: s.world.total_mass(),
        });
    }
    Ok(SceneRun {
        name: name.to_string(),
        steps: out,
        hash: s.world.state_hash(),
    })
}
