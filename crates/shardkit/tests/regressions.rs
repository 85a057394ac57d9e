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

/// Used to break: a needle triangle (one corner far above the plane, the other two a few
/// ulps apart below it) has two cut vertices that nearly meet. The snap rule took that as
/// "the corner they surround is on the plane" and treated a corner 0.5 away as lying on
/// it, so the piece above kept whole triangles reaching 0.05 below the plane (found by
/// the Voronoi fracture of the sphere, 40 cells). Now the corner must also be within 64
/// ulps of the cut vertices.
#[test]
fn issue_needle_triangle_corner_snapped_from_afar() {
    let ulp = f32::EPSILON * 0.5;
    let a = [0.5f32, 0.0, -1.0];
    let b = [0.5 + 2.0 * ulp, 0.0, -1.0 + ulp];
    let positions = vec![[0.0, 0.0, 1.0], a, b, [-0.5, 0.5, -1.0]];
    let mut tris = vec![[0u32, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]];
    let m = shardkit::Mesh::from_triangles(positions.clone(), tris.clone()).unwrap();
    if shardkit::volume(&m) < 0.0 {
        for t in &mut tris {
            t.swap(1, 2);
        }
    }
    let m = shardkit::Mesh::from_triangles(positions, tris).unwrap();
    shardkit::check_closed(&m).unwrap();
    shardkit::check_degenerate(&m).unwrap();
    let plane = Plane::new([0.0; 3], [0.0, 0.0, 1.0]).unwrap();
    let split = shardkit::plane_split(&m, &plane, &Default::default()).unwrap();
    let (below, above) = (split.below.unwrap(), split.above.unwrap());
    for (piece, want) in [
        (&below, shardkit::Sign::Negative),
        (&above, shardkit::Sign::Positive),
    ] {
        for p in piece.positions() {
            let s = plane.side(p.map(|c| c as f64));
            assert!(
                s == want || s == shardkit::Sign::Zero,
                "{p:?} on the wrong side"
            );
        }
    }
    // The tetrahedron is itself a sliver: compare volumes against its box (about 1).
    let total = shardkit::volume(&below) + shardkit::volume(&above);
    assert!((total - shardkit::volume(&m)).abs() <= 1e-6, "{total}");
}
