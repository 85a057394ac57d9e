//! `scene-bench`: frame times of the destruction world (prints numbers; never a pass or
//! fail on speed).
//!
//! 1. Every named scene: the median and worst Rapier step, the worst fracture frame, the
//!    most fragments and the final-state hash; then the same scene with fracture jobs
//!    (`fracture_delay` 2), stepped in real time (one step per 1/60 s, as a game does),
//!    with its worst frame, waits for jobs included. Then `bunny-large-drop`: the
//!    278k-triangle bunny of ../shared/meshes dropped onto the floor, breaking into 100
//!    Voronoi pieces, with jobs off and on.
//! 2. Steps with 400 fragments awake: the stress scene, and a crate broken into 400 pieces
//!    piling up on the floor, with fragments colliding with each other and without.
//! 3. The frame in which a bunny breaks into 100 pieces, colliders included (the
//!    thesis's measure), on bunny-small and bunny-large from ../shared/meshes (skipped
//!    with a message where absent) and on the built-in bunny.
//! 4. The stress solver on 1,000 bonded cubes with 4,000 bonds, beside Blast's
//!    (`blast-stress-solver`) on the same structure and loads.
//!
//! `cargo run --release -p shardkit-bench --bin scene-bench [-- --steps N --repeat R
//! --hull-points P --only scenes|awake|large|fracture|stress]`

use shardkit::{Mesh, Solid};
use shardkit_bench::load_obj;
use shardkit_rapier::{
    run_scene, scene_with_delay, Breakage, Budgets, ColliderKind, Debris, DestructionWorld,
    Material, Motion, StepReport, WorldOptions, SCENE_NAMES,
};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `x` ms, or a dash where there was nothing to measure (NaN).
fn ms_or_dash(x: f64) -> String {
    if x.is_nan() {
        "—".to_string()
    } else {
        format!("{x:.1} ms")
    }
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NAN, f64::max)
}

/// `mesh` scaled to `height` with its feet at y = 0 and its middle on the y axis.
fn stand(mesh: &Mesh, height: f32) -> Result<Solid, String> {
    let (lo, hi) = mesh.bounds();
    let s = height / (hi[1] - lo[1]);
    let c = [(lo[0] + hi[0]) * 0.5, lo[1], (lo[2] + hi[2]) * 0.5];
    let m = mesh
        .map_positions(|p| [(p[0] - c[0]) * s, (p[1] - c[1]) * s, (p[2] - c[2]) * s])
        .map_err(|e| e.to_string())?;
    Solid::new(m).map_err(|e| e.to_string())
}

/// One fracture frame: a fresh world with a floor and `solid` on it, broken at its
/// centre of mass into `breakage`; returns (frame, physics, fracture, colliders) ms and
/// the fragments made (tiny ones merged into a sibling's body included).
fn fracture_frame(
    solid: &Solid,
    breakage: &Breakage,
    collider: ColliderKind,
) -> Result<(f64, f64, f64, f64, usize), String> {
    let options = WorldOptions {
        budgets: Budgets {
            max_fragments: 1000,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut w = DestructionWorld::new(options).map_err(|e| e.to_string())?;
    w.add_static_box([0.0, -0.5, 0.0], [20.0, 0.5, 20.0])
        .map_err(|e| e.to_string())?;
    let material = Material {
        density: 1000.0,
        strength: 1e9,
        breakage: breakage.clone(),
        collider,
        ..Default::default()
    };
    let id = w
        .add_destructible(
            solid.clone(),
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            Motion::Dynamic,
            material,
        )
        .map_err(|e| e.to_string())?;
    // Settle contacts first, so the frame measured is an ordinary one plus the fracture.
    for _ in 0..3 {
        w.step();
    }
    let c = w.object(id).ok_or("object gone")?.center_of_mass;
    w.break_at(id, c, [0.0, 0.0, 0.0])
        .map_err(|e| e.to_string())?;
    let r = w.step();
    let f = r.fractures.first().ok_or("no fracture happened")?;
    Ok((
        r.physics_ms + r.fracture_ms,
        r.physics_ms,
        f.fracture_ms,
        f.collider_ms,
        f.fragments.len() + f.tiny,
    ))
}

/// Steps `step` `steps` times in real time, one step per `dt` seconds (sleeping out the
/// rest of each frame, as a game at a fixed rate does), so that fracture jobs run beside
/// the steps as they would in a game; returns every step's report.
fn paced(steps: u64, dt: f64, mut step: impl FnMut() -> StepReport) -> Vec<StepReport> {
    let start = std::time::Instant::now();
    let mut out = Vec::with_capacity(steps as usize);
    for k in 1..=steps {
        out.push(step());
        let due = std::time::Duration::from_secs_f64(dt * k as f64);
        if let Some(rest) = due.checked_sub(start.elapsed()) {
            std::thread::sleep(rest);
        }
    }
    out
}

/// The worst `frame_ms`, the worst of the steps with a fracture or a swap, and the
/// total wait for jobs, over `reports`.
fn frames_of(reports: &[StepReport]) -> (f64, f64, f64) {
    let all: Vec<f64> = reports.iter().map(|r| r.frame_ms).collect();
    let breaking: Vec<f64> = reports
        .iter()
        .filter(|r| !r.fractures.is_empty() || !r.jobs_started.is_empty())
        .map(|r| r.frame_ms)
        .collect();
    (
        max(&all),
        max(&breaking),
        reports.iter().map(|r| r.wait_ms).sum(),
    )
}

/// `bunny-large-drop`: `solid` dropped 1 m onto the floor, breaking at the contact into
/// 100 Voronoi pieces, for `steps` steps (in real time when `delay` > 0); the reports.
fn bunny_drop(solid: &Solid, steps: u64, delay: u32) -> Result<Vec<StepReport>, String> {
    let options = WorldOptions {
        budgets: Budgets {
            max_fragments: 1000,
            ..Default::default()
        },
        fracture_delay: delay,
        ..Default::default()
    };
    let dt = options.dt as f64;
    let mut w = DestructionWorld::new(options).map_err(|e| e.to_string())?;
    w.add_static_box([0.0, -0.5, 0.0], [20.0, 0.5, 20.0])
        .map_err(|e| e.to_string())?;
    let material = Material {
        density: 1000.0,
        strength: 50.0,
        breakage: Breakage::Voronoi {
            pieces: 100,
            radius: 0.5,
            falloff: 0.0,
        },
        ..Default::default()
    };
    w.add_destructible(
        solid.clone(),
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        Motion::Dynamic,
        material,
    )
    .map_err(|e| e.to_string())?;
    Ok(if delay == 0 {
        (0..steps).map(|_| w.step()).collect()
    } else {
        paced(steps, dt, || w.step())
    })
}

/// Physics ms of the steps with 380 or more fragments awake, after a 1 m crate breaks
/// into 400 pieces 1 m above the floor; and the most fragments awake.
fn pile_400(
    steps: u64,
    collider: ColliderKind,
    debris: Debris,
) -> Result<(Vec<f64>, usize), String> {
    let options = WorldOptions {
        budgets: Budgets {
            max_fragments: 1000,
            tiny: shardkit_rapier::TinyFragments::Keep,
            ..Default::default()
        },
        debris,
        ..Default::default()
    };
    let mut w = DestructionWorld::new(options).map_err(|e| e.to_string())?;
    w.add_static_box([0.0, -0.5, 0.0], [20.0, 0.5, 20.0])
        .map_err(|e| e.to_string())?;
    let cube = Solid::new(shardkit::builtin::cube(1.0)).map_err(|e| e.to_string())?;
    let material = Material {
        density: 1000.0,
        strength: 1e9,
        breakage: Breakage::Planar {
            pieces: 400,
            radius: 0.4,
            axes: [true; 3],
        },
        collider,
        ..Default::default()
    };
    let id = w
        .add_destructible(
            cube,
            [0.0, 1.5, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            Motion::Fixed,
            material,
        )
        .map_err(|e| e.to_string())?;
    w.break_at(id, [0.0, 1.5, 0.0], [0.0; 3])
        .map_err(|e| e.to_string())?;
    let mut busy = Vec::new();
    let mut most = 0;
    for _ in 0..steps {
        let r = w.step();
        most = most.max(r.active_fragments);
        if r.active_fragments >= 380 && r.fractures.is_empty() {
            busy.push(r.physics_ms);
        }
    }
    Ok((busy, most))
}

fn main() -> ExitCode {
    let mut steps = 300u64;
    let mut repeat = 5usize;
    let mut hull_points = match Material::default().collider {
        ColliderKind::Hull { max_points } | ColliderKind::ContainingHull { max_points } => {
            max_points as u64
        }
        ColliderKind::Decomposition(_) => 64,
    };
    let mut only: Option<String> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let text = args.next();
        let v = text.as_deref().and_then(|v| v.parse::<u64>().ok());
        match (a.as_str(), v) {
            ("--steps", Some(v)) if v > 0 => steps = v,
            ("--repeat", Some(v)) if v > 0 => repeat = v as usize,
            ("--hull-points", Some(v)) if v >= 4 => hull_points = v,
            ("--only", _) if text.as_deref().is_some_and(|t| SECTIONS.contains(&t)) => only = text,
            _ => {
                eprintln!(
                    "usage: scene-bench [--steps N] [--repeat R] [--hull-points P] [--only {}]",
                    SECTIONS.join("|")
                );
                return ExitCode::from(2);
            }
        }
    }
    let run = |section: &str| only.as_deref().is_none_or(|o| o == section);
    println!(
        "threads: {} (RAYON_NUM_THREADS to change)",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    let mut failed = false;
    let mut section = |name: &str, result: Result<(), String>| {
        if let Err(e) = result {
            if !e.is_empty() {
                eprintln!("{name}: {e}");
            }
            failed = true;
        }
    };
    if run("scenes") {
        section("scenes", named_scenes(steps));
    }
    if run("awake") {
        section("awake", awake(steps, hull_points as usize));
    }
    if run("large") {
        section("large", bunny_large_drop());
    }
    if run("fracture") {
        section("fracture", fracture_frames(repeat, hull_points as usize));
    }
    if run("stress") {
        section("stress", stress(steps));
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// The sections `--only` picks.
const SECTIONS: [&str; 5] = ["scenes", "awake", "large", "fracture", "stress"];

/// Section 1: every named scene, jobs off and on.
fn named_scenes(steps: u64) -> Result<(), String> {
    println!("\n## Named scenes, {steps} steps of 1/60 s\n");
    println!(
        "Jobs off: the fracture is done in the step of the hit. Jobs on: `fracture_delay` 2, \
              fragments 2 steps after the hit, the scene stepped in real time; worst frame is the \
              most any step held the thread (`frame_ms`: physics, swaps, waits for jobs).\n"
    );
    println!("| scene | median step | worst step | worst fracture frame, jobs off | worst frame, jobs on | worst hit or swap frame, jobs on | waits, jobs on | fractures | most fragments | final hash (jobs off) |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for name in SCENE_NAMES {
        let run = match run_scene(name, steps, 1) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{name}: {e}");
                return Err(String::new());
            }
        };
        let mut phys: Vec<f64> = run.steps.iter().map(|s| s.report.physics_ms).collect();
        let frames: Vec<f64> = run
            .steps
            .iter()
            .filter(|s| !s.report.fractures.is_empty())
            .map(|s| s.report.physics_ms + s.report.fracture_ms)
            .collect();
        let fractures: usize = run.steps.iter().map(|s| s.report.fractures.len()).sum();
        let most = run
            .steps
            .iter()
            .map(|s| s.report.fragments)
            .max()
            .unwrap_or(0);
        let worst = max(&phys);
        let jobs = match scene_with_delay(name, 1, 2) {
            Ok(mut s) => paced(steps, 1.0 / 60.0, || s.step()),
            Err(e) => {
                eprintln!("{name}: {e}");
                return Err(String::new());
            }
        };
        let (worst_on, breaking_on, waits) = frames_of(&jobs);
        println!(
            "| {name} | {:.2} ms | {:.2} ms | {} | {worst_on:.1} ms | {} | {waits:.1} ms | {fractures} | {most} | {:016x} |",
            median(&mut phys),
            worst,
            ms_or_dash(max(&frames)),
            ms_or_dash(breaking_on),
            run.hash
        );
    }
    structure_scenes(steps)
}

/// The structure scenes' bonds and stress solves (part of section 1).
fn structure_scenes(steps: u64) -> Result<(), String> {
    println!("\nStructure scenes (jobs off): bonds that hold after the first step and at the end, bonds broken, islands with a body at the end, the stress solves' milliseconds per step (mean and worst) and the largest residual of a solve.\n");
    println!("| scene | bonds after step 1 | bonds at the end | broken | islands | stress ms mean | stress ms worst | worst residual |");
    println!("|---|---|---|---|---|---|---|---|");
    for name in SCENE_NAMES {
        let run = run_scene(name, steps, 1).map_err(|e| format!("{name}: {e}"))?;
        let (Some(first), Some(last)) = (run.steps.first(), run.steps.last()) else {
            continue;
        };
        if first.report.bonds == 0 && last.report.bonds_broken == 0 {
            continue;
        }
        let stress: Vec<f64> = run.steps.iter().map(|s| s.report.stress_ms).collect();
        let residual = run
            .steps
            .iter()
            .map(|s| s.report.residual)
            .fold(0.0, f64::max);
        println!(
            "| {name} | {} | {} | {} | {} | {:.3} | {:.3} | {residual:.1e} |",
            first.report.bonds,
            last.report.bonds,
            last.report.bonds_broken,
            last.report.islands,
            stress.iter().sum::<f64>() / stress.len() as f64,
            max(&stress),
        );
    }
    Ok(())
}

/// Section 2: steps with about 400 fragments awake.
fn awake(steps: u64, hull_points: usize) -> Result<(), String> {
    println!("\n## Steps with about 400 fragments awake\n");
    // The stress scene makes 400; a 400-piece pile is the other case.
    match run_scene("stress", steps.max(240), 1) {
        Ok(run) => {
            let mut busy: Vec<f64> = run
                .steps
                .iter()
                .filter(|s| s.report.active_fragments >= 380 && s.report.fractures.is_empty())
                .map(|s| s.report.physics_ms)
                .collect();
            let most = run
                .steps
                .iter()
                .map(|s| s.report.active_fragments)
                .max()
                .unwrap_or(0);
            println!(
                "stress: {} steps with >= 380 awake (most {most}): median {:.2} ms, worst {:.2} ms",
                busy.len(),
                median(&mut busy),
                max(&busy)
            );
        }
        Err(e) => eprintln!("stress: {e}"),
    }

    // A 1 m crate broken into 400 pieces above the floor: the pieces fall and pile up.
    let collider = ColliderKind::Hull {
        max_points: hull_points,
    };
    println!("fragment colliders: hulls of at most {hull_points} points");
    for (what, debris) in [
        ("debris against debris", Debris::default()),
        (
            "debris against the world only",
            Debris {
                collide_with_each_other: false,
            },
        ),
    ] {
        let (mut busy, most) = pile_400(steps.clamp(60, 240), collider, debris)?;
        println!(
            "pile-400, {what}: {} steps with >= 380 awake (most {most}): median {:.2} ms, worst {:.2} ms",
            busy.len(),
            median(&mut busy),
            max(&busy)
        );
    }

    Ok(())
}

/// Section 1's last scene: `bunny-large-drop`, jobs off and on.
fn bunny_large_drop() -> Result<(), String> {
    println!("\n## bunny-large-drop: the 278k-triangle bunny falls 1 m and breaks into 100 Voronoi pieces\n");
    let large =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/meshes/bunny-large.obj");
    if large.is_file() {
        let solid = match load_obj(&large).and_then(|m| stand(&m, 0.5)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("bunny-large-drop: {e}");
                return Err(String::new());
            }
        };
        println!("| jobs | worst frame | worst hit or swap frame | waits | fractures | hit at step | fragments at step |");
        println!("|---|---|---|---|---|---|---|");
        for delay in [0u32, 3] {
            match bunny_drop(&solid, 90, delay) {
                Ok(reports) => {
                    let (worst, breaking, waits) = frames_of(&reports);
                    let hit = reports
                        .iter()
                        .find(|r| !r.jobs_started.is_empty() || !r.fractures.is_empty())
                        .map_or("—".into(), |r| r.step.to_string());
                    let swap = reports
                        .iter()
                        .find(|r| !r.fractures.is_empty())
                        .map_or("—".into(), |r| r.step.to_string());
                    let n: usize = reports.iter().map(|r| r.fractures.len()).sum();
                    println!(
                        "| {} | {worst:.1} ms | {breaking:.1} ms | {waits:.1} ms | {n} | {hit} | {swap} |",
                        if delay == 0 { "off".to_string() } else { format!("on, delay {delay}, real time") }
                    );
                }
                Err(e) => {
                    eprintln!("bunny-large-drop: {e}");
                    return Err(String::new());
                }
            }
        }
    } else {
        println!("SKIP bunny-large-drop: {} absent", large.display());
    }

    Ok(())
}

/// Section 3: the frame in which a bunny breaks into 100 pieces.
fn fracture_frames(repeat: usize, hull_points: usize) -> Result<(), String> {
    let collider = ColliderKind::Hull {
        max_points: hull_points,
    };
    println!("\n## The fracture frame: a bunny into 100 pieces, colliders included (median of {repeat})\n");
    println!("| mesh | triangles | method | frame | physics | fracture | colliders | fragments |");
    println!("|---|---|---|---|---|---|---|---|");
    let shared = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/meshes");
    let mut meshes: Vec<(String, Mesh)> =
        vec![("builtin bunny".into(), shardkit::builtin::bunny())];
    for name in ["bunny-small", "bunny-large"] {
        let p: PathBuf = shared.join(format!("{name}.obj"));
        if !Path::new(&p).is_file() {
            println!("SKIP {name}: {} absent", p.display());
            continue;
        }
        match load_obj(&p) {
            Ok(m) => meshes.push((name.to_string(), m)),
            Err(e) => {
                eprintln!("{e}");
                return Err(String::new());
            }
        }
    }
    for (name, mesh) in &meshes {
        let solid = match stand(mesh, 0.5) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{name}: {e}");
                return Err(String::new());
            }
        };
        for (method, breakage) in [
            (
                "planar",
                Breakage::Planar {
                    pieces: 100,
                    radius: 0.1,
                    axes: [true; 3],
                },
            ),
            (
                "voronoi",
                Breakage::Voronoi {
                    pieces: 100,
                    radius: 0.5,
                    falloff: 0.0,
                },
            ),
        ] {
            let mut rows = Vec::new();
            for _ in 0..repeat {
                match fracture_frame(&solid, &breakage, collider) {
                    Ok(r) => rows.push(r),
                    Err(e) => {
                        eprintln!("{name} {method}: {e}");
                        return Err(String::new());
                    }
                }
            }
            let col = |f: fn(&(f64, f64, f64, f64, usize)) -> f64| {
                let mut v: Vec<f64> = rows.iter().map(f).collect();
                median(&mut v)
            };
            println!(
                "| {name} | {} | {method} | {:.1} ms | {:.2} ms | {:.1} ms | {:.1} ms | {} |",
                solid.mesh().triangle_count(),
                col(|r| r.0),
                col(|r| r.1),
                col(|r| r.2),
                col(|r| r.3),
                rows[0].4
            );
        }
    }
    Ok(())
}

/// Section 5: the stress solver on 1,000 bonded cubes with 4,000 bonds, beside Blast's
/// on the same structure and loads, in one run: time per step (warm-started, 25
/// iterations at most, as a game runs them), the force imbalance left, and whether the
/// same bonds are the most stressed as in the converged answer.
fn stress(steps: u64) -> Result<(), String> {
    use blast_stress_solver::StressImpulse;
    use shardkit::{force_imbalance, StressSettings, StressSolver, SupportGraph};
    use shardkit_bench::stress::{
        blast_impulses, blast_processor, blast_solve, blast_velocities, lattice, loads,
    };
    let (nodes, bonds) = lattice(10, 10, 10, 4000);
    let graph = SupportGraph::new(nodes.len(), bonds.clone()).map_err(|e| e.to_string())?;
    let settings = |max_iterations| StressSettings {
        max_iterations,
        tolerance: 0.0,
        // Blast's formulation, so that both solve the same problem.
        area_weighted: false,
        max_breaks: 0,
        wear_residual: f64::INFINITY,
    };
    let make = |max_iterations| {
        StressSolver::new(
            graph.clone(),
            nodes.clone(),
            shardkit::StressMaterial::CONCRETE,
            settings(max_iterations),
        )
        .map_err(|e| e.to_string())
    };
    // Each step pushes a different top cube sideways, as impacts would.
    let top = nodes.len() - 100;
    let step_loads = |s: u64| loads(&nodes, top + (s as usize * 37) % 100, [2e6, 0.0, 5e5]);
    // Both solvers, ours at `budget` and Blast's at `blast_budget` iterations, stepped in
    // turn so that both see the same machine.
    let run_pair = |budget: u32, blast_budget: u32| -> Result<Run, String> {
        let mut ours = make(budget)?;
        let mut blast = blast_processor(&nodes, &bonds)?;
        let mut impulses = vec![StressImpulse::default(); bonds.len()];
        let mut out = Run::default();
        for s in 0..steps {
            let load = step_loads(s);
            let velocities = blast_velocities(&nodes, &load);
            let t = std::time::Instant::now();
            ours.solve(&load).map_err(|e| e.to_string())?;
            out.ours_ms.push(t.elapsed().as_secs_f64() * 1e3);
            let t = std::time::Instant::now();
            blast_solve(&mut blast, &mut impulses, &velocities, blast_budget, s > 0);
            out.blast_ms.push(t.elapsed().as_secs_f64() * 1e3);
            out.ours_err
                .push(force_imbalance(&graph, &nodes, ours.impulses(), &load));
            let theirs = blast_impulses(&impulses);
            out.blast_err
                .push(force_imbalance(&graph, &nodes, &theirs, &load));
        }
        out.ours_stress = ours.stresses().to_vec();
        out.blast_stress = ours.stresses_of(&blast_impulses(&impulses));
        Ok(out)
    };
    let runs = [25, 12, 10, 8].map(|budget| (budget, run_pair(budget, budget)));
    // The converged answer for the last step's loads, and the 5% most stressed bonds in it.
    let last = step_loads(steps - 1);
    let mut exact = make(5000)?;
    exact.solve(&last).map_err(|e| e.to_string())?;
    let worst = |stresses: &[shardkit::BondStress]| {
        let mut order: Vec<(f64, usize)> = stresses
            .iter()
            .enumerate()
            .map(|(b, s)| (s.compression.max(s.tension).max(s.shear), b))
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let mut top: Vec<usize> = order[..order.len() / 20].iter().map(|o| o.1).collect();
        top.sort_unstable();
        top
    };
    let reference = worst(exact.stresses());
    let same = |set: &[usize]| {
        set.iter()
            .filter(|b| reference.binary_search(b).is_ok())
            .count()
    };
    println!(
        "\n## Stress solver: 1,000 cubes, {} bonds, {steps} steps\n",
        bonds.len()
    );
    println!(
        "Gravity and a 2 MN push on a different top cube each step; each solver warm-started \
         from its last step, at most the given iterations a step. Imbalance: the largest force \
         or torque left unbalanced at a node, over the largest load (0 is exact). Top 5%: of \
         the {} most stressed bonds of the converged answer, how many each solver's last step \
         also has among its top 5%. Blast: `blast-stress-solver` 0.4.1's `StressProcessor` \
         (SIMD: {}).\n",
        reference.len(),
        blast_stress_solver::StressProcessor::using_simd()
    );
    println!("| solver | iterations | median step | worst step | median imbalance | last imbalance | top 5% as converged |");
    println!("|---|---|---|---|---|---|---|");
    let mut ratios = Vec::new();
    // Per budget: the medians of shardkit's step, Blast's step, shardkit's imbalance and
    // Blast's imbalance.
    let mut medians: Vec<(u32, [f64; 4])> = Vec::new();
    for (budget, result) in runs {
        let mut r = result?;
        for (name, ms, err, stress) in [
            ("shardkit", &mut r.ours_ms, &r.ours_err, &r.ours_stress),
            ("Blast", &mut r.blast_ms, &r.blast_err, &r.blast_stress),
        ] {
            let mut e = err.clone();
            println!(
                "| {name} | {budget} | {:.3} ms | {:.3} ms | {:.1e} | {:.1e} | {} of {} |",
                median(ms),
                max(ms),
                median(&mut e),
                err.last().copied().unwrap_or(f64::NAN),
                same(&worst(stress)),
                reference.len()
            );
        }
        let m = [
            median(&mut r.ours_ms),
            median(&mut r.blast_ms),
            median(&mut r.ours_err),
            median(&mut r.blast_err),
        ];
        ratios.push(format!("{:.2}× at {budget} iterations", m[1] / m[0]));
        medians.push((budget, m));
    }
    println!(
        "\nBlast's median step over shardkit's: {}. An 8 MB memcpy here: {:.2} ms.",
        ratios.join(", "),
        memcpy_ms()
    );
    // To equal accuracy: Blast's largest budget against the smallest of ours that leaves
    // no more imbalance (its coarse space does more per iteration and needs fewer).
    let blast = medians.iter().max_by_key(|(b, _)| *b).copied();
    if let Some((most, [_, blast_ms, _, blast_err])) = blast {
        let ours = medians
            .iter()
            .filter(|(_, m)| m[2] <= blast_err)
            .min_by_key(|(b, _)| *b);
        match ours {
            Some((b, [ours_ms, _, ours_err, _])) => println!(
                "To Blast's imbalance at {most} iterations ({blast_err:.1e}), shardkit needs {b} \
                 ({ours_err:.1e}): {ours_ms:.3} ms against {blast_ms:.3} ms, {:.2}× Blast's speed.",
                blast_ms / ours_ms
            ),
            None => println!(
                "No budget of shardkit's here reaches Blast's imbalance at {most} iterations ({blast_err:.1e})."
            ),
        }
        // The same two budgets again, stepped in turn, so that the machine's drift between
        // the runs above (often ±30% here) does not enter the ratio.
        if let Some((b, _)) = ours {
            let mut r = run_pair(*b, most)?;
            let (o, t) = (median(&mut r.ours_ms), median(&mut r.blast_ms));
            println!(
                "The same budgets stepped in turn ({b} against {most} iterations): shardkit \
                 {o:.3} ms, Blast {t:.3} ms, {:.2}× Blast's speed; an 8 MB memcpy: {:.2} ms.",
                t / o,
                memcpy_ms()
            );
        }
    }
    Ok(())
}

/// One budget's steps of both solvers in the stress section.
#[derive(Default)]
struct Run {
    ours_ms: Vec<f64>,
    blast_ms: Vec<f64>,
    ours_err: Vec<f64>,
    blast_err: Vec<f64>,
    ours_stress: Vec<shardkit::BondStress>,
    blast_stress: Vec<shardkit::BondStress>,
}

/// Median time of 30 copies of 8 MB, for comparing machines.
fn memcpy_ms() -> f64 {
    let src = vec![1u8; 8 << 20];
    let mut dst = vec![0u8; 8 << 20];
    let mut times: Vec<f64> = (0..30)
        .map(|_| {
            let t = std::time::Instant::now();
            dst.copy_from_slice(std::hint::black_box(&src));
            std::hint::black_box(&dst);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    median(&mut times)
}
