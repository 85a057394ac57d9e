//! An exact 3D quickhull for small point sets (tens to thousands of points), the fast
//! path of [`crate::containing_hull`].
//!
//! C. B. Barber, D. P. Dobkin and H. Huhdanpaa, "The Quickhull Algorithm for Convex
//! Hulls", ACM Transactions on Mathematical Software 22(4), 1996: each point outside the
//! polytope sits in the outside set of one face it sees; a face's farthest point is
//! added, the faces it sees are found by a search over face adjacency, and their points
//! are handed to the new faces or dropped as inside. Every visibility test is an exact
//! [`PlaneSide::side`] (a proven floating-point filter, then exact `orient3d`), so the
//! polytope stays convex, closed and outward-oriented whatever the rounding, and it
//! contains every point exactly. Faces know their three neighbours, and the outside sets
//! are linked lists through the points, so an insertion allocates nothing but its new
//! faces.

use crate::convex_hull::initial_tetrahedron;
use crate::predicates::PlaneSide;

/// "No face" / "no point".
const NONE: u32 = u32::MAX;

struct Face {
    v: [u32; 3],
    /// The face across edge `v[k] → v[k + 1]`.
    adj: [u32; 3],
    plane: PlaneSide,
    /// `1 / |n|` for the rounded normal `n`, to rank outside points by distance.
    inv_len: f64,
    /// First point of the outside set (linked through `Quickhull::next`).
    head: u32,
    /// The outside point of largest rounded distance (first met on ties).
    far: u32,
    far_d: f64,
    alive: bool,
}

struct Quickhull<'a> {
    p: &'a [[f64; 3]],
    faces: Vec<Face>,
    /// Per point: the next point of the same outside set.
    next: Vec<u32>,
    /// Per face: the last insertion that tested it, and whether it saw the point then.
    stamp: Vec<(u32, bool)>,
    search: u32,
    /// Per point: the new face starting / ending at it on the current horizon.
    start_of: Vec<u32>,
    end_of: Vec<u32>,
    // Scratch lists, kept between insertions.
    visible: Vec<u32>,
    horizon: Vec<(u32, u32, u32)>,
    new_faces: Vec<u32>,
    work: Vec<u32>,
}

/// The exact convex hull of `p` from the tetrahedron `t` (as
/// `convex_hull::initial_tetrahedron` gives it), or `None` if the face structure broke
/// (never seen; the caller falls back).
pub(crate) fn quickhull(p: &[[f64; 3]], t: [usize; 4]) -> Option<Hull> {
    if p.len() >= NONE as usize || t.iter().any(|&i| i >= p.len()) {
        return None;
    }
    let n = p.len();
    let mut h = Quickhull {
        p,
        faces: Vec::with_capacity(4 * n + 16),
        next: vec![NONE; n],
        stamp: Vec::with_capacity(4 * n + 16),
        search: 0,
        start_of: vec![NONE; n],
        end_of: vec![NONE; n],
        visible: Vec::new(),
        horizon: Vec::new(),
        new_faces: Vec::new(),
        work: Vec::new(),
    };
    let [a, b, c, d] = t.map(|i| i as u32);
    // Outward for a negatively oriented (a, b, c, d); adjacency by edge twins.
    let tet = [[a, b, c], [b, a, d], [c, b, d], [a, c, d]];
    for v in tet {
        h.push_face(v);
    }
    for f in 0..4 {
        for k in 0..3 {
            let (x, y) = (tet[f][k], tet[f][(k + 1) % 3]);
            let g = (0..4).find(|&g| (0..3).any(|j| tet[g][j] == y && tet[g][(j + 1) % 3] == x))?;
            h.faces[f].adj[k] = g as u32;
        }
    }
    let mut is_corner = vec![false; n];
    for &i in &t {
        is_corner[i] = true;
    }
    let first: Vec<u32> = (0..4).collect();
    for q in 0..n as u32 {
        if !is_corner[q as usize] {
            h.assign(q, &first);
        }
    }
    h.work.extend(0..4u32);
    let mut next = 0;
    while next < h.work.len() {
        let f = h.work[next];
        next += 1;
        let face = &h.faces[f as usize];
        if !face.alive || face.head == NONE {
            continue;
        }
        let q = face.far;
        h.insert(q, f)?;
    }
    let mut index = vec![NONE; h.faces.len()];
    let mut triangles = Vec::new();
    for (i, f) in h.faces.iter().enumerate() {
        if f.alive {
            index[i] = triangles.len() as u32;
            triangles.push(f.v);
        }
    }
    let mut adjacent = Vec::with_capacity(triangles.len());
    for f in h.faces.iter().filter(|f| f.alive) {
        let mut a = [NONE; 3];
        for k in 0..3 {
            a[k] = *index.get(f.adj[k] as usize)?;
            if a[k] == NONE {
                return None;
            }
        }
        adjacent.push(a);
    }
    Some(Hull {
        triangles,
        adjacent,
    })
}

/// A hull from [`quickhull`].
pub(crate) struct Hull {
    /// Outward triangles over indices into the points.
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle, the triangle across edge `k → k + 1`.
    pub adjacent: Vec<[u32; 3]>,
}

/// The exact convex hull of `p`; `None` when the points are flat (or the structure
/// broke).
pub(crate) fn hull_of(p: &[[f64; 3]]) -> Option<Hull> {
    if p.len() < 4 {
        return None;
    }
    let t = initial_tetrahedron(p).ok()?;
    quickhull(p, t)
}

impl Quickhull<'_> {
    fn push_face(&mut self, v: [u32; 3]) -> u32 {
        let id = self.faces.len() as u32;
        let [a, b, c] = v.map(|i| self.p[i as usize]);
        let plane = PlaneSide::new(a, b, c);
        let len = plane.normal_length();
        self.faces.push(Face {
            v,
            adj: [NONE; 3],
            plane,
            inv_len: if len > 0.0 { 1.0 / len } else { 1.0 },
            head: NONE,
            far: NONE,
            far_d: f64::NEG_INFINITY,
            alive: true,
        });
        self.stamp.push((0, false));
        id
    }

    /// Puts point `q` in the outside set of the first of `faces` it lies strictly outside
    /// of; leaves it out if there is none (it is inside or on the polytope).
    #[inline]
    fn assign(&mut self, q: u32, faces: &[u32]) {
        let x = self.p[q as usize];
        for &f in faces {
            let Some(face) = self.faces.get_mut(f as usize) else {
                continue;
            };
            let (above, d) = face.plane.above(x);
            if above {
                let d = d * face.inv_len;
                if face.head == NONE || d > face.far_d {
                    face.far = q;
                    face.far_d = d;
                }
                self.next[q as usize] = face.head;
                face.head = q;
                return;
            }
        }
    }

    /// Adds point `q`, strictly outside face `start`; `None` if the horizon is not one
    /// simple cycle (impossible with exact signs; checked so that nothing can panic).
    fn insert(&mut self, q: u32, start: u32) -> Option<()> {
        let x = self.p[q as usize];
        self.search += 1;
        let s = self.search;
        self.visible.clear();
        self.horizon.clear();
        self.stamp[start as usize] = (s, true);
        self.visible.push(start);
        let mut i = 0;
        while i < self.visible.len() {
            let f = self.visible[i];
            i += 1;
            for k in 0..3 {
                let g = self.faces[f as usize].adj[k];
                let gs = *self.stamp.get(g as usize)?;
                let seen = if gs.0 == s {
                    gs.1
                } else {
                    let out = self.faces[g as usize].plane.above(x).0;
                    self.stamp[g as usize] = (s, out);
                    if out {
                        self.visible.push(g);
                    }
                    out
                };
                if !seen {
                    let v = self.faces[f as usize].v;
                    self.horizon.push((v[k], v[(k + 1) % 3], g));
                }
            }
        }
        // New faces over the horizon edges, linked to the faces beyond and to each other.
        self.new_faces.clear();
        for j in 0..self.horizon.len() {
            let (a, b, g) = self.horizon[j];
            if self.start_of[a as usize] != NONE || self.end_of[b as usize] != NONE {
                return None;
            }
            let nf = self.push_face([a, b, q]);
            self.faces[nf as usize].adj[0] = g;
            let gv = self.faces[g as usize].v;
            let k = (0..3).find(|&k| gv[k] == b && gv[(k + 1) % 3] == a)?;
            self.faces[g as usize].adj[k] = nf;
            self.start_of[a as usize] = nf;
            self.end_of[b as usize] = nf;
            self.new_faces.push(nf);
        }
        let mut ok = true;
        for &nf in &self.new_faces {
            let [a, b, _] = self.faces[nf as usize].v;
            let (next, prev) = (self.start_of[b as usize], self.end_of[a as usize]);
            ok &= next != NONE && prev != NONE;
            self.faces[nf as usize].adj[1] = next;
            self.faces[nf as usize].adj[2] = prev;
        }
        for &(a, b, _) in &self.horizon {
            self.start_of[a as usize] = NONE;
            self.end_of[b as usize] = NONE;
        }
        if !ok {
            return None;
        }
        // Hand the visible faces' outside points to the new faces.
        let new_faces = std::mem::take(&mut self.new_faces);
        for j in 0..self.visible.len() {
            let f = self.visible[j] as usize;
            self.faces[f].alive = false;
            let mut o = std::mem::replace(&mut self.faces[f].head, NONE);
            while o != NONE {
                let after = self.next[o as usize];
                if o != q {
                    self.assign(o, &new_faces);
                }
                o = after;
            }
        }
        self.work.extend(new_faces.iter());
        self.new_faces = new_faces;
        Some(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predicates::{orient3d, Sign};

    fn contains_all(p: &[[f64; 3]], tris: &[[u32; 3]]) -> bool {
        p.iter().all(|&q| {
            tris.iter().all(|t| {
                let [a, b, c] = t.map(|v| p[v as usize]);
                orient3d(a, b, c, q) != Sign::Positive
            })
        })
    }

    /// Closed: every directed edge once, its twin once; Euler characteristic 2.
    fn closed(tris: &[[u32; 3]]) -> bool {
        let mut e = std::collections::HashSet::new();
        let mut v = std::collections::HashSet::new();
        for t in tris {
            for k in 0..3 {
                if !e.insert((t[k], t[(k + 1) % 3])) {
                    return false;
                }
                v.insert(t[k]);
            }
        }
        e.iter().all(|&(a, b)| e.contains(&(b, a))) && v.len() + tris.len() == e.len() / 2 + 2
    }

    #[test]
    fn hull_of_grids_and_spheres_is_exact_and_closed() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut r = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for round in 0..60 {
            let n = 20 + 13 * round;
            let p: Vec<[f64; 3]> = (0..n)
                .map(|i| {
                    if i % 3 == 0 {
                        // A 4 × 4 × 4 grid: many coplanar quadruples and duplicates.
                        [0, 1, 2].map(|_| (r() * 4.0).floor() * 0.25)
                    } else {
                        let (u, v) = (r() * std::f64::consts::TAU, r() * 2.0 - 1.0);
                        let s = (1.0 - v * v).sqrt();
                        let e = 1.0 + (r() - 0.5) * 1e-9;
                        [s * u.cos() * e, s * u.sin() * e, v * e].map(|c| c as f32 as f64)
                    }
                })
                .collect();
            let hull = hull_of(&p).unwrap();
            let tris = hull.triangles;
            for (f, a) in hull.adjacent.iter().enumerate() {
                for k in 0..3 {
                    let (x, y) = (tris[f][k], tris[f][(k + 1) % 3]);
                    let g = tris[a[k] as usize];
                    assert!((0..3).any(|j| g[j] == y && g[(j + 1) % 3] == x));
                }
            }
            assert!(closed(&tris), "round {round}");
            assert!(contains_all(&p, &tris), "round {round}");
            for t in &tris {
                let [a, b, c] = t.map(|v| p[v as usize]);
                assert!(!crate::predicates::collinear3d(a, b, c));
            }
        }
    }

    #[test]
    fn flat_input_has_no_hull() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert!(hull_of(&p).is_none());
        assert!(hull_of(&[]).is_none());
    }
}
