//! The full repair: merged vertices, dropped bad faces, coherent outward orientation,
//! closed holes.

use shardkit::{builtin, check_closed, volume, Mesh, MeshBuffers, RepairOptions};
use shardkit_io::{merge_vertices, orient_coherently, repair_mesh};

/// `mesh` with every triangle in `flip` reversed.
fn flipped(mesh: &Mesh, flip: impl Fn(usize) -> bool) -> Mesh {
    let mut b = mesh.to_buffers();
    for (t, c) in b.indices.chunks_exact_mut(3).enumerate() {
        if flip(t) {
            c.swap(1, 2);
        }
    }
    Mesh::from_buffers(b).unwrap()
}

#[test]
fn orientation_is_made_coherent_and_outward() {
    let torus = builtin::torus(1.0, 0.3, 24, 12);
    let v = volume(&torus);
    for (name, flip) in [
        (
            "every third",
            Box::new(|t: usize| t % 3 == 0) as Box<dyn Fn(usize) -> bool>,
        ),
        ("all", Box::new(|_| true)),
        ("none", Box::new(|_| false)),
    ] {
        let bad = flipped(&torus, flip);
        let (fixed, _) = orient_coherently(&bad);
        check_closed(&fixed).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!((volume(&fixed) - v).abs() < 1e-9, "{name}");
    }
    let (_, none) = orient_coherently(&torus);
    assert_eq!(none, 0);
}

#[test]
fn duplicate_vertices_merge_and_a_dirty_mesh_comes_out_closed() {
    let cube = builtin::cube(2.0);
    // Every triangle with its own three vertices (as an STL-like export has them).
    let mut b = MeshBuffers::default();
    for t in cube.triangles() {
        for &i in t {
            b.indices.push(b.positions.len() as u32);
            b.positions.push(cube.positions()[i as usize]);
        }
    }
    let soup = Mesh::from_buffers(b).unwrap();
    let (merged, count) = merge_vertices(&soup);
    assert_eq!(merged.vertex_count(), cube.point_count());
    assert_eq!(count, soup.vertex_count() - cube.point_count());
    // Flip some faces, duplicate one, add a degenerate one, and drop two (a hole).
    let mut b = flipped(&soup, |t| t % 4 == 1).to_buffers();
    b.indices.truncate(b.indices.len() - 6);
    let dup: Vec<u32> = b.indices[0..3].to_vec();
    b.indices.extend(dup);
    b.indices.extend([0, 0, 1]);
    let dirty = Mesh::from_buffers(b).unwrap();
    assert!(check_closed(&dirty).is_err());
    let (fixed, report) = repair_mesh(&dirty, &RepairOptions::default()).unwrap();
    check_closed(&fixed).unwrap();
    assert!((volume(&fixed) - 8.0).abs() < 1e-9, "{}", volume(&fixed));
    assert_eq!(report.duplicates_removed, 1);
    // The repeated-point triangle goes in welding, repair's first step.
    assert_eq!(report.collapsed_removed, 1, "{report:?}");
    assert_eq!(report.degenerate_removed, 0, "{report:?}");
    assert_eq!(report.holes_closed, 1);
    assert!(report.triangles_flipped > 0);
    assert!(report.vertices_merged > 0);
}
