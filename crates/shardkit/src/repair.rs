//! Repairing open or dirty meshes so that they can be cut into closed pieces.
//!
//! The documented choice for open input: [`plane_split`](crate::plane_split) needs a
//! closed mesh for capped pieces, so an open mesh is either cut without caps
//! (`CutOptions { caps: None }`) or repaired first. `repair` welds points first (as a
//! [`Solid`](crate::Solid) does, so seams that differ by rounding are joined, never
//! filled), drops degenerate and duplicate triangles, then closes every hole of at most `max_hole_edges` edges: the
//! hole's loop is projected on its Newell plane and triangulated by the constrained
//! Delaunay triangulation, or, if that projection folds over, fanned from its centroid.
//! A hole whose fill would have a zero-area triangle (a collinear loop) is left open. It
//! never moves an existing vertex, and drops vertices that no triangle uses.

use crate::cdt;
use crate::invariants::is_degenerate;
use crate::mesh::{FastMap, Mesh, MeshParts};
use crate::plane::{cross, dot, norm, scale, sub};
use crate::predicates;
use crate::weld::{self, Weld};
use std::collections::HashSet;
use std::fmt;

/// Options of [`repair`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepairOptions {
    /// Holes with at most this many boundary edges are closed; larger ones stay open.
    pub max_hole_edges: usize,
    /// How points are welded first, so that a seam split by rounding is joined, not
    /// filled as a hole ([`Weld::Auto`] unless set).
    pub weld: Weld,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            max_hole_edges: 1000,
            weld: Weld::Auto,
        }
    }
}

/// What [`repair`], or the welding of [`Solid::with_options`](crate::Solid::with_options),
/// changed.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RepairReport {
    /// Points joined into another because their positions were within the weld
    /// tolerance.
    pub points_welded: usize,
    /// Triangles removed because two of their corners are one point (after welding).
    pub collapsed_removed: usize,
    /// Zero-area triangles with three distinct collinear points, removed by splitting
    /// the neighbour across their long edge.
    pub slivers_split: usize,
    /// Zero-area triangles removed (by [`repair`]).
    pub degenerate_removed: usize,
    /// Triangles removed because another used the same three points (or, when welding,
    /// the same three in reverse: both go).
    pub duplicates_removed: usize,
    /// Holes closed.
    pub holes_closed: usize,
    /// Triangles added to close them.
    pub triangles_added: usize,
    /// Holes left open because they were larger than `max_hole_edges`, or their
    /// boundary is not a simple loop.
    pub holes_left: usize,
}

/// Why a mesh could not be repaired.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RepairError {
    /// Nothing is left once degenerate and duplicate triangles are removed.
    NothingLeft,
}

impl fmt::Display for RepairError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RepairError::NothingLeft => {
                write!(
                    f,
                    "no triangle is left after removing degenerate and duplicate ones"
                )
            }
        }
    }
}

impl std::error::Error for RepairError {}

impl RepairReport {
    /// Whether nothing was changed.
    pub fn is_empty(&self) -> bool {
        *self == RepairReport::default()
    }
}

/// Repairs a mesh as the module docs say, and reports what it did.
pub fn repair(mesh: &Mesh, options: &RepairOptions) -> Result<(Mesh, RepairReport), RepairError> {
    let mut report = RepairReport::default();
    let welded;
    let mesh = match weld::tolerance(mesh, options.weld) {
        Some(tol) => {
            welded = weld::weld_within(mesh.clone(), tol, &mut report).0;
            &welded
        }
        None => mesh,
    };
    let mut seen: HashSet<[u32; 3], std::hash::BuildHasherDefault<crate::mesh::FastHasher>> =
        HashSet::default();
    let mut keep = Vec::with_capacity(mesh.triangles.len());
    for t in 0..mesh.triangles.len() {
        if is_degenerate(mesh, t) {
            report.degenerate_removed += 1;
            continue;
        }
        let mut p = mesh.triangles[t].map(|v| mesh.points[v as usize]);
        p.sort_unstable();
        if !seen.insert(p) {
            report.duplicates_removed += 1;
            continue;
        }
        keep.push(t as u32);
    }
    if keep.is_empty() {
        return Err(RepairError::NothingLeft);
    }
    let base = if keep.len() == mesh.triangles.len() {
        mesh.clone()
    } else {
        mesh.extract(&keep)
    };
    Ok(close_holes(&base, options.max_hole_edges, report))
}

/// Boundary loops as point sequences, each following the mesh's boundary edges `a → b`.
/// Returns the loops and how many boundary edges could not be chained.
fn boundary_loops(mesh: &Mesh) -> (Vec<Vec<u32>>, usize) {
    let mut directed: FastMap<u64, i32> = FastMap::default();
    for t in &mesh.triangles {
        let p = t.map(|v| mesh.points[v as usize]);
        for k in 0..3 {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
            *directed.entry(key).or_insert(0) += if a < b { 1 } else { -1 };
        }
    }
    // Outgoing boundary edges per point, in a deterministic order.
    let mut edges: Vec<[u32; 2]> = Vec::new();
    for (&k, &n) in &directed {
        let (lo, hi) = ((k >> 32) as u32, k as u32);
        match n {
            1 => edges.push([lo, hi]),
            -1 => edges.push([hi, lo]),
            _ => {}
        }
    }
    edges.sort_unstable();
    let mut used = vec![false; edges.len()];
    let mut loops = Vec::new();
    let mut stray = 0;
    for start in 0..edges.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let first = edges[start][0];
        let mut lp = vec![first];
        let mut at = edges[start][1];
        let mut closed = false;
        while lp.len() <= edges.len() {
            if at == first {
                closed = true;
                break;
            }
            lp.push(at);
            let lo = edges.partition_point(|e| e[0] < at);
            match (lo..edges.len())
                .take_while(|&i| edges[i][0] == at)
                .find(|&i| !used[i])
            {
                Some(i) => {
                    used[i] = true;
                    at = edges[i][1];
                }
                None => break,
            }
        }
        if closed {
            loops.push(lp);
        } else {
            stray += lp.len();
        }
    }
    (loops, stray)
}

fn close_holes(mesh: &Mesh, max_edges: usize, mut report: RepairReport) -> (Mesh, RepairReport) {
    let (loops, stray) = boundary_loops(mesh);
    if loops.is_empty() {
        report.holes_left += usize::from(stray > 0);
        return (mesh.clone().compacted(), report);
    }
    // A representative vertex and material per point.
    let mut rep = vec![u32::MAX; mesh.point_count()];
    for (v, &p) in mesh.points.iter().enumerate() {
        if rep[p as usize] == u32::MAX {
            rep[p as usize] = v as u32;
        }
    }
    let mut parts = MeshParts::with_capacity(mesh, mesh.positions.len(), mesh.triangles.len());
    for v in 0..mesh.positions.len() {
        parts.push_vertex_from(mesh, v, mesh.points[v]);
    }
    parts.point_count = mesh.point_count;
    parts.triangles.extend_from_slice(&mesh.triangles);
    parts.materials.extend_from_slice(&mesh.materials);
    let material = mesh.materials.first().copied().unwrap_or(0);
    let pos = |p: u32| mesh.positions[rep[p as usize] as usize].map(|c| c as f64);
    for lp in &loops {
        if lp.len() > max_edges || lp.len() < 3 {
            report.holes_left += 1;
            continue;
        }
        // The fill runs against the boundary: b → a for each boundary edge a → b.
        let fill: Vec<u32> = lp.iter().rev().copied().collect();
        let mut newell = [0.0f64; 3];
        let centre = {
            let mut c = [0.0; 3];
            for &p in &fill {
                let q = pos(p);
                for k in 0..3 {
                    c[k] += q[k] / fill.len() as f64;
                }
            }
            c
        };
        for i in 0..fill.len() {
            let a = sub(pos(fill[i]), centre);
            let b = sub(pos(fill[(i + 1) % fill.len()]), centre);
            let c = cross(a, b);
            for k in 0..3 {
                newell[k] += c[k];
            }
        }
        let len = norm(newell);
        let normal = if len > 0.0 {
            scale(newell, 1.0 / len)
        } else {
            [0.0, 0.0, 1.0]
        };
        let nf = normal.map(|c| c as f32);
        // The fill as triangles of loop positions (0..n) and, for a fan, the centroid (n).
        let n = fill.len() as u32;
        let centre32 = centre.map(|x| x as f32);
        let (tris, fan) = match triangulate_hole(&fill, normal, centre, &pos) {
            Some(t) => (t, false),
            None => ((0..n).map(|i| [i, (i + 1) % n, n]).collect(), true),
        };
        // A hole whose fill would have a zero-area triangle (its loop is collinear, as a
        // T-junction's crack is) stays open rather than gain a degenerate face.
        let corner = |i: u32| {
            if i == n {
                centre32.map(|c| c as f64)
            } else {
                pos(fill[i as usize])
            }
        };
        if tris
            .iter()
            .any(|t| predicates::collinear3d(corner(t[0]), corner(t[1]), corner(t[2])))
        {
            report.holes_left += 1;
            continue;
        }
        // One new vertex per loop point (and the centroid of a fan), with the fill's normal.
        let first = parts.positions.len() as u32;
        for &p in &fill {
            parts.push_vertex(mesh.positions[rep[p as usize] as usize], nf, [0.0, 0.0], p);
        }
        if fan {
            let cpt = parts.point_count;
            parts.point_count += 1;
            parts.push_vertex(centre32, nf, [0.0, 0.0], cpt);
        }
        let tris: Vec<[u32; 3]> = tris.into_iter().map(|t| t.map(|i| first + i)).collect();
        report.triangles_added += tris.len();
        for t in tris {
            parts.triangles.push(t);
            parts.materials.push(material);
        }
        report.holes_closed += 1;
    }
    report.holes_left += usize::from(stray > 0);
    (parts.finish_compact(), report)
}

/// Triangulates a hole loop (counter-clockwise about `normal`) in its plane; `None` if the
/// projection is not a simple polygon or would leave a point out.
fn triangulate_hole(
    fill: &[u32],
    normal: [f64; 3],
    centre: [f64; 3],
    pos: &impl Fn(u32) -> [f64; 3],
) -> Option<Vec<[u32; 3]>> {
    let axis = if normal[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u = cross(axis, normal);
    let u = scale(u, 1.0 / norm(u));
    let v = cross(normal, u);
    let pts: Vec<[f64; 2]> = fill
        .iter()
        .map(|&p| {
            let d = sub(pos(p), centre);
            [dot(d, u), dot(d, v)]
        })
        .collect();
    let n = fill.len() as u32;
    let cons: Vec<[u32; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let tris = cdt::triangulate_constrained(&pts, &cons).ok()?;
    // Every loop point used, and the fill's triangle count for a simple polygon.
    if tris.len() != fill.len() - 2 {
        return None;
    }
    let mut used = vec![false; fill.len()];
    for t in &tris {
        for &i in t {
            used[i as usize] = true;
        }
    }
    used.iter().all(|&u| u).then_some(tris)
}
