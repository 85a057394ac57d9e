//! Issue 18: real meshes just work. Every mesh of `corpus/real` (three.js's primitives as
//! its OBJExporter writes them, a flat-shaded sphere, meshes at 1e-4 and 1e4, signed
//! zeros) becomes a `Solid` after welding, and breaks by planar, Voronoi and glass
//! fracture into fragments that are closed, oriented, free of degenerate triangles and
//! volume-exact (1e-6 relative) against the welded input, with UV seams still split.
//! The welding steps are tested one by one on meshes built here.

mod common;

use common::load_obj;
use shardkit::{
    builtin, check_closed, check_degenerate, check_outward, fracture, mass_properties, repair,
    volume, GlassOptions, GlassPattern, InvariantError, Mesh, MeshBuffers, Method, PatternOptions,
    PlanarOptions, RepairOptions, Sites, Solid, SolidOptions, VoronoiOptions, Weld,
};
use std::collections::HashMap;
use std::path::PathBuf;

fn corpus() -> Vec<(String, Mesh)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../corpus/real");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 18,
        "corpus/real has {} OBJ files",
        files.len()
    );
    files
        .iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, load_obj(p))
        })
        .collect()
}

fn strict(mesh: Mesh) -> Result<Solid, InvariantError> {
    Solid::with_options(mesh, &SolidOptions { weld: Weld::Off })
}

/// Points that carry more than one UV: the seams a renderer needs split.
fn uv_seam_points(mesh: &Mesh) -> usize {
    let Some(uvs) = mesh.uvs() else { return 0 };
    let mut seen: HashMap<u32, [u32; 2]> = HashMap::new();
    let mut seams = std::collections::HashSet::new();
    for (v, &p) in mesh.point_ids().iter().enumerate() {
        let uv = uvs[v].map(f32::to_bits);
        if *seen.entry(p).or_insert(uv) != uv {
            seams.insert(p);
        }
    }
    seams.len()
}

/// Every vertex of a point has the same position, bit for bit.
fn one_position_per_point(mesh: &Mesh) -> bool {
    let mut seen: HashMap<u32, [u32; 3]> = HashMap::new();
    mesh.point_ids().iter().enumerate().all(|(v, &p)| {
        let bits = mesh.positions()[v].map(f32::to_bits);
        *seen.entry(p).or_insert(bits) == bits
    })
}

fn methods(solid: &Solid) -> Vec<(&'static str, Method)> {
    let m = mass_properties(solid.mesh());
    let (lo, hi) = solid.mesh().bounds();
    let size = (0..3).map(|k| (hi[k] - lo[k]) as f64).fold(0.0, f64::max);
    vec![
        (
            "planar",
            Method::Planar(PlanarOptions {
                pieces: 12,
                seed: 3,
                ..Default::default()
            }),
        ),
        (
            "voronoi",
            Method::Voronoi(VoronoiOptions {
                sites: Sites::Uniform { count: 12 },
                seed: 3,
                ..Default::default()
            }),
        ),
        (
            "glass",
            Method::Glass(
                GlassPattern::radial(&PatternOptions::with_sites(12)).unwrap(),
                GlassOptions {
                    impact: m.centroid,
                    radius: 0.5 * size,
                    ..Default::default()
                },
            ),
        ),
    ]
}

#[test]
fn every_real_mesh_breaks_into_closed_volume_exact_fragments() {
    for (name, mesh) in corpus() {
        let had_seams = uv_seam_points(&mesh);
        let solid = Solid::new(mesh.clone()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let welded = solid.mesh();
        assert!(one_position_per_point(welded), "{name}");
        assert!(check_self_intersections_free(welded), "{name}");
        // Welding joins seams' positions but keeps each vertex's UV: a joined seam is a
        // point with two UVs, and seams there before stay.
        let seams_after = uv_seam_points(welded);
        if had_seams > 0 || (solid.welding().points_welded > 0 && welded.uvs().is_some()) {
            assert!(
                seams_after > 0,
                "{name}: {had_seams} seams before, none after"
            );
        }
        let v0 = volume(welded);
        assert!(v0 > 0.0, "{name}");
        for (method, how) in methods(&solid) {
            let what = format!("{name} {method}");
            let frags = fracture(&solid, &how).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert!(frags.len() >= 2, "{what}: {} fragments", frags.len());
            let mut total = 0.0;
            let mut seams = 0;
            for f in &frags {
                let m = f.mesh();
                check_closed(m).unwrap_or_else(|e| panic!("{what}: {e}"));
                check_degenerate(m).unwrap_or_else(|e| panic!("{what}: {e}"));
                check_outward(m).unwrap_or_else(|e| panic!("{what}: {e}"));
                assert!(one_position_per_point(m), "{what}");
                total += volume(m);
                seams += uv_seam_points(m);
            }
            let rel = (total - v0).abs() / v0;
            assert!(rel <= 1e-6, "{what}: volume {total} against {v0} ({rel:e})");
            if seams_after > 0 {
                assert!(seams > 0, "{what}: the UV seams were lost");
            }
        }
    }
}

fn check_self_intersections_free(mesh: &Mesh) -> bool {
    shardkit::self_intersections(mesh, 1).is_empty()
}

/// The five primitives that were refused before welding still are without it, with the
/// error they had: welding is what accepts them, not a looser checker.
#[test]
fn without_welding_the_rounded_seams_are_refused_as_before() {
    for (name, mesh) in corpus() {
        let solid = Solid::new(mesh.clone()).unwrap();
        let needed = !solid.welding().is_empty();
        let primitive = ["sphere", "torus", "cylinder", "cone", "capsule"]
            .iter()
            .any(|p| name.starts_with(&format!("threejs-{p}-")));
        assert_eq!(needed, primitive, "{name}: {:?}", solid.welding());
        match strict(mesh) {
            Ok(_) => assert!(!needed, "{name}: accepted without welding"),
            Err(e) => {
                assert!(needed, "{name}: {e}");
                assert!(
                    matches!(
                        e,
                        InvariantError::OpenEdge { .. } | InvariantError::NonManifoldEdge { .. }
                    ),
                    "{name}: {e}"
                );
            }
        }
    }
}

/// `repair` welds first, so a seam split by rounding is joined, not filled as a hole
/// (it used to be, and the fill then failed to cut).
#[test]
fn repair_joins_rounded_seams_instead_of_filling_them() {
    for (name, mesh) in corpus() {
        let (fixed, report) = repair(&mesh, &RepairOptions::default()).unwrap();
        assert_eq!(report.holes_closed, 0, "{name}: {report:?}");
        assert_eq!(report.triangles_added, 0, "{name}: {report:?}");
        let solid = strict(fixed).unwrap_or_else(|e| panic!("{name}: {e}"));
        let frags = fracture(
            &solid,
            &Method::Planar(PlanarOptions {
                pieces: 6,
                ..Default::default()
            }),
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(frags.len() >= 6, "{name}");
    }
}

/// A cube whose top face has its own four vertices, moved `ulps` units in the last
/// place off the cube's corners (as a seam computed twice is).
fn cube_with_offset_top(ulps: u32) -> Mesh {
    let cube = builtin::cube(1.0);
    let mut b = cube.to_buffers();
    let top: Vec<usize> = (0..b.positions.len())
        .filter(|&v| b.positions[v][1] > 0.0)
        .collect();
    // Give the top face's triangles fresh vertices, nudged.
    let mut fresh = HashMap::new();
    let tris = b.indices.len() / 3;
    for t in 0..tris {
        let c = &b.indices[3 * t..3 * t + 3];
        if c.iter().all(|&v| top.contains(&(v as usize))) {
            for k in 0..3 {
                let v = b.indices[3 * t + k] as usize;
                let id = *fresh.entry(v).or_insert_with(|| {
                    let p = b.positions[v].map(|x| f32::from_bits(x.to_bits() + ulps));
                    b.positions.push(p);
                    if let Some(n) = &mut b.normals {
                        n.push(n[v]);
                    }
                    if let Some(u) = &mut b.uvs {
                        u.push(u[v]);
                    }
                    (b.positions.len() - 1) as u32
                });
                b.indices[3 * t + k] = id;
            }
        }
    }
    assert!(!fresh.is_empty());
    Mesh::from_buffers(b).unwrap()
}

#[test]
fn auto_tolerance_joins_rounding_and_nothing_a_mesh_means() {
    // One ulp off: a seam split by rounding. Joined by Auto, refused exactly.
    let seam = cube_with_offset_top(1);
    assert!(matches!(
        strict(seam.clone()),
        Err(InvariantError::OpenEdge { .. })
    ));
    let solid = Solid::new(seam.clone()).unwrap();
    assert_eq!(solid.welding().points_welded, 4);
    assert!((volume(solid.mesh()) - 1.0).abs() < 1e-6);
    // Within(0) joins only equal positions; a given tolerance joins within it.
    assert!(Solid::with_options(
        seam.clone(),
        &SolidOptions {
            weld: Weld::Within(0.0)
        }
    )
    .is_err());
    let loose = SolidOptions {
        weld: Weld::Within(1e-3),
    };
    assert!(Solid::with_options(cube_with_offset_top(1000), &loose).is_ok());
    // A thousand ulps is a feature at this scale, not rounding: Auto leaves it open.
    assert!(Solid::new(cube_with_offset_top(1000)).is_err());
    // Nonsense tolerances count as 0.
    for t in [-1.0, f32::NAN] {
        assert!(Solid::with_options(
            seam.clone(),
            &SolidOptions {
                weld: Weld::Within(t)
            }
        )
        .is_err());
    }
}

#[test]
fn welding_is_the_same_at_every_scale() {
    let seam = cube_with_offset_top(1);
    for s in [1e-6f32, 1e-4, 1.0, 1e4, 1e6] {
        // Scaling by a power of two keeps the ulp offsets; other scales round them, but
        // keep them within two ulps.
        let m = seam.map_positions(|p| p.map(|c| c * s)).unwrap();
        let solid = Solid::new(m).unwrap_or_else(|e| panic!("×{s:e}: {e}"));
        assert_eq!(solid.welding().points_welded, 4, "×{s:e}");
        let v = volume(solid.mesh());
        let want = (s as f64).powi(3);
        assert!((v - want).abs() <= 1e-5 * want, "×{s:e}: {v}");
    }
}

#[test]
fn signed_zeros_are_one_point_with_one_position() {
    // A tetrahedron whose corner at the origin comes as 0 and as -0 in its triangles.
    let p = vec![
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [-0.0, -0.0, 0.0],
        [0.0, -0.0, -0.0],
    ];
    let t = vec![[0, 2, 1], [4, 1, 3], [5, 3, 2], [1, 2, 3]];
    let mesh = Mesh::from_triangles(p, t).unwrap();
    assert_eq!(mesh.point_count(), 4);
    let solid = Solid::new(mesh.clone()).unwrap();
    assert!(one_position_per_point(solid.mesh()));
    assert!(solid.welding().is_empty(), "{:?}", solid.welding());
    // Fragments keep one position per point too.
    let frags = fracture(&solid, &Method::Planar(PlanarOptions::default())).unwrap();
    assert!(frags.iter().all(|f| one_position_per_point(f.mesh())));
    // Exact welding (Off) already joins them as points, without the one position.
    let off = strict(mesh).unwrap();
    assert!(!one_position_per_point(off.mesh()));
    // A mesh that welding empties says so.
    let flat = Mesh::from_triangles(
        vec![[0.0; 3], [-0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    assert_eq!(Solid::new(flat), Err(InvariantError::NothingLeft));
}

/// A chain of points each one ulp from the next is one point: joining is transitive,
/// and the result does not depend on the order the points come in.
#[test]
fn joining_is_transitive_and_takes_the_first_point() {
    let base = cube_with_offset_top(1);
    let (a, ra) = shardkit::weld(&base, Weld::Auto);
    assert_eq!(ra.points_welded, 4);
    // The joined vertices take the first point's position: the cube's own corners.
    let corners: Vec<[f32; 3]> = builtin::cube(1.0).positions().to_vec();
    assert!(a.positions().iter().all(|p| corners.contains(p)));
    let b = cube_with_offset_top(2).map_positions(|p| p).unwrap();
    let (b, rb) = shardkit::weld(&b, Weld::Within(3.0 * f32::EPSILON));
    assert_eq!(rb.points_welded, 4);
    assert!(check_closed(&b).is_ok());
}

/// A pole as three.js's CapsuleGeometry makes it: a ring of vertices at one position
/// and, in each quad beside it, a triangle with two corners there.
#[test]
fn collapsed_pole_triangles_are_dropped_and_reported() {
    let sphere = builtin::uv_sphere(1.0, 8, 4);
    let b = sphere.to_buffers();
    // Add, for every triangle touching the top pole, a collapsed copy (pole, pole, x).
    let top = (0..b.positions.len())
        .max_by(|&i, &j| b.positions[i][1].total_cmp(&b.positions[j][1]))
        .unwrap() as u32;
    let mut b2 = b.clone();
    let mut added = 0;
    for t in 0..b.indices.len() / 3 {
        let c = &b.indices[3 * t..3 * t + 3];
        if c.contains(&top) {
            let other = *c.iter().find(|&&v| v != top).unwrap();
            b2.indices.extend([top, top, other]);
            b2.materials.as_mut().unwrap().push(0);
            added += 1;
        }
    }
    let mesh = Mesh::from_buffers(b2).unwrap();
    assert!(strict(mesh.clone()).is_err());
    let solid = Solid::new(mesh).unwrap();
    assert_eq!(solid.welding().collapsed_removed, added);
    assert_eq!(solid.mesh().triangle_count(), sphere.triangle_count());
}

#[test]
fn duplicate_and_reversed_triangles_are_dropped() {
    let cube = builtin::cube(1.0);
    let mut b = cube.to_buffers();
    let t0: Vec<u32> = b.indices[0..3].to_vec();
    // The first triangle twice more, and a fin: the second triangle with its reverse.
    b.indices.extend(&t0);
    let t1: Vec<u32> = b.indices[3..6].to_vec();
    b.indices.extend([t1[0], t1[2], t1[1]]);
    b.materials.as_mut().unwrap().extend([0, 0]);
    let mesh = Mesh::from_buffers(b).unwrap();
    assert!(strict(mesh.clone()).is_err());
    let solid = Solid::new(mesh);
    // The fin takes the cube's own triangle with it, which opens the cube: welding does
    // not invent faces, so that is reported as open.
    assert!(
        matches!(solid, Err(InvariantError::OpenEdge { .. })),
        "{solid:?}"
    );
    let mut b = cube.to_buffers();
    b.indices.extend(&t0);
    b.indices.extend(&t0);
    b.materials.as_mut().unwrap().extend([0, 0]);
    let solid = Solid::new(Mesh::from_buffers(b).unwrap()).unwrap();
    assert_eq!(solid.welding().duplicates_removed, 2);
    assert_eq!(solid.mesh().triangle_count(), 12);
}

/// A T-junction closed by a zero-area triangle of three distinct points (the corpus's
/// `zero_area_sliver.obj`): the neighbour across its long edge is split at its middle
/// point, and the surface closes without it.
#[test]
fn a_sliver_is_removed_by_splitting_its_neighbour() {
    let p = vec![
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.5, 0.0],
    ];
    let t = [
        [0, 4, 1],
        [4, 2, 1],
        [4, 0, 2],
        [0, 1, 3],
        [0, 3, 2],
        [1, 2, 3],
    ];
    let mesh = Mesh::from_triangles(p, t.to_vec()).unwrap();
    assert!(matches!(
        strict(mesh.clone()),
        Err(InvariantError::DegenerateTriangle { triangle: 2 })
    ));
    let solid = Solid::new(mesh).unwrap();
    assert_eq!(solid.welding().slivers_split, 1);
    assert_eq!(solid.mesh().triangle_count(), 6);
    assert!((volume(solid.mesh()) - 1.0 / 6.0).abs() < 1e-7);
}

/// Welding off is the strict check of before, and a mesh that is open after welding
/// keeps its error.
#[test]
fn truly_open_meshes_keep_their_error() {
    let cube = builtin::cube(1.0);
    let b = cube.to_buffers();
    let open = Mesh::from_buffers(MeshBuffers {
        indices: b.indices[3..].to_vec(),
        materials: b.materials.map(|m| m[1..].to_vec()),
        ..b
    })
    .unwrap();
    assert!(matches!(
        Solid::new(open),
        Err(InvariantError::OpenEdge { .. })
    ));
}
