//! Our constrained Delaunay triangulation against spade 2.15 on arbitrary point sets and
//! constraints (points on a coarse grid, so that duplicates, collinear runs, cocircular
//! quadruples and points on constraints are common; scaled by 2^-100..2^100, inside both
//! libraries' exact ranges).
//!
//! - No constraints (`delaunay`): as many triangles as spade's Delaunay triangulation of
//!   the same points, covering the convex hull's area, every triangle counter-clockwise
//!   and empty of other points' circumcircle interiors (exact incircle: Delaunay).
//! - Constraints in both directions (the whole hull is the region, or none without a
//!   constraint): an error exactly when
//!   two constraints properly cross (`CrossingConstraints`); otherwise spade's triangle
//!   count and the hull's area again, and no triangle edge properly crossing a constraint.
//! - A star-shaped loop (counter-clockwise): the triangles cover exactly its area.
#![no_main]

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use robust::{incircle, orient2d, Coord};
use shardkit::{delaunay, triangulate_constrained, CdtError};
use spade::{DelaunayTriangulation, Point2, Triangulation};

fn c(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

fn orient(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    orient2d(c(a), c(b), c(p))
}

/// Whether segments ab and cd cross at a point interior to both (exact).
fn properly_cross(a: [f64; 2], b: [f64; 2], p: [f64; 2], q: [f64; 2]) -> bool {
    let (d1, d2) = (orient(a, b, p), orient(a, b, q));
    let (d3, d4) = (orient(p, q, a), orient(p, q, b));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Twice the area of a triangle (exact sign, rounded value).
fn area2(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// spade's triangle count and the convex hull's area (shoelace over its hull edges).
fn spade_reference(points: &[[f64; 2]]) -> (usize, f64) {
    let mut dt: DelaunayTriangulation<Point2<f64>> = DelaunayTriangulation::new();
    for p in points {
        dt.insert(Point2::new(p[0], p[1]))
            .expect("inside spade's range");
    }
    let mut hull2 = 0.0;
    if dt.num_inner_faces() > 0 {
        for e in dt.convex_hull() {
            let (a, b) = (e.from().position(), e.to().position());
            hull2 += a.x * b.y - a.y * b.x;
        }
    }
    (dt.num_inner_faces(), hull2.abs() * 0.5)
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * scale
}

fn check_ccw(points: &[[f64; 2]], tris: &[[u32; 3]]) -> f64 {
    let mut area = 0.0;
    for t in tris {
        let [a, b, p] = t.map(|i| points[i as usize]);
        assert!(
            orient(a, b, p) > 0.0,
            "triangle {t:?} is not counter-clockwise"
        );
        area += area2(a, b, p) * 0.5;
    }
    area
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok(n) = u.int_in_range(0usize..=40) else {
        return;
    };
    let Ok(e) = u.int_in_range(-100i32..=100) else {
        return;
    };
    let scale = 2f64.powi(e);
    let Ok(fine) = u.arbitrary::<bool>() else {
        return;
    };
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        let (Ok(x), Ok(y)) = (u.int_in_range(-6i32..=6), u.int_in_range(-6i32..=6)) else {
            return;
        };
        let (dx, dy) = if fine {
            (
                u.int_in_range(-64i32..=64).unwrap_or(0),
                u.int_in_range(-64i32..=64).unwrap_or(0),
            )
        } else {
            (0, 0)
        };
        points.push([(x * 64 + dx) as f64 * scale, (y * 64 + dy) as f64 * scale]);
    }
    let extent = 2.0 * (6.0 * 64.0 + 64.0) * scale;
    let area_scale = extent * extent;
    let Ok(mode) = u.int_in_range(0u8..=3) else {
        return;
    };
    if std::env::var_os("SHARDKIT_FUZZ_DUMP").is_some() {
        eprintln!("SHARDKIT_FUZZ_DUMP mode {mode}\nlet points: Vec<[f64; 2]> = vec!{points:?};");
    }
    match mode {
        0 => {
            let tris = delaunay(&points).expect("finite points triangulate");
            let (count, hull) = spade_reference(&points);
            assert_eq!(tris.len(), count, "triangle count vs spade");
            let area = check_ccw(&points, &tris);
            assert!(close(area, hull, area_scale), "area {area} vs hull {hull}");
            for t in &tris {
                let [a, b, p] = t.map(|i| points[i as usize]);
                for (i, &q) in points.iter().enumerate() {
                    if t.contains(&(i as u32)) || q == a || q == b || q == p {
                        continue;
                    }
                    assert!(
                        incircle(c(a), c(b), c(p), c(q)) <= 0.0,
                        "point {i} inside the circumcircle of {t:?}: not Delaunay"
                    );
                }
            }
        }
        1 | 2 => {
            let Ok(m) = u.int_in_range(0usize..=12) else {
                return;
            };
            let mut cons: Vec<[u32; 2]> = Vec::new();
            for _ in 0..m {
                if n < 2 {
                    break;
                }
                let (Ok(a), Ok(b)) = (u.choose_index(n), u.choose_index(n)) else {
                    break;
                };
                if points[a] != points[b] {
                    cons.push([a as u32, b as u32]);
                }
            }
            if std::env::var_os("SHARDKIT_FUZZ_DUMP").is_some() {
                eprintln!("let constraints: Vec<[u32; 2]> = vec!{cons:?};");
            }
            let both: Vec<[u32; 2]> = cons.iter().flat_map(|&[a, b]| [[a, b], [b, a]]).collect();
            // Constraints that cross at one of the points do not cross: both split there.
            let on = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| {
                orient(a, b, p) == 0.0
                    && p[0] >= a[0].min(b[0])
                    && p[0] <= a[0].max(b[0])
                    && p[1] >= a[1].min(b[1])
                    && p[1] <= a[1].max(b[1])
            };
            let crossing = cons.iter().enumerate().any(|(i, &[a, b])| {
                cons[..i].iter().any(|&[p, q]| {
                    let (a, b, p, q) = (
                        points[a as usize],
                        points[b as usize],
                        points[p as usize],
                        points[q as usize],
                    );
                    properly_cross(a, b, p, q)
                        && !points.iter().any(|&x| on(a, b, x) && on(p, q, x))
                })
            });
            match triangulate_constrained(&points, &both) {
                Err(CdtError::CrossingConstraints { .. }) if crossing => {}
                Err(err) => panic!("constraints (crossing: {crossing}) gave {err}"),
                Ok(_) if crossing => panic!("crossing constraints were triangulated"),
                // No constraint: no region.
                Ok(tris) if cons.is_empty() => assert!(tris.is_empty(), "{} triangles", tris.len()),
                Ok(tris) => {
                    let (count, hull) = spade_reference(&points);
                    assert_eq!(tris.len(), count, "triangle count vs spade");
                    let area = check_ccw(&points, &tris);
                    assert!(close(area, hull, area_scale), "area {area} vs hull {hull}");
                    for t in &tris {
                        for k in 0..3 {
                            let (x, y) = (points[t[k] as usize], points[t[(k + 1) % 3] as usize]);
                            for &[a, b] in &cons {
                                assert!(
                                    !properly_cross(x, y, points[a as usize], points[b as usize]),
                                    "edge {:?} crosses constraint {:?}",
                                    (t[k], t[(k + 1) % 3]),
                                    (a, b)
                                );
                            }
                        }
                    }
                }
            }
        }
        _ => {
            // Distinct points sorted by angle about their centre: a star-shaped loop.
            let mut ids: Vec<usize> = (0..n).collect();
            ids.sort_by(|&i, &j| points[i].partial_cmp(&points[j]).unwrap());
            ids.dedup_by(|i, j| points[*i] == points[*j]);
            if ids.len() < 3 {
                return;
            }
            let k = ids.len() as f64;
            let centre = [0, 1].map(|d| ids.iter().map(|&i| points[i][d]).sum::<f64>() / k);
            let angle = |i: usize| (points[i][1] - centre[1]).atan2(points[i][0] - centre[0]);
            ids.sort_by(|&i, &j| angle(i).total_cmp(&angle(j)));
            let cons: Vec<[u32; 2]> = (0..ids.len())
                .map(|s| [ids[s] as u32, ids[(s + 1) % ids.len()] as u32])
                .collect();
            let mut loop2 = 0.0;
            for &[a, b] in &cons {
                let (p, q) = (points[a as usize], points[b as usize]);
                loop2 += p[0] * q[1] - p[1] * q[0];
            }
            let crossing = cons.iter().enumerate().any(|(i, &[a, b])| {
                cons[..i].iter().any(|&[p, q]| {
                    properly_cross(
                        points[a as usize],
                        points[b as usize],
                        points[p as usize],
                        points[q as usize],
                    )
                })
            });
            // Equal angles may fold the loop onto itself; only a simple loop is checked.
            if crossing || loop2 <= 0.0 {
                let _ = triangulate_constrained(&points, &cons);
                return;
            }
            match triangulate_constrained(&points, &cons) {
                Ok(tris) => {
                    let area = check_ccw(&points, &tris);
                    assert!(
                        close(area, loop2 * 0.5, area_scale),
                        "area {area} vs loop {}",
                        loop2 * 0.5
                    );
                }
                Err(CdtError::InconsistentConstraints { .. }) => {
                    // A loop that touches itself at a vertex (two points on one ray
                    // from the centre) may be refused.
                }
                Err(err) => panic!("a simple loop gave {err}"),
            }
        }
    }
});
