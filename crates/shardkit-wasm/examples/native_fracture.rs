//! The native figure that `web/shardkit/bench/bench.mjs` compares the wasm with: planar
//! fracture of an OBJ mesh (positions only, seed 1, one thread, planes through each
//! piece's centre, as `thesis-table` times it), timed after the solid is checked.
//!
//! ```sh
//! cargo run --release -p shardkit-wasm --example native_fracture -- MESH.obj PIECES REPEAT
//! ```
//! Prints one JSON line: `{"fragments":…,"first_ms":…,"median_ms":…,"min_ms":…}`, the
//! median and minimum over the runs after the first (REPEAT ≥ 2).

use shardkit::{fracture, Mesh, Method, PlanarOptions, Solid};
use std::process::ExitCode;
use std::time::Instant;

/// Positions and triangles (polygons as fans) of an OBJ file's `v` and `f` lines.
fn read_obj(text: &str) -> Result<Mesh, String> {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Vec<f32> = words
                    .take(3)
                    .map(|w| w.parse().map_err(|e| format!("line {}: {e}", n + 1)))
                    .collect::<Result<_, _>>()?;
                let p: [f32; 3] = c
                    .try_into()
                    .map_err(|_| format!("line {}: a vertex needs 3 numbers", n + 1))?;
                positions.push(p);
            }
            Some("f") => {
                let ids: Vec<u32> = words
                    .map(|w| {
                        let i: i64 = w
                            .split('/')
                            .next()
                            .unwrap_or("")
                            .parse()
                            .map_err(|e| format!("line {}: {e}", n + 1))?;
                        let i = if i < 0 {
                            positions.len() as i64 + i
                        } else {
                            i - 1
                        };
                        u32::try_from(i).map_err(|_| format!("line {}: bad index", n + 1))
                    })
                    .collect::<Result<_, _>>()?;
                for k in 1..ids.len().saturating_sub(1) {
                    triangles.push([ids[0], ids[k], ids[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Mesh::from_triangles(positions, triangles).map_err(|e| e.to_string())
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path, pieces, repeat] = args.as_slice() else {
        return Err("usage: native_fracture MESH.obj PIECES REPEAT".into());
    };
    let pieces: usize = pieces.parse().map_err(|e| format!("PIECES: {e}"))?;
    let repeat: usize = repeat.parse().map_err(|e| format!("REPEAT: {e}"))?;
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let solid = Solid::new(read_obj(&text)?).map_err(|e| format!("{path}: {e}"))?;
    let method = Method::Planar(PlanarOptions {
        pieces,
        seed: 1,
        parallel: false,
        ..Default::default()
    });
    let mut times = Vec::new();
    let mut fragments = 0;
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        let f = fracture(&solid, &method).map_err(|e| e.to_string())?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        fragments = f.len();
    }
    let first = times[0];
    if times.len() > 1 {
        times.remove(0);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{{\"fragments\":{fragments},\"first_ms\":{first:.3},\"median_ms\":{:.3},\"min_ms\":{:.3}}}",
        times[times.len() / 2],
        times[0]
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("native_fracture: {e}");
            ExitCode::FAILURE
        }
    }
}
