//! One entry point for every fracture method, and breaking fragments again.

use crate::fragment::{BreakPolicy, FractureError, Fragment, Lineage};
use crate::glass_fracture::{glass_fragments, GlassOptions, GlassPattern};
use crate::planar_fracture::{planar_fragments, PlanarOptions};
use crate::solid::Solid;
use crate::voronoi_fracture::{voronoi_fragments, VoronoiOptions};

/// A fracture method and its options.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Repeated plane cuts ([`crate::fracture_planar`]).
    Planar(PlanarOptions),
    /// 3D Voronoi cells ([`crate::fracture_voronoi`]).
    Voronoi(VoronoiOptions),
    /// A glass pattern placed at the impact point ([`crate::fracture_glass`]).
    Glass(GlassPattern, GlassOptions),
}

/// Breaks an unbroken solid by `method`: fragments of depth 1 whose parent is
/// [`crate::ROOT_ID`].
///
/// # Errors
/// Those of the method's own function.
pub fn fracture(solid: &Solid, method: &Method) -> Result<Vec<Fragment>, FractureError> {
    run(solid, method, Lineage::ROOT)
}

impl Fragment {
    /// Breaks this fragment again by `method`, if `policy` allows it: `None` when it does
    /// not. The new fragments have this one as their parent and one more level of depth.
    ///
    /// # Errors
    /// Those of the method's own function.
    pub fn fracture(
        &self,
        method: &Method,
        policy: &BreakPolicy,
    ) -> Result<Option<Vec<Fragment>>, FractureError> {
        if !policy.allows(self) {
            return Ok(None);
        }
        run(&self.solid, method, Lineage::of(self)).map(Some)
    }
}

fn run(solid: &Solid, method: &Method, lineage: Lineage) -> Result<Vec<Fragment>, FractureError> {
    match method {
        Method::Planar(o) => planar_fragments(solid, o, lineage),
        Method::Voronoi(o) => voronoi_fragments(solid, o, lineage),
        Method::Glass(p, o) => glass_fragments(solid, p, o, lineage),
    }
}
