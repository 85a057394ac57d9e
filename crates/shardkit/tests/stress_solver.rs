//! The support graph and the stress solver on structures whose statics are known.

use shardkit::{
    force_imbalance, Bond, NodeLoad, StressError, StressLimits, StressMaterial, StressNode,
    StressSettings, StressSolver, SupportGraph, SupportGraphError, WORLD,
};

const G: f64 = 9.81;
/// Mass of a unit cube of concrete.
const MASS: f64 = 2400.0;

fn node(centroid: [f64; 3], side: f64) -> StressNode {
    StressNode {
        centroid,
        mass: MASS,
        inertia: MASS * side * side / 6.0,
    }
}

fn bond(a: u32, c: u32, centroid: [f64; 3], normal: [f64; 3], area: f64) -> Bond {
    Bond {
        fragments: [a, c],
        area,
        centroid,
        normal,
    }
}

/// `n` cubes of side `s` in a row along x, the first bonded to a wall at x = 0.
fn cantilever(n: usize, s: f64) -> (SupportGraph, Vec<StressNode>) {
    let nodes: Vec<StressNode> = (0..n)
        .map(|i| node([(i as f64 + 0.5) * s, 0.0, 0.0], s))
        .collect();
    let mut bonds = vec![bond(0, WORLD, [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0], s * s)];
    for i in 1..n {
        bonds.push(bond(
            i as u32 - 1,
            i as u32,
            [i as f64 * s, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            s * s,
        ));
    }
    (SupportGraph::new(n, bonds).unwrap(), nodes)
}

/// An `nx × ny` wall of unit cubes in the xy plane, bonded face to face, its bottom row
/// anchored to the ground.
fn wall(nx: usize, ny: usize) -> (SupportGraph, Vec<StressNode>) {
    let id = |x: usize, y: usize| (y * nx + x) as u32;
    let mut nodes = Vec::new();
    let mut bonds = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            nodes.push(node([x as f64 + 0.5, y as f64 + 0.5, 0.0], 1.0));
            if x > 0 {
                bonds.push(bond(
                    id(x - 1, y),
                    id(x, y),
                    [x as f64, y as f64 + 0.5, 0.0],
                    [1.0, 0.0, 0.0],
                    1.0,
                ));
            }
            if y > 0 {
                bonds.push(bond(
                    id(x, y - 1),
                    id(x, y),
                    [x as f64 + 0.5, y as f64, 0.0],
                    [0.0, 1.0, 0.0],
                    1.0,
                ));
            } else {
                bonds.push(bond(
                    id(x, 0),
                    WORLD,
                    [x as f64 + 0.5, 0.0, 0.0],
                    [0.0, -1.0, 0.0],
                    1.0,
                ));
            }
        }
    }
    (SupportGraph::new(nodes.len(), bonds).unwrap(), nodes)
}

fn gravity(nodes: &[StressNode]) -> Vec<NodeLoad> {
    nodes
        .iter()
        .map(|n| NodeLoad {
            force: [0.0, -G * n.mass, 0.0],
            torque: [0.0; 3],
        })
        .collect()
}

fn unbreakable() -> StressMaterial {
    let never = StressLimits {
        elastic: f64::INFINITY,
        fatal: f64::INFINITY,
    };
    StressMaterial {
        compression: never,
        tension: never,
        shear: never,
        friction: 0.0,
    }
}

/// A material whose every bond breaks past 1 Pa.
fn weak() -> StressMaterial {
    let weak = StressLimits {
        elastic: 1.0,
        fatal: 1.0,
    };
    StressMaterial {
        compression: weak,
        tension: weak,
        shear: weak,
        friction: 0.0,
    }
}

fn settings(max_iterations: u32) -> StressSettings {
    StressSettings {
        max_iterations,
        tolerance: 1e-12,
        ..Default::default()
    }
}

/// The upward force that each bond to the world (in bond order) holds its fragment with.
fn ground_reactions(solver: &StressSolver) -> Vec<f64> {
    solver
        .graph()
        .bonds()
        .iter()
        .zip(solver.impulses())
        .filter(|(b, _)| b.fragments[1] == WORLD)
        .map(|(_, j)| j.force[1])
        .collect()
}

fn imbalance(solver: &StressSolver, loads: &[NodeLoad]) -> f64 {
    force_imbalance(solver.graph(), solver.nodes(), solver.impulses(), loads)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[test]
fn cantilever_carries_the_statics_and_is_most_stressed_at_its_anchor() {
    // A chain has no cycle, so its bond impulses are fixed by statics: bond k holds the
    // weight of the cubes beyond it and their moment about its centre.
    let n = 8;
    let (graph, nodes) = cantilever(n, 1.0);
    let loads = gravity(&nodes);
    let mut solver = StressSolver::new(graph, nodes, unbreakable(), settings(200)).unwrap();
    let report = solver.solve(&loads).unwrap();
    assert!(report.residual < 1e-9, "{report:?}");
    assert!(imbalance(&solver, &loads) < 1e-9);
    for k in 0..n {
        // Bond k is at x = k; cubes k.. hang beyond it, centred at x = k + (n - k) / 2.
        let beyond = (n - k) as f64;
        let weight = beyond * MASS * G;
        let moment = weight * beyond / 2.0;
        let j = solver.impulses()[k];
        // The first bond's first node is the cube; the others' first node is the one
        // nearer the wall, which the bond pushes down by the weight beyond.
        let sign = if k == 0 { 1.0 } else { -1.0 };
        assert!(
            (j.force[1] - sign * weight).abs() < 1e-9 * weight,
            "bond {k}: {j:?}"
        );
        assert!(
            (j.torque[2].abs() - moment).abs() < 1e-9 * moment,
            "bond {k}: {j:?}"
        );
    }
    let stress: Vec<f64> = solver
        .stresses()
        .iter()
        .map(|s| s.compression.max(s.tension).max(s.shear))
        .collect();
    for k in 1..n {
        assert!(
            stress[k] < stress[k - 1],
            "stress grows away from the anchor: {stress:?}"
        );
    }
}

#[test]
fn stresses_do_not_depend_on_the_unit_of_length() {
    // Forces stay, torques scale with length, stresses scale with 1/length².
    let loads_at = |s: f64| {
        let (graph, nodes) = cantilever(5, s);
        let loads = gravity(&nodes);
        let mut solver = StressSolver::new(graph, nodes, unbreakable(), settings(200)).unwrap();
        solver.solve(&loads).unwrap();
        solver
    };
    let unit = loads_at(1.0);
    for s in [1e-6, 1e-3, 1e3, 1e6] {
        let scaled = loads_at(s);
        for (a, b) in unit.impulses().iter().zip(scaled.impulses()) {
            for k in 0..3 {
                assert!(
                    (a.force[k] - b.force[k]).abs() <= 1e-8 * norm(a.force).max(1.0),
                    "scale {s}"
                );
                assert!(
                    (a.torque[k] * s - b.torque[k]).abs() <= 1e-8 * norm(a.torque).max(1.0) * s,
                    "scale {s}"
                );
            }
        }
        for (a, b) in unit.stresses().iter().zip(scaled.stresses()) {
            let (x, y) = (
                a.compression.max(a.tension),
                b.compression.max(b.tension) * s * s,
            );
            assert!((x - y).abs() <= 1e-8 * x, "scale {s}: {x} vs {y}");
        }
    }
}

#[test]
fn wall_with_cycles_balances_every_node_and_carries_its_weight_to_the_ground() {
    let (graph, nodes) = wall(6, 4);
    let loads = gravity(&nodes);
    let mut solver = StressSolver::new(graph, nodes, unbreakable(), settings(500)).unwrap();
    let report = solver.solve(&loads).unwrap();
    assert!(report.residual < 1e-9, "{report:?}");
    assert!(imbalance(&solver, &loads) < 1e-9);
    // The ground bonds carry the whole weight, and by symmetry the middle columns alike.
    let ground = ground_reactions(&solver);
    let total: f64 = ground.iter().sum();
    let weight = 24.0 * MASS * G;
    assert!(
        (total - weight).abs() < 1e-9 * weight,
        "{total} vs {weight}"
    );
    for x in 0..3 {
        assert!(
            (ground[x] - ground[5 - x]).abs() < 1e-6 * weight,
            "{ground:?}"
        );
    }
    // In pure compression: the columns hold it, the vertical bonds push.
    let vertical = (0..solver.graph().bonds().len())
        .find(|&b| {
            let bond = &solver.graph().bonds()[b];
            bond.fragments[1] != WORLD && bond.normal[1] == 1.0
        })
        .unwrap();
    let bottom = solver.stresses()[vertical];
    assert!(
        bottom.compression > 0.0 && bottom.tension == 0.0,
        "{bottom:?}"
    );
}

#[test]
fn large_wall_converges_through_the_coarse_space_and_balances_every_node() {
    // 240 cubes: enough for the two-level preconditioner's rigid aggregates.
    let (graph, nodes) = wall(20, 12);
    let mut loads = gravity(&nodes);
    loads[239].force[0] += 5e5;
    let mut solver = StressSolver::new(graph, nodes, unbreakable(), settings(300)).unwrap();
    let report = solver.solve(&loads).unwrap();
    assert!(report.residual < 1e-9, "{report:?}");
    assert!(imbalance(&solver, &loads) < 1e-9);
    // Fewer iterations than nodes: the coarse space carries the wall's bending.
    assert!(report.iterations < 100, "{report:?}");
}

#[test]
fn warm_start_needs_no_iteration_for_the_same_loads() {
    let (graph, nodes) = wall(10, 6);
    let loads = gravity(&nodes);
    let mut solver = StressSolver::new(
        graph,
        nodes,
        unbreakable(),
        StressSettings {
            max_iterations: 25,
            tolerance: 1e-6,
            ..Default::default()
        },
    )
    .unwrap();
    let mut first = solver.solve(&loads).unwrap();
    let mut steps = 1;
    while first.residual > 1e-6 && steps < 40 {
        first = solver.solve(&loads).unwrap();
        steps += 1;
    }
    assert!(
        first.residual <= 1e-6,
        "did not converge in {steps} solves of 25: {first:?}"
    );
    let again = solver.solve(&loads).unwrap();
    assert_eq!(again.iterations, 0, "{again:?}");
}

#[test]
fn unsupported_island_carries_no_gravity_but_an_anchored_one_does() {
    let (graph, nodes) = cantilever(4, 1.0);
    let mut bonds = graph.bonds().to_vec();
    bonds.remove(0); // no anchor: the chain falls as one body
    let free = SupportGraph::new(4, bonds).unwrap();
    let loads = gravity(&nodes);
    let mut solver = StressSolver::new(free, nodes.clone(), unbreakable(), settings(200)).unwrap();
    solver.solve(&loads).unwrap();
    for j in solver.impulses() {
        assert!(
            norm(j.force) < 1e-9 * MASS * G && norm(j.torque) < 1e-9 * MASS * G,
            "{j:?}"
        );
    }
    let mut anchored = StressSolver::new(graph, nodes, unbreakable(), settings(200)).unwrap();
    anchored.solve(&loads).unwrap();
    assert!(anchored
        .impulses()
        .iter()
        .all(|j| norm(j.force) > MASS * G * 0.5));
}

#[test]
fn free_island_pulled_apart_carries_the_pull_as_tension() {
    // Two cubes pulled apart by F each way: the bond between them carries F in tension.
    let nodes = vec![node([0.5, 0.0, 0.0], 1.0), node([1.5, 0.0, 0.0], 1.0)];
    let graph =
        SupportGraph::new(2, vec![bond(0, 1, [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.5)]).unwrap();
    let f = 1e5;
    let loads = vec![
        NodeLoad {
            force: [-f, 0.0, 0.0],
            torque: [0.0; 3],
        },
        NodeLoad {
            force: [f, 0.0, 0.0],
            torque: [0.0; 3],
        },
    ];
    let mut solver = StressSolver::new(graph, nodes, unbreakable(), settings(50)).unwrap();
    solver.solve(&loads).unwrap();
    let s = solver.stresses()[0];
    assert!((s.tension - f / 0.5).abs() < 1e-9 * f, "{s:?}");
    assert_eq!(s.compression, 0.0);
    assert!(s.shear < 1e-9 * f);
}

#[test]
fn cutting_the_one_bond_between_two_halves_splits_the_island() {
    // Two 2×2 blocks of four cubes, joined by one bond.
    let nodes: Vec<StressNode> = (0..8)
        .map(|i| node([(i % 4) as f64 + 0.5, (i / 4) as f64 + 0.5, 0.0], 1.0))
        .collect();
    let mut bonds = Vec::new();
    for (a, c) in [
        (0, 1),
        (4, 5),
        (0, 4),
        (1, 5),
        (2, 3),
        (6, 7),
        (2, 6),
        (3, 7),
    ] {
        let (pa, pc) = (nodes[a].centroid, nodes[c].centroid);
        let mid = [(pa[0] + pc[0]) / 2.0, (pa[1] + pc[1]) / 2.0, 0.0];
        let dir = sub(pc, pa);
        bonds.push(bond(a as u32, c as u32, mid, dir, 1.0));
    }
    bonds.push(bond(1, 2, [2.0, 0.5, 0.0], [1.0, 0.0, 0.0], 1.0));
    let mut graph = SupportGraph::new(8, bonds).unwrap();
    assert_eq!(graph.island_count(), 1);
    // Breaking a bond inside a block (a cycle) splits nothing.
    assert!(graph.break_bonds(&[0]).is_empty());
    let splits = graph.break_bonds(&[8]);
    assert_eq!(splits.len(), 1);
    assert_eq!(splits[0].island, 0);
    assert_eq!(splits[0].new_islands, vec![1]);
    let islands = graph.islands();
    assert!(
        islands[..2].iter().chain(&islands[4..6]).all(|&i| i == 0),
        "{islands:?}"
    );
    assert!(
        islands[2..4].iter().chain(&islands[6..]).all(|&i| i == 1),
        "{islands:?}"
    );
    assert_eq!(graph.alive_bond_count(), 7);
    // Breaking a broken bond again does nothing.
    assert!(graph.break_bonds(&[8, 0]).is_empty());
    assert_eq!(graph.alive_bond_count(), 7);
}

#[test]
fn overloaded_cantilever_breaks_at_its_anchor_and_falls_free() {
    let (graph, nodes) = cantilever(6, 1.0);
    let loads = gravity(&nodes);
    let mut probe =
        StressSolver::new(graph.clone(), nodes.clone(), unbreakable(), settings(200)).unwrap();
    probe.solve(&loads).unwrap();
    let peak = probe.stresses()[0]
        .tension
        .max(probe.stresses()[0].compression);
    // Tension and compression limits between the anchor's stress and the next bond's.
    let next = probe.stresses()[1]
        .tension
        .max(probe.stresses()[1].compression);
    let limit = (peak + next) / 2.0;
    let never = f64::INFINITY;
    let material = StressMaterial {
        compression: StressLimits {
            elastic: limit,
            fatal: limit,
        },
        tension: StressLimits {
            elastic: limit,
            fatal: limit,
        },
        shear: StressLimits {
            elastic: never,
            fatal: never,
        },
        friction: 0.0,
    };
    let mut solver = StressSolver::new(graph, nodes, material, settings(200)).unwrap();
    let step = solver.step(&loads).unwrap();
    assert_eq!(step.broken, vec![0], "{step:?}");
    assert!(!solver.graph().is_alive(0));
    assert_eq!(solver.graph().anchored_islands(), vec![false]);
    // Free now, the rest of the beam falls as one body and carries nothing.
    let step = solver.step(&loads).unwrap();
    assert!(step.broken.is_empty(), "{step:?}");
    assert!(solver
        .impulses()
        .iter()
        .all(|j| norm(j.force) < 1e-6 * MASS * G));
}

#[test]
fn bonds_between_elastic_and_fatal_wear_down_over_steps() {
    let (graph, nodes) = cantilever(4, 1.0);
    let loads = gravity(&nodes);
    let mut probe =
        StressSolver::new(graph.clone(), nodes.clone(), unbreakable(), settings(200)).unwrap();
    probe.solve(&loads).unwrap();
    let s = probe.stresses()[0];
    let peak = s.tension.max(s.compression);
    let never = StressLimits {
        elastic: f64::INFINITY,
        fatal: f64::INFINITY,
    };
    // Elastic below the anchor's stress, fatal far above: it wears, its area shrinks, its
    // stress grows, and it gives way after a few steps.
    let worn = StressLimits {
        elastic: 0.9 * peak,
        fatal: 3.0 * peak,
    };
    let material = StressMaterial {
        compression: worn,
        tension: worn,
        shear: never,
        friction: 0.0,
    };
    let mut solver = StressSolver::new(graph, nodes, material, settings(200)).unwrap();
    let first = solver.step(&loads).unwrap();
    assert_eq!(first.damaged, vec![0]);
    assert!(first.broken.is_empty());
    let h = solver.health()[0];
    assert!(h < 1.0 && h > 0.9, "health {h}");
    let mut steps = 1;
    while solver.graph().is_alive(0) && steps < 100 {
        solver.step(&loads).unwrap();
        steps += 1;
        assert!(solver.health()[0] <= h);
    }
    assert!(
        !solver.graph().is_alive(0),
        "still holds after {steps} steps"
    );
    assert!(steps > 2, "broke at once");
}

#[test]
fn same_inputs_give_the_same_bits() {
    let run = || {
        let (graph, nodes) = wall(7, 5);
        let loads = gravity(&nodes);
        let mut solver = StressSolver::new(
            graph,
            nodes,
            StressMaterial::CONCRETE,
            StressSettings::default(),
        )
        .unwrap();
        let mut out = Vec::new();
        for _ in 0..3 {
            solver.step(&loads).unwrap();
            out.extend(
                solver
                    .impulses()
                    .iter()
                    .flat_map(|j| j.force.into_iter().chain(j.torque))
                    .map(f64::to_bits),
            );
        }
        out
    };
    assert_eq!(run(), run());
}

#[test]
fn bad_inputs_get_typed_errors() {
    let (graph, nodes) = cantilever(3, 1.0);
    let s = StressSettings::default();
    let m = StressMaterial::CONCRETE;
    assert_eq!(
        StressSolver::new(graph.clone(), nodes[..2].to_vec(), m, s).unwrap_err(),
        StressError::NodeCount {
            expected: 3,
            found: 2
        }
    );
    let mut bad = nodes.clone();
    bad[1].mass = f64::NAN;
    assert_eq!(
        StressSolver::new(graph.clone(), bad, m, s).unwrap_err(),
        StressError::BadNode { node: 1 }
    );
    let mut bad = nodes.clone();
    bad[2].inertia = 0.0;
    assert_eq!(
        StressSolver::new(graph.clone(), bad, m, s).unwrap_err(),
        StressError::BadNode { node: 2 }
    );
    let mut material = m;
    material.shear.fatal = material.shear.elastic / 2.0;
    assert_eq!(
        StressSolver::new(graph.clone(), nodes.clone(), material, s).unwrap_err(),
        StressError::BadMaterial
    );
    material.shear = StressLimits {
        elastic: f64::NAN,
        fatal: 1.0,
    };
    assert_eq!(
        StressSolver::new(graph.clone(), nodes.clone(), material, s).unwrap_err(),
        StressError::BadMaterial
    );
    let zero = StressSettings {
        max_iterations: 0,
        ..s
    };
    assert_eq!(
        StressSolver::new(graph.clone(), nodes.clone(), m, zero).unwrap_err(),
        StressError::BadSettings
    );
    for bad in [f64::NAN, -1e-3] {
        let settings = StressSettings {
            wear_residual: bad,
            ..s
        };
        assert_eq!(
            StressSolver::new(graph.clone(), nodes.clone(), m, settings).unwrap_err(),
            StressError::BadSettings
        );
        let material = StressMaterial { friction: bad, ..m };
        assert_eq!(
            StressSolver::new(graph.clone(), nodes.clone(), material, s).unwrap_err(),
            StressError::BadMaterial
        );
    }
    let mut solver = StressSolver::new(graph, nodes, m, s).unwrap();
    assert_eq!(
        solver.solve(&[NodeLoad::default(); 2]).unwrap_err(),
        StressError::BadLoads
    );
    let mut loads = [NodeLoad::default(); 3];
    loads[0].torque[1] = f64::INFINITY;
    assert_eq!(solver.step(&loads).unwrap_err(), StressError::BadLoads);
    // Regression: a finite load so large that its square overflowed read as no load (0
    // iterations, residual 0, nothing stressed); it is refused now.
    for huge in [1e300, -1e101, f64::MAX] {
        let mut loads = [NodeLoad::default(); 3];
        loads[1].force[2] = huge;
        assert_eq!(
            solver.step(&loads).unwrap_err(),
            StressError::BadLoads,
            "{huge}"
        );
    }
    let mut loads = [NodeLoad::default(); 3];
    loads[1].force[2] = -shardkit::MAX_LOAD;
    let report = solver.solve(&loads).unwrap();
    assert!(
        report.iterations > 0 && report.residual.is_finite(),
        "{report:?}"
    );
    assert!(solver
        .stresses()
        .iter()
        .all(|s| s.compression.is_finite() && s.tension.is_finite() && s.shear.is_finite()));
    // No load: nothing to carry, no iteration.
    let report = solver.solve(&[NodeLoad::default(); 3]).unwrap();
    assert_eq!((report.iterations, report.residual), (0, 0.0));
}

#[test]
fn bad_bonds_get_typed_errors() {
    let ok = bond(0, 1, [0.0; 3], [1.0, 0.0, 0.0], 1.0);
    assert!(SupportGraph::new(2, vec![ok.clone()]).is_ok());
    for (fragments, nodes) in [([0, 2], 2), ([1, 1], 2), ([WORLD, 0], 2), ([2, WORLD], 2)] {
        let b = Bond {
            fragments,
            ..ok.clone()
        };
        assert_eq!(
            SupportGraph::new(nodes, vec![ok.clone(), b]).unwrap_err(),
            SupportGraphError::BadNodes {
                bond: 1,
                nodes: fragments
            },
        );
    }
    for b in [
        Bond {
            area: 0.0,
            ..ok.clone()
        },
        Bond {
            area: f64::INFINITY,
            ..ok.clone()
        },
        Bond {
            centroid: [f64::NAN, 0.0, 0.0],
            ..ok.clone()
        },
        Bond {
            normal: [0.0, f64::NEG_INFINITY, 0.0],
            ..ok.clone()
        },
    ] {
        assert_eq!(
            SupportGraph::new(2, vec![b]).unwrap_err(),
            SupportGraphError::BadGeometry { bond: 0 }
        );
    }
    // An empty structure is a graph of lone islands.
    let empty = SupportGraph::new(3, Vec::new()).unwrap();
    assert_eq!(empty.islands(), &[0, 1, 2]);
}

#[test]
fn cube_on_the_ground_is_anchored_by_its_bottom_face_and_the_sides_below_the_plane() {
    use shardkit::{anchor_bonds, builtin, Anchor, Plane};
    let cube = builtin::cube(1.0);
    let (lo, hi) = cube.bounds();
    assert_eq!((lo, hi), ([-0.5; 3], [0.5; 3]));
    let ground = Plane::new([0.0, -0.49, 0.0], [0.0, 1.0, 0.0]).unwrap();
    let bonds = anchor_bonds(&[&cube], &[Anchor::Below(ground)]);
    assert_eq!(bonds.len(), 1);
    let b = &bonds[0];
    assert_eq!(b.fragments, [0, WORLD]);
    // The bottom face, and a 0.01-high strip of each of the four sides.
    assert!((b.area - 1.04).abs() < 1e-9, "{b:?}");
    assert!(norm(sub(b.normal, [0.0, -1.0, 0.0])) < 1e-9, "{b:?}");
    assert!(b.centroid[1] < -0.49 && b.centroid[0].abs() < 1e-9 && b.centroid[2].abs() < 1e-9);
    // A plane below the cube holds nothing; one above it holds its whole surface, whose
    // normals cancel: the bond then points down the plane.
    let below = Plane::new([0.0, -0.6, 0.0], [0.0, 1.0, 0.0]).unwrap();
    assert!(anchor_bonds(&[&cube], &[Anchor::Below(below)]).is_empty());
    let above = Plane::new([0.0, 0.6, 0.0], [0.0, 1.0, 0.0]).unwrap();
    let all = anchor_bonds(&[&cube], &[Anchor::Below(above)]);
    assert!(
        (all[0].area - 6.0).abs() < 1e-9 && all[0].normal == [0.0, -1.0, 0.0],
        "{all:?}"
    );
}

#[test]
fn anchor_box_holds_only_the_fragments_that_reach_into_it() {
    use shardkit::{anchor_bonds, builtin, Anchor};
    let left = builtin::cube(1.0);
    let right = left.map_positions(|p| [p[0] + 3.0, p[1], p[2]]).unwrap();
    // A box around the left cube's +x face, 0.1 deep into the cube.
    let anchor = Anchor::Box {
        min: [0.4, -1.0, -1.0],
        max: [0.6, 1.0, 1.0],
    };
    let bonds = anchor_bonds(&[&left, &right], &[anchor]);
    assert_eq!(bonds.len(), 1);
    assert_eq!(bonds[0].fragments, [0, WORLD]);
    assert!((bonds[0].area - 1.4).abs() < 1e-9, "{:?}", bonds[0]);
    assert!(norm(sub(bonds[0].normal, [1.0, 0.0, 0.0])) < 1e-9);
    // An empty box holds nothing.
    let empty = Anchor::Box {
        min: [1.0, 0.0, 0.0],
        max: [0.0, 1.0, 1.0],
    };
    assert!(anchor_bonds(&[&left], &[empty]).is_empty());
    // The anchors make a graph the solver accepts, scaled far up and down.
    for s in [1e-6f32, 1e6] {
        let cube = builtin::cube(s);
        let h = f64::from(s) * 0.5;
        let ground = shardkit::Plane::new([0.0, -0.9 * h, 0.0], [0.0, 1.0, 0.0]).unwrap();
        let bonds = anchor_bonds(&[&cube], &[Anchor::Below(ground)]);
        let want = 4.0 * h * h * (1.0 + 4.0 * 0.05);
        assert!(
            (bonds[0].area - want).abs() < 1e-6 * want,
            "scale {s}: {bonds:?}"
        );
        assert!(SupportGraph::new(1, bonds).is_ok());
    }
}

#[test]
fn fractured_wall_on_the_ground_stands_under_its_own_weight() {
    // Fracture → bonds → anchors → support graph → stress solver, end to end.
    use shardkit::{
        anchor_bonds, builtin, fracture_voronoi, fragment_bonds, Anchor, BondOptions, Plane, Sites,
        Solid, VoronoiOptions,
    };
    let wall = builtin::cube(1.0)
        .map_positions(|p| [p[0] * 4.0, p[1] * 2.0 + 1.0, p[2] * 0.3])
        .unwrap();
    let options = VoronoiOptions {
        sites: Sites::Uniform { count: 40 },
        seed: 5,
        ..VoronoiOptions::default()
    };
    let fragments = fracture_voronoi(&Solid::new(wall).unwrap(), &options).unwrap();
    let meshes: Vec<&shardkit::Mesh> = fragments.iter().map(|f| f.mesh()).collect();
    let mut bonds = fragment_bonds(&meshes, &BondOptions::default());
    let ground = Plane::new([0.0, 0.01, 0.0], [0.0, 1.0, 0.0]).unwrap();
    let anchors = anchor_bonds(&meshes, &[Anchor::Below(ground)]);
    assert!(!anchors.is_empty() && anchors.len() < fragments.len());
    bonds.extend(anchors);
    let nodes: Vec<StressNode> = fragments
        .iter()
        .map(|f| StressNode::of(&f.mass, 2400.0))
        .collect();
    let graph = SupportGraph::new(nodes.len(), bonds).unwrap();
    assert_eq!(graph.island_count(), 1);
    assert_eq!(graph.anchored_islands(), vec![true]);
    let loads = gravity(&nodes);
    let mut solver =
        StressSolver::new(graph, nodes, StressMaterial::CONCRETE, settings(500)).unwrap();
    let report = solver.solve(&loads).unwrap();
    assert!(report.residual < 1e-9, "{report:?}");
    let left = imbalance(&solver, &loads);
    assert!(left < 1e-9, "imbalance {left:e}, {report:?}");
    // The ground carries the whole weight.
    let weight: f64 = solver.nodes().iter().map(|n| n.mass * G).sum();
    let carried: f64 = ground_reactions(&solver).iter().sum();
    assert!(
        (carried - weight).abs() < 1e-6 * weight,
        "{carried} vs {weight}"
    );
    // Concrete holds a 2 m wall: only slivers of shared area (under 1 cm², where the
    // cells' faces barely meet) give way, and every part still stands on the ground.
    let step = solver.step(&loads).unwrap();
    for &b in &step.broken {
        let area = solver.graph().bonds()[b as usize].area;
        assert!(area < 1e-4, "bond {b} of {area} m² broke");
    }
    assert!(
        solver.graph().anchored_islands().iter().all(|&a| a),
        "{step:?}"
    );
}

/// One cube on the ground by two bonds side by side, one 99 times the other's area.
fn cube_on_two_bonds() -> (SupportGraph, Vec<StressNode>) {
    let nodes = vec![node([0.0, 0.5, 0.0], 1.0)];
    let bonds = vec![
        bond(0, WORLD, [-0.25, 0.0, 0.0], [0.0, -1.0, 0.0], 0.99),
        bond(0, WORLD, [0.25, 0.0, 0.0], [0.0, -1.0, 0.0], 0.01),
    ];
    (SupportGraph::new(1, bonds).unwrap(), nodes)
}

#[test]
fn area_weighting_shares_the_load_by_area_where_blasts_shares_it_alike() {
    let (graph, nodes) = cube_on_two_bonds();
    let loads = gravity(&nodes);
    let solve = |area_weighted| {
        let settings = StressSettings {
            area_weighted,
            ..settings(200)
        };
        let mut s =
            StressSolver::new(graph.clone(), nodes.clone(), unbreakable(), settings).unwrap();
        s.solve(&loads).unwrap();
        assert!(imbalance(&s, &loads) < 1e-9);
        (ground_reactions(&s), s.stresses().to_vec())
    };
    let (weighted, stress) = solve(true);
    let (alike, blast_stress) = solve(false);
    let weight = MASS * G;
    // By area (each bond also takes a little of the moment, so not exactly): the wide
    // bond carries nearly all of the weight, and the two see stresses of the same order.
    assert!((weighted[0] + weighted[1] - weight).abs() < 1e-6 * weight);
    assert!(weighted[0] > 0.98 * weight, "{weighted:?}");
    let c = [stress[0].compression, stress[1].compression];
    assert!(c[1] < 1.5 * c[0], "{c:?}");
    // Alike: half each, so the sliver sees 99 times the wide bond's stress.
    assert!((alike[0] - alike[1]).abs() < 1e-6 * weight, "{alike:?}");
    let ratio = blast_stress[1].compression / blast_stress[0].compression;
    assert!((ratio - 99.0).abs() < 1e-3, "{ratio}");
}

#[test]
fn a_break_limit_breaks_the_most_overstressed_bond_first() {
    // A cantilever whose every bond is past its limit: with a limit of one break a step,
    // the anchor's bond (the most stressed) goes first, and the beam then falls free
    // with nothing left to break.
    let (graph, nodes) = cantilever(4, 1.0);
    let loads = gravity(&nodes);
    let material = weak();
    let limited = StressSettings {
        max_breaks: 1,
        ..settings(200)
    };
    let mut solver = StressSolver::new(graph.clone(), nodes.clone(), material, limited).unwrap();
    let step = solver.step(&loads).unwrap();
    assert_eq!(step.broken, vec![0], "{step:?}");
    let step = solver.step(&loads).unwrap();
    assert!(
        step.broken.is_empty(),
        "free, the beam carries nothing: {step:?}"
    );
    // Without the limit every bond breaks at once.
    let mut all = StressSolver::new(graph, nodes, material, settings(200)).unwrap();
    assert_eq!(all.step(&loads).unwrap().broken, vec![0, 1, 2, 3]);
}

#[test]
fn damage_wears_bonds_and_breaks_those_worn_through() {
    let (graph, nodes) = cantilever(3, 1.0);
    let mut solver = StressSolver::new(graph, nodes, unbreakable(), settings(50)).unwrap();
    let (broken, splits) = solver.damage_bonds(&[(1, 0.4), (2, f64::NAN), (9, 1.0)]);
    assert!(broken.is_empty() && splits.is_empty());
    assert!((solver.health()[1] - 0.6).abs() < 1e-12);
    assert_eq!(solver.health()[2], 1.0, "NaN wears nothing");
    let (broken, splits) = solver.damage_bonds(&[(1, 0.7), (1, 0.1)]);
    assert_eq!(broken, vec![1]);
    assert_eq!(splits.len(), 1, "the beam splits where it broke");
    assert!(!solver.graph().is_alive(1));
}

/// Regression (issue 15): structures under 128 nodes had no coarse space, and an
/// 80-piece wall was still 5% out of balance after the 25 iterations of its first solve,
/// so that its stresses broke bonds that hold. Now the aggregates shrink with the
/// structure.
#[test]
fn small_wall_converges_in_one_budget_through_the_coarse_space() {
    let (graph, nodes) = wall(10, 8);
    let mut loads = gravity(&nodes);
    loads[79].force[0] += 5e5;
    let mut solver = StressSolver::new(graph, nodes, unbreakable(), settings(25)).unwrap();
    let report = solver.solve(&loads).unwrap();
    assert!(report.residual < 1e-4, "{report:?}");
    assert!(imbalance(&solver, &loads) < 1e-4);
}

/// A solve cut short by its iteration budget wears no bond; the next step goes on from
/// its warm start and wears once it is within `wear_residual` of balance.
#[test]
fn an_unconverged_solve_wears_nothing() {
    let (graph, nodes) = wall(10, 8);
    let loads = gravity(&nodes);
    let material = weak();
    let strict = StressSettings {
        max_iterations: 1,
        tolerance: 0.0,
        wear_residual: 1e-12,
        ..Default::default()
    };
    let mut solver = StressSolver::new(graph.clone(), nodes.clone(), material, strict).unwrap();
    let step = solver.step(&loads).unwrap();
    assert!(step.solve.residual > 1e-12, "{step:?}");
    assert!(
        step.damaged.is_empty() && step.broken.is_empty(),
        "{step:?}"
    );
    assert_eq!(solver.graph().alive_bond_count(), graph.bonds().len());
    // Without the guard the same step breaks bonds on the unconverged stresses.
    let loose = StressSettings {
        wear_residual: f64::INFINITY,
        ..strict
    };
    let mut solver = StressSolver::new(graph, nodes, material, loose).unwrap();
    assert!(!solver.step(&loads).unwrap().broken.is_empty());
}

/// Mohr–Coulomb: compression across a bond raises its shear limits by `friction · σ`.
/// A cube resting on the ground and pushed sideways holds with friction and slides
/// (its bond breaks in shear) without it.
#[test]
fn friction_lets_a_pressed_joint_carry_more_shear() {
    let nodes = vec![node([0.0, 0.5, 0.0], 1.0)];
    let bonds = vec![bond(0, WORLD, [0.0, 0.0, 0.0], [0.0, -1.0, 0.0], 1.0)];
    let graph = SupportGraph::new(1, bonds).unwrap();
    let mut loads = gravity(&nodes);
    // A sideways push of 30% of the weight: shear 0.3·m·g over the unit area.
    loads[0].force[0] = 0.3 * G * MASS;
    let probe = {
        let mut s =
            StressSolver::new(graph.clone(), nodes.clone(), unbreakable(), settings(50)).unwrap();
        s.solve(&loads).unwrap();
        s.stresses()[0]
    };
    // The weight (and the bend of the push) press the joint shut.
    assert!(
        probe.compression >= G * MASS && probe.shear > 0.0,
        "{probe:?}"
    );
    let never = StressLimits {
        elastic: f64::INFINITY,
        fatal: f64::INFINITY,
    };
    // A shear limit below the push (and below the bend the push adds about the joint).
    let cohesion = StressLimits {
        elastic: 0.5 * probe.shear,
        fatal: 0.5 * probe.shear,
    };
    let material = |friction| StressMaterial {
        compression: never,
        tension: never,
        shear: cohesion,
        friction,
    };
    let broken = |friction| {
        let mut s = StressSolver::new(
            graph.clone(),
            nodes.clone(),
            material(friction),
            settings(50),
        )
        .unwrap();
        s.step(&loads).unwrap().broken
    };
    assert_eq!(broken(0.0), vec![0], "no friction: the joint slides");
    // 0.6 · σ_c adds at least 0.6·m·g to the limit, more than the shear.
    assert!(
        broken(0.6).is_empty(),
        "with friction the pressed joint holds"
    );
}
