//! Breaking a closed mesh into the parts that lie in the 3D Voronoi cells of a set of
//! sites, with a cap on every cell face the mesh reaches.
//!
//! The cells come from [`crate::voronoi_cells`] (voro++'s method: C. H. Rycroft, Chaos 19,
//! 041111, 2009). A fragment is the mesh clipped by the bisector planes of its cell's
//! faces, each an exact plane cut ([`crate::plane_split`]), so every fragment is closed by
//! construction, and the two cells beside a face clip by the very same [`Plane`], one
//! keeping each side: they meet without overlap.
//!
//! # Not O(cells × triangles)
//! Clipping every cell from the whole mesh would cost a pass over every triangle per cell
//! face. Instead each cell first gets a box that holds its fragment: the boxes of the mesh
//! triangles that can reach the cell (a triangle whose corners share their nearest site
//! lies in that cell, since cells are convex; others go to every site close enough to
//! their corners to matter, see `reach_boxes`) and of its corners inside the mesh.
//! The cells are then split into a kd-tree of groups: a node sorts its cells along the
//! axis where their boxes' centres spread most, halves them, and gives each half the part
//! of its piece inside the half's box, widened by a margin of `1e-3` of the mesh's size
//! (so that a trimming cut's cap lies wholly outside every cell of the half, and the
//! cells' faces cut it away); only box sides that trim a tenth or more are cut. A group of
//! one cell clips its piece by its faces, nearest first. A face plane is skipped, exactly,
//! when the piece's bounding box lies on one side of it.
//!
//! This costs about a dozen plane cuts per cell, on pieces a few times the fragment's
//! size; the cost is dominated by those cuts' fixed work (a cap triangulated each time).
//! Clipping only the triangles that cross cell faces, with one cap per Voronoi face
//! shared by its two cells, would do less.
//!
//! # Self-intersecting input
//! A cut through a place where the surface passes through itself fails
//! ([`CutError::SelfIntersecting`]), as does one that passes within `f32` resolution of
//! too many points ([`CutError::Unrepresentable`], [`CutError::DegenerateCap`]). A slab plane that meets one is moved outward (doubling its margin, up to 128 times); a cell
//! face's plane is moved along its normal for both of its cells (by at most `8e-4` of the
//! mesh's size: less than the margin, so the slabs still hold their cells) and the fracture
//! is made again, up to four times.
//!
//! # Determinism and threads
//! The tree and each clip depend only on the input, so with the crate's `parallel` feature
//! the subtrees are done on several threads with the same output, bit for bit.

use crate::fragment::{FractureError, Fragment, Lineage, SplitMix64};
use crate::islands::into_solids;
use crate::math;
use crate::mesh::{FastMap, Mesh};
use crate::plane::Plane;
use crate::plane_split::{plane_split, CapOptions, CutError, CutOptions};
use crate::point_in_mesh::PointInMesh;
use crate::predicates::Sign;
use crate::solid::Solid;
use crate::voronoi_cells::voronoi_cells;
use std::borrow::Cow;

/// Where the Voronoi sites are.
#[derive(Clone, Debug, PartialEq)]
pub enum Sites {
    /// `count` sites spread uniformly inside the mesh.
    Uniform {
        /// How many sites.
        count: usize,
    },
    /// `count` sites inside the mesh and within `radius` of `point`, denser near it: at a
    /// distance `radius · u^((1 + falloff) / 3)` for `u` uniform in [0, 1), so `falloff`
    /// 0 spreads them uniformly in the ball and larger values cluster them at the point.
    Radial {
        /// How many sites.
        count: usize,
        /// The impact point.
        point: [f64; 3],
        /// The radius of the ball the sites lie in.
        radius: f64,
        /// How strongly the sites cluster at the point (0 or more).
        falloff: f64,
    },
    /// Sites given by the caller, inside the mesh or not: a cell that misses the mesh gives
    /// no fragment.
    Given(Vec<[f64; 3]>),
}

/// Options of [`fracture_voronoi`].
#[derive(Clone, Debug, PartialEq)]
pub struct VoronoiOptions {
    /// Where the sites are.
    pub sites: Sites,
    /// Seed of the random sites: the same mesh, options and seed give the same fragments.
    pub seed: u64,
    /// How the inside faces are made.
    pub caps: CapOptions,
    /// Clip on several threads, when the crate's `parallel` feature is on (it is ignored
    /// otherwise). The result is the same either way.
    pub parallel: bool,
}

impl Default for VoronoiOptions {
    fn default() -> Self {
        VoronoiOptions {
            sites: Sites::Uniform { count: 8 },
            seed: 0,
            caps: CapOptions::default(),
            parallel: true,
        }
    }
}

/// Random draws per site asked before giving up on sites that keep falling outside.
const DRAWS_PER_SITE: usize = 256;
/// Slab margin, in sizes of the mesh's bounding box.
const MARGIN: f64 = 1e-3;
/// Step of a face plane's moves, in sizes of the mesh's bounding box.
const NUDGE: f64 = 2e-4;
/// Fracture attempts with moved face planes.
const MAX_NUDGES: usize = 4;

/// The sites of `sites` for `mesh`, drawn with `seed`. Random sites are drawn inside the
/// mesh (exactly, by [`PointInMesh`]); when fewer than asked fall inside after
/// 256 draws per site, the sites found are returned.
///
/// # Errors
/// [`FractureError::InvalidOptions`] for zero sites, a non-finite or negative radius or
/// falloff, or a non-finite point or site.
pub fn voronoi_sites(
    mesh: &Mesh,
    sites: &Sites,
    seed: u64,
) -> Result<Vec<[f64; 3]>, FractureError> {
    draw_sites(mesh, sites, seed, &PointInMesh::new(mesh))
}

/// [`voronoi_sites`] with the mesh's point-in-mesh test built already.
fn draw_sites(
    mesh: &Mesh,
    sites: &Sites,
    seed: u64,
    inside: &PointInMesh,
) -> Result<Vec<[f64; 3]>, FractureError> {
    match sites {
        Sites::Given(given) => {
            if given.iter().flatten().any(|c| !c.is_finite()) {
                return Err(FractureError::InvalidOptions("a site is not finite"));
            }
            Ok(given.clone())
        }
        Sites::Uniform { count } => {
            if *count == 0 {
                return Err(FractureError::InvalidOptions(
                    "the site count must be at least 1",
                ));
            }
            let (lo, hi) = mesh.bounds();
            let mut rng = SplitMix64::new(seed, 0x5173);
            Ok(draw(*count, inside, || {
                [0, 1, 2].map(|k| lo[k] as f64 + (hi[k] as f64 - lo[k] as f64) * rng.unit())
            }))
        }
        Sites::Radial {
            count,
            point,
            radius,
            falloff,
        } => {
            if *count == 0 {
                return Err(FractureError::InvalidOptions(
                    "the site count must be at least 1",
                ));
            }
            if point.iter().any(|c| !c.is_finite()) {
                return Err(FractureError::InvalidOptions(
                    "the impact point is not finite",
                ));
            }
            if !(radius.is_finite() && *radius > 0.0 && falloff.is_finite() && *falloff >= 0.0) {
                return Err(FractureError::InvalidOptions(
                    "the radius must be positive and the falloff non-negative",
                ));
            }
            let mut rng = SplitMix64::new(seed, 0x7ad1);
            let e = (1.0 + falloff) / 3.0;
            Ok(draw(*count, inside, || {
                let d = rng.in_ball([true; 3], true);
                let r = radius * math::powf(rng.unit(), e);
                [0, 1, 2].map(|k| point[k] + d[k] * r)
            }))
        }
    }
}

/// Up to `count` points from `next` that lie inside the mesh.
fn draw(count: usize, inside: &PointInMesh, mut next: impl FnMut() -> [f64; 3]) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(count);
    for _ in 0..count.saturating_mul(DRAWS_PER_SITE) {
        if out.len() == count {
            break;
        }
        let p = next();
        if inside.contains(p) == Some(true) {
            out.push(p);
        }
    }
    out
}

/// Breaks a solid into the parts of it that lie in the Voronoi cells of `options.sites`,
/// each closed by caps on the cell's faces and split into islands, with its mass
/// properties. Fragments come in the order of their sites.
///
/// # Errors
/// [`FractureError::InvalidOptions`] as for [`voronoi_sites`], or when no random site
/// fell inside the mesh; [`FractureError::Voronoi`] when the cells cannot be built (for
/// example two equal sites); [`FractureError::Cut`] when a cut fails, for example on a
/// self-intersecting mesh where moving the planes does not help.
pub fn fracture_voronoi(
    solid: &Solid,
    options: &VoronoiOptions,
) -> Result<Vec<Fragment>, FractureError> {
    voronoi_fragments(solid, options, Lineage::ROOT)
}

/// [`fracture_voronoi`] for fragments of `lineage`.
pub(crate) fn voronoi_fragments(
    solid: &Solid,
    options: &VoronoiOptions,
    lineage: Lineage,
) -> Result<Vec<Fragment>, FractureError> {
    let inside = PointInMesh::new(solid.mesh());
    let sites = draw_sites(solid.mesh(), &options.sites, options.seed, &inside)?;
    if sites.is_empty() {
        return Err(FractureError::InvalidOptions(
            "no site fell inside the mesh",
        ));
    }
    let meshes = voronoi_pieces(solid.mesh(), &sites, inside, options.caps, options.parallel)?;
    if meshes.is_empty() {
        // A mesh a few f32 ulps across: every cell's clip rounds away (issue 7: found by
        // fuzzing). Say so rather than return no fragments at all.
        return Err(FractureError::Cut(CutError::Unrepresentable {
            near: sites[0],
        }));
    }
    lineage.fragments(meshes, options.parallel)
}

/// One cell, as the clipping needs it.
struct Cell {
    /// Bounding box of its corners.
    lo: [f64; 3],
    hi: [f64; 3],
    /// Its faces towards other sites: (the lower site, the higher site), nearest first.
    faces: Vec<(usize, usize)>,
    /// Its own site.
    site: usize,
}

/// Everything a clip needs: the face planes (by site pair) and the cut options.
struct Context<'a> {
    cells: &'a [Cell],
    planes: FastMap<(usize, usize), Plane>,
    cut: CutOptions,
    margin: f64,
    #[cfg_attr(not(feature = "parallel"), allow(dead_code))]
    parallel: bool,
}

/// Why a subtree failed: a cut error, and the face whose plane it was on (if any).
type Failure = (FractureError, Option<(usize, usize)>);

/// The closed pieces of `mesh` in the Voronoi cells of `sites`, by site.
pub(crate) fn voronoi_pieces(
    mesh: &Mesh,
    sites: &[[f64; 3]],
    inside: PointInMesh,
    caps: CapOptions,
    parallel: bool,
) -> Result<Vec<Mesh>, FractureError> {
    let (mlo, mhi) = mesh.bounds();
    let size = (0..3)
        .map(|k| mhi[k] as f64 - mlo[k] as f64)
        .fold(0.0, f64::max);
    // The box holds the mesh and every site, a little enlarged so that no site or vertex
    // lies on a wall.
    let mut lo = mlo.map(|c| c as f64);
    let mut hi = mhi.map(|c| c as f64);
    for s in sites {
        for k in 0..3 {
            lo[k] = lo[k].min(s[k]);
            hi[k] = hi[k].max(s[k]);
        }
    }
    let pad = 0.01 * size.max(f64::MIN_POSITIVE);
    let lo = lo.map(|c| c - pad);
    let hi = hi.map(|c| c + pad);
    let raw = voronoi_cells(sites, (lo, hi)).map_err(FractureError::Voronoi)?;

    let reach = reach_boxes(mesh, sites, &raw, (lo, hi), &inside);
    // Its memory is not needed while clipping.
    drop(inside);
    let mut planes: FastMap<(usize, usize), Plane> = FastMap::default();
    let mut cells = Vec::with_capacity(raw.len());
    for cell in &raw {
        let mut clo = [f64::INFINITY; 3];
        let mut chi = [f64::NEG_INFINITY; 3];
        for v in &cell.vertices {
            for k in 0..3 {
                clo[k] = clo[k].min(v[k]);
                chi[k] = chi[k].max(v[k]);
            }
        }
        let i = cell.site;
        let mut faces: Vec<(f64, (usize, usize))> = Vec::new();
        for j in cell.neighbors.iter().flatten().copied() {
            let pair = (i.min(j), i.max(j));
            let (a, b) = (sites[pair.0], sites[pair.1]);
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            faces.push((d[0] * d[0] + d[1] * d[1] + d[2] * d[2], pair));
            if let std::collections::hash_map::Entry::Vacant(e) = planes.entry(pair) {
                let mid = [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]));
                let plane = Plane::new(mid, d).map_err(|_| {
                    FractureError::InvalidOptions("two sites are too close or too large")
                })?;
                e.insert(plane);
            }
        }
        faces.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        faces.dedup_by_key(|f| f.1);
        // The fragment lies in the cell's box and in the box of what reaches the cell.
        let Some((rlo, rhi)) = reach[i] else {
            continue;
        };
        let clo = [0, 1, 2].map(|k| clo[k].max(rlo[k]));
        let chi = [0, 1, 2].map(|k| chi[k].min(rhi[k]));
        if (0..3).any(|k| clo[k] > chi[k]) {
            continue;
        }
        cells.push(Cell {
            lo: clo,
            hi: chi,
            faces: faces.into_iter().map(|f| f.1).collect(),
            site: i,
        });
    }

    let mut ctx = Context {
        cells: &cells,
        planes,
        cut: CutOptions { caps: Some(caps) },
        margin: MARGIN * size,
        parallel,
    };
    let mut nudged: FastMap<(usize, usize), usize> = FastMap::default();
    loop {
        let mut order: Vec<usize> = (0..cells.len()).collect();
        match solve(Cow::Borrowed(mesh), &mut order, &ctx) {
            Ok(mut pieces) => {
                pieces.sort_by_key(|p| p.0);
                return Ok(pieces.into_iter().flat_map(|p| p.1).collect());
            }
            Err((FractureError::Cut(e), Some(pair)))
                if matches!(
                    e,
                    CutError::SelfIntersecting { .. }
                        | CutError::Unrepresentable { .. }
                        | CutError::DegenerateCap { .. }
                ) =>
            {
                let n = nudged.entry(pair).or_insert(0);
                *n += 1;
                if *n > MAX_NUDGES {
                    return Err(FractureError::Cut(e));
                }
                // Alternate sides, farther each time: +1, −2, +3, −4 steps.
                let step = if *n % 2 == 1 { *n as f64 } else { -(*n as f64) };
                let old = ctx.planes[&pair];
                let nrm = old.normal();
                let o = old.origin();
                let shift = step * NUDGE * size;
                let moved = Plane::new([0, 1, 2].map(|k| o[k] + nrm[k] * shift), nrm)
                    .map_err(|_| FractureError::Cut(e))?;
                ctx.planes.insert(pair, moved);
            }
            Err((e, _)) => return Err(e),
        }
    }
}

/// Sites binned in a uniform grid, for nearest-site and ball queries.
struct SiteGrid<'a> {
    sites: &'a [[f64; 3]],
    lo: [f64; 3],
    inv: [f64; 3],
    dims: [usize; 3],
    /// Sites of each bin: `order[start[b]..start[b + 1]]`.
    start: Vec<u32>,
    order: Vec<u32>,
}

impl<'a> SiteGrid<'a> {
    fn new(sites: &'a [[f64; 3]], (lo, hi): ([f64; 3], [f64; 3])) -> SiteGrid<'a> {
        // About two sites per bin.
        let per_axis = (math::cbrt(sites.len() as f64 / 2.0).ceil() as usize).clamp(1, 64);
        let dims = [per_axis; 3];
        let inv = [0, 1, 2].map(|k| per_axis as f64 / (hi[k] - lo[k]).max(f64::MIN_POSITIVE));
        let mut grid = SiteGrid {
            sites,
            lo,
            inv,
            dims,
            start: Vec::new(),
            order: Vec::new(),
        };
        let bins = dims[0] * dims[1] * dims[2];
        let mut count = vec![0u32; bins + 1];
        let bin_of: Vec<usize> = sites.iter().map(|&s| grid.bin(grid.cell(s))).collect();
        for &b in &bin_of {
            count[b + 1] += 1;
        }
        for b in 0..bins {
            count[b + 1] += count[b];
        }
        let mut fill = count.clone();
        let mut order = vec![0u32; sites.len()];
        for (i, &b) in bin_of.iter().enumerate() {
            order[fill[b] as usize] = i as u32;
            fill[b] += 1;
        }
        grid.start = count;
        grid.order = order;
        grid
    }
    fn cell(&self, p: [f64; 3]) -> [usize; 3] {
        [0, 1, 2]
            .map(|k| (((p[k] - self.lo[k]) * self.inv[k]).max(0.0) as usize).min(self.dims[k] - 1))
    }
    fn bin(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }
    fn bin_sites(&self, c: [usize; 3]) -> &[u32] {
        let b = self.bin(c);
        &self.order[self.start[b] as usize..self.start[b + 1] as usize]
    }
    /// The nearest site to `p` (the lowest index among equals) and its distance.
    fn nearest(&self, p: [f64; 3]) -> (usize, f64) {
        let c = self.cell(p);
        let (mut best, mut best_d2) = (usize::MAX, f64::INFINITY);
        let max_ring = self.dims.iter().copied().max().unwrap_or(1);
        for ring in 0..=max_ring {
            // Everything beyond this ring is at least (ring) bin widths away.
            if ring > 0 {
                let reach = (ring - 1) as f64 / self.inv.iter().cloned().fold(0.0, f64::max);
                if reach * reach > best_d2 {
                    break;
                }
            }
            self.visit_ring(c, ring, |i| {
                let s = self.sites[i];
                let d2 = (0..3).map(|k| (s[k] - p[k]) * (s[k] - p[k])).sum::<f64>();
                if d2 < best_d2 || (d2 == best_d2 && i < best) {
                    best_d2 = d2;
                    best = i;
                }
            });
        }
        (best, best_d2.sqrt())
    }
    /// Calls `f` for every site in a bin at Chebyshev distance `ring` from bin `c`.
    fn visit_ring(&self, c: [usize; 3], ring: usize, mut f: impl FnMut(usize)) {
        let r = ring as isize;
        let range = |k: usize| {
            let a = (c[k] as isize - r).max(0) as usize;
            let b = ((c[k] as isize + r) as usize).min(self.dims[k] - 1);
            a..=b
        };
        for z in range(2) {
            for y in range(1) {
                for x in range(0) {
                    let d = [x, y, z]
                        .iter()
                        .zip(&c)
                        .map(|(&a, &b)| (a as isize - b as isize).unsigned_abs())
                        .max()
                        .unwrap_or(0);
                    if d == ring {
                        for &i in self.bin_sites([x, y, z]) {
                            f(i as usize);
                        }
                    }
                }
            }
        }
    }
    /// Calls `f` for every site within `r` of `p` (and maybe a few more).
    fn ball(&self, p: [f64; 3], r: f64, mut f: impl FnMut(usize)) {
        let a = self.cell([0, 1, 2].map(|k| p[k] - r));
        let b = self.cell([0, 1, 2].map(|k| p[k] + r));
        for z in a[2]..=b[2] {
            for y in a[1]..=b[1] {
                for x in a[0]..=b[0] {
                    for &i in self.bin_sites([x, y, z]) {
                        f(i as usize);
                    }
                }
            }
        }
    }
}

/// For each site, a box holding its fragment (`None` when nothing of the mesh can reach
/// its cell): the boxes of the mesh triangles that may meet the cell and of its corners
/// inside the mesh.
///
/// A triangle whose three corners share their nearest site lies in that site's cell (cells
/// are convex). Otherwise, a point `x` of the triangle in the cell of site `d` has
/// `|x − s_d| ≤ |x − s_a| ≤ e + |a − s_a|` for its corner `a`, nearest site `s_a` and
/// longest edge `e`, so `|a − s_d| ≤ 2e + |a − s_a|`: only sites that close are given the
/// triangle's box. A cap's corners are cell corners, or lie on such triangles.
fn reach_boxes(
    mesh: &Mesh,
    sites: &[[f64; 3]],
    cells: &[crate::voronoi_cells::VoronoiCell],
    bounds: ([f64; 3], [f64; 3]),
    inside: &PointInMesh,
) -> Vec<Option<([f64; 3], [f64; 3])>> {
    let grid = SiteGrid::new(sites, bounds);
    let mut reach: Vec<Option<([f64; 3], [f64; 3])>> = vec![None; sites.len()];
    let grow = |r: &mut Option<([f64; 3], [f64; 3])>, lo: [f64; 3], hi: [f64; 3]| match r {
        Some((a, b)) => {
            for k in 0..3 {
                a[k] = a[k].min(lo[k]);
                b[k] = b[k].max(hi[k]);
            }
        }
        None => *r = Some((lo, hi)),
    };
    // Nearest site of each point.
    let mut near = vec![(u32::MAX, 0.0f64); mesh.point_count()];
    for (p, &pt) in mesh.positions().iter().zip(mesh.point_ids()) {
        let slot = &mut near[pt as usize];
        if slot.0 == u32::MAX {
            let (s, d) = grid.nearest(p.map(|c| c as f64));
            *slot = (s as u32, d);
        }
    }
    let mut touched: Vec<usize> = Vec::new();
    for t in mesh.triangles() {
        let q = t.map(|v| mesh.positions()[v as usize].map(|c| c as f64));
        let n = t.map(|v| near[mesh.point_ids()[v as usize] as usize]);
        let lo = [0, 1, 2].map(|k| q[0][k].min(q[1][k]).min(q[2][k]));
        let hi = [0, 1, 2].map(|k| q[0][k].max(q[1][k]).max(q[2][k]));
        if n[0].0 == n[1].0 && n[1].0 == n[2].0 {
            grow(&mut reach[n[0].0 as usize], lo, hi);
            continue;
        }
        let len =
            |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
        let e = len(q[0], q[1]).max(len(q[1], q[2])).max(len(q[2], q[0]));
        // Rounding of the distances: a relative 1e-9 more.
        let r = (2.0 * e + n[0].1) * (1.0 + 1e-9);
        touched.clear();
        grid.ball(q[0], r, |d| touched.push(d));
        for &d in &touched {
            let s = sites[d];
            if len(q[0], s) <= r {
                grow(&mut reach[d], lo, hi);
            }
        }
    }
    let (mlo, mhi) = mesh.bounds();
    for cell in cells {
        for v in &cell.vertices {
            // Corners outside the mesh are no fragment's; an undecided one counts.
            if (0..3).all(|k| v[k] >= mlo[k] as f64 && v[k] <= mhi[k] as f64)
                && inside.contains(*v) != Some(false)
            {
                grow(&mut reach[cell.site], *v, *v);
            }
        }
    }
    reach
}

/// The pieces of `piece` in the cells `order` (indices into `ctx.cells`), by cell.
fn solve(
    piece: Cow<'_, Mesh>,
    order: &mut [usize],
    ctx: &Context,
) -> Result<Vec<(usize, Vec<Mesh>)>, Failure> {
    if order.len() == 1 {
        let cell = &ctx.cells[order[0]];
        return clip_cell(piece, cell, ctx).map(|m| vec![(cell.site, m)]);
    }
    // Split the cells in two along the axis where their centres spread most.
    let centre = |c: &Cell, k: usize| 0.5 * (c.lo[k] + c.hi[k]);
    let mut axis = 0;
    let mut spread = -1.0;
    for k in 0..3 {
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for &c in order.iter() {
            let x = centre(&ctx.cells[c], k);
            a = a.min(x);
            b = b.max(x);
        }
        if b - a > spread {
            spread = b - a;
            axis = k;
        }
    }
    order.sort_by(|&a, &b| {
        centre(&ctx.cells[a], axis)
            .total_cmp(&centre(&ctx.cells[b], axis))
            .then(a.cmp(&b))
    });
    let (left, right) = order.split_at_mut(order.len() / 2);
    let below = trim(&piece, left, ctx)?;
    let above = trim(&piece, right, ctx)?;
    // A child that keeps its parent's whole piece borrows it; otherwise the parent's
    // piece goes before the children run.
    let keep =
        below.as_ref().is_some_and(|p| p.is_none()) || above.as_ref().is_some_and(|p| p.is_none());
    let parent = if keep { Some(piece) } else { None };
    let run = |p: Option<Option<Mesh>>, o: &mut [usize]| match p {
        Some(Some(p)) => solve(Cow::Owned(p), o, ctx),
        Some(None) => match &parent {
            Some(whole) => solve(Cow::Borrowed(whole), o, ctx),
            None => Ok(Vec::new()),
        },
        None => Ok(Vec::new()),
    };
    #[cfg(feature = "parallel")]
    if ctx.parallel {
        let (a, b) = rayon::join(|| run(below, left), || run(above, right));
        let mut a = a?;
        a.extend(b?);
        return Ok(a);
    }
    let mut a = run(below, left)?;
    a.extend(run(above, right)?);
    Ok(a)
}

/// The part of `piece` in the box of the cells `group` (widened by the margin): cut by
/// the box's sides that lie well inside the piece's own box (by more than a tenth of its
/// extent), so that each cut removes enough to pay for itself. `None` when nothing is
/// left, `Some(None)` when nothing was cut.
fn trim(piece: &Mesh, group: &[usize], ctx: &Context) -> Result<Option<Option<Mesh>>, Failure> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &c in group {
        for k in 0..3 {
            lo[k] = lo[k].min(ctx.cells[c].lo[k]);
            hi[k] = hi[k].max(ctx.cells[c].hi[k]);
        }
    }
    let mut current: Option<Mesh> = None;
    for k in 0..3 {
        for keep_below in [true, false] {
            let p = current.as_ref().unwrap_or(piece);
            let (plo, phi) = p.bounds();
            let (plo, phi) = (plo[k] as f64, phi[k] as f64);
            let at = if keep_below { hi[k] } else { lo[k] };
            let worth = 0.1 * (phi - plo);
            let inside = if keep_below {
                at + ctx.margin < phi - worth
            } else {
                at - ctx.margin > plo + worth
            };
            if !inside {
                continue;
            }
            match slab(p, k, at, keep_below, ctx)? {
                Some(m) => current = Some(m),
                None => return Ok(None),
            }
        }
    }
    Ok(Some(current))
}

/// The part of `piece` below (`keep_below`) the axis plane just beyond `at`, or above the
/// one just before it. A plane that meets a self-intersection is moved farther out.
fn slab(
    piece: &Mesh,
    axis: usize,
    at: f64,
    keep_below: bool,
    ctx: &Context,
) -> Result<Option<Mesh>, Failure> {
    let mut normal = [0.0; 3];
    normal[axis] = 1.0;
    let mut last = None;
    for attempt in 0..8 {
        let offset = ctx.margin * (1u32 << attempt) as f64;
        let mut origin = [0.0; 3];
        origin[axis] = if keep_below { at + offset } else { at - offset };
        let plane = Plane::new(origin, normal).map_err(|_| {
            let e = FractureError::InvalidOptions("the mesh's coordinates are out of range");
            (e, None)
        })?;
        match clip(piece, &plane, keep_below, &ctx.cut) {
            Ok(p) => return Ok(p),
            Err(
                e @ (CutError::SelfIntersecting { .. }
                | CutError::Unrepresentable { .. }
                | CutError::DegenerateCap { .. }),
            ) => last = Some(e),
            Err(e) => return Err((FractureError::Cut(e), None)),
        }
    }
    let e = last.map_or(
        FractureError::InvalidOptions("no slab plane"),
        FractureError::Cut,
    );
    Err((e, None))
}

/// `piece` clipped by the faces of `cell`, split into islands.
fn clip_cell(piece: Cow<'_, Mesh>, cell: &Cell, ctx: &Context) -> Result<Vec<Mesh>, Failure> {
    let mut piece = piece;
    for &pair in &cell.faces {
        let plane = &ctx.planes[&pair];
        // The lower site of the pair lies below its plane.
        let keep_below = cell.site == pair.0;
        match whole_side(&piece, plane) {
            Some(below) if below == keep_below => continue,
            Some(_) => return Ok(Vec::new()),
            None => {}
        }
        let split = plane_split(&piece, plane, &ctx.cut)
            .map_err(|e| (FractureError::Cut(e), Some(pair)))?;
        match if keep_below { split.below } else { split.above } {
            Some(p) => piece = Cow::Owned(p),
            None => return Ok(Vec::new()),
        }
    }
    Ok(into_solids(piece.into_owned()))
}

/// The part of `piece` on one side of `plane`.
fn clip(
    piece: &Mesh,
    plane: &Plane,
    keep_below: bool,
    cut: &CutOptions,
) -> Result<Option<Mesh>, CutError> {
    if let Some(below) = whole_side(piece, plane) {
        return Ok((below == keep_below).then(|| piece.clone()));
    }
    let split = plane_split(piece, plane, cut)?;
    Ok(if keep_below { split.below } else { split.above })
}

/// `Some(true)` when the bounding box of `piece` lies in the closed half-space below
/// `plane` (decided exactly at its corners), `Some(false)` when above, `None` when the
/// plane crosses it.
fn whole_side(piece: &Mesh, plane: &Plane) -> Option<bool> {
    let (lo, hi) = piece.bounds();
    let (mut any_below, mut any_above) = (false, false);
    for c in 0..8 {
        let corner = [0, 1, 2].map(|k| if c >> k & 1 == 0 { lo[k] } else { hi[k] } as f64);
        match plane.side(corner) {
            Sign::Negative => any_below = true,
            Sign::Positive => any_above = true,
            Sign::Zero => {}
        }
    }
    match (any_below, any_above) {
        (true, true) => None,
        (_, false) => Some(true),
        (false, true) => Some(false),
    }
}
