//! Splitting a closed mesh by a plane into two closed pieces (thesis 3.1, 3.1.1, 3.2).
//!
//! One pass classifies every point exactly (above, on, below); triangles that straddle
//! the plane are split, with one new vertex per cut *edge* found through an
//! edge-to-vertex map keyed by point ids (never by rounded positions). Each split
//! triangle adds one directed segment to the cut's boundary; the segments, chained by
//! point id, are the constraints of the cap, which [`crate::cdt`] triangulates (Sloan
//! 1987/1992) once for both pieces.
//!
//! Degenerate cases are resolved by rule, not by tolerance:
//! - a point whose cut vertex would land within a few `f32` ulps of it (or where two cut
//!   vertices of one triangle would nearly meet) is treated as lying on the plane, so no
//!   split produces a zero-length edge or a sliver `f32` cannot represent. This is a rule
//!   about constructing rounded output, not a sign test: every side test stays exact;
//!   only points within `f32` resolution of the plane move onto it;
//! - an edge lying in the plane is not split; a face lying in the plane goes to the piece
//!   its normal points away from (a face facing up is the top of the piece below), and its
//!   edges cancel the cap boundary there, so the cap covers only what the face does not.

use crate::cdt::{self, CdtError};
use crate::mesh::{FastMap, Mesh, MeshParts, INSIDE_MATERIAL};
use crate::plane::{self, Plane};
use crate::predicates::{self, Sign};
use std::fmt;

/// How cap (inside) faces are made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CapOptions {
    /// Material index of cap triangles.
    pub material: u32,
    /// Planar UVs of cap vertices are `world_coordinate_in_plane * uv_scale + uv_offset`.
    pub uv_scale: f32,
    /// See `uv_scale`.
    pub uv_offset: [f32; 2],
}

impl Default for CapOptions {
    fn default() -> Self {
        CapOptions {
            material: INSIDE_MATERIAL,
            uv_scale: 1.0,
            uv_offset: [0.0, 0.0],
        }
    }
}

/// Options of [`plane_split`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutOptions {
    /// Close each piece with a cap (`Some`, the default), or leave the cut open, as for
    /// open surfaces (`None`).
    pub caps: Option<CapOptions>,
}

impl Default for CutOptions {
    fn default() -> Self {
        CutOptions {
            caps: Some(CapOptions::default()),
        }
    }
}

/// The two sides of a cut. A side the mesh does not reach is `None`.
#[derive(Clone, Debug, PartialEq)]
pub struct Split {
    /// The piece on the side the normal points away from.
    pub below: Option<Mesh>,
    /// The piece on the side the normal points to.
    pub above: Option<Mesh>,
}

/// Why a cut could not close its pieces.
#[derive(Clone, Debug, PartialEq)]
pub enum CutError {
    /// The cut's boundary does not form closed loops at this point (an index into the
    /// input's points, or a new cut point numbered from `point_count()` on): the mesh is
    /// open or non-manifold where the plane crosses it. Repair it or cut without caps.
    OpenBoundary {
        /// The point where the boundary ends.
        point: u32,
    },
    /// An edge on the cut is used more than twice in one direction: the mesh is
    /// non-manifold or inconsistently oriented there.
    NonManifold {
        /// One end of the edge (a point id as in `OpenBoundary`).
        point: u32,
    },
    /// The cut's boundary loops cross or overlap near `near`: the mesh passes through
    /// itself there (see [`crate::check_self_intersections`]), so its inside is not
    /// defined and no closed pieces exist. A slightly different plane may avoid it.
    SelfIntersecting {
        /// A point on the plane where the loops cross.
        near: [f64; 3],
    },
    /// Two cap points coincide in the plane, so the cap would leave a crack there.
    DegenerateCap {
        /// The point left out (a point id as in `OpenBoundary`).
        point: u32,
    },
    /// The cap polygon could not be triangulated (for example, a self-intersecting mesh
    /// gives crossing boundary loops).
    Cap(CdtError),
}

impl fmt::Display for CutError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CutError::OpenBoundary { point } => write!(
                f,
                "the cut boundary is open at point {point}: the mesh is open or non-manifold along the cut (repair it, or cut without caps)"
            ),
            CutError::NonManifold { point } => write!(
                f,
                "the cut meets a non-manifold or inconsistently oriented edge at point {point}"
            ),
            CutError::SelfIntersecting { near } => write!(
                f,
                "the mesh passes through itself where the cut crosses it, near {near:?}"
            ),
            CutError::DegenerateCap { point } => {
                write!(f, "cap point {point} coincides with another in the plane")
            }
            CutError::Cap(e) => write!(f, "cap triangulation failed: {e}"),
        }
    }
}

impl std::error::Error for CutError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CutError::Cap(e) => Some(e),
            _ => None,
        }
    }
}

impl From<CdtError> for CutError {
    fn from(e: CdtError) -> Self {
        CutError::Cap(e)
    }
}

#[inline]
fn to64(p: [f32; 3]) -> [f64; 3] {
    [p[0] as f64, p[1] as f64, p[2] as f64]
}

#[inline]
fn edge_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    ((lo as u64) << 32) | hi as u64
}

/// A vertex made where a cut crosses an edge.
#[derive(Clone, Copy)]
struct CutPoint {
    position: [f32; 3],
    /// Parameter from the lower point id towards the higher.
    s: f64,
}

/// Where the plane crosses the point edge `lo–hi` (`lo < hi` canonical), rounded to f32.
fn intersect(plane: &Plane, a: [f32; 3], b: [f32; 3]) -> CutPoint {
    let (pa, pb) = (to64(a), to64(b));
    let da = plane.signed_distance(pa);
    let db = plane.signed_distance(pb);
    let denom = da - db;
    let s = if denom != 0.0 {
        (da / denom).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let p = plane::add(pa, plane::scale(plane::sub(pb, pa), s));
    CutPoint {
        position: [p[0] as f32, p[1] as f32, p[2] as f32],
        s,
    }
}

/// Per-point sides and representative vertices of a mesh against a plane.
struct Classified {
    side: Vec<i8>,
    rep: Vec<u32>,
}

/// Classifies every point; also returns each vertex's side. Vertices of one point have
/// bit-identical positions, so they get the same side.
fn classify(mesh: &Mesh, plane: &Plane) -> (Classified, Vec<i8>) {
    let mut vs: Vec<i8> = mesh
        .positions
        .iter()
        .map(|&p| plane.side_filter(to64(p)))
        .collect();
    for (s, &p) in vs.iter_mut().zip(&mesh.positions) {
        if *s == 2 {
            *s = plane.side(to64(p)) as i8;
        }
    }
    let n = mesh.point_count as usize;
    let mut side = vec![0i8; n];
    let mut rep = vec![0u32; n];
    for (v, (&p, &s)) in mesh.points.iter().zip(&vs).enumerate() {
        side[p as usize] = s;
        rep[p as usize] = v as u32;
    }
    (Classified { side, rep }, vs)
}

/// The point-edge cut of `a–b`: computed from the lower point id, so that seam duplicates
/// of one edge get bit-identical positions.
fn point_cut(mesh: &Mesh, c: &Classified, plane: &Plane, pa: u32, pb: u32) -> CutPoint {
    let (lo, hi) = if pa < pb { (pa, pb) } else { (pb, pa) };
    intersect(
        plane,
        mesh.positions[c.rep[lo as usize] as usize],
        mesh.positions[c.rep[hi as usize] as usize],
    )
}

/// How close, in `f32` ulps of the coordinates' magnitude, a cut vertex may come to an
/// existing point before that point is taken to lie on the plane.
const SNAP_ULPS: f32 = 4.0;

/// Whether `x` is within [`SNAP_ULPS`] ulps of `p` in every coordinate.
#[inline]
fn near(x: [f32; 3], p: [f32; 3]) -> bool {
    let m = p
        .iter()
        .chain(&x)
        .fold(0f32, |m, c| m.max(c.abs()))
        .max(f32::MIN_POSITIVE);
    // The ulp at m: 2^exponent(m) · 2^-23.
    let ulp = f32::from_bits(m.to_bits() & 0x7f80_0000) * f32::EPSILON;
    (0..3).all(|k| (x[k] - p[k]).abs() <= SNAP_ULPS * ulp)
}

/// Moves points onto the plane where a cut vertex would come within [`SNAP_ULPS`] of them
/// (so no split makes a sliver that `f32` cannot represent); returns the
/// triangles that still straddle the plane, and whether any point moved.
fn snap(
    mesh: &Mesh,
    c: &mut Classified,
    plane: &Plane,
    mut crossing: Vec<u32>,
) -> (Vec<u32>, bool) {
    let mut any = false;
    loop {
        let mut changed = false;
        crossing.retain(|&t| {
            let tri = mesh.triangles[t as usize];
            let p = tri.map(|v| mesh.points[v as usize]);
            let s = p.map(|q| c.side[q as usize]);
            if !(s.contains(&1) && s.contains(&-1)) {
                return false;
            }
            let mut cuts = [None; 3];
            for (k, cut) in cuts.iter_mut().enumerate() {
                let (a, b) = (k, (k + 1) % 3);
                if s[a] * s[b] < 0 {
                    let cp = point_cut(mesh, c, plane, p[a], p[b]);
                    let (pa, pb) = (
                        mesh.positions[tri[a] as usize],
                        mesh.positions[tri[b] as usize],
                    );
                    let (na, nb) = (near(cp.position, pa), near(cp.position, pb));
                    let e = match (na, nb) {
                        (true, true) => {
                            // A tiny edge: the end nearer the plane goes onto it.
                            let da = plane.signed_distance(to64(pa)).abs();
                            let db = plane.signed_distance(to64(pb)).abs();
                            Some(if da <= db { a } else { b })
                        }
                        (true, false) => Some(a),
                        (false, true) => Some(b),
                        (false, false) => None,
                    };
                    if let Some(e) = e {
                        c.side[p[e] as usize] = 0;
                        changed = true;
                    }
                    *cut = Some(cp.position);
                }
            }
            // Two cut vertices of one triangle that (nearly) meet: the corner they
            // surround is on the plane.
            for k in 0..3 {
                let prev = (k + 2) % 3;
                if let (Some(x), Some(y)) = (cuts[k], cuts[prev]) {
                    if near(x, y) {
                        c.side[p[k] as usize] = 0;
                        changed = true;
                    }
                }
            }
            true
        });
        if !changed {
            return (crossing, any);
        }
        any = true;
    }
}

/// The new vertices made on cut edges, shared by both pieces.
struct CutVertices {
    base: u32,
    position: Vec<[f32; 3]>,
    normal: Vec<[f32; 3]>,
    uv: Vec<[f32; 2]>,
    point: Vec<u32>,
}

/// What goes into one side's piece.
#[derive(Default)]
struct Side {
    /// Input triangles kept whole.
    whole: Vec<u32>,
    /// Parts of split triangles, in combined indices (input vertices, then cut vertices),
    /// with their material.
    split: Vec<([u32; 3], u32)>,
    /// Directed boundary segments of the cap (global point ids).
    segments: Vec<[u32; 2]>,
}

impl Side {
    /// The cap boundary: segments with opposite pairs cancelled, sorted.
    fn boundary(&self) -> Result<Vec<[u32; 2]>, CutError> {
        let mut net: FastMap<u64, i32> = FastMap::default();
        net.reserve(self.segments.len());
        for &[a, b] in &self.segments {
            *net.entry(edge_key(a, b)).or_insert(0) += if a < b { 1 } else { -1 };
        }
        let mut out = Vec::with_capacity(net.len());
        for (&k, &n) in &net {
            let (lo, hi) = ((k >> 32) as u32, k as u32);
            match n {
                0 => {}
                1 => out.push([lo, hi]),
                -1 => out.push([hi, lo]),
                _ => return Err(CutError::NonManifold { point: lo }),
            }
        }
        out.sort_unstable();
        Ok(out)
    }
}

/// Builds one piece: the input vertices it uses (in input order), then every cut
/// vertex, then its cap.
struct PieceBuilder {
    parts: MeshParts,
    /// Global point (input points, then cut points) → piece point.
    point_remap: Vec<u32>,
}

impl PieceBuilder {
    #[inline]
    fn point(&mut self, global: u32) -> u32 {
        let slot = &mut self.point_remap[global as usize];
        if *slot == u32::MAX {
            *slot = self.parts.point_count;
            self.parts.point_count += 1;
        }
        *slot
    }
}

/// `vs` are the vertices' sides: a vertex off the plane belongs to its side, one on it
/// to each side whose triangles use it (`used`).
fn build_side(
    mesh: &Mesh,
    cuts: &CutVertices,
    vs: &[i8],
    used: &[u8],
    bit: u8,
    side: &Side,
    points: usize,
) -> PieceBuilder {
    // The input vertices this side uses, in input order, gathered buffer by buffer.
    let mut remap = vec![0u32; mesh.positions.len()];
    let mut sel: Vec<u32> = Vec::with_capacity(mesh.positions.len() / 2 + 16);
    let own: i8 = if bit == 1 { -1 } else { 1 };
    for (v, (&u, &s)) in used.iter().zip(vs).enumerate() {
        if s == own || u & bit != 0 {
            remap[v] = sel.len() as u32;
            sel.push(v as u32);
        }
    }
    let nv = sel.len() + cuts.position.len();
    let nt = side.whole.len() + side.split.len();
    let mut b = PieceBuilder {
        parts: MeshParts::with_capacity(mesh, nv, nt),
        point_remap: vec![u32::MAX; points],
    };
    b.parts
        .positions
        .extend(sel.iter().map(|&v| mesh.positions[v as usize]));
    if let (Some(out), Some(inp)) = (&mut b.parts.normals, &mesh.normals) {
        out.extend(sel.iter().map(|&v| inp[v as usize]));
    }
    if let (Some(out), Some(inp)) = (&mut b.parts.uvs, &mesh.uvs) {
        out.extend(sel.iter().map(|&v| inp[v as usize]));
    }
    for &v in &sel {
        let pt = b.point(mesh.points[v as usize]);
        b.parts.points.push(pt);
    }
    let cut_base = b.parts.positions.len() as u32;
    for k in 0..cuts.position.len() {
        let pt = b.point(cuts.point[k]);
        let n = cuts.normal.get(k).copied().unwrap_or_default();
        let uv = cuts.uv.get(k).copied().unwrap_or_default();
        b.parts.push_vertex(cuts.position[k], n, uv, pt);
    }
    b.parts.triangles.extend(
        side.whole
            .iter()
            .map(|&t| mesh.triangles[t as usize].map(|v| remap[v as usize])),
    );
    b.parts
        .materials
        .extend(side.whole.iter().map(|&t| mesh.materials[t as usize]));
    for &(tri, mat) in &side.split {
        b.parts.triangles.push(tri.map(|v| {
            if v < cuts.base {
                remap[v as usize]
            } else {
                cut_base + (v - cuts.base)
            }
        }));
        b.parts.materials.push(mat);
    }
    b
}

/// Bit of a side in a triangle's side mask.
#[inline]
fn side_bit(s: i8) -> u8 {
    1u8 << (s + 1) as u8
}

/// Puts every triangle that does not straddle the plane on its side (marking its
/// on-plane vertices in `used`: bit 1 below, bit 2 above; and recording its on-plane
/// edges as cap segments), and lists the straddling ones in `crossing`.
fn assign_whole(
    mesh: &Mesh,
    plane: &Plane,
    vs: &[i8],
    used: &mut [u8],
    below: &mut Side,
    above: &mut Side,
    crossing: &mut Vec<u32>,
) {
    below.whole.reserve(mesh.triangles.len());
    above.whole.reserve(mesh.triangles.len());
    for (t, &tri) in mesh.triangles.iter().enumerate() {
        let s = tri.map(|v| vs[v as usize]);
        let mask = side_bit(s[0]) | side_bit(s[1]) | side_bit(s[2]);
        if mask & 5 == 5 {
            crossing.push(t as u32);
            continue;
        }
        let to_below = if mask & 1 != 0 {
            true
        } else if mask & 4 != 0 {
            false
        } else {
            // Coplanar face: it bounds the piece its normal points away from.
            let q = tri.map(|v| to64(mesh.positions[v as usize]));
            let reach = (0..3)
                .map(|k| (q[1][k] - q[0][k]).abs() + (q[2][k] - q[0][k]).abs())
                .fold(f64::MIN_POSITIVE, f64::max);
            let up = plane::add(q[0], plane::scale(plane.normal(), reach));
            predicates::orient3d(q[0], q[1], q[2], up) != Sign::Negative
        };
        let (side, bit) = if to_below {
            (&mut *below, 1)
        } else {
            (&mut *above, 2)
        };
        side.whole.push(t as u32);
        if mask & 2 != 0 {
            // Vertices off the plane belong to their side anyway; mark those on it.
            for &v in &tri {
                used[v as usize] |= bit;
            }
            let p = tri.map(|v| mesh.points[v as usize]);
            for k in 0..3 {
                let (a, b) = (k, (k + 1) % 3);
                if s[a] == 0 && s[b] == 0 {
                    side.segments
                        .push(if to_below { [p[b], p[a]] } else { [p[a], p[b]] });
                }
            }
        }
    }
}

/// Splits a closed, consistently oriented mesh by `plane`.
///
/// Returns the part below and the part above, each closed by a cap (unless
/// `options.caps` is `None`) whose vertices carry the plane's normal pointing out of
/// the piece and planar UVs. A piece may consist of several islands; see
/// [`crate::split_islands`]. If the mesh lies wholly on one side, that side is the mesh
/// itself and the other is `None`.
///
/// # Errors
/// [`CutError`] when the cut's boundary does not close (open or non-manifold input along
/// the cut) or its cap cannot be triangulated. The pieces are closed whenever the input is
/// closed, consistently oriented, edge-manifold and free of degenerate triangles (see
/// [`crate::check_closed`]).
pub fn plane_split(mesh: &Mesh, plane: &Plane, options: &CutOptions) -> Result<Split, CutError> {
    let (mut c, mut vs) = classify(mesh, plane);
    let any_above = vs.contains(&1);
    let any_below = vs.contains(&-1);
    if !any_below || !any_above {
        let whole = Some(mesh.clone());
        return Ok(if any_below {
            Split {
                below: whole,
                above: None,
            }
        } else {
            Split {
                below: None,
                above: whole,
            }
        });
    }

    let mut used = vec![0u8; mesh.positions.len()];
    let mut below = Side::default();
    let mut above = Side::default();
    let mut crossing = Vec::new();
    assign_whole(
        mesh,
        plane,
        &vs,
        &mut used,
        &mut below,
        &mut above,
        &mut crossing,
    );
    let (crossing, snapped) = snap(mesh, &mut c, plane, crossing);
    if snapped {
        // Rare: a point moved onto the plane, so redo the whole-triangle pass.
        for (s, &p) in vs.iter_mut().zip(&mesh.points) {
            *s = c.side[p as usize];
        }
        used.fill(0);
        below = Side::default();
        above = Side::default();
        let mut again = Vec::new();
        assign_whole(
            mesh, plane, &vs, &mut used, &mut below, &mut above, &mut again,
        );
        debug_assert_eq!(again, crossing);
    }

    // Cut vertices: one point per crossed point edge, one vertex per crossed vertex edge.
    let base = mesh.positions.len() as u32;
    let mut cuts = CutVertices {
        base,
        position: Vec::with_capacity(crossing.len()),
        normal: Vec::new(),
        uv: Vec::new(),
        point: Vec::with_capacity(crossing.len()),
    };
    let mut point_edges: FastMap<u64, (u32, CutPoint)> = FastMap::default();
    let mut vertex_edges: FastMap<u64, u32> = FastMap::default();
    point_edges.reserve(crossing.len());
    vertex_edges.reserve(crossing.len());
    // Per crossing triangle: the cut vertex on each edge (u32::MAX where none).
    let mut tri_cuts: Vec<[u32; 3]> = Vec::with_capacity(crossing.len());
    let mut next_point = mesh.point_count;
    for &t in &crossing {
        let tri = mesh.triangles[t as usize];
        let mut tc = [u32::MAX; 3];
        for k in 0..3 {
            let (va, vb) = (tri[k], tri[(k + 1) % 3]);
            if vs[va as usize] * vs[vb as usize] >= 0 {
                continue;
            }
            let vkey = edge_key(va, vb);
            if let Some(&v) = vertex_edges.get(&vkey) {
                tc[k] = v;
                continue;
            }
            let (pa, pb) = (mesh.points[va as usize], mesh.points[vb as usize]);
            let (gp, cp) = *point_edges.entry(edge_key(pa, pb)).or_insert_with(|| {
                let cp = point_cut(mesh, &c, plane, pa, pb);
                next_point += 1;
                (next_point - 1, cp)
            });
            // Attributes interpolate from the vertex at the lower point id.
            let (v0, v1) = if pa < pb { (va, vb) } else { (vb, va) };
            let s = cp.s as f32;
            if let Some(ns) = &mesh.normals {
                let (n0, n1) = (ns[v0 as usize], ns[v1 as usize]);
                let n = [0, 1, 2].map(|i| n0[i] + (n1[i] - n0[i]) * s);
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                cuts.normal
                    .push(if len > 0.0 { n.map(|x| x / len) } else { n0 });
            }
            if let Some(ts) = &mesh.uvs {
                let (u0, u1) = (ts[v0 as usize], ts[v1 as usize]);
                cuts.uv.push([0, 1].map(|i| u0[i] + (u1[i] - u0[i]) * s));
            }
            let v = base + cuts.position.len() as u32;
            cuts.position.push(cp.position);
            cuts.point.push(gp);
            vertex_edges.insert(vkey, v);
            tc[k] = v;
        }
        tri_cuts.push(tc);
    }
    let mut cut_point_pos = vec![[0.0f32; 3]; (next_point - mesh.point_count) as usize];
    for (gp, cp) in point_edges.values() {
        cut_point_pos[(gp - mesh.point_count) as usize] = cp.position;
    }

    // Split the straddling triangles.
    for (&t, &tc) in crossing.iter().zip(&tri_cuts) {
        let tri = mesh.triangles[t as usize];
        let mat = mesh.materials[t as usize];
        let s = tri.map(|v| vs[v as usize]);
        let p = tri.map(|v| mesh.points[v as usize]);
        let point_of = |v: u32| {
            if v < base {
                mesh.points[v as usize]
            } else {
                cuts.point[(v - base) as usize]
            }
        };
        let mut put = |side: &mut Side, bit: u8, t: [u32; 3]| {
            for &v in &t {
                if v < base {
                    used[v as usize] |= bit;
                }
            }
            side.split.push((t, mat));
        };
        if let Some(o) = (0..3).find(|&k| s[k] == 0) {
            // One vertex on the plane, the other two on opposite sides.
            let (pk, qk) = ((o + 1) % 3, (o + 2) % 3);
            let x = tc[pk];
            let (vo, vp, vq) = (tri[o], tri[pk], tri[qk]);
            let (tp, tq) = ([vo, vp, x], [vo, x, vq]);
            let (px, po) = (point_of(x), p[o]);
            let seg = if s[pk] > 0 {
                put(&mut above, 2, tp);
                put(&mut below, 1, tq);
                [px, po]
            } else {
                put(&mut below, 1, tp);
                put(&mut above, 2, tq);
                [po, px]
            };
            above.segments.push(seg);
            below.segments.push(seg);
        } else {
            // One lone vertex on one side, two on the other.
            let l = (0..3)
                .find(|&k| s[k] != s[(k + 1) % 3] && s[k] != s[(k + 2) % 3])
                .unwrap_or(0);
            let (m1, m2) = ((l + 1) % 3, (l + 2) % 3);
            let x = tc[l]; // on edge l → m1
            let y = tc[m2]; // on edge m2 → l
            let (vl, v1, v2) = (tri[l], tri[m1], tri[m2]);
            let pos = |v: u32| {
                if v < base {
                    mesh.positions[v as usize]
                } else {
                    cuts.position[(v - base) as usize]
                }
            };
            let d2 = |a: [f32; 3], b: [f32; 3]| {
                (0..3).map(|i| ((a[i] - b[i]) as f64).powi(2)).sum::<f64>()
            };
            // Split the quad along its shorter diagonal.
            let quad = if d2(pos(x), pos(v2)) <= d2(pos(v1), pos(y)) {
                [[x, v1, v2], [x, v2, y]]
            } else {
                [[x, v1, y], [y, v1, v2]]
            };
            let (px, py) = (point_of(x), point_of(y));
            let seg = if s[l] > 0 {
                put(&mut above, 2, [vl, x, y]);
                put(&mut below, 1, quad[0]);
                put(&mut below, 1, quad[1]);
                [px, py]
            } else {
                put(&mut below, 1, [vl, x, y]);
                put(&mut above, 2, quad[0]);
                put(&mut above, 2, quad[1]);
                [py, px]
            };
            above.segments.push(seg);
            below.segments.push(seg);
        }
    }

    let points = next_point as usize;
    let mut below_piece = build_side(mesh, &cuts, &vs, &used, 1, &below, points);
    let mut above_piece = build_side(mesh, &cuts, &vs, &used, 2, &above, points);

    if let Some(cap) = options.caps {
        let point_pos = |g: u32| -> [f32; 3] {
            if g < mesh.point_count {
                mesh.positions[c.rep[g as usize] as usize]
            } else {
                cut_point_pos[(g - mesh.point_count) as usize]
            }
        };
        let lower = below.boundary()?;
        let upper = above.boundary()?;
        let lower_tris = triangulate_cap(&lower, plane, &point_pos)?;
        let upper_tris = if upper == lower {
            None
        } else {
            Some(triangulate_cap(&upper, plane, &point_pos)?)
        };
        add_cap(
            &mut below_piece,
            &lower,
            &lower_tris,
            plane,
            &cap,
            &point_pos,
            false,
        );
        let (useg, utris) = match &upper_tris {
            Some(t) => (&upper, t),
            None => (&lower, &lower_tris),
        };
        add_cap(&mut above_piece, useg, utris, plane, &cap, &point_pos, true);
    }

    let finish = |b: PieceBuilder| {
        if b.parts.triangles.is_empty() {
            None
        } else {
            Some(b.parts.finish())
        }
    };
    let split = Split {
        below: finish(below_piece),
        above: finish(above_piece),
    };
    // A valid input must give closed pieces: anything else is a bug here.
    #[cfg(debug_assertions)]
    if options.caps.is_some()
        && crate::invariants::check_closed(mesh).is_ok()
        && crate::invariants::check_degenerate(mesh).is_ok()
    {
        for piece in [&split.below, &split.above].into_iter().flatten() {
            debug_assert_eq!(crate::invariants::check_closed(piece), Ok(()));
        }
    }
    Ok(split)
}

/// Triangulates a cap from its directed boundary segments (interior on the left seen from
/// above the plane); returns triangles as indices into the sorted unique point list of
/// `segments`, counter-clockwise seen from above.
fn triangulate_cap(
    segments: &[[u32; 2]],
    plane: &Plane,
    point_pos: &impl Fn(u32) -> [f32; 3],
) -> Result<Vec<[u32; 3]>, CutError> {
    if segments.is_empty() {
        return Ok(Vec::new());
    }
    let (ids, local) = local_points(segments);
    // Every point must have as many segments leaving as arriving.
    let mut degree = vec![0i32; ids.len()];
    for s in &local {
        degree[s[0] as usize] += 1;
        degree[s[1] as usize] -= 1;
    }
    if let Some(i) = degree.iter().position(|&d| d != 0) {
        return Err(CutError::OpenBoundary { point: ids[i] });
    }
    let pts: Vec<[f64; 2]> = ids
        .iter()
        .map(|&g| plane.project(to64(point_pos(g))))
        .collect();
    let at = |segs: &[usize]| {
        let mut c = [0.0; 3];
        let mut n = 0.0;
        for &i in segs {
            for &v in &local[i] {
                let p = point_pos(ids[v as usize]);
                for k in 0..3 {
                    c[k] += p[k] as f64;
                }
                n += 1.0;
            }
        }
        c.map(|x| x / n)
    };
    let tris = match cdt::triangulate_constrained(&pts, &local) {
        Ok(t) => t,
        Err(CdtError::CrossingConstraints { first, second }) => {
            return Err(CutError::SelfIntersecting {
                near: at(&[first, second]),
            })
        }
        Err(CdtError::InconsistentConstraints { constraint }) => {
            return Err(CutError::SelfIntersecting {
                near: at(&[constraint]),
            })
        }
        Err(e) => return Err(e.into()),
    };
    // A point that the triangulation merged away would leave a crack.
    let mut used = vec![false; ids.len()];
    for t in &tris {
        for &v in t {
            used[v as usize] = true;
        }
    }
    if let Some(i) = used.iter().position(|&u| !u) {
        return Err(CutError::DegenerateCap { point: ids[i] });
    }
    Ok(tris)
}

/// Sorted unique point ids of `segments`, and the segments in local indices.
fn local_points(segments: &[[u32; 2]]) -> (Vec<u32>, Vec<[u32; 2]>) {
    let mut ids: Vec<u32> = segments.iter().flatten().copied().collect();
    ids.sort_unstable();
    ids.dedup();
    let local = segments
        .iter()
        .map(|s| s.map(|g| ids.binary_search(&g).unwrap_or(0) as u32))
        .collect();
    (ids, local)
}

fn add_cap(
    piece: &mut PieceBuilder,
    segments: &[[u32; 2]],
    tris: &[[u32; 3]],
    plane: &Plane,
    cap: &CapOptions,
    point_pos: &impl Fn(u32) -> [f32; 3],
    flip: bool,
) {
    if tris.is_empty() {
        return;
    }
    let (ids, _) = local_points(segments);
    let n = plane.normal();
    let sign = if flip { -1.0 } else { 1.0 };
    let normal = [
        (n[0] * sign) as f32,
        (n[1] * sign) as f32,
        (n[2] * sign) as f32,
    ];
    let first = piece.parts.positions.len() as u32;
    for &g in &ids {
        let p = point_pos(g);
        let uv = plane.planar_uv(to64(p));
        let uv = [
            uv[0] as f32 * cap.uv_scale + cap.uv_offset[0],
            uv[1] as f32 * cap.uv_scale + cap.uv_offset[1],
        ];
        let pt = piece.point(g);
        piece.parts.push_vertex(p, normal, uv, pt);
    }
    for t in tris {
        let t = t.map(|i| first + i);
        piece
            .parts
            .triangles
            .push(if flip { [t[0], t[2], t[1]] } else { t });
        piece.parts.materials.push(cap.material);
    }
}
