//! A mesh checked once to bound a solid, so that it can be broken again and again
//! without checking it each time.

use crate::invariants::{check_closed, check_degenerate, check_outward, InvariantError};
use crate::mesh::Mesh;

/// A closed, consistently oriented, edge-manifold mesh without degenerate triangles that
/// bounds a volume with its faces outward (no flat component): the input that fracture
/// needs. Checking costs a pass with a hash map over every edge, so
/// it is done once, when the `Solid` is made (at asset load, not in the frame that breaks
/// it); fragments come out as `Solid`s already, since cuts keep these invariants.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    mesh: Mesh,
}

impl Solid {
    /// Checks `mesh` ([`check_closed`], [`check_degenerate`], [`check_outward`]) and wraps
    /// it.
    ///
    /// It does not look for a surface passing through itself
    /// ([`crate::check_self_intersections`] does, at four to five times the cost; the
    /// Stanford Bunny scans of the thesis do at their closing triangles). Such a solid
    /// still breaks: a cut that meets the intersection fails with
    /// [`crate::CutError::SelfIntersecting`] and fracture tries other planes; no piece
    /// comes out open, flat or inside out.
    pub fn new(mesh: Mesh) -> Result<Solid, InvariantError> {
        check_closed(&mesh)?;
        check_degenerate(&mesh)?;
        check_outward(&mesh)?;
        Ok(Solid { mesh })
    }

    /// Wraps a mesh that is closed by construction (a piece of a `Solid`'s cut).
    pub(crate) fn trusted(mesh: Mesh) -> Solid {
        debug_assert_eq!(check_closed(&mesh), Ok(()));
        Solid { mesh }
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Gives the mesh back.
    pub fn into_mesh(self) -> Mesh {
        self.mesh
    }
}
