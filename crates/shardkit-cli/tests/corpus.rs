//! The bad-input corpus (`corpus/`, made by `scripts/make-corpus.py`) through the library
//! and through the `shardkit` binary: every file gives its expected outcome from
//! `corpus/expected.json`, a typed error whose message says what is wrong or a checked
//! result, and never a panic, an abort or a hang (each file has a time limit).
//!
//! Library: `read_scene`; `Solid::new` of each object; planar and Voronoi fracture of
//! each solid, whose fragments must be closed, non-degenerate, of finite mass and add up
//! to the input's volume; `repair_mesh`, then the same. CLI: `validate`, `fracture` and
//! `fracture --repair`, whose exit status (0 or 1, never 101 or a signal) and message
//! follow from the library's expected outcome, and whose written fragments are read back
//! and checked.

use serde_json::Value;
use shardkit::{
    check_closed, check_degenerate, fracture, volume, Method, PlanarOptions, RepairOptions, Sites,
    Solid, VoronoiOptions,
};
use shardkit_io::{read_scene, repair_mesh};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Most seconds one file may take through the library, or one CLI command.
const TIME_LIMIT: Duration = Duration::from_secs(30);

fn corpus_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../corpus")
}

fn expected() -> Vec<Value> {
    let text = std::fs::read_to_string(corpus_dir().join("expected.json"))
        .expect("corpus/expected.json (run scripts/make-corpus.py)");
    let doc: Value = serde_json::from_str(&text).unwrap();
    doc["files"].as_array().unwrap().clone()
}

/// What one step of the library path gave: `Ok` or the error's message.
type Step = Result<(), String>;

#[derive(Debug, Default)]
struct LibraryOutcome {
    read: Option<Step>,
    solid: Option<Step>,
    planar: Option<Step>,
    voronoi: Option<Step>,
    repair: Option<Step>,
}

/// Checks fragments as every consumer relies on: closed, no degenerate triangle, finite
/// mass properties, volumes adding up to the input's.
fn check_fragments(solid: &Solid, frags: &[shardkit::Fragment]) -> Step {
    if frags.is_empty() {
        return Err("no fragments".into());
    }
    let mut total = 0.0;
    for (i, f) in frags.iter().enumerate() {
        check_closed(f.mesh()).map_err(|e| format!("fragment {i}: {e}"))?;
        check_degenerate(f.mesh()).map_err(|e| format!("fragment {i}: {e}"))?;
        let m = &f.mass;
        let finite = m.volume.is_finite()
            && m.centroid.iter().all(|c| c.is_finite())
            && m.inertia.iter().flatten().all(|c| c.is_finite());
        if !finite {
            return Err(format!("fragment {i}: mass properties not finite: {m:?}"));
        }
        total += m.volume;
    }
    let v = volume(solid.mesh());
    if (total - v).abs() > 1e-4 * v.abs() {
        return Err(format!("fragment volumes add up to {total}, not {v}"));
    }
    Ok(())
}

fn planar() -> Method {
    Method::Planar(PlanarOptions {
        pieces: 4,
        seed: 0,
        ..Default::default()
    })
}

fn voronoi() -> Method {
    Method::Voronoi(VoronoiOptions {
        sites: Sites::Uniform { count: 4 },
        seed: 0,
        ..Default::default()
    })
}

fn fracture_checked(solid: &Solid, methods: &[Method]) -> Step {
    for m in methods {
        let frags = fracture(solid, m).map_err(|e| e.to_string())?;
        check_fragments(solid, &frags)?;
    }
    Ok(())
}

fn library(path: &Path) -> LibraryOutcome {
    let mut out = LibraryOutcome::default();
    let scene = match read_scene(path) {
        Ok(s) => s,
        Err(e) => {
            out.read = Some(Err(e.to_string()));
            return out;
        }
    };
    out.read = Some(Ok(()));
    // Every object: the first error of any object is the file's.
    let mut solid: Step = Ok(());
    let mut by_planes: Step = Ok(());
    let mut by_cells: Step = Ok(());
    let mut repair: Step = Ok(());
    for o in &scene.objects {
        match Solid::new(o.mesh.clone()) {
            Ok(s) => {
                if by_planes.is_ok() {
                    by_planes = fracture_checked(&s, &[planar()]);
                }
                if by_cells.is_ok() {
                    by_cells = fracture_checked(&s, &[voronoi()]);
                }
            }
            Err(e) => {
                if solid.is_ok() {
                    solid = Err(e.to_string());
                }
            }
        }
        if repair.is_ok() {
            repair = repair_mesh(&o.mesh, &RepairOptions::default())
                .map_err(|e| e.to_string())
                .and_then(|(m, _)| Solid::new(m).map_err(|e| e.to_string()))
                .and_then(|s| fracture_checked(&s, &[planar()]));
        }
    }
    out.planar = solid.is_ok().then_some(by_planes);
    out.voronoi = solid.is_ok().then_some(by_cells);
    out.solid = Some(solid);
    out.repair = Some(repair);
    out
}

/// Whether `got` is what `want` ("ok" or `{"error": substring}`) says.
fn matches(want: &Value, got: &Step) -> bool {
    match (want.as_str(), got) {
        (Some("ok"), Ok(())) => true,
        (None, Err(message)) => message.contains(want["error"].as_str().unwrap_or("\u{0}")),
        _ => false,
    }
}

/// "ok", "error" or "-" (not reached), for the summary table.
fn brief(s: &Option<Step>) -> &'static str {
    match s {
        Some(Ok(())) => "ok",
        Some(Err(_)) => "error",
        None => "-",
    }
}

#[test]
fn corpus_through_the_library() {
    let dir = corpus_dir();
    let mut failures = Vec::new();
    let mut summary = Vec::new();
    for e in expected() {
        let file = e["file"].as_str().unwrap().to_string();
        let path = dir.join(&file);
        let (tx, rx) = mpsc::channel();
        let start = Instant::now();
        let worker = std::thread::spawn(move || {
            let outcome = library(&path);
            let _ = tx.send(outcome);
        });
        let outcome = match rx.recv_timeout(TIME_LIMIT) {
            Ok(o) => o,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                failures.push(format!("{file}: no result within {TIME_LIMIT:?} (a hang)"));
                continue; // the thread is left behind; the test fails anyway
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let why = worker.join().err().map(|p| {
                    p.downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default()
                });
                failures.push(format!("{file}: PANIC: {why:?}"));
                continue;
            }
        };
        let ms = start.elapsed().as_secs_f64() * 1e3;
        for (field, got) in [
            ("read", &outcome.read),
            ("solid", &outcome.solid),
            ("planar", &outcome.planar),
            ("voronoi", &outcome.voronoi),
            ("repair", &outcome.repair),
        ] {
            match (e.get(field), got) {
                (None, None) => {}
                (Some(want), Some(got)) if matches(want, got) => {}
                (want, got) => failures.push(format!(
                    "{file}: {field}: expected {}, got {got:?}",
                    want.map_or("nothing".into(), |w| w.to_string())
                )),
            }
        }
        summary.push(format!(
            "{file:28} {ms:8.1} ms  read {} solid {} planar {} voronoi {} repair {}",
            brief(&outcome.read),
            brief(&outcome.solid),
            brief(&outcome.planar),
            brief(&outcome.voronoi),
            brief(&outcome.repair),
        ));
    }
    eprintln!("{}", summary.join("\n"));
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// Runs the CLI with a time limit: its exit status (`None` for a signal), stdout and
/// stderr.
fn cli(args: &[&str]) -> Result<(Option<i32>, String, String), String> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shardkit"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    loop {
        if let Some(_status) = child.try_wait().map_err(|e| e.to_string())? {
            let out = child.wait_with_output().map_err(|e| e.to_string())?;
            return Ok((
                out.status.code(),
                String::from_utf8_lossy(&out.stdout).into_owned(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            ));
        }
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("no exit within {TIME_LIMIT:?} (a hang)"));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The first error of the library path, as the CLI's `fracture` reports it.
fn first_error<'a>(e: &'a Value, fields: &[&str]) -> Option<&'a str> {
    fields
        .iter()
        .filter_map(|f| e.get(*f))
        .find_map(|v| v.get("error").and_then(Value::as_str))
}

/// Reads the CLI's OBJ output back: every piece closed and non-degenerate.
fn check_written(path: &Path) -> Result<usize, String> {
    let scene = read_scene(path).map_err(|e| e.to_string())?;
    for o in &scene.objects {
        check_closed(&o.mesh).map_err(|e| format!("{}: {e}", o.name))?;
        check_degenerate(&o.mesh).map_err(|e| format!("{}: {e}", o.name))?;
    }
    Ok(scene.objects.len())
}

#[test]
fn corpus_through_the_cli() {
    let dir = corpus_dir();
    let tmp = std::env::temp_dir().join(format!("shardkit-corpus-cli-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    let mut runs = 0;
    for e in expected() {
        let file = e["file"].as_str().unwrap();
        let input = dir.join(file);
        let input = input.to_str().unwrap();
        let read_ok = e["read"] == "ok";
        let fracture_ok = read_ok && e["solid"] == "ok" && e["planar"] == "ok";
        let repair_ok = read_ok && e["repair"] == "ok";
        let out = tmp.join(format!("{file}.pieces.obj"));
        let out = out.to_str().unwrap();
        let commands: [(Vec<&str>, bool, Option<&str>); 3] = [
            (vec!["validate", input], read_ok, first_error(&e, &["read"])),
            (
                vec!["fracture", input, "-o", out, "--pieces", "4"],
                fracture_ok,
                first_error(&e, &["read", "solid", "planar"]),
            ),
            (
                vec!["fracture", input, "--repair", "-o", out, "--pieces", "4"],
                repair_ok,
                first_error(&e, &["read", "repair"]),
            ),
        ];
        for (args, ok, message) in commands {
            runs += 1;
            let _ = std::fs::remove_file(out);
            let what = format!("{file}: shardkit {}", args[0])
                + if args.contains(&"--repair") {
                    " --repair"
                } else {
                    ""
                };
            match cli(&args) {
                Err(why) => failures.push(format!("{what}: {why}")),
                Ok((code, _stdout, stderr)) => {
                    let want = if ok { 0 } else { 1 };
                    if code != Some(want) {
                        failures.push(format!(
                            "{what}: exit {code:?}, expected {want}{}; stderr: {stderr}",
                            if code == Some(101) { " (a PANIC)" } else { "" }
                        ));
                        continue;
                    }
                    if ok && args[0] == "fracture" {
                        match check_written(Path::new(out)) {
                            Ok(n) if n >= 2 => {}
                            Ok(n) => failures.push(format!("{what}: wrote {n} piece(s)")),
                            Err(why) => failures.push(format!("{what}: output: {why}")),
                        }
                    }
                    if !ok {
                        let m = message.unwrap_or("");
                        if !stderr.starts_with("shardkit: error: ") || !stderr.contains(m) {
                            failures.push(format!("{what}: stderr {stderr:?} lacks {m:?}"));
                        }
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    eprintln!("{runs} CLI runs over the corpus");
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}
