//! Convex hulls and convex decompositions (feature `hulls`): closed, outward, convex,
//! containing the mesh exactly, deterministic, and typed errors on bad input.

use shardkit::{
    builtin, check_closed, check_degenerate, convex_decomposition, convex_hull,
    convex_hull_of_points, volume, ConvexHull, DecompositionOptions, HullError, Mesh,
};
use std::time::Instant;

fn torus() -> Mesh {
    builtin::torus(1.0, 0.4, 48, 24)
}

fn p64(p: [f32; 3]) -> [f64; 3] {
    p.map(|c| c as f64)
}

/// Closed, consistently outward, no zero-area triangle, volume as the mesh checks see it,
/// and convex: every vertex on no face's outer side (exact).
fn assert_convex_polytope(h: &ConvexHull) {
    let m = h.to_mesh().unwrap();
    assert_eq!(check_closed(&m), Ok(()));
    assert_eq!(check_degenerate(&m), Ok(()));
    assert!(volume(&m) > 0.0);
    assert!((volume(&m) - h.volume()).abs() <= 1e-9 * h.volume());
    assert_eq!(m.point_count(), h.points.len(), "a vertex is repeated");
    assert!(h.points.iter().all(|&p| h.contains(p64(p))));
}

/// Every vertex of `mesh` inside or on `h`, exactly.
fn assert_contains_mesh(h: &ConvexHull, mesh: &Mesh) {
    for (v, &p) in mesh.positions().iter().enumerate() {
        assert!(h.contains(p64(p)), "vertex {v} {p:?} is outside the hull");
    }
}

fn bits(h: &ConvexHull) -> (Vec<[u32; 3]>, Vec<[u32; 3]>) {
    (
        h.points.iter().map(|p| p.map(f32::to_bits)).collect(),
        h.triangles.clone(),
    )
}

#[test]
fn hull_of_a_cube_is_its_corners() {
    let cube = builtin::cube(1.0);
    let h = convex_hull(&cube, 64).unwrap();
    assert_convex_polytope(&h);
    let mut corners = h.points.clone();
    corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut expected = Vec::new();
    for x in [-0.5, 0.5] {
        for y in [-0.5, 0.5] {
            for z in [-0.5, 0.5] {
                expected.push([x, y, z]);
            }
        }
    }
    assert_eq!(corners, expected);
    assert_eq!(h.triangles.len(), 12);
    assert_eq!(h.volume(), 1.0);
    assert_eq!(h.volume(), volume(&cube));
    // The box with a hole has the same eight corners.
    let boxed = convex_hull(&builtin::box_with_hole(1.0, 0.5), 64).unwrap();
    assert_eq!(boxed.points.len(), 8);
    assert_eq!(boxed.volume(), 1.0);
}

#[test]
fn hulls_are_closed_outward_and_convex() {
    for mesh in [
        builtin::uv_sphere(0.5, 32, 16),
        torus(),
        builtin::bunny(),
        builtin::box_with_hole(1.0, 0.5),
    ] {
        for max_points in [usize::MAX, 64, 16, 0] {
            let h = convex_hull(&mesh, max_points).unwrap();
            assert_convex_polytope(&h);
            assert!(h.points.len() <= max_points.max(4));
            // Its vertices are the mesh's.
            assert!(h.points.iter().all(|p| mesh.positions().contains(p)));
        }
    }
}

#[test]
fn undecimated_hull_contains_every_vertex_exactly() {
    for mesh in [
        builtin::uv_sphere(0.5, 32, 16),
        torus(),
        builtin::bunny(),
        builtin::box_with_hole(1.0, 0.5),
    ] {
        for scale in [1.0f32, 1e-6, 1e6] {
            let m = mesh.map_positions(|p| p.map(|c| c * scale)).unwrap();
            let h = convex_hull(&m, m.point_count()).unwrap();
            assert_convex_polytope(&h);
            assert_contains_mesh(&h, &m);
            // The mesh lies in the hull of its vertices.
            assert!(h.volume() >= volume(&m) * (1.0 - 1e-9));
        }
    }
    // The bunny's and the torus's hulls are much larger than the meshes.
    let bunny = builtin::bunny();
    let h = convex_hull(&bunny, usize::MAX).unwrap();
    assert!(h.volume() > 1.5 * volume(&bunny));
    let t = torus();
    assert!(convex_hull(&t, usize::MAX).unwrap().volume() > 1.35 * volume(&t));
}

#[test]
fn point_hull_contains_every_point() {
    // Grid points: many coplanar and collinear ones, which tolerance-based hulls
    // mishandle, and duplicates.
    let mut pts = Vec::new();
    for i in 0..5 {
        for j in 0..5 {
            for k in 0..5 {
                pts.push([i as f32 * 0.1, j as f32 * 0.3, k as f32 * 0.7]);
            }
        }
    }
    pts.extend_from_slice(&pts.clone()[..20]);
    pts.push([-0.0, 0.0, 0.0]);
    let h = convex_hull_of_points(&pts).unwrap();
    assert_convex_polytope(&h);
    assert!(pts.iter().all(|&p| h.contains(p64(p))));
    assert!((h.volume() - 0.4 * 1.2 * 2.8).abs() < 1e-6);
    assert!(!h.contains([0.2, 0.6, 2.8 + 1e-9]));
}

#[test]
fn decimated_bunny_keeps_most_of_the_volume() {
    let bunny = builtin::bunny();
    let full = convex_hull(&bunny, usize::MAX).unwrap();
    assert_eq!(full.points.len(), 319);
    // Measured: 64 points keep 97.5% of the exact hull's volume, 32 keep 89.9%.
    for (max_points, keep) in [(64, 0.95), (32, 0.88)] {
        let h = convex_hull(&bunny, max_points).unwrap();
        assert_convex_polytope(&h);
        assert_eq!(h.points.len(), max_points);
        let ratio = h.volume() / full.volume();
        assert!(
            ratio >= keep && ratio <= 1.0,
            "{max_points} points: {ratio}"
        );
        // It is the hull of some of the mesh's points: inside the exact hull.
        assert!(h.points.iter().all(|&p| full.contains(p64(p))));
    }
    let t = torus();
    let full = convex_hull(&t, usize::MAX).unwrap();
    // Measured: 92.5%.
    let ratio = convex_hull(&t, 64).unwrap().volume() / full.volume();
    assert!((0.9..=1.0).contains(&ratio), "{ratio}");
}

#[test]
fn hulls_are_deterministic() {
    for mesh in [builtin::bunny(), torus()] {
        for max_points in [usize::MAX, 64] {
            let a = convex_hull(&mesh, max_points).unwrap();
            let b = convex_hull(&mesh.clone(), max_points).unwrap();
            assert_eq!(bits(&a), bits(&b));
        }
    }
    let o = DecompositionOptions::default();
    let a = convex_decomposition(&torus(), &o).unwrap();
    let b = convex_decomposition(&torus(), &o).unwrap();
    assert_eq!(
        a.iter().map(bits).collect::<Vec<_>>(),
        b.iter().map(bits).collect::<Vec<_>>()
    );
}

#[test]
fn bad_input_gives_typed_errors() {
    assert_eq!(convex_hull_of_points(&[]), Err(HullError::Empty));
    assert_eq!(
        convex_hull_of_points(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, f32::NAN, 0.0]]),
        Err(HullError::NonFinite { point: 2 })
    );
    assert_eq!(
        convex_hull_of_points(&[[f32::INFINITY, 0.0, 0.0]]),
        Err(HullError::NonFinite { point: 0 })
    );
    // A Mesh cannot hold a NaN: the point-level entry point is where it is caught.
    assert!(Mesh::from_triangles(vec![[f32::NAN; 3]; 3], vec![[0, 1, 2]]).is_err());

    // One triangle; a two-sided square in the plane x + y + z = 1; collinear points.
    let tri = Mesh::from_triangles(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let square = Mesh::from_triangles(
        vec![
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.5, 0.25, 0.25],
        ],
        vec![[0, 1, 3], [1, 2, 3], [0, 3, 1], [1, 3, 2]],
    )
    .unwrap();
    let line = Mesh::from_triangles(
        vec![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [2.0, 4.0, 6.0]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let dot = Mesh::from_triangles(vec![[1.0; 3]; 3], vec![[0, 1, 2]]).unwrap();
    for m in [&tri, &square, &line, &dot] {
        assert_eq!(convex_hull(m, 64), Err(HullError::Flat));
        assert_eq!(convex_hull(m, usize::MAX), Err(HullError::Flat));
        assert_eq!(
            convex_decomposition(m, &DecompositionOptions::default()),
            Err(HullError::Flat)
        );
    }
    // A hair off the plane is not flat.
    let mut b = square.to_buffers();
    b.positions[3][2] = f32::from_bits(0.25f32.to_bits() + 1);
    let h = convex_hull(&Mesh::from_buffers(b).unwrap(), 64).unwrap();
    assert_convex_polytope(&h);

    let t = torus();
    for (o, name) in [
        (
            DecompositionOptions {
                resolution: 1,
                ..Default::default()
            },
            "resolution",
        ),
        (
            DecompositionOptions {
                concavity: f32::NAN,
                ..Default::default()
            },
            "concavity",
        ),
        (
            DecompositionOptions {
                concavity: -1.0,
                ..Default::default()
            },
            "concavity",
        ),
    ] {
        assert_eq!(
            convex_decomposition(&t, &o),
            Err(HullError::InvalidOption { option: name })
        );
    }
    let e: Box<dyn std::error::Error> = Box::new(HullError::Flat);
    assert!(e.to_string().contains("plane"));
    assert!(HullError::NonFinite { point: 7 }.to_string().contains('7'));
}

#[test]
fn torus_decomposes_into_convex_parts() {
    let t = torus();
    let o = DecompositionOptions::default();
    let parts = convex_decomposition(&t, &o).unwrap();
    assert!(parts.len() >= 2 && parts.len() <= o.max_hulls as usize);
    for h in &parts {
        assert_convex_polytope(h);
    }
    // Measured: 12 parts, 2.6% more than the torus's volume (they overlap a little and
    // bulge between the voxel cuts).
    let total: f64 = parts.iter().map(ConvexHull::volume).sum();
    let ratio = total / volume(&t);
    assert!((0.95..=1.08).contains(&ratio), "{ratio}");
    // Every vertex of the torus is in some part (the parts cover the surface).
    for &p in t.positions() {
        assert!(parts.iter().any(|h| h.contains(p64(p))), "{p:?} in no part");
    }
    // Fewer hulls: merged down below 4, the whole hull for 1.
    for max_hulls in [0, 1, 2, 3, 4] {
        let o = DecompositionOptions { max_hulls, ..o };
        let parts = convex_decomposition(&t, &o).unwrap();
        assert!(!parts.is_empty() && parts.len() <= max_hulls.max(1) as usize);
        for h in &parts {
            assert_convex_polytope(h);
        }
    }
    let whole = convex_decomposition(&t, &DecompositionOptions { max_hulls: 1, ..o }).unwrap();
    assert_eq!(whole, vec![convex_hull(&t, usize::MAX).unwrap()]);
}

#[test]
fn bunny_hull_timing() {
    let bunny = builtin::bunny();
    for (label, max_points) in [("full", usize::MAX), ("64 points", 64)] {
        let start = Instant::now();
        let h = convex_hull(&bunny, max_points).unwrap();
        eprintln!(
            "bunny hull, {label}: {} points, {} triangles, {:.3} ms",
            h.points.len(),
            h.triangles.len(),
            start.elapsed().as_secs_f64() * 1e3
        );
    }
    let start = Instant::now();
    let parts = convex_decomposition(&bunny, &DecompositionOptions::default()).unwrap();
    eprintln!(
        "bunny V-HACD, default options: {} hulls, {:.1} ms",
        parts.len(),
        start.elapsed().as_secs_f64() * 1e3
    );
}

/// Every fragment of a fracture carries a hull that holds all its points and a
/// decomposition whose parts are convex.
#[test]
fn fragments_carry_hulls() {
    use shardkit::{fracture_voronoi, Sites, Solid, VoronoiOptions};
    let solid = Solid::new(shardkit::builtin::builtin("bunny").unwrap()).unwrap();
    let opts = VoronoiOptions {
        sites: Sites::Uniform { count: 6 },
        seed: 2,
        ..Default::default()
    };
    let frags = fracture_voronoi(&solid, &opts).unwrap();
    for f in &frags {
        let hull = f.convex_hull(usize::MAX).unwrap();
        for p in f.mesh().positions() {
            assert!(hull.contains(p.map(|c| c as f64)));
        }
        assert!(hull.volume() >= f.mass.volume * (1.0 - 1e-9));
        let small = f.convex_hull(24).unwrap();
        assert!(small.points.len() <= 24);
    }
    let parts = frags[0]
        .convex_decomposition(&shardkit::DecompositionOptions::default())
        .unwrap();
    assert!(!parts.is_empty());
}
