//! shardkit's stress solver against Blast's on the same bonded lattice: both converge to
//! the same bond impulses, so the same bonds break.

use blast_stress_solver::StressImpulse;
use shardkit::{force_imbalance, StressMaterial, StressSettings, StressSolver, SupportGraph};
use shardkit_bench::stress::{
    blast_impulses, blast_processor, blast_solve, blast_velocities, lattice, loads,
};

#[test]
fn converged_impulses_match_blasts() {
    let (nodes, bonds) = lattice(8, 6, 4, 700);
    let graph = SupportGraph::new(nodes.len(), bonds.clone()).unwrap();
    let load = loads(&nodes, nodes.len() - 1, [4e5, 0.0, 1e5]);
    let mut ours = StressSolver::new(
        graph.clone(),
        nodes.clone(),
        StressMaterial::CONCRETE,
        StressSettings {
            max_iterations: 2000,
            tolerance: 1e-12,
            // Blast's formulation: every bond carries alike.
            area_weighted: false,
            max_breaks: 0,
            wear_residual: f64::INFINITY,
        },
    )
    .unwrap();
    let report = ours.solve(&load).unwrap();
    let mut blast = blast_processor(&nodes, &bonds).unwrap();
    let mut impulses = vec![StressImpulse::default(); bonds.len()];
    blast_solve(
        &mut blast,
        &mut impulses,
        &blast_velocities(&nodes, &load),
        20000,
        false,
    );
    let theirs = blast_impulses(&impulses);
    println!(
        "ours: {report:?}, imbalance {:e}; Blast's imbalance {:e}",
        force_imbalance(&graph, &nodes, ours.impulses(), &load),
        force_imbalance(&graph, &nodes, &theirs, &load)
    );
    let big = ours
        .impulses()
        .iter()
        .map(|j| j.force.iter().map(|f| f.abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    for (b, (a, t)) in ours.impulses().iter().zip(&theirs).enumerate() {
        for k in 0..3 {
            assert!(
                (a.force[k] - t.force[k]).abs() < 1e-3 * big,
                "bond {b}: {a:?} vs {t:?}"
            );
            assert!(
                (a.torque[k] - t.torque[k]).abs() < 1e-3 * big,
                "bond {b}: {a:?} vs {t:?}"
            );
        }
    }
}
