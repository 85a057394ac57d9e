//! Stress in a bonded structure under load, and the bonds it breaks.
//!
//! The formulation is NVIDIA Blast 5's stress solver (Blast SDK,
//! `shared/stress_solver`, and `NvBlastExtStressSolver`): every bond carries one impulse,
//! a force `f` and a torque `τ` that it applies at its centroid to its first node (the
//! second gets `-f` and `-τ`, at its own lever arm). Loads (gravity, contacts,
//! explosions) are forces and torques on the nodes. The bond impulses are those that hold
//! every node still: on the nodes of an anchored island, `A·J = -F` (force and torque
//! balance at every node, `A` the coupling matrix); on a free island, the same after its
//! rigid acceleration (from its total force and torque) is taken out of the loads, since
//! a free island accelerates as one body. Of the many `J` that balance a graph with
//! cycles, the solver takes the least-norm one, `J = Aᵀ·y` with `(A·Aᵀ)·y = -F`, the
//! same solution that Blast's conjugate gradients on the normal equations `AᵀA` reach,
//! with torques measured in units of Blast's length scale (the mean lever arm), so that
//! the norm weighs forces and torques alike. By default ([`StressSettings::area_weighted`])
//! the norm weighs each bond by the inverse of its area times its health, `J = W·Aᵀ·y`
//! with `(A·W·Aᵀ)·y = -F`, as bonds of one stiffness per unit area share a load; Blast's
//! unweighted norm is the same with `W = I`. A break limit per step
//! ([`StressSettings::max_breaks`]) breaks the most overstressed bonds first.
//!
//! `A·Aᵀ` has a 6×6 block per node, so it is solved over the nodes (six unknowns per
//! node, not per bond) by conjugate gradients with each node's diagonal block as
//! preconditioner (Hestenes and Stiefel, "Methods of conjugate gradients for solving
//! linear systems", J. Res. NBS 49(6), 1952), warm-started from the last solve, for at
//! most a fixed number of iterations.
//!
//! A bond's stress is Blast's: its force along the normal over its area is tension
//! (positive) or compression, the rest shear; its torque adds `2/d` of its twist (along
//! the normal) to shear and of its bend to the normal stress, `d` the distance between its
//! nodes' centroids. A bond past a material's elastic limit loses that share of its
//! remaining area (its health) for each limit, `(σ - elastic) / (fatal - elastic)`, so
//! one at the fatal limit breaks at once and a weaker one wears down over steps.
//!
//! Arithmetic is `f64`, in a fixed order: the same inputs give the same bits on every
//! target.

use crate::cholesky;
use crate::coarse_correction::{CoarseBond, CoarseSpace};
use crate::mass_properties::MassProperties;
use crate::plane::{add, cross, dot, norm, scale, sub};
use crate::support_graph::{IslandSplit, SupportGraph, WORLD};
use std::fmt;

/// A fragment as the stress solver sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StressNode {
    /// Centre of mass.
    pub centroid: [f64; 3],
    /// Mass (positive).
    pub mass: f64,
    /// Moment of inertia about the centre of mass, one value for all axes (positive; a
    /// third of the inertia tensor's trace, say).
    pub inertia: f64,
}

impl StressNode {
    /// The node of a fragment with mass properties `mass` (for unit density) made of a
    /// material of `density`: its centre of mass, `density × volume`, and a third of its
    /// inertia tensor's trace.
    pub fn of(mass: &MassProperties, density: f64) -> StressNode {
        let trace = mass.inertia[0][0] + mass.inertia[1][1] + mass.inertia[2][2];
        StressNode {
            centroid: mass.centroid,
            mass: density * mass.volume,
            inertia: density * trace / 3.0,
        }
    }
}

/// The elastic and fatal limits of one kind of stress, in pascals (force over area).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StressLimits {
    /// Past this the bond starts to wear.
    pub elastic: f64,
    /// At this the bond breaks at once; at least `elastic`. Infinite for a bond that never
    /// breaks this way.
    pub fatal: f64,
}

/// What a material withstands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StressMaterial {
    /// Pushing along the bond's normal.
    pub compression: StressLimits,
    /// Pulling along the bond's normal.
    pub tension: StressLimits,
    /// Sliding across it, with no compression across the bond.
    pub shear: StressLimits,
    /// Coulomb friction of the joint: compression `σ` across a bond raises both of its
    /// shear limits by `friction · σ` (Mohr–Coulomb), so that a joint pressed shut (a
    /// wall's bed joint under the wall's weight) resists sliding more than one that hangs
    /// free. 0 (Blast's model): the shear limits are fixed.
    pub friction: f64,
}

impl StressMaterial {
    /// Limits of plain concrete, roughly: 30 MPa in compression, 3 MPa in tension, 4 MPa
    /// in shear, elastic at half of each, no friction.
    pub const CONCRETE: StressMaterial = StressMaterial {
        compression: StressLimits {
            elastic: 15e6,
            fatal: 30e6,
        },
        tension: StressLimits {
            elastic: 1.5e6,
            fatal: 3e6,
        },
        shear: StressLimits {
            elastic: 2e6,
            fatal: 4e6,
        },
        friction: 0.0,
    };
}

/// How hard the solver works.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StressSettings {
    /// Conjugate-gradient iterations per solve, at most.
    pub max_iterations: u32,
    /// A solve stops once the force imbalance is below this share of the loads.
    pub tolerance: f64,
    /// Whether a bond's share of the load grows with its area (times its health): the
    /// impulses that balance the loads with the least `Σ |J_b|² / (area_b · health_b)`,
    /// as bonds of equal stiffness per unit area would share it, so that a sliver bond
    /// does not carry as much as a wide one. Off: the least `Σ |J_b|²`, Blast's
    /// formulation, where every bond carries alike and small ones see large stresses.
    pub area_weighted: bool,
    /// Bonds broken by stress in one step, at most, the most overstressed first (0: no
    /// limit). The others past their fatal limit wait for the next step's solve, in which
    /// the load has moved off the broken ones: a lintel lets go of the wall before the
    /// wall's sides are judged again, as a crack runs.
    pub max_breaks: u32,
    /// Bonds wear and break only on a solve whose residual (the force imbalance left, as
    /// a share of the loads) is at most this: the stresses of a solve cut short by the
    /// iteration budget, as after a split, are wrong by about as much, and would break
    /// bonds that hold. Such a step wears nothing; the next step's solve goes on from it.
    pub wear_residual: f64,
}

impl Default for StressSettings {
    /// 25 iterations, a tolerance of 1e-6, area-weighted, no limit on breaks, wear on
    /// solves within 1e-2 of balance.
    fn default() -> Self {
        StressSettings {
            max_iterations: 25,
            tolerance: 1e-6,
            area_weighted: true,
            max_breaks: 0,
            wear_residual: 1e-2,
        }
    }
}

/// Force and torque (about the node's centroid) on a node during one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NodeLoad {
    /// Force.
    pub force: [f64; 3],
    /// Torque about the node's centroid.
    pub torque: [f64; 3],
}

/// What a bond applies to its first node (its second gets the opposite).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BondImpulse {
    /// Force, at the bond's centroid.
    pub force: [f64; 3],
    /// Torque.
    pub torque: [f64; 3],
}

/// A bond's stress, in pascals; compression and tension are never both positive.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BondStress {
    /// Push along the normal.
    pub compression: f64,
    /// Pull along the normal.
    pub tension: f64,
    /// Slide across the normal.
    pub shear: f64,
}

/// How a solve went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Iterations taken.
    pub iterations: u32,
    /// Force and torque imbalance left, as a share of the loads (0 when there is none).
    pub residual: f64,
}

/// What one step did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StressStep {
    /// The solve.
    pub solve: SolveReport,
    /// Bonds that lost health, by index (broken ones included).
    pub damaged: Vec<u32>,
    /// Bonds that broke, by index.
    pub broken: Vec<u32>,
    /// Islands that split.
    pub splits: Vec<IslandSplit>,
}

/// Why nodes, a material or settings do not make a [`StressSolver`].
#[derive(Clone, Debug, PartialEq)]
pub enum StressError {
    /// Not one node per node of the graph.
    NodeCount {
        /// The graph's nodes.
        expected: usize,
        /// The nodes given.
        found: usize,
    },
    /// A node's mass or inertia is not positive and finite, or its centroid not finite.
    BadNode {
        /// The node.
        node: usize,
    },
    /// A limit is negative or NaN, or a fatal limit is below its elastic limit.
    BadMaterial,
    /// No iteration, or a tolerance that is negative or NaN.
    BadSettings,
    /// Not one load per node, or a load that is not finite or whose force or torque
    /// exceeds [`MAX_LOAD`] (its square would overflow in the solve).
    BadLoads,
}

impl fmt::Display for StressError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StressError::NodeCount { expected, found } => {
                write!(f, "the support graph has {expected} nodes but {found} were given")
            }
            StressError::BadNode { node } => write!(
                f,
                "node {node} has a non-positive or non-finite mass or inertia, or a non-finite centroid"
            ),
            StressError::BadMaterial => write!(
                f,
                "a stress limit or the friction is negative or NaN, or a fatal limit is below its elastic limit"
            ),
            StressError::BadSettings => {
                write!(
                    f,
                    "the solver needs at least one iteration, and a tolerance and a wear residual of 0 or more"
                )
            }
            StressError::BadLoads => {
                write!(
                    f,
                    "loads must be one finite force and torque per node, each at most {MAX_LOAD:e} in size"
                )
            }
        }
    }
}

impl std::error::Error for StressError {}

type Vec6 = [f64; 6];

/// The largest force (N) or torque (N·m) a load may have: the solve squares and sums
/// loads, lever arms and weights, and beyond this could overflow to infinity, which would
/// read as no load at all.
pub const MAX_LOAD: f64 = 1e100;

/// A structure's bonds under load: solves their impulses and stresses each step, wears
/// and breaks them, and keeps the support graph's islands.
#[derive(Clone, Debug)]
pub struct StressSolver {
    graph: SupportGraph,
    nodes: Vec<StressNode>,
    material: StressMaterial,
    settings: StressSettings,
    /// Blast's length scale: the mean lever arm of the bonds' fragment ends.
    length: f64,
    /// Each bond's lever arms (centroid minus node centroid) over `length`; the second is
    /// unused for an anchor.
    levers: Vec<[[f64; 3]; 2]>,
    /// Distance between a bond's nodes' centroids (twice the lever for an anchor).
    spans: Vec<f64>,
    /// The bonds' mean area, the unit of their weights.
    mean_area: f64,
    health: Vec<f64>,
    /// Each bond's `[1 / A, 2 / (span · A)]` for its working area `A = area · health`
    /// (zeros for a broken bond): the factors that turn its impulse into stresses.
    stress_factors: Vec<[f64; 2]>,
    /// The inverse of each node's diagonal block (the preconditioner), row by row; zero
    /// for a node with no bond that holds.
    blocks: Vec<[f64; 36]>,
    /// Whether a node has a bond that holds.
    bonded: Vec<bool>,
    /// The bonds that hold, between fragments and to the world, laid out for the solve.
    links: Vec<Link>,
    anchors: Vec<AnchorLink>,
    /// The coarse half of the preconditioner, for structures large enough.
    coarse: Option<CoarseSpace>,
    /// The nodes of each island with bonds that no bond anchors (their loads' rigid share
    /// is taken out before the solve).
    free_islands: Vec<Vec<u32>>,
    blocks_stale: bool,
    /// The last solution, in node space (the warm start).
    y: Vec<Vec6>,
    impulses: Vec<BondImpulse>,
    stresses: Vec<BondStress>,
    scratch: Scratch,
}

/// A holding bond between two fragments, as the solve reads it.
#[derive(Clone, Copy, Debug)]
struct Link {
    bond: u32,
    nodes: [u32; 2],
    levers: [[f64; 3]; 2],
    weight: f64,
}

/// A holding bond to the world, as the solve reads it.
#[derive(Clone, Copy, Debug)]
struct AnchorLink {
    bond: u32,
    node: u32,
    lever: [f64; 3],
    weight: f64,
}

#[derive(Clone, Debug, Default)]
struct Scratch {
    rhs: Vec<Vec6>,
    /// The norm of the loads as given (before the free islands' rigid acceleration is
    /// taken out): the scale of the residual, so that a free island whose loads nearly
    /// balance (a slab resting on the floor) is not judged by the rounding of its tiny
    /// right-hand side.
    load_norm: f64,
    r: Vec<Vec6>,
    z: Vec<Vec6>,
    p: Vec<Vec6>,
    q: Vec<Vec6>,
}

impl StressSolver {
    /// A solver for the structure `graph` whose fragments are `nodes`, all bonds whole.
    ///
    /// # Errors
    /// [`StressError`] says which input is wrong.
    pub fn new(
        graph: SupportGraph,
        nodes: Vec<StressNode>,
        material: StressMaterial,
        settings: StressSettings,
    ) -> Result<StressSolver, StressError> {
        check_inputs(&graph, &nodes, &material, &settings)?;
        let (length, levers, spans) = levers(&graph, &nodes);
        let areas = graph.bonds().iter().map(|b| b.area);
        let mean_area = match graph.bonds().len() {
            0 => 1.0,
            count => areas.sum::<f64>() / count as f64,
        };
        let n = nodes.len();
        let b = graph.bonds().len();
        let mut solver = StressSolver {
            health: vec![1.0; b],
            stress_factors: vec![[0.0; 2]; b],
            blocks: vec![[0.0; 36]; n],
            bonded: vec![false; n],
            links: Vec::new(),
            anchors: Vec::new(),
            coarse: None,
            free_islands: Vec::new(),
            blocks_stale: true,
            y: vec![[0.0; 6]; n],
            impulses: vec![BondImpulse::default(); b],
            stresses: vec![BondStress::default(); b],
            scratch: Scratch::default(),
            graph,
            nodes,
            material,
            settings,
            length,
            levers,
            spans,
            mean_area,
        };
        for b in 0..b {
            solver.refresh_stress_factors(b);
        }
        Ok(solver)
    }

    /// The support graph, with the bonds that hold and the islands.
    pub fn graph(&self) -> &SupportGraph {
        &self.graph
    }

    /// The nodes.
    pub fn nodes(&self) -> &[StressNode] {
        &self.nodes
    }

    /// Each bond's remaining share of its area: 1 whole, 0 broken.
    pub fn health(&self) -> &[f64] {
        &self.health
    }

    /// Each bond's impulse from the last solve (zero for broken bonds).
    pub fn impulses(&self) -> &[BondImpulse] {
        &self.impulses
    }

    /// Each bond's stress from the last solve (zero for broken bonds).
    pub fn stresses(&self) -> &[BondStress] {
        &self.stresses
    }

    /// The stresses that `impulses` (one per bond, another solver's answer, say) put on
    /// this structure's bonds at their present health.
    ///
    /// # Panics
    /// If there is not one impulse per bond.
    pub fn stresses_of(&self, impulses: &[BondImpulse]) -> Vec<BondStress> {
        assert_eq!(impulses.len(), self.health.len(), "one impulse per bond");
        self.graph
            .bonds()
            .iter()
            .enumerate()
            .map(|(b, bond)| bond_stress(&impulses[b], bond.normal, self.stress_factors[b]))
            .collect()
    }

    /// Solves the bonds' impulses and stresses under `loads` (one per node), without
    /// wearing them.
    ///
    /// # Errors
    /// [`StressError::BadLoads`] when there is not one load per node, each finite and at
    /// most [`MAX_LOAD`].
    pub fn solve(&mut self, loads: &[NodeLoad]) -> Result<SolveReport, StressError> {
        // `!(x <= MAX)` also refuses NaN and infinities.
        let fits = |v: &[f64; 3]| v.iter().all(|x| x.abs() <= MAX_LOAD);
        if loads.len() != self.nodes.len()
            || !loads.iter().all(|l| fits(&l.force) && fits(&l.torque))
        {
            return Err(StressError::BadLoads);
        }
        if self.blocks_stale {
            self.factor_blocks();
        }
        self.right_hand_side(loads);
        let report = self.conjugate_gradients();
        self.bond_impulses();
        Ok(report)
    }

    /// One step: solves under `loads`, wears the bonds past their elastic limits, breaks
    /// those worn through and splits their islands.
    ///
    /// # Errors
    /// [`StressError::BadLoads`] when there is not one load per node, each finite and at
    /// most [`MAX_LOAD`].
    pub fn step(&mut self, loads: &[NodeLoad]) -> Result<StressStep, StressError> {
        let solve = self.solve(loads)?;
        let (damaged, broken) = if solve.residual <= self.settings.wear_residual {
            self.wear()
        } else {
            (Vec::new(), Vec::new())
        };
        let splits = self.break_bonds(&broken);
        Ok(StressStep {
            solve,
            damaged,
            broken,
            splits,
        })
    }

    /// Breaks `bonds` now (an impact, say) and splits their islands.
    pub fn break_bonds(&mut self, bonds: &[u32]) -> Vec<IslandSplit> {
        let bonds: Vec<u32> = bonds
            .iter()
            .copied()
            .filter(|&b| (b as usize) < self.health.len())
            .collect();
        for &b in &bonds {
            self.health[b as usize] = 0.0;
            self.refresh_stress_factors(b as usize);
            self.impulses[b as usize] = BondImpulse::default();
            self.stresses[b as usize] = BondStress::default();
        }
        if !bonds.is_empty() {
            self.blocks_stale = true;
        }
        let splits = self.graph.break_bonds(&bonds);
        // The last solution is no start for the parts of a split island (each part's
        // load now has nowhere else to go): they start from zero.
        if !splits.is_empty() {
            let islands = self.graph.islands();
            let split = |island: u32| {
                splits
                    .iter()
                    .any(|s| s.island == island || s.new_islands.contains(&island))
            };
            for (y, &island) in self.y.iter_mut().zip(islands) {
                if split(island) {
                    *y = [0.0; 6];
                }
            }
        }
        splits
    }

    /// Takes `share` of its full health from each bond of `damage` (an impact near it,
    /// say; shares below 0 or NaN count as 0); a bond left with none breaks. Returns the
    /// bonds broken, by index, and the islands that split.
    pub fn damage_bonds(&mut self, damage: &[(u32, f64)]) -> (Vec<u32>, Vec<IslandSplit>) {
        let mut broken = Vec::new();
        for &(b, share) in damage {
            let Some(health) = self.health.get_mut(b as usize) else {
                continue;
            };
            if *health <= 0.0 || share.is_nan() || share <= 0.0 {
                continue;
            }
            *health -= share;
            if *health <= 0.0 {
                broken.push(b);
            }
            self.refresh_stress_factors(b as usize);
            self.blocks_stale |= self.settings.area_weighted;
        }
        broken.sort_unstable();
        broken.dedup();
        let splits = self.break_bonds(&broken);
        (broken, splits)
    }

    /// Recomputes bond `b`'s stress factors from its area, health and span.
    fn refresh_stress_factors(&mut self, b: usize) {
        let area = self.graph.bonds()[b].area * self.health[b].max(0.0);
        self.stress_factors[b] = if area > 0.0 {
            let per_area = 1.0 / area;
            [per_area, 2.0 * per_area / self.spans[b]]
        } else {
            [0.0; 2]
        };
    }

    /// The holding bonds laid out for the solve, and each node's 6×6 block of `A·Aᵀ`,
    /// inverted.
    fn factor_blocks(&mut self) {
        let mut sums = vec![[0.0f64; 36]; self.nodes.len()];
        self.links.clear();
        self.anchors.clear();
        for (b, bond) in self.graph.bonds().iter().enumerate() {
            if self.health[b] <= 0.0 {
                continue;
            }
            let [a, c] = bond.fragments;
            let [r0, r1] = self.levers[b];
            let weight = self.weight(b);
            add_coupling_block(&mut sums[a as usize], r0, weight);
            if c == WORLD {
                self.anchors.push(AnchorLink {
                    bond: b as u32,
                    node: a,
                    lever: r0,
                    weight,
                });
            } else {
                add_coupling_block(&mut sums[c as usize], r1, weight);
                self.links.push(Link {
                    bond: b as u32,
                    nodes: [a, c],
                    levers: [r0, r1],
                    weight,
                });
            }
        }
        for (i, sum) in sums.iter().enumerate() {
            let inverse = inverse6(sum);
            self.bonded[i] = inverse.is_some();
            self.blocks[i] = inverse.unwrap_or([0.0; 36]);
        }
        self.coarse = self.coarse_space();
        self.free_islands = free_islands(&self.graph);
        self.blocks_stale = false;
    }

    /// Bond `b`'s weight in the solve: its area times its health over the mean area
    /// when area-weighted, else 1.
    fn weight(&self, b: usize) -> f64 {
        if self.settings.area_weighted {
            self.graph.bonds()[b].area * self.health[b] / self.mean_area
        } else {
            1.0
        }
    }

    /// Rigid aggregates of the nodes, coupled by the bonds that hold.
    fn coarse_space(&self) -> Option<CoarseSpace> {
        let inv = 1.0 / self.length;
        let centroids: Vec<[f64; 3]> = self.nodes.iter().map(|n| scale(n.centroid, inv)).collect();
        let bonds: Vec<CoarseBond> = self
            .graph
            .bonds()
            .iter()
            .enumerate()
            .filter(|&(b, _)| self.health[b] > 0.0)
            .map(|(b, bond)| CoarseBond {
                nodes: bond.fragments,
                centroid: scale(bond.centroid, inv),
                weight: self.weight(b),
            })
            .collect();
        // Only anchored islands take part: a free island's rigid motions are the null
        // space of the system, and an aggregate of its nodes would make the coarse matrix
        // singular (its correction blows up in rounding), or tie it to another island.
        let anchored = self.graph.anchored_islands();
        let islands = self.graph.islands();
        let taking_part: Vec<bool> = self
            .bonded
            .iter()
            .zip(islands)
            .map(|(&b, &island)| b && anchored[island as usize])
            .collect();
        let bonds: Vec<CoarseBond> = bonds
            .into_iter()
            .filter(|b| taking_part[b.nodes[0] as usize])
            .collect();
        CoarseSpace::build(&centroids, &taking_part, &bonds)
    }

    /// `-F` per node, torques over the length scale, with each free island's rigid
    /// acceleration taken out.
    fn right_hand_side(&mut self, loads: &[NodeLoad]) {
        let adjusted: std::borrow::Cow<[NodeLoad]> = if self.free_islands.is_empty() {
            std::borrow::Cow::Borrowed(loads)
        } else {
            let mut adjusted = loads.to_vec();
            for island in &self.free_islands {
                take_out_rigid_motion(island, &self.nodes, &mut adjusted);
            }
            std::borrow::Cow::Owned(adjusted)
        };
        let inv = 1.0 / self.length;
        let as_given = |l: &NodeLoad| {
            let t = scale(l.torque, inv);
            dot(l.force, l.force) + dot(t, t)
        };
        self.scratch.load_norm = loads
            .iter()
            .zip(&self.bonded)
            .filter(|(_, &b)| b)
            .map(|(l, _)| as_given(l))
            .sum::<f64>()
            .sqrt();
        self.scratch.rhs.clear();
        self.scratch
            .rhs
            .extend(adjusted.iter().enumerate().map(|(i, l)| {
                if !self.bonded[i] {
                    [0.0; 6]
                } else {
                    let t = scale(l.torque, -inv);
                    [-l.force[0], -l.force[1], -l.force[2], t[0], t[1], t[2]]
                }
            }));
    }

    /// Preconditioned conjugate gradients on `(A·Aᵀ)·y = rhs`, from the last `y`.
    fn conjugate_gradients(&mut self) -> SolveReport {
        let n = self.nodes.len();
        let mut s = std::mem::take(&mut self.scratch);
        for (i, y) in self.y.iter_mut().enumerate() {
            if !self.bonded[i] {
                *y = [0.0; 6];
            }
        }
        let rhs_norm = norm6(&s.rhs);
        let scale_norm = s.load_norm.max(rhs_norm);
        if rhs_norm <= 1e-14 * scale_norm {
            self.y.iter_mut().for_each(|y| *y = [0.0; 6]);
            self.scratch = s;
            return SolveReport::default();
        }
        s.q.resize(n, [0.0; 6]);
        self.apply(&self.y, &mut s.q);
        s.r.clear();
        s.r.extend(s.rhs.iter().zip(&s.q).map(|(b, q)| sub6(b, q)));
        s.z.resize(n, [0.0; 6]);
        let (mut rz, mut rr) = self.precondition(&s.r, &mut s.z);
        s.p.clone_from(&s.z);
        // Below a few ulps of the loads the residual is rounding, not error.
        let goal = self.settings.tolerance.max(1e-14) * scale_norm;
        let mut iterations = 0;
        while iterations < self.settings.max_iterations && rr.sqrt() > goal && rz > 0.0 {
            self.apply(&s.p, &mut s.q);
            let pq = dot6(&s.p, &s.q);
            if pq.is_nan() || pq <= 0.0 {
                break;
            }
            let alpha = rz / pq;
            for ((y, r), (p, q)) in self.y.iter_mut().zip(&mut s.r).zip(s.p.iter().zip(&s.q)) {
                for k in 0..6 {
                    y[k] += alpha * p[k];
                    r[k] -= alpha * q[k];
                }
            }
            iterations += 1;
            let (rz_next, rr_next) = self.precondition(&s.r, &mut s.z);
            let beta = rz_next / rz;
            (rz, rr) = (rz_next, rr_next);
            for (p, z) in s.p.iter_mut().zip(&s.z) {
                for k in 0..6 {
                    p[k] = z[k] + beta * p[k];
                }
            }
        }
        self.scratch = s;
        SolveReport {
            iterations,
            residual: rr.sqrt() / scale_norm,
        }
    }

    /// `out = (A·Aᵀ)·x`: per bond that holds, the relative motion `Aᵀ·x` across it, then
    /// its coupling back onto both nodes.
    fn apply(&self, x: &[Vec6], out: &mut [Vec6]) {
        out.fill([0.0; 6]);
        for link in &self.links {
            let [a, c] = link.nodes;
            let [r0, r1] = link.levers;
            let (xa, xc) = (x[a as usize], x[c as usize]);
            let (f, t) = relative_motion(&xa, r0, Some((&xc, r1)));
            let (f, t) = (scale(f, link.weight), scale(t, link.weight));
            couple(&mut out[a as usize], r0, f, t, 1.0);
            couple(&mut out[c as usize], r1, f, t, -1.0);
        }
        for anchor in &self.anchors {
            let (f, t) = relative_motion(&x[anchor.node as usize], anchor.lever, None);
            let (f, t) = (scale(f, anchor.weight), scale(t, anchor.weight));
            couple(&mut out[anchor.node as usize], anchor.lever, f, t, 1.0);
        }
    }

    /// `z = M⁻¹·r`, each node's inverse block plus the coarse correction; returns `r·z`
    /// and `r·r`.
    fn precondition(&mut self, r: &[Vec6], z: &mut [Vec6]) -> (f64, f64) {
        for ((zi, ri), m) in z.iter_mut().zip(r).zip(&self.blocks) {
            for (k, zk) in zi.iter_mut().enumerate() {
                let row = &m[k * 6..k * 6 + 6];
                *zk = row[0] * ri[0]
                    + row[1] * ri[1]
                    + row[2] * ri[2]
                    + row[3] * ri[3]
                    + row[4] * ri[4]
                    + row[5] * ri[5];
            }
        }
        if let Some(coarse) = &mut self.coarse {
            coarse.add_correction(r, z);
        }
        let (mut rz, mut rr) = (0.0, 0.0);
        for (ri, zi) in r.iter().zip(z.iter()) {
            for k in 0..6 {
                rz += ri[k] * zi[k];
                rr += ri[k] * ri[k];
            }
        }
        (rz, rr)
    }

    /// `J = Aᵀ·y`, back in force and torque units, and the stresses it puts on each bond.
    fn bond_impulses(&mut self) {
        self.impulses.fill(BondImpulse::default());
        self.stresses.fill(BondStress::default());
        let bonds = self.graph.bonds();
        let length = self.length;
        let mut put = |b: u32, f: [f64; 3], t: [f64; 3], w: f64| {
            let b = b as usize;
            let impulse = BondImpulse {
                force: scale(f, w),
                torque: scale(t, w * length),
            };
            self.stresses[b] = bond_stress(&impulse, bonds[b].normal, self.stress_factors[b]);
            self.impulses[b] = impulse;
        };
        for link in &self.links {
            let [a, c] = link.nodes;
            let [r0, r1] = link.levers;
            let other = Some((&self.y[c as usize], r1));
            let (f, t) = relative_motion(&self.y[a as usize], r0, other);
            put(link.bond, f, t, link.weight);
        }
        for anchor in &self.anchors {
            let (f, t) = relative_motion(&self.y[anchor.node as usize], anchor.lever, None);
            put(anchor.bond, f, t, anchor.weight);
        }
    }

    /// Takes each bond's health down by its excess over the elastic limits; returns the
    /// bonds worn and those worn through.
    fn wear(&mut self) -> (Vec<u32>, Vec<u32>) {
        let mut damaged = Vec::new();
        let mut over: Vec<(f64, u32)> = Vec::new();
        for b in 0..self.health.len() {
            if self.health[b] <= 0.0 {
                continue;
            }
            let share = overstress(&self.stresses[b], &self.material);
            if share > 0.0 {
                damaged.push(b as u32);
                if share >= 1.0 {
                    over.push((share, b as u32));
                } else {
                    self.health[b] *= 1.0 - share;
                    self.refresh_stress_factors(b);
                    // A worn bond carries less of the load from now on.
                    self.blocks_stale |= self.settings.area_weighted;
                }
            }
        }
        let limit = self.settings.max_breaks as usize;
        if limit > 0 && over.len() > limit {
            // The most overstressed go first; the load moves off them before the rest
            // are judged again at the next step.
            over.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            over.truncate(limit);
            let kept: std::collections::BTreeSet<u32> = over.iter().map(|o| o.1).collect();
            damaged.retain(|b| {
                kept.contains(b) || overstress(&self.stresses[*b as usize], &self.material) < 1.0
            });
        }
        let mut broken: Vec<u32> = over.into_iter().map(|o| o.1).collect();
        broken.sort_unstable();
        (damaged, broken)
    }
}

/// The largest force or torque imbalance that `impulses` (one per bond, zero for broken
/// ones) leave at any node of `graph` under `loads`, as a share of the largest load force:
/// 0 when every node of an anchored structure is held still. Torques count in units of the
/// bonds' mean lever arm. The invariant that [`StressSolver::solve`] drives to zero on
/// anchored islands; tests and benchmarks check any solver's answer with it.
pub fn force_imbalance(
    graph: &SupportGraph,
    nodes: &[StressNode],
    impulses: &[BondImpulse],
    loads: &[NodeLoad],
) -> f64 {
    let (length, _, _) = levers(graph, nodes);
    let mut net: Vec<Vec6> = loads
        .iter()
        .map(|l| {
            let t = scale(l.torque, 1.0 / length);
            [l.force[0], l.force[1], l.force[2], t[0], t[1], t[2]]
        })
        .collect();
    for (b, bond) in graph.bonds().iter().enumerate() {
        if !graph.is_alive(b as u32) {
            continue;
        }
        let j = &impulses[b];
        for (end, sign) in [(0, 1.0), (1, -1.0)] {
            let n = bond.fragments[end];
            if n == WORLD {
                continue;
            }
            let r = sub(bond.centroid, nodes[n as usize].centroid);
            let t = scale(add(j.torque, cross(r, j.force)), 1.0 / length);
            for k in 0..3 {
                net[n as usize][k] += sign * j.force[k];
                net[n as usize][k + 3] += sign * t[k];
            }
        }
    }
    let largest = loads.iter().map(|l| norm(l.force)).fold(0.0, f64::max);
    let worst = net.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    if largest > 0.0 {
        worst / largest
    } else {
        worst
    }
}

fn check_inputs(
    graph: &SupportGraph,
    nodes: &[StressNode],
    material: &StressMaterial,
    settings: &StressSettings,
) -> Result<(), StressError> {
    if nodes.len() != graph.node_count() {
        return Err(StressError::NodeCount {
            expected: graph.node_count(),
            found: nodes.len(),
        });
    }
    for (i, n) in nodes.iter().enumerate() {
        let ok = n.mass > 0.0
            && n.mass.is_finite()
            && n.inertia > 0.0
            && n.inertia.is_finite()
            && n.centroid.iter().all(|v| v.is_finite());
        if !ok {
            return Err(StressError::BadNode { node: i });
        }
    }
    let limits = [material.compression, material.tension, material.shear];
    if !limits
        .iter()
        .all(|l| l.elastic >= 0.0 && l.fatal >= l.elastic)
        || material.friction.is_nan()
        || material.friction < 0.0
    {
        return Err(StressError::BadMaterial);
    }
    if settings.max_iterations == 0
        || settings.tolerance.is_nan()
        || settings.tolerance < 0.0
        || settings.wear_residual.is_nan()
        || settings.wear_residual < 0.0
    {
        return Err(StressError::BadSettings);
    }
    Ok(())
}

/// Blast's length scale, each bond's scaled lever arms, and each bond's node distance.
fn levers(graph: &SupportGraph, nodes: &[StressNode]) -> (f64, Vec<[[f64; 3]; 2]>, Vec<f64>) {
    let mut raw = Vec::with_capacity(graph.bonds().len());
    let mut spans = Vec::with_capacity(graph.bonds().len());
    let (mut total, mut count) = (0.0, 0usize);
    for bond in graph.bonds() {
        let [a, c] = bond.fragments;
        let r0 = sub(bond.centroid, nodes[a as usize].centroid);
        total += norm(r0);
        count += 1;
        if c == WORLD {
            raw.push([r0, [0.0; 3]]);
            spans.push(2.0 * norm(r0));
        } else {
            let r1 = sub(bond.centroid, nodes[c as usize].centroid);
            total += norm(r1);
            count += 1;
            raw.push([r0, r1]);
            spans.push(norm(sub(
                nodes[c as usize].centroid,
                nodes[a as usize].centroid,
            )));
        }
    }
    let length = if count > 0 && total > 0.0 {
        total / count as f64
    } else {
        1.0
    };
    let inv = 1.0 / length;
    let levers = raw
        .into_iter()
        .map(|[r0, r1]| [scale(r0, inv), scale(r1, inv)])
        .collect();
    // A bond through both centroids' midpoint of coincident nodes has no span: use the
    // length scale, so that its torque still reads as a stress.
    let spans = spans
        .into_iter()
        .map(|d| if d > 0.0 { d } else { length })
        .collect();
    (length, levers, spans)
}

/// The nodes of every island that no holding bond anchors and that has a bond that holds.
fn free_islands(graph: &SupportGraph) -> Vec<Vec<u32>> {
    let anchored = graph.anchored_islands();
    let mut bonded = vec![false; graph.island_count()];
    for (b, bond) in graph.bonds().iter().enumerate() {
        if graph.is_alive(b as u32) {
            bonded[graph.island_of(bond.fragments[0]) as usize] = true;
        }
    }
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); graph.island_count()];
    for (node, &island) in graph.islands().iter().enumerate() {
        if bonded[island as usize] && !anchored[island as usize] {
            members[island as usize].push(node as u32);
        }
    }
    members.retain(|m| m.len() > 1);
    members
}

/// Subtracts from the loads of `island` the share that accelerates it as one rigid body
/// (its total force over its mass, its total torque through its inertia tensor), which no
/// bond carries.
fn take_out_rigid_motion(island: &[u32], nodes: &[StressNode], loads: &mut [NodeLoad]) {
    let mass: f64 = island.iter().map(|&i| nodes[i as usize].mass).sum();
    let mut centre = [0.0; 3];
    for &i in island {
        centre = add(
            centre,
            scale(nodes[i as usize].centroid, nodes[i as usize].mass),
        );
    }
    let centre = scale(centre, 1.0 / mass);
    let mut force = [0.0; 3];
    let mut torque = [0.0; 3];
    let mut inertia = [[0.0f64; 3]; 3];
    for &i in island {
        let node = &nodes[i as usize];
        let load = &loads[i as usize];
        let d = sub(node.centroid, centre);
        force = add(force, load.force);
        torque = add(torque, add(load.torque, cross(d, load.force)));
        let dd = dot(d, d);
        for (r, row) in inertia.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                let eye = if r == c { 1.0 } else { 0.0 };
                *v += node.inertia * eye + node.mass * (dd * eye - d[r] * d[c]);
            }
        }
    }
    let linear = scale(force, 1.0 / mass);
    let angular = solve3(&inertia, torque);
    for &i in island {
        let node = &nodes[i as usize];
        let d = sub(node.centroid, centre);
        let load = &mut loads[i as usize];
        let accel = add(linear, cross(angular, d));
        load.force = sub(load.force, scale(accel, node.mass));
        load.torque = sub(load.torque, scale(angular, node.inertia));
    }
}

/// `Aᵀ·x` for one bond: the velocity of its first node at the bond less its second's
/// (`f`), and the difference of their spins (`t`); the world's are zero.
#[inline(always)]
fn relative_motion(
    xa: &Vec6,
    r0: [f64; 3],
    other: Option<(&Vec6, [f64; 3])>,
) -> ([f64; 3], [f64; 3]) {
    let (la, wa) = ([xa[0], xa[1], xa[2]], [xa[3], xa[4], xa[5]]);
    let mut f = add(la, cross(wa, r0));
    let mut t = wa;
    if let Some((xc, r1)) = other {
        let (lc, wc) = ([xc[0], xc[1], xc[2]], [xc[3], xc[4], xc[5]]);
        f = sub(f, add(lc, cross(wc, r1)));
        t = sub(t, wc);
    }
    (f, t)
}

/// Adds `sign` times a bond's force and torque `(f, t)` to a node at lever `r`: the
/// force, and the torque plus the force's about the node.
#[inline(always)]
fn couple(out: &mut Vec6, r: [f64; 3], f: [f64; 3], t: [f64; 3], sign: f64) {
    let tr = add(t, cross(r, f));
    for k in 0..3 {
        out[k] += sign * f[k];
        out[k + 3] += sign * tr[k];
    }
}

/// Adds `w` times one bond's `G·Gᵀ` to a node's block, `G` mapping the bond's `(f, t)` to the node's
/// `(f, t + r × f)`: `[[I, -[r]×], [[r]×, I + |r|²I - r·rᵀ]]`.
fn add_coupling_block(m: &mut [f64; 36], r: [f64; 3], w: f64) {
    let rx = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]];
    let rr = dot(r, r);
    for i in 0..3 {
        m[i * 6 + i] += w;
        for j in 0..3 {
            m[i * 6 + 3 + j] -= w * rx[i][j];
            m[(3 + i) * 6 + j] += w * rx[i][j];
            let eye = if i == j { 1.0 } else { 0.0 };
            m[(3 + i) * 6 + 3 + j] += w * (eye + rr * eye - r[i] * r[j]);
        }
    }
}

/// The inverse of a node's 6×6 block (row by row), or `None` when it is not positive
/// definite (to rounding).
fn inverse6(m: &[f64; 36]) -> Option<[f64; 36]> {
    let mut l = *m;
    if !cholesky::factor(&mut l, 6, 0.0, 1e-12) {
        return None;
    }
    let mut inverse = [0.0; 36];
    for j in 0..6 {
        let mut col = [0.0; 6];
        col[j] = 1.0;
        cholesky::solve(&l, 6, &mut col);
        for i in 0..6 {
            inverse[i * 6 + j] = col[i];
        }
    }
    Some(inverse)
}

/// `m⁻¹·b` for a symmetric 3×3 matrix (zero where `m` is singular).
fn solve3(m: &[[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let c0 = cross(m[1], m[2]);
    let det = dot(m[0], c0);
    if det == 0.0 || !det.is_finite() {
        return [0.0; 3];
    }
    let c1 = cross(m[2], m[0]);
    let c2 = cross(m[0], m[1]);
    // m is symmetric, so its inverse's rows are the cofactor rows over the determinant.
    scale([dot(c0, b), dot(c1, b), dot(c2, b)], 1.0 / det)
}

/// Blast's decomposition of a bond impulse into stresses, with the bond's
/// `[1 / A, 2 / (span · A)]` (zeros: a broken bond, no stress).
fn bond_stress(impulse: &BondImpulse, normal: [f64; 3], factors: [f64; 2]) -> BondStress {
    let [per_area, lever] = factors;
    if per_area == 0.0 {
        return BondStress::default();
    }
    let along = dot(impulse.force, normal);
    let across = norm(sub(impulse.force, scale(normal, along)));
    let twist = dot(impulse.torque, normal);
    let bend = norm(sub(impulse.torque, scale(normal, twist)));
    let mut normal_stress = along * per_area;
    normal_stress += (bend * lever).copysign(normal_stress);
    BondStress {
        compression: (-normal_stress).max(0.0),
        tension: normal_stress.max(0.0),
        shear: across * per_area + twist.abs() * lever,
    }
}

/// The share of a bond's health that `stress` wears away: the excess over each elastic
/// limit as a share of the span to the fatal limit (1 or more breaks it).
fn overstress(stress: &BondStress, material: &StressMaterial) -> f64 {
    let share = |s: f64, l: &StressLimits| {
        if s <= l.elastic {
            0.0
        } else if l.fatal > l.elastic {
            (s - l.elastic) / (l.fatal - l.elastic)
        } else {
            1.0
        }
    };
    let grip = material.friction * stress.compression;
    let shear = StressLimits {
        elastic: material.shear.elastic + grip,
        fatal: material.shear.fatal + grip,
    };
    share(stress.compression, &material.compression)
        + share(stress.tension, &material.tension)
        + share(stress.shear, &shear)
}

fn sub6(a: &Vec6, b: &Vec6) -> Vec6 {
    std::array::from_fn(|k| a[k] - b[k])
}

/// `Σ aᵢ·bᵢ` over all components, one running sum per component.
fn dot6(a: &[Vec6], b: &[Vec6]) -> f64 {
    let mut sums = [0.0f64; 6];
    for (x, y) in a.iter().zip(b) {
        for k in 0..6 {
            sums[k] += x[k] * y[k];
        }
    }
    (sums[0] + sums[1]) + (sums[2] + sums[3]) + (sums[4] + sums[5])
}

fn norm6(a: &[Vec6]) -> f64 {
    a.iter().flatten().map(|v| v * v).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_of_a_coupling_block() {
        let mut m = [0.0; 36];
        add_coupling_block(&mut m, [0.3, -0.2, 0.5], 1.0);
        add_coupling_block(&mut m, [-0.4, 0.1, 0.2], 1.0);
        let inv = inverse6(&m).expect("two bonds at different points make the block definite");
        let b = [1.0, -2.0, 0.5, 0.25, 3.0, -1.0];
        let x: Vec<f64> = (0..6)
            .map(|i| (0..6).map(|j| inv[i * 6 + j] * b[j]).sum())
            .collect();
        for i in 0..6 {
            let mx: f64 = (0..6).map(|j| m[i * 6 + j] * x[j]).sum();
            assert!((mx - b[i]).abs() < 1e-12, "row {i}: {mx} vs {}", b[i]);
        }
    }

    #[test]
    fn one_bond_gives_a_block_that_is_still_inverted() {
        // One bond fixes all six motions of its node relative to the other end.
        let mut m = [0.0; 36];
        add_coupling_block(&mut m, [0.3, -0.2, 0.5], 1.0);
        assert!(inverse6(&m).is_some());
    }

    #[test]
    fn solve3_inverts_a_symmetric_matrix() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let b = [1.0, 2.0, 3.0];
        let x = solve3(&m, b);
        for r in 0..3 {
            assert!((dot(m[r], x) - b[r]).abs() < 1e-12);
        }
    }
}
