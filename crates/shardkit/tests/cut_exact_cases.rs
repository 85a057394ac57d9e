//! Cuts placed exactly through vertices, along edges and on coplanar faces, where a
//! tolerance-based cutter makes slivers, drops triangles or leaves T-junctions.

mod common;

use common::{check_pieces, cut_and_check, shared_mesh};
use shardkit::{builtin, plane_split, volume, CutOptions, Mesh, Plane};

fn corners(mesh: &Mesh) -> Vec<[f64; 3]> {
    let mut pts: Vec<[f64; 3]> = mesh
        .positions()
        .iter()
        .map(|p| p.map(|c| c as f64))
        .collect();
    pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    pts.dedup();
    pts
}

/// Every plane through three distinct vertices of the mesh (both orientations).
fn all_vertex_triples(mesh: &Mesh, name: &str, stride: usize) {
    let pts = corners(mesh);
    let mut count = 0;
    for i in (0..pts.len()).step_by(stride) {
        for j in i + 1..pts.len() {
            for k in j + 1..pts.len() {
                let Ok(plane) = Plane::from_points(pts[i], pts[j], pts[k]) else {
                    continue; // collinear
                };
                for p in [plane, plane.flipped()] {
                    cut_and_check(mesh, &p, name);
                    count += 1;
                }
            }
        }
    }
    assert!(count > 0);
}

#[test]
fn cube_planes_through_every_vertex_triple() {
    all_vertex_triples(&builtin::cube(1.0), "cube", 1);
}

#[test]
fn box_with_hole_planes_through_vertex_triples() {
    all_vertex_triples(&builtin::box_with_hole(2.0, 1.0), "box-with-hole", 3);
}

#[test]
fn shared_cube_planes_through_vertex_triples() {
    let Some(cube) = shared_mesh("cube.obj") else {
        return;
    };
    all_vertex_triples(&cube, "cube.obj", 2);
}

#[test]
fn plane_on_a_face_keeps_the_mesh_whole() {
    let cube = builtin::cube(1.0);
    for (o, n) in [
        ([0.5, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([0.0, -0.5, 0.0], [0.0, -1.0, 0.0]),
        ([0.0, 0.0, 0.5], [0.0, 0.0, 1.0]),
    ] {
        let plane = Plane::new(o, n).unwrap();
        let s = plane_split(&cube, &plane, &CutOptions::default()).unwrap();
        assert_eq!(s.below.as_ref(), Some(&cube));
        assert!(s.above.is_none());
        let s = plane_split(&cube, &plane.flipped(), &CutOptions::default()).unwrap();
        assert_eq!(s.above.as_ref(), Some(&cube));
        assert!(s.below.is_none());
    }
}

#[test]
fn axis_cuts_of_the_cube_have_exact_volumes() {
    let cube = builtin::cube(1.0);
    for axis in 0..3 {
        for &x in &[-0.25, 0.0, 0.375] {
            let mut o = [0.0; 3];
            o[axis] = x;
            let mut n = [0.0; 3];
            n[axis] = 1.0;
            let plane = Plane::new(o, n).unwrap();
            let pieces = cut_and_check(&cube, &plane, "cube");
            assert_eq!(pieces.len(), 2);
            let below = volume(&pieces[0]);
            assert!(
                (below - (x + 0.5)).abs() < 1e-12,
                "axis {axis} at {x}: {below}"
            );
        }
    }
}

#[test]
fn diagonal_plane_through_two_edges_halves_the_cube() {
    let cube = builtin::cube(1.0);
    let plane = Plane::new([0.0; 3], [1.0, -1.0, 0.0]).unwrap();
    let pieces = cut_and_check(&cube, &plane, "cube");
    assert_eq!(pieces.len(), 2);
    for p in &pieces {
        assert!((volume(p) - 0.5).abs() < 1e-12);
    }
}

#[test]
fn corner_cut_through_three_vertices() {
    let cube = builtin::cube(1.0);
    let plane = Plane::new([0.5, 0.5, -0.5], [1.0, 1.0, 1.0]).unwrap();
    let pieces = cut_and_check(&cube, &plane, "cube");
    assert_eq!(pieces.len(), 2);
    assert!((volume(&pieces[1]) - 1.0 / 6.0).abs() < 1e-9);
}

#[test]
fn coplanar_inner_walls_of_the_box_with_a_hole() {
    // box_with_hole(2, 1): the hole's walls lie at ±0.5.
    let m = builtin::box_with_hole(2.0, 1.0);
    for axis in 0..3 {
        for &x in &[-0.5, 0.5, -1.0, 1.0, 0.0] {
            let mut o = [0.0; 3];
            o[axis] = x;
            let mut n = [0.0; 3];
            n[axis] = 1.0;
            let plane = Plane::new(o, n).unwrap();
            let split = plane_split(&m, &plane, &CutOptions::default()).unwrap();
            let pieces: Vec<Mesh> = [split.below, split.above].into_iter().flatten().collect();
            check_pieces(&m, &pieces, "box-with-hole", &plane);
        }
    }
}
