//! What welding costs when a `Solid` is made (issue 18): `Solid::new` with the default
//! welding against `Weld::Off` (the checks alone) on the thesis bunnies
//! (../shared/meshes) and the built-in one, and the weld alone, with an 8 MB memcpy's
//! time beside them so that machines can be compared. Run with
//! `cargo bench -p shardkit --bench weld`. Meshes absent: it says so and measures the
//! built-in bunny only.

#[path = "../tests/common/mod.rs"]
mod common;

use common::{load_obj, median_ms, shared_dir};
use shardkit::{builtin, weld, Mesh, Solid, SolidOptions, Weld};
use std::time::Instant;

fn memcpy_8mb_ms() -> f64 {
    let src = vec![1u8; 8 << 20];
    let mut dst = vec![0u8; 8 << 20];
    let mut best = f64::INFINITY;
    for _ in 0..30 {
        let s = Instant::now();
        dst.copy_from_slice(std::hint::black_box(&src));
        best = best.min(s.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(&dst);
    }
    best
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let mut meshes: Vec<(String, Mesh)> = vec![("builtin-bunny".into(), builtin::bunny())];
    if bench {
        match shared_dir() {
            Some(dir) => {
                for s in [
                    "bunny-reduced",
                    "bunny-small",
                    "bunny-medium",
                    "bunny-large",
                ] {
                    let path = dir.join(format!("{s}.obj"));
                    if path.is_file() {
                        meshes.push((s.into(), load_obj(&path)));
                    } else {
                        eprintln!("SKIP: {} absent", path.display());
                    }
                }
            }
            None => eprintln!("SKIP: ../shared/meshes absent: only the built-in bunny"),
        }
    }
    let runs = if bench { 15 } else { 1 };
    println!("8 MB memcpy: {:.2} ms (best of 30)", memcpy_8mb_ms());
    println!("| mesh | triangles | Solid::new, Weld::Off (ms) | Solid::new, Weld::Auto (ms) | weld alone (ms) | welding's share |");
    println!("|---|---|---|---|---|---|");
    for (name, mesh) in &meshes {
        let off = SolidOptions { weld: Weld::Off };
        let strict = median_ms(runs, || {
            std::hint::black_box(Solid::with_options(mesh.clone(), &off).ok());
        });
        let auto = median_ms(runs, || {
            std::hint::black_box(Solid::new(mesh.clone()).ok());
        });
        let alone = median_ms(runs, || {
            std::hint::black_box(weld(mesh, Weld::Auto));
        });
        println!(
            "| {name} | {} | {strict:.2} | {auto:.2} | {alone:.2} | {:.0}% |",
            mesh.triangle_count(),
            100.0 * (auto - strict).max(0.0) / auto
        );
    }
}
