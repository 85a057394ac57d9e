//! Convex hulls and approximate convex decompositions of meshes, for collision shapes.
//!
//! **Hull.** Without a point budget, [`convex_hull`] first drops the points strictly
//! inside the polytope of the
//! extreme points along 26 directions (S. G. Akl and G. T. Toussaint, "A fast convex
//! hull algorithm", Information Processing Letters 7(5), 1978), then hulls the rest
//! with parry3d's quickhull (`parry3d::transformation::try_convex_hull`; C. B. Barber,
//! D. P. Dobkin and H. Huhdanpaa, "The Quickhull Algorithm for Convex Hulls", ACM TOMS
//! 22(4), 1996) and checks its result exactly (through the `predicates` module): closed,
//! consistently oriented, no zero-area triangle, every edge convex, winding once round
//! an inner point, and every input point inside or on it. parry decides visibility with
//! a tolerance, so near-coplanar points can leave its hull a rounding error concave or
//! short of a point: it passes the check on the Stanford Bunny, but not on the UV
//! spheres and tori of [`crate::builtin`], whose nearly planar quads it splits along the
//! slightly concave diagonal. Where the check fails, the hull comes from an exact
//! quickhull instead: the same algorithm with every visibility test an exact
//! `orient3d`, so that it is convex, closed and contains every point, always.
//!
//! **Decimation.** With `max_points` below the number of points, the hull is built by
//! the exact quickhull on every point (no prefilter: it would test each point against
//! every face of the extremes' polytope, the larger part of the work on a fragment),
//! stopped when it has `max_points` vertices: it starts from four affinely
//! independent points (so it is never flat), adds the extreme point along each of 26
//! fixed directions (the 6 axes, the 8 cube corners, the 12 face diagonals; ties to the
//! point farthest from the bounds' centre, then to the lowest index), then, greedily,
//! the point farthest outside the current polytope (ties to the lowest index). The
//! result is deterministic and lies inside the exact hull, so it can miss some of the
//! mesh's vertices. Measured: on the Stanford Bunny (1,839 points, exact hull of 319
//! vertices) the hull of 64 points keeps 97.5% of the exact hull's volume, and 32 points
//! keep 89.9%; on the torus `torus(1.0, 0.4, 48, 24)` (624 hull vertices) 64 points keep
//! 92.5%; on a UV sphere of 8,066 points, 64 keep 90.6% (see `tests/convex_hull.rs`).
//!
//! **Decomposition.** [`convex_decomposition`] runs parry3d's V-HACD
//! (`parry3d::transformation::vhacd`; K. Mamou and F. Ghorbel, "A simple and efficient
//! approach for 3D mesh approximate convex decomposition", ICIP 2009) and hulls, as
//! above, the mesh surface clipped to each part's voxels.

use crate::math;
use crate::mesh::{weld_points, FastMap, Mesh, MeshError};
use crate::predicates::{self, PlaneSide, Sign};
use parry3d::math::Vec3;
use parry3d::transformation::vhacd::{VHACDParameters, VHACD};
use std::fmt;

/// A closed convex polytope: outward-oriented triangles over its vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexHull {
    /// The vertices: input points in the inputs' order, except for a
    /// [`crate::containing_hull`] with fewer vertices than the exact hull, whose vertices
    /// are new points.
    pub points: Vec<[f32; 3]>,
    /// Triangles over `points`, counter-clockwise seen from outside (coplanar neighbours
    /// possible, for example two per face of a box).
    pub triangles: Vec<[u32; 3]>,
}

impl ConvexHull {
    /// The enclosed volume (positive for an outward-oriented hull).
    pub fn volume(&self) -> f64 {
        let Some(r) = self.points.first().map(|p| to_f64(*p)) else {
            return 0.0;
        };
        let mut six = 0.0;
        for t in &self.triangles {
            let [a, b, c] = t.map(|v| {
                let p = self.points.get(v as usize).map_or(r, |p| to_f64(*p));
                [p[0] - r[0], p[1] - r[1], p[2] - r[2]]
            });
            six += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]);
        }
        six / 6.0
    }

    /// Whether `p` lies inside or on the hull, exactly: on no face's outer side.
    ///
    /// `false` if a triangle refers to a point that does not exist.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        self.triangles.iter().all(|t| {
            let mut q = [[0.0; 3]; 3];
            for k in 0..3 {
                match self.points.get(t[k] as usize) {
                    Some(&v) => q[k] = to_f64(v),
                    None => return false,
                }
            }
            predicates::orient3d(q[0], q[1], q[2], p) != Sign::Positive
        })
    }

    /// The hull as a [`Mesh`] (material 0, no normals or UVs), for the mesh checks.
    pub fn to_mesh(&self) -> Result<Mesh, MeshError> {
        Mesh::from_triangles(self.points.clone(), self.triangles.clone())
    }
}

/// Why no hull or decomposition was made.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum HullError {
    /// There is no point.
    Empty,
    /// A point has a NaN or infinite coordinate.
    NonFinite {
        /// The point's index in the input.
        point: usize,
    },
    /// All points lie in one plane (or on one line, or coincide), exactly: no volume.
    Flat,
    /// An option is out of range.
    InvalidOption {
        /// The option's name.
        option: &'static str,
    },
    /// parry3d panicked (caught); only V-HACD can, on input that passed the checks.
    Failed {
        /// The panic's message.
        message: String,
    },
}

impl fmt::Display for HullError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HullError::Empty => write!(f, "there are no points to hull"),
            HullError::NonFinite { point } => {
                write!(f, "point {point} has a NaN or infinite coordinate")
            }
            HullError::Flat => write!(f, "all points lie in one plane: the hull has no volume"),
            HullError::InvalidOption { option } => write!(f, "option `{option}` is out of range"),
            HullError::Failed { message } => write!(f, "parry3d failed: {message}"),
        }
    }
}

impl std::error::Error for HullError {}

/// Options of [`convex_decomposition`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecompositionOptions {
    /// Voxels along the longest side of the bounds (V-HACD's `resolution`, at least 2).
    pub resolution: u32,
    /// Largest concavity at which a part is no longer split, relative to the bounds
    /// (V-HACD's `concavity`; finite, at least 0).
    pub concavity: f32,
    /// The most parts to return (0 counts as 1).
    pub max_hulls: u32,
}

impl Default for DecompositionOptions {
    /// Resolution 64, concavity 0.01 and at most 16 hulls.
    fn default() -> Self {
        DecompositionOptions {
            resolution: 64,
            concavity: 0.01,
            max_hulls: 16,
        }
    }
}

/// The convex hull of every vertex of `mesh`, decimated to at most `max_points` vertices
/// (at least 4) when it has more (see the module documentation for the rule).
///
/// Without decimation the hull contains every vertex exactly; the hull has at most as
/// many vertices as the mesh has distinct positions ([`Mesh::point_count`]), so
/// `max_points >= mesh.point_count()` never decimates. A decimated hull lies inside the
/// exact one and may leave vertices out. Same input, same output, bit for bit.
pub fn convex_hull(mesh: &Mesh, max_points: usize) -> Result<ConvexHull, HullError> {
    hull_of_distinct(&mesh_points(mesh), max_points)
}

/// One position per point of `mesh` ([`Mesh::point_count`]), in point order.
pub(crate) fn mesh_points(mesh: &Mesh) -> Vec<[f32; 3]> {
    // The point ids are numbered densely.
    let mut first = vec![u32::MAX; mesh.point_count()];
    for (v, &p) in mesh.point_ids().iter().enumerate() {
        if first[p as usize] == u32::MAX {
            first[p as usize] = v as u32;
        }
    }
    first
        .iter()
        .filter(|&&v| v != u32::MAX)
        .map(|&v| mesh.positions()[v as usize])
        .collect()
}

/// The convex hull of `points`, without decimation: it contains every point exactly.
///
/// Duplicate points (bit-equal, -0.0 and 0.0 alike) count once.
pub fn convex_hull_of_points(points: &[[f32; 3]]) -> Result<ConvexHull, HullError> {
    if let Some(i) = points.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(HullError::NonFinite { point: i });
    }
    let (ids, count) = weld_points(points);
    let mut distinct = Vec::with_capacity(count as usize);
    for (i, &id) in ids.iter().enumerate() {
        if id as usize == distinct.len() {
            distinct.push(points[i]);
        }
    }
    hull_of_distinct(&distinct, usize::MAX)
}

/// Approximate convex decomposition of `mesh` by V-HACD: one hull per part, at most
/// `options.max_hulls`.
///
/// Each part's hull is the hull of the mesh surface clipped to the part's voxels, so the
/// hulls together cover the surface; parts whose clipped surface is flat are left out.
/// parry3d's panics are caught and returned as [`HullError::Failed`] (not on targets
/// built with `panic = "abort"`, such as default wasm32 builds).
pub fn convex_decomposition(
    mesh: &Mesh,
    options: &DecompositionOptions,
) -> Result<Vec<ConvexHull>, HullError> {
    if options.resolution < 2 {
        return Err(HullError::InvalidOption {
            option: "resolution",
        });
    }
    if !(options.concavity.is_finite() && options.concavity >= 0.0) {
        return Err(HullError::InvalidOption {
            option: "concavity",
        });
    }
    let max_hulls = options.max_hulls.max(1) as usize;
    // Validates the input (empty, flat) and serves as the single part.
    let whole = convex_hull(mesh, usize::MAX)?;
    if max_hulls == 1 {
        return Ok(vec![whole]);
    }
    // parry splits every part up to `depth` times, where 2^(depth - 1) is the first
    // power of two at or above max(max_convex_hulls, 2), and merges nothing back: it can
    // return 2 · max_convex_hulls parts. Pass the largest power of two whose double stays
    // at or below max_hulls; below 4 hulls, merge the (at most 4) parts down.
    let mut parry_max = 2u32;
    while (parry_max as usize) * 4 <= max_hulls {
        parry_max *= 2;
    }
    let params = VHACDParameters {
        resolution: options.resolution,
        concavity: options.concavity,
        max_convex_hulls: parry_max,
        ..VHACDParameters::default()
    };
    let positions: Vec<Vec3> = mesh.positions().iter().map(|p| Vec3::from(*p)).collect();
    let triangles = mesh.triangles();
    let clipped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let vhacd = VHACD::decompose(&params, &positions, triangles, true);
        vhacd
            .voxel_parts()
            .iter()
            .map(|part| part.compute_primitive_intersections(&positions, triangles))
            .collect::<Vec<Vec<Vec3>>>()
    }))
    .map_err(|payload| HullError::Failed {
        message: panic_message(payload.as_ref()),
    })?;
    let mut hulls = Vec::with_capacity(clipped.len());
    for part in clipped {
        let points: Vec<[f32; 3]> = part.iter().map(|p| p.to_array()).collect();
        match convex_hull_of_points(&points) {
            Ok(h) => hulls.push(h),
            Err(HullError::Empty | HullError::Flat) => {}
            Err(e) => return Err(e),
        }
    }
    if hulls.is_empty() {
        return Ok(vec![whole]);
    }
    merge_down(&mut hulls, max_hulls)?;
    Ok(hulls)
}

/// Merges hulls pairwise, each time the pair whose joint hull adds the least volume,
/// until at most `max` are left (ties to the first pair in order).
fn merge_down(hulls: &mut Vec<ConvexHull>, max: usize) -> Result<(), HullError> {
    while hulls.len() > max {
        let mut best: Option<(f64, usize, usize, ConvexHull)> = None;
        for i in 0..hulls.len() {
            for j in i + 1..hulls.len() {
                let mut pts = hulls[i].points.clone();
                pts.extend_from_slice(&hulls[j].points);
                let joint = convex_hull_of_points(&pts)?;
                let cost = joint.volume() - hulls[i].volume() - hulls[j].volume();
                if best.as_ref().is_none_or(|b| cost < b.0) {
                    best = Some((cost, i, j, joint));
                }
            }
        }
        let Some((_, i, j, joint)) = best else { break };
        hulls.remove(j);
        hulls[i] = joint;
    }
    Ok(())
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_string()
    }
}

#[inline]
fn to_f64(p: [f32; 3]) -> [f64; 3] {
    p.map(|c| c as f64)
}

/// The 26 directions: axes, cube corners, face diagonals (unnormalised; only the order
/// of `dot` values along one direction matters).
const DIRECTIONS: [[f64; 3]; 26] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
    [1.0, 1.0, 1.0],
    [-1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, 1.0, 1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, 0.0],
    [-1.0, -1.0, 0.0],
    [1.0, -1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, -1.0],
    [1.0, 0.0, -1.0],
    [-1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [0.0, -1.0, -1.0],
    [0.0, 1.0, -1.0],
    [0.0, -1.0, 1.0],
];

#[inline]
pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Index of the maximum of `key` over `0..n` (ties to the lowest index), if `n > 0`.
fn argmax(n: usize, key: impl Fn(usize) -> f64) -> usize {
    let mut best = 0;
    let mut best_key = f64::NEG_INFINITY;
    for i in 0..n {
        let k = key(i);
        if k > best_key {
            best = i;
            best_key = k;
        }
    }
    best
}

/// Four affinely independent points, with `orient3d(t[0], t[1], t[2], t[3])` negative,
/// chosen far apart (rounded measures), confirmed exactly; `Err(Flat)` if there are none.
pub(crate) fn initial_tetrahedron(p: &[[f64; 3]]) -> Result<[usize; 4], HullError> {
    let n = p.len();
    let a = argmax(n, |i| -p[i][0]);
    let b = argmax(n, |i| dot(sub(p[i], p[a]), sub(p[i], p[a])));
    if p[b] == p[a] {
        return Err(HullError::Flat);
    }
    let ab = sub(p[b], p[a]);
    let area = |i: usize| {
        let c = cross(ab, sub(p[i], p[a]));
        dot(c, c)
    };
    let mut c = argmax(n, area);
    if predicates::collinear3d(p[a], p[b], p[c]) {
        match (0..n).find(|&i| !predicates::collinear3d(p[a], p[b], p[i])) {
            Some(i) => c = i,
            None => return Err(HullError::Flat),
        }
    }
    let normal = cross(ab, sub(p[c], p[a]));
    let mut d = argmax(n, |i| dot(normal, sub(p[i], p[a])).abs());
    if predicates::orient3d(p[a], p[b], p[c], p[d]) == Sign::Zero {
        match (0..n).find(|&i| predicates::orient3d(p[a], p[b], p[c], p[i]) != Sign::Zero) {
            Some(i) => d = i,
            None => return Err(HullError::Flat),
        }
    }
    Ok(match predicates::orient3d(p[a], p[b], p[c], p[d]) {
        Sign::Positive => [a, c, b, d],
        _ => [a, b, c, d],
    })
}

/// The extreme point along each of [`DIRECTIONS`] by rounded dot products (ties to the
/// point farthest from the bounds' centre, then to the lowest index), so that a face of
/// points along a direction gives one of its corners.
fn extreme_points(p: &[[f64; 3]]) -> [usize; 26] {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for q in p {
        for k in 0..3 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let centre = [0, 1, 2].map(|k| (lo[k] + hi[k]) * 0.5);
    let mut best = [0usize; 26];
    let mut best_key = [(f64::NEG_INFINITY, f64::NEG_INFINITY); 26];
    for (i, &q) in p.iter().enumerate() {
        let r = sub(q, centre);
        let far = dot(r, r);
        for (k, d) in DIRECTIONS.iter().enumerate() {
            let key = (dot(*d, r), far);
            if key > best_key[k] {
                best_key[k] = key;
                best[k] = i;
            }
        }
    }
    best
}

/// "No face" / "no point".
const NONE: u32 = u32::MAX;

#[inline]
fn edge_key(a: u32, b: u32) -> u64 {
    ((a as u64) << 32) | b as u64
}

/// A face of [`Quickhull`]: its corners, exact plane, and the points it alone sees.
struct Face {
    v: [u32; 3],
    plane: PlaneSide,
    alive: bool,
    /// Points strictly outside this face, assigned to no other face.
    outside: Vec<u32>,
}

/// An exact quickhull: every visibility test is an exact [`PlaneSide::side`], so the
/// polytope stays convex, closed and outward-oriented whatever the rounding.
///
/// Each point outside the current polytope is assigned to one face it lies strictly
/// outside of (its conflict); a point assigned to a removed face is reassigned to the
/// first new face it lies outside of, or is inside the new polytope. (If `q` is outside a
/// removed face and inside every new face's plane, then `q = p + t (h − p)` for `h` in
/// the old polytope and the new apex `p`; `t > 1` would put `q` below the removed face,
/// so `t ≤ 1` and `q` is inside.) The next point is the one farthest (rounded distance)
/// from its face, over all faces (ties to the lower face index, then point index).
struct Quickhull<'a> {
    p: &'a [[f64; 3]],
    faces: Vec<Face>,
    /// Directed edge → the live face that has it.
    edges: FastMap<u64, u32>,
    /// (farthest distance's bits, lowest face first, that point) of faces with outside
    /// points; entries of removed faces are skipped when popped.
    heap: std::collections::BinaryHeap<(u64, std::cmp::Reverse<u32>, u32)>,
    /// Per point: the face whose outside list holds it, or [`NONE`].
    owner: Vec<u32>,
    /// Per point: how many live faces use it.
    uses: Vec<u32>,
    vertex_count: usize,
    /// Per face: the last search that reached it.
    stamp: Vec<u32>,
    search: u32,
}

impl<'a> Quickhull<'a> {
    /// The tetrahedron `t` (negatively oriented, as [`initial_tetrahedron`] gives it),
    /// with the points of `ids` outside it assigned to its faces.
    fn new(p: &'a [[f64; 3]], t: [usize; 4], ids: &[usize]) -> Quickhull<'a> {
        let mut h = Quickhull {
            p,
            faces: Vec::new(),
            edges: FastMap::default(),
            heap: std::collections::BinaryHeap::new(),
            owner: vec![NONE; p.len()],
            uses: vec![0; p.len()],
            vertex_count: 0,
            stamp: Vec::new(),
            search: 0,
        };
        let [a, b, c, d] = t.map(|i| i as u32);
        let first = [[a, b, c], [b, a, d], [c, b, d], [a, c, d]].map(|f| h.push_face(f));
        let orphans: Vec<u32> = ids
            .iter()
            .filter(|i| !t.contains(i))
            .map(|&i| i as u32)
            .collect();
        h.assign(&orphans, &first);
        h
    }

    fn push_face(&mut self, v: [u32; 3]) -> u32 {
        let id = self.faces.len() as u32;
        let [a, b, c] = v.map(|i| self.p[i as usize]);
        self.faces.push(Face {
            v,
            plane: PlaneSide::new(a, b, c),
            alive: true,
            outside: Vec::new(),
        });
        self.stamp.push(0);
        for k in 0..3 {
            self.edges.insert(edge_key(v[k], v[(k + 1) % 3]), id);
            let u = &mut self.uses[v[k] as usize];
            if *u == 0 {
                self.vertex_count += 1;
            }
            *u += 1;
        }
        id
    }

    fn kill_face(&mut self, f: u32) {
        let v = self.faces[f as usize].v;
        self.faces[f as usize].alive = false;
        for k in 0..3 {
            self.edges.remove(&edge_key(v[k], v[(k + 1) % 3]));
            let u = &mut self.uses[v[k] as usize];
            *u -= 1;
            if *u == 0 {
                self.vertex_count -= 1;
            }
        }
    }

    /// Assigns each of `points` to the first of `faces` it lies strictly outside of, and
    /// queues those faces by their farthest point.
    fn assign(&mut self, points: &[u32], faces: &[u32]) {
        for &q in points {
            self.owner[q as usize] = NONE;
            let x = self.p[q as usize];
            if let Some(&f) = faces
                .iter()
                .find(|&&f| self.faces[f as usize].plane.side(x) == Sign::Positive)
            {
                self.faces[f as usize].outside.push(q);
                self.owner[q as usize] = f;
            }
        }
        for &f in faces {
            if let Some(q) = self.farthest(f) {
                let d = self.distance(f, q).max(0.0);
                self.heap.push((d.to_bits(), std::cmp::Reverse(f), q));
            }
        }
    }

    /// Rounded distance from face `f`'s plane to point `q` (only to rank points).
    fn distance(&self, f: u32, q: u32) -> f64 {
        let [a, b, c] = self.faces[f as usize].v.map(|i| self.p[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        let len = dot(n, n).sqrt();
        let d = dot(n, sub(self.p[q as usize], a));
        if len > 0.0 {
            d / len
        } else {
            d
        }
    }

    /// The point of `f`'s outside list farthest from its plane (ties to the lowest index).
    fn farthest(&self, f: u32) -> Option<u32> {
        let mut best: Option<(f64, u32)> = None;
        for &q in &self.faces[f as usize].outside {
            let d = self.distance(f, q);
            if best.is_none_or(|(bd, bq)| d > bd || (d == bd && q < bq)) {
                best = Some((d, q));
            }
        }
        best.map(|b| b.1)
    }

    /// Adds point `q` if it lies outside (is assigned to a face); returns whether it did.
    fn insert(&mut self, q: u32) -> bool {
        let start = self.owner[q as usize];
        if start == NONE {
            return false;
        }
        let x = self.p[q as usize];
        self.search += 1;
        let s = self.search;
        self.stamp[start as usize] = s;
        let mut visible = vec![start];
        let mut horizon = Vec::new();
        let mut next = 0;
        while next < visible.len() {
            let f = visible[next];
            next += 1;
            let v = self.faces[f as usize].v;
            for k in 0..3 {
                let (a, b) = (v[k], v[(k + 1) % 3]);
                // The polytope is closed: every edge has its twin.
                let Some(&g) = self.edges.get(&edge_key(b, a)) else {
                    horizon.push((a, b));
                    continue;
                };
                if self.stamp[g as usize] == s {
                    continue;
                }
                if self.faces[g as usize].plane.side(x) == Sign::Positive {
                    self.stamp[g as usize] = s;
                    visible.push(g);
                } else {
                    horizon.push((a, b));
                }
            }
        }
        let mut orphans = Vec::new();
        for &f in &visible {
            orphans.extend(
                std::mem::take(&mut self.faces[f as usize].outside)
                    .into_iter()
                    .filter(|&o| o != q),
            );
            self.kill_face(f);
        }
        self.owner[q as usize] = NONE;
        let new: Vec<u32> = horizon
            .iter()
            .map(|&(a, b)| self.push_face([a, b, q]))
            .collect();
        self.assign(&orphans, &new);
        true
    }

    /// Adds the farthest outside points until there are none or the polytope has
    /// `budget` vertices; returns whether every point is now inside or on it.
    fn run(&mut self, budget: usize) -> bool {
        while self.vertex_count < budget {
            let Some((_, std::cmp::Reverse(f), q)) = self.heap.pop() else {
                return true;
            };
            if self.faces[f as usize].alive {
                self.insert(q);
            }
        }
        !self
            .heap
            .iter()
            .any(|&(_, std::cmp::Reverse(f), _)| self.faces[f as usize].alive)
    }

    fn triangles(&self) -> Vec<[u32; 3]> {
        self.faces.iter().filter(|f| f.alive).map(|f| f.v).collect()
    }
}

/// parry3d's quickhull of `p[ids]`, mapped back to indices into `p`; `None` if parry
/// reports an error or panics, or returns a point that is not an input.
fn parry_hull(pf: &[[f32; 3]], ids: &[usize]) -> Option<Vec<[u32; 3]>> {
    let input: Vec<Vec3> = ids.iter().map(|&i| Vec3::from(pf[i])).collect();
    let (verts, tris) =
        std::panic::catch_unwind(|| parry3d::transformation::try_convex_hull(&input).ok())
            .ok()
            .flatten()?;
    let key = |p: [f32; 3]| p.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
    let mut index: FastMap<[u32; 3], u32> = FastMap::default();
    for &i in ids {
        index.insert(key(pf[i]), i as u32);
    }
    let map = verts
        .iter()
        .map(|v| index.get(&key(v.to_array())).copied())
        .collect::<Option<Vec<u32>>>()?;
    tris.iter()
        .map(|t| {
            let mut out = [0u32; 3];
            for k in 0..3 {
                out[k] = *map.get(t[k] as usize)?;
            }
            Some(out)
        })
        .collect()
}

/// Whether `tris` bound a convex polytope that contains `p[ids]`, exactly.
///
/// Checked: every triangle non-degenerate; every directed edge used once and its twin
/// once; Euler characteristic 2; `o` strictly inside every face's plane; every edge
/// convex (the neighbour's far corner on no face's outer side); the surface winds once
/// around `o` (the solid angles add up to 4π: rounded, but the count is an integer, so
/// it cannot err). Then radial projection from `o` is one-to-one, the surface is
/// embedded, and with convex edges it bounds a convex polytope. Each point of `ids` that
/// is not a corner is then inside iff it is inside the face whose cone from `o` holds
/// it, found by walking across the cones' side planes.
fn verify_hull(p: &[[f64; 3]], tris: &[[u32; 3]], ids: &[usize], o: [f64; 3]) -> bool {
    let nf = tris.len();
    if nf < 4 || nf >= NONE as usize {
        return false;
    }
    let mut edges: FastMap<u64, u32> = FastMap::default();
    edges.reserve(3 * nf);
    let mut corner = vec![false; p.len()];
    let mut corners = 0;
    for (f, t) in tris.iter().enumerate() {
        let [a, b, c] = t.map(|v| p[v as usize]);
        if predicates::collinear3d(a, b, c) {
            return false;
        }
        for k in 0..3 {
            if edges
                .insert(edge_key(t[k], t[(k + 1) % 3]), f as u32)
                .is_some()
            {
                return false;
            }
            if !corner[t[k] as usize] {
                corner[t[k] as usize] = true;
                corners += 1;
            }
        }
    }
    if corners + nf != edges.len() / 2 + 2 {
        return false;
    }
    // Neighbour across each edge, and the convexity of that edge.
    let planes: Vec<PlaneSide> = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| p[v as usize]);
            PlaneSide::new(a, b, c)
        })
        .collect();
    let mut adj = vec![[0u32; 3]; nf];
    for (f, t) in tris.iter().enumerate() {
        if planes[f].side(o) != Sign::Negative {
            return false;
        }
        for k in 0..3 {
            let Some(&g) = edges.get(&edge_key(t[(k + 1) % 3], t[k])) else {
                return false;
            };
            adj[f][k] = g;
            let far = tris[g as usize]
                .iter()
                .copied()
                .find(|&v| v != t[k] && v != t[(k + 1) % 3]);
            match far {
                Some(v) if planes[f].side(p[v as usize]) != Sign::Positive => {}
                _ => return false,
            }
        }
    }
    let mut solid = 0.0;
    for t in tris {
        let [a, b, c] = t.map(|v| sub(p[v as usize], o));
        let (la, lb, lc) = (dot(a, a).sqrt(), dot(b, b).sqrt(), dot(c, c).sqrt());
        let num = dot(a, cross(b, c));
        let den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
        solid += 2.0 * math::atan2(num, den);
    }
    let winding = solid / (4.0 * std::f64::consts::PI);
    if (winding - 1.0).abs() >= 0.25 || winding.is_nan() {
        return false;
    }
    let mut f = 0usize;
    for &i in ids {
        if corner[i] {
            continue;
        }
        let q = p[i];
        let mut found = None;
        for step in 0..nf {
            let t = tris[f];
            let out = (0..3).map(|k| (k + step) % 3).find(|&k| {
                let (a, b) = (p[t[k] as usize], p[t[(k + 1) % 3] as usize]);
                predicates::orient3d(o, a, b, q) == Sign::Negative
            });
            match out {
                Some(k) => f = adj[f][k] as usize,
                None => {
                    found = Some(f);
                    break;
                }
            }
        }
        let inside = match found {
            Some(f) => planes[f].side(q) != Sign::Positive,
            // The walk went round in circles: test every face.
            None => planes.iter().all(|s| s.side(q) != Sign::Positive),
        };
        if !inside {
            return false;
        }
    }
    true
}

/// The vertices of `tris`, in increasing order.
pub(crate) fn hull_vertices(tris: &[[u32; 3]]) -> Vec<usize> {
    let n = tris
        .iter()
        .flatten()
        .map(|&i| i as usize + 1)
        .max()
        .unwrap_or(0);
    let mut used = vec![false; n];
    for &i in tris.iter().flatten() {
        used[i as usize] = true;
    }
    (0..n).filter(|&i| used[i]).collect()
}

/// Packs triangles over indices into `pf` as a [`ConvexHull`], with the vertices in
/// increasing index order and the triangles as they come.
pub(crate) fn pack(pf: &[[f32; 3]], tris: &[[u32; 3]]) -> ConvexHull {
    let verts = hull_vertices(tris);
    let mut remap = vec![u32::MAX; pf.len()];
    for (n, &v) in verts.iter().enumerate() {
        remap[v] = n as u32;
    }
    ConvexHull {
        points: verts.iter().map(|&v| pf[v]).collect(),
        triangles: tris.iter().map(|t| t.map(|v| remap[v as usize])).collect(),
    }
}

/// The path [`hull_of_distinct`] took (for the tests).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum HullPath {
    /// parry3d's hull passed the exact check.
    Parry,
    /// The exact quickhull, complete.
    Exact,
    /// The exact quickhull, stopped at the point budget.
    Decimated,
}

/// [`convex_hull`] on distinct, not yet validated points.
fn hull_of_distinct(pf: &[[f32; 3]], max_points: usize) -> Result<ConvexHull, HullError> {
    hull_with_path(pf, max_points).map(|(h, _)| h)
}

/// The points in `f64`, once they are checked to be a hull's input: some, all finite,
/// and few enough for `u32` ids.
pub(crate) fn checked_points(pf: &[[f32; 3]]) -> Result<Vec<[f64; 3]>, HullError> {
    if pf.is_empty() {
        return Err(HullError::Empty);
    }
    if let Some(i) = pf.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(HullError::NonFinite { point: i });
    }
    if pf.len() >= NONE as usize {
        return Err(HullError::InvalidOption { option: "points" });
    }
    Ok(pf.iter().map(|&q| to_f64(q)).collect())
}

fn hull_with_path(pf: &[[f32; 3]], max_points: usize) -> Result<(ConvexHull, HullPath), HullError> {
    let p = checked_points(pf)?;
    let t = initial_tetrahedron(&p)?;
    let extremes = extreme_points(&p);
    let budget = max_points.max(4);
    if budget < p.len() {
        // A budget: the exact quickhull on every point, with no prefilter. Its first
        // steps insert the extremes, after which the points the prefilter would drop are
        // inside and never chosen, so the hull is the same; but each point meets only
        // the faces its conflicts lead to, where the prefilter tests it against every
        // face of the extremes' polytope (about 50), several times the work on a
        // fragment of a few hundred points.
        let all: Vec<usize> = (0..p.len()).collect();
        return Ok(exact_quickhull(pf, &p, t, &extremes, &all, budget));
    }

    // Akl–Toussaint: drop the points inside the polytope of the extremes.
    let mut seeds: Vec<usize> = t.iter().chain(extremes.iter()).copied().collect();
    seeds.sort_unstable();
    seeds.dedup();
    let mut inner = Quickhull::new(&p, t, &seeds);
    inner.run(usize::MAX);
    let inner = inner.triangles();
    let inner_planes: Vec<PlaneSide> = inner
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| p[v as usize]);
            PlaneSide::new(a, b, c)
        })
        .collect();
    let mut keep = vec![false; p.len()];
    for v in hull_vertices(&inner) {
        keep[v] = true;
    }
    for (i, q) in p.iter().enumerate() {
        if !keep[i] && inner_planes.iter().any(|s| s.side(*q) == Sign::Positive) {
            keep[i] = true;
        }
    }
    let candidates: Vec<usize> = (0..p.len()).filter(|&i| keep[i]).collect();

    // parry's hull, where it cannot need decimating and passes the exact check.
    if candidates.len() <= budget {
        if let Some(tris) = parry_hull(pf, &candidates) {
            let o = [0, 1, 2].map(|k| (p[t[0]][k] + p[t[1]][k] + p[t[2]][k] + p[t[3]][k]) * 0.25);
            if verify_hull(&p, &tris, &candidates, o) {
                return Ok((pack(pf, &tris), HullPath::Parry));
            }
        }
    }
    Ok(exact_quickhull(pf, &p, t, &extremes, &candidates, budget))
}

/// The exact quickhull of `p[ids]` from the tetrahedron `t`: the extremes first, then the
/// farthest points, until every point is inside or the polytope has `budget` vertices.
fn exact_quickhull(
    pf: &[[f32; 3]],
    p: &[[f64; 3]],
    t: [usize; 4],
    extremes: &[usize],
    ids: &[usize],
    budget: usize,
) -> (ConvexHull, HullPath) {
    let mut qh = Quickhull::new(p, t, ids);
    for &e in extremes {
        if qh.vertex_count >= budget {
            break;
        }
        qh.insert(e as u32);
    }
    let complete = qh.run(budget);
    let path = if complete {
        HullPath::Exact
    } else {
        HullPath::Decimated
    };
    (pack(pf, &qh.triangles()), path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_points() -> Vec<[f32; 3]> {
        (0..8)
            .map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32])
            .collect()
    }

    fn exact(pf: &[[f32; 3]]) -> (Vec<[f64; 3]>, [usize; 4], Vec<[u32; 3]>) {
        let p: Vec<[f64; 3]> = pf.iter().map(|&q| to_f64(q)).collect();
        let t = initial_tetrahedron(&p).unwrap();
        let ids: Vec<usize> = (0..p.len()).collect();
        let mut qh = Quickhull::new(&p, t, &ids);
        assert!(qh.run(usize::MAX));
        let tris = qh.triangles();
        (p, t, tris)
    }

    fn centre(p: &[[f64; 3]], t: [usize; 4]) -> [f64; 3] {
        [0, 1, 2].map(|k| (p[t[0]][k] + p[t[1]][k] + p[t[2]][k] + p[t[3]][k]) * 0.25)
    }

    /// Every point on no face's outer side, by brute force.
    fn contains_all(p: &[[f64; 3]], tris: &[[u32; 3]]) -> bool {
        p.iter().all(|&q| {
            tris.iter().all(|t| {
                let [a, b, c] = t.map(|v| p[v as usize]);
                predicates::orient3d(a, b, c, q) != Sign::Positive
            })
        })
    }

    #[test]
    fn exact_hull_of_a_cube_with_face_points_is_the_cube() {
        let mut pf = cube_points();
        // Points on faces, edges and inside: none is strictly outside.
        pf.extend([
            [0.5, 0.5, 0.0],
            [0.5, 0.0, 0.0],
            [0.5, 0.5, 0.5],
            [1.0, 0.3, 0.7],
        ]);
        let (p, t, tris) = exact(&pf);
        let ids: Vec<usize> = (0..p.len()).collect();
        assert!(verify_hull(&p, &tris, &ids, centre(&p, t)));
        let h = pack(&pf, &tris);
        assert_eq!(h.points, cube_points());
        assert_eq!(h.triangles.len(), 12);
        assert_eq!(h.volume(), 1.0);
        assert!(p.iter().all(|q| h.contains(*q)));
        assert!(!h.contains([0.5, 0.5, 1.0 + 1e-12]));
    }

    #[test]
    fn a_point_a_hair_outside_is_caught() {
        // parry's tolerance keeps the cube; the exact check does not.
        let mut pf = cube_points();
        pf.push([0.5, 0.5, 1.0 + f32::EPSILON]);
        let cube = exact(&pf[..8]).2;
        let (p, t, tris) = exact(&pf);
        let all: Vec<usize> = (0..9).collect();
        let o = centre(&p, t);
        assert!(verify_hull(&p, &cube, &all[..8], o));
        assert!(!verify_hull(&p, &cube, &all, o));
        assert!(verify_hull(&p, &tris, &all, o));
        let h = convex_hull_of_points(&pf).unwrap();
        assert_eq!(h.points.len(), 9);
        assert!(pf.iter().all(|q| h.contains(to_f64(*q))));
    }

    #[test]
    fn open_inverted_and_doubled_surfaces_are_rejected() {
        let (p, t, tris) = exact(&cube_points());
        let ids: Vec<usize> = (0..8).collect();
        let o = centre(&p, t);
        assert!(verify_hull(&p, &tris, &ids, o));
        assert!(!verify_hull(&p, &tris[1..], &ids, o));
        let flipped: Vec<[u32; 3]> = tris.iter().map(|t| [t[0], t[2], t[1]]).collect();
        assert!(!verify_hull(&p, &flipped, &ids, o));
        let mut twice = tris.clone();
        twice.extend_from_slice(&tris);
        assert!(!verify_hull(&p, &twice, &ids, o));
        // A reflex edge: one corner pushed inwards.
        let mut dent = cube_points();
        dent[7] = [0.9, 0.9, 0.9];
        let dp: Vec<[f64; 3]> = dent.iter().map(|&q| to_f64(q)).collect();
        assert!(!verify_hull(&dp, &tris, &ids, o));
    }

    #[test]
    fn flat_sets_are_rejected_exactly() {
        let line = [
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 1.0],
            [3.0, 3.0, 3.0],
            [2.0, 2.0, 2.0],
        ];
        assert_eq!(convex_hull_of_points(&line), Err(HullError::Flat));
        // Coplanar in x + y + z = 1.
        let plane = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.5, 0.25, 0.25],
        ];
        assert_eq!(convex_hull_of_points(&plane), Err(HullError::Flat));
        assert_eq!(convex_hull_of_points(&[[2.0; 3]; 5]), Err(HullError::Flat));
    }

    /// A seeded generator of points on a grid (many coplanar quadruples) and on a
    /// slightly perturbed sphere.
    fn adversarial(seed: u64, n: usize) -> Vec<[f32; 3]> {
        let mut x = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|i| {
                if i % 2 == 0 {
                    [0, 1, 2].map(|_| (r() * 4.0).floor() as f32 * 0.25)
                } else {
                    let (u, v) = (r() * std::f64::consts::TAU, r() * 2.0 - 1.0);
                    let s = (1.0 - v * v).sqrt();
                    let e = 1.0 + (r() - 0.5) * 1e-6;
                    [s * u.cos() * e, s * u.sin() * e, v * e].map(|c| c as f32)
                }
            })
            .collect()
    }

    #[test]
    fn every_path_contains_every_point_exactly() {
        for seed in 0..40 {
            let pf = adversarial(seed, 50 + 37 * seed as usize);
            let (ids, _) = weld_points(&pf);
            let mut distinct = Vec::new();
            for (i, &id) in ids.iter().enumerate() {
                if id as usize == distinct.len() {
                    distinct.push(pf[i]);
                }
            }
            let p: Vec<[f64; 3]> = distinct.iter().map(|&q| to_f64(q)).collect();
            let (h, _) = hull_with_path(&distinct, usize::MAX).unwrap();
            let back: Vec<[f64; 3]> = h.points.iter().map(|&q| to_f64(q)).collect();
            assert!(verify_hull(
                &back,
                &h.triangles,
                &[],
                centre(&back, initial_tetrahedron(&back).unwrap())
            ));
            assert!(p.iter().all(|q| h.contains(*q)), "seed {seed}");
            // The exact quickhull alone, too.
            let t = initial_tetrahedron(&p).unwrap();
            let all: Vec<usize> = (0..p.len()).collect();
            let mut qh = Quickhull::new(&p, t, &all);
            assert!(qh.run(usize::MAX));
            let tris = qh.triangles();
            assert!(contains_all(&p, &tris), "seed {seed}");
            assert!(verify_hull(&p, &tris, &all, centre(&p, t)), "seed {seed}");
        }
    }

    #[test]
    fn decimation_stays_within_the_budget() {
        // 1000 points on a sphere (Fibonacci spiral): all hull vertices.
        let pf: Vec<[f32; 3]> = (0..1000)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / 1000.0;
                let r = (1.0 - z * z).sqrt();
                let a = i as f64 * 2.399_963_229_728_653;
                [(r * a.cos()) as f32, (r * a.sin()) as f32, z as f32]
            })
            .collect();
        let full = hull_of_distinct(&pf, usize::MAX).unwrap();
        assert_eq!(full.points.len(), 1000);
        for budget in [0, 4, 10, 26, 64, 200, 999] {
            let (h, path) = hull_with_path(&pf, budget).unwrap();
            assert_eq!(path, HullPath::Decimated);
            assert_eq!(h.points.len(), budget.max(4));
            assert!(h.volume() > 0.0 && h.volume() <= full.volume());
            let m = h.to_mesh().unwrap();
            assert_eq!(crate::check_closed(&m), Ok(()));
        }
    }
}
