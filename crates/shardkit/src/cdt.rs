//! Constrained Delaunay triangulation of planar point sets, for the caps of plane cuts.
//!
//! The Delaunay part follows S. W. Sloan, "A fast algorithm for constructing Delaunay
//! triangulations in the plane", *Advances in Engineering Software* 9(1):34–55 (1987): the
//! points are normalised to the unit square, bin-sorted in snake order on a grid of about
//! N^(1/4) bins a side, and inserted one at a time into a super-triangle. Each point is located
//! by a walk that starts from the last triangle made; it splits its triangle into three (or,
//! when it lies exactly on an edge, the two triangles of that edge into four), and Lawson swaps
//! driven by a LIFO stack restore the Delaunay property. Exact duplicates are merged.
//!
//! The constraints follow S. W. Sloan, "A fast algorithm for generating constrained Delaunay
//! triangulations", *Computers & Structures* 47(3):441–450 (1993, received 1992): for each
//! constraint the edges that cross it are collected, taken from a FIFO queue and swapped when
//! their quadrilateral is strictly convex (put back otherwise), and the Delaunay property is then
//! restored on the newly made edges. A vertex lying exactly inside a constraint splits it.
//!
//! The region kept is decided only by the constraints' directions: a flood fill from the
//! triangle on the left of each constraint (inside) and from the triangle on the right
//! (outside) that never crosses a constraint edge. This handles any nesting of outer loops and
//! holes without loop bookkeeping.
//!
//! Two departures from the papers. Every sign test is exact (through [`crate::predicates`]) on
//! the caller's own coordinates; the unit-square normalisation only feeds the bin sort, so
//! rounding in it cannot change any test. And the super-triangle's three vertices are symbolic
//! points at infinity rather than points 100× the extent away: a finite super-triangle lies
//! inside the huge circumcircle of a sliver whose middle vertex is a hair inside a hull edge
//! (common on the straight sides of a cut), which would leave that sliver out of the hull. Their
//! signs are the limits, exact and consistent, of a concrete family of points (see
//! `orient_to_super`); the triangulation of the real points is then exactly Delaunay up to its
//! convex hull.

use std::collections::VecDeque;
use std::fmt;

use crate::predicates::{incircle, on_segment_interior, orient2d, segments_cross, Sign};

/// "No triangle" / "no constraint".
const NONE: u32 = u32::MAX;

/// Why a constrained triangulation failed.
#[derive(Clone, Debug, PartialEq)]
pub enum CdtError {
    /// A point has a NaN or infinite coordinate.
    NonFinite {
        /// Index of the first such point in the point slice.
        point: usize,
    },
    /// A constraint refers to a point that does not exist.
    IndexOutOfRange {
        /// Index of the first such constraint in the constraint slice.
        constraint: usize,
    },
    /// Two constraints cross each other (indices into the constraint slice).
    CrossingConstraints {
        /// The constraint inserted first (the lower index).
        first: usize,
        /// The constraint whose insertion met the crossing.
        second: usize,
    },
    /// The constraints do not bound a consistent region: some triangle is both on the left of
    /// one constraint and on the right of another without a constraint between them (an open
    /// chain, or a hole with the same orientation as the loop around it).
    InconsistentConstraints {
        /// Index (into the constraint slice) of one of the two constraints that disagree.
        constraint: usize,
    },
    /// More points than the `u32` triangle table can index (the limit is 2^29 − 8, about
    /// 536 million).
    TooManyPoints {
        /// The number of points given.
        count: usize,
    },
    /// More constraints than a `u32` can number.
    TooManyConstraints {
        /// The number of constraints given.
        count: usize,
    },
    /// Internal consistency check failed while locating a point; not expected for any input.
    LocationFailed {
        /// Index of the point in the point slice.
        point: usize,
    },
    /// Internal consistency check failed while recovering a constraint; not expected for any
    /// input.
    RecoveryFailed {
        /// Index of the constraint in the constraint slice.
        constraint: usize,
    },
}

impl fmt::Display for CdtError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CdtError::NonFinite { point } => {
                write!(f, "point {point} has a NaN or infinite coordinate")
            }
            CdtError::IndexOutOfRange { constraint } => {
                write!(
                    f,
                    "constraint {constraint} refers to a point that does not exist"
                )
            }
            CdtError::CrossingConstraints { first, second } => {
                write!(f, "constraints {first} and {second} cross")
            }
            CdtError::InconsistentConstraints { constraint } => write!(
                f,
                "constraint {constraint} disagrees with another about which side is inside"
            ),
            CdtError::TooManyPoints { count } => {
                write!(
                    f,
                    "{count} points are more than the triangulation can index"
                )
            }
            CdtError::TooManyConstraints { count } => {
                write!(f, "{count} constraints are more than a u32 can number")
            }
            CdtError::LocationFailed { point } => {
                write!(f, "internal error: point {point} could not be located")
            }
            CdtError::RecoveryFailed { constraint } => {
                write!(
                    f,
                    "internal error: constraint {constraint} could not be recovered"
                )
            }
        }
    }
}

impl std::error::Error for CdtError {}

/// Delaunay triangulation of the convex hull of `points` (duplicates merged). CCW triangles,
/// indices into `points`.
///
/// Each group of points with identical coordinates is one vertex, named by the group's lowest
/// index. Fewer than three distinct points, or all points collinear, give no triangles. Points
/// with a NaN or infinite coordinate are [`CdtError::NonFinite`].
pub fn delaunay(points: &[[f64; 2]]) -> Result<Vec<[u32; 3]>, CdtError> {
    let tr = Triangulator::new(points)?;
    let n = tr.n;
    Ok(tr
        .tri
        .iter()
        .filter(|t| t.v[0] < n && t.v[1] < n && t.v[2] < n)
        .map(|t| tr.output(t.v))
        .collect())
}

/// Constrained Delaunay triangulation of the region on the LEFT of the directed constraint
/// edges `[a, b]` (outer boundaries counter-clockwise, holes clockwise, any nesting depth, any
/// number of loops). Returns counter-clockwise triangles (indices into `points`) covering
/// exactly that region.
///
/// Duplicate points are merged (the lowest index names the group; a constraint whose two ends
/// merge is dropped). A point exactly inside a constraint splits it. Points inside the region
/// are vertices of the result; points outside are dropped. A constraint given in both
/// directions has the region on both sides. A region that is unbounded (only clockwise loops)
/// is clipped to the convex hull of the points. Errors: [`CdtError::NonFinite`],
/// [`CdtError::IndexOutOfRange`], [`CdtError::CrossingConstraints`] (proper crossings only;
/// touching at a vertex is fine) and [`CdtError::InconsistentConstraints`].
pub fn triangulate_constrained(
    points: &[[f64; 2]],
    constraints: &[[u32; 2]],
) -> Result<Vec<[u32; 3]>, CdtError> {
    check_finite(points)?;
    let n = points.len();
    if let Some(k) = constraints
        .iter()
        .position(|c| c[0] as usize >= n || c[1] as usize >= n)
    {
        return Err(CdtError::IndexOutOfRange { constraint: k });
    }
    if constraints.len() >= NONE as usize {
        return Err(CdtError::TooManyConstraints {
            count: constraints.len(),
        });
    }
    let mut tr = Triangulator::new(points)?;
    tr.begin_constraints();
    let mut rank = vec![0u32; n];
    for (internal, &input) in tr.order.iter().enumerate() {
        rank[input as usize] = internal as u32;
    }
    for (k, c) in constraints.iter().enumerate() {
        let a = tr.alias[rank[c[0] as usize] as usize];
        let b = tr.alias[rank[c[1] as usize] as usize];
        if a != b {
            tr.insert_constraint(a, b, k as u32)?;
        }
    }
    tr.region()
}

fn check_finite(points: &[[f64; 2]]) -> Result<(), CdtError> {
    match points
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        Some(point) => Err(CdtError::NonFinite { point }),
        None => Ok(()),
    }
}

/// Constraint ids carried by one half-edge of a triangle.
#[derive(Clone, Copy)]
struct Con {
    /// A constraint running the same way as the half-edge (its triangle is on the left).
    fwd: u32,
    /// A constraint running the other way (its triangle is on the right).
    rev: u32,
}

const FREE: Con = Con {
    fwd: NONE,
    rev: NONE,
};

impl Con {
    #[inline]
    fn any(self) -> u32 {
        if self.fwd != NONE {
            self.fwd
        } else {
            self.rev
        }
    }
}

/// Where a walk ended.
enum Loc {
    /// Strictly inside the triangle.
    Inside(usize),
    /// Exactly on edge `i` of the triangle.
    OnEdge(usize, usize),
    /// At an existing vertex.
    Vertex(u32),
}

/// How a constraint leaves its current vertex.
enum Start {
    /// Along an existing edge to this vertex (the far end, or a vertex inside the
    /// constraint), held as edge `i` of triangle `t` (in either direction): `(w, t, i)`.
    Edge(u32, usize, usize),
    /// Across edge `e` of triangle `t`, whose first vertex is right of the constraint.
    Cross(usize, usize),
}

/// One row of the triangle table: Sloan's vertex and adjacency arrays side by side.
#[derive(Clone, Copy)]
struct Tri {
    /// Vertices, counter-clockwise.
    v: [u32; 3],
    /// `a[i]` names the twin of edge `i` (from `v[i]` to `v[(i + 1) % 3]`) as
    /// `4 * triangle + edge index` (see `he`), or `NONE` on the super-triangle's boundary.
    a: [u32; 3],
}

/// The half-edge `i` of triangle `t`, as stored in `Tri::a`.
#[inline]
fn he(t: usize, i: usize) -> u32 {
    ((t as u32) << 2) | i as u32
}

/// The triangle of a stored half-edge.
#[inline]
fn tri_of(h: u32) -> usize {
    (h >> 2) as usize
}

/// The edge index of a stored half-edge.
#[inline]
fn edge_of(h: u32) -> usize {
    (h & 3) as usize
}

/// `(i + 1) % 3` for `i < 3`, branch-free.
#[inline]
fn next(i: usize) -> usize {
    (i + 1) * ((i != 2) as usize)
}

/// `(i + 2) % 3` for `i < 3`, branch-free.
#[inline]
fn prev(i: usize) -> usize {
    i + 2 - 3 * ((i != 0) as usize)
}

/// Position of vertex `x` in a triangle, branch-free (these lookups are unpredictable).
#[inline]
fn slot(tri: [u32; 3], x: u32) -> Option<usize> {
    let i = ((tri[1] == x) as usize | (((tri[2] == x) as usize) << 1)).min(2);
    if tri[i] == x {
        Some(i)
    } else {
        None
    }
}

/// The triangle table and the working buffers.
///
/// Vertex ids are positions in bin order; `0..n` are the points and `n`, `n + 1`, `n + 2` are
/// the symbolic super-triangle vertices.
struct Triangulator {
    n: u32,
    pts: Vec<[f64; 2]>,
    /// Internal id → index in the input.
    order: Vec<u32>,
    /// Internal id → internal id of the vertex that represents it (itself unless a duplicate).
    alias: Vec<u32>,
    /// Internal id of a representative → lowest input index of its duplicate group.
    canon: Vec<u32>,
    tri: Vec<Tri>,
    /// Constraint ids per half-edge; empty until `begin_constraints`.
    con: Vec<[Con; 3]>,
    /// Bit `i` set: edge `i` of the triangle is (a piece of) a constraint. Mirrors `con`.
    cmask: Vec<u8>,
    /// Every constraint piece made, as `(from, to, triangle hint, constraint)`.
    pieces: Vec<(u32, u32, u32, u32)>,
    /// One triangle containing each vertex; maintained from `begin_constraints` on.
    vtri: Vec<u32>,
    stack: Vec<u32>,
    /// Edges crossing the constraint being inserted: `(x, y, triangle hint)`.
    cross: VecDeque<(u32, u32, u32)>,
    /// Edges made while removing the crossings: `(x, y, triangle hint)`.
    fresh: Vec<(u32, u32, u32)>,
    /// A triangle that held the constraint piece last made by `remove_crossings`.
    made: u32,
}

impl Triangulator {
    /// Validates, bin-sorts and inserts every point (Sloan 1987).
    fn new(points: &[[f64; 2]]) -> Result<Self, CdtError> {
        check_finite(points)?;
        let count = points.len();
        // 2n + 1 triangles, each naming its half-edges as 4 * triangle + edge in a u32.
        if count > (1 << 29) - 8 {
            return Err(CdtError::TooManyPoints { count });
        }
        let n = count as u32;
        let order = bin_order(points);
        let pts: Vec<[f64; 2]> = order.iter().map(|&i| points[i as usize]).collect();
        let mut tri = Vec::with_capacity(2 * count + 1);
        tri.push(Tri {
            v: [n, n + 1, n + 2],
            a: [NONE; 3],
        });
        let mut tr = Triangulator {
            n,
            pts,
            canon: order.clone(),
            order,
            alias: (0..n).collect(),
            tri,
            con: Vec::new(),
            cmask: Vec::new(),
            pieces: Vec::new(),
            vtri: Vec::new(),
            stack: Vec::with_capacity(64),
            cross: VecDeque::new(),
            fresh: Vec::new(),
            made: NONE,
        };
        let mut last = 0usize;
        for p in 0..n {
            match tr.locate(p, last)? {
                Loc::Vertex(w) => {
                    tr.alias[p as usize] = w;
                    let o = tr.order[p as usize];
                    if o < tr.canon[w as usize] {
                        tr.canon[w as usize] = o;
                    }
                    continue;
                }
                Loc::Inside(t) => tr.split3(t, p),
                Loc::OnEdge(t, i) => tr.split4(t, i, p),
            }
            tr.legalize();
            last = tr.tri.len() - 1;
        }
        Ok(tr)
    }

    #[inline]
    fn p(&self, i: u32) -> [f64; 2] {
        self.pts[i as usize]
    }

    #[inline]
    fn output(&self, t: [u32; 3]) -> [u32; 3] {
        [
            self.canon[t[0] as usize],
            self.canon[t[1] as usize],
            self.canon[t[2] as usize],
        ]
    }

    /// Orientation of `c` relative to `a → b`, super vertices included.
    #[inline]
    fn orient(&self, a: u32, b: u32, c: u32) -> Sign {
        // Real points are exactly the ids below `pts.len()`; comparing the largest id with
        // the length lets the compiler drop the bounds checks.
        let pts = &self.pts[..];
        if (a.max(b).max(c) as usize) < pts.len() {
            orient2d(pts[a as usize], pts[b as usize], pts[c as usize])
        } else {
            orient_symbolic(pts, self.n, a, b, c)
        }
    }

    /// Sign of the lifted determinant of `a, b, c, d` (Positive: `d` strictly inside the
    /// circle through the counter-clockwise `a, b, c`), super vertices included.
    #[inline]
    fn in_circle(&self, a: u32, b: u32, c: u32, d: u32) -> Sign {
        let pts = &self.pts[..];
        if (a.max(b).max(c).max(d) as usize) < pts.len() {
            let p = |i: u32| pts[i as usize];
            incircle(p(a), p(b), p(c), p(d))
        } else {
            in_circle_symbolic(pts, self.n, [a, b, c, d])
        }
    }

    /// Points the stored half-edge `h` (if any) at `to`.
    #[inline]
    fn point(&mut self, h: u32, to: u32) {
        if h != NONE {
            self.tri[tri_of(h)].a[edge_of(h)] = to;
        }
    }

    /// Walking point location (Sloan 1987), from triangle `start`.
    fn locate(&self, p: u32, start: usize) -> Result<Loc, CdtError> {
        let limit = 4 * self.tri.len() + 16;
        let mut t = start;
        let mut skip = 3usize;
        let mut steps = 0usize;
        'walk: loop {
            steps += 1;
            if steps > limit {
                return self.locate_brute(p);
            }
            let Tri { v: tv, a: ta } = self.tri[t];
            let mut o = [Sign::Positive; 3];
            for i in 0..3 {
                if i == skip {
                    // The edge just crossed: `p` is strictly on this side of it.
                    continue;
                }
                let s = self.orient(tv[i], tv[next(i)], p);
                if s == Sign::Negative {
                    let h = ta[i];
                    if h == NONE {
                        return self.locate_brute(p);
                    }
                    t = tri_of(h);
                    skip = edge_of(h);
                    continue 'walk;
                }
                o[i] = s;
            }
            return Ok(self.classify(t, o, p));
        }
    }

    /// Fallback location by scanning every triangle; never expected to run.
    fn locate_brute(&self, p: u32) -> Result<Loc, CdtError> {
        for (t, tr) in self.tri.iter().enumerate() {
            let tv = tr.v;
            let o = [
                self.orient(tv[0], tv[1], p),
                self.orient(tv[1], tv[2], p),
                self.orient(tv[2], tv[0], p),
            ];
            if !o.contains(&Sign::Negative) {
                return Ok(self.classify(t, o, p));
            }
        }
        Err(CdtError::LocationFailed {
            point: self.order[p as usize] as usize,
        })
    }

    fn classify(&self, t: usize, o: [Sign; 3], p: u32) -> Loc {
        let tv = self.tri[t].v;
        let pp = self.p(p);
        for &w in &tv {
            if w < self.n && self.p(w) == pp {
                return Loc::Vertex(w);
            }
        }
        let zeros = o.iter().filter(|&&s| s == Sign::Zero).count();
        let first = o.iter().position(|&s| s == Sign::Zero).unwrap_or(0);
        match zeros {
            0 => Loc::Inside(t),
            1 => Loc::OnEdge(t, first),
            // Two zero edges meet at a vertex, which would be equal to `p`: not reachable
            // with exact predicates, kept total.
            _ => {
                let w = if o[next(first)] == Sign::Zero {
                    tv[next(first)]
                } else {
                    tv[first]
                };
                Loc::Vertex(w)
            }
        }
    }

    /// Splits triangle `t` into three around `p`; all three go on the stack.
    fn split3(&mut self, t: usize, p: u32) {
        let Tri {
            v: [x, y, z],
            a: [nxy, nyz, nzx],
        } = self.tri[t];
        let t1 = self.tri.len();
        let t2 = t1 + 1;
        self.tri[t] = Tri {
            v: [p, x, y],
            a: [he(t2, 2), nxy, he(t1, 0)],
        };
        self.tri.push(Tri {
            v: [p, y, z],
            a: [he(t, 2), nyz, he(t2, 0)],
        });
        self.tri.push(Tri {
            v: [p, z, x],
            a: [he(t1, 2), nzx, he(t, 0)],
        });
        self.point(nxy, he(t, 1));
        self.point(nyz, he(t1, 1));
        self.point(nzx, he(t2, 1));
        self.stack
            .extend_from_slice(&[t as u32, t1 as u32, t2 as u32]);
    }

    /// Splits the two triangles of edge `i` of `t`, which `p` lies exactly on, into four.
    fn split4(&mut self, t: usize, i: usize, p: u32) {
        let Tri { v: tv, a: ta } = self.tri[t];
        let h = ta[i];
        if h == NONE {
            // Not reachable: only real–real edges can hold a point, and they are interior.
            self.split3(t, p);
            return;
        }
        let (x, y, z) = (tv[i], tv[next(i)], tv[prev(i)]);
        let (nyz, nzx) = (ta[next(i)], ta[prev(i)]);
        let (u, j) = (tri_of(h), edge_of(h));
        let Tri { v: uv, a: ua } = self.tri[u];
        let w = uv[prev(j)];
        let (nxw, nwy) = (ua[next(j)], ua[prev(j)]);
        let t2 = self.tri.len();
        let u2 = t2 + 1;
        self.tri[t] = Tri {
            v: [p, y, z],
            a: [he(u2, 2), nyz, he(t2, 0)],
        };
        self.tri[u] = Tri {
            v: [p, x, w],
            a: [he(t2, 2), nxw, he(u2, 0)],
        };
        self.tri.push(Tri {
            v: [p, z, x],
            a: [he(t, 2), nzx, he(u, 0)],
        });
        self.tri.push(Tri {
            v: [p, w, y],
            a: [he(u, 2), nwy, he(t, 0)],
        });
        self.point(nyz, he(t, 1));
        self.point(nzx, he(t2, 1));
        self.point(nxw, he(u, 1));
        self.point(nwy, he(u2, 1));
        self.stack
            .extend_from_slice(&[t as u32, t2 as u32, u as u32, u2 as u32]);
    }

    /// Lawson swaps with a LIFO stack. Every stacked triangle is `(p, a, b)` with the new
    /// point first, so its edge 1 is the one to test.
    fn legalize(&mut self) {
        while let Some(t) = self.stack.pop() {
            let t = t as usize;
            let Tri { v: [p, x, y], a } = self.tri[t];
            let h = a[1];
            if h == NONE {
                continue;
            }
            let d = self.tri[tri_of(h)].v[prev(edge_of(h))];
            if self.in_circle(p, x, y, d) == Sign::Positive {
                let u = self.swap(t, 1);
                self.stack.push(t as u32);
                self.stack.push(u as u32);
            }
        }
    }

    /// Swaps the diagonal shared by `t` (its edge `i`) and the triangle across it. With
    /// `t = (x0, x1, x2)` and the other triangle `(x1, x0, y)`, the result is `t = (x2, x0, y)`
    /// and `u = (x2, y, x1)`; returns `u`. Constraint marks and `vtri` follow when in use.
    fn swap(&mut self, t: usize, i: usize) -> usize {
        let Tri { v: tv, a: ta } = self.tri[t];
        let h = ta[i];
        let (u, j) = (tri_of(h), edge_of(h));
        let Tri { v: uv, a: ua } = self.tri[u];
        let (x0, x1, x2) = (tv[i], tv[next(i)], tv[prev(i)]);
        let y = uv[prev(j)];
        let n_x0y = ua[next(j)];
        let n_yx1 = ua[prev(j)];
        let n_x1x2 = ta[next(i)];
        let n_x2x0 = ta[prev(i)];
        self.tri[t] = Tri {
            v: [x2, x0, y],
            a: [n_x2x0, n_x0y, he(u, 0)],
        };
        self.tri[u] = Tri {
            v: [x2, y, x1],
            a: [he(t, 2), n_yx1, n_x1x2],
        };
        self.point(n_x2x0, he(t, 0));
        self.point(n_x0y, he(t, 1));
        self.point(n_yx1, he(u, 1));
        self.point(n_x1x2, he(u, 2));
        if !self.con.is_empty() {
            let ct = self.con[t];
            let cu = self.con[u];
            self.con[t] = [ct[prev(i)], cu[next(j)], FREE];
            self.con[u] = [FREE, cu[prev(j)], ct[next(i)]];
            let (mt, mu) = (self.cmask[t], self.cmask[u]);
            let bit = |m: u8, k: usize| (m >> k) & 1;
            self.cmask[t] = bit(mt, prev(i)) | (bit(mu, next(j)) << 1);
            self.cmask[u] = (bit(mu, prev(j)) << 1) | (bit(mt, next(i)) << 2);
            // Only x0 (which left u) and x1 (which left t) can lose their triangle.
            self.vtri[x0 as usize] = t as u32;
            self.vtri[x1 as usize] = u as u32;
        }
        u
    }

    /// Prepares constraint marks and the vertex → triangle map.
    fn begin_constraints(&mut self) {
        self.con = vec![[FREE; 3]; self.tri.len()];
        self.cmask = vec![0; self.tri.len()];
        self.vtri = vec![NONE; self.n as usize + 3];
        for (t, tr) in self.tri.iter().enumerate() {
            for &w in &tr.v {
                self.vtri[w as usize] = t as u32;
            }
        }
    }

    /// Like `find_edge`, trying triangle `hint` first.
    #[inline]
    fn find_edge_from(&self, x: u32, y: u32, hint: u32) -> Option<(usize, usize)> {
        if let Some(Tri { v: tv, .. }) = self.tri.get(hint as usize) {
            let has = |w: u32| (w == x) | (w == y);
            let (b0, b1, b2) = (has(tv[0]), has(tv[1]), has(tv[2]));
            if b0 as u32 + b1 as u32 + b2 as u32 == 2 {
                // The edge is the one opposite the vertex that is neither x nor y.
                return Some((hint as usize, (!b0) as usize + 2 * (!b1) as usize));
            }
        }
        self.find_edge(x, y)
    }

    /// A triangle and edge index holding the edge `x–y` in either direction.
    fn find_edge(&self, x: u32, y: u32) -> Option<(usize, usize)> {
        let start = *self.vtri.get(x as usize)? as usize;
        let mut t = start;
        let mut k = slot(self.tri.get(t)?.v, x)?;
        loop {
            let Tri { v: tv, a: ta } = self.tri[t];
            if tv[next(k)] == y {
                return Some((t, k));
            }
            if tv[prev(k)] == y {
                return Some((t, prev(k)));
            }
            // Across the edge x → v[k + 1]; x sits after that edge's twin.
            let h = ta[k];
            if h == NONE {
                return None;
            }
            t = tri_of(h);
            k = next(edge_of(h));
            if t == start {
                return None;
            }
        }
    }

    /// Inserts constraint `k` from `a` to `b` (Sloan 1993), piece by piece where vertices lie
    /// exactly on it.
    fn insert_constraint(&mut self, a: u32, b: u32, k: u32) -> Result<(), CdtError> {
        let fail = CdtError::RecoveryFailed {
            constraint: k as usize,
        };
        let mut cur = a;
        let mut pieces = 0u32;
        while cur != b {
            pieces += 1;
            if pieces > self.n {
                return Err(fail);
            }
            match self.start_segment(cur, b).ok_or_else(|| fail.clone())? {
                Start::Edge(w, t, i) => {
                    self.mark(t, i, cur, k)?;
                    cur = w;
                }
                Start::Cross(t, e) => {
                    let end = self.collect_crossings(cur, b, t, e, k)?;
                    self.remove_crossings(cur, end, k)?;
                    self.restore_delaunay(cur, end, k)?;
                    let (t, i) = self
                        .find_edge_from(cur, end, self.made)
                        .ok_or_else(|| fail.clone())?;
                    self.mark(t, i, cur, k)?;
                    cur = end;
                }
            }
        }
        Ok(())
    }

    /// Turns around `cur` to find how the segment `cur → b` leaves it.
    fn start_segment(&self, cur: u32, b: u32) -> Option<Start> {
        let n = self.n;
        let start = *self.vtri.get(cur as usize)? as usize;
        let k0 = slot(self.tri.get(start)?.v, cur)?;
        // First look for the edge itself around the fan, comparing ids only.
        let (mut t, mut k) = (start, k0);
        loop {
            let Tri { v: tv, a: ta } = self.tri[t];
            if tv[next(k)] == b {
                return Some(Start::Edge(b, t, k));
            }
            if tv[prev(k)] == b {
                return Some(Start::Edge(b, t, prev(k)));
            }
            let h = ta[k];
            if h == NONE {
                return None;
            }
            (t, k) = (tri_of(h), next(edge_of(h)));
            if t == start {
                break;
            }
        }
        // Then find the wedge the segment leaves through. Turning clockwise, each
        // triangle's second neighbour of `cur` is the previous one's first.
        let (pc, pb) = (self.p(cur), self.p(b));
        let (mut t, mut k) = (start, k0);
        let mut o2 = self.orient(cur, b, self.tri[t].v[prev(k)]);
        loop {
            let Tri { v: tv, a: ta } = self.tri[t];
            let (a1, a2) = (tv[next(k)], tv[prev(k)]);
            let o1 = self.orient(cur, b, a1);
            if o1 == Sign::Zero && a1 < n && on_segment_interior(pc, pb, self.p(a1)) {
                return Some(Start::Edge(a1, t, k));
            }
            if o2 == Sign::Zero && a2 < n && on_segment_interior(pc, pb, self.p(a2)) {
                return Some(Start::Edge(a2, t, prev(k)));
            }
            if o1 == Sign::Negative && o2 == Sign::Positive {
                return Some(Start::Cross(t, next(k)));
            }
            let h = ta[k];
            if h == NONE {
                return None;
            }
            (t, k) = (tri_of(h), next(edge_of(h)));
            o2 = o1;
            if t == start {
                return None;
            }
        }
    }

    /// Walks along `cur → b` from the crossed edge `e` of `t`, queueing every crossed edge;
    /// returns where this piece ends (`b`, or a vertex exactly on the segment).
    fn collect_crossings(
        &mut self,
        cur: u32,
        b: u32,
        mut t: usize,
        mut e: usize,
        k: u32,
    ) -> Result<u32, CdtError> {
        self.cross.clear();
        let limit = self.tri.len();
        for _ in 0..limit {
            if (self.cmask[t] >> e) & 1 != 0 {
                return Err(CdtError::CrossingConstraints {
                    first: self.con[t][e].any() as usize,
                    second: k as usize,
                });
            }
            let Tri { v: tv, a: ta } = self.tri[t];
            self.cross.push_back((tv[e], tv[next(e)], t as u32));
            let h = ta[e];
            if h == NONE {
                break;
            }
            let (u, j) = (tri_of(h), edge_of(h));
            let c = self.tri[u].v[prev(j)];
            if c == b {
                return Ok(b);
            }
            match self.orient(cur, b, c) {
                Sign::Zero => return Ok(c),
                Sign::Negative => e = prev(j),
                Sign::Positive => e = next(j),
            }
            t = u;
        }
        Err(CdtError::RecoveryFailed {
            constraint: k as usize,
        })
    }

    /// Sloan's step 3: swaps the queued crossing edges away, FIFO, only where their
    /// quadrilateral is strictly convex. Diagonals that no longer cross go to `fresh`.
    fn remove_crossings(&mut self, cur: u32, end: u32, k: u32) -> Result<(), CdtError> {
        let fail = CdtError::RecoveryFailed {
            constraint: k as usize,
        };
        self.fresh.clear();
        self.made = NONE;
        let mut stall = 0usize;
        while let Some((r, l, hint)) = self.cross.pop_front() {
            let (t, i) = self
                .find_edge_from(r, l, hint)
                .ok_or_else(|| fail.clone())?;
            let Tri { v: tv, a: ta } = self.tri[t];
            let h = ta[i];
            if h == NONE {
                return Err(fail);
            }
            let y = self.tri[tri_of(h)].v[prev(edge_of(h))];
            let (x0, x1, x2) = (tv[i], tv[next(i)], tv[prev(i)]);
            // x2 and y are on opposite sides of x0–x1 already, so the quadrilateral is
            // strictly convex iff x0 and x1 are strictly on opposite sides of x2–y.
            if !strictly_apart(self, x2, y, x0, x1) {
                self.cross.push_back((r, l, t as u32));
                stall += 1;
                if stall > self.cross.len() + 1 {
                    return Err(fail);
                }
                continue;
            }
            stall = 0;
            self.swap(t, i);
            let (at_cur, at_end) = ((x2 == cur) | (y == cur), (x2 == end) | (y == end));
            let real = (x2 < self.n) & (y < self.n);
            if at_cur & at_end {
                self.made = t as u32;
            } else if !(at_cur | at_end)
                && real
                && segments_cross(self.p(cur), self.p(end), self.p(x2), self.p(y))
            {
                self.cross.push_back((x2, y, t as u32));
                continue;
            }
            self.fresh.push((x2, y, t as u32));
        }
        Ok(())
    }

    /// Sloan's step 4: swaps the new edges until all are locally Delaunay.
    fn restore_delaunay(&mut self, cur: u32, end: u32, k: u32) -> Result<(), CdtError> {
        let fail = CdtError::RecoveryFailed {
            constraint: k as usize,
        };
        let m = self.fresh.len();
        let max_passes = m * m + 16;
        for _ in 0..max_passes {
            let mut swapped = false;
            for q in 0..m {
                let (x, y, hint) = self.fresh[q];
                if ((x == cur) & (y == end)) | ((x == end) & (y == cur)) {
                    continue;
                }
                let (t, i) = self
                    .find_edge_from(x, y, hint)
                    .ok_or_else(|| fail.clone())?;
                let Tri { v: tv, a: ta } = self.tri[t];
                let h = ta[i];
                if h == NONE || (self.cmask[t] >> i) & 1 != 0 {
                    continue;
                }
                let d = self.tri[tri_of(h)].v[prev(edge_of(h))];
                if self.in_circle(tv[0], tv[1], tv[2], d) == Sign::Positive {
                    self.swap(t, i);
                    self.fresh[q] = (tv[prev(i)], d, t as u32);
                    swapped = true;
                } else {
                    self.fresh[q].2 = t as u32;
                }
            }
            if !swapped {
                return Ok(());
            }
        }
        Err(fail)
    }

    /// Marks edge `i` of triangle `t`, which joins `x` to another vertex in either direction,
    /// as (a piece of) constraint `k` running away from `x`.
    fn mark(&mut self, t: usize, i: usize, x: u32, k: u32) -> Result<(), CdtError> {
        let h = self.tri[t].a[i];
        if h == NONE {
            return Err(CdtError::RecoveryFailed {
                constraint: k as usize,
            });
        }
        let (u, j) = (tri_of(h), edge_of(h));
        let ((ft, fi), (rt, ri)) = if self.tri[t].v[i] == x {
            ((t, i), (u, j))
        } else {
            ((u, j), (t, i))
        };
        if self.con[ft][fi].fwd == NONE {
            self.con[ft][fi].fwd = k;
        }
        if self.con[rt][ri].rev == NONE {
            self.con[rt][ri].rev = k;
        }
        self.cmask[t] |= 1 << i;
        self.cmask[u] |= 1 << j;
        let to = self.tri[ft].v[next(fi)];
        self.pieces.push((x, to, t as u32, k));
        Ok(())
    }

    /// Flood fill from both sides of every constraint piece (left: inside; right: outside,
    /// unless a constraint runs the other way too), never across a constraint, then the
    /// inside triangles without a super vertex.
    fn region(&self) -> Result<Vec<[u32; 3]>, CdtError> {
        let nt = self.tri.len();
        let mut label = vec![0u8; nt];
        let mut src = vec![NONE; nt];
        // Every triangle is pushed at most once (when first labelled), and a slot is written
        // only after a pop, so `nt` slots suffice; one more keeps that obviously in bounds.
        let mut stack = vec![0u32; nt + 1];
        let mut top = 0usize;
        let mut seed = |t: usize, lab: u8, id: u32, top: &mut usize| -> Result<(), CdtError> {
            if label[t] == 0 {
                label[t] = lab;
                src[t] = id;
                stack[*top] = t as u32;
                *top += 1;
                Ok(())
            } else if label[t] != lab {
                Err(CdtError::InconsistentConstraints {
                    constraint: id as usize,
                })
            } else {
                Ok(())
            }
        };
        for &(x, y, hint, k) in &self.pieces {
            let fail = CdtError::RecoveryFailed {
                constraint: k as usize,
            };
            let (t, i) = self
                .find_edge_from(x, y, hint)
                .ok_or_else(|| fail.clone())?;
            let h = self.tri[t].a[i];
            if h == NONE {
                return Err(fail);
            }
            let (u, j) = (tri_of(h), edge_of(h));
            // `lt` holds the piece as x → y (on its left), `rt` as y → x.
            let (lt, (rt, ri)) = if self.tri[t].v[i] == x {
                (t, (u, j))
            } else {
                (u, (t, i))
            };
            seed(lt, INSIDE, k, &mut top)?;
            if self.con[rt][ri].fwd == NONE {
                seed(rt, OUTSIDE, k, &mut top)?;
            }
        }
        while top > 0 {
            top -= 1;
            let t = stack[top] as usize;
            let (lab, id, mask, a) = (label[t], src[t], self.cmask[t], self.tri[t].a);
            let mut clash = false;
            for (i, &h) in a.iter().enumerate() {
                if (mask >> i) & 1 != 0 || h == NONE {
                    continue;
                }
                // Branch-free push: the test is a coin toss in a flood fill.
                let u = tri_of(h);
                let seen = label[u];
                clash |= (seen != 0) & (seen != lab);
                let new = seen == 0;
                label[u] = lab;
                src[u] = if new { id } else { src[u] };
                stack[top] = u as u32;
                top += new as usize;
            }
            if clash {
                return Err(CdtError::InconsistentConstraints {
                    constraint: id as usize,
                });
            }
        }
        let n = self.n;
        let mut out = Vec::with_capacity(nt);
        for (t, &l) in self.tri.iter().zip(&label) {
            if l == INSIDE && t.v[0] < n && t.v[1] < n && t.v[2] < n {
                out.push(self.output(t.v));
            }
        }
        Ok(out)
    }
}

/// Flood-fill labels.
const INSIDE: u8 = 1;
const OUTSIDE: u8 = 2;

/// Sloan's bin sort: point indices in snake order over a grid of about N^(1/4) bins a side,
/// computed on coordinates normalised to the unit square (a counting sort, stable in a bin).
fn bin_order(points: &[[f64; 2]]) -> Vec<u32> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in points {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let d = (x1 - x0).max(y1 - y0);
    let scale = if d > 0.0 && d.is_finite() {
        1.0 / d
    } else {
        0.0
    };
    let nd = ((n as f64).sqrt().sqrt().round() as usize).max(1);
    let ndf = nd as f64;
    let mut bins = Vec::with_capacity(n);
    let mut start = vec![0u32; nd * nd + 1];
    for p in points {
        // `as usize` saturates (NaN → 0), and `min` keeps the top edge in the last bin.
        let j = ((((p[0] - x0) * scale) * ndf) as usize).min(nd - 1);
        let i = ((((p[1] - y0) * scale) * ndf) as usize).min(nd - 1);
        let b = if i & 1 == 0 {
            i * nd + j
        } else {
            (i + 1) * nd - 1 - j
        };
        bins.push(b as u32);
        start[b + 1] += 1;
    }
    for b in 1..start.len() {
        start[b] += start[b - 1];
    }
    let mut order = vec![0u32; n];
    for (i, &b) in bins.iter().enumerate() {
        let s = &mut start[b as usize];
        order[*s as usize] = i as u32;
        *s += 1;
    }
    order
}

// ---------------------------------------------------------------------------------------------
// Predicates with the symbolic super-triangle, built on `crate::predicates`.
//
// The super vertices are the limits t → ∞ of
//     S0 = (−t, −t²),   S1 = (t⁴, t³),   S2 = (−t⁷, t⁸),
// a counter-clockwise triangle that contains any bounded set for t large. Every determinant
// involving them is a polynomial in t; its sign for large t is the sign of its leading
// nonzero coefficient, and the coefficients below reduce to exact coordinate comparisons,
// `orient2d`, `incircle` and `on_segment_interior` on real points. Since every sign is the
// sign of one concrete configuration (any large enough t), the triangulation is a genuine
// Delaunay triangulation of the real points plus those three, and its real triangles are the
// Delaunay triangulation of the real points' convex hull.
// ---------------------------------------------------------------------------------------------

/// Whether `c` and `d` lie strictly on opposite sides of the line `a → b` (two exact
/// orientations; super vertices allowed).
#[inline]
fn strictly_apart(tr: &Triangulator, a: u32, b: u32, c: u32, d: u32) -> bool {
    let oc = tr.orient(a, b, c);
    oc != Sign::Zero && tr.orient(a, b, d) == oc.flip()
}

/// Sign of `a − b`, exact for floats.
#[inline]
fn cmp_sign(a: f64, b: f64) -> Sign {
    if a > b {
        Sign::Positive
    } else if a < b {
        Sign::Negative
    } else {
        Sign::Zero
    }
}

/// Orientation of super vertex `S_k` relative to the directed line `x → y` of real points.
/// Leading terms of `cross(y − x, S_k − x)`: S0: −t²·dx + t·dy; S1: −t⁴·dy + t³·dx;
/// S2: t⁸·dx + t⁷·dy, with `(dx, dy) = y − x`. Zero only when `x == y`.
fn orient_to_super(pts: &[[f64; 2]], x: u32, y: u32, k: u32) -> Sign {
    let (px, py) = (pts[x as usize], pts[y as usize]);
    let dx = cmp_sign(py[0], px[0]);
    let dy = cmp_sign(py[1], px[1]);
    match k {
        0 => {
            if dx != Sign::Zero {
                dx.flip()
            } else {
                dy
            }
        }
        1 => {
            if dy != Sign::Zero {
                dy.flip()
            } else {
                dx
            }
        }
        _ => {
            if dx != Sign::Zero {
                dx
            } else {
                dy
            }
        }
    }
}

/// `orient2d` with at least one super vertex among `a, b, c`.
fn orient_symbolic(pts: &[[f64; 2]], n: u32, a: u32, b: u32, c: u32) -> Sign {
    let supers = (a >= n) as u32 + (b >= n) as u32 + (c >= n) as u32;
    match supers {
        0 => orient2d(pts[a as usize], pts[b as usize], pts[c as usize]),
        1 => {
            // Cyclic rotation keeps the orientation; bring the super vertex last.
            let (x, y, s) = if c >= n {
                (a, b, c)
            } else if a >= n {
                (b, c, a)
            } else {
                (c, a, b)
            };
            orient_to_super(pts, x, y, s - n)
        }
        2 => {
            // (r, Si, Sj) is counter-clockwise iff j = i + 1 (mod 3): the real point is inside.
            let (si, sj) = if a < n {
                (b, c)
            } else if b < n {
                (c, a)
            } else {
                (a, b)
            };
            if (si - n + 1) % 3 == sj - n {
                Sign::Positive
            } else {
                Sign::Negative
            }
        }
        _ => {
            if a == b || b == c || a == c {
                Sign::Zero
            } else if (a - n + 1) % 3 == b - n {
                Sign::Positive
            } else {
                Sign::Negative
            }
        }
    }
}

/// Whether real `q` lies strictly inside the circle through real `r` and super vertices `Si`,
/// `Sj` (`{i, j}` given as `lo < hi`). The circle tends to a half-plane through `r` whose
/// normal is the leading direction of its centre: `(t⁴/2, −t³/2)` for {S0, S1},
/// `(−t⁷/2, t⁸/2)` for {S1, S2} and `(−t⁹/4, t⁸/4)` for {S0, S2}.
fn inside_two_super(r: [f64; 2], q: [f64; 2], lo: u32, hi: u32) -> bool {
    match (lo, hi) {
        (0, 1) => q[0] > r[0] || (q[0] == r[0] && q[1] < r[1]),
        (1, 2) => q[1] > r[1] || (q[1] == r[1] && q[0] < r[0]),
        _ => q[0] < r[0] || (q[0] == r[0] && q[1] > r[1]),
    }
}

/// Parity of the permutation that lists positions `perm` (a permutation of 0..4): true if odd.
fn odd_permutation(perm: [usize; 4]) -> bool {
    let mut inversions = 0;
    for i in 0..4 {
        for j in i + 1..4 {
            if perm[i] > perm[j] {
                inversions += 1;
            }
        }
    }
    inversions % 2 == 1
}

/// The lifted (in-circle) determinant of `v` with at least one super vertex. It is
/// alternating, so the points are first rearranged into a standard pattern and the sign is
/// flipped for an odd rearrangement.
fn in_circle_symbolic(pts: &[[f64; 2]], n: u32, v: [u32; 4]) -> Sign {
    let mut real = [0usize; 4];
    let mut sup = [0usize; 4];
    let (mut nr, mut ns) = (0, 0);
    for (i, &x) in v.iter().enumerate() {
        if x < n {
            real[nr] = i;
            nr += 1;
        } else {
            sup[ns] = i;
            ns += 1;
        }
    }
    let p = |i: usize| pts[v[i] as usize];
    let (perm, s) = match ns {
        0 => return incircle(p(0), p(1), p(2), p(3)),
        1 => {
            // D(x, y, S, z): leading coefficient orient(x, y, z); if zero, z is on line x–y and
            // lies inside the circle through x, y, S exactly when strictly between x and y.
            let (x, y, z) = (real[0], real[1], real[2]);
            let o = orient2d(p(x), p(y), p(z));
            let s = if o != Sign::Zero {
                o
            } else {
                let os = orient_to_super(pts, v[x], v[y], v[sup[0]] - n);
                if on_segment_interior(p(x), p(y), p(z)) {
                    os
                } else if p(z) == p(x) || p(z) == p(y) {
                    Sign::Zero
                } else {
                    os.flip()
                }
            };
            ([x, y, sup[0], z], s)
        }
        2 => {
            // D(r, Si, Sj, q) = ±1 by the half-plane limit of the circle through r, Si, Sj.
            let (r, q) = (real[0], real[1]);
            let (i, j) = (v[sup[0]] - n, v[sup[1]] - n);
            let s = if p(q) == p(r) || i == j {
                Sign::Zero
            } else {
                let inside = inside_two_super(p(r), p(q), i.min(j), i.max(j));
                let base = if inside {
                    Sign::Positive
                } else {
                    Sign::Negative
                };
                if (i + 1) % 3 == j {
                    base
                } else {
                    base.flip()
                }
            };
            ([r, sup[0], sup[1], q], s)
        }
        3 => {
            // D(Si, Sj, Sk, r): every real point is inside the super-triangle's circle.
            let (i, j, k) = (v[sup[0]] - n, v[sup[1]] - n, v[sup[2]] - n);
            let s = if i == j || j == k || i == k {
                Sign::Zero
            } else if (i + 1) % 3 == j {
                Sign::Positive
            } else {
                Sign::Negative
            };
            ([sup[0], sup[1], sup[2], real[0]], s)
        }
        _ => return Sign::Zero,
    };
    if odd_permutation(perm) {
        s.flip()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spade::handles::{FixedFaceHandle, FixedVertexHandle, InnerTag};
    use spade::{ConstrainedDelaunayTriangulation, DelaunayTriangulation, Point2, Triangulation};
    use std::collections::{HashMap, HashSet};

    /// xorshift64* — enough randomness for seeded tests.
    struct Rng(u64);

    impl Rng {
        fn new(seed: u64) -> Self {
            Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
        }
        fn u64(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }
        fn f(&mut self) -> f64 {
            (self.u64() >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.f()
        }
        fn below(&mut self, n: usize) -> usize {
            (self.u64() % n as u64) as usize
        }
    }

    fn key(p: [f64; 2]) -> (u64, u64) {
        ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
    }

    /// Lowest index of each group of identical points.
    fn canon_of(points: &[[f64; 2]]) -> Vec<u32> {
        let mut first: HashMap<(u64, u64), u32> = HashMap::new();
        points
            .iter()
            .enumerate()
            .map(|(i, p)| *first.entry(key(*p)).or_insert(i as u32))
            .collect()
    }

    /// The constraints as directed pieces between canonical vertices, split at every point
    /// exactly inside them (brute force).
    fn pieces(points: &[[f64; 2]], constraints: &[[u32; 2]]) -> Vec<(u32, u32)> {
        let canon = canon_of(points);
        let reps: Vec<u32> = (0..points.len() as u32)
            .filter(|&i| canon[i as usize] == i)
            .collect();
        let mut out = Vec::new();
        for c in constraints {
            let (a, b) = (canon[c[0] as usize], canon[c[1] as usize]);
            if a == b {
                continue;
            }
            let (pa, pb) = (points[a as usize], points[b as usize]);
            let ax = if (pb[0] - pa[0]).abs() >= (pb[1] - pa[1]).abs() {
                0
            } else {
                1
            };
            let mut on: Vec<u32> = reps
                .iter()
                .copied()
                .filter(|&r| on_segment_interior(pa, pb, points[r as usize]))
                .collect();
            let dir = if pb[ax] > pa[ax] { 1.0 } else { -1.0 };
            on.sort_by(|&x, &y| {
                let (px, py) = (points[x as usize][ax] * dir, points[y as usize][ax] * dir);
                px.total_cmp(&py)
            });
            let mut prev = a;
            for w in on.into_iter().chain(std::iter::once(b)) {
                out.push((prev, w));
                prev = w;
            }
        }
        out
    }

    fn tri_area(points: &[[f64; 2]], t: [u32; 3]) -> f64 {
        let [a, b, c] = t.map(|i| points[i as usize]);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    }

    fn shoelace(points: &[[f64; 2]], constraints: &[[u32; 2]]) -> f64 {
        constraints
            .iter()
            .map(|c| {
                let (a, b) = (points[c[0] as usize], points[c[1] as usize]);
                0.5 * (a[0] * b[1] - a[1] * b[0])
            })
            .sum()
    }

    /// Structural checks shared by every test: canonical distinct indices, CCW and
    /// non-degenerate, each directed edge once, every piece present with the region on its
    /// left, and every other interior edge locally Delaunay (exact incircle).
    /// `presence`: `Some(true)` requires every piece as a directed edge (region on its left),
    /// `Some(false)` in either direction, `None` not at all.
    fn check(
        points: &[[f64; 2]],
        tris: &[[u32; 3]],
        pieces: &[(u32, u32)],
        presence: Option<bool>,
    ) {
        let canon = canon_of(points);
        let mut apex: HashMap<(u32, u32), u32> = HashMap::new();
        for t in tris {
            for &v in t {
                assert_eq!(
                    canon[v as usize], v,
                    "vertex {v} is not its group's lowest index"
                );
            }
            let [a, b, c] = t.map(|i| points[i as usize]);
            assert_eq!(orient2d(a, b, c), Sign::Positive, "triangle {t:?} not CCW");
            for i in 0..3 {
                let e = (t[i], t[(i + 1) % 3]);
                assert!(apex.insert(e, t[(i + 2) % 3]).is_none(), "edge {e:?} twice");
            }
        }
        let cons: HashSet<(u32, u32)> =
            pieces.iter().flat_map(|&(a, b)| [(a, b), (b, a)]).collect();
        if let Some(directed) = presence {
            for &(a, b) in pieces {
                let present =
                    apex.contains_key(&(a, b)) || (!directed && apex.contains_key(&(b, a)));
                assert!(present, "constraint piece {a}->{b} missing");
            }
        }
        for (&(a, b), &c) in &apex {
            if cons.contains(&(a, b)) {
                continue;
            }
            if let Some(&d) = apex.get(&(b, a)) {
                let p = |i: u32| points[i as usize];
                assert_ne!(
                    incircle(p(a), p(b), p(c), p(d)),
                    Sign::Positive,
                    "edge {a}-{b} is not locally Delaunay"
                );
            }
        }
    }

    fn total_area(points: &[[f64; 2]], tris: &[[u32; 3]]) -> f64 {
        tris.iter().map(|&t| tri_area(points, t)).sum()
    }

    fn assert_rel(a: f64, b: f64, tol: f64) {
        let scale = a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        assert!((a - b).abs() <= tol * scale, "{a} vs {b}");
    }

    /// spade's count of the inner faces of the region on the left of the pieces (flood fill
    /// over spade's CDT with the same rules as ours).
    fn spade_region_count(points: &[[f64; 2]], pieces: &[(u32, u32)]) -> usize {
        let canon = canon_of(points);
        let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
        let mut handle: HashMap<u32, FixedVertexHandle> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            if canon[i] == i as u32 {
                let h = cdt.insert(Point2::new(p[0], p[1])).expect("spade insert");
                handle.insert(i as u32, h);
            }
        }
        for &(a, b) in pieces {
            cdt.add_constraint(handle[&a], handle[&b]);
        }
        let directed: HashSet<(u32, u32)> = pieces.iter().copied().collect();
        let mut label: HashMap<FixedFaceHandle<InnerTag>, bool> = HashMap::new();
        let mut stack = Vec::new();
        let mut seed = |f: Option<FixedFaceHandle<InnerTag>>, inside: bool, stack: &mut Vec<_>| {
            if let Some(f) = f {
                match label.get(&f) {
                    None => {
                        label.insert(f, inside);
                        stack.push(f);
                    }
                    Some(&l) => assert_eq!(l, inside, "spade flood fill conflict"),
                }
            }
        };
        for &(a, b) in pieces {
            let e = cdt
                .get_edge_from_neighbors(handle[&a], handle[&b])
                .expect("spade lacks a constraint edge");
            seed(e.face().as_inner().map(|f| f.fix()), true, &mut stack);
            if !directed.contains(&(b, a)) {
                seed(
                    e.rev().face().as_inner().map(|f| f.fix()),
                    false,
                    &mut stack,
                );
            }
        }
        while let Some(f) = stack.pop() {
            let inside = label[&f];
            for e in cdt.face(f).adjacent_edges() {
                if e.is_constraint_edge() {
                    continue;
                }
                if let Some(g) = e.rev().face().as_inner() {
                    let g = g.fix();
                    match label.get(&g) {
                        None => {
                            label.insert(g, inside);
                            stack.push(g);
                        }
                        Some(&l) => assert_eq!(l, inside, "spade flood fill conflict"),
                    }
                }
            }
        }
        label.values().filter(|&&l| l).count()
    }

    fn spade_delaunay_count(points: &[[f64; 2]]) -> usize {
        let mut dt = DelaunayTriangulation::<Point2<f64>>::new();
        for p in points {
            dt.insert(Point2::new(p[0], p[1])).expect("spade insert");
        }
        dt.num_inner_faces()
    }

    /// Full check of one constrained case against spade; returns the triangles.
    fn check_cdt(points: &[[f64; 2]], constraints: &[[u32; 2]]) -> Vec<[u32; 3]> {
        let tris = triangulate_constrained(points, constraints).expect("triangulation");
        let pcs = pieces(points, constraints);
        check(points, &tris, &pcs, Some(true));
        assert_eq!(
            tris.len(),
            spade_region_count(points, &pcs),
            "count vs spade"
        );
        tris
    }

    fn hull_area(points: &[[f64; 2]]) -> f64 {
        let mut p: Vec<[f64; 2]> = points.to_vec();
        p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        p.dedup();
        if p.len() < 3 {
            return 0.0;
        }
        let mut h: Vec<[f64; 2]> = Vec::new();
        for pass in 0..2 {
            let start = h.len();
            let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
                Box::new(p.iter())
            } else {
                Box::new(p.iter().rev())
            };
            for &q in iter {
                while h.len() >= start + 2
                    && orient2d(h[h.len() - 2], h[h.len() - 1], q) != Sign::Positive
                {
                    h.pop();
                }
                h.push(q);
            }
            h.pop();
        }
        let m = h.len();
        (0..m)
            .map(|i| {
                let (a, b) = (h[i], h[(i + 1) % m]);
                0.5 * (a[0] * b[1] - a[1] * b[0])
            })
            .sum()
    }

    fn check_delaunay(points: &[[f64; 2]]) -> Vec<[u32; 3]> {
        let tris = delaunay(points).expect("delaunay");
        check(points, &tris, &[], Some(true));
        assert_eq!(tris.len(), spade_delaunay_count(points), "count vs spade");
        let hull = hull_area(points);
        if hull > 0.0 {
            assert_rel(total_area(points, &tris), hull, 1e-12);
        }
        tris
    }

    /// A star-shaped loop around `c`: `n` vertices, radii in `[r0, r1]`, CCW or CW.
    fn star(
        rng: &mut Rng,
        points: &mut Vec<[f64; 2]>,
        cons: &mut Vec<[u32; 2]>,
        c: [f64; 2],
        n: usize,
        (r0, r1): (f64, f64),
        ccw: bool,
    ) {
        let base = points.len() as u32;
        for k in 0..n {
            let th = std::f64::consts::TAU * (k as f64 + 0.8 * rng.f()) / n as f64;
            let th = if ccw { th } else { -th };
            let r = rng.range(r0, r1);
            points.push([c[0] + r * th.cos(), c[1] + r * th.sin()]);
        }
        for k in 0..n as u32 {
            cons.push([base + k, base + (k + 1) % n as u32]);
        }
    }

    /// A square loop of side `2h` around the origin with `m` points a side, CCW or CW.
    fn square(points: &mut Vec<[f64; 2]>, cons: &mut Vec<[u32; 2]>, h: f64, m: usize, ccw: bool) {
        let base = points.len() as u32;
        let corners = [[-h, -h], [h, -h], [h, h], [-h, h]];
        let mut loop_pts = Vec::new();
        for s in 0..4 {
            let (a, b) = (corners[s], corners[(s + 1) % 4]);
            for k in 0..m {
                let f = k as f64 / m as f64;
                loop_pts.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
            }
        }
        if !ccw {
            loop_pts.reverse();
        }
        let n = loop_pts.len() as u32;
        points.extend(loop_pts);
        for k in 0..n {
            cons.push([base + k, base + (k + 1) % n]);
        }
    }

    fn normalised(mut tris: Vec<[u32; 3]>) -> Vec<[u32; 3]> {
        for t in &mut tris {
            let k = (0..3).min_by_key(|&i| t[i]).unwrap_or(0);
            t.rotate_left(k);
        }
        tris.sort_unstable();
        tris
    }

    #[test]
    fn symbolic_predicates_match_a_large_finite_super_triangle() {
        let t = 65536.0f64;
        let sup = [
            [-t, -t * t],
            [t.powi(4), t.powi(3)],
            [-t.powi(7), t.powi(8)],
        ];
        let mut rng = Rng::new(7);
        let mut pts: Vec<[f64; 2]> = (0..12)
            .map(|_| [rng.below(7) as f64 - 3.0, rng.below(7) as f64 - 3.0])
            .collect();
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        pts.dedup();
        let n = pts.len() as u32;
        let coord = |i: u32| {
            if i < n {
                pts[i as usize]
            } else {
                sup[(i - n) as usize]
            }
        };
        let ids: Vec<u32> = (0..n + 3).collect();
        for _ in 0..20000 {
            let v: Vec<u32> = (0..4).map(|_| ids[rng.below(ids.len())]).collect();
            let distinct: HashSet<u32> = v.iter().copied().collect();
            if distinct.len() < 4 || v.iter().all(|&x| x < n) {
                continue;
            }
            let o = orient_symbolic(&pts, n, v[0], v[1], v[2]);
            assert_eq!(
                o,
                orient2d(coord(v[0]), coord(v[1]), coord(v[2])),
                "orient {v:?}"
            );
            let c = in_circle_symbolic(&pts, n, [v[0], v[1], v[2], v[3]]);
            let e = incircle(coord(v[0]), coord(v[1]), coord(v[2]), coord(v[3]));
            assert_eq!(c, e, "incircle {v:?}");
        }
    }

    #[test]
    fn delaunay_matches_spade_on_random_points() {
        for seed in 0..6u64 {
            let mut rng = Rng::new(seed);
            for &n in &[3usize, 4, 7, 30, 300, 3000] {
                let pts: Vec<[f64; 2]> = (0..n).map(|_| [rng.f(), rng.f()]).collect();
                check_delaunay(&pts);
            }
        }
    }

    #[test]
    fn delaunay_keeps_hull_slivers() {
        // The middle point sits a hair inside the hull edge: the sliver's circumcircle is
        // far larger than any finite super-triangle 100× the extent.
        let pts = [[0.0, 0.0], [1.0, 0.0], [0.5, 1e-13], [0.5, 1.0]];
        assert_eq!(check_delaunay(&pts).len(), 3);
        let mut pts: Vec<[f64; 2]> = (0..=40)
            .map(|i| {
                let x = i as f64 / 40.0;
                [x, if i % 2 == 1 { 1e-15 * (i as f64) } else { 0.0 }]
            })
            .collect();
        pts.push([0.5, -1.0]);
        pts.push([0.3, 1e-16]);
        check_delaunay(&pts);
    }

    #[test]
    fn delaunay_grids_duplicates_and_degenerate_input() {
        let mut pts: Vec<[f64; 2]> = Vec::new();
        for i in 0..17 {
            for j in 0..11 {
                pts.push([i as f64 * 0.25, j as f64 * 0.5]);
            }
        }
        check_delaunay(&pts);
        let mut dup = pts.clone();
        for k in (0..pts.len()).step_by(3) {
            dup.push(pts[k]);
            dup.insert(0, pts[(k * 7) % pts.len()]);
        }
        check_delaunay(&dup);
        // Points on a circle (all cocircular) plus its centre.
        let mut circ: Vec<[f64; 2]> = (0..8)
            .map(|k| {
                let c = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
                let d = [[0.6, 0.8], [-0.8, 0.6], [-0.6, -0.8], [0.8, -0.6]];
                if k % 2 == 0 {
                    c[k / 2]
                } else {
                    d[k / 2]
                }
            })
            .collect();
        check_delaunay(&circ);
        circ.push([0.0, 0.0]);
        check_delaunay(&circ);
        assert!(delaunay(&[]).expect("empty").is_empty());
        assert!(delaunay(&[[1.0, 2.0], [3.0, 4.0]]).expect("two").is_empty());
        let line: Vec<[f64; 2]> = (0..10).map(|i| [i as f64, 2.0 * i as f64]).collect();
        assert!(delaunay(&line).expect("collinear").is_empty());
        assert!(delaunay(&[[1.0, 1.0]; 5]).expect("one point").is_empty());
    }

    #[test]
    fn random_polygons_with_holes_match_spade() {
        for seed in 0..12u64 {
            let mut rng = Rng::new(100 + seed);
            let mut pts = Vec::new();
            let mut cons = Vec::new();
            let n_out = 3 + rng.below(400);
            star(
                &mut rng,
                &mut pts,
                &mut cons,
                [0.0, 0.0],
                n_out,
                (0.6, 1.0),
                true,
            );
            let holes = rng.below(3);
            let centres = [[0.0, 0.0], [-0.3, 0.15], [0.3, -0.1]];
            let radii = [(0.05, 0.12), (0.03, 0.1), (0.04, 0.09)];
            for (&c, &r) in centres.iter().zip(&radii).take(holes) {
                let m = 3 + rng.below(60);
                star(&mut rng, &mut pts, &mut cons, c, m, r, false);
            }
            let n = pts.len();
            let tris = check_cdt(&pts, &cons);
            assert_eq!(tris.len(), n + 2 * holes - 2);
            assert_rel(total_area(&pts, &tris), shoelace(&pts, &cons), 1e-12);
            // Free points, inside and outside, change nothing but the vertex set.
            for _ in 0..rng.below(200) {
                pts.push([rng.range(-1.2, 1.2), rng.range(-1.2, 1.2)]);
            }
            let tris = check_cdt(&pts, &cons);
            assert_rel(total_area(&pts, &tris), shoelace(&pts, &cons), 1e-12);
        }
    }

    #[test]
    fn nested_annuli_and_figure_eight() {
        let mut pts = Vec::new();
        let mut cons = Vec::new();
        // Annulus 8/6, inside its hole an annulus 4/2, inside that hole a square 1.
        square(&mut pts, &mut cons, 8.0, 5, true);
        square(&mut pts, &mut cons, 6.0, 4, false);
        square(&mut pts, &mut cons, 4.0, 3, true);
        square(&mut pts, &mut cons, 2.0, 2, false);
        square(&mut pts, &mut cons, 1.0, 1, true);
        let mut rng = Rng::new(3);
        for _ in 0..300 {
            pts.push([rng.range(-9.0, 9.0), rng.range(-9.0, 9.0)]);
        }
        let tris = check_cdt(&pts, &cons);
        let expect = 4.0 * (64.0 - 36.0 + 16.0 - 4.0 + 1.0);
        assert_rel(total_area(&pts, &tris), expect, 1e-12);

        // Figure-8: two squares touching at the origin, both counter-clockwise.
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [-1.0, 0.0],
            [-1.0, -1.0],
            [0.0, -1.0],
            [0.5, 0.5],
            [-0.5, -0.5],
            [0.5, -0.5],
        ];
        let cons = [
            [0, 1],
            [1, 2],
            [2, 3],
            [3, 0],
            [0, 4],
            [4, 5],
            [5, 6],
            [6, 0],
        ];
        let tris = check_cdt(&pts, &cons);
        assert_rel(total_area(&pts, &tris), 2.0, 1e-12);
        assert!(tris.iter().all(|t| !t.contains(&9)), "outside point used");

        // A lone clockwise loop: the unbounded outside, clipped to the convex hull.
        let mut pts = Vec::new();
        let mut cons = Vec::new();
        square(&mut pts, &mut cons, 1.0, 2, false);
        pts.extend([
            [-3.0, -2.0],
            [4.0, -2.5],
            [3.0, 3.0],
            [-2.0, 2.0],
            [0.2, 0.1],
        ]);
        let tris = check_cdt(&pts, &cons);
        assert_rel(total_area(&pts, &tris), hull_area(&pts) - 4.0, 1e-12);
        assert!(
            tris.iter().all(|t| !t.contains(&12)),
            "point inside the hole used"
        );
    }

    #[test]
    fn collinear_grids_and_points_on_constraints() {
        // A 12 × 8 grid; the outer constraints join only the corners, so every boundary grid
        // point splits them. A CW rectangular hole on grid lines, and a diagonal given both
        // ways through grid points.
        let (w, h) = (12usize, 8usize);
        let mut pts = Vec::new();
        for j in 0..=h {
            for i in 0..=w {
                pts.push([i as f64, j as f64]);
            }
        }
        let id = |i: usize, j: usize| (j * (w + 1) + i) as u32;
        let mut cons = vec![
            [id(0, 0), id(w, 0)],
            [id(w, 0), id(w, h)],
            [id(w, h), id(0, h)],
            [id(0, h), id(0, 0)],
        ];
        cons.extend([
            [id(2, 2), id(2, 5)],
            [id(2, 5), id(6, 5)],
            [id(6, 5), id(6, 2)],
            [id(6, 2), id(2, 2)],
        ]);
        cons.push([id(7, 0), id(11, 4)]);
        cons.push([id(11, 4), id(7, 0)]);
        let tris = check_cdt(&pts, &cons);
        assert_rel(total_area(&pts, &tris), (w * h) as f64 - 12.0, 1e-12);

        // Unreferenced points exactly inside the edges of a square.
        let pts = [
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 4.0],
            [0.0, 4.0],
            [1.0, 0.0],
            [3.0, 0.0],
            [4.0, 2.5],
            [2.0, 4.0],
            [0.0, 1.0],
            [1.5, 2.0],
        ];
        let cons = [[0, 1], [1, 2], [2, 3], [3, 0]];
        let tris = check_cdt(&pts, &cons);
        assert_eq!(tris.len(), 2 * 10 - 9 - 2);
        assert_rel(total_area(&pts, &tris), 16.0, 1e-12);
    }

    #[test]
    fn duplicate_points_merge_to_lowest_index() {
        let pts = [
            [0.0, 0.0], // 0
            [2.0, 0.0], // 1
            [2.0, 2.0], // 2
            [0.0, 2.0], // 3
            [2.0, 0.0], // 4 = 1
            [2.0, 2.0], // 5 = 2
            [1.0, 1.0], // 6
            [1.0, 1.0], // 7 = 6
            [0.0, 0.0], // 8 = 0
        ];
        // The loop uses the duplicates; [4, 1] merges to nothing and is dropped.
        let cons = [[8, 4], [4, 1], [1, 5], [2, 3], [3, 0]];
        let tris = check_cdt(&pts, &cons);
        assert_eq!(tris.len(), 4);
        let used: HashSet<u32> = tris.iter().flatten().copied().collect();
        assert_eq!(used, [0, 1, 2, 3, 6].into_iter().collect());
        let d = check_delaunay(&pts);
        assert_eq!(d.len(), 4);
    }

    #[test]
    fn constraints_both_ways_keep_both_sides() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        // A unit square (all four points cocircular) with the diagonal 1–3 given both ways.
        let cons = [[0, 1], [1, 2], [2, 3], [3, 0], [1, 3], [3, 1]];
        let tris = check_cdt(&pts, &cons);
        assert_eq!(tris.len(), 2);
        // An isolated both-ways segment inside a square.
        let pts = [
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 4.0],
            [0.0, 4.0],
            [1.0, 1.3],
            [3.0, 2.9],
        ];
        let cons = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 4]];
        check_cdt(&pts, &cons);
    }

    #[test]
    fn random_segments_both_ways_match_spade() {
        for seed in 0..8u64 {
            let mut rng = Rng::new(500 + seed);
            let n = 50 + rng.below(400);
            let mut pts: Vec<[f64; 2]> = (0..n)
                .map(|_| [rng.below(1000) as f64 * 1e-3, rng.below(1000) as f64 * 1e-3])
                .collect();
            // Exactly collinear triples on purpose.
            for k in 0..20 {
                let y = 0.05 * k as f64;
                pts.push([0.1, y]);
                pts.push([0.55, y]);
                pts.push([0.9, y]);
            }
            let n = pts.len();
            // Non-crossing segments, each given both ways: both sides of each are inside, so
            // the region is every triangle reachable from a segment without crossing one.
            let mut segs: Vec<[u32; 2]> = Vec::new();
            for _ in 0..3 * n {
                let (a, b) = (rng.below(n) as u32, rng.below(n) as u32);
                let (pa, pb) = (pts[a as usize], pts[b as usize]);
                if pa == pb {
                    continue;
                }
                let ok = segs.iter().all(|s| {
                    let (pc, pd) = (pts[s[0] as usize], pts[s[1] as usize]);
                    let collinear_overlap =
                        orient2d(pa, pb, pc) == Sign::Zero && orient2d(pa, pb, pd) == Sign::Zero;
                    !segments_cross(pa, pb, pc, pd) && !collinear_overlap
                });
                if ok {
                    segs.push([a, b]);
                }
            }
            let mut cons = Vec::new();
            for s in &segs {
                cons.push(*s);
                cons.push([s[1], s[0]]);
            }
            let tris = triangulate_constrained(&pts, &cons).expect("cdt");
            let pcs = pieces(&pts, &cons);
            check(&pts, &tris, &pcs, Some(false));
            // The region is the part of the hull reachable from the segments: spade agrees.
            assert_eq!(tris.len(), spade_region_count(&pts, &pcs));
        }
    }

    /// A star-shaped loop snapped to the integer grid (many collinear and cocircular
    /// points, some duplicates); `None` when snapping broke its star shape.
    fn snapped_star(
        rng: &mut Rng,
        points: &mut Vec<[f64; 2]>,
        cons: &mut Vec<[u32; 2]>,
        n: usize,
        (r0, r1): (f64, f64),
        ccw: bool,
    ) -> Option<()> {
        let mut p = Vec::new();
        for k in 0..n {
            let th = std::f64::consts::TAU * (k as f64 + 0.5 * rng.f()) / n as f64;
            let r = rng.range(r0, r1);
            p.push([(r * th.cos()).round(), (r * th.sin()).round()]);
        }
        p.dedup();
        if p.len() > 1 && p[0] == p[p.len() - 1] {
            p.pop();
        }
        let m = p.len();
        let ok =
            m >= 3 && (0..m).all(|k| orient2d([0.0, 0.0], p[k], p[(k + 1) % m]) == Sign::Positive);
        if !ok {
            return None;
        }
        if !ccw {
            p.reverse();
        }
        let base = points.len() as u32;
        points.extend(p);
        for k in 0..m as u32 {
            cons.push([base + k, base + (k + 1) % m as u32]);
        }
        Some(())
    }

    #[test]
    fn snapped_grid_polygons_match_spade() {
        let mut done = 0;
        for seed in 0..60u64 {
            let mut rng = Rng::new(900 + seed);
            let mut pts = Vec::new();
            let mut cons = Vec::new();
            let n = 8 + rng.below(120);
            if snapped_star(&mut rng, &mut pts, &mut cons, n, (14.0, 30.0), true).is_none() {
                continue;
            }
            let m = 4 + rng.below(30);
            if snapped_star(&mut rng, &mut pts, &mut cons, m, (3.0, 9.0), false).is_none() {
                continue;
            }
            for _ in 0..rng.below(150) {
                pts.push([rng.below(61) as f64 - 30.0, rng.below(61) as f64 - 30.0]);
            }
            let tris = check_cdt(&pts, &cons);
            assert_rel(total_area(&pts, &tris), shoelace(&pts, &cons), 1e-12);
            done += 1;
        }
        assert!(done > 20, "only {done} valid cases");
    }

    #[test]
    fn nearly_collinear_cap_sides_match_spade() {
        // A cap-like loop: a rectangle whose sides carry many points that are a few ulps off
        // the straight line, inwards and outwards, plus a hole of the same kind.
        let mut rng = Rng::new(77);
        let mut side_loop =
            |pts: &mut Vec<[f64; 2]>, cons: &mut Vec<[u32; 2]>, h: f64, ccw: bool| {
                let corners = [[-h, -h * 0.6], [h, -h * 0.6], [h, h * 0.6], [-h, h * 0.6]];
                let mut lp = Vec::new();
                for s in 0..4 {
                    let (a, b) = (corners[s], corners[(s + 1) % 4]);
                    let m = 30 + rng.below(40);
                    for k in 0..m {
                        let f = k as f64 / m as f64;
                        let mut q = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
                        if k > 0 {
                            let ulps = rng.below(7) as f64 - 3.0;
                            q[(s + 1) % 2] += ulps * f64::EPSILON * h;
                        }
                        lp.push(q);
                    }
                }
                if !ccw {
                    lp.reverse();
                }
                let base = pts.len() as u32;
                let n = lp.len() as u32;
                pts.extend(lp);
                for k in 0..n {
                    cons.push([base + k, base + (k + 1) % n]);
                }
            };
        let mut pts = Vec::new();
        let mut cons = Vec::new();
        side_loop(&mut pts, &mut cons, 1.0, true);
        side_loop(&mut pts, &mut cons, 0.3, false);
        let tris = check_cdt(&pts, &cons);
        assert_eq!(tris.len(), pts.len() + 2 - 2);
        assert_rel(total_area(&pts, &tris), shoelace(&pts, &cons), 1e-12);
        check_delaunay(&pts);
    }

    #[test]
    fn arbitrary_input_gives_a_result_or_a_typed_error() {
        let mut seen = HashSet::new();
        for seed in 0..300u64 {
            let mut rng = Rng::new(3000 + seed);
            let n = 1 + rng.below(60);
            let grid = 1 + rng.below(8);
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|_| [rng.below(grid + 1) as f64, rng.below(grid + 1) as f64])
                .collect();
            let cons: Vec<[u32; 2]> = (0..rng.below(12))
                .map(|_| [rng.below(n) as u32, rng.below(n) as u32])
                .collect();
            match triangulate_constrained(&pts, &cons) {
                Ok(tris) => {
                    check(&pts, &tris, &pieces(&pts, &cons), None);
                    seen.insert("ok");
                }
                Err(CdtError::CrossingConstraints { first, second }) => {
                    assert!(first < second && second < cons.len());
                    seen.insert("crossing");
                }
                Err(CdtError::InconsistentConstraints { constraint }) => {
                    assert!(constraint < cons.len());
                    seen.insert("inconsistent");
                }
                Err(e) => panic!("unexpected {e:?} for seed {seed}"),
            }
            check(&pts, &delaunay(&pts).expect("delaunay"), &[], None);
        }
        assert_eq!(seen.len(), 3, "{seen:?}");
    }

    #[test]
    fn scaled_inputs_give_the_same_topology() {
        let mut rng = Rng::new(42);
        let mut pts = Vec::new();
        let mut cons = Vec::new();
        star(
            &mut rng,
            &mut pts,
            &mut cons,
            [0.3, -0.2],
            300,
            (0.6, 1.0),
            true,
        );
        star(
            &mut rng,
            &mut pts,
            &mut cons,
            [0.3, -0.2],
            40,
            (0.1, 0.3),
            false,
        );
        for _ in 0..100 {
            pts.push([rng.range(-1.0, 1.5), rng.range(-1.2, 1.0)]);
        }
        let base = normalised(check_cdt(&pts, &cons));
        for s in [1e-6, 1e6] {
            let scaled: Vec<[f64; 2]> = pts.iter().map(|p| [p[0] * s, p[1] * s]).collect();
            let tris = normalised(check_cdt(&scaled, &cons));
            assert_eq!(tris, base, "scale {s}");
            let d0 = normalised(delaunay(&pts).expect("dt"));
            let d1 = normalised(delaunay(&scaled).expect("dt"));
            assert_eq!(d0, d1, "delaunay scale {s}");
        }
    }

    #[test]
    fn errors_name_the_culprit() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let loop4 = [[0, 1], [1, 2], [2, 3], [3, 0]];
        let mut bad = sq.to_vec();
        bad.push([f64::NAN, 0.0]);
        bad.push([0.5, f64::INFINITY]);
        assert_eq!(
            triangulate_constrained(&bad, &loop4),
            Err(CdtError::NonFinite { point: 4 })
        );
        assert_eq!(delaunay(&bad), Err(CdtError::NonFinite { point: 4 }));
        bad[4] = [0.5, 0.5];
        assert_eq!(delaunay(&bad), Err(CdtError::NonFinite { point: 5 }));

        let cons = [[0, 1], [1, 2], [2, 7], [3, 0]];
        assert_eq!(
            triangulate_constrained(&sq, &cons),
            Err(CdtError::IndexOutOfRange { constraint: 2 })
        );

        let cons = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [3, 1]];
        assert_eq!(
            triangulate_constrained(&sq, &cons),
            Err(CdtError::CrossingConstraints {
                first: 4,
                second: 5
            })
        );

        // A hole with the same orientation as its outer loop.
        let mut pts = Vec::new();
        let mut cons = Vec::new();
        square(&mut pts, &mut cons, 2.0, 1, true);
        square(&mut pts, &mut cons, 1.0, 1, true);
        match triangulate_constrained(&pts, &cons) {
            Err(CdtError::InconsistentConstraints { constraint }) => assert!(constraint < 8),
            other => panic!("expected InconsistentConstraints, got {other:?}"),
        }
        // An open chain has no consistent inside.
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.4]];
        assert!(matches!(
            triangulate_constrained(&pts, &[[0, 1], [1, 2]]),
            Err(CdtError::InconsistentConstraints { .. })
        ));
        // No constraints: an empty region.
        assert_eq!(triangulate_constrained(&pts, &[]), Ok(Vec::new()));
        assert_eq!(triangulate_constrained(&[], &[]), Ok(Vec::new()));
        let msg = CdtError::CrossingConstraints {
            first: 1,
            second: 2,
        }
        .to_string();
        assert!(msg.contains('1') && msg.contains('2'));
    }
}
