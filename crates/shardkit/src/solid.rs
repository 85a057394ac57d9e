//! A mesh checked once to bound a solid, so that it can be broken again and again
//! without checking it each time.

use crate::invariants::{check_closed, check_degenerate, check_outward, InvariantError};
use crate::mesh::Mesh;
use crate::repair::RepairReport;
use crate::weld::{self, Weld};

/// Options of [`Solid::with_options`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolidOptions {
    /// How the input is welded and cleaned before it is checked ([`Weld::Auto`] unless
    /// set).
    pub weld: Weld,
}

/// A closed, consistently oriented, edge-manifold mesh without degenerate triangles that
/// bounds a volume with its faces outward (no flat component): the input that fracture
/// needs. Checking costs a pass with a hash map over every edge, so
/// it is done once, when the `Solid` is made (at asset load, not in the frame that breaks
/// it); fragments come out as `Solid`s already, since cuts keep these invariants.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    mesh: Mesh,
    welding: RepairReport,
}

impl Solid {
    /// Welds `mesh` with the default tolerance ([`Weld::Auto`]), then checks it
    /// ([`check_closed`], [`check_degenerate`], [`check_outward`]) and wraps it.
    /// [`Solid::welding`] says what welding changed.
    ///
    /// It does not look for a surface passing through itself
    /// ([`crate::check_self_intersections`] does, at four to five times the cost; the
    /// Stanford Bunny scans of the thesis do at their closing triangles). Such a solid
    /// still breaks: a cut that meets the intersection fails with
    /// [`crate::CutError::SelfIntersecting`] and fracture tries other planes; no piece
    /// comes out open, flat or inside out.
    pub fn new(mesh: Mesh) -> Result<Solid, InvariantError> {
        Solid::with_options(mesh, &SolidOptions::default())
    }

    /// [`Solid::new`] with the welding of `options` (see the `weld` module: points within
    /// the tolerance joined, collapsed, duplicate and sliver triangles removed), or none
    /// with [`Weld::Off`]. A mesh that is open or non-manifold after welding keeps the
    /// error it had.
    pub fn with_options(mesh: Mesh, options: &SolidOptions) -> Result<Solid, InvariantError> {
        let mut welding = RepairReport::default();
        let mesh = match weld::tolerance(&mesh, options.weld) {
            Some(tol) => {
                let (mesh, checked) = weld::weld_within(mesh, tol, &mut welding);
                if mesh.triangle_count() == 0 {
                    return Err(InvariantError::NothingLeft);
                }
                checked?;
                mesh
            }
            None => {
                check_closed(&mesh)?;
                check_degenerate(&mesh)?;
                mesh
            }
        };
        check_outward(&mesh)?;
        Ok(Solid { mesh, welding })
    }

    /// Wraps a mesh that is closed by construction (a piece of a `Solid`'s cut).
    pub(crate) fn trusted(mesh: Mesh) -> Solid {
        debug_assert_eq!(check_closed(&mesh), Ok(()));
        Solid {
            mesh,
            welding: RepairReport::default(),
        }
    }

    /// What welding changed when this solid was made from its input (nothing, for a
    /// fragment).
    pub fn welding(&self) -> &RepairReport {
        &self.welding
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
