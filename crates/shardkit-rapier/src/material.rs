//! What a destructible object is made of, and how it breaks.

use shardkit::{
    mass_properties, BreakPolicy, DecompositionOptions, Fragment, GlassPattern, InvariantError,
    Mesh, Solid, ROOT_ID,
};
use std::sync::Arc;

/// How an object breaks at an impact (thesis 3.4, 4 and 2.1).
#[derive(Clone, Debug)]
pub enum Breakage {
    /// Repeated plane cuts through points near the impact.
    Planar {
        /// Fragments to make (at least).
        pieces: usize,
        /// Cuts pass within this distance of the impact point (0: through it).
        radius: f64,
        /// Which components the cut normals may have (thesis 3.4's axis limits).
        axes: [bool; 3],
    },
    /// 3D Voronoi cells of sites clustered at the impact point.
    Voronoi {
        /// Sites (fragments, when all fall inside).
        pieces: usize,
        /// The sites lie within this distance of the impact point.
        radius: f64,
        /// How strongly they cluster at it (0: uniform in the ball).
        falloff: f64,
    },
    /// A glass pattern, made ahead of time, placed at the impact point (thesis 4).
    Glass {
        /// The pattern (unit disc).
        pattern: Arc<GlassPattern>,
        /// The size of the pattern's unit disc on the pane.
        radius: f64,
    },
    /// Swap to fragments made ahead of time (thesis 2.1), given in the object's frame.
    Prefractured(Arc<Vec<Fragment>>),
}

impl Breakage {
    /// A swap to `meshes`, fragments made ahead of time (by `shardkit fracture`, read back
    /// with `shardkit-io`) in the object's frame: each becomes a fragment of depth 1 whose
    /// id is its index plus one.
    ///
    /// # Errors
    /// The first mesh that is not a valid solid, with its index.
    pub fn prefractured(meshes: Vec<Mesh>) -> Result<Breakage, (usize, InvariantError)> {
        let mut fragments = Vec::with_capacity(meshes.len());
        for (i, m) in meshes.into_iter().enumerate() {
            let solid = Solid::new(m).map_err(|e| (i, e))?;
            fragments.push(Fragment {
                mass: mass_properties(solid.mesh()),
                solid,
                id: i as u64 + 1,
                parent: ROOT_ID,
                depth: 1,
            });
        }
        Ok(Breakage::Prefractured(Arc::new(fragments)))
    }
}

/// How fragments collide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColliderKind {
    /// One convex hull of at most this many points per fragment: the exact hull of its
    /// vertices, decimated to `max_points` of them when it has more, so it lies inside
    /// the exact hull and can leave a fragment's vertices a little outside
    /// ([`Fragment::convex_hull`]).
    Hull {
        /// Hull points (at least 4); more are decimated.
        max_points: usize,
    },
    /// One convex hull per fragment, with at most `max_points` vertices, that contains
    /// every vertex of the fragment exactly ([`Fragment::collider_hull`]): the exact
    /// hull when it has that few vertices, otherwise a slightly larger polytope cut from
    /// the exact hull's face planes, whose vertices are new points. Slower to build than
    /// [`ColliderKind::Hull`] on fragments of many points.
    ContainingHull {
        /// Most hull vertices (below 4 counts as 4).
        max_points: usize,
    },
    /// A convex decomposition (V-HACD) per fragment: slower to build, tighter for
    /// concave fragments.
    Decomposition(DecompositionOptions),
}

/// What a damage decal looks like.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecalStyle {
    /// Width and height of the quad.
    pub size: [f64; 2],
    /// Depth of the projection box.
    pub depth: f64,
    /// Decals kept per object: the oldest goes when one more is added.
    pub max_per_object: usize,
}

/// A destructible object's material.
#[derive(Clone, Debug)]
pub struct Material {
    /// Mass per unit volume.
    pub density: f64,
    /// The contact force (the sum of the contact forces' magnitudes, in force units) at
    /// which it breaks.
    pub strength: f32,
    /// How it breaks.
    pub breakage: Breakage,
    /// Which fragments may break again (depth, volume, size).
    pub policy: BreakPolicy,
    /// How its fragments collide.
    pub collider: ColliderKind,
    /// The share of the impact's impulse given to the fragments on top of the motion
    /// they inherit, spread over them by mass and nearness to the impact.
    pub impulse_transfer: f32,
    /// Seconds a new fragment must live before it may break again.
    pub cooldown: f32,
    /// Friction coefficient of its colliders.
    pub friction: f32,
    /// Restitution coefficient of its colliders.
    pub restitution: f32,
    /// Damage decals left at impacts strong enough to register (half the strength or
    /// more), if any.
    pub decals: Option<DecalStyle>,
}

impl Default for Material {
    /// Density 1, strength 100, 16 Voronoi pieces in a radius of 1 with falloff 1,
    /// fragments breaking again down to depth 2, hulls of at most 64 points, half of the
    /// impulse transferred, a cooldown of 0.25 s, and no decals.
    fn default() -> Self {
        Material {
            density: 1.0,
            strength: 100.0,
            breakage: Breakage::Voronoi {
                pieces: 16,
                radius: 1.0,
                falloff: 1.0,
            },
            policy: BreakPolicy {
                max_depth: 2,
                ..Default::default()
            },
            collider: ColliderKind::Hull { max_points: 64 },
            impulse_transfer: 0.5,
            cooldown: 0.25,
            friction: 0.6,
            restitution: 0.1,
            decals: None,
        }
    }
}
