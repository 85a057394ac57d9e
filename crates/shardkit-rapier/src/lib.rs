//! Destructible objects in a Rapier world.
//!
//! A [`DestructionWorld`] wraps a Rapier pipeline. It holds static geometry, dynamic
//! bodies, projectiles (with continuous collision detection) and destructible objects.
//! When a contact force on a destructible passes its material's strength, the object
//! breaks at the contact point by the core's impact-localised fracture (planar, Voronoi
//! or a glass pattern) or swaps to fragments made ahead of time. Each fragment becomes a
//! body with its exact mass and inertia (density × the closed mesh's volume) and convex
//! colliders; it moves on with its parent's velocity at its own centroid (v + ω × r)
//! plus a share of the impact's impulse, and may break again under the material's
//! policy. Budgets bound the work: fractures per step, live fragments, debris removal
//! after sleep or a lifetime, and tiny fragments merged or culled. Objects can also take
//! damage decals and swap through damaged models (thesis 1 and 2).
//!
//! ```
//! use shardkit::{builtin, Solid};
//! use shardkit_rapier::{DestructionWorld, Material, Motion, WorldOptions};
//!
//! let mut world = DestructionWorld::new(WorldOptions::default()).unwrap();
//! world.add_static_box([0.0, -0.5, 0.0], [10.0, 0.5, 10.0]).unwrap();
//! let cube = Solid::new(builtin::cube(1.0)).unwrap();
//! let material = Material { strength: 50.0, ..Default::default() };
//! let id = world
//!     .add_destructible(cube, [0.0, 4.0, 0.0], [0.0, 0.0, 0.0, 1.0], Motion::Dynamic, material)
//!     .unwrap();
//! let mut broke = false;
//! for _ in 0..120 {
//!     broke |= world.step().fractures.iter().any(|f| f.object == id);
//! }
//! assert!(broke, "the cube breaks when it lands");
//! ```

mod budget;
mod colliders;
mod debris;
mod impacts;
mod jobs;
mod material;
mod scenes;
mod structure;
mod structure_on_hit;
mod structure_scenes;
mod world;

pub use budget::{Budgets, TinyFragments};
pub use debris::Debris;
pub use material::{Breakage, ColliderKind, DecalStyle, Material};
pub use scenes::{
    run_scene, run_scene_with_delay, scene, scene_with_delay, Scene, SceneRun, SceneStep,
    SCENE_NAMES,
};
pub use structure::{
    StructureId, StructureMaterial, StructureParts, StructureView, ANCHOR_MARGIN, COLLIDER_GAP,
};
pub use structure_on_hit::StructureOnHit;
pub use world::{
    DamageStates, DestructionWorld, FractureReport, Motion, ObjectId, ObjectKind, ObjectView,
    StepReport, WorldError, WorldEvent, WorldOptions,
};

/// The Rapier crate this one is built on, for callers that reach into
/// [`DestructionWorld::physics`].
pub use rapier3d;
