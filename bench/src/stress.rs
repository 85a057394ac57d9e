//! The stress solver beside Blast's (`blast-stress-solver`, a Rust binding of NVIDIA
//! Blast's C++ `StressProcessor`) on the same bonded lattice and loads.

use blast_stress_solver::{
    StressBondDesc, StressDataParams, StressImpulse, StressNodeDesc, StressProcessor,
    StressSolverParams, StressVelocity, Vec3,
};
use shardkit::{Bond, BondImpulse, NodeLoad, StressNode, WORLD};

/// Mass of a unit cube of concrete.
const MASS: f64 = 2400.0;

/// A block of `nx × ny × nz` unit cubes bonded face to face, then across the diagonals of
/// the xy faces until there are `bonds` bonds (or every diagonal is used), with the bottom
/// layer anchored to the ground.
pub fn lattice(nx: usize, ny: usize, nz: usize, bonds: usize) -> (Vec<StressNode>, Vec<Bond>) {
    let id = |x: usize, y: usize, z: usize| ((z * ny + y) * nx + x) as u32;
    let mut nodes = Vec::with_capacity(nx * ny * nz);
    let mut out = Vec::new();
    let centre = |x: usize, y: usize, z: usize| [x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5];
    let join = |out: &mut Vec<Bond>, a: [usize; 3], c: [usize; 3], area: f64| {
        let (pa, pc) = (centre(a[0], a[1], a[2]), centre(c[0], c[1], c[2]));
        let d = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        out.push(Bond {
            fragments: [id(a[0], a[1], a[2]), id(c[0], c[1], c[2])],
            area,
            centroid: [
                (pa[0] + pc[0]) / 2.0,
                (pa[1] + pc[1]) / 2.0,
                (pa[2] + pc[2]) / 2.0,
            ],
            normal: [d[0] / len, d[1] / len, d[2] / len],
        });
    };
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                nodes.push(StressNode {
                    centroid: centre(x, y, z),
                    mass: MASS,
                    inertia: MASS / 6.0,
                });
                if x > 0 {
                    join(&mut out, [x - 1, y, z], [x, y, z], 1.0);
                }
                if y > 0 {
                    join(&mut out, [x, y - 1, z], [x, y, z], 1.0);
                } else {
                    out.push(Bond {
                        fragments: [id(x, 0, z), WORLD],
                        area: 1.0,
                        centroid: [x as f64 + 0.5, 0.0, z as f64 + 0.5],
                        normal: [0.0, -1.0, 0.0],
                    });
                }
                if z > 0 {
                    join(&mut out, [x, y, z - 1], [x, y, z], 1.0);
                }
            }
        }
    }
    'diagonals: for z in 0..nz {
        for y in 1..ny {
            for x in 1..nx {
                for (a, c) in [
                    ([x - 1, y - 1, z], [x, y, z]),
                    ([x, y - 1, z], [x - 1, y, z]),
                ] {
                    if out.len() >= bonds {
                        break 'diagonals;
                    }
                    join(&mut out, a, c, 0.1);
                }
            }
        }
    }
    (nodes, out)
}

/// Gravity on every node, and a push of `push` newtons on node `at`.
pub fn loads(nodes: &[StressNode], at: usize, push: [f64; 3]) -> Vec<NodeLoad> {
    nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let mut force = [0.0, -9.81 * n.mass, 0.0];
            if i == at {
                force = [force[0] + push[0], force[1] + push[1], force[2] + push[2]];
            }
            NodeLoad {
                force,
                torque: [0.0; 3],
            }
        })
        .collect()
}

/// Blast's processor for the same structure: the world is one more node, of zero mass.
///
/// # Errors
/// When Blast refuses the structure.
pub fn blast_processor(nodes: &[StressNode], bonds: &[Bond]) -> Result<StressProcessor, String> {
    let v = |p: [f64; 3]| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
    let world = nodes.len() as u32;
    let mut descs: Vec<StressNodeDesc> = nodes
        .iter()
        .map(|n| StressNodeDesc {
            com: v(n.centroid),
            mass: n.mass as f32,
            inertia: n.inertia as f32,
        })
        .collect();
    descs.push(StressNodeDesc {
        com: Vec3::new(0.0, -1.0, 0.0),
        mass: 0.0,
        inertia: 0.0,
    });
    let bonds: Vec<StressBondDesc> = bonds
        .iter()
        .map(|b| StressBondDesc {
            centroid: v(b.centroid),
            node0: b.fragments[0],
            node1: if b.fragments[1] == WORLD {
                world
            } else {
                b.fragments[1]
            },
        })
        .collect();
    StressProcessor::new(&descs, &bonds, StressDataParams::default())
        .ok_or_else(|| "Blast's StressProcessor refused the structure".to_string())
}

/// Blast's inputs: each node's acceleration under its load (the world's is zero).
pub fn blast_velocities(nodes: &[StressNode], loads: &[NodeLoad]) -> Vec<StressVelocity> {
    let v =
        |p: [f64; 3], s: f64| Vec3::new((p[0] * s) as f32, (p[1] * s) as f32, (p[2] * s) as f32);
    let mut out: Vec<StressVelocity> = nodes
        .iter()
        .zip(loads)
        .map(|(n, l)| StressVelocity {
            ang: v(l.torque, 1.0 / n.inertia),
            lin: v(l.force, 1.0 / n.mass),
        })
        .collect();
    out.push(StressVelocity::default());
    out
}

/// One solve of Blast's: `iterations` at most, warm-started from `impulses` when `warm`.
pub fn blast_solve(
    processor: &mut StressProcessor,
    impulses: &mut [StressImpulse],
    velocities: &[StressVelocity],
    iterations: u32,
    warm: bool,
) {
    let params = StressSolverParams {
        max_iterations: iterations,
        tolerance: 1e-6,
        warm_start: warm,
    };
    // Blast returns an error code when it stops at `iterations` before its tolerance; the
    // impulses are its answer either way.
    let _ = processor.solve(impulses, velocities, params, false);
}

/// Blast's impulses in shardkit's terms (force and torque on the bond's first node).
/// Blast's angular part is the torque on the second node (its coupling subtracts the
/// lever's cross product where shardkit adds it), so it changes sign.
pub fn blast_impulses(impulses: &[StressImpulse]) -> Vec<BondImpulse> {
    let d = |v: Vec3| [f64::from(v.x), f64::from(v.y), f64::from(v.z)];
    impulses
        .iter()
        .map(|j| BondImpulse {
            force: d(j.lin),
            torque: d(j.ang).map(|t| -t),
        })
        .collect()
}
