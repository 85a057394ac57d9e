//! Regression tests for what the fuzz targets (`fuzz/`, issue 7) found in the core. Each
//! input is kept in `tests/regressions/NAME.obj` (the decoded mesh; the raw fuzz input is
//! in `fuzz/regressions/`), and each test opens with what used to break.
//!
//! The rule every test checks: a cut or a fracture of a solid gives closed pieces without
//! zero-area faces whose volumes add up, or a typed error; never a panic (the test
//! profile keeps debug assertions, so the core's own checks run too) and never an open,
//! non-manifold or flat piece.

mod common;

use shardkit::{
    check_closed, check_degenerate, check_outward, fracture_planar, fracture_voronoi, plane_split,
    volume, CutError, CutOptions, CutPoint, FractureError, Fragment, Mesh, Normals, PlanarOptions,
    Plane, Sites, Solid, SolidOptions, VoronoiOptions, Weld,
};
use std::path::Path;

fn load(name: &str) -> Mesh {
    common::load_obj(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/regressions/{name}.obj")),
    )
}

/// The regression's mesh as a solid exactly as it was found: welding off, since these
/// meshes were found before welding and most are a few ulps wide, where the default
/// tolerance would join their corners (see
/// `ulps_wide_meshes_get_a_typed_error_or_break_when_welded`).
fn solid(name: &str) -> Solid {
    Solid::with_options(load(name), &SolidOptions { weld: Weld::Off })
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// With the default welding, a mesh whose features are a few ulps of its coordinates
/// wide is either joined into a typed error (it has no volume f32 can tell apart from
/// rounding) or breaks into checked fragments: never a panic or an open piece.
#[test]
fn ulps_wide_meshes_get_a_typed_error_or_break_when_welded() {
    let names = [
        "issue_7_span_70_orders",
        "issue_7_ulps_wide_cube",
        "issue_7_ulps_wide_tetrahedron",
        "issue_7_rounding_flattens_a_face",
        "issue_7_voronoi_ulps_wide",
    ];
    let mut refused = 0;
    for name in names {
        match Solid::new(load(name)) {
            Ok(solid) => {
                if let Ok(frags) =
                    fracture_planar(&solid, &planar(4, 0, CutPoint::Centre, Normals::Random, 8))
                {
                    check_fragments(&solid, &frags, name);
                }
            }
            Err(e) => {
                assert!(!e.to_string().is_empty());
                refused += 1;
            }
        }
    }
    assert!(refused > 0, "every ulps-wide mesh survived welding");
}

/// Whether the pieces' volume agrees with the input's to what `f32` cut vertices allow
/// (each moves by a few ulps of the largest coordinate, times the faces' area).
fn volumes_agree(found: f64, input: &Mesh, pieces: &[&Mesh]) -> bool {
    let expected = volume(input);
    let (lo, hi) = input.bounds();
    let big = lo
        .iter()
        .chain(&hi)
        .fold(0.0f64, |m, &c| m.max(c.abs() as f64));
    let mut area = 0.0;
    for m in pieces {
        for t in m.triangles() {
            let [a, b, c] = t.map(|v| m.positions()[v as usize].map(|x| x as f64));
            let (u, w) = (
                [0, 1, 2].map(|k| b[k] - a[k]),
                [0, 1, 2].map(|k| c[k] - a[k]),
            );
            let n = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            area += 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        }
    }
    (found - expected).abs() <= 1e-6 * expected.abs() + 16.0 * f32::EPSILON as f64 * big * area
}

fn check_pieces(input: &Mesh, pieces: &[&Mesh], what: &str) {
    let mut total = 0.0;
    for (i, p) in pieces.iter().enumerate() {
        check_closed(p).unwrap_or_else(|e| panic!("{what}: piece {i}: {e}"));
        check_degenerate(p).unwrap_or_else(|e| panic!("{what}: piece {i}: {e}"));
        total += volume(p);
    }
    assert!(
        volumes_agree(total, input, pieces),
        "{what}: volume {total} vs {}",
        volume(input)
    );
}

/// Fragments are solids again (closed, non-degenerate, outward) and conserve the volume.
fn check_fragments(solid: &Solid, fragments: &[Fragment], what: &str) {
    assert!(!fragments.is_empty(), "{what}: no fragments");
    for (i, f) in fragments.iter().enumerate() {
        check_outward(f.mesh()).unwrap_or_else(|e| panic!("{what}: fragment {i}: {e}"));
    }
    let meshes: Vec<&Mesh> = fragments.iter().map(|f| f.mesh()).collect();
    check_pieces(solid.mesh(), &meshes, what);
}

/// The errors a cut of a solid may give: its inside is undefined there, or `f32` cannot
/// represent the cut.
fn allowed(e: &CutError) -> bool {
    matches!(
        e,
        CutError::SelfIntersecting { .. }
            | CutError::Unrepresentable { .. }
            | CutError::DegenerateCap { .. }
    )
}

/// Cuts `mesh` by planes through its centre and through each of its points, with normals
/// of small integers (axis-aligned, diagonal, skew), and by `extra`; checks each result.
fn sweep(mesh: &Mesh, extra: &[Plane], what: &str) -> (usize, usize) {
    let (lo, hi) = mesh.bounds();
    let centre = [0, 1, 2].map(|k| (lo[k] as f64 + hi[k] as f64) * 0.5);
    let mut origins = vec![centre];
    origins.extend(mesh.positions().iter().map(|p| p.map(|c| c as f64)));
    let mut planes = extra.to_vec();
    for o in origins {
        for n in [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 1.0],
            [-1.0, -1.0, -1.0],
            [2.0, -1.0, 1.0],
            [1.0, 3.0, -2.0],
        ] {
            planes.extend(Plane::new(o, n));
        }
    }
    let (mut ok, mut refused) = (0, 0);
    for (i, plane) in planes.iter().enumerate() {
        match plane_split(mesh, plane, &CutOptions::default()) {
            Ok(split) => {
                let pieces: Vec<&Mesh> =
                    [&split.below, &split.above].into_iter().flatten().collect();
                check_pieces(mesh, &pieces, &format!("{what}, plane {i}"));
                ok += 1;
            }
            Err(e) => {
                assert!(allowed(&e), "{what}, plane {i}: {e}");
                refused += 1;
            }
        }
    }
    (ok, refused)
}

fn planar(
    pieces: usize,
    seed: u64,
    point: CutPoint,
    normals: Normals,
    attempts: u32,
) -> PlanarOptions {
    PlanarOptions {
        pieces,
        seed,
        point,
        normals,
        max_attempts: attempts,
        parallel: false,
        ..Default::default()
    }
}

const XZ: Normals = Normals::Axes {
    x: true,
    y: false,
    z: true,
};

/// Used to break (fuzz target `read_ply`): a cube whose corners span 1e-40 to 2e32. The
/// snap rule (a point within 4 ulps of a cut vertex, at the scale of the larger
/// coordinate, is on the plane) put corners 0.5 from the plane onto it, and most cuts
/// gave a piece with an edge of four faces. Such cuts now fail with
/// `CutError::Unrepresentable`, and fracture draws other planes.
#[test]
fn issue_7_span_70_orders() {
    let solid = solid("issue_7_span_70_orders");
    let (ok, refused) = sweep(solid.mesh(), &[], "span");
    assert!(refused > 0, "{ok} cuts, none refused");
    if let Ok(frags) = fracture_planar(&solid, &planar(2, 0, CutPoint::Centre, Normals::Random, 8))
    {
        check_fragments(&solid, &frags, "span, planar");
    }
}

/// Used to break (fuzz target `fracture_planar`): a cube 16 ulps across at 2.7e17. Cut
/// vertices rounded onto each other and onto corners, and pieces came out open.
#[test]
fn issue_7_ulps_wide_cube() {
    let solid = solid("issue_7_ulps_wide_cube");
    sweep(solid.mesh(), &[], "cube");
    let impact = CutPoint::Impact([
        2.7487794613557658e17,
        2.7487790835328614e17,
        2.7487772726001664e17,
    ]);
    let options = planar(11, 11191085871827508216, impact, Normals::Random, 0);
    if let Ok(frags) = fracture_planar(&solid, &options) {
        check_fragments(&solid, &frags, "cube, planar");
    }
}

/// Used to break (fuzz target `fracture_planar`): a tetrahedron a few ulps across at
/// 1.4e23. A cut made a flat piece (every point in one plane after rounding), which was
/// then cut again into pieces with edges of four faces. Pieces of such coarse meshes are
/// now checked in full (closed, no zero-area face, outward) and refused otherwise.
#[test]
fn issue_7_ulps_wide_tetrahedron() {
    let solid = solid("issue_7_ulps_wide_tetrahedron");
    sweep(solid.mesh(), &[], "tetrahedron");
    let impact = CutPoint::Impact([
        1.4411520010891113e23,
        1.4411515813395522e23,
        1.4411515813395522e23,
    ]);
    let frags = fracture_planar(&solid, &planar(10, 14829735431805717965, impact, XZ, 7)).unwrap();
    check_fragments(&solid, &frags, "tetrahedron, planar");
}

/// Used to break (fuzz target `fracture_planar`): a moved cube at 1e-15 whose fracture
/// left a zero-area face: a cut vertex rounded onto the line of two corners of a split
/// (earlier cap) triangle. A cut that rounding flattens a face of is now refused.
#[test]
fn issue_7_rounding_flattens_a_face() {
    let solid = solid("issue_7_rounding_flattens_a_face");
    sweep(solid.mesh(), &[], "flattened");
    let impact = CutPoint::Impact([
        -3.2551760824782863e-15,
        -3.302501355519636e-15,
        -3.65885698794159e-15,
    ]);
    let frags = fracture_planar(&solid, &planar(7, 6095135309507619589, impact, XZ, 6)).unwrap();
    check_fragments(&solid, &frags, "flattened, planar");
}

/// Used to break (fuzz target `fracture_voronoi`): a tetrahedron 16 ulps across; every
/// cell's clip rounded away and the fracture returned no fragments at all (its whole
/// volume lost). It now says why (`CutError::Unrepresentable`).
#[test]
fn issue_7_voronoi_ulps_wide() {
    let solid = solid("issue_7_voronoi_ulps_wide");
    let options = VoronoiOptions {
        sites: Sites::Uniform { count: 8 },
        seed: u64::MAX,
        parallel: false,
        ..Default::default()
    };
    match fracture_voronoi(&solid, &options) {
        Ok(frags) => check_fragments(&solid, &frags, "voronoi"),
        Err(FractureError::Cut(e)) => assert!(allowed(&e), "{e}"),
        Err(e) => panic!("{e}"),
    }
}

/// Used to break (fuzz target `plane_split`): a moved sphere, snapped to a grid, that
/// touches itself along the cut. A point of one boundary loop lay on another loop's
/// segment in the plane; the cap triangulation split that segment there, and the piece
/// was left open along it. A segment missing from the cap is now `SelfIntersecting`.
#[test]
fn issue_7_self_touching_cap() {
    let mesh = load("issue_7_self_touching_cap");
    let plane = Plane::new([0.0, -4.656612873077393e-10, 0.0], [-1.0, -1.0, -1.0]).unwrap();
    let skew = Plane::new(
        [
            -2.823071554303169e-10,
            -2.410481957828297e-10,
            2.7734238435240347e-10,
        ],
        [1.5, -1.5, 0.5],
    )
    .unwrap();
    sweep(&mesh, &[plane, skew], "self-touching");
}

/// Used to break (fuzz target `plane_split`): a cut of a valid solid 10 ulps across failed
/// with `CutError::DegenerateCap` (two cap points one in the plane), and planar fracture
/// gave up on it. It now draws another plane, as for `Unrepresentable`.
#[test]
fn issue_7_degenerate_cap_retried() {
    let solid = solid("issue_7_degenerate_cap_retried");
    sweep(solid.mesh(), &[], "degenerate cap");
    let frags =
        fracture_planar(&solid, &planar(4, 0, CutPoint::Centre, Normals::Random, 8)).unwrap();
    check_fragments(&solid, &frags, "degenerate cap, planar");
}

/// Used to break (fuzz target `plane_split`): a self-intersecting bipyramid cut through
/// four of its points exactly; the piece above had an edge of four faces. Cuts through
/// points on the plane are now checked, and refused where they do not close.
#[test]
fn issue_7_on_plane_self_touching() {
    let mesh = load("issue_7_on_plane_self_touching");
    let plane = Plane::new(
        [-1.1920928955078125e-7, 0.0, -1.1920928955078125e-7],
        [-1.0, -1.0, -1.0],
    )
    .unwrap();
    sweep(&mesh, &[plane], "on-plane");
}

/// Used to break (fuzz target `fracture_planar`): a folded (self-intersecting) box broke
/// into an open fragment. Now fragments are closed, or the fracture fails with a typed
/// error.
#[test]
fn issue_7_self_intersecting_planar() {
    let solid = solid("issue_7_self_intersecting_planar");
    let impact = CutPoint::Impact([-7593984.0, -4190208.0, -4886528.0]);
    match fracture_planar(&solid, &planar(10, 14829735431805717965, impact, XZ, 7)) {
        Ok(frags) => check_fragments(&solid, &frags, "folded box"),
        Err(FractureError::Cut(e)) => assert!(allowed(&e), "{e}"),
        Err(e) => panic!("{e}"),
    }
}

/// Used to break (fuzz target `fracture_voronoi`): a self-intersecting sphere at 1e17
/// broke into an open cell.
#[test]
fn issue_7_self_intersecting_voronoi() {
    let solid = solid("issue_7_self_intersecting_voronoi");
    let options = VoronoiOptions {
        sites: Sites::Uniform { count: 8 },
        seed: 124,
        parallel: false,
        ..Default::default()
    };
    match fracture_voronoi(&solid, &options) {
        Ok(frags) => check_fragments(&solid, &frags, "sphere, voronoi"),
        Err(FractureError::Cut(e)) => assert!(allowed(&e), "{e}"),
        Err(e) => panic!("{e}"),
    }
}

/// Used to break (issue 7, found by fuzzing): planar fracture of a folded box that passes
/// through itself gave a fragment that bounds no volume (a flat component, with an edge of
/// four faces). Fragments that bound no volume are now refused with
/// `CutError::SelfIntersecting` (checked exactly on fragments of tiny volume only).
#[test]
fn issue_7_self_intersecting_planar_folded_box() {
    let solid = solid("issue_7_self_intersecting_planar_folded_box");
    let impact = CutPoint::NearImpact {
        point: [246840.0, 103936.0, -144896.0],
        radius: 52428.8,
    };
    if let Ok(frags) = fracture_planar(
        &solid,
        &planar(12, 1243252396748430214, impact, Normals::Random, 7),
    ) {
        check_fragments(&solid, &frags, "known planar");
    }
}

/// Used to break (issue 7, found by fuzzing): a cut of a self-intersecting moved sphere
/// left an open piece without an error: its cap loops bound a region that the flood fill
/// covered only in part. A cap must now cover the region its boundary bounds (Green's
/// theorem: the triangles' area equals the boundary's shoelace sum), or the cut fails
/// with `CutError::SelfIntersecting`.
#[test]
fn issue_7_self_intersecting_cut_moved_sphere() {
    let mesh = load("issue_7_self_intersecting_cut_moved_sphere");
    let plane = Plane::new(
        [
            1.6180390360887031e-12,
            9.560685576559536e-13,
            1.60466084864197e-12,
        ],
        [1.0, 1.0, 1.0],
    )
    .unwrap();
    sweep(&mesh, &[plane], "known cut");
}
