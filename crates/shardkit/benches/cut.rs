//! Benchmarks of the plane cut and of the cap triangulation against spade.
//!
//! Scenes: `bunny-{reduced,small,medium,large}/cut-centre` — one capped cut through the
//! centre of the bounds of each thesis bunny (../shared/meshes), and
//! `bunny-*/cap-cdt/{shardkit,spade}` — the constrained triangulation of that cut's cap
//! polygons by our CDT and by spade 2.15. Run with `cargo bench -p shardkit --bench cut`.
//! Before divan's table, a summary prints medians and the shardkit/spade ratio.
//! Meshes absent: the benchmark says so and measures only the built-in bunny.

use shardkit::{
    builtin, plane_split, triangulate_constrained, CutOptions, Mesh, Plane, INSIDE_MATERIAL,
};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Instant;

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

fn shared_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("SHARDKIT_SHARED") {
        Some(d) => PathBuf::from(d).join("meshes"),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes"),
    };
    dir.is_dir().then_some(dir)
}

fn load(path: &std::path::Path) -> Option<Mesh> {
    let (models, _) = tobj::load_obj(
        path,
        &tobj::LoadOptions {
            single_index: true,
            triangulate: true,
            ..Default::default()
        },
    )
    .ok()?;
    let m = &models.first()?.mesh;
    let pos = m
        .positions
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let tris = m
        .indices
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Mesh::from_triangles(pos, tris).ok()
}

fn centre_plane(m: &Mesh) -> Plane {
    let (lo, hi) = m.bounds();
    let c = [0, 1, 2].map(|k| (lo[k] as f64 + hi[k] as f64) * 0.5);
    Plane::new(c, [0.3, 1.0, 0.2]).expect("valid plane")
}

/// The cap polygons of the piece below the cut: the boundary of its inside triangles.
fn cap_polygons(piece: &Mesh, plane: &Plane) -> (Vec<[f64; 2]>, Vec<[u32; 2]>) {
    let mut directed: HashMap<(u32, u32), i32> = HashMap::new();
    for (t, tri) in piece.triangles().iter().enumerate() {
        if piece.materials()[t] != INSIDE_MATERIAL {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            *directed.entry((a.min(b), a.max(b))).or_insert(0) += if a < b { 1 } else { -1 };
        }
    }
    let mut local: HashMap<u32, u32> = HashMap::new();
    let mut pts = Vec::new();
    let mut edges = Vec::new();
    let mut keys: Vec<_> = directed.into_iter().filter(|&(_, n)| n != 0).collect();
    keys.sort();
    for ((lo, hi), n) in keys {
        let (a, b) = if n > 0 { (lo, hi) } else { (hi, lo) };
        let mut id = |v: u32| {
            *local.entry(v).or_insert_with(|| {
                pts.push(plane.project(piece.positions()[v as usize].map(|c| c as f64)));
                (pts.len() - 1) as u32
            })
        };
        edges.push([id(a), id(b)]);
    }
    (pts, edges)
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
                    match load(&dir.join(format!("{s}.obj"))) {
                        Some(m) => add(s.to_string(), m),
                        None => eprintln!("SKIP: {s}.obj absent or unreadable"),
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

fn median_ms(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..31)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn summary() {
    println!("| mesh | triangles | cut (ms) | cap points | shardkit CDT (ms) | spade CDT (ms) | shardkit/spade |");
    println!("|---|---|---|---|---|---|---|");
    for s in scenes() {
        let cut = median_ms(|| {
            divan::black_box(plane_split(&s.mesh, &s.plane, &CutOptions::default()).ok());
        });
        let (p, e) = &s.cap;
        let ours = median_ms(|| {
            divan::black_box(triangulate_constrained(p, e).ok());
        });
        let theirs = median_ms(|| {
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
    summary();
    divan::main();
}
