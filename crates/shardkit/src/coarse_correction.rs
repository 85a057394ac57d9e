//! The coarse half of the stress solver's two-level preconditioner: nodes grouped into
//! aggregates that move as rigid bodies, and the bond system solved exactly on them.
//!
//! Block-Jacobi smooths the error near each node but leaves the smooth error of a whole
//! wall bending, which conjugate gradients then take many iterations to remove. A coarse
//! space of rigid aggregates captures exactly that error (smoothed-aggregation
//! multigrid's rigid-body modes: Vaněk, Mandel and Brezina, "Algebraic multigrid by
//! smoothed aggregation for second and fourth order elliptic problems", Computing 56,
//! 1996). The preconditioner is additive, `M⁻¹ = D⁻¹ + P·K_c⁻¹·Pᵀ` (symmetric positive
//! definite, as conjugate gradients need), where `P` moves each node with its aggregate's
//! velocity and spin and `K_c = Pᵀ·K·P`.
//!
//! `K_c` is itself a bond system: a bond between nodes of aggregates `A` and `C` couples
//! `A` and `C` as the bond would, with its lever arms measured from the aggregates'
//! centres, and a bond inside one aggregate adds nothing (a rigid motion does not stretch
//! it). So `K_c` is assembled from the same 6×6 blocks as the nodes' own, and factored
//! densely (aggregates hold about 64 nodes, so a 1,000-node structure gives a system of
//! about 160 unknowns).

use crate::cholesky;
use crate::plane::cross;

/// Aggregates of about `2·√n` nodes for `n` nodes, within these bounds: a 1,000-node
/// structure gets about 16 aggregates of 64, an 80-node wall about 5 of 18 (a smaller
/// coarse system, solved exactly, costs little beside the bonds' pass).
const NODES_PER_AGGREGATE: (f64, f64) = (8.0, 64.0);
/// Fewer bonded nodes than this take no coarse space: block-Jacobi alone converges fast.
const MIN_NODES: usize = 16;

/// Nodes per aggregate for `count` bonded nodes.
fn nodes_per_aggregate(count: usize) -> f64 {
    let (lo, hi) = NODES_PER_AGGREGATE;
    (2.0 * (count as f64).sqrt()).clamp(lo, hi)
}
/// Added to the coarse diagonal, as a share of its largest entry, so that a free island
/// (whose rigid motions the bonds do not resist) still factors.
const REGULARISATION: f64 = 1e-9;

/// A bond as the coarse space sees it: its nodes, its centroid over the length scale,
/// and its weight in the solve.
pub(crate) struct CoarseBond {
    pub nodes: [u32; 2],
    pub centroid: [f64; 3],
    pub weight: f64,
}

/// Rigid aggregates of the bonded nodes and the factored coarse system.
#[derive(Clone, Debug, Default)]
pub(crate) struct CoarseSpace {
    /// Each node's aggregate (`u32::MAX` for a node with no bond).
    aggregate: Vec<u32>,
    /// Each node's centroid less its aggregate's centre, over the length scale.
    offset: Vec<[f64; 3]>,
    /// Unknowns: six per aggregate.
    dim: usize,
    /// The lower Cholesky factor of `K_c`, row by row, `dim × dim`.
    factor: Vec<f64>,
    /// Scratch: the restricted residual.
    coarse: Vec<f64>,
}

impl CoarseSpace {
    /// The coarse space of nodes at `centroids` (over the length scale), those with
    /// `bonded` set taking part, coupled by `bonds` (whose second node may be the world,
    /// `u32::MAX`). `None` when there are too few nodes for two levels to pay.
    pub fn build(
        centroids: &[[f64; 3]],
        bonded: &[bool],
        bonds: &[CoarseBond],
    ) -> Option<CoarseSpace> {
        let count = bonded.iter().filter(|&&b| b).count();
        if count < MIN_NODES {
            return None;
        }
        let (aggregate, centres) = aggregates(centroids, bonded, count);
        let offset = centroids
            .iter()
            .zip(&aggregate)
            .map(|(p, &a)| match centres.get(a as usize) {
                Some(c) => [p[0] - c[0], p[1] - c[1], p[2] - c[2]],
                None => [0.0; 3],
            })
            .collect();
        let dim = 6 * centres.len();
        let mut k = vec![0.0; dim * dim];
        for bond in bonds {
            assemble(&mut k, dim, bond, &aggregate, &centres);
        }
        let mut factor = k;
        if !cholesky::factor(&mut factor, dim, REGULARISATION, 0.0) {
            return None;
        }
        Some(CoarseSpace {
            aggregate,
            offset,
            dim,
            factor,
            coarse: vec![0.0; dim],
        })
    }

    /// `z += P·K_c⁻¹·Pᵀ·r`.
    pub fn add_correction(&mut self, r: &[[f64; 6]], z: &mut [[f64; 6]]) {
        let c = &mut self.coarse;
        c.iter_mut().for_each(|v| *v = 0.0);
        for ((ri, &a), d) in r.iter().zip(&self.aggregate).zip(&self.offset) {
            if a == u32::MAX {
                continue;
            }
            // Pᵀ: the node's force, and its torque plus the force's about the centre.
            let base = 6 * a as usize;
            let t = cross(*d, [ri[0], ri[1], ri[2]]);
            for k in 0..3 {
                c[base + k] += ri[k];
                c[base + 3 + k] += ri[3 + k] + t[k];
            }
        }
        cholesky::solve(&self.factor, self.dim, c);
        for ((zi, &a), d) in z.iter_mut().zip(&self.aggregate).zip(&self.offset) {
            if a == u32::MAX {
                continue;
            }
            // P: the aggregate's velocity at the node, and its spin.
            let base = 6 * a as usize;
            let w = [c[base + 3], c[base + 4], c[base + 5]];
            let v = cross(w, *d);
            for k in 0..3 {
                zi[k] += c[base + k] + v[k];
                zi[3 + k] += w[k];
            }
        }
    }
}

/// Groups the bonded nodes into cells of a grid over their bounds, about
/// [`nodes_per_aggregate`] a cell; returns each node's aggregate and the aggregates' centres
/// (the mean of their nodes).
fn aggregates(centroids: &[[f64; 3]], bonded: &[bool], count: usize) -> (Vec<u32>, Vec<[f64; 3]>) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (p, _) in centroids.iter().zip(bonded).filter(|(_, &b)| b) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let extent: [f64; 3] = std::array::from_fn(|k| hi[k] - lo[k]);
    let longest = extent
        .iter()
        .copied()
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    // Thin axes count as a tenth of the longest, so a wall gets square cells.
    let volume: f64 = extent.iter().map(|e| e.max(0.1 * longest)).product();
    let side = (volume * nodes_per_aggregate(count) / count as f64).cbrt();
    let cells: [usize; 3] =
        std::array::from_fn(|k| ((extent[k] / side).floor() as usize + 1).min(1 << 10));
    let mut cell_id = vec![u32::MAX; cells[0] * cells[1] * cells[2]];
    let mut aggregate = vec![u32::MAX; centroids.len()];
    let mut sums: Vec<([f64; 3], usize)> = Vec::new();
    for (i, p) in centroids.iter().enumerate() {
        if !bonded[i] {
            continue;
        }
        let c: [usize; 3] =
            std::array::from_fn(|k| (((p[k] - lo[k]) / side) as usize).min(cells[k] - 1));
        let slot = &mut cell_id[(c[2] * cells[1] + c[1]) * cells[0] + c[0]];
        if *slot == u32::MAX {
            *slot = sums.len() as u32;
            sums.push(([0.0; 3], 0));
        }
        aggregate[i] = *slot;
        let s = &mut sums[*slot as usize];
        for k in 0..3 {
            s.0[k] += p[k];
        }
        s.1 += 1;
    }
    let centres = sums
        .into_iter()
        .map(|(s, n)| s.map(|v| v / n as f64))
        .collect();
    (aggregate, centres)
}

/// Adds one bond's coupling of its nodes' aggregates to `K_c`: `H_Aᵀ·H_A` on `A`'s block,
/// `-H_Aᵀ·H_C` and its transpose between them and `H_Cᵀ·H_C` on `C`'s, where `H_X` maps
/// aggregate `X`'s motion to the bond's relative motion, `[[I, -[s]×], [0, I]]` with
/// `s` the bond's lever from `X`'s centre.
fn assemble(k: &mut [f64], dim: usize, bond: &CoarseBond, aggregate: &[u32], centres: &[[f64; 3]]) {
    let [a, c] = bond.nodes;
    let ga = aggregate[a as usize];
    let gc = if c == u32::MAX {
        u32::MAX
    } else {
        aggregate[c as usize]
    };
    if ga == gc {
        return;
    }
    let lever = |g: u32| {
        let o = centres[g as usize];
        [
            bond.centroid[0] - o[0],
            bond.centroid[1] - o[1],
            bond.centroid[2] - o[2],
        ]
    };
    let sa = lever(ga);
    let w = bond.weight;
    add_block(k, dim, ga, ga, &h_t_h(sa, sa), w);
    if gc != u32::MAX {
        let sc = lever(gc);
        add_block(k, dim, gc, gc, &h_t_h(sc, sc), w);
        add_block(k, dim, ga, gc, &h_t_h(sa, sc), -w);
        add_block(k, dim, gc, ga, &h_t_h(sc, sa), -w);
    }
}

/// `H(s)ᵀ·H(t)` for `H(s) = [[I, -[s]×], [0, I]]`: `[[I, -[t]×], [[s]×, I - [s]×[t]×]]`.
fn h_t_h(s: [f64; 3], t: [f64; 3]) -> [[f64; 6]; 6] {
    let x = |v: [f64; 3]| [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    let (sx, tx) = (x(s), x(t));
    let mut m = [[0.0; 6]; 6];
    for i in 0..3 {
        m[i][i] = 1.0;
        m[3 + i][3 + i] = 1.0;
        for j in 0..3 {
            m[i][3 + j] = -tx[i][j];
            m[3 + i][j] = sx[i][j];
            let st: f64 = (0..3).map(|l| sx[i][l] * tx[l][j]).sum();
            m[3 + i][3 + j] -= st;
        }
    }
    m
}

fn add_block(k: &mut [f64], dim: usize, row: u32, col: u32, block: &[[f64; 6]; 6], sign: f64) {
    let (r0, c0) = (6 * row as usize, 6 * col as usize);
    for (i, line) in block.iter().enumerate() {
        for (j, v) in line.iter().enumerate() {
            k[(r0 + i) * dim + c0 + j] += sign * v;
        }
    }
}
