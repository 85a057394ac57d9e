//! Helpers shared by the integration tests.
#![allow(dead_code)]

use shardkit::Fragment;
use shardkit_io::{FragmentInfo, Piece};
use std::path::PathBuf;

/// `frags` as pieces `fragment_<i>` (mass twice the volume), each with its convex hull
/// as a collider if `colliders`.
pub fn pieces(frags: &[Fragment], colliders: bool) -> Vec<Piece<'_>> {
    frags
        .iter()
        .enumerate()
        .map(|(i, f)| Piece {
            name: format!("fragment_{i}"),
            mesh: f.mesh(),
            info: Some(FragmentInfo {
                volume: f.mass.volume,
                mass: 2.0 * f.mass.volume,
                centroid: f.mass.centroid,
                depth: f.depth,
                id: f.id,
                parent: f.parent,
            }),
            colliders: if colliders {
                vec![f.convex_hull(32).unwrap().to_mesh().unwrap()]
            } else {
                Vec::new()
            },
        })
        .collect()
}

/// A fresh, empty folder for one test, under the target's tmp folder (which
/// `scripts/test-gltf.sh` validates: every GLB the tests write must pass).
pub fn scratch(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("shardkit-io")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create test dir");
    dir
}

/// A fresh, empty folder for deliberately broken files, outside the target folder so
/// that the glTF validator run of `scripts/test-gltf.sh` does not see them.
pub fn scratch_bad(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shardkit-io-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create test dir");
    dir
}
