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

/// Used to break: slicing a hollow cube listed the cavity's inward shell as pieces of
/// their own (inside-out, negative volume). A cavity now stays with the shell around it.
#[test]
fn slicing_a_hollow_solid_keeps_each_cavity_with_its_shell() {
    let dir = out_dir("hollow");
    let input = dir.join("hollow.obj");
    let mut obj = String::new();
    for (side, offset) in [(2.0f32, 0), (1.0, 8)] {
        for i in 0..8 {
            let c = |bit: usize| {
                if i & bit != 0 {
                    side / 2.0
                } else {
                    -side / 2.0
                }
            };
            obj += &format!("v {} {} {}\n", c(1), c(2), c(4));
        }
        // The cube's six faces, outward; the inner cube's reversed (facing the cavity).
        for f in [
            [1, 3, 4, 2],
            [5, 6, 8, 7],
            [1, 2, 6, 5],
            [3, 7, 8, 4],
            [1, 5, 7, 3],
            [2, 4, 8, 6],
        ] {
            let f = if offset == 0 {
                f
            } else {
                [f[3], f[2], f[1], f[0]]
            };
            let f = f.map(|v| v + offset);
            obj += &format!(
                "f {} {} {}\nf {} {} {}\n",
                f[0], f[1], f[2], f[0], f[2], f[3]
            );
        }
    }
    std::fs::write(&input, obj).unwrap();
    let o = shardkit(&["validate", input.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    // The plane misses the cavity, which stays whole on one side.
    let out = dir.join("pieces.obj");
    let o = shardkit(&[
        "slice",
        input.to_str().unwrap(),
        "--plane",
        "0.7,0,0,1,0.2,0",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pieces = v["pieces"].as_array().unwrap();
    assert_eq!(pieces.len(), 2, "{v}");
    for p in pieces {
        assert_eq!(p["closed"], true, "{p}");
        assert_eq!(p["oriented"], true, "{p}");
    }
    assert!(v["volume_relative_error"].as_f64().unwrap() < 1e-5, "{v}");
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
    // The input's check (welding and validating it as a solid) is timed apart from the
    // fracture (issue 13).
    assert!(v["fracture_ms"].as_f64().unwrap() > 0.0);
    assert!(v["check_ms"].as_f64().unwrap() > 0.0);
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

fn json_of(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: {}\n{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    })
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// An ASCII PLY unit cube (quads).
const PLY_CUBE: &str =
    "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n\
property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n\
4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";

#[test]
fn fracture_writes_a_glb_that_reads_back_closed_with_a_preview() {
    let dir = out_dir("glb");
    let glb = dir.join("torus.glb");
    let png = dir.join("torus.png");
    let o = shardkit(&[
        "fracture",
        "builtin:torus",
        "--pieces",
        "12",
        "--seed",
        "4",
        "--colliders",
        "--density",
        "2.5",
        "-o",
        glb.to_str().unwrap(),
        "--preview",
        png.to_str().unwrap(),
        "--json",
    ]);
    ok(&o);
    let v = json_of(&o);
    let frags = v["fragments"].as_array().unwrap().len();
    assert!(frags >= 12);
    // A group node, the fragments, a collider each.
    assert_eq!(v["output_nodes"], 1 + 2 * frags);
    assert_eq!(v["output_bytes"], std::fs::metadata(&glb).unwrap().len());
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let check = shardkit(&["validate", glb.to_str().unwrap(), "--strict", "--json"]);
    ok(&check);
    let c = json_of(&check);
    // Collider nodes are collision-only: not read as objects.
    assert_eq!(c["objects"].as_array().unwrap().len(), frags);
    let total: f64 = v["fragments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["volume"].as_f64().unwrap())
        .sum();
    assert!((c["volume"].as_f64().unwrap() - total).abs() < 1e-6 * total);
}

#[test]
fn every_subcommand_reads_obj_gltf_glb_and_ply_and_speaks_json() {
    let dir = out_dir("formats");
    let ply = dir.join("cube.ply");
    std::fs::write(&ply, PLY_CUBE).unwrap();
    let glb = dir.join("torus.glb");
    ok(&shardkit(&[
        "repair",
        "builtin:torus",
        "-o",
        glb.to_str().unwrap(),
        "--json",
    ]));
    let gltf = dir.join("sphere.gltf");
    ok(&shardkit(&[
        "repair",
        "builtin:sphere",
        "-o",
        gltf.to_str().unwrap(),
    ]));
    let obj = dir.join("box.obj");
    ok(&shardkit(&[
        "repair",
        "builtin:box-with-hole",
        "-o",
        obj.to_str().unwrap(),
    ]));
    for input in [&ply, &glb, &gltf, &obj] {
        let input = input.to_str().unwrap();
        let v = json_of(&shardkit(&["validate", input, "--strict", "--json"]));
        assert_eq!(v["valid"], true, "{input}: {v}");
        let out = format!("{input}.sliced.glb");
        let s = shardkit(&["slice", input, "-o", &out, "--json"]);
        ok(&s);
        assert_eq!(json_of(&s)["valid"], true, "{input}");
        ok(&shardkit(&["validate", &out, "--strict"]));
        let out = format!("{input}.repaired.ply.obj");
        let r = shardkit(&["repair", input, "-o", &out, "--json"]);
        ok(&r);
        assert_eq!(json_of(&r)["objects"][0]["closed"], true, "{input}");
        let out = format!("{input}.fractured.gltf");
        let f = shardkit(&["fracture", input, "--pieces", "5", "-o", &out, "--json"]);
        ok(&f);
        assert!(json_of(&f)["fragments"].as_array().unwrap().len() >= 5);
        ok(&shardkit(&["validate", &out, "--strict"]));
    }
    // A bad file names itself and where it is broken, in every subcommand.
    let bad = dir.join("bad.ply");
    std::fs::write(&bad, PLY_CUBE.replace("4 1 3 7 5", "4 1 3 7 50")).unwrap();
    for args in [
        vec!["validate"],
        vec!["slice"],
        vec!["fracture"],
        vec!["repair", "-o", "/tmp/x.obj"],
    ] {
        let mut a = args.clone();
        a.insert(1, bad.to_str().unwrap());
        let o = shardkit(&a);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("bad.ply: line 23 (face 5): refers to vertex 50"),
            "{err}"
        );
    }
}

/// Writes `copies` OBJ files of `builtin` into a fresh folder, plus `extra` files.
fn mesh_folder(name: &str, builtin: &str, copies: usize, extra: &[(&str, &str)]) -> PathBuf {
    let dir = out_dir(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let first = dir.join("m0.obj");
    ok(&shardkit(&[
        "repair",
        builtin,
        "-o",
        first.to_str().unwrap(),
    ]));
    for k in 1..copies {
        std::fs::copy(
            &first,
            dir.join(if k % 3 == 0 {
                format!("sub/m{k}.obj")
            } else {
                format!("m{k}.obj")
            }),
        )
        .unwrap();
    }
    for (file, text) in extra {
        std::fs::write(dir.join(file), text).unwrap();
    }
    dir
}

#[test]
fn batch_fractures_a_folder_skips_bad_files_and_reports_them() {
    let src = mesh_folder(
        "batch-src",
        "builtin:torus",
        4,
        &[
            ("cube.ply", PLY_CUBE),
            ("broken.obj", "v 0 0 0\nf 1 2 3\n"),
            ("open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            ("notes.txt", "not a mesh"),
        ],
    );
    let out = out_dir("batch-out");
    let _ = std::fs::remove_dir_all(&out);
    let o = shardkit(&[
        "fracture",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--pieces",
        "6",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "a failed file fails the run");
    let v = json_of(&o);
    assert_eq!(v["ok"], 5);
    assert_eq!(v["failed"], 2);
    for f in v["files"].as_array().unwrap() {
        let input = f["input"].as_str().unwrap();
        if input.ends_with("broken.obj") || input.ends_with("open.obj") {
            assert_eq!(f["ok"], false);
            let e = f["error"].as_str().unwrap();
            assert!(e.contains(input), "{e}");
            assert!(e.contains("line 2") || e.contains("closed mesh"), "{e}");
        } else {
            assert_eq!(f["ok"], true, "{f}");
            let glb = f["output"].as_str().unwrap();
            assert!(glb.ends_with(".glb"));
            ok(&shardkit(&["validate", glb, "--strict"]));
        }
    }
    // Sub-folders are mirrored.
    assert!(out.join("sub/m3.glb").is_file());
    // Plain lines and a summary table without --json.
    let o = shardkit(&[
        "fracture",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--format",
        "obj",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("7 files: 5 ok, 2 failed"), "{text}");
    assert!(
        text.lines()
            .any(|l| l.contains("broken.obj") && l.contains("FAILED")),
        "{text}"
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.lines().filter(|l| l.starts_with('[')).count(),
        7,
        "{err}"
    );
    assert!(out.join("cube.obj").is_file());
}

#[test]
fn killing_a_batch_leaves_only_whole_files() {
    let src = mesh_folder("kill-src", "builtin:bunny", 24, &[]);
    let out = out_dir("kill-out");
    let _ = std::fs::remove_dir_all(&out);
    let args = [
        "fracture",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--pieces",
        "300",
        "--colliders",
        "--jobs",
        "2",
    ];
    let mut child = Command::new(env!("CARGO_BIN_EXE_shardkit"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let glbs = |dir: &std::path::Path| -> Vec<PathBuf> {
        let mut v = Vec::new();
        for d in [dir.to_path_buf(), dir.join("sub")] {
            if let Ok(rd) = std::fs::read_dir(d) {
                v.extend(
                    rd.map(|e| e.unwrap().path())
                        .filter(|p| p.extension().is_some_and(|e| e == "glb")),
                );
            }
        }
        v
    };
    let start = std::time::Instant::now();
    while glbs(&out).is_empty() && start.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let written = glbs(&out);
    assert!(!written.is_empty());
    eprintln!("killed with {} of 24 outputs written", written.len());
    for g in &written {
        let o = shardkit(&["validate", g.to_str().unwrap(), "--strict", "--json"]);
        ok(&o);
        assert!(
            json_of(&o)["objects"].as_array().unwrap().len() >= 300,
            "{}",
            g.display()
        );
    }
    // Run again: stale temporaries go, every file is written.
    let o = shardkit(&args);
    ok(&o);
    assert_eq!(glbs(&out).len(), 24);
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".shardkit-tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn batch_over_the_shared_meshes_finishes_with_clear_errors_for_bad_files() {
    let Some(cube) = shared("cube.obj") else {
        return;
    };
    let src = cube.parent().unwrap();
    let out = out_dir("shared-batch");
    let _ = std::fs::remove_dir_all(&out);
    let o = shardkit(&[
        "fracture",
        src.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--pieces",
        "4",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "the open and dirty files fail");
    let v = json_of(&o);
    let files = v["files"].as_array().unwrap();
    assert_eq!(files.len(), 17);
    let clean = [
        "armadillo",
        "bunny-large",
        "bunny-medium",
        "bunny-reduced",
        "bunny-small",
        "cube.obj",
        "fandisk",
        "rocker-arm",
        "sphere",
        "spot-uv",
        "torus",
    ];
    for f in files {
        let input = f["input"].as_str().unwrap();
        if clean.iter().any(|c| input.contains(&format!("/{c}"))) {
            assert_eq!(f["ok"], true, "{f}");
            assert!(std::path::Path::new(f["output"].as_str().unwrap()).is_file());
        } else {
            assert_eq!(f["ok"], false, "{f}");
            let e = f["error"].as_str().unwrap();
            assert!(e.starts_with(input) && e.contains("closed mesh"), "{e}");
        }
    }
}

/// Issue 15: the structure scenes report their bonds in every step.
#[test]
fn structure_scenes_report_bonds_islands_and_stress_in_every_step() {
    for name in ["wall-collapse", "bridge", "house", "glass-frame"] {
        let run = || {
            let o = shardkit(&["scene", name, "--steps", "60", "--json"]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
        };
        let a = run();
        let steps = a["steps"].as_array().unwrap();
        let mut alive_before = u64::MAX;
        let mut broken_before = 0;
        for s in steps {
            let (alive, broken) = (
                s["bonds"].as_u64().unwrap(),
                s["bonds_broken"].as_u64().unwrap(),
            );
            assert!(alive <= alive_before, "{name}: bonds only break");
            assert!(broken >= broken_before, "{name}: bonds_broken counts up");
            assert!(s["islands"].as_u64().unwrap() >= 1, "{name}");
            assert!(s["stress_ms"].as_f64().unwrap() >= 0.0);
            let residual = s["residual"].as_f64().unwrap();
            assert!(
                residual.is_finite() && residual >= 0.0,
                "{name}: {residual}"
            );
            assert!(s["splits"].as_u64().is_some());
            (alive_before, broken_before) = (alive, broken);
        }
        assert!(
            steps[0]["bonds"].as_u64().unwrap() > 0,
            "{name}: bonds at the start"
        );
        assert!(broken_before > 0, "{name}: the shot breaks bonds");
        assert_eq!(
            a["hash"],
            run()["hash"],
            "{name}: same seed, same final state"
        );
    }
}

#[test]
fn scene_prints_every_step_and_a_reproducible_hash() {
    let run = |seed: &str| {
        let o = shardkit(&["scene", "tower", "--steps", "60", "--seed", seed, "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let a = run("5");
    let steps = a["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 60);
    for s in steps {
        for key in ["physics_ms", "fracture_ms", "wait_ms"] {
            assert!(s[key].as_f64().unwrap() >= 0.0);
        }
        // The step's hold on the thread covers its physics (issue 14).
        assert!(s["frame_ms"].as_f64().unwrap() >= s["physics_ms"].as_f64().unwrap());
        assert!(
            s["bodies"].as_u64().unwrap() >= 13,
            "floor and 12 crates at least"
        );
        assert!(s["triangles"].as_u64().unwrap() > 0);
    }
    // The ball is fired at step 30 and the tower breaks.
    let broke: u64 = steps.iter().map(|s| s["fractures"].as_u64().unwrap()).sum();
    assert!(broke >= 1, "nothing broke");
    assert!(steps.last().unwrap()["fragments"].as_u64().unwrap() > 0);
    assert_eq!(a["hash"], run("5")["hash"], "same seed, same final state");
    // With fracture jobs, each object's fragments come 2 steps after its job starts.
    let o = shardkit(&[
        "scene",
        "tower",
        "--steps",
        "60",
        "--seed",
        "5",
        "--fracture-delay",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let jobs: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let js = jobs["steps"].as_array().unwrap();
    let first_job = js
        .iter()
        .position(|s| s["jobs_started"].as_u64().unwrap() > 0);
    let first_break = js.iter().position(|s| s["fractures"].as_u64().unwrap() > 0);
    assert_eq!(first_break, first_job.map(|j| j + 2), "jobs {first_job:?}");
    let bad = shardkit(&["scene", "tower", "--fracture-delay", "4"]);
    assert_eq!(bad.status.code(), Some(1));
    let text = shardkit(&["scene", "glass-pane", "--steps", "20"]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("final state"));
    let bad = shardkit(&["scene", "no-such-scene"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("known: bunny-drop"));
}

#[test]
fn fragments_made_by_the_cli_swap_in_for_the_object_in_the_world() {
    use shardkit_rapier::{Breakage, DestructionWorld, Material, Motion, WorldOptions};
    let glb = out_dir("prefractured").join("cube.glb");
    let o = shardkit(&[
        "fracture",
        "builtin:cube",
        "--pieces",
        "12",
        "--seed",
        "3",
        "-o",
        glb.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let scene = shardkit_io::read_scene(&glb).unwrap();
    let meshes: Vec<shardkit::Mesh> = scene.objects.into_iter().map(|o| o.mesh).collect();
    assert!(meshes.len() >= 12);
    let count = meshes.len();
    let mut w = DestructionWorld::new(WorldOptions::default()).unwrap();
    w.add_static_box([0.0, -0.5, 0.0], [10.0, 0.5, 10.0])
        .unwrap();
    let material = Material {
        density: 500.0,
        breakage: Breakage::prefractured(meshes).unwrap(),
        ..Default::default()
    };
    let cube = shardkit::Solid::new(shardkit::builtin::cube(1.0)).unwrap();
    let id = w
        .add_destructible(
            cube,
            [0.0, 0.5, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            Motion::Dynamic,
            material,
        )
        .unwrap();
    w.break_at(id, [0.0, 1.0, 0.0], [0.0, -5.0, 0.0]).unwrap();
    let r = w.step();
    assert_eq!(r.fractures.len(), 1);
    let f = &r.fractures[0];
    assert_eq!(
        f.fragments.len() + f.tiny,
        count,
        "one body per file fragment"
    );
    // The file's fragments fill the cube: the mass is the same before and after.
    assert!((f.mass_before - 500.0).abs() < 1e-6 * 500.0);
    assert!((f.mass_after + f.culled_mass - f.mass_before).abs() < 1e-5 * f.mass_before);
    for _ in 0..60 {
        w.step();
    }
    assert!(w.objects().all(|o| o.pose.0.iter().all(|x| x.is_finite())));
}

/// The JSON chunk of a `.glb` file.
fn glb_json(path: &std::path::Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

#[test]
fn fracture_bonds_go_to_the_glb_and_its_sidecar() {
    // One cut through the unit cube's centre across x: one bond, the 1 × 1 section.
    let out = out_dir("bonds").join("cube.glb");
    let o = shardkit(&[
        "fracture",
        "builtin:cube",
        "--pieces",
        "2",
        "--axes",
        "x",
        "--bonds",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["bonds"], 1, "{v}");
    let sidecar: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.with_extension("glb.bonds.json")).unwrap())
            .unwrap();
    let object = &sidecar["objects"][0];
    let bond = &object["bonds"][0];
    assert_eq!(
        bond["pieces"],
        serde_json::json!(["fragment_0", "fragment_1"])
    );
    assert!(
        (bond["area"].as_f64().unwrap() - 1.0).abs() < 1e-9,
        "{bond}"
    );
    let normal: Vec<f64> = bond["normal"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (normal[0].abs() - 1.0).abs() < 1e-9 && normal[1].abs() < 1e-9,
        "{bond}"
    );
    // The same bonds sit in the group node's extras.
    let gltf = glb_json(&out);
    let group = gltf["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["extras"]["shardkit_bonds"].is_array())
        .expect("a node with bonds");
    assert_eq!(group["extras"]["shardkit_bonds"], object["bonds"]);
    // Many pieces: every bond names two pieces of the object.
    let out = out_dir("bonds").join("bunny.glb");
    let o = shardkit(&[
        "fracture",
        "builtin:bunny",
        "--method",
        "voronoi",
        "--pieces",
        "12",
        "--bonds",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains(" bonds in "), "{text}");
    let sidecar: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.with_extension("glb.bonds.json")).unwrap())
            .unwrap();
    let object = &sidecar["objects"][0];
    let names: Vec<&str> = object["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    let bonds = object["bonds"].as_array().unwrap();
    assert!(
        bonds.len() >= names.len() - 1,
        "{} bonds for {} pieces",
        bonds.len(),
        names.len()
    );
    for b in bonds {
        for p in b["pieces"].as_array().unwrap() {
            assert!(names.contains(&p.as_str().unwrap()), "{b}");
        }
    }
}
