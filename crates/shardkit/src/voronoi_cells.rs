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
//! two sites per bin). The bins around a site are visited in increasing distance from the
//! octant of its bin that holds the site, from a list sorted once per call; each entry
//! carries a lower bound on the distance to anything in its bin, and the search ends when
//! the smallest bound of all the remaining entries exceeds twice the radius. Past three
//! bins the search goes on ring by ring. Within a bin, sites are taken in index order.
//!
//! # Clipping and tolerance
//! Cells are computed in coordinates relative to their own site. A cut by the plane
//! `n · x = c` classifies every corner once, as outside (`n · x − c > t`), inside
//! (`< −t`) or on the plane, with `t = 1e-12 × L × |n|`, where `L` is the box's largest
//! extent: corners within `1e-12 × L` of the plane count as on it. That threshold is a
//! rule for constructing corners in `f64`, not a sign test of the mesh cut (those live in
//! `crate::predicates`). The topology then follows from the classes alone: outside
//! corners go, each cut edge (inside to outside) gets one new corner, made once and shared
//! by its two faces, every face is rebuilt, and the new face is chained from the pieces
//! each clipped face leaves on the plane. A plane through a corner or along an edge, or
//! one that only grazes the cell, therefore cuts nothing or reuses the corners on it; no
//! corner is made within `1e-12 × L` of a kept one. A cut whose pieces do not chain into
//! one simple loop is retried with the threshold 16 and 256 times larger before
//! [`VoronoiError::Degenerate`] is returned; a cell is never returned open.
//!
//! Sites closer together than `1e-8 × L` are rejected as duplicates, so every cell
//! contains a ball of radius `5e-9 × L` around its site (cut by the box when the site
//! lies on it), far above the threshold.
//!
//! # Neighbour symmetry
//! When sites are nearly cospherical, cell `i` can keep a sliver face towards `j` (its
//! corners beyond the bisector by just over the threshold) while `j`'s corners are all
//! within the threshold, so `j` shows no face. After all cells are built, every face
//! `i → j` without a face `j → i` is removed by rebuilding cell `i` with `j` excluded
//! (repeated while new mismatches appear, at most 8 rounds). The region handed back is
//! within a few thresholds of the bisector, so volumes stay within rounding.
//!
//! # Determinism
//! Only `+ − × ÷` and `sqrt` are used on coordinates, in a fixed order, with no hashing
//! and no threads: the same input gives the same cells, bit for bit, on every platform.
//!
//! # Cost
//! A cell costs about (number of sites within twice its radius) × (a few ns) plus about
//! 20 cuts; sites clustered far from the box walls make the cells that reach the walls
//! large, and those visit many sites.

use std::fmt;
pub static STATS: [std::sync::atomic::AtomicUsize; 10] = [const { std::sync::atomic::AtomicUsize::new(0) }; 10];
fn ph(k: usize, t: &mut u64) { let n = unsafe { std::arch::x86_64::_rdtsc() }; STATS[k].fetch_add((n - *t) as usize, std::sync::atomic::Ordering::Relaxed); *t = n; }
fn st(k: usize) { STATS[k].fetch_add(1, std::sync::atomic::Ordering::Relaxed); }

/// Corners within this many box extents (largest side) of a plane count as on it.
const TOL_REL: f64 = 1e-12;
/// Sites closer than this many box extents are duplicates.
const MIN_SEP_REL: f64 = 1e-8;
/// Inside sites are indexed by `u32` in the grid.
const MAX_SITES: usize = u32::MAX as usize;
/// Largest magnitude of a box coordinate (keeps squared distances finite).
const MAX_COORD: f64 = 1e100;
/// Smallest box extent (keeps cubes of extents normal).
const MIN_EXTENT: f64 = 1e-100;
/// Target number of sites per grid bin.
const SITES_PER_BIN: f64 = 2.0;
/// Chebyshev reach of the presorted bin list.
const REACH: i32 = 3;
/// Threshold multipliers tried for a cut whose pieces do not chain.
const RETRY_SCALES: [f64; 3] = [1.0, 16.0, 256.0];
/// Rounds of the neighbour-symmetry pass.
const MAX_ROUNDS: usize = 8;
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
    /// `neighbor` stayed inconsistent at every threshold tried, or (`neighbor: None`) its
    /// final check failed or its neighbours stayed asymmetric. Not expected for valid
    /// input; reported instead of returning an open or overlapping cell.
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
        if bmin[axis].abs() > MAX_COORD
            || bmax[axis].abs() > MAX_COORD
            || !(extent >= MIN_EXTENT)
        {
            return Err(VoronoiError::BoxOutOfRange { axis });
        }
    }
    check_count(sites.len())?;
    if let Some(site) = sites
        .iter()
        .position(|s| s.iter().any(|v| !v.is_finite()))
    {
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
    let mut poly = Poly::default();
    let mut cells = Vec::with_capacity(inside.len());
    for &i in &inside {
        cells.push(build_cell(&ctx, &mut poly, i as usize, &[])?);
    }
    symmetrize(&ctx, &mut poly, &mut cells)?;
    Ok(cells)
}

fn check_count(count: usize) -> Result<(), VoronoiError> {
    if count > MAX_SITES {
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
                steps.push(BinStep {
                    d,
                    lb2,
                    rest2: 0.0,
                });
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
    let mut done = false;
    for step in &ctx.order {
        if step.rest2 > bound2 {
            done = true;
            break;
        }
        if step.lb2 > bound2 {
            continue;
        }
        let Some(b) = offset(home, side, step.d, grid.n) else {
            continue;
        };

        for &j in grid.sites_in(b) {
            visit(ctx, poly, i, j as usize, excl, &mut bound2)?;
        }
    }
    if !done {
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
                            visit(ctx, poly, i, j as usize, excl, &mut bound2)?;
                        }
                    }
                }
            }
            r += 1;
        }
    }
    poly.to_cell(i, s)
        .ok_or(VoronoiError::Degenerate { site: i, neighbor: None })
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

/// Clips the cell of `i` by the bisector with `j` when it can cut.
fn visit(
    ctx: &Ctx,
    poly: &mut Poly,
    i: usize,
    j: usize,
    excl: &[usize],
    bound2: &mut f64,
) -> Result<(), VoronoiError> {
    st(0);
    if j == i || (!excl.is_empty() && excl.binary_search(&j).is_ok()) {
        return Ok(());
    }
    let r = sub(ctx.sites[j], ctx.sites[i]);
    let d2 = dot(r, r);
    if d2 < ctx.min_sep2 {
        return Err(VoronoiError::DuplicateSite {
            first: i.min(j),
            second: i.max(j),
        });
    }
    if d2 > *bound2 {
        return Ok(());
    }
    // Upper bound of r · x over the cell's bounding box.
    let mut ub = 0.0;
    for k in 0..3 {
        ub += (r[k] * poly.lo[k]).max(r[k] * poly.hi[k]);
    }
    let c = 0.5 * d2;
    if ub <= c {
        return Ok(());
    }
    let t = ctx.tol * d2.sqrt();
    for scale in RETRY_SCALES {
        let t0 = unsafe { std::arch::x86_64::_rdtsc() };
        let res = poly.cut(r, c, t * scale, j);
        let t1 = unsafe { std::arch::x86_64::_rdtsc() };
        STATS[if matches!(res, Ok(true)) {3} else {1}].fetch_add((t1 - t0) as usize, std::sync::atomic::Ordering::Relaxed);
        match res {
            Ok(true) => {
                st(2);
                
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

/// Removes every face `i → j` that has no face `j → i`, by rebuilding `i` without `j`.
fn symmetrize(
    ctx: &Ctx,
    poly: &mut Poly,
    cells: &mut [VoronoiCell],
) -> Result<(), VoronoiError> {
    let mut slot = vec![u32::MAX; ctx.sites.len()];
    for (c, cell) in cells.iter().enumerate() {
        slot[cell.site] = c as u32;
    }
    let mut excl: Vec<Vec<usize>> = vec![Vec::new(); cells.len()];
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
        let mut touched: Vec<usize> = Vec::new();
        for &(c, j) in &lonely {
            excl[c].push(j);
            touched.push(c);
        }
        touched.dedup();
        for &c in &touched {
            excl[c].sort_unstable();
            excl[c].dedup();
            cells[c] = build_cell(ctx, poly, cells[c].site, &excl[c])?;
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
/// Plan entry of a face that a cut removes.
const REMOVE: u32 = u32::MAX;

/// A convex polyhedron in coordinates relative to its site: corner slots, and faces as
/// corner cycles (counter-clockwise from outside) with a neighbour label each.
///
/// A cut rebuilds only the faces that hold an outside corner. Freed corner slots are
/// parked at the origin (the site, strictly inside every cutting plane, so never
/// outside) and reused for new corners; faces live in a pool of vectors, the first `nf`
/// of them in use.
#[derive(Default)]
struct Poly {
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    /// Squared distance of each corner from the site.
    n2: Vec<f64>,
    free: Vec<u32>,
    faces: Vec<Vec<u32>>,
    labels: Vec<usize>,
    nf: usize,
    /// Largest squared corner distance from the site.
    r2: f64,
    /// Bounding box of the corners (and of the origin).
    lo: [f64; 3],
    hi: [f64; 3],
    s: Scratch,
}

/// Buffers reused by every cut.
#[derive(Default)]
struct Scratch {
    d: Vec<f64>,
    cls: Vec<u8>,
    outs: Vec<u32>,
    /// Slots given to new corners by the cut under way.
    taken: Vec<u32>,
    /// Cut edges: (inside corner, outside corner, new corner).
    edges: Vec<(u32, u32, u32)>,
    /// Directed edges of the new face.
    segs: Vec<(u32, u32)>,
    ring: Vec<u32>,
    /// (face, index into `stage` or `REMOVE`) for every face the cut changes.
    plan: Vec<(u32, u32)>,
    stage: Vec<Vec<u32>>,
    mark: Vec<u32>,
}

/// Corner slots and their squared distances, borrowed apart from the faces.
struct Corners<'a> {
    xs: &'a mut Vec<f64>,
    ys: &'a mut Vec<f64>,
    zs: &'a mut Vec<f64>,
    n2: &'a mut Vec<f64>,
    free: &'a mut Vec<u32>,
}

impl Corners<'_> {
    fn set(&mut self, k: usize, p: [f64; 3]) {
        self.xs[k] = p[0];
        self.ys[k] = p[1];
        self.zs[k] = p[2];
        self.n2[k] = dot(p, p);
    }

    fn get(&self, k: usize) -> [f64; 3] {
        [self.xs[k], self.ys[k], self.zs[k]]
    }

    fn alloc(&mut self, p: [f64; 3]) -> u32 {
        match self.free.pop() {
            Some(k) => {
                self.set(k as usize, p);
                k
            }
            None => {
                self.xs.push(p[0]);
                self.ys.push(p[1]);
                self.zs.push(p[2]);
                self.n2.push(dot(p, p));
                (self.xs.len() - 1) as u32
            }
        }
    }

    fn release(&mut self, k: u32) {
        self.set(k as usize, [0.0; 3]);
        self.free.push(k);
    }
}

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

impl Poly {
    fn reset_box(&mut self, lo: [f64; 3], hi: [f64; 3]) {
        self.xs.clear();
        self.ys.clear();
        self.zs.clear();
        self.n2.clear();
        self.free.clear();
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
        const FACES: [[u32; 4]; 6] = [
            [0, 4, 6, 2],
            [1, 3, 7, 5],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 2, 3, 1],
            [4, 5, 7, 6],
        ];
        while self.faces.len() < FACES.len() {
            self.faces.push(Vec::new());
            self.labels.push(WALL);
        }
        for (f, corners) in FACES.iter().enumerate() {
            self.faces[f].clear();
            self.faces[f].extend_from_slice(corners);
            self.labels[f] = WALL;
        }
        self.nf = FACES.len();
        self.update_bounds();
    }

    fn update_bounds(&mut self) {
        self.r2 = self.n2.iter().fold(0.0, |m, &v| fmax(m, v));
        for (k, c) in [&self.xs, &self.ys, &self.zs].into_iter().enumerate() {
            let (lo, hi) = c
                .iter()
                .fold((0.0f64, 0.0f64), |(lo, hi), &v| (fmin(lo, v), fmax(hi, v)));
            self.lo[k] = lo;
            self.hi[k] = hi;
        }
    }

    /// Squared distance beyond which a site's bisector cannot cut the cell.
    fn bound2(&self, tol: f64) -> f64 {
        let b = 2.0 * self.r2.sqrt() + 4.0 * tol;
        b * b
    }

    /// Keeps the part with `n · x <= c` (corners within `tol` of the plane count as on it);
    /// the new face gets `label`. `Ok(false)`: nothing was outside. `Err`: the classes do
    /// not give one closed cell; the polyhedron is left unchanged.
    fn cut(&mut self, n: [f64; 3], c: f64, tol: f64, label: usize) -> Result<bool, ()> {
        let Poly {
            xs,
            ys,
            zs,
            n2,
            free,
            faces,
            labels,
            nf,
            s,
            ..
        } = self;
        s.d.clear();
        s.d.extend(
            xs.iter()
                .zip(ys.iter())
                .zip(zs.iter())
                .map(|((x, y), z)| n[0] * x + n[1] * y + n[2] * z - c),
        );
        let top = s.d.iter().fold(f64::NEG_INFINITY, |m, &v| fmax(m, v));
        if !(top > tol) {
            return Ok(false);
        }
        s.cls.clear();
        s.cls
            .extend(s.d.iter().map(|&v| ((v > tol) as u8) * OUT + (v >= -tol && v <= tol) as u8 * ON));
        s.outs.clear();
        let (mut nin, mut non) = (0usize, 0usize);
        for (v, &k) in s.cls.iter().enumerate() {
            match k {
                IN => nin += 1,
                ON => non += 1,
                _ => s.outs.push(v as u32),
            }
        }
        if nin == 0 {
            return Err(());
        }
        let mut tt = unsafe { std::arch::x86_64::_rdtsc() };
        let mut corners = Corners {
            xs,
            ys,
            zs,
            n2,
            free,
        };
        s.taken.clear();
        s.edges.clear();
        s.segs.clear();
        s.plan.clear();
        let mut staged = 0usize;
        let mut ok = true;
        for (f, vs) in faces[..*nf].iter().enumerate() {
            let mut seen = 0u8;
            for &v in vs {
                seen |= 1 << s.cls[v as usize];
            }
            let (has_in, has_out) = (seen & (1 << IN) != 0, seen & (1 << OUT) != 0);
            if has_in && !has_out {
                continue;
            }
            let m = vs.len();
            if !has_in {
                // The face goes; its edges lying on the plane border the new face.
                let mut a = vs[m - 1] as usize;
                for &b in vs {
                    let b = b as usize;
                    if s.cls[a] == ON && s.cls[b] == ON {
                        s.segs.push((a as u32, b as u32));
                    }
                    a = b;
                }
                s.plan.push((f as u32, REMOVE));
                continue;
            }
            let Some(start) = vs.iter().position(|&v| s.cls[v as usize] != OUT) else {
                ok = false;
                break;
            };
            if s.stage.len() == staged {
                s.stage.push(Vec::new());
            }
            let mut out = std::mem::take(&mut s.stage[staged]);
            out.clear();
            let mut entry = u32::MAX;
            let mut ia = start;
            for _ in 0..m {
                let ib = if ia + 1 == m { 0 } else { ia + 1 };
                let (a, b) = (vs[ia], vs[ib]);
                ia = ib;
                let (ca, cb) = (s.cls[a as usize], s.cls[b as usize]);
                if ca != OUT {
                    out.push(a);
                    if cb == OUT {
                        entry = if ca == IN {
                            let x = split_edge(s, &mut corners, a, b);
                            out.push(x);
                            x
                        } else {
                            a
                        };
                    }
                } else if cb != OUT {
                    let exit = if cb == IN {
                        let x = split_edge(s, &mut corners, b, a);
                        out.push(x);
                        x
                    } else {
                        b
                    };
                    s.segs.push((exit, entry));
                }
            }
            let short = out.len() < 3;
            s.stage[staged] = out;
            if short {
                ok = false;
                break;
            }
            s.plan.push((f as u32, staged as u32));
            staged += 1;
        }
        ph(4, &mut tt);
        STATS[7].fetch_add(s.plan.len(), std::sync::atomic::Ordering::Relaxed);
        STATS[6].fetch_add(s.taken.len(), std::sync::atomic::Ordering::Relaxed);
        STATS[9].fetch_add(faces[..*nf].iter().map(|f| f.len()).sum::<usize>(), std::sync::atomic::Ordering::Relaxed);
        let closed = ok && close_face(&mut s.segs, &mut s.ring);
        ph(5, &mut tt);
        if !closed {
            // Roll back: the new corners go back to the free slots.
            for &t in s.taken.iter().rev() {
                corners.release(t);
            }
            return Err(());
        }
        // Commit.
        for &(f, st) in &s.plan {
            if st != REMOVE {
                std::mem::swap(&mut faces[f as usize], &mut s.stage[st as usize]);
            }
        }
        for &(f, st) in s.plan.iter().rev() {
            if st == REMOVE {
                *nf -= 1;
                faces.swap(f as usize, *nf);
                labels.swap(f as usize, *nf);
            }
        }
        if faces.len() == *nf {
            faces.push(Vec::new());
            labels.push(WALL);
        }
        faces[*nf].clear();
        faces[*nf].extend_from_slice(&s.ring);
        labels[*nf] = label;
        *nf += 1;
        for &o in &s.outs {
            corners.release(o);
        }
        
        if non > 0 {
            // A corner on the plane whose faces all went is dropped.
            s.mark.clear();
            s.mark.resize(corners.xs.len(), 0);
            for vs in &faces[..*nf] {
                for &v in vs {
                    s.mark[v as usize] = 1;
                }
            }
            for v in 0..s.cls.len() {
                if s.cls[v] == ON && s.mark[v] == 0 {
                    corners.release(v as u32);
                }
            }
        }
        
        self.update_bounds();
        ph(8, &mut tt);
        Ok(true)
    }

    /// The cell in absolute coordinates, or `None` when its counts break Euler's formula.
    fn to_cell(&mut self, site: usize, s: [f64; 3]) -> Option<VoronoiCell> {
        let live = &self.faces[..self.nf];
        let mark = &mut self.s.mark;
        mark.clear();
        mark.resize(self.xs.len(), u32::MAX);
        let mut vertices = Vec::with_capacity(self.xs.len());
        let mut half_edges = 0usize;
        let mut faces = Vec::with_capacity(live.len());
        for vs in live {
            half_edges += vs.len();
            let mut face = Vec::with_capacity(vs.len());
            for &v in vs {
                let v = v as usize;
                let slot = mark.get_mut(v)?;
                if *slot == u32::MAX {
                    *slot = vertices.len() as u32;
                    vertices.push([
                        *self.xs.get(v)? + s[0],
                        *self.ys.get(v)? + s[1],
                        *self.zs.get(v)? + s[2],
                    ]);
                }
                face.push(*slot);
            }
            faces.push(face);
        }
        if half_edges % 2 != 0 || vertices.len() + faces.len() != half_edges / 2 + 2 {
            return None;
        }
        Some(VoronoiCell {
            site,
            vertices,
            faces,
            neighbors: self.labels[..self.nf]
                .iter()
                .map(|&l| if l == WALL { None } else { Some(l) })
                .collect(),
        })
    }
}

/// The new corner on the edge from inside corner `a` to outside corner `b`, made once.
fn split_edge(s: &mut Scratch, corners: &mut Corners, a: u32, b: u32) -> u32 {
    if let Some(&(_, _, k)) = s.edges.iter().find(|e| e.0 == a && e.1 == b) {
        return k;
    }
    let (pa, pb) = (corners.get(a as usize), corners.get(b as usize));
    let t = s.d[a as usize] / (s.d[a as usize] - s.d[b as usize]);
    let k = corners.alloc([
        pa[0] + t * (pb[0] - pa[0]),
        pa[1] + t * (pb[1] - pa[1]),
        pa[2] + t * (pb[2] - pa[2]),
    ]);
    s.taken.push(k);
    s.edges.push((a, b, k));
    k
}

/// Chains the directed edges `segs` into one simple loop in `ring`; `false` when they
/// do not form exactly one (after cancelling opposite pairs).
fn close_face(segs: &mut Vec<(u32, u32)>, ring: &mut Vec<u32>) -> bool {
    let mut k = 0;
    while k < segs.len() {
        let (a, b) = segs[k];
        if a == b {
            return false;
        }
        if let Some(m) = segs.iter().position(|&(x, y)| x == b && y == a) {
            let (hi, lo) = if m > k { (m, k) } else { (k, m) };
            segs.swap_remove(hi);
            segs.swap_remove(lo);
            continue;
        }
        k += 1;
    }
    let n = segs.len();
    if n < 3 {
        return false;
    }
    for x in 0..n {
        for y in x + 1..n {
            if segs[x].0 == segs[y].0 {
                return false;
            }
        }
    }
    ring.clear();
    let first = segs[0].0;
    let mut cur = segs[0].1;
    ring.push(first);
    for _ in 1..n {
        if cur == first {
            return false;
        }
        match segs.iter().find(|s| s.0 == cur) {
            Some(&(_, next)) => {
                ring.push(cur);
                cur = next;
            }
            None => return false,
        }
    }
    cur == first
}
