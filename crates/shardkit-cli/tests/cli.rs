//! The `shardkit` binary end to end: exit codes, JSON, errors on stderr.

use std::path::PathBuf;
use std::process::{Command, Output};

fn shardkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shardkit"))
        .args(args)
        .output()
        .expect("run shardkit")
}

fn out_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn shared(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/meshes")
        .join(name);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("SKIP: {} absent", p.display());
        None
    }
}

#[test]
fn slice_builtin_writes_valid_pieces_as_json() {
    let out = out_dir("slice").join("torus.obj");
    let o = shardkit(&[
        "slice",
        "builtin:torus",
        "--plane",
        "0,0,0,1,0,0",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["valid"], true);
    let pieces = v["pieces"].as_array().unwrap();
    assert_eq!(pieces.len(), 2);
    for p in pieces {
        assert_eq!(p["closed"], true);
        assert_eq!(p["oriented"], true);
    }
    assert!(v["volume_relative_error"].as_f64().unwrap() < 1e-5);
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("o ")).count(), 2);
}

/// Used to break: the README's main job wrote to `out/`, which a fresh clone lacks, and
/// failed with "No such file or directory".
#[test]
fn issue_main_job_output_directory_missing() {
    let out = out_dir("nested").join("a/b/c/pieces.obj");
    let _ = std::fs::remove_dir_all(out_dir("nested").join("a"));
    let o = shardkit(&["slice", "builtin:cube", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.is_file());
}

#[test]
fn fracture_writes_n_fragments_and_json() {
    let out = out_dir("fracture").join("bunny.obj");
    let o = shardkit(&[
        "fracture",
        "builtin:bunny",
        "--pieces",
        "25",
        "--seed",
        "3",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let frags = v["fragments"].as_array().unwrap();
    assert!(frags.len() >= 25);
    assert!(v["fracture_ms"].as_f64().unwrap() > 0.0);
    for f in frags {
        assert!(f["volume"].as_f64().unwrap() > 0.0);
        assert_eq!(f["centroid"].as_array().unwrap().len(), 3);
    }
    let check = shardkit(&["validate", out.to_str().unwrap(), "--strict"]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    let bad = shardkit(&["fracture", "builtin:cube", "--axes", "q"]);
    assert_eq!(bad.status.code(), Some(1));
    let bad = shardkit(&["fracture", "builtin:cube", "--radius", "0.1"]);
    assert_eq!(bad.status.code(), Some(1));
}

#[test]
fn sliced_obj_reads_back_closed() {
    let out = out_dir("roundtrip").join("bunny.obj");
    let o = shardkit(&["slice", "builtin:bunny", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = shardkit(&["validate", out.to_str().unwrap(), "--json"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The pieces file holds several objects, each closed and oriented.
    assert_eq!(v["valid"], true, "{v}");
    let objects = v["objects"].as_array().unwrap();
    assert!(objects.len() >= 2);
    for o in objects {
        assert_eq!(o["closed"], true, "{o}");
        assert_eq!(o["oriented"], true, "{o}");
    }
}

#[test]
fn validate_reports_an_open_mesh() {
    let Some(p) = shared("cube-no-bottom.obj") else {
        return;
    };
    let o = shardkit(&["validate", p.to_str().unwrap(), "--json"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["closed"], false);
    assert_eq!(v["boundary_edges"], 8);
    let strict = shardkit(&["validate", p.to_str().unwrap(), "--strict"]);
    assert_eq!(strict.status.code(), Some(1));
    // Slicing it needs a repair first.
    let s = shardkit(&["slice", p.to_str().unwrap()]);
    assert_eq!(s.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&s.stderr).contains("--repair"));
    let s = shardkit(&["slice", p.to_str().unwrap(), "--repair", "--json"]);
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
}

#[test]
fn bad_input_gives_a_clear_error_and_nonzero_exit() {
    let dir = out_dir("bad");
    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let o = shardkit(&["validate", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.obj"), "{err}");
    let nan = dir.join("nan.obj");
    std::fs::write(&nan, "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let o = shardkit(&["validate", nan.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("NaN"));
    let o = shardkit(&["validate", dir.join("missing.obj").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let o = shardkit(&["slice", "builtin:nope"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("known:"));
    let o = shardkit(&["slice", "builtin:cube", "--plane", "1,2,3"]);
    assert_eq!(o.status.code(), Some(2));
    let o = shardkit(&["slice", "builtin:cube", "--plane", "0,0,0,0,0,0"]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn voronoi_and_glass_fracture_write_closed_fragments() {
    for (method, input, extra) in [
        ("voronoi", "builtin:bunny", vec![]),
        (
            "voronoi",
            "builtin:sphere",
            vec!["--impact", "0.4,0,0", "--radius", "0.3"],
        ),
        (
            "glass",
            "builtin:cube",
            vec!["--impact", "0.1,-0.2,0.5", "--normal", "0,0,1"],
        ),
    ] {
        let out = out_dir("fracture-methods").join(format!("{method}-{}.obj", extra.len()));
        let mut args = vec![
            "fracture",
            input,
            "--method",
            method,
            "--pieces",
            "20",
            "-o",
            out.to_str().unwrap(),
            "--json",
        ];
        args.extend(extra.iter().copied());
        let o = shardkit(&args);
        assert!(
            o.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["method"], method);
        let frags = v["fragments"].as_array().unwrap();
        assert!(frags.len() >= 10, "{method}: {} fragments", frags.len());
        let total: f64 = frags.iter().map(|f| f["volume"].as_f64().unwrap()).sum();
        assert!(total > 0.0);
        assert!(frags.iter().all(|f| f["depth"] == 1));
        let check = shardkit(&["validate", out.to_str().unwrap(), "--strict"]);
        assert!(
            check.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&check.stdout)
        );
    }
    let bad = shardkit(&[
        "fracture",
        "builtin:cube",
        "--method",
        "voronoi",
        "--pieces",
        "0",
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("site count"));
}

/// Used to break: `shardkit fracture ... --json | head -1` panicked on the closed pipe.
#[test]
fn issue_closed_stdout_does_not_panic() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_shardkit"))
        .args(["fracture", "builtin:bunny", "--pieces", "30", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Read nothing and close the pipe at once.
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(!err.contains("panicked"), "{err}");
    assert!(status.success(), "{status:?}: {err}");
}
