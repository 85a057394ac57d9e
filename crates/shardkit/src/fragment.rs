//! Fragments: what every fracture method returns, their lineage, and the policy that
//! decides whether one may break again.

use crate::mass_properties::{mass_properties, MassProperties};
use crate::mesh::Mesh;
use crate::plane_split::CutError;
use crate::solid::Solid;
use crate::voronoi_cells::VoronoiError;
use std::fmt;

/// A piece of a broken mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Fragment {
    /// Its closed mesh (inside faces have the cap material), ready to break again.
    pub solid: Solid,
    /// Its volume, centroid and inertia (unit density).
    pub mass: MassProperties,
    /// Its id: drawn from its parent's id and its index among its siblings, so the same
    /// fracture gives the same ids. Two ids of one tree agree with probability 2⁻⁶⁴.
    pub id: u64,
    /// The id of what broke: [`ROOT_ID`] for a fragment of an unbroken object.
    pub parent: u64,
    /// How many times it and its ancestors broke: 1 for a fragment of an unbroken object.
    pub depth: u32,
}

/// The id of an unbroken object, the parent of its first fragments.
pub const ROOT_ID: u64 = 0;

impl Fragment {
    /// An unbroken object as a fragment of depth 0 with id [`ROOT_ID`], so that
    /// [`Fragment::fracture`] breaks it into fragments of depth 1, as [`crate::fracture`]
    /// does.
    pub fn whole(solid: Solid) -> Fragment {
        let mass = mass_properties(solid.mesh());
        Fragment {
            solid,
            mass,
            id: ROOT_ID,
            parent: ROOT_ID,
            depth: 0,
        }
    }

    /// The fragment's mesh.
    pub fn mesh(&self) -> &Mesh {
        self.solid.mesh()
    }

    /// Its convex hull from at most `max_points` of its points (see
    /// [`crate::convex_hull`]): inside the exact hull, so it can leave vertices out;
    /// [`Fragment::collider_hull`] contains them all.
    ///
    /// # Errors
    /// [`crate::HullError`] when the hull cannot be built.
    #[cfg(feature = "hulls")]
    pub fn convex_hull(&self, max_points: usize) -> Result<crate::ConvexHull, crate::HullError> {
        crate::convex_hull(self.mesh(), max_points)
    }

    /// Its collision hull: at most `max_points` vertices (at least 4), containing every
    /// vertex of the fragment exactly (see [`crate::containing_hull`]).
    ///
    /// # Errors
    /// [`crate::HullError`] when the fragment bounds no volume.
    #[cfg(feature = "hulls")]
    pub fn collider_hull(&self, max_points: usize) -> Result<crate::ConvexHull, crate::HullError> {
        crate::containing_hull(self.mesh(), max_points)
    }

    /// Convex parts approximating a concave fragment (V-HACD, see
    /// [`crate::convex_decomposition`]).
    ///
    /// # Errors
    /// [`crate::HullError`] when the decomposition fails.
    #[cfg(feature = "hulls")]
    pub fn convex_decomposition(
        &self,
        options: &crate::DecompositionOptions,
    ) -> Result<Vec<crate::ConvexHull>, crate::HullError> {
        crate::convex_decomposition(self.mesh(), options)
    }

    /// The largest side of its axis-aligned bounding box.
    pub fn size(&self) -> f64 {
        let (lo, hi) = self.mesh().bounds();
        (0..3)
            .map(|k| hi[k] as f64 - lo[k] as f64)
            .fold(0.0, f64::max)
    }
}

/// Which fragments may break again.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BreakPolicy {
    /// Fragments of this depth or deeper stay whole.
    pub max_depth: u32,
    /// Fragments of a smaller volume stay whole.
    pub min_volume: f64,
    /// Fragments whose bounding box's largest side is smaller stay whole.
    pub min_size: f64,
}

impl Default for BreakPolicy {
    fn default() -> Self {
        BreakPolicy {
            max_depth: 3,
            min_volume: 0.0,
            min_size: 0.0,
        }
    }
}

impl BreakPolicy {
    /// Whether `fragment` may break again.
    pub fn allows(&self, fragment: &Fragment) -> bool {
        fragment.depth < self.max_depth
            && fragment.mass.volume >= self.min_volume
            && fragment.size() >= self.min_size
    }
}

/// Why a fracture could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum FractureError {
    /// An option is out of range.
    InvalidOptions(&'static str),
    /// A cut failed in a way that another plane cannot avoid.
    Cut(CutError),
    /// The Voronoi cells of the sites could not be built.
    Voronoi(VoronoiError),
}

impl fmt::Display for FractureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FractureError::InvalidOptions(what) => write!(f, "invalid fracture options: {what}"),
            FractureError::Cut(e) => write!(f, "a cut failed: {e}"),
            FractureError::Voronoi(e) => write!(f, "the Voronoi cells failed: {e}"),
        }
    }
}

impl std::error::Error for FractureError {}

/// The id of the `index`-th child of `parent` (SplitMix64's finaliser; never `ROOT_ID`).
pub(crate) fn child_id(parent: u64, index: usize) -> u64 {
    let mut z = parent
        .wrapping_mul(0x9e37_79b9_7f4a_7c15)
        .wrapping_add(index as u64)
        .wrapping_add(0x632b_e59b_d9b4_e019);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    if z == ROOT_ID {
        1
    } else {
        z
    }
}

/// Where a set of fragments comes from: the id and depth of what broke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Lineage {
    pub id: u64,
    pub depth: u32,
}

impl Lineage {
    /// An unbroken object.
    pub const ROOT: Lineage = Lineage {
        id: ROOT_ID,
        depth: 0,
    };

    /// Closed meshes made by a fracture, as fragments of this lineage (their mass
    /// properties on several threads when `parallel` and the crate's `parallel` feature
    /// are on; the result is the same).
    ///
    /// # Errors
    /// [`CutError::SelfIntersecting`] (in [`FractureError::Cut`]) where a fragment bounds
    /// no volume: flat, or inside out. A solid that passes through itself can give such a
    /// piece (issue 7, found by fuzzing); one that does not never does. Only fragments
    /// whose volume is under a millionth of their bounds' are checked exactly, so the
    /// check costs nothing on the others.
    pub fn fragments(
        self,
        meshes: Vec<Mesh>,
        parallel: bool,
    ) -> Result<Vec<Fragment>, FractureError> {
        let one = |(i, m): (usize, Mesh)| self.fragment(i, m);
        #[cfg(feature = "parallel")]
        if parallel && meshes.len() > 1 {
            use rayon::prelude::*;
            // Every result first, then the first error in order: the same as serial.
            let all: Vec<_> = meshes.into_par_iter().enumerate().map(one).collect();
            return all.into_iter().collect();
        }
        #[cfg(not(feature = "parallel"))]
        let _ = parallel;
        meshes.into_iter().enumerate().map(one).collect()
    }

    /// Fragment `i` of this lineage: `mesh` with its mass properties.
    fn fragment(self, i: usize, m: Mesh) -> Result<Fragment, FractureError> {
        let mass = mass_properties(&m);
        let (lo, hi) = m.bounds();
        let bounds: f64 = (0..3).map(|k| hi[k] as f64 - lo[k] as f64).product();
        if !(mass.volume > 1e-6 * bounds && mass.volume > 0.0)
            && (mass.volume <= 0.0 || crate::invariants::check_outward(&m).is_err())
        {
            return Err(FractureError::Cut(CutError::SelfIntersecting {
                near: mass.centroid,
            }));
        }
        Ok(Fragment {
            mass,
            solid: Solid::trusted(m),
            id: child_id(self.id, i),
            parent: self.id,
            depth: self.depth + 1,
        })
    }

    /// The lineage of a fragment, for its own fragments.
    pub fn of(fragment: &Fragment) -> Lineage {
        Lineage {
            id: fragment.id,
            depth: fragment.depth,
        }
    }
}

/// A 64-bit SplitMix generator: small, fast, well mixed, the same on every platform.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    /// The generator of stream `stream` of `seed`.
    pub fn new(seed: u64, stream: u64) -> SplitMix64 {
        let mut r = SplitMix64(seed ^ stream.wrapping_mul(0xd1b5_4a32_d192_ed03));
        r.next_u64();
        r
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [-1, 1).
    pub fn signed(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    /// A uniformly random direction in the unit ball (by rejection), or on its sphere.
    pub fn in_ball(&mut self, mask: [bool; 3], on_sphere: bool) -> [f64; 3] {
        for _ in 0..64 {
            let v = [0, 1, 2].map(|k| if mask[k] { self.signed() } else { 0.0 });
            let l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            if l2 <= 1.0 && l2 > 1e-6 {
                return if on_sphere {
                    let l = l2.sqrt();
                    v.map(|c| c / l)
                } else {
                    v
                };
            }
        }
        // Practically unreachable (probability < 1e-30): any allowed axis.
        let k = mask.iter().position(|&m| m).unwrap_or(0);
        let mut v = [0.0; 3];
        v[k] = 1.0;
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn child_ids_differ_and_are_never_root() {
        let mut seen = std::collections::HashSet::new();
        for p in [ROOT_ID, 1, 2, u64::MAX] {
            for i in 0..1000 {
                let id = child_id(p, i);
                assert_ne!(id, ROOT_ID);
                assert!(seen.insert(id), "id {id} repeats");
            }
        }
    }
}
