//! Benchmarks of the plane cut and of the cap triangulation against spade.
//!
//! Scenes: `bunny-{reduced,small,medium,large}/cut-centre` — one capped cut through the
//! centre of the bounds of each thesis bunny (../shared/meshes), and
//! `bunny-*/cap-cdt/{shardkit,spade}` — the constrained triangulation of that cut's cap
//! polygons by our CDT and by spade 2.15. Run with `cargo bench -p shardkit --bench cut`.
//! Before divan's table, a summary prints medians and the shardkit/spade ratio.
//! Meshes absent: the benchmark says so and measures only the built-in bunny.

#[path = "../tests/common/mod.rs"]
mod common;

use common::{cap_polygons, load_obj, median_ms, shared_dir};
use shardkit::{builtin, plane_split, triangulate_constrained, CutOptions, Mesh, Plane};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::sync::OnceLock;

const SIZES: &[&str] = &[
    "bunny-reduced",
    "bunny-small",
    "bunny-medium",
    "bunny-large",
];

struct Scene {
    name: String,
    mesh: Mesh,
    plane: Plane,
    /// The caps of the cut: 2D points and directed constraint edges.
    cap: (Vec<[f64; 2]>, Vec<[u32; 2]>),
}

fn centre_plane(m: &Mesh) -> Plane {
    let (lo, hi) = m.bounds();
    let c = [0, 1, 2].map(|k| (lo[k] as f64 + hi[k] as f64) * 0.5);
    Plane::new(c, [0.3, 1.0, 0.2]).expect("valid plane")
}

fn scenes() -> &'static Vec<Scene> {
    static S: OnceLock<Vec<Scene>> = OnceLock::new();
    S.get_or_init(|| {
        let mut v = Vec::new();
        let mut add = |name: String, mesh: Mesh| {
            let plane = centre_plane(&mesh);
            let split = plane_split(&mesh, &plane, &CutOptions::default()).expect("cut");
            let cap = cap_polygons(split.below.as_ref().expect("below"), &plane);
            v.push(Scene {
                name,
                mesh,
                plane,
                cap,
            });
        };
        add("builtin-bunny".into(), builtin::bunny());
        match shared_dir() {
            Some(dir) => {
                for s in SIZES {
                    let path = dir.join(format!("{s}.obj"));
                    if path.is_file() {
                        add(s.to_string(), load_obj(&path));
                    } else {
                        eprintln!("SKIP: {} absent", path.display());
                    }
                }
            }
            None => eprintln!("SKIP: ../shared/meshes absent: only the built-in bunny is measured"),
        }
        v
    })
}

fn spade_cdt(pts: &[[f64; 2]], edges: &[[u32; 2]]) -> usize {
    let vs: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let es: Vec<[usize; 2]> = edges
        .iter()
        .map(|e| [e[0] as usize, e[1] as usize])
        .collect();
    let cdt =
        ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(vs, es).expect("spade cdt");
    cdt.num_inner_faces()
}

fn summary() {
    println!("| mesh | triangles | cut (ms) | cap points | shardkit CDT (ms) | spade CDT (ms) | shardkit/spade |");
    println!("|---|---|---|---|---|---|---|");
    for s in scenes() {
        let cut = median_ms(31, || {
            divan::black_box(plane_split(&s.mesh, &s.plane, &CutOptions::default()).ok());
        });
        let (p, e) = &s.cap;
        let ours = median_ms(31, || {
            divan::black_box(triangulate_constrained(p, e).ok());
        });
        let theirs = median_ms(31, || {
            divan::black_box(spade_cdt(p, e));
        });
        println!(
            "| {} | {} | {cut:.3} | {} | {ours:.4} | {theirs:.4} | {:.2} |",
            s.name,
            s.mesh.triangle_count(),
            p.len(),
            ours / theirs
        );
    }
    println!();
}

fn names() -> Vec<&'static str> {
    scenes().iter().map(|s| s.name.as_str()).collect()
}

fn scene(name: &str) -> &'static Scene {
    scenes().iter().find(|s| s.name == name).expect("scene")
}

#[divan::bench(args = names())]
fn cut_centre(bencher: divan::Bencher, name: &str) {
    let s = scene(name);
    bencher.bench(|| plane_split(&s.mesh, &s.plane, &CutOptions::default()).ok());
}

#[divan::bench(args = names())]
fn cap_cdt_shardkit(bencher: divan::Bencher, name: &str) {
    let (p, e) = &scene(name).cap;
    bencher.bench(|| triangulate_constrained(p, e).ok());
}

#[divan::bench(args = names())]
fn cap_cdt_spade(bencher: divan::Bencher, name: &str) {
    let (p, e) = &scene(name).cap;
    bencher.bench(|| spade_cdt(p, e));
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --all-targets` runs this once without it,
    // as a smoke test, so skip the slow summary there.
    if std::env::args().any(|a| a == "--bench") {
        summary();
    }
    divan::main();
}
