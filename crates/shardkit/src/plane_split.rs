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
    /// The cut cannot make closed pieces near `near`: it passes within `f32` resolution
    /// of so many points (a mesh a few ulps across, or coordinates spanning dozens of
    /// orders of magnitude) that rounding its vertices would leave a piece open,
    /// non-manifold or flat there, or exactly through points where the surface touches or
    /// passes through itself. A slightly different plane may avoid it.
    Unrepresentable {
        /// A point of the piece where it would not close.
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
            CutError::Unrepresentable { near } => write!(
                f,
                "the cut cannot make closed pieces near {near:?}: points lie within f32 \
                 resolution of the plane, or on it where the surface touches itself"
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

/// Each vertex's side of the plane, exactly. Vertices of one point have bit-identical
/// positions, so they get the same side.
fn classify(mesh: &Mesh, plane: &Plane) -> Vec<i8> {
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
    vs
}

/// The cut of the edge between vertices `va` and `vb`: computed from the end with the
/// lower point id, so that seam duplicates of one edge get bit-identical positions.
fn point_cut(mesh: &Mesh, plane: &Plane, va: u32, vb: u32) -> CutPoint {
    let (lo, hi) = if mesh.points[va as usize] < mesh.points[vb as usize] {
        (va, vb)
    } else {
        (vb, va)
    };
    intersect(
        plane,
        mesh.positions[lo as usize],
        mesh.positions[hi as usize],
    )
}

/// How close, in `f32` ulps of the coordinates' magnitude, a cut vertex may come to an
/// existing point before that point is taken to lie on the plane.
const SNAP_ULPS: f32 = 4.0;

/// How close, in ulps, a corner must be to two cut vertices that meet around it to be
/// taken to lie on the plane.
const CORNER_ULPS: f32 = 64.0;

/// Whether `x` is within [`SNAP_ULPS`] ulps of `p` in every coordinate.
#[inline]
fn near(x: [f32; 3], p: [f32; 3]) -> bool {
    near_within(x, p, SNAP_ULPS)
}

/// Whether `x` is within `ulps` ulps of `p` in every coordinate.
#[inline]
fn near_within(x: [f32; 3], p: [f32; 3], ulps: f32) -> bool {
    // A compare and select, not `f32::max`: that one is a library call (`fmaxf`) on
    // wasm32, 2.5% of a fracture there. The coordinates are finite, so NaN needs no care.
    let mut m = f32::MIN_POSITIVE;
    for c in p.iter().chain(&x) {
        let a = c.abs();
        if a > m {
            m = a;
        }
    }
    // The ulp at m: 2^exponent(m) · 2^-23.
    let ulp = f32::from_bits(m.to_bits() & 0x7f80_0000) * f32::EPSILON;
    (0..3).all(|k| (x[k] - p[k]).abs() <= ulps * ulp)
}

/// Moves points onto the plane where a cut vertex would come within [`SNAP_ULPS`] of them
/// (so no split makes a sliver that `f32` cannot represent); returns the
/// triangles that still straddle the plane, and whether any point moved.
fn snap(mesh: &Mesh, vs: &mut [i8], plane: &Plane, mut crossing: Vec<u32>) -> (Vec<u32>, bool) {
    // Points moved onto the plane; a vertex's side is 0 if its point is here.
    let mut moved: FastMap<u32, ()> = FastMap::default();
    loop {
        let mut changed = false;
        crossing.retain(|&t| {
            let tri = mesh.triangles[t as usize];
            let p = tri.map(|v| mesh.points[v as usize]);
            let s = [0, 1, 2].map(|k| {
                if moved.contains_key(&p[k]) {
                    0
                } else {
                    vs[tri[k] as usize]
                }
            });
            if !(s.contains(&1) && s.contains(&-1)) {
                return false;
            }
            let mut cuts = [None; 3];
            for (k, cut) in cuts.iter_mut().enumerate() {
                let (a, b) = (k, (k + 1) % 3);
                if s[a] * s[b] < 0 {
                    let cp = point_cut(mesh, plane, tri[a], tri[b]);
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
                        moved.insert(p[e], ());
                        changed = true;
                    }
                    *cut = Some(cp.position);
                }
            }
            // Two cut vertices of one triangle that (nearly) meet near the corner they
            // surround: that corner is on the plane. (Cut vertices that meet far from it
            // are the ends of a needle whose other two corners nearly meet; its corner
            // stays where it is.)
            for k in 0..3 {
                let prev = (k + 2) % 3;
                if let (Some(x), Some(y)) = (cuts[k], cuts[prev]) {
                    let corner = mesh.positions[tri[k] as usize];
                    if near(x, y) && near_within(x, corner, CORNER_ULPS) {
                        moved.insert(p[k], ());
                        changed = true;
                    }
                }
            }
            true
        });
        if !changed {
            break;
        }
    }
    if !moved.is_empty() {
        for (s, p) in vs.iter_mut().zip(&mesh.points) {
            if moved.contains_key(p) {
                *s = 0;
            }
        }
    }
    (crossing, !moved.is_empty())
}

/// Needles: a straddling triangle whose two cut vertices (or whose cut vertex and
/// on-plane corner) come within [`SNAP_ULPS`] of each other without a corner being snapped
/// (its other corners nearly meet, far from the plane). Such points would coincide in the
/// cap's plane, so they are merged into one point (the lower id, at its position); the
/// parts of the triangle between them then have no area and are dropped, and the surface
/// stays closed, since the merged points were joined by an edge of that triangle only.
/// Returns whether any points merged.
fn merge_needles(
    mesh: &Mesh,
    vs: &[i8],
    crossing: &[u32],
    tri_cuts: &[[u32; 3]],
    base: u32,
    cuts: &mut CutVertices,
    cut_point_pos: &[[f32; 3]],
) -> bool {
    let mut parent: FastMap<u32, u32> = FastMap::default();
    fn find(parent: &FastMap<u32, u32>, mut p: u32) -> u32 {
        while let Some(&q) = parent.get(&p) {
            p = q;
        }
        p
    }
    let cut_pos = |v: u32| cuts.position[(v - base) as usize];
    let cut_point = |v: u32| cuts.point[(v - base) as usize];
    for (&t, &tc) in crossing.iter().zip(tri_cuts) {
        let tri = mesh.triangles[t as usize];
        let s = tri.map(|v| vs[v as usize]);
        let pair = if let Some(o) = (0..3).find(|&k| s[k] == 0) {
            let x = tc[(o + 1) % 3];
            near(cut_pos(x), mesh.positions[tri[o] as usize])
                .then(|| (cut_point(x), mesh.points[tri[o] as usize]))
        } else {
            let l = (0..3)
                .find(|&k| s[k] != s[(k + 1) % 3] && s[k] != s[(k + 2) % 3])
                .unwrap_or(0);
            let (x, y) = (tc[l], tc[(l + 2) % 3]);
            near(cut_pos(x), cut_pos(y)).then(|| (cut_point(x), cut_point(y)))
        };
        if let Some((a, b)) = pair {
            let (ra, rb) = (find(&parent, a), find(&parent, b));
            if ra != rb {
                parent.insert(ra.max(rb), ra.min(rb));
            }
        }
    }
    if parent.is_empty() {
        return false;
    }
    // Positions of representatives that are input points: any vertex of theirs.
    let mut input_pos: FastMap<u32, [f32; 3]> = FastMap::default();
    for &t in crossing {
        for v in mesh.triangles[t as usize] {
            input_pos.insert(mesh.points[v as usize], mesh.positions[v as usize]);
        }
    }
    for k in 0..cuts.point.len() {
        let r = find(&parent, cuts.point[k]);
        if r != cuts.point[k] {
            cuts.point[k] = r;
            cuts.position[k] = if r < mesh.point_count {
                input_pos[&r]
            } else {
                cut_point_pos[(r - mesh.point_count) as usize]
            };
        }
    }
    true
}

/// The new vertices made on cut edges, shared by both pieces.
struct CutVertices {
    position: Vec<[f32; 3]>,
    normal: Vec<[f32; 3]>,
    uv: Vec<[f32; 2]>,
    point: Vec<u32>,
}

/// One side's piece under construction: its vertices are the input vertices on that side
/// or on the plane (in input order), then every cut vertex; triangles are written
/// straight into it as they are assigned.
struct SideBuilder {
    parts: MeshParts,
    /// Input vertex → piece vertex (valid for the vertices this side holds).
    remap: Vec<u32>,
    /// The input vertices this side holds, in order; gathered once the cut is known.
    held: Vec<u32>,
    /// Piece index of the first cut vertex.
    cut_base: u32,
    /// Global point (input points, then cut points) → piece point.
    point_remap: Vec<u32>,
    /// Directed boundary segments of the cap (global point ids).
    segments: Vec<[u32; 2]>,
    /// A corner of a part of a split triangle that rounding to `f32` made flat (three
    /// distinct points on one line), if any.
    flat: Option<[f32; 3]>,
}

impl SideBuilder {
    /// Both sides from one pass over the vertices: below holds the vertices below or on
    /// the plane, above those above or on it, in input order. Room for triangles is made
    /// by `assign`.
    fn pair(mesh: &Mesh, vs: &[i8]) -> (SideBuilder, SideBuilder) {
        let n = vs.len();
        let (mut rb, mut ra) = (vec![0u32; n], vec![0u32; n]);
        // One slot more than the count, so that the branch-free writes stay in bounds.
        let (mut hb, mut ha) = (vec![0u32; n + 1], vec![0u32; n + 1]);
        let (mut nb, mut na) = (0usize, 0usize);
        for (v, &s) in vs.iter().enumerate() {
            rb[v] = nb as u32;
            hb[nb] = v as u32;
            nb += (s <= 0) as usize;
            ra[v] = na as u32;
            ha[na] = v as u32;
            na += (s >= 0) as usize;
        }
        hb.truncate(nb);
        ha.truncate(na);
        let side = |remap: Vec<u32>, held: Vec<u32>| SideBuilder {
            parts: MeshParts::with_capacity(mesh, 0, 0),
            remap,
            cut_base: held.len() as u32,
            held,
            point_remap: vec![u32::MAX; mesh.point_count as usize],
            segments: Vec::new(),
            flat: None,
        };
        (side(rb, hb), side(ra, ha))
    }

    /// Gathers the held input vertices, then appends every cut vertex (from `cut_base`
    /// on). `crossing` straddling triangles make at most 3 parts each, and the cap about
    /// one vertex and one triangle per boundary segment (one per straddling triangle), so
    /// the buffers are sized once here.
    fn add_vertices(&mut self, mesh: &Mesh, cuts: &CutVertices, points: usize, crossing: usize) {
        let held = std::mem::take(&mut self.held);
        self.parts.reserve(
            held.len() + cuts.position.len() + crossing + 16,
            4 * crossing + 16,
        );
        self.parts
            .positions
            .extend(held.iter().map(|&v| mesh.positions[v as usize]));
        if let (Some(out), Some(inp)) = (&mut self.parts.normals, &mesh.normals) {
            out.extend(held.iter().map(|&v| inp[v as usize]));
        }
        if let (Some(out), Some(inp)) = (&mut self.parts.uvs, &mesh.uvs) {
            out.extend(held.iter().map(|&v| inp[v as usize]));
        }
        self.point_remap.resize(points, u32::MAX);
        for &v in &held {
            let pt = self.point(mesh.points[v as usize]);
            self.parts.points.push(pt);
        }
        debug_assert_eq!(self.parts.positions.len() as u32, self.cut_base);
        for k in 0..cuts.position.len() {
            let pt = self.point(cuts.point[k]);
            let n = cuts.normal.get(k).copied().unwrap_or_default();
            let uv = cuts.uv.get(k).copied().unwrap_or_default();
            self.parts.push_vertex(cuts.position[k], n, uv, pt);
        }
    }

    #[inline]
    fn point(&mut self, global: u32) -> u32 {
        let slot = &mut self.point_remap[global as usize];
        if *slot == u32::MAX {
            *slot = self.parts.point_count;
            self.parts.point_count += 1;
        }
        *slot
    }

    /// Adds an input triangle whole.
    #[inline]
    fn whole(&mut self, tri: [u32; 3], material: u32) {
        self.parts
            .triangles
            .push(tri.map(|v| self.remap[v as usize]));
        self.parts.materials.push(material);
    }

    /// Adds part of a split triangle, in combined indices (input vertices below `base`,
    /// then cut vertices).
    #[inline]
    fn split(&mut self, tri: [u32; 3], base: u32, material: u32) {
        let t = tri.map(|v| {
            if v < base {
                self.remap[v as usize]
            } else {
                self.cut_base + (v - base)
            }
        });
        // A part whose corners merged (see `merge_needles`) has no area: it goes.
        let p = t.map(|v| self.parts.points[v as usize]);
        if p[0] == p[1] || p[1] == p[2] || p[2] == p[0] {
            return;
        }
        if self.flat.is_none() {
            let q = t.map(|v| to64(self.parts.positions[v as usize]));
            if predicates::collinear3d(q[0], q[1], q[2]) {
                self.flat = Some(self.parts.positions[t[0] as usize]);
            }
        }
        self.parts.triangles.push(t);
        self.parts.materials.push(material);
    }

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

/// Bit of a side in a triangle's side mask: 1 below, 2 on, 4 above.
#[inline]
fn side_bit(s: i8) -> u8 {
    1u8 << (s + 1) as u8
}

#[inline]
fn mask_of(vs: &[i8], tri: [u32; 3]) -> u8 {
    side_bit(vs[tri[0] as usize]) | side_bit(vs[tri[1] as usize]) | side_bit(vs[tri[2] as usize])
}

/// Whether a face lying in the plane goes below: it bounds the piece its normal points
/// away from (a face facing up is the top of the piece below).
fn coplanar_goes_below(mesh: &Mesh, plane: &Plane, tri: [u32; 3]) -> bool {
    let q = tri.map(|v| to64(mesh.positions[v as usize]));
    let reach = (0..3)
        .map(|k| (q[1][k] - q[0][k]).abs() + (q[2][k] - q[0][k]).abs())
        .fold(f64::MIN_POSITIVE, f64::max);
    let up = plane::add(q[0], plane::scale(plane.normal(), reach));
    predicates::orient3d(q[0], q[1], q[2], up) != Sign::Negative
}

/// Puts each triangle that does not straddle the plane into its side (a face lying in
/// the plane into the side it bounds), recording on-plane edges as cap segments. Returns
/// both sides and the straddling triangles.
fn assign(mesh: &Mesh, plane: &Plane, vs: &[i8]) -> (SideBuilder, SideBuilder, Vec<u32>) {
    let (mut below, mut above) = SideBuilder::pair(mesh, vs);
    // Room for triangles in proportion to the vertices each side holds, plus the parts
    // of straddling triangles and the cap.
    let n = mesh.triangles.len();
    for side in [&mut below, &mut above] {
        let room = n * side.held.len() / vs.len().max(1) + n / 8 + 256;
        side.parts.triangles.reserve_exact(room);
        side.parts.materials.reserve_exact(room);
    }
    let mut crossing = Vec::new();
    // Triangles touching the plane (on-plane vertices), handled after the fast loop.
    let mut touching = Vec::new();
    {
        // The common case, wholly on one side, with the buffers held in locals.
        let (rb, ra) = (&below.remap[..], &above.remap[..]);
        let (tb, mb) = (&mut below.parts.triangles, &mut below.parts.materials);
        let (ta, ma) = (&mut above.parts.triangles, &mut above.parts.materials);
        for (t, (&tri, &mat)) in mesh.triangles.iter().zip(&mesh.materials).enumerate() {
            match mask_of(vs, tri) {
                1 => {
                    tb.push(tri.map(|v| rb[v as usize]));
                    mb.push(mat);
                }
                4 => {
                    ta.push(tri.map(|v| ra[v as usize]));
                    ma.push(mat);
                }
                m if m & 5 == 5 => crossing.push(t as u32),
                _ => touching.push(t as u32),
            }
        }
    }
    for &t in &touching {
        let tri = mesh.triangles[t as usize];
        let mask = mask_of(vs, tri);
        let to_below = if mask & 1 != 0 {
            true
        } else if mask & 4 != 0 {
            false
        } else {
            coplanar_goes_below(mesh, plane, tri)
        };
        let side = if to_below { &mut below } else { &mut above };
        side.whole(tri, mesh.materials[t as usize]);
        let s = tri.map(|v| vs[v as usize]);
        let p = tri.map(|v| mesh.points[v as usize]);
        for k in 0..3 {
            let (a, b) = (k, (k + 1) % 3);
            if s[a] == 0 && s[b] == 0 {
                side.segments
                    .push(if to_below { [p[b], p[a]] } else { [p[a], p[b]] });
            }
        }
    }
    (below, above, crossing)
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
/// closed, consistently oriented, edge-manifold, free of degenerate triangles and outward
/// with no flat component (see [`crate::check_closed`] and [`crate::check_outward`]; a
/// [`crate::Solid`] is all of these).
pub fn plane_split(mesh: &Mesh, plane: &Plane, options: &CutOptions) -> Result<Split, CutError> {
    plane_split_traced(mesh, plane, options).map(|(split, _)| split)
}

/// What a cut learned about the cut's topology.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct CutTrace {
    /// No vertex lies on the plane and the cut's boundary is one simple loop. On a
    /// connected piece of genus 0 (a topological sphere) both sides are then spheres
    /// again, by the Jordan curve theorem: no islands to look for.
    pub single_loop: bool,
}

/// Whether the directed segments form exactly one simple cycle.
fn is_single_loop(segments: &[[u32; 2]]) -> bool {
    if segments.len() < 3 {
        return false;
    }
    let mut next: FastMap<u32, u32> = FastMap::default();
    next.reserve(segments.len());
    for &[a, b] in segments {
        if next.insert(a, b).is_some() {
            return false; // two segments leave one point: loops touch there
        }
    }
    let start = segments[0][0];
    let mut at = start;
    for step in 1..=segments.len() {
        match next.get(&at) {
            Some(&n) => at = n,
            None => return false,
        }
        if at == start {
            return step == segments.len();
        }
    }
    false
}

/// [`plane_split`], also reporting what it saw of the cut's topology.
pub(crate) fn plane_split_traced(
    mesh: &Mesh,
    plane: &Plane,
    options: &CutOptions,
) -> Result<(Split, CutTrace), CutError> {
    let mut trace = CutTrace::default();
    let mut vs = classify(mesh, plane);
    let any_above = vs.contains(&1);
    let any_below = vs.contains(&-1);
    if !any_below || !any_above {
        let whole = Some(mesh.clone());
        let split = if any_below {
            Split {
                below: whole,
                above: None,
            }
        } else {
            Split {
                below: None,
                above: whole,
            }
        };
        return Ok((split, trace));
    }

    // Each side takes its whole triangles at once; the straddling ones are listed. If a
    // point then has to move onto the plane (rare), the pass is made again.
    let (mut below, mut above, crossing) = assign(mesh, plane, &vs);
    let (crossing, snapped) = snap(mesh, &mut vs, plane, crossing);
    if snapped {
        let again = assign(mesh, plane, &vs);
        debug_assert_eq!(again.2, crossing);
        (below, above) = (again.0, again.1);
    }
    // Vertices on the plane go to both sides, and their points may be on the cap.
    let on_plane = vs.contains(&0);

    // Cut vertices: one point per crossed point edge, one vertex per crossed vertex edge.
    let base = mesh.positions.len() as u32;
    let mut cuts = CutVertices {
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
                let cp = point_cut(mesh, plane, va, vb);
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
    let merged = merge_needles(
        mesh,
        &vs,
        &crossing,
        &tri_cuts,
        base,
        &mut cuts,
        &cut_point_pos,
    );

    let points = next_point as usize;
    below.add_vertices(mesh, &cuts, points, crossing.len());
    above.add_vertices(mesh, &cuts, points, crossing.len());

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
        if let Some(o) = (0..3).find(|&k| s[k] == 0) {
            // One vertex on the plane, the other two on opposite sides.
            let (pk, qk) = ((o + 1) % 3, (o + 2) % 3);
            let x = tc[pk];
            let (vo, vp, vq) = (tri[o], tri[pk], tri[qk]);
            let (tp, tq) = ([vo, vp, x], [vo, x, vq]);
            let (px, po) = (point_of(x), p[o]);
            let seg = if s[pk] > 0 {
                above.split(tp, base, mat);
                below.split(tq, base, mat);
                [px, po]
            } else {
                below.split(tp, base, mat);
                above.split(tq, base, mat);
                [po, px]
            };
            if seg[0] != seg[1] {
                above.segments.push(seg);
                below.segments.push(seg);
            }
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
                above.split([vl, x, y], base, mat);
                below.split(quad[0], base, mat);
                below.split(quad[1], base, mat);
                [px, py]
            } else {
                below.split([vl, x, y], base, mat);
                above.split(quad[0], base, mat);
                above.split(quad[1], base, mat);
                [py, px]
            };
            if seg[0] != seg[1] {
                above.segments.push(seg);
                below.segments.push(seg);
            }
        }
    }

    // A part of a split triangle that rounding made flat (a cut vertex rounded onto the
    // line of two corners) would be a zero-area face: refuse the cut, unless the input
    // had zero-area faces of its own (issue 7: found by fuzzing).
    if let Some(at) = below.flat.or(above.flat) {
        if crate::invariants::check_degenerate(mesh).is_ok() {
            return Err(CutError::Unrepresentable { near: to64(at) });
        }
    }

    if let Some(cap) = options.caps {
        // Input points on the cap lie on the plane: find a vertex of each (rare).
        let mut on_vertex: FastMap<u32, u32> = FastMap::default();
        if on_plane {
            for (v, &s) in vs.iter().enumerate() {
                if s == 0 {
                    on_vertex.insert(mesh.points[v], v as u32);
                }
            }
        }
        let point_pos = |g: u32| -> [f32; 3] {
            if g < mesh.point_count {
                let v = on_vertex.get(&g).copied().unwrap_or(0);
                mesh.positions[v as usize]
            } else {
                cut_point_pos[(g - mesh.point_count) as usize]
            }
        };
        let lower = below.boundary()?;
        let upper = above.boundary()?;
        trace.single_loop = !on_plane && is_single_loop(&lower);
        // One triangulation serves both sides unless on-plane faces make them differ.
        let lower_cap = triangulate_cap(&lower, plane, &point_pos)?;
        let upper_cap = if upper == lower {
            None
        } else {
            Some(triangulate_cap(&upper, plane, &point_pos)?)
        };
        add_cap(&mut below, &lower_cap, plane, &cap, &point_pos, false);
        let upper_cap = upper_cap.as_ref().unwrap_or(&lower_cap);
        add_cap(&mut above, upper_cap, plane, &cap, &point_pos, true);
    }

    let finish = |b: SideBuilder| {
        if b.parts.triangles.is_empty() {
            None
        } else if on_plane || merged {
            // Vertices on the plane went to both sides, and merged needles leave cut
            // vertices unused; drop those a side does not use.
            Some(b.parts.finish_compact())
        } else {
            Some(b.parts.finish())
        }
    };
    let split = Split {
        below: finish(below),
        above: finish(above),
    };
    // Snapping points onto the plane and merging needles move them by a few f32 ulps.
    // Where many points lie that close to the plane (a mesh a few ulps across, or
    // coordinates spanning 10^70), that can fold a piece: such a cut of a closed input is
    // refused, so that no caller gets an open or non-manifold piece. (Issue 7: found by
    // fuzzing; checked only on these rare paths.)
    // Points exactly on the plane of a mesh that passes through itself there can make an
    // edge of four faces too. The pieces of a mesh only a few thousand ulps across
    // (`coarse`, where cuts snap) are checked in full: there rounding can also flatten a
    // piece or one of its faces.
    if (snapped || merged || on_plane) && options.caps.is_some() {
        let coarse = is_coarse(mesh);
        let mut valid_input = None;
        for piece in [&split.below, &split.above].into_iter().flatten() {
            let mut bad = crate::invariants::check_closed(piece).err();
            if coarse && bad.is_none() {
                bad = crate::invariants::check_degenerate(piece)
                    .and_then(|()| crate::invariants::check_outward(piece))
                    .err();
            }
            if let Some(e) = bad {
                let valid = *valid_input.get_or_insert_with(|| {
                    crate::invariants::check_closed(mesh).is_ok()
                        && (!coarse
                            || crate::invariants::check_degenerate(mesh)
                                .and_then(|()| crate::invariants::check_outward(mesh))
                                .is_ok())
                });
                if valid {
                    return Err(CutError::Unrepresentable {
                        near: edge_position(piece, &e),
                    });
                }
            }
        }
    }
    // A valid input (a solid's mesh) must give closed pieces: anything else is a bug here.
    #[cfg(debug_assertions)]
    if options.caps.is_some()
        && crate::invariants::check_closed(mesh).is_ok()
        && crate::invariants::check_degenerate(mesh).is_ok()
        && crate::invariants::check_outward(mesh).is_ok()
    {
        for piece in [&split.below, &split.above].into_iter().flatten() {
            debug_assert_eq!(crate::invariants::check_closed(piece), Ok(()));
        }
    }
    Ok((split, trace))
}

/// Whether the mesh spans fewer than 2^12 `f32` ulps of its largest coordinate: there
/// rounding cut vertices moves them by a noticeable share of the mesh.
fn is_coarse(mesh: &Mesh) -> bool {
    let (lo, hi) = mesh.bounds();
    let big = lo.iter().chain(&hi).fold(0.0f32, |m, &c| m.max(c.abs()));
    let extent = (0..3).fold(0.0f32, |m, k| m.max(hi[k] - lo[k]));
    extent < 4096.0 * f32::EPSILON * big
}

/// The position of the first point of the edge that `error` names in `piece`.
fn edge_position(piece: &Mesh, error: &crate::invariants::InvariantError) -> [f64; 3] {
    use crate::invariants::InvariantError as E;
    let v = match *error {
        E::OpenEdge { a, .. }
        | E::NonManifoldEdge { a, .. }
        | E::InconsistentOrientation { a, .. } => {
            piece.points.iter().position(|&p| p == a).unwrap_or(0)
        }
        E::DegenerateTriangle { triangle } | E::FlatComponent { triangle } => {
            piece.triangles[triangle][0] as usize
        }
        _ => 0,
    };
    to64(piece.positions[v])
}

/// A triangulated cap: its points (global ids, sorted) and its triangles as indices into
/// them, counter-clockwise seen from above the plane.
struct Cap {
    ids: Vec<u32>,
    tris: Vec<[u32; 3]>,
}

/// Triangulates a cap from its directed boundary segments (interior on the left seen from
/// above the plane).
fn triangulate_cap(
    segments: &[[u32; 2]],
    plane: &Plane,
    point_pos: &impl Fn(u32) -> [f32; 3],
) -> Result<Cap, CutError> {
    if segments.is_empty() {
        return Ok(Cap {
            ids: Vec::new(),
            tris: Vec::new(),
        });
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
    // Every segment must be an edge of the cap (counter-clockwise triangles on its left),
    // or the piece would open there. A segment is split only where another loop's point
    // lies on it in the plane: the surface touches itself along the cut, its inside is
    // not defined there (issue 7: found by fuzzing self-intersecting meshes).
    let mut edges: FastMap<u64, ()> = FastMap::default();
    edges.reserve(tris.len() * 3);
    for t in &tris {
        for k in 0..3 {
            edges.insert(((t[k] as u64) << 32) | t[(k + 1) % 3] as u64, ());
        }
    }
    if let Some(i) = local
        .iter()
        .position(|s| !edges.contains_key(&(((s[0] as u64) << 32) | s[1] as u64)))
    {
        return Err(CutError::SelfIntersecting { near: at(&[i]) });
    }
    // The cap must tile the region the segments bound, once: by Green's theorem its
    // triangles' signed area equals the segments' shoelace sum, exactly. A surface that
    // passes through itself can bound a region whose inside the flood fill cannot tell,
    // and leave part of it uncovered, so the piece opens there (issue 7, found by
    // fuzzing). Both sums are taken about one cap point, and compared within their
    // rounding: (terms + 4) ulps of the sum of the terms' magnitudes.
    let o = pts[0];
    let rel = |v: u32| [pts[v as usize][0] - o[0], pts[v as usize][1] - o[1]];
    let (mut boundary, mut covered, mut total, mut magnitude) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for s in &local {
        let (a, b) = (rel(s[0]), rel(s[1]));
        boundary += a[0] * b[1] - a[1] * b[0];
        magnitude += (a[0] * b[1]).abs() + (a[1] * b[0]).abs();
    }
    for t in &tris {
        let [a, b, c] = t.map(rel);
        let (u, w) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
        let area = u[0] * w[1] - u[1] * w[0];
        covered += area;
        total += area.abs();
        magnitude += (u[0] * w[1]).abs() + (u[1] * w[0]).abs();
    }
    let terms = (2 * (local.len() + tris.len()) + 4) as f64;
    if (covered - boundary).abs() > terms * f64::EPSILON * magnitude + 1e-12 * total {
        return Err(CutError::SelfIntersecting { near: at(&[0]) });
    }
    // Cap points are cut vertices rounded to f32, a little off the plane: three that are
    // not collinear in the plane's 2D frame may be collinear in 3D, a zero-area face.
    for t in &tris {
        let [a, b, c] = t.map(|v| to64(point_pos(ids[v as usize])));
        if predicates::collinear3d(a, b, c) {
            return Err(CutError::Unrepresentable { near: a });
        }
    }
    Ok(Cap { ids, tris })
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
    piece: &mut SideBuilder,
    triangulated: &Cap,
    plane: &Plane,
    cap: &CapOptions,
    point_pos: &impl Fn(u32) -> [f32; 3],
    flip: bool,
) {
    let Cap { ids, tris } = triangulated;
    if tris.is_empty() {
        return;
    }
    let n = plane.normal();
    let sign = if flip { -1.0 } else { 1.0 };
    let normal = [
        (n[0] * sign) as f32,
        (n[1] * sign) as f32,
        (n[2] * sign) as f32,
    ];
    let first = piece.parts.positions.len() as u32;
    for &g in ids {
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
