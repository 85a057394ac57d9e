//! `shardkit scene NAME --steps N [--seed S] [--fracture-delay D] [--json]`: runs a named
//! headless scene of `shardkit-rapier` and reports every step.

use serde_json::{json, Value};
use shardkit_rapier::{scene_with_delay, SCENE_NAMES};

/// Runs the scene and returns its report: one record per step (the milliseconds the step
/// held the thread, `frame_ms`, and those of physics, fracture and waits for fracture
/// jobs; counts of fractures, jobs, bodies, fragments, awake fragments, triangles; for
/// structures, the bonds that hold, those broken so far, the islands, the island splits,
/// the stress solve's milliseconds and its residual) and the final state's hash.
pub fn run_scene(name: &str, steps: u64, seed: u64, fracture_delay: u32) -> Result<Value, String> {
    let mut s = scene_with_delay(name, seed, fracture_delay)
        .map_err(|e| format!("scene '{name}': {e} (known: {})", SCENE_NAMES.join(", ")))?;
    let mut records = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        let r = s.step();
        records.push(json!({
            "step": r.step,
            "frame_ms": r.frame_ms,
            "physics_ms": r.physics_ms,
            "fracture_ms": r.fracture_ms,
            "wait_ms": r.wait_ms,
            "fractures": r.fractures.len(),
            "jobs_started": r.jobs_started.len(),
            "jobs_in_flight": r.jobs_in_flight,
            "queued": r.queued,
            "bodies": r.bodies,
            "fragments": r.fragments,
            "active_fragments": r.active_fragments,
            "triangles": r.triangles,
            "removed": r.removed,
            "bonds": r.bonds,
            "bonds_broken": r.bonds_broken,
            "islands": r.islands,
            "splits": r.splits.len(),
            "stress_ms": r.stress_ms,
            "residual": r.residual,
        }));
    }
    Ok(json!({
        "scene": name,
        "seed": seed,
        "fracture_delay": fracture_delay,
        "steps": records,
        "mass": s.world.total_mass(),
        "hash": format!("{:016x}", s.world.state_hash()),
    }))
}

/// The report as lines of text: a row every `every` steps and at every fracture, then
/// totals.
pub fn text(report: &Value, every: u64) -> Vec<String> {
    let mut out = vec![format!(
        "{:>6} {:>10} {:>11} {:>9} {:>7} {:>10} {:>7} {:>10} {:>7} {:>8} {:>10}",
        "step",
        "physics",
        "fracture",
        "broke",
        "bodies",
        "fragments",
        "awake",
        "triangles",
        "bonds",
        "islands",
        "stress"
    )];
    let steps = report["steps"].as_array().cloned().unwrap_or_default();
    let (mut phys, mut frac) = (0.0, 0.0);
    for r in &steps {
        let step = r["step"].as_u64().unwrap_or(0);
        phys += r["physics_ms"].as_f64().unwrap_or(0.0);
        frac += r["fracture_ms"].as_f64().unwrap_or(0.0);
        let broke = r["fractures"].as_u64().unwrap_or(0) + r["splits"].as_u64().unwrap_or(0);
        if step % every.max(1) == 0 || broke > 0 {
            out.push(format!(
                "{:>6} {:>7.2} ms {:>8.2} ms {:>9} {:>7} {:>10} {:>7} {:>10} {:>7} {:>8} {:>7.2} ms",
                step,
                r["physics_ms"].as_f64().unwrap_or(0.0),
                r["fracture_ms"].as_f64().unwrap_or(0.0),
                r["fractures"],
                r["bodies"],
                r["fragments"],
                r["active_fragments"],
                r["triangles"],
                r["bonds"],
                r["islands"],
                r["stress_ms"].as_f64().unwrap_or(0.0)
            ));
        }
    }
    out.push(format!(
        "{} steps: physics {phys:.1} ms, fracture {frac:.1} ms; final state {}",
        steps.len(),
        report["hash"].as_str().unwrap_or("")
    ));
    out
}
