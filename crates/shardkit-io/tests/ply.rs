//! PLY in ASCII, binary little endian and binary big endian reads the same mesh.

mod common;

use shardkit::{check_closed, volume};
use shardkit_io::read_scene;

fn cube() -> (Vec<[f32; 3]>, Vec<[u32; 4]>) {
    let p = (0..8)
        .map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32])
        .collect();
    // Outward quads.
    let q = vec![
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    (p, q)
}

fn header(format: &str, with_normals: bool) -> String {
    let normals = if with_normals {
        "property float nx\nproperty float ny\nproperty float nz\n"
    } else {
        ""
    };
    format!(
        "ply\nformat {format} 1.0\ncomment made by a test\nelement vertex 8\nproperty double x\nproperty double y\n\
         property double z\n{normals}element face 6\nproperty list uchar uint vertex_indices\nend_header\n"
    )
}

#[test]
fn ascii_and_binary_ply_read_the_same_closed_cube() {
    let dir = common::scratch("ply");
    let (p, q) = cube();
    let mut ascii = header("ascii", true);
    for v in &p {
        ascii += &format!("{} {} {} 0 0 1\n", v[0], v[1], v[2]);
    }
    for f in &q {
        ascii += &format!("4 {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    let mut files = vec![("ascii.ply", ascii.into_bytes())];
    for (name, le) in [("le.ply", true), ("be.ply", false)] {
        let fmt = if le {
            "binary_little_endian"
        } else {
            "binary_big_endian"
        };
        let mut b = header(fmt, false).into_bytes();
        for v in &p {
            for c in v {
                let c = *c as f64;
                b.extend(if le { c.to_le_bytes() } else { c.to_be_bytes() });
            }
        }
        for f in &q {
            b.push(4);
            for &i in f {
                b.extend(if le { i.to_le_bytes() } else { i.to_be_bytes() });
            }
        }
        files.push((name, b));
    }
    let mut meshes = Vec::new();
    for (name, bytes) in &files {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let scene = read_scene(&path).unwrap();
        assert_eq!(scene.objects.len(), 1);
        assert_eq!(scene.objects[0].name, name.trim_end_matches(".ply"));
        let m = scene.objects[0].mesh.clone();
        assert_eq!(m.triangle_count(), 12, "{name}");
        check_closed(&m).unwrap();
        assert!((volume(&m) - 1.0).abs() < 1e-12, "{name}");
        assert_eq!(m.normals().is_some(), *name == "ascii.ply");
        meshes.push(m);
    }
    assert_eq!(meshes[1], meshes[2]);
    assert_eq!(meshes[0].positions(), meshes[1].positions());
    assert_eq!(meshes[0].triangles(), meshes[1].triangles());
    // A truncated binary file fails.
    let path = dir.join("cut.ply");
    std::fs::write(&path, &files[1].1[..files[1].1.len() - 7]).unwrap();
    let err = read_scene(&path).unwrap_err().to_string();
    assert!(err.contains("cut.ply"), "{err}");
}

#[test]
fn the_dirty_dragons_read_with_their_faults_intact() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes/dirty");
    if !dir.is_dir() {
        eprintln!("SKIP: {} absent", dir.display());
        return;
    }
    for (name, triangles) in [("dragon-res4.ply", 11102), ("dragon-res3.ply", 47794)] {
        let scene = read_scene(&dir.join(name)).unwrap();
        let m = &scene.objects[0].mesh;
        assert_eq!(m.triangle_count(), triangles, "{name}");
        // Non-manifold (duplicate faces): not closed as read.
        assert!(check_closed(m).is_err(), "{name}");
    }
}
