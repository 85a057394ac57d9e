//! Determinism goldens: the [`fragments_hash`] of every built-in mesh broken by every
//! method with a fixed seed, against `tests/goldens/fragments.json`.
//!
//! The same file is read by the npm package's test `web/shardkit/test/goldens.test.mjs`,
//! which hashes `fracture()`'s output in Node (wasm32) and must find the same values:
//! the fragments are the same bits on native x86-64 and on wasm32. Here each case is also
//! run with `parallel` on and off (with the `parallel` feature, on several threads), and
//! both must give the golden.
//!
//! Each case's options are those the npm package builds from `{ fractureMethod,
//! fragmentCount, seed }` (crates/shardkit-wasm/src/options.rs): planar with the defaults
//! (cuts through each piece's centre, random normals, 8 attempts), Voronoi with uniform
//! sites, glass with `PatternOptions::with_sites(count)` at the centre of mass and a
//! radius of half the largest extent.
//!
//! To regenerate after a deliberate change of output (and say why in the commit):
//! `SHARDKIT_BLESS=1 cargo test -p shardkit --features parallel --test goldens`.

use serde_json::{json, Value};
use shardkit::{
    builtin, check_closed, check_degenerate, fracture, fragments_hash, mass_properties, volume,
    GlassOptions, GlassPattern, Method, PatternOptions, PlanarOptions, Sites, Solid,
    VoronoiOptions,
};
use std::path::PathBuf;

fn golden_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/goldens/fragments.json")
}

/// The method that the npm package's options `{ fractureMethod, fragmentCount, seed }`
/// give for `solid`.
fn method(solid: &Solid, name: &str, count: usize, seed: u64, parallel: bool) -> Method {
    match name {
        "planar" => Method::Planar(PlanarOptions {
            pieces: count,
            seed,
            parallel,
            ..Default::default()
        }),
        "voronoi" => Method::Voronoi(VoronoiOptions {
            sites: Sites::Uniform { count },
            seed,
            parallel,
            ..Default::default()
        }),
        "glass" => {
            let pattern = GlassPattern::radial(&PatternOptions {
                seed,
                ..PatternOptions::with_sites(count)
            })
            .unwrap();
            let (lo, hi) = solid.mesh().bounds();
            let size = (0..3)
                .map(|k| hi[k] as f64 - lo[k] as f64)
                .fold(0.0, f64::max);
            Method::Glass(
                pattern,
                GlassOptions {
                    impact: mass_properties(solid.mesh()).centroid,
                    radius: 0.5 * size,
                    parallel,
                    ..Default::default()
                },
            )
        }
        other => panic!("unknown method {other}"),
    }
}

/// The cases: every built-in mesh, every method.
fn cases() -> Vec<(&'static str, &'static str, usize, u64)> {
    let mut out = Vec::new();
    for &mesh in builtin::BUILTIN_NAMES {
        for (method, count) in [("planar", 12), ("voronoi", 12), ("glass", 24)] {
            out.push((mesh, method, count, 7));
        }
    }
    out
}

/// The hash of one case, serial and parallel alike; the fragments are checked too.
fn case_hash(mesh: &str, name: &str, count: usize, seed: u64) -> u64 {
    let solid = Solid::new(builtin::builtin(mesh).unwrap()).unwrap();
    let mut hashes = Vec::new();
    for parallel in [false, true] {
        let frags = fracture(&solid, &method(&solid, name, count, seed, parallel))
            .unwrap_or_else(|e| panic!("{mesh} {name}: {e}"));
        assert!(frags.len() >= 2, "{mesh} {name}: {} fragments", frags.len());
        let mut total = 0.0;
        for (i, f) in frags.iter().enumerate() {
            check_closed(f.mesh()).unwrap_or_else(|e| panic!("{mesh} {name} {i}: {e}"));
            check_degenerate(f.mesh()).unwrap_or_else(|e| panic!("{mesh} {name} {i}: {e}"));
            total += f.mass.volume;
        }
        let v = volume(solid.mesh());
        assert!(
            (total - v).abs() <= 1e-4 * v,
            "{mesh} {name}: volumes {total} vs {v}"
        );
        hashes.push(fragments_hash(&frags));
    }
    assert_eq!(
        hashes[0], hashes[1],
        "{mesh} {name}: serial and parallel runs differ"
    );
    hashes[0]
}

fn hex(h: u64) -> String {
    format!("{h:016x}")
}

#[test]
fn fragment_hashes_match_the_goldens() {
    let computed: Vec<_> = cases()
        .into_iter()
        .map(|(mesh, name, count, seed)| {
            (mesh, name, count, seed, case_hash(mesh, name, count, seed))
        })
        .collect();
    let path = golden_path();
    if std::env::var_os("SHARDKIT_BLESS").is_some() {
        let cases: Vec<Value> = computed
            .iter()
            .map(|&(mesh, name, count, seed, h)| {
                json!({ "mesh": mesh, "fractureMethod": name, "fragmentCount": count,
                        "seed": seed, "hash": hex(h) })
            })
            .collect();
        let doc = json!({
            "about": "fragments_hash (crates/shardkit/src/fragment_hash.rs) of fracture(builtin(mesh), \
                      { fractureMethod, fragmentCount, seed }); written by \
                      SHARDKIT_BLESS=1 cargo test -p shardkit --features parallel --test goldens; \
                      checked natively there and in wasm by web/shardkit/test/goldens.test.mjs",
            "cases": cases,
        });
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap() + "\n").unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with SHARDKIT_BLESS=1)", path.display()));
    let doc: Value = serde_json::from_str(&text).unwrap();
    let golden = doc["cases"].as_array().unwrap();
    assert_eq!(golden.len(), computed.len(), "case count");
    let mut wrong = Vec::new();
    for (g, &(mesh, name, count, seed, h)) in golden.iter().zip(&computed) {
        assert_eq!(g["mesh"], mesh);
        assert_eq!(g["fractureMethod"], name);
        assert_eq!(g["fragmentCount"], count);
        assert_eq!(g["seed"], seed);
        if g["hash"] != hex(h) {
            wrong.push(format!("{mesh} {name}: {} != golden {}", hex(h), g["hash"]));
        }
    }
    assert!(wrong.is_empty(), "hashes differ:\n{}", wrong.join("\n"));
}

/// The hash depends on the seed (a hash that ignored its input would pass the goldens
/// test by being blessed once).
#[test]
fn hashes_differ_between_seeds_and_methods() {
    let a = case_hash("sphere", "planar", 6, 1);
    let b = case_hash("sphere", "planar", 6, 2);
    let c = case_hash("sphere", "voronoi", 6, 1);
    assert_ne!(a, b);
    assert_ne!(a, c);
}
