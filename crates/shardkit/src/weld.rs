//! Welding input meshes: positions equal within a tolerance become one point, and the
//! degenerate triangles that this (or the input) has are removed, once, when a
//! [`Solid`](crate::Solid) is made.
//!
//! Meshes generated in code (three.js's primitives, most procedural assets) compute a
//! seam's two copies of a vertex separately (at 0 and at 2π, where `sin 2π ≠ 0`), put a
//! ring of vertices at a pole or an apex, and join them with zero-area triangles. Exact
//! position welding ([`Mesh::from_buffers`], which already folds `-0` into `+0`) leaves
//! such a mesh open. Here:
//!
//! 1. **Weld.** Points within the tolerance (per coordinate) of each other are joined,
//!    transitively (union-find over a uniform grid of about one point a cell, so each
//!    point looks at its own cell, and at a neighbour only within the tolerance of it). Every vertex of a joined group takes the
//!    position of the group's first point, bit for bit; normals and UVs stay per vertex,
//!    so seams stay split for rendering. From here on positions are exact input again.
//! 2. **Collapsed triangles** (two corners on one point) are dropped; an edge collapse
//!    keeps a closed surface closed.
//! 3. **Duplicate triangles** (looked for when the mesh is not closed or step 1 or 2
//!    changed something): a triangle
//!    whose three points another has in the same order is dropped, and a triangle with
//!    its exact reverse (a zero-thickness fin) is dropped with it.
//! 4. **Slivers** (three distinct collinear points, only looked for when an exact test
//!    finds one): the neighbour across the sliver's long edge is split at its middle
//!    point, which closes the surface without it (Botsch et al. 2010, 3.3.2).
//!
//! The default tolerance is `2 · f32::EPSILON · max |coordinate|`: two roundings to
//! `f32` of the same value at the mesh's largest magnitude, so it joins what rounding
//! split and nothing a `f32` mesh can tell apart on purpose.

use crate::invariants::{check_closed, check_degenerate, InvariantError};
use crate::islands::UnionFind;
use crate::mesh::{FastMap, Mesh, MeshParts};
use crate::predicates;
use crate::repair::RepairReport;
use crate::self_intersections::cell_size;

/// How [`Solid::with_options`](crate::Solid::with_options) welds its input.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Weld {
    /// Within `2 · f32::EPSILON · max |coordinate|`, then the clean-up of the module
    /// docs. The default.
    #[default]
    Auto,
    /// Within this absolute distance per coordinate (0 joins only equal positions),
    /// then the clean-up. A negative or NaN tolerance counts as 0.
    Within(f32),
    /// Neither welding nor clean-up: the mesh must be a valid solid as it is.
    Off,
}

/// Welds `mesh` and removes the degenerate triangles as the module docs say (what
/// [`Solid::with_options`](crate::Solid::with_options) does before its checks), and
/// reports what changed; [`Weld::Off`] returns it as it is.
pub fn weld(mesh: &Mesh, weld: Weld) -> (Mesh, RepairReport) {
    let mut report = RepairReport::default();
    let out = match tolerance(mesh, weld) {
        Some(tol) => weld_within(mesh.clone(), tol, &mut report).0,
        None => mesh.clone(),
    };
    (out, report)
}

/// The tolerance that `weld` stands for on `mesh`, or `None` for [`Weld::Off`].
pub(crate) fn tolerance(mesh: &Mesh, weld: Weld) -> Option<f64> {
    match weld {
        Weld::Off => None,
        Weld::Within(t) => Some(if t > 0.0 { t as f64 } else { 0.0 }),
        Weld::Auto => {
            let largest = mesh
                .positions
                .iter()
                .flatten()
                .fold(0.0f32, |m, c| m.max(c.abs()));
            Some(2.0 * f32::EPSILON as f64 * largest as f64)
        }
    }
}

/// Welds `mesh` within `tol` and removes collapsed, duplicate and sliver triangles, as
/// the module docs say; adds what it did to `report`. Returns the mesh (unchanged, moved
/// rather than copied, when there was nothing to do) and the result of
/// [`check_closed`] and [`check_degenerate`] on it: the duplicate and sliver steps run
/// only where those checks fail, so a clean mesh costs one pass of each, as it would
/// without welding.
pub(crate) fn weld_within(
    mesh: Mesh,
    tol: f64,
    report: &mut RepairReport,
) -> (Mesh, Result<(), InvariantError>) {
    let before = report.clone();
    let mesh = join_points(mesh, tol, report);
    let mut mesh = drop_collapsed(mesh, report);
    // Joining can fold a surface onto itself (a triangle and its reverse, closed but
    // enclosing nothing), so duplicates are looked for whenever it joined something.
    if *report != before || check_closed(&mesh).is_err() {
        mesh = drop_duplicates(mesh, report);
        if let Err(e) = check_closed(&mesh) {
            return (mesh, Err(e));
        }
    }
    if check_degenerate(&mesh).is_err() {
        mesh = split_slivers(mesh, report);
        let checked = check_closed(&mesh).and_then(|()| check_degenerate(&mesh));
        return (mesh, checked);
    }
    (mesh, Ok(()))
}

/// Step 1: joins points within `tol` of each other; every vertex takes its group's
/// first point's position, so the vertices of one point have one position bit for bit
/// (also where they differed only as `-0` and `+0`, which exact welding already joins).
fn join_points(mut mesh: Mesh, tol: f64, report: &mut RepairReport) -> Mesh {
    let n = mesh.point_count as usize;
    let mut first = vec![u32::MAX; n];
    for (v, &p) in mesh.points.iter().enumerate() {
        if first[p as usize] == u32::MAX {
            first[p as usize] = v as u32;
        }
    }
    let joined = if tol > 0.0 && tol.is_finite() {
        join_within(&mesh, &first, tol)
    } else {
        None
    };
    let bits = |p: [f32; 3]| p.map(f32::to_bits);
    match joined {
        None => {
            for v in 0..mesh.positions.len() {
                let own = first[mesh.points[v] as usize] as usize;
                if bits(mesh.positions[v]) != bits(mesh.positions[own]) {
                    mesh.positions[v] = mesh.positions[own];
                }
            }
        }
        Some((group, root, count)) => {
            for v in 0..mesh.positions.len() {
                let p = mesh.points[v] as usize;
                mesh.positions[v] = mesh.positions[first[root[p] as usize] as usize];
                mesh.points[v] = group[p];
            }
            report.points_welded += n - count as usize;
            mesh.point_count = count;
        }
    }
    mesh
}

/// Points within `tol` of another (per coordinate), joined transitively: for each point
/// its new number (groups numbered by their first point, in point order, as exact
/// welding numbers points) and its group's first point, and the group count; `None` when
/// no two points are that close.
///
/// Broad phase without hashing: a uniform grid of about one cell per point over the
/// bounds (cells follow the mesh's area where it is flat), filled by a counting sort; a
/// crowded cell's points sorted by x. A point looks for partners in its own cell and,
/// only when it lies within `tol` of a cell's side, in the neighbour there.
fn join_within(mesh: &Mesh, first: &[u32], tol: f64) -> Option<(Vec<u32>, Vec<u32>, u32)> {
    let n = first.len();
    let pos: Vec<[f64; 3]> = first
        .iter()
        .map(|&v| mesh.positions[v as usize].map(|c| c as f64))
        .collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for q in &pos {
        for k in 0..3 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let ext = [0, 1, 2].map(|k| hi[k] - lo[k]);
    let largest = ext.iter().fold(0.0f64, |m, &e| m.max(e));
    // About one point a cell (at most about 4n + 4096 cells), never thinner than the
    // tolerance, so a point's partners lie in its cell or the next.
    let mut cell = cell_size(ext, n)
        .max(2.0 * tol)
        .max(largest / (1 << 20) as f64);
    let cells_for = |cell: f64| {
        ext.iter()
            .map(|&e| (e / cell) as usize + 1)
            .product::<usize>()
    };
    while cells_for(cell) > 4 * n + 4096 {
        cell *= 1.5;
    }
    let dims = ext.map(|e| (e / cell) as usize + 1);
    let axis = |c: f64, k: usize| (((c - lo[k]) / cell) as usize).min(dims[k] - 1);
    let index = |c: [usize; 3]| (c[0] * dims[1] + c[1]) * dims[2] + c[2];
    // Counting sort of the points by cell: cell c holds order[start[c]..start[c + 1]].
    let cell_of: Vec<u32> = pos
        .iter()
        .map(|q| index([0, 1, 2].map(|k| axis(q[k], k))) as u32)
        .collect();
    let mut start = vec![0u32; dims.iter().product::<usize>() + 1];
    for &c in &cell_of {
        start[c as usize + 1] += 1;
    }
    for c in 1..start.len() {
        start[c] += start[c - 1];
    }
    let mut fill = start.clone();
    let mut order = vec![0u32; n];
    for (p, &c) in cell_of.iter().enumerate() {
        order[fill[c as usize] as usize] = p as u32;
        fill[c as usize] += 1;
    }
    // Crowded cells sorted by x, so that their sweeps stop early.
    for c in 0..start.len() - 1 {
        let run = &mut order[start[c] as usize..start[c + 1] as usize];
        if run.len() > 8 {
            run.sort_unstable_by(|&a, &b| pos[a as usize][0].total_cmp(&pos[b as usize][0]));
        }
    }
    // Positions in cell order, so that each sweep reads memory in sequence.
    let spos: Vec<[f64; 3]> = order.iter().map(|&p| pos[p as usize]).collect();
    let near = |q: [f64; 3], r: [f64; 3]| (0..3).all(|k| (q[k] - r[k]).abs() <= tol);
    let mut uf = UnionFind::new(n);
    let mut joined = false;
    for c in 0..start.len() - 1 {
        let (first, end) = (start[c] as usize, start[c + 1] as usize);
        let sorted = end - first > 8;
        for i in first..end {
            let q = spos[i];
            for j in i + 1..end {
                let r = spos[j];
                if sorted && r[0] - q[0] > tol {
                    break;
                }
                if near(q, r) {
                    uf.union(order[i], order[j]);
                    joined = true;
                }
            }
            // Neighbour cells after this one, only across a side the point is near.
            let home = [0, 1, 2].map(|k| axis(q[k], k));
            let reach = [0, 1, 2].map(|k| axis(q[k] + tol, k) > home[k]);
            if !reach.iter().any(|&r| r) {
                continue;
            }
            for dx in 0..=usize::from(reach[0]) {
                for dy in 0..=usize::from(reach[1]) {
                    for dz in 0..=usize::from(reach[2]) {
                        if dx + dy + dz == 0 {
                            continue;
                        }
                        let other = index([home[0] + dx, home[1] + dy, home[2] + dz]);
                        for j in start[other] as usize..start[other + 1] as usize {
                            if near(q, spos[j]) {
                                uf.union(order[i], order[j]);
                                joined = true;
                            }
                        }
                    }
                }
            }
        }
    }
    if !joined {
        return None;
    }
    // Roots are each group's smallest point (union links under the smaller).
    uf.flatten();
    let root: Vec<u32> = (0..n as u32).map(|p| uf.find(p)).collect();
    let mut group = vec![u32::MAX; n];
    let mut count = 0u32;
    for p in 0..n {
        let r = root[p] as usize;
        if group[r] == u32::MAX {
            group[r] = count;
            count += 1;
        }
        group[p] = group[r];
    }
    Some((group, root, count))
}

/// Keeps the triangles for which `keep` holds, and their vertices.
fn retain(mesh: Mesh, keep: impl Fn(usize) -> bool) -> Mesh {
    let tris: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&t| keep(t as usize))
        .collect();
    if tris.len() == mesh.triangles.len() {
        mesh
    } else {
        mesh.extract(&tris)
    }
}

/// Step 2: drops triangles with two corners on one point.
fn drop_collapsed(mesh: Mesh, report: &mut RepairReport) -> Mesh {
    let keep: Vec<bool> = mesh
        .triangles
        .iter()
        .map(|t| {
            let p = t.map(|v| mesh.points[v as usize]);
            p[0] != p[1] && p[1] != p[2] && p[2] != p[0]
        })
        .collect();
    let dropped = keep.iter().filter(|&&k| !k).count();
    if dropped == 0 {
        return mesh;
    }
    report.collapsed_removed += dropped;
    retain(mesh, |t| keep[t])
}

/// A triangle's points rotated so that the smallest comes first (same cyclic order).
fn canonical(p: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&k| p[k]).unwrap_or(0);
    [p[k], p[(k + 1) % 3], p[(k + 2) % 3]]
}

/// Step 3: drops repeated triangles, and triangles together with their reverse.
fn drop_duplicates(mesh: Mesh, report: &mut RepairReport) -> Mesh {
    let pts = |t: usize| mesh.triangles[t].map(|v| mesh.points[v as usize]);
    // Canonical cyclic order → [triangles in that order], [triangles in reverse].
    let mut seen: FastMap<[u32; 3], (Vec<u32>, Vec<u32>)> = FastMap::default();
    for t in 0..mesh.triangles.len() {
        let c = canonical(pts(t));
        let r = canonical([c[0], c[2], c[1]]);
        if r < c {
            seen.entry(r).or_default().1.push(t as u32);
        } else {
            seen.entry(c).or_default().0.push(t as u32);
        }
    }
    let mut keep = vec![true; mesh.triangles.len()];
    let mut dropped = 0;
    for (same, rev) in seen.values() {
        if same.len() + rev.len() < 2 {
            continue;
        }
        // Pairs of opposite triangles cancel; of what is left, one triangle stays.
        let pairs = same.len().min(rev.len());
        let rest: Vec<u32> = same[pairs..].iter().chain(&rev[pairs..]).copied().collect();
        for &t in same[..pairs].iter().chain(&rev[..pairs]) {
            keep[t as usize] = false;
        }
        for &t in rest.iter().skip(1) {
            keep[t as usize] = false;
        }
        dropped += same.len() + rev.len() - rest.len().min(1);
    }
    if dropped == 0 {
        return mesh;
    }
    report.duplicates_removed += dropped;
    retain(mesh, |t| keep[t])
}

/// Directed point edge key `a → b`.
#[inline]
fn edge(a: u32, b: u32) -> u64 {
    ((a as u64) << 32) | b as u64
}

/// Step 4: removes each sliver (three distinct collinear points) by splitting the
/// triangle across its long edge at its middle point. A sliver whose long edge has no
/// single neighbour is left for the checks to report.
fn split_slivers(mesh: Mesh, report: &mut RepairReport) -> Mesh {
    let mut parts =
        MeshParts::with_capacity(&mesh, mesh.positions.len() + 16, mesh.triangles.len() + 16);
    for v in 0..mesh.positions.len() {
        parts.push_vertex_from(&mesh, v, mesh.points[v]);
    }
    parts.point_count = mesh.point_count;
    parts.triangles.extend_from_slice(&mesh.triangles);
    parts.materials.extend_from_slice(&mesh.materials);
    let mut alive = vec![true; parts.triangles.len()];
    let mut by_edge: FastMap<u64, u32> = FastMap::default();
    let pts = |parts: &MeshParts, t: usize| parts.triangles[t].map(|v| parts.points[v as usize]);
    for t in 0..parts.triangles.len() {
        let p = pts(&parts, t);
        for k in 0..3 {
            by_edge.insert(edge(p[k], p[(k + 1) % 3]), t as u32);
        }
    }
    let at = |parts: &MeshParts, v: u32| parts.positions[v as usize].map(|c| c as f64);
    let is_sliver = |parts: &MeshParts, t: usize| {
        let q = parts.triangles[t].map(|v| at(parts, v));
        predicates::collinear3d(q[0], q[1], q[2])
    };
    let mut work: Vec<u32> = (0..parts.triangles.len() as u32)
        .filter(|&t| is_sliver(&parts, t as usize))
        .collect();
    // Each split makes at most two new slivers; the budget ends a pathological chain.
    let mut budget = 4 * parts.triangles.len() + 16;
    while let Some(t) = work.pop() {
        let t = t as usize;
        if !alive[t] || budget == 0 {
            continue;
        }
        budget -= 1;
        let tri = parts.triangles[t];
        let q = tri.map(|v| at(&parts, v));
        // The middle corner m lies strictly between the other two (collinear points).
        let Some(m) = (0..3).find(|&k| between(q[(k + 1) % 3], q[(k + 2) % 3], q[k])) else {
            continue;
        };
        let (u, w) = (tri[(m + 1) % 3], tri[(m + 2) % 3]);
        let (pu, pw) = (parts.points[u as usize], parts.points[w as usize]);
        // The sliver's long edge runs u → w; its neighbour holds w → u.
        let Some(&nb) = by_edge.get(&edge(pw, pu)) else {
            continue;
        };
        let nb = nb as usize;
        if nb == t || !alive[nb] {
            continue;
        }
        let ntri = parts.triangles[nb];
        let Some(j) = (0..3).find(|&j| parts.points[ntri[j] as usize] == pw) else {
            continue;
        };
        let (nw, nu, nx) = (ntri[j], ntri[(j + 1) % 3], ntri[(j + 2) % 3]);
        let mid = middle_vertex(&mut parts, nw, nu, tri[m]);
        let material = parts.materials[nb];
        alive[t] = false;
        alive[nb] = false;
        for old in [t, nb] {
            let p = pts(&parts, old);
            for k in 0..3 {
                let e = edge(p[k], p[(k + 1) % 3]);
                if by_edge.get(&e) == Some(&(old as u32)) {
                    by_edge.remove(&e);
                }
            }
        }
        for new in [[nw, mid, nx], [mid, nu, nx]] {
            let id = parts.triangles.len() as u32;
            parts.triangles.push(new);
            parts.materials.push(material);
            alive.push(true);
            let p = pts(&parts, id as usize);
            for k in 0..3 {
                by_edge.insert(edge(p[k], p[(k + 1) % 3]), id);
            }
            if is_sliver(&parts, id as usize) {
                work.push(id);
            }
        }
        report.slivers_split += 1;
    }
    let mesh = parts.finish();
    retain(mesh, |t| alive[t])
}

/// Whether `p` lies strictly inside the segment `a b` of collinear points (comparisons
/// only, on the axis where the segment is longest).
fn between(a: [f64; 3], b: [f64; 3], p: [f64; 3]) -> bool {
    let ax = (0..3)
        .max_by(|&i, &j| (a[i] - b[i]).abs().total_cmp(&(a[j] - b[j]).abs()))
        .unwrap_or(0);
    let (lo, hi) = (a[ax].min(b[ax]), a[ax].max(b[ax]));
    lo < p[ax] && p[ax] < hi
}

/// A new vertex at the position (and point) of vertex `at`, with the normal and UV
/// interpolated between vertices `a` and `b` of the triangle it splits.
fn middle_vertex(parts: &mut MeshParts, a: u32, b: u32, at: u32) -> u32 {
    let (a, b, at) = (a as usize, b as usize, at as usize);
    let p = parts.positions[at];
    let (pa, pb) = (parts.positions[a], parts.positions[b]);
    let len2 = |d: [f32; 3]| d.iter().map(|c| (*c as f64) * (*c as f64)).sum::<f64>();
    let full = len2([pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]]);
    let part = len2([p[0] - pa[0], p[1] - pa[1], p[2] - pa[2]]);
    let s = if full > 0.0 {
        (part / full).sqrt() as f32
    } else {
        0.0
    };
    let n = parts.normals.as_ref().map_or([0.0; 3], |ns| {
        let (na, nb) = (ns[a], ns[b]);
        let n = [0, 1, 2].map(|k| na[k] + s * (nb[k] - na[k]));
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len > 0.0 {
            n.map(|c| c / len)
        } else {
            na
        }
    });
    let uv = parts.uvs.as_ref().map_or([0.0; 2], |ts| {
        let (ta, tb) = (ts[a], ts[b]);
        [0, 1].map(|k| ta[k] + s * (tb[k] - ta[k]))
    });
    let point = parts.points[at];
    let id = parts.positions.len() as u32;
    parts.push_vertex(p, n, uv, point);
    id
}
