//! shardkit: real-time destruction of triangle meshes.
//!
//! Cut any closed triangle mesh by a plane into closed pieces whose cut faces (caps)
//! are triangulated by a constrained Delaunay triangulation; separate the pieces'
//! islands; compute their mass properties from the true volume; break a mesh into N
//! fragments by repeated cuts. Every sign test is exact ([`Sign`] comes from one
//! predicates module built on Shewchuk's arithmetic).
//!
//! ```
//! use shardkit::{builtin, check_closed, fracture_planar, plane_split, split_islands, volume};
//! use shardkit::{CutOptions, PlanarOptions, Plane, Solid};
//!
//! let torus = builtin::torus(1.0, 0.4, 48, 24);
//! // Cut the ring through its axis: each side is one closed C-shaped piece.
//! let plane = Plane::new([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
//! let split = plane_split(&torus, &plane, &CutOptions::default()).unwrap();
//! let below = split.below.unwrap();
//! let above = split.above.unwrap();
//! check_closed(&below).unwrap();
//! check_closed(&above).unwrap();
//! let total = volume(&below) + volume(&above);
//! assert!((total - volume(&torus)).abs() < 1e-5 * volume(&torus));
//! assert_eq!(split_islands(&below).len(), 1);
//!
//! // Check a mesh once, then break it into at least 20 closed fragments.
//! let solid = Solid::new(torus).unwrap();
//! let options = PlanarOptions { pieces: 20, seed: 7, ..Default::default() };
//! let fragments = fracture_planar(&solid, &options).unwrap();
//! assert!(fragments.len() >= 20);
//! ```
//!
//! See `ARCHITECTURE.md` in the repository for how the modules fit together.

#![warn(missing_docs)]

mod anchors;
mod bonds;
mod cdt;
mod cholesky;
mod coarse_correction;
#[cfg(feature = "hulls")]
mod containing_hull;
#[cfg(feature = "hulls")]
mod convex_hull;
mod decal;
mod fracture;
mod fragment;
mod fragment_hash;
mod glass_fracture;
mod invariants;
mod islands;
mod mass_properties;
mod math;
mod mesh;
mod planar_fracture;
mod plane;
mod plane_split;
mod point_in_mesh;
mod predicates;
#[cfg(feature = "hulls")]
mod quickhull;
mod repair;
mod self_intersections;
mod solid;
mod stress_solver;
mod support_graph;
mod voronoi_cells;
mod voronoi_fracture;
mod weld;

pub mod builtin;

pub use anchors::{anchor_bonds, Anchor};
pub use bonds::{fragment_bonds, Bond, BondOptions};
pub use cdt::{delaunay, triangulate_constrained, CdtError};
#[cfg(feature = "hulls")]
pub use containing_hull::{containing_hull, containing_hull_of_points};
#[cfg(feature = "hulls")]
pub use convex_hull::{
    convex_decomposition, convex_hull, convex_hull_of_points, ConvexHull, DecompositionOptions,
    HullError,
};
pub use decal::{project_decal, Decal, DecalError, DecalOptions};
pub use fracture::{fracture, Method};
pub use fragment::{BreakPolicy, FractureError, Fragment, ROOT_ID};
pub use fragment_hash::fragments_hash;
pub use glass_fracture::{
    fracture_glass, glass_sites, pane_normal, GlassOptions, GlassPattern, PatternOptions,
};
pub use invariants::{
    check_closed, check_degenerate, check_outward, check_self_intersections, check_volume, inspect,
    is_degenerate, InvariantError, MeshReport,
};
pub use islands::{split_islands, split_solids, triangle_components};
pub use mass_properties::{mass_properties, volume, MassProperties};
pub use mesh::{Mesh, MeshBuffers, MeshError, INSIDE_MATERIAL};
pub use planar_fracture::{fracture_planar, CutPoint, Normals, PlanarOptions};
pub use plane::{Plane, PlaneError};
pub use plane_split::{plane_split, CapOptions, CutError, CutOptions, Split};
pub use point_in_mesh::PointInMesh;
pub use predicates::Sign;
pub use repair::{repair, RepairError, RepairOptions, RepairReport};
pub use self_intersections::self_intersections;
pub use solid::{Solid, SolidOptions};
pub use stress_solver::{
    force_imbalance, BondImpulse, BondStress, NodeLoad, SolveReport, StressError, StressLimits,
    StressMaterial, StressNode, StressSettings, StressSolver, StressStep, MAX_LOAD,
};
pub use support_graph::{IslandSplit, SupportGraph, SupportGraphError, WORLD};
pub use voronoi_cells::{voronoi_cells, VoronoiCell, VoronoiError};
pub use voronoi_fracture::{fracture_voronoi, voronoi_sites, Sites, VoronoiOptions};
pub use weld::{weld, Weld};
