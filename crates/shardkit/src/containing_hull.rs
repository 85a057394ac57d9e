//! Containing hulls for colliders: a convex polytope of at most `max_points` vertices
//! with every input point inside or on it, exactly.
//!
//! 1. **The exact hull**, by the quickhull of [`crate::quickhull`] (C. B. Barber,
//!    D. P. Dobkin and H. Huhdanpaa, "The Quickhull Algorithm for Convex Hulls", ACM
//!    TOMS 22(4), 1996) with exact visibility tests. If it has at most `max_points`
//!    vertices, it is the answer: its vertices are input points.
//! 2. **An outer polytope by cutting planes**, otherwise, in the manner of Kelley's
//!    cutting-plane method (J. E. Kelley, "The cutting-plane method for solving convex
//!    programs", J. SIAM 8(4), 1960): start from the points' bounding box (a corner
//!    tetrahedron when `max_points < 8`), then, again and again, take the polytope's
//!    vertex farthest outside the exact hull and cut it off by the hull's face plane it
//!    lies farthest outside of, moved outwards by a margin `δ`. Every cut keeps the whole
//!    exact hull on its inner side, so the polytope always contains it. A cut that would
//!    leave more than `max_points` vertices is skipped; the cutting stops after 8 skips,
//!    or when no vertex lies more than `δ` outside the hull. New vertices sit where a
//!    cut crosses an edge, made once per edge.
//! 3. **Rounding, checked exactly.** The polytope's vertices are rounded to `f32` and
//!    hulled exactly again, and every vertex of the exact hull is tested against that
//!    hull exactly (the face whose cone from an inner point holds it is found by a walk
//!    across exact cone tests, then one exact plane test). `δ` starts at 2⁻²⁰ times the
//!    largest coordinate magnitude, eight times the `f32` rounding of a vertex, so the
//!    test passes; if a vertex were outside, `δ` would grow 16-fold and step 2 rerun
//!    (three times), and then the answer would be the points' bounding box (exact: its
//!    corners are coordinates of the points; the exact hull when `max_points < 8`).
//!
//! So the result always contains every input point, exactly, and it has at most
//! `max(max_points, 4)` vertices except in that last fallback for `max_points < 8`.
//! Measured, see [`containing_hull`].

use crate::convex_hull::{
    checked_points, convex_hull_of_points, cross, dot, hull_vertices, initial_tetrahedron,
    mesh_points, pack, sub, ConvexHull, HullError,
};
use crate::mesh::{weld_points, Mesh};
use crate::predicates::{self, PlaneSide, Sign};
use crate::quickhull::{hull_of, quickhull, Hull};

/// "No vertex" / "no face".
const NONE: u32 = u32::MAX;

/// Cuts skipped (over the budget, or numerically inconsistent) before the cutting stops.
const MAX_SKIPS: usize = 8;

/// A convex polytope with at most `max_points` vertices (at least 4) that contains every
/// vertex of `mesh`, exactly: the exact hull when it has that few vertices, otherwise an
/// outer polytope of the hull's face planes (see the module documentation).
///
/// Measured with `max_points` 64 on 100 fragments of the bunny (built-in, and
/// bunny-small of `../shared/meshes`), planar and Voronoi: the exact hull has at most 64
/// vertices for 76% and 58% of planar fragments, 9% and 3% of Voronoi ones; the result
/// has 36–62 vertices on average, over-covers the exact hull by 0.1–0.5% on average and
/// 4.0% at worst, and over-covers the fragment itself by 5.5–9.2% on average (its own
/// concavity, mostly). It costs about as much as [`crate::convex_hull`] with the same
/// budget on planar fragments and 1.3–1.5 times as much on Voronoi ones, most of it the
/// exact hull of every point.
///
/// Same input, same output, bit for bit.
///
/// # Errors
/// [`HullError::Empty`], [`HullError::NonFinite`] or [`HullError::Flat`] when the mesh's
/// points bound no volume.
pub fn containing_hull(mesh: &Mesh, max_points: usize) -> Result<ConvexHull, HullError> {
    containing_hull_of_points(&mesh_points(mesh), max_points)
}

/// [`containing_hull`] of a point set (duplicates allowed).
///
/// # Errors
/// As [`containing_hull`].
pub fn containing_hull_of_points(
    points: &[[f32; 3]],
    max_points: usize,
) -> Result<ConvexHull, HullError> {
    let p = checked_points(points)?;
    let t = initial_tetrahedron(&p)?;
    let (pf, tris, adjacent) = match quickhull(&p, t) {
        Some(h) => (points.to_vec(), h.triangles, Some(h.adjacent)),
        None => {
            // Never seen: the proven exact quickhull of `convex_hull` instead.
            let h = convex_hull_of_points(points)?;
            (h.points, h.triangles, None)
        }
    };
    let budget = max_points.max(4);
    let verts = hull_vertices(&tris);
    if verts.len() <= budget {
        return Ok(pack(&pf, &tris));
    }
    let hv: Vec<[f64; 3]> = verts.iter().map(|&i| pf[i].map(f64::from)).collect();
    // One per triangle (a degenerate one, never made, is never violated).
    let planes: Vec<([f64; 3], f64)> = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| pf[v as usize].map(f64::from));
            let n = cross(sub(b, a), sub(c, a));
            let len = dot(n, n).sqrt();
            if len > 0.0 {
                let u = n.map(|x| x / len);
                (u, dot(u, a))
            } else {
                ([0.0; 3], f64::INFINITY)
            }
        })
        .collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for q in &hv {
        for k in 0..3 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let scale = (0..3).fold(0.0f64, |m, k| m.max(lo[k].abs()).max(hi[k].abs()));
    let mut delta = scale * (-20f64).exp2();
    for _ in 0..4 {
        let mut outer = Outer::start(&planes, adjacent.as_deref(), lo, hi, budget, delta, scale);
        outer.cut_all(budget);
        if let Some(h) = round_and_check(&outer.vertices(), &hv, budget) {
            return Ok(h);
        }
        delta *= 16.0;
    }
    if budget >= 8 {
        let corners: Vec<[f32; 3]> = (0..8)
            .map(|c| [0, 1, 2].map(|k| (if (c >> k) & 1 == 0 { lo[k] } else { hi[k] }) as f32))
            .collect();
        let box_hull = corners.iter().map(|q| q.map(f64::from)).collect::<Vec<_>>();
        if let Some(h) = hull_of(&box_hull) {
            return Ok(pack(&corners, &h.triangles));
        }
    }
    Ok(pack(&pf, &tris))
}

/// How a cut went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cut {
    Done,
    /// It would leave more vertices than the budget.
    OverBudget,
    /// The faces did not clip into one cap loop (rounding); the polytope is unchanged.
    Inconsistent,
}

/// The outer polytope: vertices, and faces as counter-clockwise (from outside) loops.
struct Outer<'a> {
    /// The exact hull's face planes: unit normal, offset.
    planes: &'a [([f64; 3], f64)],
    /// The faces across each face's edges, if known.
    adjacent: Option<&'a [[u32; 3]]>,
    v: Vec<[f64; 3]>,
    alive: Vec<bool>,
    /// Per vertex: how far it lies outside the hull's planes (largest), and that plane.
    worst: Vec<(f64, u32)>,
    alive_count: usize,
    faces: Vec<Vec<u32>>,
    delta: f64,
    /// Vertices within `tau` of a cut plane count as on it.
    tau: f64,
    // Scratch.
    s: Vec<f64>,
    /// Per new vertex, the plane to climb from: its cut-off end's.
    from: Vec<u32>,
    crossings: Vec<(u32, u32, u32)>,
    clipped: Vec<u32>,
    pairs: Vec<(u32, u32)>,
}

impl<'a> Outer<'a> {
    /// The bounding box `lo − δ .. hi + δ`, or below 8 vertices a corner tetrahedron.
    fn start(
        planes: &'a [([f64; 3], f64)],
        adjacent: Option<&'a [[u32; 3]]>,
        lo: [f64; 3],
        hi: [f64; 3],
        budget: usize,
        delta: f64,
        scale: f64,
    ) -> Outer<'a> {
        let lo = lo.map(|c| c - delta);
        let hi = hi.map(|c| c + delta);
        let (v, faces): (Vec<[f64; 3]>, Vec<Vec<u32>>) = if budget >= 8 {
            let v = (0..8)
                .map(|c| [0, 1, 2].map(|k| if (c >> k) & 1 == 0 { lo[k] } else { hi[k] }))
                .collect();
            let faces = crate::voronoi_cells::BOX_FACES;
            (v, faces.iter().map(|f| f.to_vec()).collect())
        } else {
            // x, y, z ≥ lo and x + y + z ≤ the largest sum over the box's far corner.
            let reach = (0..3).map(|k| hi[k] - lo[k]).sum::<f64>() + 2.0 * delta;
            let mut v = vec![lo; 4];
            for k in 0..3 {
                v[k + 1][k] += reach;
            }
            let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
            (v, faces.iter().map(|f| f.to_vec()).collect())
        };
        let mut o = Outer {
            planes,
            adjacent,
            alive: vec![true; v.len()],
            worst: Vec::with_capacity(4 * budget),
            alive_count: v.len(),
            v,
            faces,
            delta,
            tau: scale * (-40f64).exp2(),
            s: Vec::new(),
            from: Vec::new(),
            crossings: Vec::new(),
            clipped: Vec::new(),
            pairs: Vec::new(),
        };
        for i in 0..o.v.len() {
            let w = o.violation(o.v[i]);
            o.worst.push(w);
        }
        o
    }

    /// The largest signed distance of `x` outside the hull's planes, and that plane
    /// (the first on ties).
    fn violation(&self, x: [f64; 3]) -> (f64, u32) {
        let mut best = (f64::NEG_INFINITY, NONE);
        for (j, (n, d)) in self.planes.iter().enumerate() {
            let s = dot(*n, x) - d;
            if s > best.0 {
                best = (s, j as u32);
            }
        }
        best
    }

    /// A large signed distance of `x` outside the hull's planes, and that plane: the
    /// largest over the planes where the adjacency is unknown, otherwise a local maximum
    /// over face adjacency, climbed from plane `from` (only the choice of cuts and when
    /// to stop depend on it, never the containment).
    fn violation_near(&self, x: [f64; 3], from: u32) -> (f64, u32) {
        let Some(adj) = self.adjacent else {
            return self.violation(x);
        };
        let value = |j: u32| {
            let (n, d) = self.planes[j as usize];
            dot(n, x) - d
        };
        let mut f = from;
        let mut best = value(f);
        loop {
            let mut moved = false;
            for &g in &adj[f as usize] {
                let s = value(g);
                if s > best {
                    (best, f, moved) = (s, g, true);
                }
            }
            if !moved {
                return (best, f);
            }
        }
    }

    /// Cuts until no vertex lies more than `δ` outside the hull, or [`MAX_SKIPS`] cuts
    /// are skipped.
    fn cut_all(&mut self, budget: usize) {
        let mut skips = 0;
        let mut blocked = vec![false; self.v.len()];
        // Each cut removes a vertex; the bound only guards against cycling.
        for _ in 0..64 * budget.min(1 << 20) {
            let mut best: Option<usize> = None;
            for i in 0..self.v.len() {
                if self.alive[i]
                    && !blocked.get(i).copied().unwrap_or(false)
                    && best.is_none_or(|b| self.worst[i].0 > self.worst[b].0)
                {
                    best = Some(i);
                }
            }
            let Some(i) = best else { break };
            let (w, j) = self.worst[i];
            if w.is_nan() || w <= self.delta + 2.0 * self.tau || j == NONE {
                break;
            }
            let (n, d) = self.planes[j as usize];
            if self.cut(n, d + self.delta, budget) != Cut::Done {
                blocked.resize(self.v.len().max(i + 1), false);
                blocked[i] = true;
                skips += 1;
                if skips >= MAX_SKIPS {
                    break;
                }
            }
        }
    }

    /// The vertex on edge `a → b` where the cut plane crosses it (`a` kept, `b` cut
    /// off), made once per edge; `a` itself when it lies on the plane.
    fn crossing(&mut self, a: u32, b: u32) -> u32 {
        let key = (a.min(b), a.max(b));
        if let Some(&(_, _, x)) = self.crossings.iter().find(|&&(p, q, _)| (p, q) == key) {
            return x;
        }
        let (sa, sb) = (self.s[a as usize], self.s[b as usize]);
        let x = if sa >= 0.0 {
            a
        } else {
            let t = sa / (sa - sb);
            let (va, vb) = (self.v[a as usize], self.v[b as usize]);
            let p = [0, 1, 2].map(|k| va[k] + t * (vb[k] - va[k]));
            self.v.push(p);
            self.alive.push(true);
            self.s.push(0.0);
            self.from.push(self.worst[b as usize].1);
            (self.v.len() - 1) as u32
        };
        self.crossings.push((key.0, key.1, x));
        x
    }

    /// Cuts off the side `n · x > d`; leaves the polytope unchanged unless `Done`.
    fn cut(&mut self, n: [f64; 3], d: f64, budget: usize) -> Cut {
        let old_len = self.v.len();
        self.s.clear();
        let mut outs = 0;
        for i in 0..old_len {
            let s = dot(n, self.v[i]) - d;
            self.s.push(s);
            if self.alive[i] && s > self.tau {
                outs += 1;
            }
        }
        if outs == 0 || outs == self.alive_count {
            return Cut::Inconsistent;
        }
        let tau = self.tau;
        let out = |s: &[f64], i: u32| s[i as usize] > tau;
        self.crossings.clear();
        self.from.clear();
        self.clipped.clear();
        self.pairs.clear();
        // Per face: (start, end) of its clipped loop in `clipped`, or the face untouched.
        let mut ranges: Vec<(u32, u32)> = Vec::with_capacity(self.faces.len());
        let mut ok = true;
        for f in 0..self.faces.len() {
            let m = self.faces[f].len();
            let touched = self.faces[f].iter().any(|&i| out(&self.s, i));
            if !touched {
                ranges.push((NONE, NONE));
                continue;
            }
            let begin = self.clipped.len();
            let (mut entry, mut exit) = (NONE, NONE);
            let (mut entries, mut exits) = (0, 0);
            for k in 0..m {
                let (a, b) = (self.faces[f][k], self.faces[f][(k + 1) % m]);
                let (oa, ob) = (out(&self.s, a), out(&self.s, b));
                if !oa {
                    self.clipped.push(a);
                }
                if !oa && ob {
                    let x = self.crossing(a, b);
                    if x != a {
                        self.clipped.push(x);
                    }
                    exit = x;
                    exits += 1;
                } else if oa && !ob {
                    let x = self.crossing(b, a);
                    if x != b {
                        self.clipped.push(x);
                    }
                    entry = x;
                    entries += 1;
                }
            }
            if entries != exits || entries > 1 {
                ok = false;
                break;
            }
            // Drop repeats (a crossing that is a kept vertex), cyclically.
            let mut w = begin;
            for r in begin..self.clipped.len() {
                let x = self.clipped[r];
                if w == begin || self.clipped[w - 1] != x {
                    self.clipped[w] = x;
                    w += 1;
                }
            }
            while w - begin > 1 && self.clipped[w - 1] == self.clipped[begin] {
                w -= 1;
            }
            self.clipped.truncate(w);
            if w - begin < 3 {
                self.clipped.truncate(begin);
            }
            ranges.push((begin as u32, self.clipped.len() as u32));
            if entries == 1 && entry != exit {
                self.pairs.push((entry, exit));
            }
        }
        // The cap: each clipped face's crossing edge, reversed, in one loop.
        let mut cap = Vec::with_capacity(self.pairs.len());
        if ok && self.pairs.len() >= 3 {
            let start = self.pairs[0].0;
            let mut cur = start;
            for _ in 0..self.pairs.len() {
                match self.pairs.iter().find(|p| p.0 == cur) {
                    Some(&(_, next)) => {
                        cap.push(cur);
                        cur = next;
                    }
                    None => break,
                }
                if cur == start {
                    break;
                }
            }
            ok = cur == start && cap.len() == self.pairs.len();
        } else {
            ok = false;
        }
        let created = self.v.len() - old_len;
        if ok && self.alive_count - outs + created > budget {
            self.v.truncate(old_len);
            self.alive.truncate(old_len);
            return Cut::OverBudget;
        }
        if !ok {
            self.v.truncate(old_len);
            self.alive.truncate(old_len);
            return Cut::Inconsistent;
        }
        for (f, &(b, e)) in ranges.iter().enumerate() {
            if b != NONE {
                let face = &mut self.faces[f];
                face.clear();
                face.extend_from_slice(&self.clipped[b as usize..e as usize]);
            }
        }
        self.faces.retain(|f| !f.is_empty());
        self.faces.push(cap);
        for i in 0..old_len {
            if self.alive[i] && self.s[i] > self.tau {
                self.alive[i] = false;
            }
        }
        self.alive_count = self.alive_count - outs + created;
        for i in old_len..self.v.len() {
            let w = self.violation_near(self.v[i], self.from[i - old_len]);
            self.worst.push(w);
        }
        Cut::Done
    }

    /// The vertices that some face uses.
    fn vertices(&self) -> Vec<[f64; 3]> {
        let mut used = vec![false; self.v.len()];
        for f in &self.faces {
            for &i in f {
                used[i as usize] = true;
            }
        }
        (0..self.v.len())
            .filter(|&i| used[i])
            .map(|i| self.v[i])
            .collect()
    }
}

/// The exact hull of `vertices` rounded to `f32`, if it has at most `budget` vertices and
/// contains every point of `inner`, exactly.
fn round_and_check(vertices: &[[f64; 3]], inner: &[[f64; 3]], budget: usize) -> Option<ConvexHull> {
    let rounded: Vec<[f32; 3]> = vertices.iter().map(|v| v.map(|c| c as f32)).collect();
    if rounded.iter().flatten().any(|c| !c.is_finite()) {
        return None;
    }
    let (ids, count) = weld_points(&rounded);
    let mut distinct = Vec::with_capacity(count as usize);
    for (i, &id) in ids.iter().enumerate() {
        if id as usize == distinct.len() {
            distinct.push(rounded[i]);
        }
    }
    let q: Vec<[f64; 3]> = distinct.iter().map(|v| v.map(f64::from)).collect();
    let hull = hull_of(&q)?;
    if hull_vertices(&hull.triangles).len() > budget || !contains_all(&q, &hull, inner) {
        return None;
    }
    Some(pack(&distinct, &hull.triangles))
}

/// Whether every point of `inner` lies inside or on `hull` (over `q`), exactly.
///
/// From an inner point `o` (the vertices' mean, checked to be strictly inside every
/// face), the cones over the faces cover space once, so a point is inside iff it is
/// inside the face whose cone holds it; that face is found by walking across the cone
/// side planes (exact `orient3d`), from the last point's face. A walk that goes round in
/// circles tests every face instead.
fn contains_all(q: &[[f64; 3]], hull: &Hull, inner: &[[f64; 3]]) -> bool {
    let tris = &hull.triangles;
    let nf = tris.len();
    let planes: Vec<PlaneSide> = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| q[v as usize]);
            PlaneSide::new(a, b, c)
        })
        .collect();
    let verts = hull_vertices(tris);
    let mut o = [0.0; 3];
    for &v in &verts {
        for k in 0..3 {
            o[k] += q[v][k];
        }
    }
    let o = o.map(|c| c / verts.len() as f64);
    let brute = |x: [f64; 3]| planes.iter().all(|s| s.side(x) != Sign::Positive);
    if planes.iter().any(|s| s.side(o) != Sign::Negative) {
        return inner.iter().all(|&x| brute(x));
    }
    let mut f = 0usize;
    for &x in inner {
        let mut found = None;
        for step in 0..nf {
            let t = tris[f];
            let across = (0..3).map(|k| (k + step) % 3).find(|&k| {
                let (a, b) = (q[t[k] as usize], q[t[(k + 1) % 3] as usize]);
                predicates::orient3d(o, a, b, x) == Sign::Negative
            });
            match across {
                Some(k) => f = hull.adjacent[f][k] as usize,
                None => {
                    found = Some(f);
                    break;
                }
            }
        }
        let inside = match found {
            Some(g) => planes[g].side(x) != Sign::Positive,
            None => brute(x),
        };
        if !inside {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(n: usize, jitter: f64) -> Vec<[f32; 3]> {
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let a = i as f64 * 2.399_963_229_728_653;
                let e = 1.0 + jitter * ((i * 7919 % 101) as f64 / 101.0 - 0.5);
                [r * a.cos() * e, r * a.sin() * e, z * e].map(|c| c as f32)
            })
            .collect()
    }

    fn volume(h: &ConvexHull) -> f64 {
        h.volume()
    }

    #[test]
    fn a_cut_of_the_box_keeps_one_closed_polytope() {
        let planes = [([1.0 / 3f64.sqrt(); 3], 0.5 / 3f64.sqrt())];
        let mut o = Outer::start(&planes, None, [0.0; 3], [1.0; 3], 64, 0.0, 1.0);
        // Cuts off the corner (1, 1, 1): x + y + z ≤ 2.5 … via the plane's offset 0.5/√3
        // plus 2/√3.
        assert_eq!(o.cut(planes[0].0, 2.5 / 3f64.sqrt(), 64), Cut::Done);
        let v = o.vertices();
        assert_eq!(v.len(), 10);
        let rounded: Vec<[f32; 3]> = v.iter().map(|p| p.map(|c| c as f32)).collect();
        let h = crate::convex_hull_of_points(&rounded).unwrap();
        assert_eq!(h.points.len(), 10);
        assert!((h.volume() - (1.0 - 1.0 / 48.0)).abs() < 1e-6);
        // Each face is a loop; the cap is a triangle with outward normal (1, 1, 1).
        assert_eq!(o.faces.len(), 7);
        let cap = o.faces.last().unwrap();
        assert_eq!(cap.len(), 3);
        let [a, b, c] = [0, 1, 2].map(|k| o.v[cap[k] as usize]);
        let nrm = cross(sub(b, a), sub(c, a));
        assert!(nrm.iter().all(|&x| x > 0.0));
    }

    #[test]
    fn every_point_is_inside_and_the_budget_holds() {
        for (n, jitter) in [(50, 0.0), (300, 0.1), (1000, 0.0), (2000, 0.3)] {
            let pts = sphere(n, jitter);
            let exact = crate::convex_hull_of_points(&pts).unwrap();
            for budget in [0, 4, 6, 7, 8, 12, 32, 64, 200] {
                let h = containing_hull_of_points(&pts, budget).unwrap();
                assert!(
                    h.points.len() <= budget.max(4),
                    "{n} {budget}: {}",
                    h.points.len()
                );
                for p in &pts {
                    assert!(h.contains(p.map(f64::from)), "{n} {budget}: {p:?} outside");
                }
                assert!(volume(&h) >= exact.volume() * (1.0 - 1e-12));
                let m = h.to_mesh().unwrap();
                assert_eq!(crate::check_closed(&m), Ok(()));
                assert_eq!(crate::check_degenerate(&m), Ok(()));
                // Deterministic.
                assert_eq!(h, containing_hull_of_points(&pts, budget).unwrap());
            }
            // A large budget: the exact hull itself (the same vertices).
            let h = containing_hull_of_points(&pts, n).unwrap();
            assert_eq!(h.points, exact.points);
            assert!((h.volume() - exact.volume()).abs() <= 1e-12 * exact.volume());
        }
    }

    #[test]
    fn scaled_and_moved_inputs_stay_contained() {
        let pts = sphere(400, 0.2);
        for (s, shift) in [(1e-6, 0.0), (1e6, 0.0), (1.0, 1e4), (1e-3, 1.0)] {
            let q: Vec<[f32; 3]> = pts
                .iter()
                .map(|p| p.map(|c| (c as f64 * s + shift) as f32))
                .collect();
            let h = containing_hull_of_points(&q, 32).unwrap();
            assert!(h.points.len() <= 32);
            assert!(
                q.iter().all(|p| h.contains(p.map(f64::from))),
                "scale {s} shift {shift}"
            );
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert_eq!(containing_hull_of_points(&[], 64), Err(HullError::Empty));
        assert_eq!(
            containing_hull_of_points(&[[0.0; 3], [f32::NAN, 0.0, 0.0]], 64),
            Err(HullError::NonFinite { point: 1 })
        );
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert_eq!(containing_hull_of_points(&flat, 64), Err(HullError::Flat));
        assert_eq!(
            containing_hull_of_points(&[[3.0; 3]; 9], 4),
            Err(HullError::Flat)
        );
    }
}
