//! Voronoi cells of point sites in an axis-aligned box, built one convex cell at a time.
//!
//! The method is voro++'s: C. H. Rycroft, "VORO++: A three-dimensional Voronoi cell
//! library in C++", Chaos 19, 041111 (2009). Each cell starts as the box and is clipped by
//! the bisector planes of nearby sites, nearest first. A plane can only cut the cell when
//! its site is closer than twice the cell's current radius (the largest distance from the
//! cell's own site to one of its corners), so the search stops once every site still
//! unvisited is farther than that (the radius test). No Delaunay triangulation is built.
//!
//! # Neighbour search
//! The sites inside the box are binned in a uniform grid over their bounding box (about
//! three sites per bin). The bins around a site are visited in increasing distance from
//! the octant of its bin that holds the site, from a list sorted once per call: the sites
//! of the first 16 bins are sorted by distance and clipped nearest first, the rest bin by
//! bin. Each entry carries a lower bound on the distance to anything in its bin; the
//! search ends when the smallest bound of all remaining entries exceeds twice the radius
//! (past three bins it goes on ring by ring). Before a plane is tried, its site must pass
//! the radius test and the plane must reach the bounding box of the cell's corners.
//!
//! # Polyhedra and clipping
//! A cell is a half-edge structure in coordinates relative to its own site. A cut by the
//! plane `n · x = c` classifies every corner once: outside (`n · x − c > t`), inside
//! (`< −t`) or on the plane, with `t = 1e-12 × L × |n|`, where `L` is the box's largest
//! extent, so corners within `1e-12 × L` of the plane count as on it. These thresholds
//! are rules for constructing corners in `f64`, not sign tests of the mesh cut (those live
//! in `crate::predicates`). Three more rules, all in multiples `ε = 4 × 1e-12 × L`:
//! - a plane cuts only if some corner lies more than `ε` beyond it (shallower cuts would
//!   only leave slivers);
//! - a corner whose cut point would land within `ε` of it counts as on the plane, so a
//!   new corner is never made within `ε` of the ends of the edge it splits;
//! - when a cell is done, every edge shorter than `ε` is collapsed (its ends merge at the
//!   midpoint; a triangle beside it goes), where that keeps a simple polyhedron.
//!
//! The topology then follows from the classes alone: outside corners go, each cut edge
//! gets one new corner, made once and shared by its two faces, each face crossing the
//! plane gets one edge along it, and the new face is chained from those edges. A plane
//! through a corner or along an edge reuses the corners on it; a plane that grazes a
//! corner, an edge or a face cuts nothing; coincident planes cut once. When the classes
//! are not those of a convex cut (a face leaving the plane's inside twice, a corner
//! passed twice, a second edge between two corners), the cut is undone and retried with
//! all thresholds 16 and then 256 times larger, and only then is
//! [`VoronoiError::Degenerate`] returned. Every cell is checked before it is returned:
//! consistent links, faces of three or more distinct corners, and Euler's formula.
//!
//! Sites closer together than `1e-8 × L` are rejected as duplicates, so every cell holds a
//! ball of radius `5e-9 × L` about its site (cut by the box when the site lies on it), far
//! above the thresholds.
//!
//! # Neighbour symmetry
//! Near the thresholds two cells can disagree: for sites nearly cospherical at the scale
//! of `1e-12 × L`, cell `i` may keep a thin face towards `j` while all of `j`'s corners are
//! within the threshold of the bisector, so `j` shows none. After all cells are built,
//! every face `i → j` without a face `j → i` is removed by rebuilding cell `i` with `j`
//! excluded, repeated while new mismatches appear (at most 64 rounds). A rebuilt cell may
//! reach at most `64 × 1e-12 × L` past a bisector it no longer has, so cells overlap by at
//! most that much; beyond it, or after 64 rounds, [`VoronoiError::Degenerate`] is returned
//! rather than overlapping cells.
//!
//! # Determinism and threads
//! Only `+ − × ÷` and `sqrt` are used on coordinates, in a fixed order, with no hashing.
//! With the crate's `parallel` feature, from 128 sites on, cells are built on up to
//! `available_parallelism()` threads (at most 16), each over a contiguous run of sites
//! with its own buffers; the cells and the error reported are exactly those of one
//! thread. Without the feature (as for `wasm32-unknown-unknown`), or where threads are
//! not available, one thread does everything.
//!
//! # Limitations
//! - Sites nearly cospherical at 1 to 10 times `1e-12 × L` (for example a grid jittered by
//!   that much) can still give edges down to about `0.2 × 1e-12 × L` where collapsing them
//!   would leave a corner with two edges, and thin faces whose corners lie on their
//!   bisector within the threshold; cells stay closed, convex within the threshold and
//!   symmetric.
//! - Clusters of sites far closer to each other than to the rest (say within `1e-6 × L`,
//!   with the next cluster `0.3 × L` away) make their bisectors nearly coincident; corners
//!   then carry errors well above the threshold, and some such inputs give
//!   [`VoronoiError::Degenerate`].
//! - A corner shared by neighbouring cells is computed in each cell separately; the copies
//!   agree to rounding, not bit for bit.
//! - Sites clustered far from the walls give the cells reaching the walls a large radius;
//!   those visit many sites.

use std::fmt;

/// Corners within this many box extents (largest side) of a plane count as on it.
const TOL_REL: f64 = 1e-12;
/// A corner whose cut point would land within this many thresholds of it is on the plane.
const SNAP: f64 = 4.0;
/// Sites closer than this many box extents are duplicates.
const MIN_SEP_REL: f64 = 1e-8;
/// Inside sites are indexed by `u32` in the grid.
const MAX_SITES: usize = u32::MAX as usize;
/// Largest magnitude of a box coordinate (keeps squared distances finite).
const MAX_COORD: f64 = 1e100;
/// Smallest box extent (keeps cubes of extents normal).
const MIN_EXTENT: f64 = 1e-100;
/// Target number of sites per grid bin.
const SITES_PER_BIN: f64 = 3.0;
/// Fewer sites than this are done on one thread.
const PAR_MIN_SITES: usize = 128;
/// Most threads used.
const MAX_THREADS: usize = 16;
/// Bins whose sites are sorted by distance before any cut.
const NEAR_BINS: usize = 16;
/// Chebyshev reach of the presorted bin list.
const REACH: i32 = 3;
/// Threshold multipliers tried for a cut whose pieces do not chain.
const RETRY_SCALES: [f64; 3] = [1.0, 16.0, 256.0];
/// How far (in thresholds) a cell rebuilt without a neighbour may reach past its bisector.
const GROW: f64 = 64.0;
/// Rounds of the neighbour-symmetry pass.
const MAX_ROUNDS: usize = 64;
/// Label of a box face.
const WALL: usize = usize::MAX;

/// A convex Voronoi cell.
#[derive(Clone, Debug, PartialEq)]
pub struct VoronoiCell {
    /// The site the cell belongs to.
    pub site: usize,
    /// Corner positions (f64).
    pub vertices: Vec<[f64; 3]>,
    /// Faces: corner indices counter-clockwise seen from outside the cell.
    pub faces: Vec<Vec<u32>>,
    /// For each face, the neighbouring site across it, or `None` for a face of the bounding box.
    pub neighbors: Vec<Option<usize>>,
}

/// Why [`voronoi_cells`] could not build the cells.
#[derive(Clone, Debug, PartialEq)]
pub enum VoronoiError {
    /// A site has a NaN or infinite coordinate.
    NonFinite {
        /// Index of the site.
        site: usize,
    },
    /// A bound of the box is NaN or infinite.
    NonFiniteBounds,
    /// The box is empty or inverted: `min[axis] >= max[axis]`.
    EmptyBox {
        /// The axis (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
    /// A bound exceeds `1e100` in magnitude, or the box's extent is below `1e-100`, on this
    /// axis.
    BoxOutOfRange {
        /// The axis (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
    /// Two sites inside the box coincide, or lie closer than `1e-8` times the box's
    /// largest extent.
    DuplicateSite {
        /// The smaller site index.
        first: usize,
        /// The larger site index.
        second: usize,
    },
    /// More sites were given than the grid can index.
    TooManySites {
        /// Number of sites given.
        count: usize,
        /// Largest number accepted.
        max: usize,
    },
    /// The cell of `site` could not be built consistently: its cut by the bisector with
    /// `neighbor` stayed inconsistent at every threshold tried, or the cells of `site` and
    /// `neighbor` disagree about their common face by more than the symmetry pass may
    /// repair, or (`neighbor: None`) the finished cell failed its check. Not expected for
    /// sites in general position; reported instead of returning open or overlapping cells.
    Degenerate {
        /// Index of the site whose cell failed.
        site: usize,
        /// The site across the failing plane, if one is to blame.
        neighbor: Option<usize>,
    },
}

impl fmt::Display for VoronoiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VoronoiError::NonFinite { site } => {
                write!(f, "site {site} has a NaN or infinite coordinate")
            }
            VoronoiError::NonFiniteBounds => write!(f, "the box has a NaN or infinite bound"),
            VoronoiError::EmptyBox { axis } => {
                write!(f, "the box is empty or inverted on axis {axis}")
            }
            VoronoiError::BoxOutOfRange { axis } => write!(
                f,
                "the box exceeds 1e100 in magnitude or is thinner than 1e-100 on axis {axis}"
            ),
            VoronoiError::DuplicateSite { first, second } => write!(
                f,
                "sites {first} and {second} coincide (closer than 1e-8 of the box size)"
            ),
            VoronoiError::TooManySites { count, max } => {
                write!(f, "{count} sites given, at most {max} are supported")
            }
            VoronoiError::Degenerate { site, neighbor } => match neighbor {
                Some(n) => write!(
                    f,
                    "the cell of site {site} could not be cut consistently by the bisector with site {n}"
                ),
                None => write!(f, "the cell of site {site} could not be built consistently"),
            },
        }
    }
}

impl std::error::Error for VoronoiError {}

/// Cells of every site inside `bounds` (min, max); sites outside the box get no cell
/// (skipped, not an error).
///
/// A site is inside when `min[k] <= site[k] <= max[k]` on every axis; sites outside take no
/// part at all, so the cells tile the box. Cells come in increasing site order. Corners
/// are shared by neighbouring cells geometrically, not by index: each cell has its own
/// corner list, and a corner's coordinates may differ between cells by rounding.
///
/// # Errors
/// Checked in this order: [`VoronoiError::NonFiniteBounds`], [`VoronoiError::EmptyBox`],
/// [`VoronoiError::BoxOutOfRange`], [`VoronoiError::TooManySites`],
/// [`VoronoiError::NonFinite`] (any site, inside or not), then while building
/// [`VoronoiError::DuplicateSite`] and [`VoronoiError::Degenerate`].
pub fn voronoi_cells(
    sites: &[[f64; 3]],
    bounds: ([f64; 3], [f64; 3]),
) -> Result<Vec<VoronoiCell>, VoronoiError> {
    let threads = if sites.len() < PAR_MIN_SITES || !cfg!(feature = "parallel") {
        1
    } else {
        std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(MAX_THREADS)
    };
    compute(sites, bounds, threads)
}

/// [`voronoi_cells`] on up to `threads` threads.
fn compute(
    sites: &[[f64; 3]],
    bounds: ([f64; 3], [f64; 3]),
    threads: usize,
) -> Result<Vec<VoronoiCell>, VoronoiError> {
    let (bmin, bmax) = bounds;
    if bmin.iter().chain(bmax.iter()).any(|v| !v.is_finite()) {
        return Err(VoronoiError::NonFiniteBounds);
    }
    for axis in 0..3 {
        if bmin[axis] >= bmax[axis] {
            return Err(VoronoiError::EmptyBox { axis });
        }
    }
    for axis in 0..3 {
        let extent = bmax[axis] - bmin[axis];
        if bmin[axis].abs() > MAX_COORD || bmax[axis].abs() > MAX_COORD || extent < MIN_EXTENT {
            return Err(VoronoiError::BoxOutOfRange { axis });
        }
    }
    check_count(sites.len())?;
    if let Some(site) = sites.iter().position(|s| s.iter().any(|v| !v.is_finite())) {
        return Err(VoronoiError::NonFinite { site });
    }
    let inside: Vec<u32> = (0..sites.len())
        .filter(|&i| (0..3).all(|k| bmin[k] <= sites[i][k] && sites[i][k] <= bmax[k]))
        .map(|i| i as u32)
        .collect();
    if inside.is_empty() {
        return Ok(Vec::new());
    }
    let scale = (0..3).map(|k| bmax[k] - bmin[k]).fold(0.0, f64::max);
    let min_sep = MIN_SEP_REL * scale;
    let grid = Grid::new(sites, &inside, scale);
    let order = bin_order(grid.h);
    let ctx = Ctx {
        sites,
        bmin,
        bmax,
        tol: TOL_REL * scale,
        min_sep2: min_sep * min_sep,
        grid,
        order,
    };
    let mut cells = build_all(&ctx, &inside, threads)?;
    symmetrize(&ctx, &mut Poly::default(), &mut cells)?;
    Ok(cells)
}

/// The cells of `part`, in order, stopping at the first error.
fn build_part(ctx: &Ctx, part: &[u32]) -> Result<Vec<VoronoiCell>, VoronoiError> {
    let mut poly = Poly::default();
    part.iter()
        .map(|&i| build_cell(ctx, &mut poly, i as usize, &[]))
        .collect()
}

/// The cells of all inside sites, on up to `threads` threads over contiguous runs of
/// sites. The cells and the error reported (the first in site order) are those of one
/// thread; where threads are not available, one thread does it all.
fn build_all(ctx: &Ctx, inside: &[u32], threads: usize) -> Result<Vec<VoronoiCell>, VoronoiError> {
    if threads <= 1 || inside.len() < 2 {
        return build_part(ctx, inside);
    }
    let size = inside.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let jobs: Vec<_> = inside
            .chunks(size)
            .map(|part| {
                let job =
                    std::thread::Builder::new().spawn_scoped(scope, move || build_part(ctx, part));
                (part, job)
            })
            .collect();
        let mut cells = Vec::with_capacity(inside.len());
        for (part, job) in jobs {
            // A thread that could not start (or ended abnormally) is redone here.
            let done = match job {
                Ok(handle) => handle.join().unwrap_or_else(|_| build_part(ctx, part)),
                Err(_) => build_part(ctx, part),
            };
            cells.extend(done?);
        }
        Ok(cells)
    })
}

fn check_count(count: usize) -> Result<(), VoronoiError> {
    // Site ids are u32; on 32-bit targets every count fits.
    if u32::try_from(count).is_err() {
        Err(VoronoiError::TooManySites {
            count,
            max: MAX_SITES,
        })
    } else {
        Ok(())
    }
}

/// Everything one cell needs, shared by all cells.
struct Ctx<'a> {
    sites: &'a [[f64; 3]],
    bmin: [f64; 3],
    bmax: [f64; 3],
    tol: f64,
    min_sep2: f64,
    grid: Grid,
    order: Vec<BinStep>,
}

/// Uniform bins over the bounding box of the inside sites.
struct Grid {
    lo: [f64; 3],
    h: [f64; 3],
    inv: [f64; 3],
    n: [usize; 3],
    /// `start[b]..start[b + 1]` indexes `items` for bin `b` (x fastest).
    start: Vec<u32>,
    /// Inside sites sorted by bin, then by index.
    items: Vec<u32>,
}

impl Grid {
    fn new(sites: &[[f64; 3]], inside: &[u32], scale: f64) -> Grid {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &i in inside {
            let p = sites[i as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let target = inside.len() as f64 / SITES_PER_BIN;
        let bins_for = |h: f64| -> f64 {
            ext.iter()
                .map(|&e| (e / h).ceil().max(1.0))
                .fold(1.0, |a, b| a * b)
        };
        // Bisection on the bin side (no cube root: keep to + − × ÷).
        let (mut h_small, mut h_big) = (0.0f64, ext[0].max(ext[1]).max(ext[2]).max(scale));
        for _ in 0..64 {
            let mid = 0.5 * (h_small + h_big);
            if mid <= h_small || mid >= h_big {
                break;
            }
            if bins_for(mid) > target {
                h_small = mid;
            } else {
                h_big = mid;
            }
        }
        let mut n = [1usize; 3];
        let mut h = [scale; 3];
        for k in 0..3 {
            let c = (ext[k] / h_big).ceil();
            if c >= 2.0 {
                n[k] = c as usize;
                h[k] = ext[k] / c;
            } else {
                // A single layer: make it wide so nothing beyond it looks near.
                h[k] = ext[k].max(scale);
            }
        }
        let inv = [1.0 / h[0], 1.0 / h[1], 1.0 / h[2]];
        let mut grid = Grid {
            lo,
            h,
            inv,
            n,
            start: Vec::new(),
            items: Vec::new(),
        };
        let bins = n[0] * n[1] * n[2];
        let mut count = vec![0u32; bins + 1];
        let bin_of: Vec<u32> = inside
            .iter()
            .map(|&i| grid.bin(grid.locate(&sites[i as usize]).0) as u32)
            .collect();
        for &b in &bin_of {
            count[b as usize + 1] += 1;
        }
        for b in 0..bins {
            count[b + 1] += count[b];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; inside.len()];
        for (&i, &b) in inside.iter().zip(&bin_of) {
            items[fill[b as usize] as usize] = i;
            fill[b as usize] += 1;
        }
        grid.start = count;
        grid.items = items;
        grid
    }

    /// The bin of `p`, and per axis +1 when `p` lies in the bin's upper half, −1 otherwise.
    fn locate(&self, p: &[f64; 3]) -> ([usize; 3], [i64; 3]) {
        let mut b = [0usize; 3];
        let mut side = [1i64; 3];
        for k in 0..3 {
            let t = (p[k] - self.lo[k]) * self.inv[k];
            let i = if t >= 1.0 {
                (t as usize).min(self.n[k] - 1)
            } else {
                0
            };
            b[k] = i;
            side[k] = if t - i as f64 >= 0.5 { 1 } else { -1 };
        }
        (b, side)
    }

    fn bin(&self, b: [usize; 3]) -> usize {
        b[0] + self.n[0] * (b[1] + self.n[1] * b[2])
    }

    fn sites_in(&self, b: [usize; 3]) -> &[u32] {
        let k = self.bin(b);
        &self.items[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

/// One entry of the presorted bin list, for a site in the upper half of its bin on every
/// axis (mirror the offset for the other octants).
struct BinStep {
    d: [i64; 3],
    /// Squared lower bound on the distance from the site to the bin.
    lb2: f64,
    /// Smallest `lb2` of this and all later entries.
    rest2: f64,
}

fn bin_order(h: [f64; 3]) -> Vec<BinStep> {
    let mut steps = Vec::with_capacity(((2 * REACH + 1) as usize).pow(3));
    let mut keys = Vec::with_capacity(steps.capacity());
    for dz in -REACH..=REACH {
        for dy in -REACH..=REACH {
            for dx in -REACH..=REACH {
                let d = [dx as i64, dy as i64, dz as i64];
                let (mut lb2, mut key) = (0.0, 0.0);
                for k in 0..3 {
                    // The site is in [0.5 h, h] of its bin; the bin d is [d h, (d + 1) h].
                    let gap = match d[k] {
                        0 => 0.0,
                        v if v > 0 => (v - 1) as f64 * h[k],
                        v => (-v) as f64 * h[k] - 0.5 * h[k],
                    };
                    lb2 += gap * gap;
                    let c = (d[k] as f64 - 0.25) * h[k];
                    key += c * c;
                }
                keys.push((key, d));
                steps.push(BinStep { d, lb2, rest2: 0.0 });
            }
        }
    }
    let mut idx: Vec<usize> = (0..steps.len()).collect();
    idx.sort_by(|&a, &b| {
        keys[a]
            .0
            .total_cmp(&keys[b].0)
            .then(keys[a].1.cmp(&keys[b].1))
    });
    let mut sorted: Vec<BinStep> = idx
        .iter()
        .map(|&i| BinStep {
            d: steps[i].d,
            lb2: steps[i].lb2,
            rest2: 0.0,
        })
        .collect();
    let mut rest = f64::INFINITY;
    for s in sorted.iter_mut().rev() {
        rest = rest.min(s.lb2);
        s.rest2 = rest;
    }
    sorted
}

/// Builds the cell of site `i`, skipping the sites in `excl` (sorted).
fn build_cell(
    ctx: &Ctx,
    poly: &mut Poly,
    i: usize,
    excl: &[usize],
) -> Result<VoronoiCell, VoronoiError> {
    let s = ctx.sites[i];
    poly.reset_box(sub(ctx.bmin, s), sub(ctx.bmax, s));
    let grid = &ctx.grid;
    let (home, side) = grid.locate(&s);
    let mut bound2 = poly.bound2(ctx.tol);
    // The nearest bins first, their sites sorted by distance.
    let mut near = std::mem::take(&mut poly.near);
    near.clear();
    let first = ctx.order.len().min(NEAR_BINS);
    for step in &ctx.order[..first] {
        if let Some(b) = offset(home, side, step.d, grid.n) {
            for &j in grid.sites_in(b) {
                let r = sub(ctx.sites[j as usize], s);
                near.push((dot(r, r), j));
            }
        }
    }
    near.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let mut result = Ok(());
    for &(_, j) in &near {
        result = visit(ctx, poly, i, s, j as usize, excl, &mut bound2);
        if result.is_err() {
            break;
        }
    }
    poly.near = near;
    result?;
    for step in &ctx.order[first..] {
        // Every later entry is farther than the radius test allows. Bins beyond the
        // list's reach may still be nearer than some of its last entries: the rings
        // below cover them.
        if step.rest2 > bound2 {
            break;
        }
        if step.lb2 > bound2 {
            continue;
        }
        let Some(b) = offset(home, side, step.d, grid.n) else {
            continue;
        };
        for &j in grid.sites_in(b) {
            visit(ctx, poly, i, s, j as usize, excl, &mut bound2)?;
        }
    }
    {
        // Rings beyond the presorted list.
        let mut r = REACH as usize + 1;
        loop {
            let mut lb = f64::INFINITY;
            for k in 0..3 {
                if home[k] >= r || home[k] + r < grid.n[k] {
                    lb = lb.min((r - 1) as f64 * grid.h[k]);
                }
            }
            if lb == f64::INFINITY || lb * lb > bound2 {
                break;
            }
            let lo = |k: usize| home[k].saturating_sub(r);
            let hi = |k: usize| (home[k] + r).min(grid.n[k] - 1);
            for z in lo(2)..=hi(2) {
                for y in lo(1)..=hi(1) {
                    let shell_zy = z.abs_diff(home[2]) == r || y.abs_diff(home[1]) == r;
                    for x in lo(0)..=hi(0) {
                        if !shell_zy && x.abs_diff(home[0]) != r {
                            continue;
                        }
                        for &j in grid.sites_in([x, y, z]) {
                            visit(ctx, poly, i, s, j as usize, excl, &mut bound2)?;
                        }
                    }
                }
            }
            r += 1;
        }
    }
    let eps = SNAP * ctx.tol;
    poly.m
        .collapse_short_edges(&mut poly.s, eps * eps)
        .and_then(|()| poly.make_cell(i, s))
        .ok_or(VoronoiError::Degenerate {
            site: i,
            neighbor: None,
        })
}

fn offset(home: [usize; 3], side: [i64; 3], d: [i64; 3], n: [usize; 3]) -> Option<[usize; 3]> {
    let mut b = [0usize; 3];
    for k in 0..3 {
        let v = home[k] as i64 + side[k] * d[k];
        if v < 0 || v >= n[k] as i64 {
            return None;
        }
        b[k] = v as usize;
    }
    Some(b)
}

/// Clips the cell of `i` (site at `s`) by the bisector with `j` when it can cut.
#[inline]
fn visit(
    ctx: &Ctx,
    poly: &mut Poly,
    i: usize,
    s: [f64; 3],
    j: usize,
    excl: &[usize],
    bound2: &mut f64,
) -> Result<(), VoronoiError> {
    let p = ctx.sites[j];
    let r = [p[0] - s[0], p[1] - s[1], p[2] - s[2]];
    let d2 = dot(r, r);
    // The radius test. A duplicate always passes it: the cell reaches halfway to it.
    if d2 > *bound2 || j == i {
        return Ok(());
    }
    // The bounding box test: the plane r · x = d2 / 2 misses the box of the corners.
    let m = &poly.m;
    let mut ub = 0.0;
    for k in 0..3 {
        ub += fmax(r[k] * m.lo[k], r[k] * m.hi[k]);
    }
    if ub <= 0.5 * d2 && d2 >= ctx.min_sep2 {
        return Ok(());
    }
    clip(ctx, poly, i, j, r, d2, excl, bound2)
}

/// The slow part of [`visit`]: exclusions, duplicates, and the cut with its retries.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn clip(
    ctx: &Ctx,
    poly: &mut Poly,
    i: usize,
    j: usize,
    r: [f64; 3],
    d2: f64,
    excl: &[usize],
    bound2: &mut f64,
) -> Result<(), VoronoiError> {
    if !excl.is_empty() && excl.binary_search(&j).is_ok() {
        return Ok(());
    }
    if d2 < ctx.min_sep2 {
        return Err(VoronoiError::DuplicateSite {
            first: i.min(j),
            second: i.max(j),
        });
    }
    let c = 0.5 * d2;
    let t = ctx.tol * d2.sqrt();
    for scale in RETRY_SCALES {
        match poly.cut(r, c, t * scale, j) {
            Ok(true) => {
                *bound2 = poly.bound2(ctx.tol);
                return Ok(());
            }
            Ok(false) => return Ok(()),
            Err(()) => {}
        }
    }
    Err(VoronoiError::Degenerate {
        site: i,
        neighbor: Some(j),
    })
}

/// Removes every face `i → j` that has no face `j → i`, by rebuilding `i` without `j`,
/// as long as what `i` gains stays within `GROW` thresholds of the bisectors it drops.
fn symmetrize(ctx: &Ctx, poly: &mut Poly, cells: &mut [VoronoiCell]) -> Result<(), VoronoiError> {
    let mut slot = vec![u32::MAX; ctx.sites.len()];
    for (c, cell) in cells.iter().enumerate() {
        slot[cell.site] = c as u32;
    }
    let mut excl: Vec<Vec<usize>> = vec![Vec::new(); cells.len()];
    let reach = GROW * ctx.tol;
    for round in 0..=MAX_ROUNDS {
        let mut lonely: Vec<(usize, usize)> = Vec::new();
        for (c, cell) in cells.iter().enumerate() {
            for &j in cell.neighbors.iter().flatten() {
                let back = slot
                    .get(j)
                    .and_then(|&s| cells.get(s as usize))
                    .is_some_and(|other| other.neighbors.contains(&Some(cell.site)));
                if !back {
                    lonely.push((c, j));
                }
            }
        }
        let Some(&(c0, j0)) = lonely.first() else {
            return Ok(());
        };
        if round == MAX_ROUNDS {
            return Err(VoronoiError::Degenerate {
                site: cells[c0].site,
                neighbor: Some(j0),
            });
        }
        #[cfg(test)]
        tests::LONELY.with(|n| n.set(n.get() + lonely.len()));
        let mut k = 0;
        while k < lonely.len() {
            let c = lonely[k].0;
            let mut list = excl[c].clone();
            while k < lonely.len() && lonely[k].0 == c {
                list.push(lonely[k].1);
                k += 1;
            }
            list.sort_unstable();
            list.dedup();
            let i = cells[c].site;
            let cell = build_cell(ctx, poly, i, &list)?;
            // How far the rebuilt cell reaches past each bisector it no longer has.
            let si = ctx.sites[i];
            for &j in &list {
                let r = sub(ctx.sites[j], si);
                let len = dot(r, r).sqrt();
                let half = 0.5 * len;
                let past = cell
                    .vertices
                    .iter()
                    .map(|v| dot(sub(*v, si), r) / len - half)
                    .fold(f64::NEG_INFINITY, fmax);
                if past > reach {
                    return Err(VoronoiError::Degenerate {
                        site: i,
                        neighbor: Some(j),
                    });
                }
            }
            cells[c] = cell;
            excl[c] = list;
        }
    }
    Ok(())
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

const IN: u8 = 0;
const ON: u8 = 1;
const OUT: u8 = 2;
/// An unused corner or half-edge slot.
const NIL: u32 = u32::MAX;

/// A convex polyhedron in coordinates relative to its site, as half-edges.
///
/// Half-edges `2e` and `2e + 1` are twins. Each has an origin corner, the next and
/// previous half-edge around its face (faces run counter-clockwise seen from outside),
/// and its face's label. Freed corner slots are parked at the origin (the site, strictly
/// inside every cutting plane, so never outside) and reused; freed half-edge pairs too.
#[derive(Default)]
struct Poly {
    m: Shape,
    s: Scratch,
    /// Sites of the nearest bins with their squared distances.
    near: Vec<(f64, u32)>,
}

/// The corners and half-edges of a [`Poly`].
#[derive(Default)]
struct Shape {
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    /// Squared distance of each corner from the site.
    n2: Vec<f64>,
    /// One outgoing half-edge per corner.
    vout: Vec<u32>,
    vfree: Vec<u32>,
    org: Vec<u32>,
    nxt: Vec<u32>,
    prv: Vec<u32>,
    lab: Vec<usize>,
    /// Free half-edge pairs (even ids).
    hfree: Vec<u32>,
    /// Largest squared corner distance from the site.
    r2: f64,
    /// Bounding box of the corners (and of the origin).
    lo: [f64; 3],
    hi: [f64; 3],
}

/// Buffers reused by every cut.
#[derive(Default)]
struct Scratch {
    d: Vec<f64>,
    cls: Vec<u8>,
    outs: Vec<u32>,
    /// Half-edges from a kept corner to an outside one.
    bnd: Vec<u32>,
    /// The point where each of them meets the plane: a new corner, or its kept corner.
    bpt: Vec<u32>,
    runs: Vec<Run>,
    /// Half-edge pairs (even ids) that the cut deletes.
    dead: Vec<u32>,
    /// Slots taken by the cut under way (for rollback).
    vnew: Vec<u32>,
    hnew: Vec<u32>,
    order: Vec<u32>,
    stamp: Vec<u32>,
    remap: Vec<u32>,
    /// Per half-edge and per corner slot: (epoch, index) maps of the cut under way.
    hmap: Vec<(u32, u32)>,
    vmap: Vec<(u32, u32)>,
    epoch: u32,
    /// Per corner slot: 1 + the face being extracted that last passed it.
    fmark: Vec<u32>,
}

/// What a cut does to one face it crosses.
#[derive(Clone, Copy)]
struct Run {
    /// Where the face enters the removed part, and where it comes back.
    p_in: u32,
    p_out: u32,
    /// The face's kept half-edges arriving at `p_in` and leaving `p_out`.
    in_h: u32,
    out_h: u32,
    /// The new face's half-edge `p_out → p_in`.
    g: u32,
    /// The new pair (face side `p_in → p_out` even), or `NIL` when `g` is an old edge.
    pair: u32,
}

/// The box as faces over corners `v = x + 2y + 4z` (bits: upper side on that axis).
pub(crate) const BOX_FACES: [[u32; 4]; 6] = [
    [0, 4, 6, 2],
    [1, 3, 7, 5],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 2, 3, 1],
    [4, 5, 7, 6],
];

/// The box's half-edges, built once from [`BOX_FACES`].
struct BoxTemplate {
    vout: [u32; 8],
    org: [u32; 24],
    nxt: [u32; 24],
    prv: [u32; 24],
}

static BOX: std::sync::LazyLock<BoxTemplate> = std::sync::LazyLock::new(|| {
    let mut t = BoxTemplate {
        vout: [NIL; 8],
        org: [NIL; 24],
        nxt: [NIL; 24],
        prv: [NIL; 24],
    };
    // Pair the 24 directed edges of the faces into 12 twins.
    let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(12);
    let mut ids = [[0u32; 4]; 6];
    for (f, face) in BOX_FACES.iter().enumerate() {
        for k in 0..4 {
            let (a, b) = (face[k], face[(k + 1) & 3]);
            ids[f][k] = match pairs.iter().position(|&(x, y)| x == b && y == a) {
                Some(p) => 2 * p as u32 + 1,
                None => {
                    pairs.push((a, b));
                    2 * (pairs.len() as u32 - 1)
                }
            };
        }
    }
    for (f, face) in BOX_FACES.iter().enumerate() {
        for k in 0..4 {
            let h = ids[f][k] as usize;
            let next = ids[f][(k + 1) & 3];
            t.org[h] = face[k];
            t.nxt[h] = next;
            t.prv[next as usize] = h as u32;
            t.vout[face[k] as usize] = h as u32;
        }
    }
    t
});

#[inline]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// Folds `v` with `f` (associative, like min and max) in four independent lanes.
#[inline]
fn fold4(v: &[f64], init: f64, f: impl Fn(f64, f64) -> f64) -> f64 {
    let mut acc = [init; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            acc[k] = f(acc[k], c[k]);
        }
    }
    for &x in rest {
        acc[0] = f(acc[0], x);
    }
    f(f(acc[0], acc[1]), f(acc[2], acc[3]))
}

impl Poly {
    fn reset_box(&mut self, lo: [f64; 3], hi: [f64; 3]) {
        self.m.reset_box(lo, hi);
    }

    /// Squared distance beyond which a site's bisector cannot cut the cell.
    fn bound2(&self, tol: f64) -> f64 {
        let b = 2.0 * self.m.r2.sqrt() + 4.0 * tol;
        b * b
    }

    /// Keeps the part with `n · x <= c` (corners within `tol` of the plane count as on it);
    /// the new face gets `label`. `Ok(false)`: nothing was outside. `Err`: the classes do
    /// not give one closed cell; the polyhedron is left unchanged.
    fn cut(&mut self, n: [f64; 3], c: f64, tol: f64, label: usize) -> Result<bool, ()> {
        let r = self.m.cut_with(&mut self.s, n, c, tol, label);
        if r.is_err() {
            self.m.rollback(&mut self.s);
        }
        r
    }

    /// The cell in absolute coordinates, or `None` when the half-edges do not form a
    /// closed polyhedron (a broken link, a face under three corners, or Euler's formula).
    fn make_cell(&mut self, site: usize, at: [f64; 3]) -> Option<VoronoiCell> {
        self.m.make_cell(&mut self.s, site, at)
    }
}

impl Shape {
    fn reset_box(&mut self, lo: [f64; 3], hi: [f64; 3]) {
        self.xs.clear();
        self.ys.clear();
        self.zs.clear();
        self.n2.clear();
        self.vfree.clear();
        for v in 0..8 {
            let p = [
                if v & 1 == 0 { lo[0] } else { hi[0] },
                if v & 2 == 0 { lo[1] } else { hi[1] },
                if v & 4 == 0 { lo[2] } else { hi[2] },
            ];
            self.xs.push(p[0]);
            self.ys.push(p[1]);
            self.zs.push(p[2]);
            self.n2.push(dot(p, p));
        }
        let t = &*BOX;
        self.vout.clear();
        self.vout.extend_from_slice(&t.vout);
        self.org.clear();
        self.org.extend_from_slice(&t.org);
        self.nxt.clear();
        self.nxt.extend_from_slice(&t.nxt);
        self.prv.clear();
        self.prv.extend_from_slice(&t.prv);
        self.lab.clear();
        self.lab.resize(t.org.len(), WALL);
        self.hfree.clear();
        self.update_bounds();
    }

    fn update_bounds(&mut self) {
        self.r2 = fold4(&self.n2, 0.0, fmax);
        for (k, c) in [&self.xs, &self.ys, &self.zs].into_iter().enumerate() {
            self.lo[k] = fold4(c, 0.0, fmin);
            self.hi[k] = fold4(c, 0.0, fmax);
        }
    }

    #[inline]
    fn new_corner(&mut self, p: [f64; 3]) -> u32 {
        if self.vfree.is_empty() {
            // Grow by four parked slots, highest first so the lowest is used next.
            let base = self.xs.len() as u32;
            for v in [&mut self.xs, &mut self.ys, &mut self.zs, &mut self.n2] {
                v.extend_from_slice(&[0.0; 4]);
            }
            self.vout.extend_from_slice(&[NIL; 4]);
            self.vfree.extend((base..base + 4).rev());
        }
        let k = self.vfree.pop().unwrap_or(0);
        let i = k as usize;
        self.xs[i] = p[0];
        self.ys[i] = p[1];
        self.zs[i] = p[2];
        self.n2[i] = dot(p, p);
        k
    }

    #[inline]
    fn free_corner(&mut self, k: u32) {
        let i = k as usize;
        self.xs[i] = 0.0;
        self.ys[i] = 0.0;
        self.zs[i] = 0.0;
        self.n2[i] = 0.0;
        self.vout[i] = NIL;
        self.vfree.push(k);
    }

    /// Squared distance between corners `a` and `b`.
    fn dist2(&self, a: usize, b: usize) -> f64 {
        let d = [
            self.xs[a] - self.xs[b],
            self.ys[a] - self.ys[b],
            self.zs[a] - self.zs[b],
        ];
        dot(d, d)
    }

    /// The corners next to `a`, in `out` (at most `org.len()` of them).
    fn ring(&self, a: u32, out: &mut Vec<u32>) -> Option<()> {
        out.clear();
        let start = *self.vout.get(a as usize)?;
        let mut h = start;
        for _ in 0..self.org.len() {
            let t = (h ^ 1) as usize;
            out.push(*self.org.get(t)?);
            h = *self.nxt.get(t)?;
            if h == start {
                return Some(());
            }
        }
        None
    }

    /// Collapses every edge shorter than `sqrt(eps2)` whose collapse keeps a simple
    /// polyhedron: its ends merge at their midpoint, and a triangle on either side goes,
    /// its two other edges becoming one.
    fn collapse_short_edges(&mut self, s: &mut Scratch, eps2: f64) -> Option<()> {
        let mut h = 0;
        while h < self.org.len() {
            let (a, b) = (self.org[h], self.org[h + 1]);
            if a == NIL {
                h += 2;
                continue;
            }
            let (ai, bi) = (a as usize, b as usize);
            let len2 = self.dist2(ai, bi);
            if len2 >= eps2 || !self.collapse(s, h as u32)? {
                h += 2;
                continue;
            }
            // Collapsed: lower pairs may have got shorter; start over.
            h = 0;
        }
        Some(())
    }

    /// Collapses the edge of half-edge `h` (`a → b`) if the link condition holds.
    fn collapse(&mut self, s: &mut Scratch, h: u32) -> Option<bool> {
        let t = h ^ 1;
        let (a, b) = (self.org[h as usize], self.org[t as usize]);
        let nx = |x: u32| self.nxt[x as usize];
        let dest = |x: u32| self.org[(x ^ 1) as usize];
        // The face on each side, when it is a triangle, and its third corner.
        let tri_l = nx(nx(nx(h))) == h;
        let tri_r = nx(nx(nx(t))) == t;
        let (wl, wr) = (dest(nx(h)), dest(nx(t)));
        let mut ra = std::mem::take(&mut s.order);
        let mut rb = std::mem::take(&mut s.remap);
        let ok = self.ring(a, &mut ra).is_some() && self.ring(b, &mut rb).is_some() && {
            let common = ra.iter().filter(|w| rb.contains(w)).count();
            let allowed = tri_l as usize + tri_r as usize;
            let thin = |w: u32, tri: bool| tri && !self.ring_len_at_least(w, 4);
            common == allowed
                && (!tri_l || rb.contains(&wl))
                && (!tri_r || rb.contains(&wr))
                && !(tri_l && tri_r && wl == wr)
                && ra.len() + rb.len() >= 5 + allowed
                && !thin(wl, tri_l)
                && !thin(wr, tri_r)
        };
        s.order = ra;
        s.remap = rb;
        if !ok {
            return Some(false);
        }
        // Merge b into a, at the midpoint.
        let (ai, bi) = (a as usize, b as usize);
        let mid = [
            0.5 * (self.xs[ai] + self.xs[bi]),
            0.5 * (self.ys[ai] + self.ys[bi]),
            0.5 * (self.zs[ai] + self.zs[bi]),
        ];
        let start = self.vout[bi];
        let mut x = start;
        for _ in 0..self.org.len() {
            self.org[x as usize] = a;
            x = self.nxt[(x ^ 1) as usize];
            if x == start {
                break;
            }
        }
        // Unlink the pair from both faces.
        let mut keep = NIL;
        for y in [h, t] {
            let (p, q) = (self.prv[y as usize], self.nxt[y as usize]);
            self.nxt[p as usize] = q;
            self.prv[q as usize] = p;
            if self.nxt[q as usize] == p {
                // A two-edge face: its edges q and p become one (q's pair stays).
                let pt = p ^ 1;
                let (pp, pn) = (self.prv[pt as usize], self.nxt[pt as usize]);
                self.nxt[q as usize] = pn;
                self.prv[q as usize] = pp;
                self.lab[q as usize] = self.lab[pt as usize];
                self.nxt[pp as usize] = q;
                self.prv[pn as usize] = q;
                let w = self.org[(q ^ 1) as usize];
                self.vout[w as usize] = q ^ 1;
                self.free_pair(p & !1);
                keep = q;
            } else {
                keep = q;
            }
        }
        self.free_pair(h & !1);
        self.free_corner(b);
        self.vout[ai] = keep;
        self.xs[ai] = mid[0];
        self.ys[ai] = mid[1];
        self.zs[ai] = mid[2];
        self.n2[ai] = dot(mid, mid);
        Some(true)
    }

    /// Whether corner `w` has at least `k` edges.
    fn ring_len_at_least(&self, w: u32, k: usize) -> bool {
        let Some(&start) = self.vout.get(w as usize) else {
            return false;
        };
        let mut h = start;
        for n in 1..=self.org.len() {
            h = match self
                .org
                .get((h ^ 1) as usize)
                .and_then(|_| self.nxt.get((h ^ 1) as usize))
            {
                Some(&x) => x,
                None => return false,
            };
            if h == start {
                return n >= k;
            }
        }
        false
    }

    /// Whether corners `a` and `b` share an edge.
    fn adjacent(&self, a: u32, b: u32) -> Result<bool, ()> {
        let start = *self.vout.get(a as usize).ok_or(())?;
        let mut h = start;
        for _ in 0..self.org.len() {
            let t = (h ^ 1) as usize;
            if *self.org.get(t).ok_or(())? == b {
                return Ok(true);
            }
            h = *self.nxt.get(t).ok_or(())?;
            if h == start {
                return Ok(false);
            }
        }
        Err(())
    }

    #[inline]
    fn new_pair(&mut self) -> u32 {
        match self.hfree.pop() {
            Some(h) => h,
            None => {
                let h = self.org.len() as u32;
                self.org.extend_from_slice(&[NIL; 2]);
                self.nxt.extend_from_slice(&[NIL; 2]);
                self.prv.extend_from_slice(&[NIL; 2]);
                self.lab.extend_from_slice(&[WALL; 2]);
                h
            }
        }
    }

    #[inline]
    fn free_pair(&mut self, h: u32) {
        let i = h as usize;
        self.org[i] = NIL;
        self.org[i + 1] = NIL;
        self.hfree.push(h);
    }

    /// Undoes the allocations of a failed cut.
    fn rollback(&mut self, s: &mut Scratch) {
        for &k in s.vnew.iter().rev() {
            self.free_corner(k);
        }
        for &h in s.hnew.iter().rev() {
            self.free_pair(h);
        }
        s.vnew.clear();
        s.hnew.clear();
    }

    fn cut_with(
        &mut self,
        s: &mut Scratch,
        n: [f64; 3],
        c: f64,
        tol: f64,
        label: usize,
    ) -> Result<bool, ()> {
        let len = self.xs.len();
        if s.d.len() < len {
            s.d.resize(len, 0.0);
            s.cls.resize(len, IN);
        }
        let d = &mut s.d[..len];
        for (v, &x) in d.iter_mut().zip(&self.xs) {
            *v = n[0] * x - c;
        }
        for (v, &y) in d.iter_mut().zip(&self.ys) {
            *v += n[1] * y;
        }
        for (v, &z) in d.iter_mut().zip(&self.zs) {
            *v += n[2] * z;
        }
        // A cut must reach `SNAP` thresholds beyond the plane: shallower ones would only
        // leave slivers.
        let near = SNAP * tol;
        // (NaN, impossible for coordinates in range, would mean no cut.)
        let top = fold4(d, f64::NEG_INFINITY, fmax);
        if top.partial_cmp(&near) != Some(std::cmp::Ordering::Greater) {
            return Ok(false);
        }
        s.outs.clear();
        let (mut nin, mut close) = (0usize, 0usize);
        let cls = &mut s.cls[..len];
        for (v, (k, &dv)) in cls.iter_mut().zip(d.iter()).enumerate() {
            close += (dv.abs() <= near) as usize;
            *k = if dv > tol {
                s.outs.push(v as u32);
                OUT
            } else if dv < -tol {
                nin += 1;
                IN
            } else {
                ON
            };
        }
        // Parked slots count as inside; the cell needs a live corner inside too.
        if nin <= self.vfree.len() {
            return Err(());
        }
        if close > 0 && self.snap(s, n, tol)? {
            let cls = &s.cls;
            s.outs.retain(|&o| cls[o as usize] == OUT);
            if s.outs.is_empty() {
                return Ok(false);
            }
        }
        s.epoch = s.epoch.wrapping_add(1);
        if s.epoch == 0 {
            s.hmap.iter_mut().for_each(|e| e.0 = 0);
            s.vmap.iter_mut().for_each(|e| e.0 = 0);
            s.epoch = 1;
        }
        let epoch = s.epoch;
        let nh = self.org.len();
        if s.hmap.len() < nh {
            s.hmap.resize(nh, (0, 0));
        }
        s.vnew.clear();
        s.hnew.clear();
        s.bnd.clear();
        s.dead.clear();
        let mut any_on = false;
        // Phase A: read the old structure; allocate, but link nothing.
        for &o in &s.outs {
            let start = *self.vout.get(o as usize).ok_or(())?;
            let mut h = start;
            for guard in 0.. {
                let t = h ^ 1;
                let w = *self.org.get(t as usize).ok_or(())?;
                match *s.cls.get(w as usize).ok_or(())? {
                    OUT => {
                        if h & 1 == 0 {
                            s.dead.push(h);
                        }
                    }
                    k => {
                        if k == ON {
                            s.dead.push(h & !1);
                            any_on = true;
                        }
                        s.hmap[t as usize] = (epoch, s.bnd.len() as u32);
                        s.bnd.push(t);
                    }
                }
                h = *self.nxt.get(t as usize).ok_or(())?;
                if h == start {
                    break;
                }
                if guard > nh || h == NIL {
                    return Err(());
                }
            }
        }
        s.bpt.clear();
        for i in 0..s.bnd.len() {
            let b = s.bnd[i] as usize;
            let (k, o) = (self.org[b] as usize, self.org[b ^ 1] as usize);
            if s.cls[k] == IN {
                let t = s.d[k] / (s.d[k] - s.d[o]);
                let p = [
                    self.xs[k] + t * (self.xs[o] - self.xs[k]),
                    self.ys[k] + t * (self.ys[o] - self.ys[k]),
                    self.zs[k] + t * (self.zs[o] - self.zs[k]),
                ];
                let x = self.new_corner(p);
                s.vnew.push(x);
                s.bpt.push(x);
            } else {
                s.bpt.push(k as u32);
            }
        }
        let nv = self.xs.len();
        if s.vmap.len() < nv {
            s.vmap.resize(nv, (0, 0));
        }
        s.runs.clear();
        for i in 0..s.bnd.len() {
            let b = s.bnd[i];
            let k = self.org[b as usize] as usize;
            // Walk the face through the removed corners to where it comes back.
            let mut e = self.nxt[b as usize];
            for guard in 0.. {
                let w = *self.org.get((e ^ 1) as usize).ok_or(())?;
                if s.cls[w as usize] != OUT {
                    break;
                }
                e = *self.nxt.get(e as usize).ok_or(())?;
                if guard > nh || e == NIL {
                    return Err(());
                }
            }
            let (tag, back) = *s.hmap.get((e ^ 1) as usize).ok_or(())?;
            if tag != epoch {
                return Err(());
            }
            let (p_in, p_out) = (s.bpt[i], s.bpt[back as usize]);
            let k2 = self.org[(e ^ 1) as usize] as usize;
            let (on1, on2) = (s.cls[k] == ON, s.cls[k2] == ON);
            let in_h = if on1 { self.prv[b as usize] } else { b };
            let out_h = if on2 { self.nxt[e as usize] } else { e };
            if p_in == p_out {
                // A single corner of the face is kept (on the plane): the face goes.
                if out_h != b {
                    return Err(());
                }
                continue;
            }
            if on1 || on2 {
                let from = self.org[in_h as usize] as usize;
                let to = self.org[(out_h ^ 1) as usize] as usize;
                if s.cls[from] == OUT || s.cls[to] == OUT {
                    // The face leaves the plane's inside twice: not convex at this threshold.
                    return Err(());
                }
            }
            let (g, pair) = if in_h == out_h {
                // Only the edge p_out → p_in is kept: it joins the new face.
                (in_h, NIL)
            } else {
                if on1 && on2 && self.adjacent(p_in, p_out)? {
                    // A second edge between two corners: the classes are not convex.
                    return Err(());
                }
                let h = self.new_pair();
                s.hnew.push(h);
                (h ^ 1, h)
            };
            let slot = s.vmap.get_mut(p_out as usize).ok_or(())?;
            if slot.0 == epoch {
                // The new face would pass a corner twice.
                return Err(());
            }
            *slot = (epoch, s.runs.len() as u32);
            s.runs.push(Run {
                p_in,
                p_out,
                in_h,
                out_h,
                g,
                pair,
            });
        }
        // The new face: chain p_out → p_in, one loop through every run.
        let m = s.runs.len();
        if m < 3 {
            return Err(());
        }
        s.order.clear();
        let mut r = 0usize;
        for step in 0..m {
            if step > 0 && r == 0 {
                return Err(());
            }
            s.order.push(r as u32);
            let (tag, next) = *s.vmap.get(s.runs[r].p_in as usize).ok_or(())?;
            if tag != epoch {
                return Err(());
            }
            r = next as usize;
        }
        if r != 0 {
            return Err(());
        }
        // Phase B: link.
        for i in 0..s.bnd.len() {
            let b = s.bnd[i] as usize;
            if s.cls[self.org[b] as usize] == IN {
                let x = s.bpt[i];
                self.org[b ^ 1] = x;
                self.vout[x as usize] = (b ^ 1) as u32;
            }
        }
        for r in &s.runs {
            if r.pair != NIL {
                let (h, t) = (r.pair as usize, (r.pair ^ 1) as usize);
                self.org[h] = r.p_in;
                self.org[t] = r.p_out;
                self.lab[h] = self.lab[r.in_h as usize];
                self.nxt[r.in_h as usize] = r.pair;
                self.prv[h] = r.in_h;
                self.nxt[h] = r.out_h;
                self.prv[r.out_h as usize] = r.pair;
            }
        }
        let mut prev = s.runs[s.order[m - 1] as usize].g;
        for i in 0..m {
            let g = s.runs[s.order[i] as usize].g;
            self.nxt[prev as usize] = g;
            self.prv[g as usize] = prev;
            self.lab[g as usize] = label;
            self.vout[self.org[g as usize] as usize] = g;
            prev = g;
        }
        // Corners on the plane that the new face does not pass through lose all edges.
        s.order.clear();
        if any_on {
            for i in 0..s.bnd.len() {
                let k = self.org[s.bnd[i] as usize];
                if s.cls[k as usize] == ON && s.vmap[k as usize].0 != epoch && !s.order.contains(&k)
                {
                    s.order.push(k);
                }
            }
        }
        for i in 0..s.dead.len() {
            self.free_pair(s.dead[i]);
        }
        for i in 0..s.outs.len() {
            self.free_corner(s.outs[i]);
        }
        for i in 0..s.order.len() {
            self.free_corner(s.order[i]);
        }
        s.vnew.clear();
        s.hnew.clear();
        self.update_bounds();
        Ok(true)
    }

    /// Snaps to the plane every corner whose cut point would land within `SNAP`
    /// thresholds of it, so no new corner comes that close to an old one. Whether any
    /// corner changed.
    fn snap(&self, s: &mut Scratch, n: [f64; 3], tol: f64) -> Result<bool, ()> {
        // In length units first: squaring `SNAP * tol` itself could overflow.
        let snap2 = {
            let e = SNAP * tol / dot(n, n).sqrt();
            e * e
        };
        let mut snapped = false;
        for i in 0..s.outs.len() {
            let o = s.outs[i] as usize;
            let start = *self.vout.get(o).ok_or(())?;
            let mut h = start;
            for guard in 0.. {
                let w = *self.org.get((h ^ 1) as usize).ok_or(())? as usize;
                if *s.cls.get(w).ok_or(())? == IN {
                    let len2 = self.dist2(o, w);
                    let (to, tw) = (s.d[o] / (s.d[o] - s.d[w]), s.d[w] / (s.d[w] - s.d[o]));
                    if to * to * len2 < snap2 {
                        s.cls[o] = ON;
                        snapped = true;
                        break;
                    }
                    if tw * tw * len2 < snap2 {
                        s.cls[w] = ON;
                        snapped = true;
                    }
                }
                h = *self.nxt.get((h ^ 1) as usize).ok_or(())?;
                if h == start {
                    break;
                }
                if guard > self.org.len() || h == NIL {
                    return Err(());
                }
            }
        }
        if snapped {
            let live_in = s.cls[..self.xs.len()].iter().filter(|&&k| k == IN).count();
            if live_in <= self.vfree.len() {
                return Err(());
            }
        }
        Ok(snapped)
    }

    fn make_cell(&self, s: &mut Scratch, site: usize, at: [f64; 3]) -> Option<VoronoiCell> {
        let nh = self.org.len();
        s.stamp.clear();
        s.stamp.resize(nh, 0);
        s.remap.clear();
        s.remap.resize(self.xs.len(), NIL);
        s.fmark.clear();
        s.fmark.resize(self.xs.len(), 0);
        let edges = nh / 2 - self.hfree.len();
        let corners = self.xs.len() - self.vfree.len();
        let expect = (edges + 2).checked_sub(corners)?;
        let mut vertices = Vec::with_capacity(corners);
        let mut faces = Vec::with_capacity(expect);
        let mut neighbors = Vec::with_capacity(expect);
        let mut half_edges = 0usize;
        for h in 0..nh {
            if self.org[h] == NIL || s.stamp[h] != 0 {
                continue;
            }
            s.order.clear();
            let mut x = h;
            loop {
                let v = self.org[x] as usize;
                let next = *self.nxt.get(x)? as usize;
                let twin = x ^ 1;
                if s.stamp[x] != 0
                    || *self.prv.get(next)? as usize != x
                    || self.org.get(twin).copied()? == NIL
                    || self.org.get(next).copied()? != self.org[twin]
                    || self.lab.get(next).copied()? != self.lab[x]
                {
                    return None;
                }
                s.stamp[x] = 1;
                half_edges += 1;
                // A corner twice in one face would show as the same face stamp.
                let seen = s.fmark.get_mut(v)?;
                if *seen == faces.len() as u32 + 1 {
                    return None;
                }
                *seen = faces.len() as u32 + 1;
                let slot = s.remap.get_mut(v)?;
                if *slot == NIL {
                    *slot = vertices.len() as u32;
                    vertices.push([self.xs[v] + at[0], self.ys[v] + at[1], self.zs[v] + at[2]]);
                }
                s.order.push(*slot);
                x = next;
                if x == h {
                    break;
                }
            }
            if s.order.len() < 3 {
                return None;
            }
            faces.push(s.order.clone());
            let l = self.lab[h];
            neighbors.push(if l == WALL { None } else { Some(l) });
        }
        if half_edges != 2 * edges || vertices.len() + faces.len() != edges + 2 {
            return None;
        }
        Some(VoronoiCell {
            site,
            vertices,
            faces,
            neighbors,
        })
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// xorshift64: a seeded stream of floats in [0, 1).
    struct Rng(u64);

    impl Rng {
        fn f(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }

        fn point(&mut self, lo: [f64; 3], hi: [f64; 3]) -> [f64; 3] {
            let mut p = [0.0; 3];
            for k in 0..3 {
                p[k] = lo[k] + (hi[k] - lo[k]) * self.f();
            }
            p
        }
    }

    type Bounds = ([f64; 3], [f64; 3]);
    thread_local! {
        /// Faces the neighbour-symmetry pass had to remove, on this thread.
        pub(super) static LONELY: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }
    const UNIT: Bounds = ([0.0; 3], [1.0; 3]);

    fn random_sites(n: usize, seed: u64, b: Bounds) -> Vec<[f64; 3]> {
        let mut rng = Rng(seed);
        (0..n).map(|_| rng.point(b.0, b.1)).collect()
    }

    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    fn norm(a: [f64; 3]) -> f64 {
        dot(a, a).sqrt()
    }

    fn box_volume(b: Bounds) -> f64 {
        (b.1[0] - b.0[0]) * (b.1[1] - b.0[1]) * (b.1[2] - b.0[2])
    }

    fn box_scale(b: Bounds) -> f64 {
        (0..3).map(|k| b.1[k] - b.0[k]).fold(0.0, f64::max)
    }

    /// Check tolerance: 1e-9 of the box, plus the rounding of absolute coordinates.
    fn check_tol(b: Bounds) -> f64 {
        let m = (0..3)
            .map(|k| b.0[k].abs().max(b.1[k].abs()))
            .fold(0.0, f64::max);
        1e-9 * box_scale(b) + 1e-14 * m
    }

    /// Divergence theorem over fan-triangulated faces, about the first corner.
    fn volume(c: &VoronoiCell) -> f64 {
        let o = c.vertices[0];
        let mut v = 0.0;
        for f in &c.faces {
            let a = sub(c.vertices[f[0] as usize], o);
            for k in 1..f.len() - 1 {
                let b = sub(c.vertices[f[k] as usize], o);
                let d = sub(c.vertices[f[k + 1] as usize], o);
                v += dot(a, cross(b, d));
            }
        }
        v / 6.0
    }

    /// Newell normal (outward, length twice the area) and centroid of a face.
    fn face_plane(c: &VoronoiCell, f: &[u32]) -> ([f64; 3], [f64; 3]) {
        let mut n = [0.0; 3];
        let mut m = [0.0; 3];
        for k in 0..f.len() {
            let p = c.vertices[f[k] as usize];
            let q = c.vertices[f[(k + 1) % f.len()] as usize];
            n[0] += (p[1] - q[1]) * (p[2] + q[2]);
            n[1] += (p[2] - q[2]) * (p[0] + q[0]);
            n[2] += (p[0] - q[0]) * (p[1] + q[1]);
            for j in 0..3 {
                m[j] += p[j] / f.len() as f64;
            }
        }
        (n, m)
    }

    /// Closed, convex, outward, consistent with its site, neighbours and box.
    fn check_cell(c: &VoronoiCell, sites: &[[f64; 3]], b: Bounds) {
        let tol = check_tol(b);
        // Planes are computed relative to the site (absolute coordinates may be large).
        let s = sites[c.site];
        let rel = VoronoiCell {
            vertices: c.vertices.iter().map(|v| sub(*v, s)).collect(),
            ..c.clone()
        };
        let nv = c.vertices.len();
        assert_eq!(c.faces.len(), c.neighbors.len());
        assert!(
            c.faces.len() >= 4,
            "cell {} has {} faces",
            c.site,
            c.faces.len()
        );
        let mut used = vec![false; nv];
        let mut edges: BTreeMap<(u32, u32), usize> = BTreeMap::new();
        for f in &c.faces {
            assert!(
                f.len() >= 3,
                "cell {}: a face with {} corners",
                c.site,
                f.len()
            );
            for k in 0..f.len() {
                let (a, b2) = (f[k], f[(k + 1) % f.len()]);
                assert!((a as usize) < nv && a != b2);
                used[a as usize] = true;
                *edges.entry((a, b2)).or_default() += 1;
            }
        }
        assert!(used.iter().all(|&u| u), "cell {}: unused corner", c.site);
        for (&(a, b2), &n) in &edges {
            assert_eq!(n, 1, "cell {}: edge {a}->{b2} used {n} times", c.site);
            assert_eq!(
                edges.get(&(b2, a)),
                Some(&1),
                "cell {}: edge {a}->{b2} has no twin",
                c.site
            );
        }
        let e = edges.len() / 2;
        assert_eq!(nv + c.faces.len(), e + 2, "cell {}: Euler", c.site);
        // No two corners closer than the tolerance.
        for x in 0..nv {
            for y in x + 1..nv {
                let d = norm(sub(c.vertices[x], c.vertices[y]));
                assert!(
                    d > 1e-14 * box_scale(b),
                    "cell {}: corners {x}, {y} {d:e} apart",
                    c.site
                );
            }
        }
        for (f, nb) in c.faces.iter().zip(&c.neighbors) {
            let (n, m) = face_plane(&rel, f);
            let len = norm(n);
            assert!(len > 0.0, "cell {}: a face of zero area", c.site);
            // Every corner on the inner side of every face plane (convexity).
            for v in &rel.vertices {
                assert!(
                    dot(n, sub(*v, m)) <= tol * len,
                    "cell {}: not convex",
                    c.site
                );
            }
            assert!(
                dot(n, sub([0.0; 3], m)) <= tol * len,
                "cell {}: site outside",
                c.site
            );
            match nb {
                Some(j) => {
                    let t = sites[*j];
                    let d = norm(sub(t, s));
                    for &v in f {
                        let p = rel.vertices[v as usize];
                        let gap = norm(p) - norm(sub(p, sub(t, s)));
                        assert!(
                            gap.abs() <= tol,
                            "cell {}: face to {j} off the bisector by {gap:e}",
                            c.site
                        );
                    }
                    // The normal points from the site to the neighbour (when the face is
                    // wide enough for its corners to fix its plane).
                    let longest = (0..f.len())
                        .map(|k| {
                            norm(sub(
                                rel.vertices[f[k] as usize],
                                rel.vertices[f[(k + 1) % f.len()] as usize],
                            ))
                        })
                        .fold(0.0, f64::max);
                    if len / longest > 1e-9 * box_scale(b) {
                        assert!(
                            dot(n, sub(t, s)) > 0.999 * len * d,
                            "cell {}: face to {j} tilted",
                            c.site
                        );
                    }
                }
                None => {
                    let on = (0..3).find(|&k| {
                        [b.0[k], b.1[k]].iter().any(|&w| {
                            f.iter()
                                .all(|&v| (c.vertices[v as usize][k] - w).abs() <= tol)
                        })
                    });
                    assert!(on.is_some(), "cell {}: wall face off the box", c.site);
                }
            }
        }
        for v in &c.vertices {
            for k in 0..3 {
                assert!(v[k] >= b.0[k] - tol && v[k] <= b.1[k] + tol);
            }
        }
    }

    fn check_all(cells: &[VoronoiCell], sites: &[[f64; 3]], b: Bounds) {
        for c in cells {
            check_cell(c, sites, b);
        }
        let total: f64 = cells.iter().map(volume).sum();
        let want = box_volume(b);
        assert!(
            ((total - want) / want).abs() <= 1e-9,
            "volumes sum to {total}, box {want}"
        );
        for c in cells {
            assert!(volume(c) > 0.0);
        }
        // Neighbour symmetry (the planes are checked per face above).
        let mut of_site = BTreeMap::new();
        for (k, c) in cells.iter().enumerate() {
            of_site.insert(c.site, k);
        }
        for c in cells {
            for j in c.neighbors.iter().flatten() {
                let other = &cells[of_site[j]];
                let back = other
                    .neighbors
                    .iter()
                    .filter(|n| **n == Some(c.site))
                    .count();
                assert_eq!(
                    back, 1,
                    "cell {} lists {j}, which lists it {back} times",
                    c.site
                );
            }
        }
    }

    fn contains(c: &VoronoiCell, site: [f64; 3], p: [f64; 3], margin: f64) -> bool {
        let rel = VoronoiCell {
            vertices: c.vertices.iter().map(|v| sub(*v, site)).collect(),
            ..c.clone()
        };
        let p = sub(p, site);
        rel.faces.iter().all(|f| {
            let (n, m) = face_plane(&rel, f);
            dot(n, sub(p, m)) <= margin * norm(n)
        })
    }

    /// The nearest site of a point is the site of the cell containing it.
    fn check_points(cells: &[VoronoiCell], sites: &[[f64; 3]], b: Bounds, count: usize, seed: u64) {
        let tol = check_tol(b);
        let mut rng = Rng(seed);
        let mut tested = 0;
        for _ in 0..count {
            let p = rng.point(b.0, b.1);
            let mut d: Vec<(f64, usize)> = cells
                .iter()
                .enumerate()
                .map(|(k, c)| (norm(sub(p, sites[c.site])), k))
                .collect();
            d.sort_by(|x, y| x.0.total_cmp(&y.0));
            if d.len() > 1 && d[1].0 - d[0].0 < 1e3 * tol {
                continue;
            }
            tested += 1;
            let c = &cells[d[0].1];
            assert!(
                contains(c, sites[c.site], p, tol),
                "point {p:?} not in its nearest site's cell"
            );
            for &(_, k) in &d[1..] {
                let c = &cells[k];
                assert!(
                    !contains(c, sites[c.site], p, -tol),
                    "point {p:?} inside cell of site {}",
                    c.site
                );
            }
        }
        assert!(tested > count / 2);
    }

    fn run(sites: &[[f64; 3]], b: Bounds) -> Vec<VoronoiCell> {
        let cells = voronoi_cells(sites, b).unwrap();
        check_all(&cells, sites, b);
        cells
    }

    fn grid_sites(n: [usize; 3], b: Bounds) -> Vec<[f64; 3]> {
        let mut v = Vec::new();
        for z in 0..n[2] {
            for y in 0..n[1] {
                for x in 0..n[0] {
                    let t = [x, y, z];
                    let mut p = [0.0; 3];
                    for k in 0..3 {
                        p[k] = b.0[k] + (b.1[k] - b.0[k]) * (t[k] as f64 + 0.5) / n[k] as f64;
                    }
                    v.push(p);
                }
            }
        }
        v
    }

    #[test]
    fn random_sites_fill_the_box() {
        let sites = random_sites(400, 1, UNIT);
        let cells = run(&sites, UNIT);
        assert_eq!(cells.len(), 400);
        check_points(&cells, &sites, UNIT, 400, 2);
    }

    #[test]
    fn random_sites_in_a_flat_offset_box() {
        let b = ([-3.0, 10.0, 0.5], [5.0, 11.0, 2.0]);
        let sites = random_sites(300, 3, b);
        let cells = run(&sites, b);
        check_points(&cells, &sites, b, 300, 4);
    }

    #[test]
    fn many_random_sites() {
        let sites = random_sites(5000, 5, UNIT);
        let cells = run(&sites, UNIT);
        check_points(&cells, &sites, UNIT, 100, 6);
    }

    #[test]
    fn clustered_sites() {
        let cluster = ([0.3, 0.6, 0.2], [0.31, 0.61, 0.21]);
        let sites = random_sites(400, 7, cluster);
        let cells = run(&sites, UNIT);
        check_points(&cells, &sites, UNIT, 200, 8);
        check_points(&cells, &sites, cluster, 200, 9);
    }

    #[test]
    fn issue_ring_search_after_the_bin_list() {
        // Used to miss neighbours four bins away: the search stopped with the presorted
        // list (three bins deep) although a ring-four bin was nearer than its last
        // entries. A cluster flat in y gives one layer of bins, thin in x and z.
        let b = ([0.0; 3], [1.0, 0.2024, 1.5577]);
        for seed in 0..6 {
            let sites = random_sites(
                121,
                400 + seed,
                ([0.40, 0.081, 0.623], [0.41, 0.083, 0.6386]),
            );
            let cells = run(&sites, b);
            check_points(
                &cells,
                &sites,
                ([0.38, 0.06, 0.60], [0.43, 0.11, 0.66]),
                300,
                500 + seed,
            );
        }
    }

    #[test]
    fn grid_of_4x4x4_gives_64_equal_cubes() {
        let sites = grid_sites([4, 4, 4], UNIT);
        let cells = run(&sites, UNIT);
        assert_eq!(cells.len(), 64);
        for c in &cells {
            assert_eq!(c.faces.len(), 6, "cell {}", c.site);
            assert_eq!(c.vertices.len(), 8);
            assert!((volume(c) - 1.0 / 64.0).abs() <= 1e-15);
            let s = sites[c.site];
            let walls = (0..3)
                .map(|k| (s[k] < 0.25) as usize + (s[k] > 0.75) as usize)
                .sum::<usize>();
            assert_eq!(c.neighbors.iter().filter(|n| n.is_none()).count(), walls);
            for v in &c.vertices {
                for k in 0..3 {
                    assert!(((v[k] - s[k]).abs() - 0.125).abs() <= 1e-15);
                }
            }
        }
    }

    #[test]
    fn non_dyadic_grid_in_a_long_box() {
        let b = ([0.0, -1.0, 0.0], [1.0, 1.0, 3.0]);
        let n = [3, 5, 7];
        let sites = grid_sites(n, b);
        let cells = run(&sites, b);
        let want = box_volume(b) / 105.0;
        for c in &cells {
            assert_eq!((c.faces.len(), c.vertices.len()), (6, 8), "cell {}", c.site);
            assert!((volume(c) - want).abs() <= 1e-12 * want);
        }
        check_points(&cells, &sites, b, 300, 10);
    }

    #[test]
    fn grid_including_the_box_boundary() {
        // Sites at i/3 for i = 0..=3 on every axis: on faces, edges and corners.
        let mut sites = Vec::new();
        for z in 0..4 {
            for y in 0..4 {
                for x in 0..4 {
                    sites.push([x as f64 / 3.0, y as f64 / 3.0, z as f64 / 3.0]);
                }
            }
        }
        let cells = run(&sites, UNIT);
        assert_eq!(cells.len(), 64);
        for c in &cells {
            assert_eq!((c.faces.len(), c.vertices.len()), (6, 8));
        }
    }

    #[test]
    fn nearly_degenerate_grids() {
        // Jitter a grid by amounts around the on-plane threshold (1e-12 of the box).
        for (k, &amp) in [
            1e-16, 1e-14, 1e-13, 3e-13, 1e-12, 3e-12, 1e-11, 1e-10, 1e-8, 1e-5,
        ]
        .iter()
        .enumerate()
        {
            let mut rng = Rng(100 + k as u64);
            let sites: Vec<[f64; 3]> = grid_sites([6, 6, 6], UNIT)
                .into_iter()
                .map(|p| {
                    [
                        p[0] + amp * (rng.f() - 0.5),
                        p[1] + amp * (rng.f() - 0.5),
                        p[2] + amp * (rng.f() - 0.5),
                    ]
                })
                .collect();
            let cells = run(&sites, UNIT);
            assert_eq!(cells.len(), 216);
            if amp <= 3e-13 {
                // Well below the threshold: the grid's cubes, exactly in shape.
                assert!(
                    cells
                        .iter()
                        .all(|c| c.faces.len() == 6 && c.vertices.len() == 8),
                    "amp {amp}"
                );
            }
            check_points(&cells, &sites, UNIT, 100, 200 + k as u64);
        }
        // Around the threshold, the symmetry pass had work to do (and the checks passed).
        assert!(LONELY.with(|n| n.get()) > 0);
    }

    #[test]
    fn threads_change_nothing() {
        let mut sites = random_sites(3000, 20, UNIT);
        let one = compute(&sites, UNIT, 1).unwrap();
        for t in [2, 3, 7] {
            assert_eq!(compute(&sites, UNIT, t).unwrap(), one);
        }
        // The same (first) error, whichever thread meets it.
        sites[2500] = sites[2999];
        sites[1200] = sites[40];
        let want = Err(VoronoiError::DuplicateSite {
            first: 40,
            second: 1200,
        });
        for t in [1, 2, 3, 7] {
            assert_eq!(compute(&sites, UNIT, t), want);
        }
    }

    #[test]
    fn sites_on_a_circle_share_an_axis() {
        // Every bisector passes through the circle's axis: many corners on many planes.
        for n in [3usize, 4, 6, 12, 13, 37] {
            let sites: Vec<[f64; 3]> = (0..n)
                .map(|k| {
                    let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                    [0.5 + 0.3 * a.cos(), 0.5 + 0.3 * a.sin(), 0.5]
                })
                .collect();
            let cells = run(&sites, UNIT);
            assert_eq!(cells.len(), n);
        }
    }

    #[test]
    fn sites_on_a_sphere_share_its_centre() {
        for n in [6usize, 20, 50] {
            let g = std::f64::consts::PI * (3.0 - 5f64.sqrt());
            let sites: Vec<[f64; 3]> = (0..n)
                .map(|k| {
                    let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
                    let r = (1.0 - z * z).sqrt();
                    let a = g * k as f64;
                    [
                        0.5 + 0.3 * r * a.cos(),
                        0.5 + 0.3 * r * a.sin(),
                        0.5 + 0.3 * z,
                    ]
                })
                .collect();
            let cells = run(&sites, UNIT);
            assert_eq!(cells.len(), n);
            check_points(&cells, &sites, UNIT, 200, 300 + n as u64);
        }
    }

    #[test]
    fn one_site_gets_the_whole_box() {
        let b = ([1.0, 2.0, 3.0], [2.0, 4.0, 7.0]);
        let cells = run(&[[1.5, 3.0, 4.0]], b);
        assert_eq!(cells.len(), 1);
        assert_eq!((cells[0].faces.len(), cells[0].vertices.len()), (6, 8));
        assert!(cells[0].neighbors.iter().all(|n| n.is_none()));
        assert_eq!(volume(&cells[0]), 8.0);
    }

    #[test]
    fn two_sites() {
        let cells = run(&[[0.25, 0.5, 0.5], [0.75, 0.5, 0.5]], UNIT);
        for c in &cells {
            assert_eq!((c.faces.len(), c.vertices.len()), (6, 8));
            assert_eq!(volume(c), 0.5);
        }
        let sites = [[0.2, 0.3, 0.4], [0.7, 0.9, 0.6]];
        let cells = run(&sites, UNIT);
        check_points(&cells, &sites, UNIT, 200, 11);
    }

    #[test]
    fn collinear_and_coplanar_sites() {
        let line: Vec<[f64; 3]> = (0..10)
            .map(|k| {
                let t = (k as f64 + 0.5) / 10.0;
                [t, t, t]
            })
            .collect();
        run(&line, UNIT);
        let mut rng = Rng(12);
        let plane: Vec<[f64; 3]> = (0..60).map(|_| [rng.f(), rng.f(), 0.5]).collect();
        let cells = run(&plane, UNIT);
        check_points(&cells, &plane, UNIT, 200, 13);
    }

    #[test]
    fn sites_on_box_corners_and_faces() {
        let mut sites = Vec::new();
        for v in 0..8 {
            sites.push([(v & 1) as f64, ((v >> 1) & 1) as f64, ((v >> 2) & 1) as f64]);
        }
        sites.extend_from_slice(&[
            [0.5, 0.5, 0.0],
            [0.5, 0.0, 0.5],
            [1.0, 0.5, 0.5],
            [0.3, 0.7, 0.6],
        ]);
        let cells = run(&sites, UNIT);
        check_points(&cells, &sites, UNIT, 300, 14);
    }

    #[test]
    fn sites_outside_the_box_are_skipped() {
        let mut sites = random_sites(50, 15, UNIT);
        sites.insert(3, [1.5, 0.5, 0.5]);
        sites.insert(10, [0.5, -1e-9, 0.5]);
        sites.push([f64::MAX, 0.0, 0.0]);
        let cells = run(&sites, UNIT);
        assert_eq!(cells.len(), 50);
        assert!(cells
            .iter()
            .all(|c| c.site != 3 && c.site != 10 && c.site != 52));
        assert!(cells.windows(2).all(|w| w[0].site < w[1].site));
    }

    #[test]
    fn scaled_and_shifted_inputs_give_the_same_cells() {
        let sites = random_sites(200, 16, UNIT);
        let base = run(&sites, UNIT);
        for (scale, shift) in [(1e-6, 0.0), (1e6, 0.0), (1.0, 1e6), (1e-3, -5e3)] {
            let b = ([shift; 3], [shift + scale; 3]);
            let moved: Vec<[f64; 3]> = sites
                .iter()
                .map(|p| {
                    [
                        shift + scale * p[0],
                        shift + scale * p[1],
                        shift + scale * p[2],
                    ]
                })
                .collect();
            let cells = run(&moved, b);
            for (x, y) in base.iter().zip(&cells) {
                assert_eq!(x.neighbors, y.neighbors);
                assert!((volume(x) - volume(y) / (scale * scale * scale)).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn deterministic() {
        let sites = random_sites(500, 17, UNIT);
        let a = voronoi_cells(&sites, UNIT).unwrap();
        let b = voronoi_cells(&sites, UNIT).unwrap();
        assert_eq!(a, b);
        let bits = |c: &[VoronoiCell]| -> Vec<u64> {
            c.iter()
                .flat_map(|c| c.vertices.iter().flat_map(|v| v.map(f64::to_bits)))
                .collect()
        };
        assert_eq!(bits(&a), bits(&b));
    }

    #[test]
    fn errors_name_what_and_where() {
        let ok = [[0.5; 3]];
        let mut s = random_sites(5, 18, UNIT);
        s[2][1] = f64::NAN;
        assert_eq!(
            voronoi_cells(&s, UNIT),
            Err(VoronoiError::NonFinite { site: 2 })
        );
        s[2][1] = f64::INFINITY;
        assert_eq!(
            voronoi_cells(&s, UNIT),
            Err(VoronoiError::NonFinite { site: 2 })
        );
        assert_eq!(
            voronoi_cells(&ok, ([0.0, f64::NAN, 0.0], [1.0; 3])),
            Err(VoronoiError::NonFiniteBounds)
        );
        assert_eq!(
            voronoi_cells(&ok, ([0.0; 3], [1.0, 1.0, f64::INFINITY])),
            Err(VoronoiError::NonFiniteBounds)
        );
        assert_eq!(
            voronoi_cells(&ok, ([0.0, 0.0, 1.0], [1.0, 1.0, 1.0])),
            Err(VoronoiError::EmptyBox { axis: 2 })
        );
        assert_eq!(
            voronoi_cells(&ok, ([0.0, 2.0, 0.0], [1.0, 1.0, 1.0])),
            Err(VoronoiError::EmptyBox { axis: 1 })
        );
        assert_eq!(
            voronoi_cells(&ok, ([-1e200, 0.0, 0.0], [1.0; 3])),
            Err(VoronoiError::BoxOutOfRange { axis: 0 })
        );
        let mut d = random_sites(20, 19, UNIT);
        d[14] = d[6];
        assert_eq!(
            voronoi_cells(&d, UNIT),
            Err(VoronoiError::DuplicateSite {
                first: 6,
                second: 14
            })
        );
        d[14] = [d[6][0] + 1e-10, d[6][1], d[6][2]];
        assert_eq!(
            voronoi_cells(&d, UNIT),
            Err(VoronoiError::DuplicateSite {
                first: 6,
                second: 14
            })
        );
        // Just far enough apart: two thin cells.
        d[14] = [d[6][0] + 2e-8, d[6][1], d[6][2]];
        run(&d, UNIT);
        // A duplicate outside the box is not a duplicate.
        let out = [[0.5; 3], [2.0; 3], [2.0; 3]];
        assert_eq!(voronoi_cells(&out, UNIT).map(|c| c.len()), Ok(1));
        assert_eq!(
            check_count(MAX_SITES + 1),
            Err(VoronoiError::TooManySites {
                count: MAX_SITES + 1,
                max: MAX_SITES
            })
        );
        assert_eq!(check_count(MAX_SITES), Ok(()));
        assert_eq!(voronoi_cells(&[], UNIT), Ok(vec![]));
        for e in [
            VoronoiError::NonFinite { site: 2 },
            VoronoiError::DuplicateSite {
                first: 1,
                second: 4,
            },
            VoronoiError::Degenerate {
                site: 3,
                neighbor: Some(5),
            },
        ] {
            assert!(!e.to_string().is_empty());
        }
    }

    /// A polyhedron cut by `planes` (normal, offset), checked as a cell of a site at 0.
    fn cut_box(planes: &[([f64; 3], f64)]) -> (VoronoiCell, Vec<bool>) {
        let mut p = Poly::default();
        p.reset_box([-1.0; 3], [1.0; 3]);
        let tol = 2e-12;
        let mut cut = Vec::new();
        for (k, &(n, c)) in planes.iter().enumerate() {
            cut.push(p.cut(n, c, tol * norm(n), k).unwrap());
        }
        let cell = p.make_cell(0, [0.0; 3]).unwrap();
        let b = ([-1.0; 3], [1.0; 3]);
        // Neighbour labels are plane indices here, not sites: check topology and convexity.
        let plain = VoronoiCell {
            neighbors: vec![None; cell.faces.len()],
            ..cell.clone()
        };
        let mut edges: BTreeMap<(u32, u32), usize> = BTreeMap::new();
        for f in &plain.faces {
            for k in 0..f.len() {
                *edges.entry((f[k], f[(k + 1) % f.len()])).or_default() += 1;
            }
        }
        assert!(edges
            .iter()
            .all(|(&(a, b2), &n)| n == 1 && edges.get(&(b2, a)) == Some(&1)));
        assert_eq!(
            plain.vertices.len() + plain.faces.len(),
            edges.len() / 2 + 2
        );
        for f in &plain.faces {
            let (n, m) = face_plane(&plain, f);
            for v in &plain.vertices {
                assert!(dot(n, sub(*v, m)) <= 1e-12 * norm(n));
            }
        }
        let _ = b;
        (cell, cut)
    }

    #[test]
    fn cuts_through_corners_edges_and_faces() {
        let s3 = 1.0;
        // Through the corner (1, 1, 1) only: touches, cuts nothing.
        let (c, cut) = cut_box(&[([1.0, 1.0, 1.0], 3.0 * s3)]);
        assert_eq!((cut, c.faces.len()), (vec![false], 6));
        // Through three corners: removes the fourth exactly, no new corner.
        let (c, cut) = cut_box(&[([1.0, 1.0, 1.0], 1.0)]);
        assert_eq!((cut, c.faces.len(), c.vertices.len()), (vec![true], 7, 7));
        // Along an edge (x = 1, y = 1), tilted: touches, cuts nothing.
        let (_, cut) = cut_box(&[([1.0, 1.0, 0.0], 2.0)]);
        assert_eq!(cut, vec![false]);
        // Through two opposite edges: halves the cube, corners reused.
        let (c, cut) = cut_box(&[([1.0, 1.0, 0.0], 0.0)]);
        assert_eq!((cut, c.faces.len(), c.vertices.len()), (vec![true], 5, 6));
        // The same plane twice, and a plane on an existing face.
        let (c, cut) = cut_box(&[
            ([0.0, 0.0, 1.0], 0.5),
            ([0.0, 0.0, 2.0], 1.0),
            ([0.0, 0.0, 1.0], 1.0),
        ]);
        assert_eq!(
            (cut, c.faces.len(), c.vertices.len()),
            (vec![true, false, false], 6, 8)
        );
        // A corner beyond the plane by less than the threshold: not a cut.
        let (_, cut) = cut_box(&[([1.0, 1.0, 1.0], 3.0 - 1e-12)]);
        assert_eq!(cut, vec![false]);
        // ... and by more: a tiny triangle.
        let (c, cut) = cut_box(&[([1.0, 1.0, 1.0], 3.0 - 1e-9)]);
        assert_eq!((cut, c.faces.len()), (vec![true], 7));
        // Many planes through one corner (a cone of faces meeting at (1, 1, 1)).
        let mut planes = Vec::new();
        for k in 0..24 {
            let a = k as f64 * 0.26;
            let n = [1.0 + 0.5 * a.cos(), 1.0 + 0.5 * a.sin(), 1.0];
            planes.push((n, n[0] + n[1] + n[2] - 0.7 * 3.0_f64.sqrt()));
        }
        let (c, _) = cut_box(&planes);
        assert!(c.faces.len() > 6);
    }
}
