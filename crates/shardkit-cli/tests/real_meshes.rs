//! Issue 18 through the `shardkit` binary: every mesh of `corpus/real` (three.js's
//! primitives as OBJ, Blender's as GLB, and the hand-made cases) validates after welding
//! on load, with `validate` saying what welding did; breaks by planar, Voronoi and glass
//! fracture into a GLB whose fragments, read back, are closed and add up to the welded
//! input's volume (1e-6 relative); and the five three.js primitives whose seams differ by
//! rounding are still refused with `--no-weld`. `repair` joins their seams instead of
//! filling them, and what it writes fractures.

use shardkit::{check_closed, volume, Solid};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn shardkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shardkit"))
        .args(args)
        .output()
        .expect("run shardkit")
}

fn corpus() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../corpus/real");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "obj" || x == "glb"))
        .collect();
    files.sort();
    assert!(files.len() >= 24, "corpus/real has {} meshes", files.len());
    files
}

fn json(o: &Output, what: &str) -> serde_json::Value {
    assert!(
        o.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{what}: {e}"))
}

fn rounded_seams(path: &Path) -> bool {
    let name = path.file_name().unwrap().to_string_lossy();
    ["sphere", "torus", "cylinder", "cone", "capsule"]
        .iter()
        .any(|p| name.starts_with(&format!("threejs-{p}-")))
}

/// The welded input's volume, as the library makes it.
fn welded_volume(path: &Path) -> f64 {
    let scene = shardkit_io::read_scene(path).unwrap();
    scene
        .objects
        .iter()
        .map(|o| volume(Solid::new(o.mesh.clone()).unwrap().mesh()))
        .sum()
}

#[test]
fn validate_welds_on_load_and_says_what_it_did() {
    for path in corpus() {
        let p = path.to_str().unwrap();
        let v = json(&shardkit(&["validate", p, "--strict", "--json"]), p);
        assert_eq!(v["valid"], true, "{p}: {v}");
        let welded = v["welding"]["points_welded"].as_u64().unwrap();
        assert_eq!(welded > 0, rounded_seams(&path), "{p}: {v}");
        let strict = shardkit(&["validate", p, "--strict", "--no-weld"]);
        assert_eq!(strict.status.success(), !rounded_seams(&path), "{p}");
        if rounded_seams(&path) {
            let text = String::from_utf8_lossy(&strict.stdout);
            assert!(
                text.contains("boundary edges") || text.contains("non-manifold"),
                "{p}: {text}"
            );
        }
    }
    for t in ["-1", "nan"] {
        let bad = shardkit(&["validate", "builtin:cube", "--weld-tolerance", t]);
        assert!(!bad.status.success());
        assert!(
            String::from_utf8_lossy(&bad.stderr).contains("--weld-tolerance"),
            "{t}"
        );
    }
}

#[test]
fn every_real_mesh_fractures_into_closed_pieces_by_every_method() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("real-meshes");
    std::fs::create_dir_all(&dir).unwrap();
    for path in corpus() {
        let p = path.to_str().unwrap();
        let v0 = welded_volume(&path);
        let stem = path.file_stem().unwrap().to_string_lossy();
        for method in ["planar", "voronoi", "glass"] {
            let what = format!("{p} {method}");
            let out = dir.join(format!("{stem}-{method}.glb"));
            let o = shardkit(&[
                "fracture",
                p,
                "--method",
                method,
                "--pieces",
                "10",
                "--seed",
                "5",
                "-o",
                out.to_str().unwrap(),
            ]);
            assert!(
                o.status.success(),
                "{what}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let back = shardkit_io::read_scene(&out).unwrap();
            assert!(
                back.objects.len() >= 2,
                "{what}: {} pieces",
                back.objects.len()
            );
            let mut total = 0.0;
            for obj in &back.objects {
                check_closed(&obj.mesh).unwrap_or_else(|e| panic!("{what}: {}: {e}", obj.name));
                total += volume(&obj.mesh);
            }
            let rel = (total - v0).abs() / v0;
            assert!(rel <= 1e-6, "{what}: {total} against {v0} ({rel:e})");
        }
    }
}

#[test]
fn repair_joins_rounded_seams_and_what_it_writes_fractures() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("real-repair");
    std::fs::create_dir_all(&dir).unwrap();
    for path in corpus().into_iter().filter(|p| rounded_seams(p)) {
        let p = path.to_str().unwrap();
        let out = dir.join(path.file_name().unwrap());
        let out = out.with_extension("obj");
        let v = json(
            &shardkit(&["repair", p, "-o", out.to_str().unwrap(), "--json"]),
            p,
        );
        assert_eq!(v["holes_closed"], 0, "{p}: {v}");
        assert!(v["points_welded"].as_u64().unwrap() > 0, "{p}: {v}");
        assert_eq!(v["result"]["closed"], true, "{p}: {v}");
        let o = shardkit(&[
            "fracture",
            out.to_str().unwrap(),
            "--no-weld",
            "--pieces",
            "8",
            "-o",
            dir.join("pieces.glb").to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{p}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let f = shardkit(&[
            "fracture",
            p,
            "--repair",
            "--method",
            "voronoi",
            "-o",
            dir.join("v.glb").to_str().unwrap(),
        ]);
        assert!(
            f.status.success(),
            "{p}: {}",
            String::from_utf8_lossy(&f.stderr)
        );
    }
}
