//! Breaking a closed mesh into N fragments by repeated plane cuts (thesis 3.4).
//!
//! A FIFO of pieces: the front piece is cut by a plane through its centre, through the
//! impact point, or through the impact point moved by a random offset within a radius,
//! with a random normal or one limited to chosen axes. Both sides (split into islands,
//! thesis 3.5) go to the back. A plane that misses the piece, or meets a place where the
//! mesh passes through itself, is drawn again; after `max_attempts` draws the piece's own
//! centre is used, so N pieces asked give at least N fragments whenever the pieces can
//! be cut at all.
//!
//! Cuts go level by level: the pieces cut in one round are the ones the FIFO would cut
//! next, and they are independent, each with its own random stream (SplitMix64 keyed by
//! the seed and the piece's number), so a round can run in any order, or in parallel,
//! with the same result bit for bit.

use crate::fragment::{FractureError, Fragment, Lineage, SplitMix64};
use crate::islands::into_solids;
use crate::mesh::Mesh;
use crate::plane::Plane;
use crate::plane_split::plane_split_traced;
use crate::plane_split::{CapOptions, CutError, CutOptions};
use crate::solid::Solid;
use std::collections::VecDeque;

/// Where the cutting planes pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CutPoint {
    /// Through each piece's centre (the mean of its distinct positions).
    Centre,
    /// Through the impact point (falling back to the centre for pieces it misses).
    Impact([f64; 3]),
    /// Through the impact point moved by a uniform random offset within `radius`.
    NearImpact {
        /// The impact point.
        point: [f64; 3],
        /// Radius of the offset ball.
        radius: f64,
    },
}

/// Which way the cutting planes face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Normals {
    /// Uniformly random directions.
    Random,
    /// Random directions with the components not allowed set to zero (thesis 3.4): for
    /// example only `x` and `z` for cuts across a thin vertical wall.
    Axes {
        /// Whether the normal may have an x component.
        x: bool,
        /// Whether the normal may have a y component.
        y: bool,
        /// Whether the normal may have a z component.
        z: bool,
    },
}

/// Options of [`fracture_planar`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarOptions {
    /// How many fragments to make (at least; islands may add more).
    pub pieces: usize,
    /// Seed of the random planes: the same mesh, options and seed give the same fragments.
    pub seed: u64,
    /// Where the planes pass.
    pub point: CutPoint,
    /// Which way they face.
    pub normals: Normals,
    /// How the inside faces are made.
    pub caps: CapOptions,
    /// Plane draws per piece before falling back to its centre.
    pub max_attempts: u32,
    /// Cut each round's pieces on several threads, when the crate's `parallel` feature
    /// is on (it is ignored otherwise). The result is the same either way.
    pub parallel: bool,
}

impl Default for PlanarOptions {
    fn default() -> Self {
        PlanarOptions {
            pieces: 8,
            seed: 0,
            point: CutPoint::Centre,
            normals: Normals::Random,
            caps: CapOptions::default(),
            max_attempts: 8,
            parallel: true,
        }
    }
}

/// The centre of a piece: the mean of its distinct positions (the points). It lies inside
/// the piece's convex hull, and costs one pass over the vertices rather than over the
/// triangles.
fn centre(mesh: &Mesh) -> [f64; 3] {
    let mut seen = vec![false; mesh.point_count()];
    let mut sum = [0.0f64; 3];
    let mut n = 0usize;
    for (p, &point) in mesh.positions.iter().zip(&mesh.points) {
        if !std::mem::replace(&mut seen[point as usize], true) {
            for k in 0..3 {
                sum[k] += p[k] as f64;
            }
            n += 1;
        }
    }
    sum.map(|c| c / n.max(1) as f64)
}

/// A piece in the queue: its number (which keys its random stream), its mesh, and whether
/// it is known to be a topological sphere (connected, genus 0).
struct Piece {
    id: u64,
    mesh: Mesh,
    sphere: bool,
}

/// Whether a connected closed mesh is a topological sphere: Euler characteristic
/// `P − E + T = P − T/2 = 2` (every edge is shared by two triangles).
fn euler_is_two(mesh: &Mesh) -> bool {
    2 * mesh.point_count() == mesh.triangle_count() + 4
}

/// A side of a cut as pieces: split into islands, unless the piece was a sphere cut along
/// one simple loop, whose sides are spheres again (checked by their Euler characteristic).
fn side_parts(side: Mesh, sphere: bool, single_loop: bool) -> Vec<(Mesh, bool)> {
    if sphere && single_loop && euler_is_two(&side) {
        return vec![(side, true)];
    }
    into_solids(side)
        .into_iter()
        .map(|m| {
            let s = euler_is_two(&m);
            (m, s)
        })
        .collect()
}

/// The pieces a cut makes, each with whether it is a topological sphere; `None` when the
/// piece could not be cut.
type CutResult = Result<Option<Vec<(Mesh, bool)>>, CutError>;

/// Cuts one piece in two (or more, with islands), trying new planes where one misses.
/// `None` when no plane cuts it (for example a piece too thin to split in `f32`).
fn cut_piece(piece: &Piece, options: &PlanarOptions, cut: &CutOptions) -> CutResult {
    let (stream, sphere, piece) = (piece.id, piece.sphere, &piece.mesh);
    let mut rng = SplitMix64::new(options.seed, stream);
    let mask = match options.normals {
        Normals::Random => [true; 3],
        Normals::Axes { x, y, z } => [x, y, z],
    };
    let attempts = options.max_attempts.max(1);
    let middle = centre(piece);
    for attempt in 0..attempts * 2 {
        let fallback = attempt >= attempts;
        let origin = match (options.point, fallback) {
            (CutPoint::Centre, _) | (_, true) => middle,
            (CutPoint::Impact(p), false) => p,
            (CutPoint::NearImpact { point, radius }, false) => {
                let d = rng.in_ball([true; 3], false);
                [0, 1, 2].map(|k| point[k] + d[k] * radius)
            }
        };
        let normal = rng.in_ball(mask, true);
        let Ok(plane) = Plane::new(origin, normal) else {
            continue;
        };
        match plane_split_traced(piece, &plane, cut) {
            Ok((split, trace)) => {
                if let (Some(b), Some(a)) = (split.below, split.above) {
                    let mut out = side_parts(b, sphere, trace.single_loop);
                    out.extend(side_parts(a, sphere, trace.single_loop));
                    return Ok(Some(out));
                }
            }
            Err(
                CutError::SelfIntersecting { .. }
                | CutError::Unrepresentable { .. }
                | CutError::DegenerateCap { .. },
            ) => continue,
            Err(e) => return Err(e),
        }
    }
    Ok(None)
}

/// Cuts one round of pieces; each uses only its own random stream, so the order of the
/// work does not change the result.
fn cut_round(round: &[Piece], options: &PlanarOptions, cut: &CutOptions) -> Vec<CutResult> {
    #[cfg(feature = "parallel")]
    if options.parallel && round.len() > 1 {
        use rayon::prelude::*;
        return round
            .par_iter()
            .map(|p| cut_piece(p, options, cut))
            .collect();
    }
    round.iter().map(|p| cut_piece(p, options, cut)).collect()
}

/// Breaks a solid into at least `options.pieces` closed fragments by repeated plane cuts
/// (thesis 3.4), each with its mass properties. Fragments are solids again: they can be
/// broken in turn without another check.
///
/// # Errors
/// [`FractureError::InvalidOptions`] for zero pieces, no allowed normal axis, or a
/// non-finite impact point or radius.
pub fn fracture_planar(
    solid: &Solid,
    options: &PlanarOptions,
) -> Result<Vec<Fragment>, FractureError> {
    planar_fragments(solid, options, Lineage::ROOT)
}

/// [`fracture_planar`] for fragments of `lineage`.
pub(crate) fn planar_fragments(
    solid: &Solid,
    options: &PlanarOptions,
    lineage: Lineage,
) -> Result<Vec<Fragment>, FractureError> {
    let mesh = solid.mesh();
    if options.pieces == 0 {
        return Err(FractureError::InvalidOptions("pieces must be at least 1"));
    }
    if let Normals::Axes { x, y, z } = options.normals {
        if !(x || y || z) {
            return Err(FractureError::InvalidOptions(
                "no axis is allowed for the normals",
            ));
        }
    }
    match options.point {
        CutPoint::Impact(p) if p.iter().any(|c| !c.is_finite()) => {
            return Err(FractureError::InvalidOptions(
                "the impact point is not finite",
            ))
        }
        CutPoint::NearImpact { point, radius }
            if point.iter().any(|c| !c.is_finite()) || !radius.is_finite() || radius < 0.0 =>
        {
            return Err(FractureError::InvalidOptions(
                "the impact point or radius is not finite and non-negative",
            ))
        }
        _ => {}
    }
    let cut = CutOptions {
        caps: Some(options.caps),
    };

    // Pieces are numbered in the order they are made; the number keys the random stream.
    let mut next_id = 1u64;
    let mut queue: VecDeque<Piece> = VecDeque::new();
    for m in into_solids(mesh.clone()) {
        let sphere = euler_is_two(&m);
        queue.push_back(Piece {
            id: next_id,
            mesh: m,
            sphere,
        });
        next_id += 1;
    }
    let mut done: Vec<Piece> = Vec::new();
    while queue.len() + done.len() < options.pieces && !queue.is_empty() {
        // One round: cut as many front pieces as fragments are still missing.
        let want = (options.pieces - queue.len() - done.len()).min(queue.len());
        let round: Vec<Piece> = queue.drain(..want).collect();
        let results = cut_round(&round, options, &cut);
        for (piece, result) in round.into_iter().zip(results) {
            match result.map_err(FractureError::Cut)? {
                Some(parts) => {
                    for (mesh, sphere) in parts {
                        queue.push_back(Piece {
                            id: next_id,
                            mesh,
                            sphere,
                        });
                        next_id += 1;
                    }
                }
                // It cannot be cut: it is final.
                None => done.push(piece),
            }
        }
    }
    let mut all: Vec<Piece> = done;
    all.extend(queue);
    all.sort_by_key(|p| p.id);
    lineage.fragments(all.into_iter().map(|p| p.mesh).collect(), options.parallel)
}
