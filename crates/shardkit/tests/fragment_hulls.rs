//! Issue 13, item 6: fragment colliders. Every fragment of every closed shared mesh and of
//! the built-ins, broken by planar cuts and by Voronoi cells, gets a collision hull
//! (`Fragment::collider_hull(64)`) that holds every vertex of the fragment exactly, has
//! at most 64 vertices, and over-covers within stated bounds: at most
//! `SIMPLIFIED_BOUND` beyond the fragment's exact hull, at most `FRAGMENT_BOUND` beyond
//! the fragment's own volume. The averages and worst cases are printed.

mod common;

use common::{shared_mesh, SHARED_CLOSED};
use shardkit::{
    builtin, convex_hull, fracture_planar, fracture_voronoi, Fragment, Mesh, PlanarOptions, Sites,
    Solid, VoronoiOptions,
};

const MAX_POINTS: usize = 64;
/// Hull volume / exact hull volume − 1, at most (measured worst here: 3.4% on the
/// built-ins, 4.9% on the shared meshes).
const SIMPLIFIED_BOUND: f64 = 0.10;
/// Hull volume / fragment volume − 1, at most: mostly the fragment's own concavity (an
/// armadillo's limb, a piece of the bunny's ears), which no single convex shape avoids
/// (measured worst here: 75% on the built-ins, 349% on the shared meshes).
const FRAGMENT_BOUND: f64 = 6.0;

#[derive(Default)]
struct Stats {
    fragments: usize,
    vertices: usize,
    over_fragment: Vec<f64>,
    over_hull: Vec<f64>,
    /// The fragment that the hull over-covers most, relative to its volume.
    worst: String,
}

impl Stats {
    fn print(&self, what: &str) {
        let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        eprintln!(
            "{what}: {} fragments, {:.1} hull vertices on average; over the fragment \
             {:.2}% avg, {:.2}% worst ({}); over its exact hull {:.3}% avg, {:.3}% worst",
            self.fragments,
            self.vertices as f64 / self.fragments.max(1) as f64,
            100.0 * avg(&self.over_fragment),
            100.0 * worst(&self.over_fragment),
            self.worst,
            100.0 * avg(&self.over_hull),
            100.0 * worst(&self.over_hull),
        );
    }
}

/// Checks one fragment's collider hull; returns (over the fragment, over its exact hull).
fn check(what: &str, f: &Fragment) -> (f64, f64, usize) {
    let h = f
        .collider_hull(MAX_POINTS)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        h.points.len() <= MAX_POINTS,
        "{what}: {} hull vertices",
        h.points.len()
    );
    for (v, p) in f.mesh().positions().iter().enumerate() {
        assert!(
            h.contains(p.map(f64::from)),
            "{what}: vertex {v} {p:?} lies outside its hull"
        );
    }
    let exact = convex_hull(f.mesh(), usize::MAX).unwrap_or_else(|e| panic!("{what}: {e}"));
    let over_hull = h.volume() / exact.volume() - 1.0;
    let over_fragment = h.volume() / f.mass.volume - 1.0;
    assert!(
        (-1e-9..=SIMPLIFIED_BOUND).contains(&over_hull),
        "{what}: the hull is {:.3}% over the exact hull",
        100.0 * over_hull
    );
    assert!(
        over_fragment <= FRAGMENT_BOUND,
        "{what}: the hull is {:.1}% over the fragment",
        100.0 * over_fragment
    );
    (over_fragment, over_hull, h.points.len())
}

fn fragments(solid: &Solid, method: &str, pieces: usize) -> Vec<Fragment> {
    match method {
        "planar" => fracture_planar(
            solid,
            &PlanarOptions {
                pieces,
                seed: 13,
                ..Default::default()
            },
        ),
        _ => fracture_voronoi(
            solid,
            &VoronoiOptions {
                sites: Sites::Uniform { count: pieces },
                seed: 13,
                ..Default::default()
            },
        ),
    }
    .unwrap_or_else(|e| panic!("{method}: {e}"))
}

fn check_mesh(name: &str, mesh: Mesh, pieces: usize, stats: &mut Stats) {
    let solid = Solid::new(mesh).unwrap_or_else(|e| panic!("{name}: {e}"));
    for method in ["planar", "voronoi"] {
        let frags = fragments(&solid, method, pieces);
        assert!(
            frags.len() >= 2,
            "{name} {method}: {} fragments",
            frags.len()
        );
        for (i, f) in frags.iter().enumerate() {
            let what = format!("{name} {method} fragment {i}");
            let (a, b, n) = check(&what, f);
            if stats.over_fragment.iter().all(|&w| w < a) {
                stats.worst = what;
            }
            stats.fragments += 1;
            stats.vertices += n;
            stats.over_fragment.push(a);
            stats.over_hull.push(b);
        }
    }
}

#[test]
fn builtin_fragments_have_containing_hulls() {
    let mut stats = Stats::default();
    let meshes = [
        ("bunny", builtin::bunny()),
        ("cube", builtin::cube(1.0)),
        ("uv sphere", builtin::uv_sphere(1.0, 48, 24)),
        ("torus", builtin::torus(1.0, 0.4, 48, 24)),
        ("box with hole", builtin::box_with_hole(1.0, 0.5)),
    ];
    for (name, mesh) in meshes {
        check_mesh(name, mesh, 24, &mut stats);
    }
    // Far from the unit scale: the margins are relative, the containment still exact.
    for s in [1e-4f32, 1e4] {
        let m = builtin::bunny()
            .map_positions(|p| p.map(|c| c * s))
            .unwrap();
        let solid = Solid::new(m).unwrap();
        for (i, f) in fragments(&solid, "planar", 24).iter().enumerate() {
            check(&format!("bunny × {s} planar fragment {i}"), f);
        }
    }
    stats.print("built-ins, 24 pieces");
    assert!(stats.fragments >= 200, "{} fragments", stats.fragments);
}

#[test]
fn shared_mesh_fragments_have_containing_hulls() {
    let mut stats = Stats::default();
    for name in SHARED_CLOSED {
        let Some(mesh) = shared_mesh(name) else {
            continue;
        };
        check_mesh(name, mesh, 8, &mut stats);
    }
    if stats.fragments > 0 {
        stats.print("shared closed meshes, 8 pieces");
    }
}

#[test]
fn collider_hulls_are_deterministic() {
    let solid = Solid::new(builtin::bunny()).unwrap();
    let a = fragments(&solid, "voronoi", 12);
    let b = fragments(&solid, "voronoi", 12);
    for (x, y) in a.iter().zip(&b) {
        let (hx, hy) = (x.collider_hull(32).unwrap(), y.collider_hull(32).unwrap());
        let bits = |h: &shardkit::ConvexHull| {
            h.points
                .iter()
                .map(|p| p.map(f32::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&hx), bits(&hy));
        assert_eq!(hx.triangles, hy.triangles);
    }
}
