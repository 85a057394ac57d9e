//! Determinism golden of the physics: the `state_hash` of a named scene's final state
//! against `tests/goldens/physics.json`, with Rapier's cross-platform determinism
//! (`--features enhanced-determinism`: Rapier, parry and glam on `libm` and scalar
//! math; the core's own transcendentals go through `shardkit`'s `math.rs` always).
//!
//! The same value must come from the wasm32 build (the wasm binding of the world is to
//! check it in Node) and from a run with the `parallel` feature (fracture on threads).
//! `DestructionWorld::state_hash` is FNV-1a/64 over, for each object in id order: its id,
//! its kind, its piece count, then the bits of its body's translation (3 × f32), rotation
//! quaternion (4 × f32, x y z w), linear and angular velocity (3 × f32 each), each value
//! fed as a little-endian u64.
//!
//! Regenerate after a deliberate change of the physics or the fracture:
//! `SHARDKIT_BLESS=1 cargo test -p shardkit-rapier --features enhanced-determinism --test goldens`.

use serde_json::{json, Value};
use shardkit_rapier::run_scene;
use std::path::PathBuf;

/// The scene, its length and its seed: a bunny dropped 3 m breaks into 32 Voronoi cells at
/// the contact, which scatter and come to rest over the floor.
const SCENE: &str = "bunny-drop";
const STEPS: u64 = 240;
const SEED: u64 = 7;

fn golden_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/goldens/physics.json")
}

#[test]
fn physics_scene_hash_is_deterministic() {
    let a = run_scene(SCENE, STEPS, SEED).unwrap();
    let b = run_scene(SCENE, STEPS, SEED).unwrap();
    assert_eq!(a.hash, b.hash, "two runs in one process differ");
    let fractures: usize = a.steps.iter().map(|s| s.report.fractures.len()).sum();
    assert!(fractures >= 1, "the scene must break: {fractures}");
    let other = run_scene(SCENE, STEPS, SEED + 1).unwrap();
    assert_ne!(a.hash, other.hash, "the hash does not see the seed");
}

#[cfg(feature = "enhanced-determinism")]
#[test]
fn physics_scene_hash_matches_the_golden() {
    let run = run_scene(SCENE, STEPS, SEED).unwrap();
    let hash = format!("{:016x}", run.hash);
    let path = golden_path();
    if std::env::var_os("SHARDKIT_BLESS").is_some() {
        let doc = json!({
            "about": "DestructionWorld::state_hash after run_scene(scene, steps, seed), with the \
                      enhanced-determinism feature; written by SHARDKIT_BLESS=1 cargo test -p \
                      shardkit-rapier --features enhanced-determinism --test goldens",
            "scene": SCENE, "steps": STEPS, "seed": SEED, "hash": hash,
        });
        std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap() + "\n").unwrap();
        eprintln!("wrote {}: {hash}", path.display());
        return;
    }
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(doc["scene"], SCENE);
    assert_eq!(doc["steps"], STEPS);
    assert_eq!(doc["seed"], SEED);
    assert_eq!(doc["hash"], hash, "the physics golden changed");
}
