//! Bonds between fragments: the regions where their cap faces meet.
//!
//! Two fragments that were one piece before a cut touch along that cut's caps: cap
//! triangles of both lie in one plane, face opposite ways and overlap. Later cuts of
//! either side split those triangles differently, so the shared area is the area of
//! overlap of the two fragments' cap triangles, found pair by pair: both triangles are
//! projected along the reference triangle's dominant normal axis, one is clipped by the
//! other's three edges (Sutherland and Hodgman, "Reentrant Polygon Clipping", CACM 17(1),
//! 1974), and the clipped polygon's area and centroid are lifted back onto the
//! reference plane. Each vertex's side of an edge is decided exactly (by
//! [`predicates::orient2d`] on the projected coordinates, which are the input's own);
//! only the new vertices where edges cross are rounded. A bond sums these overlaps per
//! fragment pair. NVIDIA Blast's authoring tools build their bonds from shared faces in
//! the same way; bonds are the input of a support graph and a stress solver.
//!
//! # Tolerance
//! Cap vertices are rounded to `f32`, so the caps of two sides are coplanar only up to
//! that rounding. The tolerance is `tol = 1e-6 · diag + 8 · f32::EPSILON · max_abs`,
//! where `diag` is the diagonal of the bounding box of all the meshes and `max_abs` their
//! largest absolute coordinate: the second term is 16 times the most that rounding to
//! `f32` moves a coordinate, the first a margin for meshes far smaller than their
//! distance from the origin would suggest. Two triangles touch where
//! - their unit normals face opposite ways (dot product below −0.9999), or, for a
//!   triangle so thin that rounding can tilt it further (smallest altitude below
//!   `9 · tol`), at least point apart (dot product below 0);
//! - projected along the reference's dominant axis, they turn opposite ways (exact);
//! - every corner of the smaller lies within `tol` of the larger's plane, or else, at
//!   every corner of their overlap, the two lie within `tol` of each other: rounding
//!   tilts a sliver's plane most, and a sliver's plane extended past its corners can
//!   miss a neighbour that its triangle meets. There a thin triangle's height is
//!   interpolated between its own corners.
//!
//! The shared area is then right up to slivers about one `f32` spacing wide along the
//! caps' boundaries, where a later cut of one side put a new, rounded vertex on a cap
//! edge that the other side keeps whole.
//!
//! # Cost
//! A sort-and-sweep along the longest axis of the fragments' cap bounding boxes finds
//! the fragment pairs that can touch. Each fragment's caps get a bounding-volume
//! hierarchy, split by normal first and then by position, whose nodes also bound the
//! normals; for each pair, the two trees are descended together, so only caps of each
//! near the other's caps, and facing them, are visited, and only triangle pairs whose
//! boxes overlap are clipped. For `n` cap triangles this is `O(n log n)` for the trees
//! plus time proportional to the node and triangle pairs whose boxes overlap, never all
//! pairs of triangles.

use crate::mesh::{Mesh, INSIDE_MATERIAL};
use crate::plane::{cross, dot, norm, scale, sub};
use crate::predicates::{self, Sign};

/// A bond: the region where two fragments' cap faces meet.
#[derive(Clone, Debug, PartialEq)]
pub struct Bond {
    /// The two fragments, as indices into the slice given, the smaller first.
    pub fragments: [u32; 2],
    /// The area of the shared region.
    pub area: f64,
    /// Its centroid (area-weighted).
    pub centroid: [f64; 3],
    /// Its unit normal, pointing from `fragments[0]` towards `fragments[1]` (area-weighted
    /// mean of fragment 0's outward cap normals there).
    pub normal: [f64; 3],
}

/// Options of [`fragment_bonds`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondOptions {
    /// Material of the faces that can bond (cap faces): `INSIDE_MATERIAL` by default.
    pub material: u32,
    /// Bonds smaller than this share of the fragments' bounding-box diagonal squared are
    /// dropped (default 1e-12).
    pub min_area: f64,
}

impl Default for BondOptions {
    fn default() -> Self {
        BondOptions {
            material: INSIDE_MATERIAL,
            min_area: 1e-12,
        }
    }
}

/// Largest dot product of two unit normals that still face opposite ways.
const OPPOSITE: f64 = -0.9999;

/// How far apart the components of a unit normal and of the opposite of another may be
/// when their dot product is below [`OPPOSITE`]: `|a + b| = √(2 + 2 a · b) < √0.0002`,
/// rounded up.
const FACING: f64 = 0.014143;

/// A triangle is thin when its smallest altitude `h` is below this many tolerances:
/// rounding its corners by `tol / 16` (the `f32` share of the tolerance) tilts it by up to
/// `tol / (8 h)`, past `θ = acos(−OPPOSITE)` only where `h < tol / (8 sin θ) ≈ 8.8 tol`.
const THIN: f64 = 9.0;

/// A cap triangle in `f64`.
struct Cap {
    p: [[f64; 3]; 3],
    /// Its outward unit normal.
    normal: [f64; 3],
    area: f64,
    /// Its bounding box.
    b: Aabb,
    /// Whether rounding can tilt it past [`OPPOSITE`] (see [`THIN`]).
    thin: bool,
    /// Which way it turns projected along each axis (exact).
    turn: [Sign; 3],
}

impl Cap {
    /// The box of the normals it may face: its own, or all for a thin triangle.
    fn facing(&self) -> Aabb {
        if self.thin {
            Aabb {
                lo: [-1.0; 3],
                hi: [1.0; 3],
            }
        } else {
            Aabb {
                lo: self.normal,
                hi: self.normal,
            }
        }
    }
}

/// The cap triangles of all meshes, each mesh's as one run.
struct Caps {
    caps: Vec<Cap>,
    /// Per mesh, the range of its caps in `caps`.
    runs: Vec<std::ops::Range<usize>>,
}

/// An axis-aligned box.
#[derive(Clone, Copy)]
struct Aabb {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };

    fn add(&mut self, lo: [f64; 3], hi: [f64; 3]) {
        for k in 0..3 {
            self.lo[k] = self.lo[k].min(lo[k]);
            self.hi[k] = self.hi[k].max(hi[k]);
        }
    }

    fn is_empty(&self) -> bool {
        self.lo[0] > self.hi[0]
    }

    /// Whether `other` comes within `tol` of the box on every axis.
    fn meets(&self, other: &Aabb, tol: f64) -> bool {
        (0..3).all(|k| other.lo[k] <= self.hi[k] + tol && self.lo[k] <= other.hi[k] + tol)
    }

    /// The box of both boxes.
    fn union(&self, other: &Aabb) -> Aabb {
        let mut b = *self;
        b.add(other.lo, other.hi);
        b
    }

    /// The box of the opposite vectors.
    fn negated(&self) -> Aabb {
        Aabb {
            lo: self.hi.map(|x| -x),
            hi: self.lo.map(|x| -x),
        }
    }

    /// The axis along which the box is longest.
    fn longest_axis(&self) -> usize {
        let e = [0, 1, 2].map(|k| self.hi[k] - self.lo[k]);
        if e[0] >= e[1] && e[0] >= e[2] {
            0
        } else if e[1] >= e[2] {
            1
        } else {
            2
        }
    }
}

/// The bonds between `meshes` (each a closed fragment), sorted by `fragments`.
///
/// Two fragments bond where triangles of `options.material` of both lie in one plane,
/// within `1e-6 · diag + 8 · f32::EPSILON · max_abs` (the bounding-box diagonal of all
/// the meshes, and their largest absolute coordinate), face opposite ways and overlap;
/// the overlap is found by Sutherland–Hodgman clipping with exact side tests. Triangles
/// of zero area are ignored. Bounding-volume trees over each fragment's caps keep the
/// comparisons to nearby triangle pairs, never all pairs. Any input is accepted: meshes
/// that do not touch give no bond, and an empty slice none.
pub fn fragment_bonds(meshes: &[&Mesh], options: &BondOptions) -> Vec<Bond> {
    let Some((diag, max_abs)) = extent(meshes) else {
        return Vec::new();
    };
    // See the module's documentation: the rounding of cap vertices to f32.
    let tol = 1e-6 * diag + 8.0 * f32::EPSILON as f64 * max_abs;
    let min_area = options.min_area * diag * diag;
    let caps = gather_caps(meshes, options.material, tol);
    let trees: Vec<Tree> = caps
        .runs
        .iter()
        .map(|r| Tree::new(&caps.caps, r.clone()))
        .collect();
    let boxes: Vec<Aabb> = trees.iter().map(Tree::bounds).collect();
    let mut scratch = Scratch::default();
    // The pairs come sorted, and so do their bonds.
    fragment_pairs(&boxes, tol)
        .into_iter()
        .filter_map(|[a, b]| {
            let sum = pair_contact(&caps.caps, &trees[a], &trees[b], tol, &mut scratch);
            sum.bond([a as u32, b as u32], min_area)
        })
        .collect()
}

/// The diagonal of the bounding box of all positions and their largest absolute
/// coordinate; `None` for no mesh.
fn extent(meshes: &[&Mesh]) -> Option<(f64, f64)> {
    let mut all = Aabb::EMPTY;
    for m in meshes {
        let (lo, hi) = m.bounds();
        all.add(lo.map(f64::from), hi.map(f64::from));
    }
    if all.is_empty() {
        return None;
    }
    let diag = norm(sub(all.hi, all.lo));
    let max_abs = (0..3).fold(0.0f64, |m, k| m.max(all.lo[k].abs()).max(all.hi[k].abs()));
    Some((diag, max_abs))
}

/// Step 1: the triangles of `material` in every mesh, in `f64`, without those of zero
/// area.
fn gather_caps(meshes: &[&Mesh], material: u32, tol: f64) -> Caps {
    let count = meshes
        .iter()
        .map(|m| m.materials().iter().filter(|&&mat| mat == material).count())
        .sum();
    let mut caps = Vec::with_capacity(count);
    let mut runs = Vec::with_capacity(meshes.len());
    for m in meshes {
        let start = caps.len();
        for (tri, _) in m
            .triangles()
            .iter()
            .zip(m.materials())
            .filter(|(_, &mat)| mat == material)
        {
            let p = tri.map(|v| m.positions()[v as usize].map(f64::from));
            caps.extend(cap(p, tol));
        }
        runs.push(start..caps.len());
    }
    Caps { caps, runs }
}

/// The cap triangle `p`, or `None` when its area is zero.
fn cap(p: [[f64; 3]; 3], tol: f64) -> Option<Cap> {
    if predicates::collinear3d(p[0], p[1], p[2]) {
        return None;
    }
    let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
    let len = norm(n);
    if !(len > 0.0 && len.is_finite()) {
        return None;
    }
    let lo = [0, 1, 2].map(|k| p[0][k].min(p[1][k]).min(p[2][k]));
    let hi = [0, 1, 2].map(|k| p[0][k].max(p[1][k]).max(p[2][k]));
    let longest = (0..3)
        .map(|i| norm(sub(p[(i + 1) % 3], p[i])))
        .fold(0.0, f64::max);
    Some(Cap {
        p,
        normal: scale(n, 1.0 / len),
        area: 0.5 * len,
        b: Aabb { lo, hi },
        // Its smallest altitude is `len / longest` (see THIN).
        thin: len < THIN * tol * longest,
        turn: [0, 1, 2].map(|k| {
            let [a, b, c] = p.map(|v| drop_axis(v, k));
            predicates::orient2d(a, b, c)
        }),
    })
}

/// Caps per leaf of a [`Tree`].
const LEAF: usize = 8;

/// A bounding-volume hierarchy over one fragment's caps, in position and in normal: each
/// node's boxes hold its caps', and an inner node halves them at the median along the
/// normal component that varies most, while that is more than [`NORMAL_SPLIT`], so that
/// caps of one plane come together, or else along its box's longest axis.
struct Tree {
    nodes: Vec<Node>,
    /// The fragment's caps (indices into all caps), in the order the leaves cover them.
    caps: Vec<usize>,
    /// Their boxes, in the same order (for locality).
    boxes: Vec<Aabb>,
}

/// Spread of normal components above which a node is halved by normal.
const NORMAL_SPLIT: f64 = 0.1;

/// A node of a [`Tree`]: its boxes, its caps `caps[start..end]`, and its children
/// (`None` for a leaf).
struct Node {
    b: Aabb,
    /// The box of the caps' [`Cap::facing`] boxes.
    facing: Aabb,
    start: usize,
    end: usize,
    children: Option<[usize; 2]>,
}

/// A cap as a tree's build orders it: its box's centre (doubled) and its normal, then
/// its index.
#[derive(Clone, Copy)]
struct Item {
    key: [f64; 6],
    cap: usize,
}

impl Tree {
    /// The tree over `caps[run]`: the thin caps, which may face any way, in a subtree of
    /// their own, so that they do not widen the other nodes' normal boxes.
    fn new(caps: &[Cap], run: std::ops::Range<usize>) -> Tree {
        let mut items: Vec<Item> = run
            .map(|c| {
                let (b, n) = (&caps[c].b, caps[c].normal);
                let key =
                    [0, 1, 2, 3, 4, 5].map(|a| if a < 3 { b.lo[a] + b.hi[a] } else { n[a - 3] });
                Item { key, cap: c }
            })
            .collect();
        items.sort_by_key(|i| caps[i.cap].thin);
        let split = items.iter().filter(|i| !caps[i.cap].thin).count();
        let mut tree = Tree {
            nodes: Vec::new(),
            caps: Vec::new(),
            boxes: Vec::new(),
        };
        let n = items.len();
        if split == 0 || split == n {
            if n > 0 {
                tree.build(caps, &mut items, 0);
            }
        } else {
            tree.nodes.push(Node::EMPTY);
            let (wide, thin) = items.split_at_mut(split);
            let left = tree.build(caps, wide, 0);
            let right = tree.build(caps, thin, split);
            tree.nodes[0] = tree.parent(left, right);
        }
        tree.caps = items.iter().map(|i| i.cap).collect();
        tree.boxes = items.iter().map(|i| caps[i.cap].b).collect();
        tree
    }

    /// Adds the node over `items`, which start at `start` in the tree's order, and those
    /// below it; returns its index.
    fn build(&mut self, caps: &[Cap], items: &mut [Item], start: usize) -> usize {
        let id = self.nodes.len();
        self.nodes.push(Node::EMPTY);
        if items.len() <= LEAF {
            self.nodes[id] = Node::leaf(caps, items, start);
            return id;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 6], [f64::NEG_INFINITY; 6]);
        for it in items.iter() {
            for a in 0..6 {
                lo[a] = lo[a].min(it.key[a]);
                hi[a] = hi[a].max(it.key[a]);
            }
        }
        let widest = |axes: [usize; 3]| {
            axes.into_iter().fold(
                axes[0],
                |m, a| if hi[a] - lo[a] > hi[m] - lo[m] { a } else { m },
            )
        };
        let n = widest([3, 4, 5]);
        let axis = if hi[n] - lo[n] > NORMAL_SPLIT {
            n
        } else {
            widest([0, 1, 2])
        };
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |x, y| {
            x.key[axis].total_cmp(&y.key[axis]).then(x.cap.cmp(&y.cap))
        });
        let (l, r) = items.split_at_mut(mid);
        let left = self.build(caps, l, start);
        let right = self.build(caps, r, start + mid);
        self.nodes[id] = self.parent(left, right);
        id
    }

    /// The node over the two nodes `left` and `right`, which cover adjacent runs.
    fn parent(&self, left: usize, right: usize) -> Node {
        let (l, r) = (&self.nodes[left], &self.nodes[right]);
        Node {
            b: l.b.union(&r.b),
            facing: l.facing.union(&r.facing),
            start: l.start,
            end: r.end,
            children: Some([left, right]),
        }
    }

    /// The box of all its caps (empty for none).
    fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |n| n.b)
    }
}

impl Node {
    const EMPTY: Node = Node {
        b: Aabb::EMPTY,
        facing: Aabb::EMPTY,
        start: 0,
        end: 0,
        children: None,
    };

    /// The leaf over `items`, which start at `start` in its tree's order.
    fn leaf(caps: &[Cap], items: &[Item], start: usize) -> Node {
        let (mut b, mut facing) = (Aabb::EMPTY, Aabb::EMPTY);
        for it in items {
            let c = &caps[it.cap];
            b.add(c.b.lo, c.b.hi);
            let f = c.facing();
            facing.add(f.lo, f.hi);
        }
        Node {
            b,
            facing,
            start,
            end: start + items.len(),
            children: None,
        }
    }
}

/// Step 2a: the fragment pairs `[a, b]`, `a < b`, whose cap boxes come within `tol` of
/// each other, by sort and sweep along the longest axis of all the boxes; sorted.
fn fragment_pairs(boxes: &[Aabb], tol: f64) -> Vec<[usize; 2]> {
    let mut all = Aabb::EMPTY;
    for b in boxes.iter().filter(|b| !b.is_empty()) {
        all.add(b.lo, b.hi);
    }
    if all.is_empty() {
        return Vec::new();
    }
    let axis = all.longest_axis();
    let mut order: Vec<usize> = (0..boxes.len()).filter(|&i| !boxes[i].is_empty()).collect();
    order.sort_by(|&i, &j| {
        boxes[i].lo[axis]
            .total_cmp(&boxes[j].lo[axis])
            .then(i.cmp(&j))
    });
    let mut pairs = Vec::new();
    for (n, &i) in order.iter().enumerate() {
        for &j in &order[n + 1..] {
            if boxes[j].lo[axis] > boxes[i].hi[axis] + tol {
                break;
            }
            if boxes[i].meets(&boxes[j], tol) {
                pairs.push([i.min(j), i.max(j)]);
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

/// Buffers reused from one fragment pair to the next.
#[derive(Default)]
struct Scratch {
    /// The node pairs still to visit.
    stack: Vec<[usize; 2]>,
    /// The candidate triangle pairs, `[cap of a, cap of b]`.
    candidates: Vec<[usize; 2]>,
    /// The polygon being clipped, and the next one.
    poly: Vec<[f64; 2]>,
    next: Vec<[f64; 2]>,
}

/// Steps 2b to 4 for one fragment pair: the sum of the overlaps of their caps.
fn pair_contact(caps: &[Cap], a: &Tree, b: &Tree, tol: f64, s: &mut Scratch) -> ContactSum {
    triangle_pairs(a, b, tol, s);
    let mut sum = ContactSum::default();
    for i in 0..s.candidates.len() {
        let [ca, cb] = s.candidates[i];
        if let Some(patch) = contact(&caps[ca], &caps[cb], tol, s) {
            sum.add(&patch);
        }
    }
    sum
}

/// Step 2b: the pairs of caps of `a` and of `b` whose boxes come within `tol` of each
/// other, into `s.candidates`, by descending both trees together: only the caps of each
/// near the other's take part.
fn triangle_pairs(a: &Tree, b: &Tree, tol: f64, s: &mut Scratch) {
    s.candidates.clear();
    s.stack.clear();
    if !(a.nodes.is_empty() || b.nodes.is_empty()) {
        s.stack.push([0, 0]);
    }
    while let Some([i, j]) = s.stack.pop() {
        let (na, nb) = (&a.nodes[i], &b.nodes[j]);
        if !(na.b.meets(&nb.b, tol) && na.facing.meets(&nb.facing.negated(), FACING)) {
            continue;
        }
        // Descend the node with more caps, or both leaves' caps.
        let a_larger = na.end - na.start >= nb.end - nb.start;
        match (na.children, nb.children) {
            (Some([l, r]), _) if a_larger || nb.children.is_none() => {
                s.stack.extend([[r, j], [l, j]]);
            }
            (_, Some([l, r])) => s.stack.extend([[i, r], [i, l]]),
            _ => {
                for ia in na.start..na.end {
                    let near = &a.boxes[ia];
                    if !near.meets(&nb.b, tol) {
                        continue;
                    }
                    for ib in nb.start..nb.end {
                        if near.meets(&b.boxes[ib], tol) {
                            s.candidates.push([a.caps[ia], b.caps[ib]]);
                        }
                    }
                }
            }
        }
    }
}

/// The overlap of two cap triangles: its area, its area times its centroid, and its
/// area times the first triangle's outward normal there.
struct Patch {
    area: f64,
    moment: [f64; 3],
    normal: [f64; 3],
}

/// Steps 3 and 4: the overlap of cap `a` with cap `b` of another fragment, or `None`
/// when they do not face each other in one plane or do not overlap.
fn contact(a: &Cap, b: &Cap, tol: f64, s: &mut Scratch) -> Option<Patch> {
    // The larger triangle is the reference plane: its normal is the better rounded.
    let a_is_ref = a.area >= b.area;
    let (r, o) = if a_is_ref { (a, b) } else { (b, a) };
    let d = dot(a.normal, b.normal);
    if d >= OPPOSITE && !(d < 0.0 && o.thin) {
        return None;
    }
    let near = near_plane(o, r, tol);
    let k = dominant_axis(r.normal);
    let origin = clip_projected(r, o, k, s)?;
    // Otherwise, apart by more than the tolerance anywhere on the overlap: in different
    // planes.
    let gap = |q: [f64; 2]| (height(r, k, q) - height(o, k, q)).abs() * r.normal[k].abs();
    if !near && s.poly.iter().any(|&q| gap(q) > tol) {
        return None;
    }
    let (area2, centroid2) = polygon_area_centroid(&s.poly, origin)?;
    let area = area2 / r.normal[k].abs();
    let centroid = lift(centroid2, r, k);
    let normal = if a_is_ref {
        r.normal
    } else {
        scale(r.normal, -1.0)
    };
    Some(Patch {
        area,
        moment: scale(centroid, area),
        normal: scale(normal, area),
    })
}

/// Whether every corner of `o` lies within `tol` of `r`'s plane: then so does all of
/// `o`, and its overlap with `r`.
fn near_plane(o: &Cap, r: &Cap, tol: f64) -> bool {
    o.p.iter()
        .all(|&q| dot(sub(q, r.p[0]), r.normal).abs() <= tol)
}

/// The axis of the largest component of `n`.
fn dominant_axis(n: [f64; 3]) -> usize {
    let m = n.map(f64::abs);
    if m[0] >= m[1] && m[0] >= m[2] {
        0
    } else if m[1] >= m[2] {
        1
    } else {
        2
    }
}

/// The coordinates of `p` without axis `k`, in the order `k + 1, k + 2` (exact).
fn drop_axis(p: [f64; 3], k: usize) -> [f64; 2] {
    [p[(k + 1) % 3], p[(k + 2) % 3]]
}

/// The triangle `t` projected along axis `k`, counter-clockwise, and whether that turned
/// it over; `None` when the projection is degenerate (exactly).
fn projected_ccw(t: &Cap, k: usize) -> Option<([[f64; 2]; 3], bool)> {
    let [p, q, r] = t.p.map(|v| drop_axis(v, k));
    match t.turn[k] {
        Sign::Positive => Some(([p, q, r], false)),
        Sign::Negative => Some(([p, r, q], true)),
        Sign::Zero => None,
    }
}

/// The overlap of `r` and `o` projected along axis `k`, into `s.poly`: `o` clipped by
/// the three edges of `r`. Returns the first corner of `r`'s projection, or `None` when
/// they do not face opposite ways there (exactly) or do not overlap.
fn clip_projected(r: &Cap, o: &Cap, k: usize, s: &mut Scratch) -> Option<[f64; 2]> {
    let (clipper, r_turned) = projected_ccw(r, k)?;
    let (subject, o_turned) = projected_ccw(o, k)?;
    if r_turned == o_turned {
        return None;
    }
    s.poly.clear();
    s.poly.extend(subject);
    for e in 0..3 {
        clip_by_edge(&s.poly, clipper[e], clipper[(e + 1) % 3], &mut s.next);
        std::mem::swap(&mut s.poly, &mut s.next);
        if s.poly.len() < 3 {
            return None;
        }
    }
    Some(clipper[0])
}

/// The coordinate `k` of the point of triangle `t` that projects to `q` along axis `k`.
/// For a thin triangle, whose plane rounding may tilt far, it is its corners' coordinates
/// `k` weighted by `q`'s barycentric coordinates in the projection, clamped to the
/// triangle.
fn height(t: &Cap, k: usize, q: [f64; 2]) -> f64 {
    if !t.thin {
        return plane_height(t, k, q);
    }
    let p = t.p.map(|v| drop_axis(v, k));
    let rel = |i: usize| [p[i][0] - q[0], p[i][1] - q[1]];
    let w = [0, 1, 2].map(|i| {
        let (u, v) = (rel((i + 1) % 3), rel((i + 2) % 3));
        u[0] * v[1] - u[1] * v[0]
    });
    let sign = if w[0] + w[1] + w[2] < 0.0 { -1.0 } else { 1.0 };
    let w = w.map(|x| (x * sign).max(0.0));
    let total = w[0] + w[1] + w[2];
    if total == 0.0 {
        return (t.p[0][k] + t.p[1][k] + t.p[2][k]) / 3.0;
    }
    (0..3).map(|i| w[i] * t.p[i][k]).sum::<f64>() / total
}

/// The coordinate `k` of the point of `t`'s plane that projects to `q` along axis `k`
/// (where the normal's component `k` is not small).
fn plane_height(t: &Cap, k: usize, q: [f64; 2]) -> f64 {
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let (n, o) = (t.normal, t.p[0]);
    o[k] - (n[i] * (q[0] - o[i]) + n[j] * (q[1] - o[j])) / n[k]
}

/// One Sutherland–Hodgman pass: the part of `poly` on or left of the directed line
/// `c → d`, into `out`. Sides are exact; crossing points are rounded.
fn clip_by_edge(poly: &[[f64; 2]], c: [f64; 2], d: [f64; 2], out: &mut Vec<[f64; 2]>) {
    out.clear();
    let side = |p: [f64; 2]| predicates::orient2d(c, d, p);
    let Some(&last) = poly.last() else {
        return;
    };
    let (mut p, mut sp) = (last, side(last));
    for &q in poly {
        let sq = side(q);
        if sp != Sign::Zero && sq == sp.flip() {
            out.push(crossing(c, d, p, q));
        }
        if sq != Sign::Negative {
            out.push(q);
        }
        (p, sp) = (q, sq);
    }
}

/// Where the segment `p–q`, whose ends lie strictly on opposite sides of the line
/// `c → d`, crosses it (rounded, and kept between `p` and `q`).
fn crossing(c: [f64; 2], d: [f64; 2], p: [f64; 2], q: [f64; 2]) -> [f64; 2] {
    let side = |x: [f64; 2]| (d[0] - c[0]) * (x[1] - c[1]) - (d[1] - c[1]) * (x[0] - c[0]);
    let (dp, dq) = (side(p), side(q));
    let t = dp / (dp - dq);
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
}

/// The area and centroid of a counter-clockwise polygon (shoelace, about `origin` for
/// precision); `None` when the area is not positive.
fn polygon_area_centroid(poly: &[[f64; 2]], origin: [f64; 2]) -> Option<(f64, [f64; 2])> {
    let rel = |p: [f64; 2]| [p[0] - origin[0], p[1] - origin[1]];
    let (mut twice, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..poly.len() {
        let (p, q) = (rel(poly[i]), rel(poly[(i + 1) % poly.len()]));
        let w = p[0] * q[1] - q[0] * p[1];
        twice += w;
        cx += (p[0] + q[0]) * w;
        cy += (p[1] + q[1]) * w;
    }
    if twice <= 0.0 || !twice.is_finite() {
        return None;
    }
    let c = [
        origin[0] + cx / (3.0 * twice),
        origin[1] + cy / (3.0 * twice),
    ];
    Some((0.5 * twice, c))
}

/// The point of `r`'s plane whose coordinates without axis `k` are `c`.
fn lift(c: [f64; 2], r: &Cap, k: usize) -> [f64; 3] {
    let mut p = [0.0; 3];
    p[(k + 1) % 3] = c[0];
    p[(k + 2) % 3] = c[1];
    p[k] = plane_height(r, k, c);
    p
}

/// Step 5: the overlaps of one fragment pair, summed.
#[derive(Default)]
struct ContactSum {
    area: f64,
    moment: [f64; 3],
    normal: [f64; 3],
}

impl ContactSum {
    fn add(&mut self, p: &Patch) {
        self.area += p.area;
        for k in 0..3 {
            self.moment[k] += p.moment[k];
            self.normal[k] += p.normal[k];
        }
    }

    /// The bond of `fragments`, or `None` when its area is zero or below `min_area`.
    fn bond(&self, fragments: [u32; 2], min_area: f64) -> Option<Bond> {
        let len = norm(self.normal);
        if !(self.area > 0.0 && len > 0.0) || self.area < min_area {
            return None;
        }
        Some(Bond {
            fragments,
            area: self.area,
            centroid: scale(self.moment, 1.0 / self.area),
            normal: scale(self.normal, 1.0 / len),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(p: [[f64; 2]; 3], z: f64) -> Cap {
        cap(p.map(|q| [q[0], q[1], z]), 1e-9).unwrap()
    }

    #[test]
    fn star_of_two_triangles_overlaps_in_a_hexagon() {
        // Two equilateral triangles about the origin, one turned by 180° and facing down:
        // their overlap is the regular hexagon of 2/3 of either's area.
        let h = 3f64.sqrt() / 2.0;
        let up = flat([[1.0, 0.0], [-0.5, h], [-0.5, -h]], 0.0);
        let down = flat([[-1.0, 0.0], [0.5, h], [0.5, -h]], 0.0);
        assert_eq!(down.normal, [0.0, 0.0, -1.0]);
        let mut s = Scratch::default();
        let patch = contact(&up, &down, 1e-9, &mut s).unwrap();
        assert!(
            (patch.area - 2.0 / 3.0 * up.area).abs() < 1e-12,
            "{}",
            patch.area
        );
        assert!(patch.moment.iter().all(|m| m.abs() < 1e-12));
        assert_eq!(patch.normal.map(|n| n / patch.area), [0.0, 0.0, 1.0]);
        // Facing the same way, or a plane apart, they do not touch.
        assert!(contact(&up, &up, 1e-9, &mut s).is_none());
        let lifted = flat([[-1.0, 0.0], [0.5, h], [0.5, -h]], 1e-6);
        assert!(contact(&up, &lifted, 1e-9, &mut s).is_none());
    }

    #[test]
    fn a_tilted_sliver_meets_a_neighbour_its_plane_extended_misses() {
        // A long sliver rising by `rise` across its width of 0.2, and a smaller triangle
        // on z = 0 facing it that reaches 0.5 beyond it: where they overlap they are
        // within `rise` of each other, but its far corner is 3.5 times that from the
        // sliver's plane.
        let tol = 1e-4;
        let sliver = |rise: f64| {
            cap(
                [[0.0, -0.1, 0.0], [10.0, -0.1, 0.0], [10.0, 0.1, rise]],
                tol,
            )
            .unwrap()
        };
        let other = flat([[4.0, -0.05], [5.0, 0.6], [6.0, -0.05]], 0.0);
        let mut s = Scratch::default();
        let (near, far) = (sliver(0.5 * tol), sliver(2.0 * tol));
        assert!(!near_plane(&other, &near, tol));
        let patch = contact(&near, &other, tol, &mut s).unwrap();
        assert!(
            patch.area > 0.01 && patch.area < 0.5 * other.area,
            "{}",
            patch.area
        );
        assert!(contact(&far, &other, tol, &mut s).is_none());
    }

    #[test]
    fn only_thin_triangles_may_tilt_past_the_normal_test() {
        // Both face down, tilted by 5.7° and 5°, within the tolerance of the plane z = 0:
        // rounding can tilt the thin one that far, not the other.
        let tol = 1e-4;
        let big = flat([[-1.0, -1.0], [1.0, -1.0], [0.0, 1.0]], 0.0);
        let tilted = |h: f64, rise: f64| {
            cap([[-0.2, 0.0, 0.0], [0.2, 0.0, 0.0], [0.0, -h, rise]], tol).unwrap()
        };
        let thin = tilted(5e-4, 5e-5);
        let fat = tilted(1e-3, 1e-3 * 5f64.to_radians().tan());
        assert!(thin.thin && !fat.thin);
        assert!(dot(big.normal, thin.normal) > OPPOSITE);
        let mut s = Scratch::default();
        let patch = contact(&big, &thin, tol, &mut s).unwrap();
        assert!((patch.area - 1e-4).abs() < 1e-15, "{}", patch.area);
        assert!(contact(&big, &fat, tol, &mut s).is_none());
    }
}
