//! Bad input gets a typed error that names the problem, or a documented repair; never a
//! panic.

mod common;

use common::{cut_and_check, random_plane, shared_mesh, Rng};
use shardkit::{
    builtin, check_closed, check_degenerate, inspect, plane_split, repair, CutError, CutOptions,
    InvariantError, Mesh, MeshBuffers, MeshError, Plane, PlaneError, RepairOptions,
};

fn open_cube() -> Mesh {
    // The cube without its last triangle.
    let c = builtin::cube(1.0);
    let mut b = c.to_buffers();
    b.indices.truncate(b.indices.len() - 3);
    b.materials.as_mut().unwrap().pop();
    Mesh::from_buffers(b).unwrap()
}

#[test]
fn nan_infinite_empty_and_out_of_range_are_typed_errors() {
    let good = builtin::cube(1.0).to_buffers();
    let mut b = good.clone();
    b.positions[3][1] = f32::NAN;
    assert_eq!(
        Mesh::from_buffers(b),
        Err(MeshError::NonFinitePosition { vertex: 3 })
    );
    let mut b = good.clone();
    b.positions[5][0] = f32::INFINITY;
    assert_eq!(
        Mesh::from_buffers(b),
        Err(MeshError::NonFinitePosition { vertex: 5 })
    );
    let b = MeshBuffers::default();
    assert_eq!(Mesh::from_buffers(b), Err(MeshError::Empty));
    let mut b = good.clone();
    b.indices[7] = 1000;
    assert!(matches!(
        Mesh::from_buffers(b),
        Err(MeshError::IndexOutOfRange {
            triangle: 2,
            index: 1000,
            ..
        })
    ));
    assert_eq!(
        Plane::new([0.0, f64::NAN, 0.0], [1.0, 0.0, 0.0]),
        Err(PlaneError::NonFinite)
    );
    assert_eq!(Plane::new([0.0; 3], [0.0; 3]), Err(PlaneError::Degenerate));
    assert_eq!(
        Plane::new([1e70, 0.0, 0.0], [1.0, 0.0, 0.0]),
        Err(PlaneError::OutOfRange)
    );
}

#[test]
fn open_mesh_is_reported_and_its_cut_is_an_error() {
    let m = open_cube();
    assert!(matches!(
        check_closed(&m),
        Err(InvariantError::OpenEdge { .. })
    ));
    let r = inspect(&m);
    assert!(!r.closed);
    assert_eq!(r.boundary_edges, 3);
    // A cut crossing the hole cannot close its cap.
    let plane = Plane::new([0.0; 3], [1.0, 0.3, 0.2]).unwrap();
    let e = plane_split(&m, &plane, &CutOptions::default()).unwrap_err();
    assert!(matches!(e, CutError::OpenBoundary { .. }), "{e:?}");
    // Without caps an open surface cuts fine.
    let s = plane_split(&m, &plane, &CutOptions { caps: None }).unwrap();
    assert!(s.below.is_some() && s.above.is_some());
}

/// Also guards a fixed bug: the repaired cube kept the vertex its removed triangle had
/// used, and every piece cut from it carried that unused vertex.
#[test]
fn repair_closes_the_open_cube_which_then_cuts_cleanly() {
    let m = open_cube();
    let (fixed, report) = repair(&m, &RepairOptions::default()).unwrap();
    assert_eq!(report.holes_closed, 1);
    assert!(common::all_vertices_used(&fixed));
    check_closed(&fixed).unwrap();
    check_degenerate(&fixed).unwrap();
    let mut rng = Rng(7);
    for _ in 0..50 {
        let plane = random_plane(&fixed, &mut rng);
        cut_and_check(&fixed, &plane, "repaired cube");
    }
}

#[test]
fn non_manifold_and_inconsistent_edges_are_named() {
    // Two cubes sharing... a duplicated triangle makes three faces at its edges.
    let c = builtin::cube(1.0);
    let mut b = c.to_buffers();
    let t: Vec<u32> = b.indices[0..3].to_vec();
    b.indices.extend(&t);
    b.materials.as_mut().unwrap().push(0);
    let m = Mesh::from_buffers(b).unwrap();
    assert!(matches!(
        check_closed(&m),
        Err(InvariantError::NonManifoldEdge { count: 3, .. })
    ));
    // Flipping one triangle breaks orientation.
    let mut b = c.to_buffers();
    b.indices.swap(0, 1);
    let m = Mesh::from_buffers(b).unwrap();
    assert!(matches!(
        check_closed(&m),
        Err(InvariantError::InconsistentOrientation { .. })
    ));
    assert!(inspect(&m).inconsistent_edges > 0);
}

#[test]
fn degenerate_triangles_are_found_and_repaired() {
    let c = builtin::cube(1.0);
    let mut b = c.to_buffers();
    // A zero-area triangle (repeated vertex) and a collinear one.
    b.indices.extend([0, 0, 1]);
    b.positions.push([0.0, 0.0, 0.0]);
    b.positions.push([0.25, 0.25, 0.25]);
    b.positions.push([0.5, 0.5, 0.5]);
    if let Some(n) = &mut b.normals {
        n.extend([[0.0, 0.0, 1.0]; 3]);
    }
    if let Some(t) = &mut b.uvs {
        t.extend([[0.0; 2]; 3]);
    }
    let k = b.positions.len() as u32;
    b.indices.extend([k - 3, k - 2, k - 1]);
    b.materials.as_mut().unwrap().extend([0, 0]);
    let m = Mesh::from_buffers(b).unwrap();
    let bad = c.triangle_count();
    assert_eq!(
        check_degenerate(&m),
        Err(InvariantError::DegenerateTriangle { triangle: bad })
    );
    assert_eq!(inspect(&m).degenerate_triangles, 2);
    let (fixed, rep) = repair(&m, &RepairOptions::default()).unwrap();
    // Welding, repair's first step, drops the collapsed one; the collinear one, which
    // closes no T-junction, is dropped as degenerate.
    assert_eq!(rep.collapsed_removed, 1, "{rep:?}");
    assert_eq!(rep.degenerate_removed, 1, "{rep:?}");
    check_degenerate(&fixed).unwrap();
    check_closed(&fixed).unwrap();
}

/// The thesis's open scan (five holes in the bottom) is fractured after repair.
#[test]
fn stanford_bunny_original_cuts_after_repair() {
    let Some(m) = shared_mesh("stanford-bunny-original.obj") else {
        return;
    };
    let before = inspect(&m);
    assert!(!before.closed);
    let (fixed, report) = repair(&m, &RepairOptions::default()).unwrap();
    assert!(report.holes_closed >= 5, "{report:?}");
    check_closed(&fixed).unwrap_or_else(|e| panic!("{e} after {report:?}"));
    let mut rng = Rng(11);
    for _ in 0..20 {
        let plane = random_plane(&fixed, &mut rng);
        cut_and_check(&fixed, &plane, "stanford-bunny-original repaired");
    }
}

/// Meshes with non-manifold edges and duplicate faces: a clear error from the checker,
/// and cuts that either work or give a typed error, never a panic.
#[test]
fn dirty_dragons_give_errors_not_panics() {
    for name in ["dirty/dragon-res4.ply"] {
        let Some(dir) = common::shared_dir() else {
            return;
        };
        let path = dir.join(name);
        let Ok(text) = std::fs::read_to_string(&path) else {
            eprintln!("SKIP: {} absent", path.display());
            continue;
        };
        let m = read_ascii_ply(&text);
        assert!(
            check_closed(&m).is_err(),
            "{name} should not pass as closed"
        );
        let mut rng = Rng(3);
        for _ in 0..20 {
            let plane = random_plane(&m, &mut rng);
            // Either a typed error, or pieces (which may be open where the input is).
            let _ = plane_split(&m, &plane, &CutOptions::default());
        }
        let (fixed, rep) = repair(&m, &RepairOptions::default()).unwrap();
        assert!(
            rep.duplicates_removed + rep.degenerate_removed > 0,
            "{rep:?}"
        );
        let _ = inspect(&fixed);
    }
}

/// A minimal ASCII PLY reader for the test (vertex x y z, face n i j k).
fn read_ascii_ply(text: &str) -> Mesh {
    let mut lines = text.lines();
    let (mut nv, mut nf) = (0, 0);
    for l in lines.by_ref() {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.as_slice() {
            ["element", "vertex", n] => nv = n.parse().unwrap(),
            ["element", "face", n] => nf = n.parse().unwrap(),
            ["end_header"] => break,
            _ => {}
        }
    }
    let mut positions = Vec::with_capacity(nv);
    for _ in 0..nv {
        let l = lines.next().unwrap();
        let v: Vec<f32> = l
            .split_whitespace()
            .take(3)
            .map(|x| x.parse().unwrap())
            .collect();
        positions.push([v[0], v[1], v[2]]);
    }
    let mut tris = Vec::with_capacity(nf);
    for _ in 0..nf {
        let l = lines.next().unwrap();
        let v: Vec<u32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
        for k in 2..v[0] as usize {
            tris.push([v[1], v[k], v[k + 1]]);
        }
    }
    Mesh::from_triangles(positions, tris).unwrap()
}
