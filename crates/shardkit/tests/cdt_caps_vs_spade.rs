//! Our constrained Delaunay triangulation checked against spade 2.15 on the cap
//! polygons of real cuts (several loops, holes, collinear runs): every constraint is an
//! edge, every other interior edge is locally Delaunay (exact incircle), the triangles
//! are counter-clockwise and cover the region, and the count equals the number of
//! spade's triangles inside the region.

mod common;

use common::{cap_polygons, random_plane, shared_mesh, Rng};
use robust::{incircle, orient2d, Coord};
use shardkit::{builtin, plane_split, triangulate_constrained, CutOptions, Mesh};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
use std::collections::{HashMap, HashSet};

fn c(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Winding number of the directed loops `edges` around `q`.
fn winding(pts: &[[f64; 2]], edges: &[[u32; 2]], q: [f64; 2]) -> i32 {
    let mut w = 0;
    for e in edges {
        let (a, b) = (pts[e[0] as usize], pts[e[1] as usize]);
        let o = orient2d(c(a), c(b), c(q));
        if a[1] <= q[1] && b[1] > q[1] && o > 0.0 {
            w += 1;
        } else if a[1] > q[1] && b[1] <= q[1] && o < 0.0 {
            w -= 1;
        }
    }
    w
}

fn check(pts: &[[f64; 2]], edges: &[[u32; 2]], what: &str) -> usize {
    let ours = triangulate_constrained(pts, edges).unwrap_or_else(|e| panic!("{what}: {e}"));
    // Counter-clockwise, non-degenerate.
    for t in &ours {
        let o = orient2d(
            c(pts[t[0] as usize]),
            c(pts[t[1] as usize]),
            c(pts[t[2] as usize]),
        );
        assert!(o > 0.0, "{what}: triangle {t:?} not counter-clockwise");
    }
    // Every constraint is an edge of some triangle, in its direction.
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for (i, t) in ours.iter().enumerate() {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]), i);
        }
    }
    let cons: HashSet<(u32, u32)> = edges.iter().map(|e| (e[0], e[1])).collect();
    for e in edges {
        assert!(
            directed.contains_key(&(e[0], e[1])),
            "{what}: constraint {e:?} missing"
        );
    }
    // Every other interior edge is locally Delaunay.
    for (&(a, b), &t) in &directed {
        if cons.contains(&(a, b)) || cons.contains(&(b, a)) {
            continue;
        }
        let Some(&u) = directed.get(&(b, a)) else {
            panic!("{what}: edge {a}-{b} is on the boundary but not a constraint");
        };
        let apex = |t: usize| ours[t].iter().copied().find(|&v| v != a && v != b).unwrap();
        let (p, q) = (apex(t), apex(u));
        let tri = ours[t];
        let ic = incircle(
            c(pts[tri[0] as usize]),
            c(pts[tri[1] as usize]),
            c(pts[tri[2] as usize]),
            c(pts[q as usize]),
        );
        assert!(
            ic <= 0.0,
            "{what}: edge {a}-{b} not locally Delaunay (apexes {p}, {q})"
        );
    }
    // Spade's triangles inside the region: same count.
    let vs: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let es: Vec<[usize; 2]> = edges
        .iter()
        .map(|e| [e[0] as usize, e[1] as usize])
        .collect();
    let cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(vs, es).unwrap();
    let inside = cdt
        .inner_faces()
        .filter(|f| {
            let v = f.positions();
            let g = [
                (v[0].x + v[1].x + v[2].x) / 3.0,
                (v[0].y + v[1].y + v[2].y) / 3.0,
            ];
            winding(pts, edges, g) > 0
        })
        .count();
    assert_eq!(ours.len(), inside, "{what}: triangle count vs spade");
    ours.len()
}

fn caps_of(mesh: &Mesh, name: &str, cuts: usize, seed: u64) -> usize {
    let mut rng = Rng(seed);
    let mut total = 0;
    for _ in 0..cuts {
        let plane = random_plane(mesh, &mut rng);
        let split = match plane_split(mesh, &plane, &CutOptions::default()) {
            Ok(s) => s,
            // Checked against the mesh's real self-intersections in plane_split_properties.
            Err(shardkit::CutError::SelfIntersecting { .. }) => continue,
            Err(e) => panic!("{name}: {e:?} (plane {plane:?})"),
        };
        let Some(below) = split.below else { continue };
        let (pts, edges) = cap_polygons(&below, &plane);
        if !edges.is_empty() {
            total += check(&pts, &edges, name);
        }
    }
    total
}

#[test]
fn builtin_caps_match_spade() {
    for name in builtin::BUILTIN_NAMES {
        let m = builtin::builtin(name).unwrap();
        assert!(caps_of(&m, name, 200, 1) > 0);
    }
}

#[test]
fn shared_mesh_caps_match_spade() {
    for name in [
        "bunny-small.obj",
        "torus.obj",
        "rocker-arm.obj",
        "fandisk.obj",
        "armadillo.obj",
    ] {
        let Some(m) = shared_mesh(name) else { continue };
        assert!(caps_of(&m, name, 40, 2) > 0);
    }
}
