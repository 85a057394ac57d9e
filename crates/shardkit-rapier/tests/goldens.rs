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

/// Each golden: its file in `tests/goldens`, the scene, its length and its seed.
/// `physics.json`: a bunny dropped 3 m breaks into 32 Voronoi cells at the contact, which
/// scatter and come to rest over the floor. `structure.json` (issue 15): the concrete span
/// of `bridge` (Voronoi pieces of seeded sites; `wall-collapse`'s bricks are laid the same
/// for every seed, so its hash would not see the seed) is struck and its bonds break by
/// impact and by load.
const GOLDENS: [(&str, &str, u64, u64); 2] = [
    ("physics.json", "bunny-drop", 240, 7),
    ("structure.json", "bridge", 120, 7),
];

fn golden_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/goldens")
        .join(file)
}

#[test]
fn physics_scene_hash_is_deterministic() {
    for (_, scene, steps, seed) in GOLDENS {
        let a = run_scene(scene, steps, seed).unwrap();
        let b = run_scene(scene, steps, seed).unwrap();
        assert_eq!(a.hash, b.hash, "{scene}: two runs in one process differ");
        let broke: usize = a
            .steps
            .iter()
            .map(|s| s.report.fractures.len() + s.report.splits.len())
            .sum();
        assert!(broke >= 1, "{scene}: the scene must break: {broke}");
        let other = run_scene(scene, steps, seed + 1).unwrap();
        assert_ne!(
            a.hash, other.hash,
            "{scene}: the hash does not see the seed"
        );
    }
}

#[cfg(feature = "enhanced-determinism")]
#[test]
fn physics_scene_hash_matches_the_golden() {
    for (file, scene, steps, seed) in GOLDENS {
        let run = run_scene(scene, steps, seed).unwrap();
        let hash = format!("{:016x}", run.hash);
        let path = golden_path(file);
        if std::env::var_os("SHARDKIT_BLESS").is_some() {
            let doc = json!({
                "about": "DestructionWorld::state_hash after run_scene(scene, steps, seed), with the \
                          enhanced-determinism feature; written by SHARDKIT_BLESS=1 cargo test -p \
                          shardkit-rapier --features enhanced-determinism --test goldens",
                "scene": scene, "steps": steps, "seed": seed, "hash": hash,
            });
            std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap() + "\n").unwrap();
            eprintln!("wrote {}: {hash}", path.display());
            continue;
        }
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(doc["scene"], scene);
        assert_eq!(doc["steps"], steps);
        assert_eq!(doc["seed"], seed);
        assert_eq!(doc["hash"], hash, "the {file} golden changed");
    }
}
