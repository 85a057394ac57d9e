//! The benchmark runners run end to end (the smoke test of them that CI relies on; they
//! print numbers and never pass or fail on speed): `thesis-table` on the smallest shared
//! bunny, and `scene-bench`'s named scenes for a few steps.

use std::path::Path;
use std::process::Command;

#[test]
fn thesis_table_writes_its_table_for_the_reduced_bunny() {
    let meshes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/meshes");
    if !meshes.join("bunny-reduced.obj").is_file() {
        eprintln!("SKIP: {} has no bunny-reduced.obj", meshes.display());
        return;
    }
    let out = std::env::temp_dir().join(format!("shardkit-thesis-table-{}", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_thesis-table"))
        .args([
            "--sizes", "reduced", "--pieces", "1,10", "--repeat", "1", "--out",
        ])
        .arg(&out)
        .output()
        .expect("thesis-table runs");
    assert!(
        run.status.success(),
        "thesis-table failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let table = std::fs::read_to_string(out.join("thesis-table.md")).expect("the table");
    let _ = std::fs::remove_dir_all(&out);
    for pieces in [1, 10] {
        assert!(
            table.contains(&format!("| bunny-reduced | {pieces} | ")),
            "no row for {pieces} pieces in:\n{table}"
        );
    }
}

#[test]
fn scene_bench_prints_every_named_scene() {
    let run = Command::new(env!("CARGO_BIN_EXE_scene-bench"))
        .args(["--only", "scenes", "--steps", "30"])
        .output()
        .expect("scene-bench runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "scene-bench failed: {}{stdout}",
        String::from_utf8_lossy(&run.stderr)
    );
    for name in shardkit_rapier::SCENE_NAMES {
        assert!(
            stdout.contains(&format!("| {name} | ")),
            "no row for {name} in:\n{stdout}"
        );
    }
    let usage = Command::new(env!("CARGO_BIN_EXE_scene-bench"))
        .args(["--only", "everything"])
        .output()
        .expect("scene-bench runs");
    assert_eq!(
        usage.status.code(),
        Some(2),
        "an unknown section is a usage error"
    );
}
