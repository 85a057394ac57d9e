//! Structures in the world (issue 15): islands of bonded fragments as bodies, fixed while
//! anchored; splits that conserve mass and momentum; no creep while standing; the same
//! seed giving the same world; typed errors for bad structures.

use shardkit::{builtin, plane_split, Anchor, Bond, CutOptions, Plane, Solid};
use shardkit_rapier::{
    scene, DestructionWorld, ObjectKind, StructureId, StructureMaterial, StructureOnHit,
    StructureParts, WorldError, WorldOptions,
};

const IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

fn world() -> DestructionWorld {
    let mut w = DestructionWorld::new(WorldOptions::default()).unwrap();
    w.add_static_box([0.0, -0.5, 0.0], [20.0, 0.5, 20.0])
        .unwrap();
    w
}

/// A 2 × 1 × 1 box (x from -1 to 1, y from 0 to 1) cut at x = 0 into two cubes that share
/// one cap face.
fn two_halves() -> Vec<Solid> {
    let bar = builtin::cube(1.0)
        .map_positions(|p| [p[0] * 2.0, p[1] + 0.5, p[2]])
        .unwrap();
    let plane = Plane::new([0.0; 3], [1.0, 0.0, 0.0]).unwrap();
    let split = plane_split(&bar, &plane, &CutOptions::default()).unwrap();
    // Left (x < 0) first.
    [split.below, split.above]
        .into_iter()
        .map(|m| Solid::new(m.unwrap()).unwrap())
        .collect()
}

fn centroid_x(s: &Solid) -> f64 {
    shardkit::mass_properties(s.mesh()).centroid[0]
}

/// Each fragment's centre of mass in the world, by node (NaN for a node without a body).
fn node_positions(w: &DestructionWorld, id: StructureId) -> Vec<[f32; 3]> {
    let st = w.structure(id).unwrap();
    let islands = st.solver.graph().islands();
    st.fragments
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let Some(o) = st.islands.get(&islands[i]).and_then(|o| w.object(*o)) else {
                return [f32::NAN; 3];
            };
            let c = f.mass.centroid.map(|x| x as f32);
            let (t, q) = o.pose;
            let q = shardkit_rapier::rapier3d::math::Rotation::from_array(q);
            let p = q * shardkit_rapier::rapier3d::math::Vector::from_array(c);
            [p.x + t[0], p.y + t[1], p.z + t[2]]
        })
        .collect()
}

/// Runs the structure scene `name` (seed 1) for `steps` steps; returns each fragment's
/// centroid before and after (NaN for one whose body is gone) and whether its island is
/// fixed at the end.
fn run_structure_scene(name: &str, steps: u64) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<bool>) {
    let mut s = scene(name, 1).unwrap();
    let id = s.world.structures().next().unwrap().id;
    let start = node_positions(&s.world, id);
    for _ in 0..steps {
        s.step();
    }
    let end = node_positions(&s.world, id);
    let st = s.world.structure(id).unwrap();
    let graph = st.solver.graph();
    let fixed = (0..st.fragments.len())
        .map(|node| {
            st.islands
                .get(&graph.island_of(node as u32))
                .and_then(|o| s.world.object(*o))
                .is_some_and(|o| s.world.physics().bodies[o.body].is_fixed())
        })
        .collect();
    (start, end, fixed)
}

fn distance(a: [f32; 3], b: [f32; 3]) -> f32 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>().sqrt()
}

/// Two halves bonded at x = 0, the left one anchored by a box around its far end, lifted
/// 2 m off the floor.
fn cantilever(w: &mut DestructionWorld) -> StructureId {
    let halves = two_halves();
    assert!(centroid_x(&halves[0]) < centroid_x(&halves[1]));
    let parts = StructureParts {
        fragments: halves,
        anchors: vec![Anchor::Box {
            min: [-1.1, -0.1, -0.6],
            max: [-0.9, 1.1, 0.6],
        }],
        ..Default::default()
    };
    w.add_structure(
        parts,
        [0.0, 2.0, 0.0],
        IDENTITY,
        StructureMaterial::default(),
    )
    .unwrap()
}

#[test]
fn cutting_the_one_bond_lets_the_unsupported_half_fall_and_the_anchored_one_stay() {
    let mut w = world();
    let id = cantilever(&mut w);
    let st = w.structure(id).unwrap();
    let graph = st.solver.graph();
    let between: Vec<u32> = (0..graph.bonds().len() as u32)
        .filter(|&b| graph.bonds()[b as usize].fragments[1] != shardkit::WORLD)
        .collect();
    assert_eq!(between.len(), 1, "one bond between the halves");
    assert_eq!(st.islands.len(), 1, "one island, one body");
    let body = *st.islands.values().next().unwrap();
    assert_eq!(w.object(body).unwrap().kind, ObjectKind::Structure);
    // A cube of 1 m³ of concrete hanging off a bond of 1 m²: it holds.
    for _ in 0..60 {
        let r = w.step();
        assert_eq!(r.bonds_broken, 0);
        assert_eq!(r.islands, 1);
    }
    let before = node_positions(&w, id);
    let splits = w.break_bonds(id, &between).unwrap();
    assert_eq!(splits.len(), 1);
    assert_eq!(splits[0].fragments.len(), 2, "the island split in two");
    for _ in 0..60 {
        w.step();
    }
    let after = node_positions(&w, id);
    assert_eq!(
        before[0], after[0],
        "the anchored half does not move at all"
    );
    assert!(
        after[1][1] < before[1][1] - 1.0,
        "the free half falls: {:?} -> {:?}",
        before[1],
        after[1]
    );
    let free = w.structure(id).unwrap();
    let free_body = free.islands[&free.solver.graph().island_of(1)];
    assert_eq!(w.object(free_body).unwrap().kind, ObjectKind::Fragment);
}

/// The two halves, unanchored, at `at`.
fn unanchored(w: &mut DestructionWorld, at: [f32; 3]) -> StructureId {
    let parts = StructureParts {
        fragments: two_halves(),
        ..Default::default()
    };
    w.add_structure(parts, at, IDENTITY, StructureMaterial::default())
        .unwrap()
}

#[test]
fn an_unanchored_structure_is_one_dynamic_body_and_falls_whole() {
    let mut w = world();
    let id = unanchored(&mut w, [0.0, 3.0, 0.0]);
    let before = node_positions(&w, id);
    for _ in 0..30 {
        w.step();
    }
    let after = node_positions(&w, id);
    let drops = [before[0][1] - after[0][1], before[1][1] - after[1][1]];
    assert!(drops[0] > 0.5, "it falls: {drops:?}");
    assert!((drops[0] - drops[1]).abs() < 1e-4, "as one body: {drops:?}");
}

#[test]
fn a_split_of_a_moving_island_conserves_mass_and_momentum() {
    let mut w = DestructionWorld::new(WorldOptions {
        gravity: [0.0; 3],
        ..Default::default()
    })
    .unwrap();
    let id = unanchored(&mut w, [0.0, 3.0, 0.0]);
    let st = w.structure(id).unwrap();
    let body = *st.islands.values().next().unwrap();
    w.set_velocity(body, [1.0, 2.0, -0.5], [0.3, -1.0, 2.0])
        .unwrap();
    w.step();
    let splits = w.break_bonds(id, &[0]).unwrap();
    assert_eq!(splits.len(), 1);
    let s = &splits[0];
    assert_eq!(s.fragments.len(), 2);
    assert!((s.mass_after - s.mass_before).abs() <= 1e-9 * s.mass_before);
    let scale: f64 = s.momentum_before.iter().map(|p| p.abs()).sum();
    for k in 0..3 {
        let gap = s.momentum_after[k] - s.momentum_before[k];
        assert!(
            gap.abs() <= 1e-5 * scale,
            "momentum {k}: {:?} -> {:?}",
            s.momentum_before,
            s.momentum_after
        );
    }
    // And the world's own tally agrees after a step.
    let momentum: f64 = s
        .fragments
        .iter()
        .map(|o| {
            let v = w.object(*o).unwrap();
            v.mass * v.linvel[1] as f64
        })
        .sum();
    assert!((momentum - s.momentum_before[1]).abs() <= 1e-5 * scale);
}

/// Issue 15: a structure that stands keeps standing for 20 s, nothing moving more than
/// 1 mm: a fractured wall anchored on the floor, and a bonded pair resting on it unanchored.
#[test]
fn standing_structures_stay_put_for_20_seconds() {
    let mut w = world();
    let wall = builtin::cube(1.0)
        .map_positions(|p| [p[0] * 3.0, (p[1] + 0.5) * 2.0, p[2] * 0.3])
        .unwrap();
    let pieces = shardkit::fracture(
        &Solid::new(wall).unwrap(),
        &shardkit::Method::Voronoi(shardkit::VoronoiOptions {
            sites: shardkit::Sites::Uniform { count: 40 },
            seed: 3,
            caps: Default::default(),
            parallel: false,
        }),
    )
    .unwrap();
    let wall_id = w
        .add_structure(
            StructureParts {
                fragments: pieces.into_iter().map(|f| f.solid).collect(),
                anchor_to_statics: true,
                ..Default::default()
            },
            [0.0; 3],
            IDENTITY,
            StructureMaterial::default(),
        )
        .unwrap();
    let resting = unanchored(&mut w, [0.0, 0.0, 3.0]);
    let anchored = w.structure(wall_id).unwrap();
    assert_eq!(anchored.islands.len(), 1, "the wall is one island");
    let body = *anchored.islands.values().next().unwrap();
    assert!(!w.physics().bodies[w.object(body).unwrap().body].is_dynamic());
    let start = [node_positions(&w, wall_id), node_positions(&w, resting)];
    let mut solves = 0;
    for _ in 0..1200 {
        let r = w.step();
        assert_eq!(r.bonds_broken, 0, "step {}: a bond broke", r.step);
        assert!(r.residual.is_finite(), "residual {}", r.residual);
        if r.residual > 0.0 {
            solves += 1;
            // The solve goes on over steps from its warm start until it converges.
            assert!(
                r.step < 60 || r.residual < 1e-5,
                "step {}: residual {}",
                r.step,
                r.residual
            );
        }
    }
    assert!(solves > 0);
    let end = [node_positions(&w, wall_id), node_positions(&w, resting)];
    for (a, b) in start.iter().zip(&end) {
        for (p, q) in a.iter().zip(b) {
            assert!(distance(*p, *q) <= 1e-3, "moved from {p:?} to {q:?}");
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_structure_scene() {
    for name in ["wall-collapse", "bridge", "glass-frame"] {
        let run = |seed| {
            let mut s = scene(name, seed).unwrap();
            let mut broken = 0;
            for _ in 0..90 {
                broken = s.step().bonds_broken;
            }
            (s.world.state_hash(), broken)
        };
        let (a, broken) = run(5);
        assert_eq!(a, run(5).0, "{name}");
        assert!(broken > 0, "{name}: the shot breaks bonds");
        // The wall's bricks are laid the same for every seed; the other scenes' pieces
        // are Voronoi cells of seeded sites.
        if name != "wall-collapse" {
            assert_ne!(a, run(6).0, "{name}: another seed, another structure");
        }
    }
}

/// The glass pane in its frame: the shot breaks bonds near it, and shards at the rim stay
/// where they were, held by the frame.
#[test]
fn glass_frame_keeps_its_rim() {
    let mut s = scene("glass-frame", 0).unwrap();
    let id = s.world.structures().next().unwrap().id;
    let before = node_positions(&s.world, id);
    for _ in 0..120 {
        s.step();
    }
    let after = node_positions(&s.world, id);
    let st = s.world.structure(id).unwrap();
    assert!(st.bonds_broken > 0);
    let anchored: Vec<usize> = st
        .solver
        .graph()
        .bonds()
        .iter()
        .enumerate()
        .filter(|(b, bond)| {
            bond.fragments[1] == shardkit::WORLD && st.solver.graph().is_alive(*b as u32)
        })
        .map(|(_, bond)| bond.fragments[0] as usize)
        .collect();
    assert!(!anchored.is_empty(), "rim shards keep their anchors");
    for i in anchored {
        assert_eq!(before[i], after[i], "rim shard {i} stays in the frame");
    }
    let fallen = before
        .iter()
        .zip(&after)
        .filter(|(a, b)| b[1].is_nan() || b[1] <= a[1] - 0.3)
        .count();
    assert!(fallen > 0, "the shards the ball broke free fall");
}

#[test]
fn bad_structures_get_typed_errors() {
    let mut w = world();
    let material = StructureMaterial::default();
    let empty = StructureParts::default();
    assert!(matches!(
        w.add_structure(empty, [0.0; 3], IDENTITY, material.clone()),
        Err(WorldError::InvalidOption(_))
    ));
    let nan = StructureParts {
        fragments: two_halves(),
        ..Default::default()
    };
    assert!(matches!(
        w.add_structure(
            nan.clone(),
            [f32::NAN, 0.0, 0.0],
            IDENTITY,
            material.clone()
        ),
        Err(WorldError::InvalidOption(_))
    ));
    let bad_bond = StructureParts {
        fragments: two_halves(),
        bonds: Some(vec![Bond {
            fragments: [0, 7],
            area: 1.0,
            centroid: [0.0; 3],
            normal: [1.0, 0.0, 0.0],
        }]),
        ..Default::default()
    };
    assert!(matches!(
        w.add_structure(bad_bond, [0.0; 3], IDENTITY, material.clone()),
        Err(WorldError::Bonds(_))
    ));
    let weak = StructureMaterial {
        toughness: 0.0,
        ..material.clone()
    };
    assert!(matches!(
        w.add_structure(nan.clone(), [0.0; 3], IDENTITY, weak),
        Err(WorldError::InvalidOption(_))
    ));
    let id = w.add_structure(nan, [0.0; 3], IDENTITY, material).unwrap();
    assert!(matches!(
        w.break_bonds(id, &[99]),
        Err(WorldError::InvalidOption(_))
    ));
    assert!(matches!(
        w.break_bonds(StructureId(99), &[0]),
        Err(WorldError::UnknownStructure(_))
    ));
}

/// Issue 15, files: a structure fractured ahead of time, written with its bonds to a GLB
/// (as `shardkit fracture --bonds` does), read back with `shardkit_io::read_fractured`,
/// stands in the world with the bonds it was written with.
#[test]
fn a_prefractured_structure_comes_back_from_a_glb_with_its_bonds() {
    use shardkit_io::{read_fractured, write_gltf, Group, Piece, Scene};
    let cube = Solid::new(builtin::cube(1.0)).unwrap();
    let frags = shardkit::fracture(
        &cube,
        &shardkit::Method::Planar(shardkit::PlanarOptions {
            pieces: 6,
            ..Default::default()
        }),
    )
    .unwrap();
    let meshes: Vec<&shardkit::Mesh> = frags.iter().map(|f| f.mesh()).collect();
    let mut bonds = shardkit::fragment_bonds(&meshes, &Default::default());
    let ground = Plane::new([0.0, -0.49, 0.0], [0.0, 1.0, 0.0]).unwrap();
    bonds.extend(shardkit::anchor_bonds(&meshes, &[Anchor::Below(ground)]));
    assert!(bonds.iter().any(|b| b.fragments[1] == shardkit::WORLD));
    let group = Group {
        name: "cube".into(),
        pieces: frags
            .iter()
            .enumerate()
            .map(|(i, f)| Piece {
                name: format!("fragment_{i}"),
                mesh: f.mesh(),
                info: None,
                colliders: Vec::new(),
            })
            .collect(),
        bonds: bonds.clone(),
    };
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("structures");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("prefractured.glb");
    write_gltf(&path, &[group], &Scene::single("cube", builtin::cube(1.0))).unwrap();
    let back = read_fractured(&path).unwrap().remove(0);
    assert_eq!(back.bonds, bonds, "the bonds come back to the bit");
    let meshes: Vec<shardkit::Mesh> = back.pieces.into_iter().map(|(_, m)| m).collect();
    let parts = StructureParts::prefractured(meshes, back.bonds).unwrap();
    let mut w = world();
    let id = w
        .add_structure(
            parts,
            [0.0, 0.5, 0.0],
            IDENTITY,
            StructureMaterial::default(),
        )
        .unwrap();
    let st = w.structure(id).unwrap();
    assert_eq!(st.solver.graph().bonds(), &bonds[..]);
    assert_eq!(st.islands.len(), 1, "the bonds hold it together");
    let before = node_positions(&w, id);
    for _ in 0..120 {
        assert_eq!(w.step().bonds_broken, 0);
    }
    assert_eq!(before, node_positions(&w, id), "anchored, it does not move");
}

/// `wall-collapse` (issue 15): the four shots knock the bricks of the wall's lower middle
/// out of it (they slide out past their neighbours, whose colliders leave a gap); the
/// panel above the hole, held to the side panels by the head joints of its movement
/// joints alone, lets go and falls; the side panels stand where they were (nine in ten
/// of their bricks within 5 cm).
#[test]
fn wall_collapse_the_part_above_falls_and_the_sides_stand() {
    let (start, end, _) = run_structure_scene("wall-collapse", 300);
    let (mut shot, mut out, mut above, mut fell, mut side, mut standing) = (0, 0, 0, 0, 0, 0);
    for (p, q) in start.iter().zip(&end) {
        let moved = distance(*p, *q);
        if p[0].abs() < 0.5 {
            if p[1] < 1.0 {
                shot += 1;
                out += usize::from(moved > 0.2);
            } else {
                above += 1;
                fell += usize::from(p[1] - q[1] > 0.2);
            }
        }
        if p[0].abs() > 1.0 {
            side += 1;
            standing += usize::from(moved < 0.05);
        }
    }
    assert!(shot > 0 && above > 0 && side > 0);
    assert!(
        out * 10 >= shot * 9,
        "{out} of the {shot} shot bricks left the wall"
    );
    assert!(
        fell * 10 >= above * 9,
        "{fell} of the {above} bricks above the hole fell"
    );
    // A falling brick may knock one at the panels' edges.
    assert!(
        standing * 10 >= side * 9,
        "{standing} of the {side} side bricks stand"
    );
}

/// A wall added whole becomes a structure at its first hard hit (issue 15: fragments made
/// "at the first hit"): it stands as one fixed body under its own weight; the ball's hit
/// breaks it into its Voronoi pieces, bonded and anchored, wears the bonds near the hit
/// and knocks pieces out; the structure's mass is the wall's.
#[test]
fn a_wall_becomes_a_structure_at_its_first_hard_hit() {
    let mut w = world();
    let wall = builtin::cube(1.0)
        .map_positions(|p| [p[0] * 3.0, (p[1] + 0.5) * 2.0, p[2] * 0.3])
        .unwrap();
    let parts = StructureOnHit {
        solid: Solid::new(wall).unwrap(),
        method: shardkit::Method::Voronoi(shardkit::VoronoiOptions {
            sites: shardkit::Sites::Uniform { count: 30 },
            seed: 2,
            caps: Default::default(),
            parallel: false,
        }),
        anchors: Vec::new(),
        anchor_to_statics: true,
    };
    let material = StructureMaterial {
        impact_strength: 20_000.0,
        impact_radius: 0.6,
        ..Default::default()
    };
    let object = w
        .add_structure_on_hit(parts, [0.0; 3], IDENTITY, material)
        .unwrap();
    let body = w.object(object).unwrap().body;
    assert!(w.physics().bodies[body].is_fixed(), "the floor anchors it");
    let mass = w.object(object).unwrap().mass;
    for _ in 0..30 {
        w.step();
    }
    assert!(w.object(object).is_some() && w.structures().next().is_none());
    w.spawn_projectile([0.0, 0.6, 3.0], [0.0, 0.0, -30.0], 0.2, 7800.0)
        .unwrap();
    let mut broken = 0;
    for _ in 0..60 {
        broken = broken.max(w.step().bonds_broken);
    }
    assert!(w.object(object).is_none(), "the whole wall is gone");
    let st = w.structures().next().expect("the hit made a structure");
    assert_eq!(st.fragments.len(), 30);
    assert!(broken > 0, "the hit wore bonds through");
    let total: f64 = st
        .fragments
        .iter()
        .map(|f| f.mass.volume * StructureMaterial::default().density)
        .sum();
    // The pieces keep the volume to the fracture's 1e-6 (their cut vertices are f32).
    assert!((total - mass).abs() <= 1e-6 * mass, "{total} != {mass}");
    let (mut fixed, mut moving) = (0, 0);
    for o in st.islands.values().filter_map(|o| w.object(*o)) {
        if w.physics().bodies[o.body].is_fixed() {
            fixed += 1;
        } else {
            moving += 1;
        }
    }
    assert!(fixed >= 1 && moving >= 1, "{fixed} fixed, {moving} moving");
}

/// A unit cube standing on the floor, at the origin.
fn floor_cube() -> Solid {
    let cube = builtin::cube(1.0).map_positions(|p| [p[0], p[1] + 0.5, p[2]]);
    Solid::new(cube.unwrap()).unwrap()
}

/// A hit below the impact strength leaves a waiting structure whole.
#[test]
fn a_soft_hit_leaves_a_waiting_structure_whole() {
    let mut w = world();
    let parts = StructureOnHit {
        solid: floor_cube(),
        method: shardkit::Method::Voronoi(Default::default()),
        anchors: Vec::new(),
        anchor_to_statics: true,
    };
    let material = StructureMaterial {
        impact_strength: 1e9,
        ..Default::default()
    };
    let object = w
        .add_structure_on_hit(parts, [0.0; 3], IDENTITY, material)
        .unwrap();
    w.spawn_projectile([0.0, 0.5, 3.0], [0.0, 0.0, -10.0], 0.1, 1000.0)
        .unwrap();
    for _ in 0..60 {
        w.step();
    }
    assert!(w.object(object).is_some());
    assert!(w.structures().next().is_none());
}

/// `bridge` (issue 15): the ball breaks the span's middle out and it falls; each half,
/// anchored at its end, hangs on as a cantilever (the concrete carries its weight).
#[test]
fn bridge_loses_its_middle_and_its_halves_hang_on() {
    let (start, end, fixed) = run_structure_scene("bridge", 300);
    let (mut middle, mut fell, mut ends, mut hanging) = (0, 0, 0, 0);
    for (node, (p, q)) in start.iter().zip(&end).enumerate() {
        if p[0].abs() < 0.5 {
            middle += 1;
            fell += usize::from(p[1] - q[1] > 1.0);
        } else if p[0].abs() > 2.5 {
            ends += 1;
            hanging += usize::from(fixed[node]);
        }
    }
    assert!(
        middle > 0 && fell * 2 >= middle,
        "{fell} of {middle} middle pieces fell"
    );
    assert_eq!(hanging, ends, "the halves' outer parts hang on");
}

/// A waiting structure whose method gives no pieces (its only site lies outside it)
/// stays whole at a hard hit, and waits no longer: a second hit leaves it whole too.
#[test]
fn a_waiting_structure_that_cannot_break_stays_whole() {
    let mut w = world();
    let parts = StructureOnHit {
        solid: floor_cube(),
        method: shardkit::Method::Voronoi(shardkit::VoronoiOptions {
            sites: shardkit::Sites::Given(vec![[50.0, 50.0, 50.0]]),
            ..Default::default()
        }),
        anchors: Vec::new(),
        anchor_to_statics: true,
    };
    let material = StructureMaterial {
        impact_strength: 1000.0,
        ..Default::default()
    };
    let object = w
        .add_structure_on_hit(parts, [0.0; 3], IDENTITY, material)
        .unwrap();
    for shot in 0..2 {
        w.spawn_projectile([0.0, 0.5, 3.0], [0.0, 0.0, -30.0], 0.15, 7800.0)
            .unwrap();
        for _ in 0..40 {
            w.step();
        }
        assert!(w.object(object).is_some(), "shot {shot}: the cube is whole");
        assert!(w.structures().next().is_none());
    }
}
