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

/// The corpus file `corpus/NAME` (made by scripts/make-corpus.py), through tobj.
fn corpus_mesh(name: &str) -> shardkit::Mesh {
    common::load_obj(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../corpus")
            .join(name),
    )
}

/// Used to break (issue 7, found by the bad-input corpus: `corpus/single_triangle.obj`
/// through `repair`): a triangle and its reverse are closed, oriented and not degenerate,
/// so `Solid::new` took them; a cut split both sides' quads along different diagonals and
/// gave a piece with an edge of four triangles (a debug-assertion panic in `plane_split`,
/// silently non-manifold fragments in release). A flat component encloses nothing:
/// `Solid::new` now refuses it with `InvariantError::FlatComponent`.
#[test]
fn issue_7_two_sided_sheet_is_not_a_solid() {
    let sheet = shardkit::Mesh::from_triangles(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2], [0, 2, 1]],
    )
    .unwrap();
    shardkit::check_closed(&sheet).unwrap();
    shardkit::check_degenerate(&sheet).unwrap();
    assert_eq!(
        shardkit::Solid::new(sheet).unwrap_err(),
        shardkit::InvariantError::FlatComponent { triangle: 0 }
    );
    // The corpus's path to it: one triangle, repaired into a sheet.
    let (repaired, report) =
        shardkit::repair(&corpus_mesh("single_triangle.obj"), &Default::default()).unwrap();
    assert_eq!(report.holes_closed, 1);
    assert!(matches!(
        shardkit::Solid::new(repaired),
        Err(shardkit::InvariantError::FlatComponent { .. })
    ));
    // A flat sheet beside a real solid is refused too (per component, not in total).
    let cube = builtin::cube(1.0);
    let mut b = cube.to_buffers();
    let n = b.positions.len() as u32;
    b.positions
        .extend([[3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [3.0, 1.0, 0.0]]);
    b.indices.extend([n, n + 1, n + 2, n, n + 2, n + 1]);
    b.normals = None;
    b.uvs = None;
    b.materials = None;
    let both = shardkit::Mesh::from_buffers(b).unwrap();
    assert!(matches!(
        shardkit::Solid::new(both),
        Err(shardkit::InvariantError::FlatComponent { triangle: 12 })
    ));
}

/// Used to break (issue 7, `corpus/inside_out.obj`): a closed cube with every triangle
/// reversed was a `Solid`, and fracture failed with "cap point 14 coincides with another
/// in the plane", which says nothing of the cause. `Solid::new` now refuses a mesh of
/// negative volume with `InvariantError::InsideOut`; a cavity (an inward shell inside an
/// outward one) is still a solid.
#[test]
fn issue_7_inside_out_mesh_is_not_a_solid() {
    let inside_out = corpus_mesh("inside_out.obj");
    let err = shardkit::Solid::new(inside_out).unwrap_err();
    assert!(matches!(err, shardkit::InvariantError::InsideOut { volume } if volume < 0.0));
    assert!(err.to_string().contains("inside out"), "{err}");
    // A hollow cube is still a solid, and cuts into closed pieces that hold its volume.
    let solid = shardkit::Solid::new(hollow_cube()).unwrap();
    assert!((shardkit::volume(solid.mesh()) - 7.0).abs() < 1e-9);
    let plane = Plane::new([0.0, 0.0, 0.1], [0.3, 0.2, 1.0]).unwrap();
    let pieces = cut_and_check(solid.mesh(), &plane, "hollow cube");
    let total: f64 = pieces.iter().map(shardkit::volume).sum();
    assert!((total - 7.0).abs() < 1e-6, "{total}");
}

/// A cube of side 2 with a cube-shaped cavity of side 1: the outer shell outward, the
/// inner one facing inward (into the cavity).
fn hollow_cube() -> shardkit::Mesh {
    let outer = builtin::cube(2.0).to_buffers();
    let inner = builtin::cube(1.0).to_buffers();
    let n = outer.positions.len() as u32;
    let mut indices = outer.indices.clone();
    for t in inner.indices.chunks_exact(3) {
        indices.extend([n + t[0], n + t[2], n + t[1]]);
    }
    shardkit::Mesh::from_buffers(shardkit::MeshBuffers {
        positions: [outer.positions, inner.positions].concat(),
        indices,
        ..Default::default()
    })
    .unwrap()
}

/// Used to break (found while writing issue 7's tests): planar fracture of a solid with a
/// cavity failed with `CutError::DegenerateCap` on most seeds, or left an open fragment.
/// Island separation made the cavity's inward shell a piece of its own, an inside-out
/// "solid" that later cuts could not cap. A cavity now stays with the shell around it
/// (`split_solids`), in planar and Voronoi fracture alike.
#[test]
fn hollow_cube_fractures_into_solids() {
    let solid = shardkit::Solid::new(hollow_cube()).unwrap();
    let parts = shardkit::split_solids(solid.mesh());
    assert_eq!(parts.len(), 1, "the cavity stays with its shell");
    assert_eq!(shardkit::split_islands(solid.mesh()).len(), 2);
    for seed in 0..20 {
        let options = shardkit::PlanarOptions {
            pieces: 6,
            seed,
            ..Default::default()
        };
        let frags = shardkit::fracture_planar(&solid, &options).unwrap();
        assert!(frags.len() >= 6, "seed {seed}: {} fragments", frags.len());
        for f in &frags {
            shardkit::check_closed(f.mesh()).unwrap();
            shardkit::check_outward(f.mesh()).unwrap();
            assert!(f.mass.volume > 0.0, "seed {seed}: an inside-out fragment");
        }
        let total: f64 = frags.iter().map(|f| f.mass.volume).sum();
        assert!((total - 7.0).abs() < 1e-6, "seed {seed}: {total}");
    }
    for seed in 0..5 {
        let options = shardkit::VoronoiOptions {
            sites: shardkit::Sites::Uniform { count: 12 },
            seed,
            ..Default::default()
        };
        let frags = shardkit::fracture_voronoi(&solid, &options).unwrap();
        for f in &frags {
            shardkit::check_closed(f.mesh()).unwrap();
            shardkit::check_outward(f.mesh()).unwrap();
        }
        let total: f64 = frags.iter().map(|f| f.mass.volume).sum();
        assert!((total - 7.0).abs() < 1e-6, "voronoi seed {seed}: {total}");
    }
}

/// A ball inside the cavity of a hollow cube is a solid of its own; the cavity stays with
/// the outer shell, and a cavity inside the ball stays with the ball.
#[test]
fn nested_shells_group_by_containment() {
    let shell = |m: shardkit::Mesh, scale: f32, inward: bool| {
        let b = m.to_buffers();
        let positions: Vec<[f32; 3]> = b.positions.iter().map(|p| p.map(|c| c * scale)).collect();
        let mut indices = b.indices.clone();
        if inward {
            for t in indices.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
        (positions, indices)
    };
    let layers = [
        shell(builtin::cube(2.0), 4.0, false), // outer shell, side 8
        shell(builtin::cube(2.0), 3.0, true),  // cavity, side 6
        shell(builtin::cube(2.0), 2.0, false), // a cube floating in it, side 4
        shell(builtin::cube(2.0), 1.0, true),  // its own cavity, side 2
    ];
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for (p, i) in layers {
        let n = positions.len() as u32;
        positions.extend(p);
        indices.extend(i.into_iter().map(|x| x + n));
    }
    let mesh = shardkit::Mesh::from_buffers(shardkit::MeshBuffers {
        positions,
        indices,
        ..Default::default()
    })
    .unwrap();
    let parts = shardkit::split_solids(&mesh);
    assert_eq!(parts.len(), 2);
    let mut volumes: Vec<f64> = parts.iter().map(shardkit::volume).collect();
    volumes.sort_by(f64::total_cmp);
    assert!((volumes[0] - (64.0 - 8.0)).abs() < 1e-9, "{volumes:?}");
    assert!((volumes[1] - (512.0 - 216.0)).abs() < 1e-9, "{volumes:?}");
    for p in &parts {
        shardkit::check_closed(p).unwrap();
        assert_eq!(shardkit::split_islands(p).len(), 2);
    }
}

/// Used to break (issue 7, `corpus/zero_area_sliver.obj` through `repair`): dropping the
/// zero-area triangle that closed a T-junction left a hole whose three points are
/// collinear; `repair` filled it with a fan from its centroid, adding zero-area triangles
/// of its own, so the "repaired" mesh failed `check_degenerate` on a triangle the input
/// never had. Such a hole now stays open (`holes_left`), and no fill is degenerate.
/// (Since issue 18, repair's welding first removes such a sliver by splitting its
/// neighbour, which closes the mesh; the hole path is the one without welding.)
#[test]
fn issue_7_repair_leaves_collinear_holes_open() {
    let sliver = corpus_mesh("zero_area_sliver.obj");
    assert!(shardkit::check_degenerate(&sliver).is_err());
    let (welded, report) = shardkit::repair(&sliver, &Default::default()).unwrap();
    assert_eq!(report.slivers_split, 1, "{report:?}");
    assert_eq!(report.holes_closed, 0, "{report:?}");
    shardkit::check_degenerate(&welded).unwrap();
    shardkit::check_closed(&welded).unwrap();
    let strict = shardkit::RepairOptions {
        weld: shardkit::Weld::Off,
        ..Default::default()
    };
    let (repaired, report) = shardkit::repair(&sliver, &strict).unwrap();
    assert_eq!(report.degenerate_removed, 1);
    assert_eq!((report.holes_closed, report.holes_left), (0, 1));
    shardkit::check_degenerate(&repaired).unwrap();
    assert!(matches!(
        shardkit::check_closed(&repaired),
        Err(shardkit::InvariantError::OpenEdge { .. })
    ));
}

/// Used to hang (found through the npm package's `inspect`, issue 18): on a flat mesh
/// the self-intersection grid sized its cells from the volume, floored at 1/1024 of the
/// mesh's size, so a plane of 8 triangles was entered in half a million cells and took
/// 1.5 s in wasm. Cells now follow the mesh's area: a flat grid of 20,000 triangles is
/// checked in a few cells per triangle.
#[test]
fn issue_18_self_intersections_of_a_flat_mesh_are_cheap() {
    let n = 100u32;
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f32 / n as f32, 0.0, j as f32 / n as f32]);
        }
    }
    let at = |i: u32, j: u32| j * (n + 1) + i;
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            triangles.push([at(i, j), at(i, j + 1), at(i + 1, j)]);
            triangles.push([at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)]);
        }
    }
    let flat = shardkit::Mesh::from_triangles(positions, triangles).unwrap();
    assert!(shardkit::self_intersections(&flat, 10).is_empty());
    let report = shardkit::inspect(&flat);
    assert_eq!(report.self_intersections, 0);
    assert!(!report.closed);
}
