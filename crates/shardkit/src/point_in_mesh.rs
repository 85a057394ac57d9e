//! Exact point-in-mesh queries: is a point inside a closed triangle mesh?
//!
//! The method is the ray crossing test, counted with signs (the winding number): E.
//! Haines, "Point in Polygon Strategies", Graphics Gems IV (1994), and J. O'Rourke,
//! *Computational Geometry in C*, 2nd ed. (1998), section 7.5 ("Point in polyhedron").
//! The ray leaves `p` along `+x`. Each triangle that it crosses adds `+1` when the
//! triangle's outward normal points along `+x` (the ray leaves the solid) and `−1` when
//! it points against it (the ray enters). For a closed, consistently oriented mesh the sum
//! is the winding number of the surface around `p`: 1 inside a simple solid, 0 outside
//! and in the cavity of a hollow shell (an inner shell facing inwards), 2 where two
//! islands overlap.
//!
//! # The crossing test
//! Every sign comes from [`crate::predicates`], so the answer is exact. In the `(y, z)`
//! projection, `q = (p.y, p.z)` lies strictly inside the projected triangle `a, b, c` when
//! the three signs `orient2d(a, b, q)`, `orient2d(b, c, q)`, `orient2d(c, a, q)` are equal
//! and non-zero; that sign is the sign of the normal's `x` component. The crossing lies
//! in front of `p` when `orient3d(a, b, c, p)` has the opposite sign (`p` is behind the
//! plane as the ray sees it). Triangles whose projection is degenerate (parallel to the
//! ray) never count.
//!
//! # When the answer is `None`
//! The queries return `None`, "ambiguous", when the ray, `p` included, meets the closed
//! edge or a corner of a triangle that is not parallel to it (some `orient2d` is zero, the
//! others agree, and the meeting point is at or in front of `p`), or when `p` lies on such
//! a triangle (`orient3d` is zero). For a closed mesh without self-intersections this
//! covers every `p` on the surface: a ray that runs along a face parallel to it leaves
//! that face through an edge of a triangle that is not. Callers that sample points redraw
//! them; a random point gives `None` with probability zero. Non-finite points give `None`.
//!
//! # The grid
//! The triangles are binned in a uniform grid over the `(y, z)` bounds of the mesh: each
//! triangle goes into every cell its projected bounding box overlaps. The grid has about
//! one cell per 8 triangles (at most `1 << 22` cells), coarsened by halves while the bins
//! would hold more than `16 × T + 4096` entries (long slivers, as in cut caps). A query
//! looks only at the cell of `q`, and tests only those of its triangles whose largest `x`
//! reaches `p.x`. Building takes `O(T + E)` time and memory for `T` triangles and `E`
//! entries (`E` is about `3 T` on scanned meshes), with no sorting and no hashing.
//!
//! # Valid input range
//! Exact for every finite query whose coordinates are zero or have magnitudes in
//! `[1e-60, 1e60]` (the range of [`crate::predicates`]); points beyond the mesh's bounds
//! are answered without a predicate.

use std::fmt;

use crate::mesh::Mesh;
use crate::predicates::{orient2d, orient3d, Sign};

/// Most cells the grid may have.
const MAX_CELLS: usize = 1 << 22;

/// How many grid cells per triangle the grid aims at. Finer grids cost more to build
/// (more entries) and hardly speed queries up: most of a query's time goes to the
/// triangles whose bounding box holds `q`, whatever the cell size.
const CELLS_PER_TRIANGLE: f64 = 0.125;

/// The outcome of one triangle's crossing test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Crossing {
    /// The ray misses the triangle (or the triangle is parallel to it, or behind `p`).
    Miss,
    /// The ray crosses the triangle's interior in front of `p`; the sign of the
    /// triangle's normal along `x` (`+1`: the ray leaves, `−1`: it enters).
    Cross(i32),
    /// The ray meets an edge or corner at or in front of `p`, or `p` is on the triangle.
    Ambiguous,
}

/// The crossing test of the ray from `p` along `+x` with the triangle `t` (see the
/// module documentation), exact.
#[inline]
fn crossing(t: &[[f32; 3]; 3], p: [f64; 3]) -> Crossing {
    let f = |v: [f32; 3]| [v[0] as f64, v[1] as f64, v[2] as f64];
    let (a, b, c) = (f(t[0]), f(t[1]), f(t[2]));
    let q = [p[1], p[2]];
    let (pa, pb, pc) = ([a[1], a[2]], [b[1], b[2]], [c[1], c[2]]);
    // Cheap rejection by the projected bounding box (comparisons are exact).
    if q[0] < pa[0].min(pb[0]).min(pc[0])
        || q[0] > pa[0].max(pb[0]).max(pc[0])
        || q[1] < pa[1].min(pb[1]).min(pc[1])
        || q[1] > pa[1].max(pb[1]).max(pc[1])
    {
        return Crossing::Miss;
    }
    let s = [
        orient2d(pa, pb, q),
        orient2d(pb, pc, q),
        orient2d(pc, pa, q),
    ];
    let has_pos = s.contains(&Sign::Positive);
    let has_neg = s.contains(&Sign::Negative);
    if has_pos && has_neg {
        return Crossing::Miss;
    }
    if !s.contains(&Sign::Zero) {
        // Strictly inside the projection, so the triangle is not parallel to the ray, and
        // `s[0]` is the sign of its normal's x component.
        let side = orient3d(a, b, c, p);
        return match side {
            Sign::Zero => Crossing::Ambiguous,
            _ if side == s[0].flip() => Crossing::Cross(s[0] as i32),
            _ => Crossing::Miss,
        };
    }
    // On the boundary of the projection: ambiguous unless the triangle is parallel to the
    // ray (its projection has no area) or the meeting point is behind `p`. The nonzero
    // signs of `s` all equal `d` here (they add up to it).
    let d = orient2d(pa, pb, pc);
    if d == Sign::Zero || orient3d(a, b, c, p) == d {
        Crossing::Miss
    } else {
        Crossing::Ambiguous
    }
}

/// The smallest and largest of three finite numbers.
#[inline]
fn min_max(a: f32, b: f32, c: f32) -> (f32, f32) {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    (if c < lo { c } else { lo }, if c > hi { c } else { hi })
}

/// The uniform grid over the `(y, z)` bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Grid {
    /// Smallest `y` and `z` of the mesh.
    origin: [f64; 2],
    /// Cells per unit length along `y` and `z` (0 when the extent is 0).
    scale: [f64; 2],
    /// Cells along `y` and `z`, each at least 1.
    cells: [usize; 2],
}

impl Grid {
    /// A grid of about `target` cells, as square as the `extent` allows.
    fn new(origin: [f64; 2], extent: [f64; 2], target: usize) -> Grid {
        let target = target.max(1) as f64;
        let [w, h] = extent;
        let (ny, nz) = if w > 0.0 && h > 0.0 {
            let side = (w * h / target).sqrt();
            let ny = (w / side).ceil().clamp(1.0, target);
            let nz = (h / side).ceil().clamp(1.0, (target / ny).max(1.0));
            (ny as usize, nz as usize)
        } else if w > 0.0 {
            (target as usize, 1)
        } else if h > 0.0 {
            (1, target as usize)
        } else {
            (1, 1)
        };
        let scale = |n: usize, e: f64| if e > 0.0 { n as f64 / e } else { 0.0 };
        Grid {
            origin,
            scale: [scale(ny, w), scale(nz, h)],
            cells: [ny, nz],
        }
    }

    /// The same bounds with half as many cells along each axis (at least 1).
    fn coarser(&self, extent: [f64; 2]) -> Grid {
        let half = |n: usize| n.div_ceil(2);
        let cells = self.cells.map(half);
        let scale = |k: usize| {
            if extent[k] > 0.0 {
                cells[k] as f64 / extent[k]
            } else {
                0.0
            }
        };
        Grid {
            origin: self.origin,
            scale: [scale(0), scale(1)],
            cells,
        }
    }

    /// The cell column or row of coordinate `v` along axis `k`, clamped to the grid.
    ///
    /// Monotone in `v` (rounding is), so a point within a triangle's bounding box maps to
    /// a cell within the box's cell range, the basis of the binning's correctness.
    #[inline]
    fn index(&self, k: usize, v: f64) -> usize {
        // `as` saturates: negative values give 0, huge ones usize::MAX.
        (((v - self.origin[k]) * self.scale[k]) as usize).min(self.cells[k] - 1)
    }

    /// The cell ranges `[lo, hi]` along y and z that the triangle's projected bounding box
    /// overlaps.
    #[inline]
    fn range(&self, t: &[[f32; 3]; 3]) -> [[usize; 2]; 2] {
        let (y0, y1) = min_max(t[0][1], t[1][1], t[2][1]);
        let (z0, z1) = min_max(t[0][2], t[1][2], t[2][2]);
        [
            [self.index(0, y0 as f64), self.index(0, y1 as f64)],
            [self.index(1, z0 as f64), self.index(1, z1 as f64)],
        ]
    }
}

/// A closed triangle mesh prepared for many exact inside/outside queries.
///
/// Built once in `O(T)` from a [`Mesh`]; answers [`PointInMesh::contains`] and
/// [`PointInMesh::winding_number`] by counting, with signs, the triangles that the ray
/// from the point along `+x` crosses (the ray crossing test of E. Haines, "Point in
/// Polygon Strategies", Graphics Gems IV, 1994; J. O'Rourke, *Computational Geometry in
/// C*, section 7.5), looking only at the triangles binned in the point's cell of a
/// uniform grid over the `(y, z)` bounds. Every sign is exact (Shewchuk's predicates).
///
/// The answer is `None` ("ambiguous") when the ray, the point included, meets an edge or
/// a corner of a triangle that is not parallel to it, or the point lies on such a
/// triangle; on a closed mesh without self-intersections this includes every point of the
/// surface. A random point is ambiguous with probability zero: callers that sample points
/// draw again. Non-finite points are ambiguous too. The signs are exact for coordinates
/// that are zero or have magnitudes in `[1e-60, 1e60]`.
///
/// The mesh should be closed and consistently oriented (outward, counter-clockwise seen
/// from outside); islands and nested or overlapping shells are fine (the winding number
/// is 0 in the cavity of a hollow shell, 2 where two islands overlap). For an open mesh
/// the answer depends on the ray's direction. A `PointInMesh` is immutable, `Send + Sync`
/// and deterministic, and owns copies of the positions and triangles.
///
/// ```
/// use shardkit::{builtin, PointInMesh};
///
/// let cube = PointInMesh::new(&builtin::cube(2.0));
/// assert_eq!(cube.contains([0.1, 0.2, 0.3]), Some(true));
/// assert_eq!(cube.contains([3.0, 0.2, 0.3]), Some(false));
/// // On the surface: ambiguous.
/// assert_eq!(cube.contains([1.0, 0.2, 0.3]), None);
/// ```
#[derive(Clone, PartialEq)]
pub struct PointInMesh {
    /// The mesh's positions.
    positions: Vec<[f32; 3]>,
    /// The mesh's triangles.
    triangles: Vec<[u32; 3]>,
    /// Each triangle's largest `x`.
    x_max: Vec<f32>,
    /// The mesh's bounds.
    lo: [f64; 3],
    hi: [f64; 3],
    grid: Grid,
    /// Cell `i` (`i = iy + iz · ny`) lists `entries[cell_start[i]..cell_start[i + 1]]`.
    cell_start: Vec<u32>,
    /// Every cell's triangles, in increasing order.
    entries: Vec<u32>,
}

impl fmt::Debug for PointInMesh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PointInMesh")
            .field("triangles", &self.triangles.len())
            .field("cells", &self.grid.cells)
            .field("entries", &self.entries.len())
            .finish()
    }
}

impl PointInMesh {
    /// Prepares `mesh` for queries, in `O(T)` time and memory for `T` triangles (plus the
    /// entries of triangles that span several cells). It copies the positions and
    /// triangles, so the mesh may be dropped.
    pub fn new(mesh: &Mesh) -> PointInMesh {
        let entry_budget = 16 * mesh.triangle_count() as u64 + 4096;
        PointInMesh::with_entry_budget(mesh, entry_budget)
    }

    /// [`PointInMesh::new`], with the grid coarsened while it would hold more than
    /// `entry_budget` entries.
    fn with_entry_budget(mesh: &Mesh, entry_budget: u64) -> PointInMesh {
        let positions = mesh.positions().to_vec();
        let triangles = mesh.triangles().to_vec();
        // The bounds of all positions (used or not) hold every triangle.
        let (lo, hi) = if triangles.is_empty() {
            ([0.0; 3], [0.0; 3])
        } else {
            let (lo, hi) = mesh.bounds();
            (lo.map(f64::from), hi.map(f64::from))
        };
        let origin = [lo[1], lo[2]];
        let extent = [hi[1] - lo[1], hi[2] - lo[2]];
        let target = (triangles.len() as f64 * CELLS_PER_TRIANGLE) as usize;
        let mut grid = Grid::new(origin, extent, target.min(MAX_CELLS));
        // Every triangle makes at least one entry, and there are fewer than u32::MAX.
        let budget = entry_budget.min(u32::MAX as u64);
        let corners = |&[a, b, c]: &[u32; 3]| {
            [
                positions[a as usize],
                positions[b as usize],
                positions[c as usize],
            ]
        };

        // Counting sort of the entries into cells: count (coarsening the grid while the
        // entries exceed the budget), then fill.
        let mut counts;
        loop {
            let [ny, nz] = grid.cells;
            counts = vec![0u32; ny * nz];
            let mut total = 0u64;
            for t in &triangles {
                let [[y0, y1], [z0, z1]] = grid.range(&corners(t));
                total += ((y1 - y0 + 1) * (z1 - z0 + 1)) as u64;
                for iz in z0..=z1 {
                    for iy in y0..=y1 {
                        counts[iy + iz * ny] += 1;
                    }
                }
            }
            if total <= budget || grid.cells == [1, 1] {
                break;
            }
            grid = grid.coarser(extent);
        }
        // `cell_start[i + 1]` is the end of cell `i`; filling counts it down to the start.
        let mut cell_start = Vec::with_capacity(counts.len() + 1);
        cell_start.push(0u32);
        let mut end = 0;
        for c in counts {
            end += c;
            cell_start.push(end);
        }
        let mut entries = vec![0u32; end as usize];
        let mut x_max = vec![0f32; triangles.len()];
        let ny = grid.cells[0];
        // Backwards, so that each cell lists its triangles in increasing order.
        for (i, t) in triangles.iter().enumerate().rev() {
            let t = corners(t);
            x_max[i] = min_max(t[0][0], t[1][0], t[2][0]).1;
            let [[y0, y1], [z0, z1]] = grid.range(&t);
            for iz in z0..=z1 {
                for iy in y0..=y1 {
                    let slot = &mut cell_start[iy + iz * ny + 1];
                    *slot -= 1;
                    entries[*slot as usize] = i as u32;
                }
            }
        }
        // Now cell_start[i + 1] is the start of cell i: shift by one.
        cell_start.rotate_left(1);
        if let Some(last) = cell_start.last_mut() {
            *last = end;
        }
        PointInMesh {
            positions,
            triangles,
            x_max,
            lo,
            hi,
            grid,
            cell_start,
            entries,
        }
    }

    /// Whether `p` lies inside the mesh: `Some(true)` when the winding number around `p`
    /// is not zero, `Some(false)` when it is, `None` when the ray from `p` along `+x`
    /// meets an edge or corner, `p` lies on the surface, or `p` is not finite (see
    /// [`PointInMesh`]). Exact.
    pub fn contains(&self, p: [f64; 3]) -> Option<bool> {
        self.winding_number(p).map(|w| w != 0)
    }

    /// The winding number of the mesh around `p`: the signed count of the triangles that
    /// the ray from `p` along `+x` crosses, `+1` for each one facing `+x` and `−1` for each
    /// one facing `−x`. It is 1 inside a closed outward-oriented solid and 0 outside.
    /// `None` when ambiguous, as for [`PointInMesh::contains`]. Exact.
    pub fn winding_number(&self, p: [f64; 3]) -> Option<i32> {
        if !p.iter().all(|c| c.is_finite()) {
            return None;
        }
        // Nothing is met beyond the bounds: no predicate is needed there.
        if p[0] > self.hi[0]
            || p[1] < self.lo[1]
            || p[1] > self.hi[1]
            || p[2] < self.lo[2]
            || p[2] > self.hi[2]
            || self.triangles.is_empty()
        {
            return Some(0);
        }
        // Moving p back along the ray, where there is no surface, changes nothing; it
        // keeps the predicates' inputs within the mesh's magnitude.
        let mut p = p;
        let far = -2.0 * self.lo[0].abs().max(self.hi[0].abs()) - 1.0;
        if p[0] < self.lo[0] {
            p[0] = p[0].max(far);
        }
        let cell = self.grid.index(0, p[1]) + self.grid.index(1, p[2]) * self.grid.cells[0];
        let list =
            &self.entries[self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize];
        let mut winding = 0i32;
        for &t in list {
            if (self.x_max[t as usize] as f64) < p[0] {
                continue;
            }
            let [a, b, c] = self.triangles[t as usize];
            let corners = [
                self.positions[a as usize],
                self.positions[b as usize],
                self.positions[c as usize],
            ];
            match crossing(&corners, p) {
                Crossing::Miss => {}
                Crossing::Cross(s) => winding = winding.saturating_add(s),
                Crossing::Ambiguous => return None,
            }
        }
        Some(winding)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin;

    /// The box `[lo, hi]³` with outward triangles (inward when `inward`); every face is
    /// split along the diagonal from its corner of smallest coordinates.
    fn box_mesh(lo: f32, hi: f32, inward: bool) -> Mesh {
        let v = |i: usize| {
            let c = |bit: usize| if i & bit != 0 { hi } else { lo };
            [c(1), c(2), c(4)]
        };
        let positions: Vec<[f32; 3]> = (0..8).map(v).collect();
        // Quads counter-clockwise from outside, starting at the face's smallest corner.
        let quads: [[u32; 4]; 6] = [
            [0, 4, 6, 2], // x = lo
            [1, 3, 7, 5], // x = hi
            [0, 1, 5, 4], // y = lo
            [2, 6, 7, 3], // y = hi
            [0, 2, 3, 1], // z = lo
            [4, 5, 7, 6], // z = hi
        ];
        let mut triangles = Vec::new();
        for [a, b, c, d] in quads {
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
        if inward {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        Mesh::from_triangles(positions, triangles).unwrap()
    }

    /// Two meshes as one (islands).
    fn union(a: &Mesh, b: &Mesh) -> Mesh {
        let mut positions = a.positions().to_vec();
        let base = positions.len() as u32;
        positions.extend_from_slice(b.positions());
        let mut triangles = a.triangles().to_vec();
        triangles.extend(b.triangles().iter().map(|t| t.map(|v| v + base)));
        Mesh::from_triangles(positions, triangles).unwrap()
    }

    /// The winding number by testing every triangle, without the grid.
    fn brute_force(mesh: &Mesh, p: [f64; 3]) -> Option<i32> {
        let mut w = 0;
        for t in mesh.triangles() {
            match crossing(&t.map(|v| mesh.positions()[v as usize]), p) {
                Crossing::Miss => {}
                Crossing::Cross(s) => w += s,
                Crossing::Ambiguous => return None,
            }
        }
        Some(w)
    }

    #[test]
    fn cube_inside_outside_and_surface() {
        let pim = PointInMesh::new(&box_mesh(-1.0, 1.0, false));
        assert_eq!(pim.winding_number([0.1, 0.2, 0.3]), Some(1));
        assert_eq!(pim.contains([0.1, 0.2, 0.3]), Some(true));
        assert_eq!(pim.contains([-0.99, 0.7, -0.6]), Some(true));
        // Outside: beyond the bounds, and in front of the cube (the ray enters and leaves).
        assert_eq!(pim.contains([5.0, 0.2, 0.3]), Some(false));
        assert_eq!(pim.contains([0.1, 5.0, 0.3]), Some(false));
        assert_eq!(pim.winding_number([-5.0, 0.2, 0.3]), Some(0));
        assert_eq!(pim.winding_number([-1e300, 0.2, 0.3]), Some(0));
        // On the faces across the ray, and on faces parallel to it.
        assert_eq!(pim.contains([1.0, 0.2, 0.3]), None);
        assert_eq!(pim.contains([-1.0, 0.2, 0.3]), None);
        assert_eq!(pim.contains([0.1, 1.0, 0.3]), None);
        assert_eq!(pim.contains([0.1, -0.2, -1.0]), None);
        // On an edge and a corner.
        assert_eq!(pim.contains([0.1, 1.0, 1.0]), None);
        assert_eq!(pim.contains([1.0, 1.0, 1.0]), None);
        assert_eq!(pim.contains([1.0, -1.0, 0.5]), None);
        // Non-finite points.
        assert_eq!(pim.contains([f64::NAN, 0.0, 0.0]), None);
        assert_eq!(pim.contains([0.0, f64::INFINITY, 0.0]), None);
    }

    #[test]
    fn ray_through_an_edge_is_ambiguous_only_in_front() {
        let pim = PointInMesh::new(&box_mesh(-1.0, 1.0, false));
        // The x = ±1 faces are split along y = z: the ray from (0, 0.25, 0.25) runs
        // through the diagonal edge of the face x = 1.
        assert_eq!(pim.contains([0.0, 0.25, 0.25]), None);
        assert_eq!(pim.contains([-3.0, 0.25, 0.25]), None);
        assert_eq!(pim.contains([0.0, 0.25, 0.2500001]), Some(true));
        // The edge is behind p: no ambiguity.
        assert_eq!(pim.contains([2.0, 0.25, 0.25]), Some(false));
        // The ray grazes the cube along an edge of its silhouette, in front and behind.
        assert_eq!(pim.contains([-3.0, 1.0, 0.3]), None);
        assert_eq!(pim.contains([1.5, 1.0, 0.3]), Some(false));
        // Through a corner of the silhouette.
        assert_eq!(pim.contains([-3.0, -1.0, 1.0]), None);
    }

    #[test]
    fn cavity_of_a_hollow_shell_is_outside() {
        let shell = union(&box_mesh(-2.0, 2.0, false), &box_mesh(-1.0, 1.0, true));
        let pim = PointInMesh::new(&shell);
        assert_eq!(pim.winding_number([0.1, 0.2, 0.3]), Some(0));
        assert_eq!(pim.contains([0.1, 0.2, 0.3]), Some(false));
        // In the wall, on either side of the cavity along the ray.
        assert_eq!(pim.winding_number([1.5, 0.2, 0.3]), Some(1));
        assert_eq!(pim.winding_number([-1.5, 0.2, 0.3]), Some(1));
        assert_eq!(pim.contains([0.1, 1.7, 0.3]), Some(true));
        assert_eq!(pim.contains([3.0, 0.2, 0.3]), Some(false));
        // On the inner surface.
        assert_eq!(pim.contains([1.0, 0.2, 0.3]), None);
    }

    #[test]
    fn overlapping_islands_wind_twice() {
        let two = union(&box_mesh(-1.0, 1.0, false), &box_mesh(0.0, 2.0, false));
        let pim = PointInMesh::new(&two);
        assert_eq!(pim.winding_number([0.5, 0.6, 0.7]), Some(2));
        assert_eq!(pim.contains([0.5, 0.6, 0.7]), Some(true));
        assert_eq!(pim.winding_number([-0.5, 0.6, 0.7]), Some(1));
        assert_eq!(pim.winding_number([1.5, 0.6, 0.7]), Some(1));
        assert_eq!(pim.winding_number([1.5, -0.6, 0.7]), Some(0));
        // An inside-out mesh winds −1 everywhere inside.
        let inverted = PointInMesh::new(&box_mesh(-1.0, 1.0, true));
        assert_eq!(inverted.winding_number([0.1, 0.2, 0.3]), Some(-1));
    }

    #[test]
    fn scaled_cube_gives_the_same_answers() {
        for s in [1e-6f32, 1.0, 1e6] {
            let pim = PointInMesh::new(&box_mesh(-s, s, false));
            let at = |p: [f64; 3]| pim.contains(p.map(|c| c * s as f64));
            assert_eq!(at([0.1, 0.2, 0.3]), Some(true), "scale {s}");
            assert_eq!(at([-1.5, 0.2, 0.3]), Some(false), "scale {s}");
            assert_eq!(at([0.3, 0.6, 1.2]), Some(false), "scale {s}");
            assert_eq!(at([0.0, 0.25, 0.25]), None, "scale {s}");
            assert_eq!(pim.contains([s as f64, 0.0, 0.1 * s as f64]), None);
        }
    }

    #[test]
    fn grid_agrees_with_testing_every_triangle() {
        let meshes = [
            builtin::torus(1.0, 0.4, 24, 12),
            builtin::uv_sphere(1.0, 16, 8),
            builtin::box_with_hole(2.0, 1.0),
            union(&box_mesh(-2.0, 2.0, false), &box_mesh(-1.0, 1.0, true)),
        ];
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for mesh in &meshes {
            let pim = PointInMesh::new(mesh);
            // A grid of one cell, and one coarsened to the limit.
            let one = PointInMesh::with_entry_budget(mesh, 0);
            assert_eq!(one.grid.cells, [1, 1]);
            let (lo, hi) = mesh.bounds();
            let mut points: Vec<[f64; 3]> = (0..400)
                .map(|_| [0, 1, 2].map(|k| lo[k] as f64 - 0.1 + (hi[k] - lo[k] + 0.2) as f64 * r()))
                .collect();
            // Points on the surface (corners, edge midpoints) and rays through corners.
            for t in mesh.triangles().iter().take(60) {
                let [a, b, _] = t.map(|v| mesh.positions()[v as usize].map(f64::from));
                points.push(a);
                points.push([0, 1, 2].map(|k| 0.5 * (a[k] + b[k])));
                points.push([a[0] - 0.3, a[1], a[2]]);
            }
            for &p in &points {
                let want = brute_force(mesh, p);
                assert_eq!(pim.winding_number(p), want, "{p:?}");
                assert_eq!(one.winding_number(p), want, "{p:?}");
            }
        }
    }

    #[test]
    fn slivers_coarsen_the_grid() {
        // Two rings: every triangle runs from a pole to the equator, a sliver whose
        // bounding box spans half the grid.
        let mesh = builtin::uv_sphere(1.0, 2000, 2);
        let budget = 16 * mesh.triangle_count() + 4096;
        let full = PointInMesh::with_entry_budget(&mesh, u64::MAX);
        assert!(full.entries.len() > budget, "{}", full.entries.len());
        let pim = PointInMesh::new(&mesh);
        assert!(pim.entries.len() <= budget, "{}", pim.entries.len());
        assert!(pim.grid.cells[0] < full.grid.cells[0]);
        for p in [
            [0.0, 0.1, 0.2],
            [0.5, -0.3, 0.1],
            [0.7, 0.7, 0.0],
            [0.1, 0.2, -0.99],
        ] {
            assert_eq!(pim.winding_number(p), brute_force(&mesh, p), "{p:?}");
            assert_eq!(full.winding_number(p), brute_force(&mesh, p), "{p:?}");
        }
    }

    #[test]
    fn is_send_sync_and_deterministic() {
        fn check<T: Send + Sync>() {}
        check::<PointInMesh>();
        let mesh = builtin::bunny();
        assert_eq!(PointInMesh::new(&mesh), PointInMesh::new(&mesh));
        let text = format!("{:?}", PointInMesh::new(&mesh));
        assert!(text.starts_with("PointInMesh { triangles: 3674"), "{text}");
    }
}
