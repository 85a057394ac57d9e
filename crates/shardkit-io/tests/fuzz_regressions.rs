//! Regression tests for what the reader fuzz targets (`fuzz/`, issue 7) found. Each input
//! is kept in `tests/regressions/`, and each test opens with what used to break.

use shardkit_io::{read_scene, ReadErrorKind};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// Runs `f` with a panic hook that counts panics, caught or not.
fn panics_during(f: impl FnOnce()) -> usize {
    let count = Arc::new(AtomicUsize::new(0));
    let seen = count.clone();
    let old = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |_| {
        seen.fetch_add(1, Ordering::SeqCst);
    }));
    f();
    std::panic::set_hook(old);
    count.load(Ordering::SeqCst)
}

/// Used to break (fuzz target `read_gltf`): a GLB whose header declares a length below
/// its own 12 bytes. gltf 1.4.1 subtracts 12 from it unchecked: an overflow panic in
/// debug builds, which only `catch_unwind` turned into an error (and that does nothing
/// where panics abort). The length is now checked before the parser sees the file.
#[test]
fn issue_7_glb_length_below_header() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/regressions/issue_7_glb_length_below_header.glb");
    let mut result = None;
    let panics = panics_during(|| result = Some(read_scene(&path)));
    assert_eq!(panics, 0, "the reader panicked (and caught it)");
    let err = result.unwrap().unwrap_err();
    assert!(matches!(err.kind(), ReadErrorKind::Invalid { .. }), "{err}");
    assert!(
        err.to_string().contains("less than the header's 12 bytes"),
        "{err}"
    );
}

/// Used to break (fuzz target `read_ply`, once `Solid::new` welded, issue 18): a cube
/// whose corners span 1e-40 to 8e31. The default tolerance (2 ulps of the largest
/// coordinate) joined its small corners, which folded it into two triangle pairs back to
/// back: closed, enclosing nothing, and rounding made the volume positive, so it passed
/// as a solid and a cut gave a non-manifold piece. Welding now drops a triangle with its
/// reverse whenever it joined anything, so nothing is left: a typed error.
#[test]
fn issue_18_welding_folds_a_cube_flat() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/regressions/issue_18_welded_ply_cube.ply");
    let scene = read_scene(&path).unwrap();
    let mesh = scene.objects[0].mesh.clone();
    assert_eq!(
        shardkit::Solid::new(mesh.clone()),
        Err(shardkit::InvariantError::NothingLeft)
    );
    let (welded, report) = shardkit::weld(&mesh, shardkit::Weld::Auto);
    assert_eq!(welded.triangle_count(), 0, "{report:?}");
    assert_eq!(report.duplicates_removed, 4, "{report:?}");
}
