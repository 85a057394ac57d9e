//! Finding triangles that pass through each other.
//!
//! Broad phase: a uniform grid of about one cell per triangle over the mesh's bounds;
//! each triangle is entered in the cells its bounding box overlaps. Narrow phase, exact:
//! two triangles that share no point intersect when an edge of one crosses the other,
//! which `orient3d` decides (segment `pq` crosses triangle `abc` when `p` and `q` lie on
//! opposite sides of its plane, or one on it, and the three tetrahedra `pq·ab`, `pq·bc`,
//! `pq·ca` have one sign). Coplanar overlaps and triangles that share a point are not
//! reported.

use crate::math;
use crate::mesh::{FastMap, Mesh};
use crate::predicates::{orient3d, Sign};

#[inline]
fn to64(p: [f32; 3]) -> [f64; 3] {
    [p[0] as f64, p[1] as f64, p[2] as f64]
}

/// Whether segment `p–q` crosses the (non-coplanar) triangle `a, b, c`, exact.
fn segment_crosses_triangle(p: [f64; 3], q: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
    let [a, b, c] = *t;
    let sp = orient3d(a, b, c, p);
    let sq = orient3d(a, b, c, q);
    if sp == sq {
        return false; // both strictly on one side, or both on the plane (coplanar)
    }
    let s1 = orient3d(p, q, a, b);
    let s2 = orient3d(p, q, b, c);
    let s3 = orient3d(p, q, c, a);
    let pos = [s1, s2, s3].iter().all(|&s| s != Sign::Negative);
    let neg = [s1, s2, s3].iter().all(|&s| s != Sign::Positive);
    (pos || neg) && !(s1 == Sign::Zero && s2 == Sign::Zero && s3 == Sign::Zero)
}

fn triangles_cross(u: &[[f64; 3]; 3], v: &[[f64; 3]; 3]) -> bool {
    (0..3).any(|k| segment_crosses_triangle(u[k], u[(k + 1) % 3], v))
        || (0..3).any(|k| segment_crosses_triangle(v[k], v[(k + 1) % 3], u))
}

/// The side of cubic cells of which about `n` cover a box of extents `ext`: the box's
/// volume over `n`, or, for a box flatter (or thinner) than one cell, its area (or
/// length) over `n`, so that a flat mesh is not spread over a million empty cells.
pub(crate) fn cell_size(ext: [f64; 3], n: usize) -> f64 {
    let mut e = ext;
    e.sort_by(f64::total_cmp);
    let n = n as f64;
    let cube = math::cbrt(e[0] * e[1] * e[2] / n);
    if cube <= e[0] && cube > 0.0 {
        return cube;
    }
    let square = (e[1] * e[2] / n).sqrt();
    if square <= e[1] && square > 0.0 {
        return square;
    }
    (e[2] / n).max(f64::MIN_POSITIVE)
}

/// Pairs of triangles (indices, lower first) that intersect although they share no
/// point; at most `limit` pairs, in increasing order.
pub fn self_intersections(mesh: &Mesh, limit: usize) -> Vec<[u32; 2]> {
    let n = mesh.triangles.len();
    if n < 2 || limit == 0 {
        return Vec::new();
    }
    let (lo, hi) = mesh.bounds();
    let ext = [0, 1, 2].map(|k| (hi[k] - lo[k]) as f64);
    let cell = cell_size(ext, n).max(ext.iter().fold(0.0f64, |m, &e| m.max(e)) / 1024.0);
    let dims = ext.map(|e| ((e / cell).floor() as usize + 1).min(1024));
    let key = |i: usize, j: usize, k: usize| ((i * dims[1] + j) * dims[2] + k) as u64;
    let cell_of = |x: f32, k: usize| -> usize {
        (((x - lo[k]) as f64 / cell).floor().max(0.0) as usize).min(dims[k] - 1)
    };
    let mut grid: FastMap<u64, Vec<u32>> = FastMap::default();
    let mut boxes = Vec::with_capacity(n);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let mut bmin = [f32::INFINITY; 3];
        let mut bmax = [f32::NEG_INFINITY; 3];
        for &v in tri {
            let p = mesh.positions[v as usize];
            for k in 0..3 {
                bmin[k] = bmin[k].min(p[k]);
                bmax[k] = bmax[k].max(p[k]);
            }
        }
        boxes.push((bmin, bmax));
        let a = [0, 1, 2].map(|k| cell_of(bmin[k], k));
        let b = [0, 1, 2].map(|k| cell_of(bmax[k], k));
        for i in a[0]..=b[0] {
            for j in a[1]..=b[1] {
                for k in a[2]..=b[2] {
                    grid.entry(key(i, j, k)).or_default().push(t as u32);
                }
            }
        }
    }
    let mut pairs: Vec<[u32; 2]> = Vec::new();
    let mut seen: FastMap<u64, ()> = FastMap::default();
    let pts = |t: u32| mesh.triangles[t as usize].map(|v| mesh.points[v as usize]);
    let pos = |t: u32| mesh.triangles[t as usize].map(|v| to64(mesh.positions[v as usize]));
    let mut cells: Vec<&Vec<u32>> = grid.values().collect();
    cells.sort_by_key(|c| c[0]);
    for list in cells {
        for (x, &t) in list.iter().enumerate() {
            for &u in &list[x + 1..] {
                let (bt, bu) = (boxes[t as usize], boxes[u as usize]);
                if (0..3).any(|k| bt.1[k] < bu.0[k] || bu.1[k] < bt.0[k]) {
                    continue;
                }
                let (pt, pu) = (pts(t), pts(u));
                if pt.iter().any(|p| pu.contains(p)) {
                    continue;
                }
                let pair = [t.min(u), t.max(u)];
                let k = ((pair[0] as u64) << 32) | pair[1] as u64;
                if seen.insert(k, ()).is_some() {
                    continue;
                }
                if triangles_cross(&pos(t), &pos(u)) {
                    pairs.push(pair);
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs.truncate(limit);
    pairs
}

#[cfg(test)]
mod tests {
    use super::cell_size;

    #[test]
    fn cells_follow_the_dimensions_the_box_has() {
        let c = cell_size([2.0, 2.0, 2.0], 8);
        assert!((c - 1.0).abs() < 1e-12);
        // Flat: 8 cells over the 2 × 2 square, not over a zero-thickness slab.
        let c = cell_size([2.0, 0.0, 2.0], 8);
        assert!((c - 0.5f64.sqrt()).abs() < 1e-12, "{c}");
        // A segment: 8 cells along it.
        let c = cell_size([0.0, 4.0, 0.0], 8);
        assert!((c - 0.5).abs() < 1e-12, "{c}");
        assert!(cell_size([0.0; 3], 8) > 0.0);
    }
}
