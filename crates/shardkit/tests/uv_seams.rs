//! Cuts of a mesh with UV seams (spot-uv.obj: `vt` indices differ from `v` indices) keep
//! the seams: the pieces stay closed by position (no cracks where a seam crosses the
//! cut), seam vertices stay split, and interpolated UVs stay within their edge's range.

mod common;

use common::{cut_and_check, random_plane, shared_mesh, Rng};
use shardkit::{Mesh, INSIDE_MATERIAL};

fn seam_points(m: &Mesh) -> usize {
    let mut count = vec![0u32; m.point_count()];
    for &p in m.point_ids() {
        count[p as usize] += 1;
    }
    count.iter().filter(|&&c| c > 1).count()
}

#[test]
fn spot_cuts_keep_uv_seams_closed() {
    let Some(spot) = shared_mesh("spot-uv.obj") else {
        return;
    };
    assert!(spot.uvs().is_some());
    assert!(seam_points(&spot) > 0, "spot-uv has seams");
    let (ulo, uhi) = uv_bounds(&spot);
    let mut rng = Rng(42);
    let mut seams_crossed = 0;
    for _ in 0..200 {
        let plane = random_plane(&spot, &mut rng);
        for piece in cut_and_check(&spot, &plane, "spot-uv") {
            let uvs = piece.uvs().expect("pieces keep UVs");
            // Surface vertices (not cap ones) have UVs within the input's range.
            let mut surface = vec![false; piece.vertex_count()];
            for (t, tri) in piece.triangles().iter().enumerate() {
                if piece.materials()[t] != INSIDE_MATERIAL {
                    for &v in tri {
                        surface[v as usize] = true;
                    }
                }
            }
            for (v, uv) in uvs.iter().enumerate() {
                if surface[v] {
                    for k in 0..2 {
                        assert!(uv[k] >= ulo[k] - 1e-6 && uv[k] <= uhi[k] + 1e-6, "{uv:?}");
                    }
                }
            }
            seams_crossed += seam_points(&piece);
        }
    }
    assert!(seams_crossed > 0);
}

fn uv_bounds(m: &Mesh) -> ([f32; 2], [f32; 2]) {
    let mut lo = [f32::INFINITY; 2];
    let mut hi = [f32::NEG_INFINITY; 2];
    for uv in m.uvs().unwrap() {
        for k in 0..2 {
            lo[k] = lo[k].min(uv[k]);
            hi[k] = hi[k].max(uv[k]);
        }
    }
    (lo, hi)
}

/// Cap vertices carry the plane's unit normal pointing out of their piece.
#[test]
fn cap_normals_point_out_of_each_piece() {
    let sphere = shardkit::builtin::uv_sphere(1.0, 32, 16);
    let mut rng = Rng(9);
    for _ in 0..100 {
        let plane = random_plane(&sphere, &mut rng);
        let pieces = cut_and_check(&sphere, &plane, "sphere");
        let n = plane.normal();
        for (i, piece) in pieces.iter().enumerate() {
            // pieces[0] is below (cap faces +n) unless only one side exists.
            let normals = piece.normals().unwrap();
            let below_side = piece
                .positions()
                .iter()
                .all(|p| plane.signed_distance(p.map(|c| c as f64)) <= 1e-6);
            let want = if below_side { 1.0 } else { -1.0 };
            for (t, tri) in piece.triangles().iter().enumerate() {
                if piece.materials()[t] != INSIDE_MATERIAL {
                    continue;
                }
                for &v in tri {
                    let c = normals[v as usize];
                    let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                    assert!((len - 1.0).abs() < 1e-6);
                    let d = c[0] as f64 * n[0] + c[1] as f64 * n[1] + c[2] as f64 * n[2];
                    assert!((d - want).abs() < 1e-6, "piece {i}: cap normal {c:?}");
                }
            }
        }
    }
}
