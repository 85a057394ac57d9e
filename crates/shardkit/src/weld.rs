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
//!    transitively (union-find over a uniform grid of cells 16 tolerances wide, so each
//!    point looks at one to eight cells). Every vertex of a joined group takes the
//!    position of the group's first point, bit for bit; normals and UVs stay per vertex,
//!    so seams stay split for rendering. From here on positions are exact input again.
//! 2. **Collapsed triangles** (two corners on one point) are dropped; an edge collapse
//!    keeps a closed surface closed.
//! 3. **Duplicate triangles** (only looked for when the mesh is not closed): a triangle
//!    whose three points another has in the same order is dropped, and a triangle with
//!    its exact reverse (a zero-thickness fin) is dropped with it.
//! 4. **Slivers** (three distinct collinear points, only looked for when an exact test
//!    finds one): the neighbour across the sliver's long edge is split at its middle
//!    point, which closes the surface without it (Botsch et al. 2010, 3.3.2).
//!
//! The default tolerance is `2 · f32::EPSILON · max |coordinate|`: two roundings to
//! `f32` of the same value at the mesh's largest magnitude, so it joins what rounding
//! split and nothing a `f32` mesh can tell apart on purpose.

use crate::islands::UnionFind;
use crate::mesh::{FastMap, Mesh, MeshParts};
use crate::predicates;
use crate::repair::RepairReport;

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
        Some(tol) => weld_within(mesh.clone(), tol, &mut report),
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
/// the module docs say; adds what it did to `report`. Returns the mesh unchanged (moved,
/// not copied) when there was nothing to do.
pub(crate) fn weld_within(mesh: Mesh, tol: f64, report: &mut RepairReport) -> Mesh {
    let mesh = join_points(mesh, tol, report);
    let mesh = drop_collapsed(mesh, report);
    let mesh = if crate::check_closed(&mesh).is_err() {
        drop_duplicates(mesh, report)
    } else {
        mesh
    };
    if crate::check_degenerate(&mesh).is_err() {
        split_slivers(mesh, report)
    } else {
        mesh
    }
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
fn join_within(mesh: &Mesh, first: &[u32], tol: f64) -> Option<(Vec<u32>, Vec<u32>, u32)> {
    let n = first.len();
    let pos: Vec<[f64; 3]> = first
        .iter()
        .map(|&v| mesh.positions[v as usize].map(|c| c as f64))
        .collect();
    let largest = pos.iter().flatten().fold(0.0f64, |m, c| m.max(c.abs()));
    // Cells 16 tolerances wide (coarser only where coordinates would overflow i64).
    let cell = (16.0 * tol).max(largest / (1u64 << 40) as f64);
    let key = |c: f64| (c / cell).floor() as i64;
    let mut heads: FastMap<[i64; 3], u32> = FastMap::default();
    heads.reserve(n);
    let mut next = vec![u32::MAX; n];
    let mut uf = UnionFind::new(n);
    let mut joined = false;
    for p in 0..n {
        let q = pos[p];
        let lo = q.map(|c| key(c - tol));
        let hi = q.map(|c| key(c + tol));
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let mut at = heads.get(&[x, y, z]).copied().unwrap_or(u32::MAX);
                    while at != u32::MAX {
                        let r = pos[at as usize];
                        if (0..3).all(|k| (q[k] - r[k]).abs() <= tol) {
                            uf.union(p as u32, at);
                            joined = true;
                        }
                        at = next[at as usize];
                    }
                }
            }
        }
        let head = heads.entry(q.map(key)).or_insert(u32::MAX);
        next[p] = *head;
        *head = p as u32;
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
    let collapsed = |t: usize| {
        let p = mesh.triangles[t].map(|v| mesh.points[v as usize]);
        p[0] == p[1] || p[1] == p[2] || p[2] == p[0]
    };
    let dropped = (0..mesh.triangles.len()).filter(|&t| collapsed(t)).count();
    if dropped == 0 {
        return mesh;
    }
    report.collapsed_removed += dropped;
    let keep: Vec<bool> = (0..mesh.triangles.len()).map(|t| !collapsed(t)).collect();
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
