//! Named regression tests: each opens with what used to break.

mod common;

use common::cut_and_check;
use shardkit::{builtin, Plane};

/// Used to break: the default torus cut by x = 0 through its axis gave
/// `CutError::DegenerateCap`. Vertices at 90° lie 1.6e-8 off the plane (f32 cos), so cut
/// points on their edges differed from them only in x: distinct in 3D, one point in the
/// cap's 2D frame. Such vertices are now snapped onto the plane.
#[test]
fn issue_torus_axis_cut_coincident_cap_points() {
    let torus = builtin::builtin("torus").unwrap();
    for n in [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]] {
        let plane = Plane::new([0.0; 3], n).unwrap();
        let pieces = cut_and_check(&torus, &plane, "torus");
        assert_eq!(pieces.len(), 2);
    }
    let sphere = builtin::builtin("sphere").unwrap();
    let plane = Plane::new([0.0; 3], [1.0, 0.0, 0.0]).unwrap();
    cut_and_check(&sphere, &plane, "sphere");
}
