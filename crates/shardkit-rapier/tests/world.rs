//! The destruction world's properties: no NaN, nothing through the floor, mass and
//! momentum conserved at every fracture, determinism, budgets, re-fracture policy,
//! damage states, pre-fractured swaps, decals and projectiles.

use shardkit::{builtin, check_closed, fracture, plane_split, BreakPolicy, CutOptions, Method};
use shardkit::{PlanarOptions, Plane, Solid};
use shardkit_rapier::{
    run_scene, run_scene_with_delay, scene, scene_with_delay, Breakage, Budgets, ColliderKind,
    DamageStates, Debris, DecalStyle, DestructionWorld, Material, Motion, ObjectId, ObjectKind,
    StepReport, TinyFragments, WorldError, WorldEvent, WorldOptions, SCENE_NAMES,
};
use std::sync::Arc;

const IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];
const FLOOR_HALF: f32 = 20.0;

fn world(budgets: Budgets) -> DestructionWorld {
    let mut w = DestructionWorld::new(WorldOptions {
        budgets,
        ..Default::default()
    })
    .unwrap();
    w.add_static_box([0.0, -0.5, 0.0], [FLOOR_HALF, 0.5, FLOOR_HALF])
        .unwrap();
    w
}

fn cube(size: f32) -> Solid {
    Solid::new(builtin::cube(size)).unwrap()
}

/// Every object's pose, velocity and mass are finite, and no moving object above the
/// floor has its colliders' lowest point below the floor's top (y = 0) by more than
/// `slack`.
///
/// A body landing at speed v sinks up to v·dt into the floor for a step before the
/// solver pushes it out, and fragments made at that moment start where their parent
/// was; so while things fall the slack is 0.25 (a 0.5 kg tower shard landing at 4 m/s
/// was measured 16 cm deep for one step, then pushed out). At the end it is
/// 6 cm: sleeping fragments sink at most 6 mm (measured up to 4.3 mm; see
/// `sleeping_fragments_rest_on_the_floor`), but fragments still creeping in a pile
/// after 4 s were measured up to 5.9 cm deep (an open problem). A body that falls
/// through goes far below either bound.
fn check_sane(w: &DestructionWorld, what: &str, slack: f32) {
    check_sane_where(w, what, slack, |_| true);
}

fn check_sane_where(
    w: &DestructionWorld,
    what: &str,
    slack: f32,
    only: impl Fn(&shardkit_rapier::ObjectView) -> bool,
) {
    for o in w.objects().filter(|o| only(o)) {
        let finite = o
            .pose
            .0
            .iter()
            .chain(&o.pose.1)
            .chain(&o.linvel)
            .chain(&o.center_of_mass)
            .all(|x| x.is_finite())
            && o.mass.is_finite();
        assert!(finite, "{what}: object {:?} has a NaN or infinity", o.id);
        if o.kind == ObjectKind::Static {
            continue;
        }
        let c = o.center_of_mass;
        if c[0].abs() > FLOOR_HALF || c[2].abs() > FLOOR_HALF {
            continue;
        }
        let physics = w.physics();
        for h in physics.bodies[o.body].colliders() {
            let low = physics.colliders[*h].compute_aabb().mins.y;
            assert!(
                low > -slack,
                "{what}: object {:?} ({:?}, {} meshes, {} colliders, mass {}, velocity {:?}, \
                 asleep {}) is through the floor: lowest point {low}",
                o.id,
                o.kind,
                o.meshes.len(),
                physics.bodies[o.body].colliders().len(),
                o.mass,
                o.linvel,
                o.sleeping
            );
        }
    }
}

fn check_fracture_conserves(r: &StepReport, what: &str) {
    for f in r.fractures.iter().chain(&r.splits) {
        let total = f.mass_after + f.culled_mass;
        assert!(
            (total - f.mass_before).abs() <= 1e-5 * f.mass_before,
            "{what}: mass {} before, {} + {} culled after",
            f.mass_before,
            f.mass_after,
            f.culled_mass
        );
        if f.culled_mass == 0.0 {
            let scale: f64 = (0..3)
                .map(|k| f.momentum_before[k].abs() + f.impulse_added[k].abs())
                .sum::<f64>()
                .max(1e-3 * f.mass_before);
            for k in 0..3 {
                let gap = f.momentum_after[k] - f.momentum_before[k] - f.impulse_added[k];
                assert!(
                    gap.abs() <= 1e-4 * scale,
                    "{what}: momentum {k}: before {:?}, after {:?}, added {:?}",
                    f.momentum_before,
                    f.momentum_after,
                    f.impulse_added
                );
            }
        }
    }
}

#[test]
fn every_scene_stays_finite_above_the_floor_and_conserves_mass_and_momentum() {
    for name in SCENE_NAMES {
        let mut s = scene(name, 3).unwrap();
        let mut fractures = 0;
        for _ in 0..240 {
            let r = s.step();
            // A structure's bonds breaking counts as a fracture.
            fractures += r.fractures.len() + r.splits.len() + usize::from(r.bonds_broken > 0);
            check_fracture_conserves(&r, name);
            check_sane(&s.world, name, 0.25);
        }
        check_sane(&s.world, name, 0.06);
        assert!(fractures >= 1, "{name}: nothing broke in 4 s");
    }
}

/// Issue 14: with fracture jobs, the scenes keep every property above, and each object's
/// fragments replace it exactly `fracture_delay` steps after its job started.
#[test]
fn fracture_jobs_keep_the_scenes_sane_and_swap_at_the_configured_step() {
    for (name, delay) in [("bunny-drop", 1u64), ("wall-shot", 2), ("glass-pane", 3)] {
        let mut s = scene_with_delay(name, 3, delay as u32).unwrap();
        let mut started: Vec<(u64, ObjectId)> = Vec::new();
        let mut swaps = 0;
        for _ in 0..240 {
            let r = s.step();
            started.extend(r.jobs_started.iter().map(|&id| (r.step, id)));
            for f in &r.fractures {
                assert!(
                    started.contains(&(r.step - delay, f.object)),
                    "{name}: {:?} swapped at step {} without a job {delay} steps before",
                    f.object,
                    r.step
                );
                swaps += 1;
            }
            // Every job ends at its step: the ones in flight are those not yet due.
            let due_later = started
                .iter()
                .filter(|&&(at, _)| at + delay > r.step)
                .count();
            assert_eq!(r.jobs_in_flight, due_later, "{name}: step {}", r.step);
            check_fracture_conserves(&r, name);
            check_sane(&s.world, name, 0.25);
        }
        check_sane(&s.world, name, 0.06);
        assert!(swaps >= 1, "{name}: nothing broke in 4 s");
    }
}

/// Issue 14: a job's result does not depend on the threads that computed it, nor on
/// whether the step had to wait for it; and a delay changes the world only by when the
/// fragments come.
#[test]
fn fracture_jobs_give_the_same_world_on_one_two_and_four_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| run_scene_with_delay("wall-shot", 150, 5, 2).unwrap())
    };
    let one = run(1);
    let fractures: usize = one.steps.iter().map(|s| s.report.fractures.len()).sum();
    assert!(fractures >= 1);
    for threads in [2, 4] {
        assert_eq!(run(threads).hash, one.hash, "{threads} threads");
    }
    assert_ne!(run_scene("wall-shot", 150, 5).unwrap().hash, one.hash);
}

/// Issue 13: fragments with containing hulls (every vertex of a fragment inside its
/// collider, at most 32 vertices) break, fall and come to rest above the floor.
#[test]
fn containing_hull_colliders_hold_the_fragments_above_the_floor() {
    let mut w = world(Budgets::default());
    let material = Material {
        density: 500.0,
        strength: 1e9,
        breakage: Breakage::Voronoi {
            pieces: 12,
            radius: 0.5,
            falloff: 0.0,
        },
        collider: ColliderKind::ContainingHull { max_points: 32 },
        ..Default::default()
    };
    // The built-in bunny, about 0.5 m tall, standing 0.2 m above the floor.
    let small = builtin::bunny().map_positions(|p| p.map(|c| c * 0.05));
    let bunny = Solid::new(small.unwrap()).unwrap();
    let id = w
        .add_destructible(bunny, [0.0, 0.2, 0.0], IDENTITY, Motion::Dynamic, material)
        .unwrap();
    let c = w.object(id).unwrap().center_of_mass;
    w.break_at(id, c, [0.0; 3]).unwrap();
    let r = w.step();
    assert_eq!(r.fractures.len(), 1, "the bunny did not break");
    check_fracture_conserves(&r, "containing hulls");
    assert!(r.fractures[0].fragments.len() >= 6);
    for _ in 0..240 {
        w.step();
        check_sane(&w, "containing hulls", 0.25);
    }
    check_sane(&w, "containing hulls", 0.06);
}

/// Issue 14: a job whose object is removed before its step leaves nothing behind.
#[test]
fn a_fracture_job_of_a_removed_object_is_dropped() {
    let mut s = scene_with_delay("wall-shot", 3, 3).unwrap();
    let mut removed = None;
    for _ in 0..240 {
        let r = s.step();
        if removed.is_none() {
            if let Some(&id) = r.jobs_started.first() {
                s.world.remove(id).unwrap();
                removed = Some((id, r.step));
            }
        }
        for f in &r.fractures {
            assert_ne!(
                Some(f.object),
                removed.map(|r| r.0),
                "a removed object broke"
            );
        }
        check_sane(&s.world, "wall-shot", 0.25);
    }
    assert!(removed.is_some(), "no job started");
}

/// A world of `options` with the floor and a fixed 0.5 m cube at y = 1 (density 1000,
/// unbreakable by contact), broken at its centre into `pieces` planar pieces, which
/// appear at the next step.
fn broken_cube_on_floor(options: WorldOptions, pieces: usize) -> DestructionWorld {
    let mut w = DestructionWorld::new(options).unwrap();
    w.add_static_box([0.0, -0.5, 0.0], [FLOOR_HALF, 0.5, FLOOR_HALF])
        .unwrap();
    let material = Material {
        density: 1000.0,
        strength: 1e9,
        breakage: Breakage::Planar {
            pieces,
            radius: 0.1,
            axes: [true; 3],
        },
        ..Default::default()
    };
    let id = w
        .add_destructible(
            cube(0.5),
            [0.0, 1.0, 0.0],
            IDENTITY,
            Motion::Fixed,
            material,
        )
        .unwrap();
    w.break_at(id, [0.0, 1.0, 0.0], [0.0; 3]).unwrap();
    w
}

#[test]
fn sleeping_fragments_rest_on_the_floor() {
    for seed in 0..4 {
        let options = WorldOptions {
            seed,
            budgets: Budgets {
                remove_after_sleep: None,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut w = broken_cube_on_floor(options, 8);
        let mut r = w.step();
        for _ in 0..400 {
            r = w.step();
        }
        // Rapier's iterative solver can keep a pile of wedges creeping for seconds (an
        // open problem: some seeds leave a piece moving at 0.2 m/s after 6 s, and how
        // many sleep changes with the build's features); the pieces it has put to
        // sleep must rest on the floor.
        assert!(r.fragments >= 4, "seed {seed}: {} fragments", r.fragments);
        check_sane_where(&w, "cube pieces asleep", 0.006, |o| o.sleeping);
        check_sane(&w, "cube pieces", 0.03);
    }
}

/// The most pairs of two fragments' colliders in touch at one step, over `steps` steps
/// of `w`; every step's fracture must conserve mass.
fn most_fragment_contacts(w: &mut DestructionWorld, steps: usize, what: &str) -> usize {
    let mut most = 0;
    for _ in 0..steps {
        let r = w.step();
        check_fracture_conserves(&r, what);
        let fragments: std::collections::HashSet<_> = w
            .objects()
            .filter(|o| o.kind == ObjectKind::Fragment)
            .map(|o| o.body)
            .collect();
        let physics = w.physics();
        let of_fragment = |c: shardkit_rapier::rapier3d::prelude::ColliderHandle| {
            physics.colliders[c]
                .parent()
                .is_some_and(|b| fragments.contains(&b))
        };
        let touching = physics
            .narrow_phase
            .contact_pairs()
            .filter(|p| p.has_any_active_contact())
            .filter(|p| of_fragment(p.collider1) && of_fragment(p.collider2))
            .count();
        most = most.max(touching);
    }
    most
}

/// With `Debris::collide_with_each_other` off, no two fragments touch (the narrow phase
/// has no pair of fragment colliders in contact at any step), yet they land on the floor
/// and rest on it; on, the same pile has many such contacts.
#[test]
fn debris_that_ignores_debris_touches_only_the_world() {
    for collide in [true, false] {
        let what = format!("collide_with_each_other {collide}");
        let options = WorldOptions {
            debris: Debris {
                collide_with_each_other: collide,
            },
            budgets: Budgets {
                remove_after_sleep: None,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut w = broken_cube_on_floor(options, 27);
        let most = most_fragment_contacts(&mut w, 240, &what);
        let fragments = w
            .objects()
            .filter(|o| o.kind == ObjectKind::Fragment)
            .count();
        assert!(fragments >= 20, "{what}: {fragments} fragments");
        if collide {
            assert!(
                most >= fragments / 2,
                "{what}: at most {most} fragment pairs touched"
            );
        } else {
            assert_eq!(most, 0, "{what}: fragments touched each other");
        }
        check_sane(&w, &what, 0.03);
    }
}

#[test]
fn fragment_bodies_carry_their_exact_mass() {
    let mut w = world(Budgets {
        tiny: TinyFragments::Keep,
        ..Default::default()
    });
    let material = Material {
        density: 700.0,
        breakage: Breakage::Planar {
            pieces: 12,
            radius: 0.1,
            axes: [true; 3],
        },
        ..Default::default()
    };
    let id = w
        .add_destructible(
            cube(1.0),
            [0.0, 0.5, 0.0],
            IDENTITY,
            Motion::Dynamic,
            material,
        )
        .unwrap();
    w.break_at(id, [0.1, 0.6, 0.0], [0.0; 3]).unwrap();
    let r = w.step();
    assert_eq!(r.fractures.len(), 1);
    let f = &r.fractures[0];
    assert!(f.fragments.len() >= 12);
    assert!(
        (f.mass_before - 700.0).abs() < 1e-3,
        "cube mass {}",
        f.mass_before
    );
    // Rapier fills in a new body's mass properties at its first step.
    w.step();
    let mut rapier_total = 0.0f64;
    for id in &f.fragments {
        let o = w.object(*id).unwrap();
        let volume: f64 = o.meshes.iter().map(|m| shardkit::volume(m)).sum();
        assert!((o.mass - 700.0 * volume).abs() <= 1e-9 * o.mass.max(1.0));
        let body_mass = w.physics().bodies[o.body].mass() as f64;
        assert!(
            (body_mass - o.mass).abs() <= 1e-5 * o.mass,
            "Rapier's mass {body_mass} against {}",
            o.mass
        );
        rapier_total += body_mass;
        for m in &o.meshes {
            check_closed(m).unwrap();
        }
        assert_eq!(o.depth, 1);
    }
    assert!((rapier_total - 700.0).abs() <= 1e-5 * 700.0);
    assert!(w.object(id).is_none(), "the parent goes in the same step");
}

#[test]
fn fragments_inherit_the_parent_velocity_at_their_centroid() {
    let mut w = DestructionWorld::new(WorldOptions {
        gravity: [0.0; 3],
        ..Default::default()
    })
    .unwrap();
    let material = Material {
        impulse_transfer: 0.0,
        breakage: Breakage::Planar {
            pieces: 8,
            radius: 0.0,
            axes: [true; 3],
        },
        ..Default::default()
    };
    let id = w
        .add_destructible(
            cube(1.0),
            [0.0, 5.0, 0.0],
            IDENTITY,
            Motion::Dynamic,
            material,
        )
        .unwrap();
    // Spin it about y and move it along x, in free fall without gravity.
    w.set_velocity(id, [2.0, 0.0, 0.0], [0.0, 3.0, 0.0])
        .unwrap();
    w.step();
    w.break_at(id, [0.0, 5.0, 0.0], [0.0; 3]).unwrap();
    // The fracture comes after the step's motion: the parent's centre moves by v·dt.
    let before = w.object(id).unwrap().center_of_mass;
    let dt = w.options().dt;
    let parent = [before[0] + 2.0 * dt, before[1], before[2]];
    let r = w.step();
    let f = &r.fractures[0];
    assert!(f.fragments.len() >= 8);
    for fid in &f.fragments {
        let o = w.object(*fid).unwrap();
        let body = &w.physics().bodies[o.body];
        let w_f = body.angvel().to_array();
        assert!((w_f[1] - 3.0).abs() < 1e-3, "angular velocity {w_f:?}");
        // v + ω × r, with r from the parent's centre to the fragment's.
        let c = o.center_of_mass;
        let r = [c[0] - parent[0], c[1] - parent[1], c[2] - parent[2]];
        let expect = [2.0 + 3.0 * r[2], 0.0, -3.0 * r[0]];
        let got = o.linvel;
        for k in 0..3 {
            assert!(
                (got[k] - expect[k]).abs() <= 1e-4,
                "fragment velocity {got:?}, expected {expect:?}"
            );
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_world_and_another_seed_another() {
    for name in ["bunny-drop", "tower"] {
        let a = run_scene(name, 150, 11).unwrap();
        let b = run_scene(name, 150, 11).unwrap();
        assert_eq!(a.hash, b.hash, "{name}: same seed, different worlds");
        let c = run_scene(name, 150, 12).unwrap();
        assert_ne!(a.hash, c.hash, "{name}: the seed changed nothing");
    }
}

#[test]
fn fracture_budget_queues_the_rest() {
    let mut w = world(Budgets {
        fractures_per_step: 1,
        ..Default::default()
    });
    let mut ids = Vec::new();
    for i in 0..4 {
        let id = w
            .add_destructible(
                cube(0.5),
                [i as f32, 0.25, 0.0],
                IDENTITY,
                Motion::Dynamic,
                Material::default(),
            )
            .unwrap();
        ids.push(id);
    }
    for (i, id) in ids.iter().enumerate() {
        w.break_at(*id, [i as f32, 0.3, 0.0], [0.0; 3]).unwrap();
    }
    let mut broken = Vec::new();
    for step in 0..4 {
        let r = w.step();
        assert_eq!(r.fractures.len(), 1, "step {step}: one fracture a step");
        assert_eq!(r.queued, 3 - step, "step {step}: the rest wait");
        broken.push(r.fractures[0].object);
    }
    assert_eq!(broken, ids, "first in, first out");
}

#[test]
fn fragment_cap_removes_the_oldest_and_refuses_what_cannot_fit() {
    let mut w = world(Budgets {
        max_fragments: 30,
        fractures_per_step: 4,
        tiny: TinyFragments::Keep,
        ..Default::default()
    });
    let material = Material {
        breakage: Breakage::Planar {
            pieces: 12,
            radius: 0.1,
            axes: [true; 3],
        },
        ..Default::default()
    };
    let mut ids = Vec::new();
    for i in 0..4 {
        ids.push(
            w.add_destructible(
                cube(0.5),
                [i as f32 * 2.0, 0.25, 0.0],
                IDENTITY,
                Motion::Dynamic,
                material.clone(),
            )
            .unwrap(),
        );
    }
    for (i, id) in ids.iter().enumerate() {
        w.break_at(*id, [i as f32 * 2.0, 0.3, 0.0], [0.0; 3])
            .unwrap();
    }
    let r = w.step();
    assert_eq!(r.fractures.len(), 4);
    assert!(r.fragments <= 30, "{} fragments over the cap", r.fragments);
    assert!(r.removed > 0, "the oldest fragments made room");
    // The first object's fragments were the oldest: some of them are gone.
    let first: Vec<ObjectId> = r.fractures[0].fragments.clone();
    assert!(first.iter().any(|id| w.object(*id).is_none()));
    // A fracture that alone passes the cap is refused; the object stays whole.
    let big = Material {
        breakage: Breakage::Planar {
            pieces: 40,
            radius: 0.1,
            axes: [true; 3],
        },
        ..Default::default()
    };
    let id = w
        .add_destructible(cube(1.0), [0.0, 3.0, 5.0], IDENTITY, Motion::Fixed, big)
        .unwrap();
    w.break_at(id, [0.0, 3.0, 5.0], [0.0; 3]).unwrap();
    let r = w.step();
    assert_eq!(r.refused, 1);
    assert!(w.object(id).is_some());
    for _ in 0..30 {
        assert!(w.step().fragments <= 30);
    }
}

#[test]
fn debris_goes_after_sleep_or_lifetime() {
    // Horizontal cuts: a stack of slabs that settles at once.
    let slabs = Material {
        density: 1000.0,
        strength: 1e7,
        breakage: Breakage::Planar {
            pieces: 6,
            radius: 0.2,
            axes: [false, true, false],
        },
        ..Default::default()
    };
    for (sleep, life) in [(Some(0.5), None), (None, Some(1.0))] {
        let mut w = world(Budgets {
            remove_after_sleep: sleep,
            lifetime: life,
            ..Default::default()
        });
        let id = w
            .add_destructible(
                cube(0.5),
                [0.0, 0.25, 0.0],
                IDENTITY,
                Motion::Dynamic,
                slabs.clone(),
            )
            .unwrap();
        w.break_at(id, [0.0, 0.3, 0.0], [0.0; 3]).unwrap();
        let made = w.step().fragments;
        assert!(made >= 6);
        let mut last = made;
        for _ in 0..600 {
            last = w.step().fragments;
            if last == 0 {
                break;
            }
        }
        assert_eq!(last, 0, "sleep {sleep:?}, lifetime {life:?}: debris stayed");
    }
    // With neither, fragments stay.
    let mut w = world(Budgets {
        remove_after_sleep: None,
        lifetime: None,
        ..Default::default()
    });
    let id = w
        .add_destructible(
            cube(0.5),
            [0.0, 0.25, 0.0],
            IDENTITY,
            Motion::Dynamic,
            slabs,
        )
        .unwrap();
    w.break_at(id, [0.0, 0.3, 0.0], [0.0; 3]).unwrap();
    let made = w.step().fragments;
    for _ in 0..300 {
        assert_eq!(w.step().fragments, made);
    }
}

#[test]
fn tiny_fragments_merge_without_losing_mass_or_are_culled_and_counted() {
    // Cuts all through one point make thin wedges, some tiny.
    let breakage = Breakage::Planar {
        pieces: 40,
        radius: 0.0,
        axes: [true; 3],
    };
    let mut seen_tiny = false;
    for tiny in [TinyFragments::Merge, TinyFragments::Cull] {
        let mut w = world(Budgets {
            tiny,
            tiny_volume: 0.01,
            ..Default::default()
        });
        let material = Material {
            breakage: breakage.clone(),
            ..Default::default()
        };
        let id = w
            .add_destructible(
                cube(1.0),
                [0.0, 0.5, 0.0],
                IDENTITY,
                Motion::Dynamic,
                material,
            )
            .unwrap();
        w.break_at(id, [0.3, 0.8, 0.2], [0.0; 3]).unwrap();
        let r = w.step();
        let f = &r.fractures[0];
        seen_tiny |= f.tiny > 0;
        check_fracture_conserves(&r, "tiny");
        match tiny {
            TinyFragments::Merge => {
                assert_eq!(f.culled_mass, 0.0);
                assert!((f.mass_after - f.mass_before).abs() <= 1e-5 * f.mass_before);
                let pieces: usize = f
                    .fragments
                    .iter()
                    .map(|id| w.object(*id).unwrap().meshes.len())
                    .sum();
                assert_eq!(
                    pieces,
                    f.fragments.len() + f.tiny,
                    "merged meshes ride along"
                );
            }
            _ => {
                assert!(f.tiny == 0 || f.culled_mass > 0.0);
                assert_eq!(r.culled_mass, f.culled_mass);
            }
        }
    }
    assert!(seen_tiny, "the test made no tiny fragment");
}

#[test]
fn fragments_break_again_down_to_the_policy_depth() {
    let mut w = world(Budgets::default());
    let material = Material {
        breakage: Breakage::Planar {
            pieces: 4,
            radius: 0.05,
            axes: [true; 3],
        },
        policy: BreakPolicy {
            max_depth: 2,
            ..Default::default()
        },
        cooldown: 0.1,
        ..Default::default()
    };
    let id = w
        .add_destructible(
            cube(1.0),
            [0.0, 3.0, 0.0],
            IDENTITY,
            Motion::Fixed,
            material,
        )
        .unwrap();
    w.break_at(id, [0.0, 3.0, 0.0], [0.0; 3]).unwrap();
    let first = w.step().fractures[0].fragments.clone();
    let child = first[0];
    // Within the cooldown a hit does nothing.
    let c = w.object(child).unwrap().center_of_mass;
    w.break_at(child, c, [0.0; 3]).unwrap();
    assert!(w.step().fractures.is_empty(), "broke within the cooldown");
    for _ in 0..6 {
        w.step();
    }
    let c = w.object(child).unwrap().center_of_mass;
    w.break_at(child, c, [0.0; 3]).unwrap();
    let r = w.step();
    assert_eq!(r.fractures.len(), 1, "depth 1 breaks again");
    let grandchild = r.fractures[0].fragments[0];
    assert_eq!(w.object(grandchild).unwrap().depth, 2);
    for _ in 0..10 {
        w.step();
    }
    let c = w.object(grandchild).unwrap().center_of_mass;
    w.break_at(grandchild, c, [0.0; 3]).unwrap();
    for _ in 0..5 {
        assert!(w.step().fractures.is_empty(), "depth 2 is the limit");
    }
}

#[test]
fn damage_states_swap_models_at_thresholds_then_break() {
    // Intact crate, then one and two corners knocked off, by exact plane cuts.
    let intact = builtin::cube(1.0);
    let corner = |m: &shardkit::Mesh, n: [f64; 3]| {
        let p = Plane::new([n[0] * 0.35, n[1] * 0.35, n[2] * 0.35], n).unwrap();
        plane_split(m, &p, &CutOptions::default())
            .unwrap()
            .below
            .unwrap()
    };
    let dented = corner(&intact, [1.0, 1.0, 1.0]);
    let broken = corner(&dented, [-1.0, 1.0, -1.0]);
    let models: Vec<Solid> = [intact, dented, broken]
        .into_iter()
        .map(|m| Solid::new(m).unwrap())
        .collect();
    let volumes: Vec<f64> = models.iter().map(|s| shardkit::volume(s.mesh())).collect();
    let mut w = world(Budgets::default());
    let material = Material {
        density: 500.0,
        breakage: Breakage::Planar {
            pieces: 6,
            radius: 0.1,
            axes: [true; 3],
        },
        ..Default::default()
    };
    let states = DamageStates {
        models,
        thresholds: vec![2.0, 1.0],
        health: 3.0,
    };
    let id = w
        .add_damageable(states, [0.0, 0.5, 0.0], IDENTITY, Motion::Fixed, material)
        .unwrap();
    w.drain_events();
    let hit = |w: &mut DestructionWorld| {
        w.break_at(id, [0.0, 1.0, 0.0], [0.0, -1.0, 0.0]).unwrap();
        w.step()
    };
    assert_eq!(w.object(id).unwrap().damage, Some((3.0, 0)));
    let r = hit(&mut w);
    assert!(r.fractures.is_empty());
    assert_eq!(w.object(id).unwrap().damage, Some((2.0, 1)));
    assert!(w.drain_events().contains(&WorldEvent::MeshChanged(id)));
    let o = w.object(id).unwrap();
    assert!(
        (o.mass - 500.0 * volumes[1]).abs() < 1e-6 * o.mass,
        "mass follows the model"
    );
    assert!((w.physics().bodies[o.body].mass() as f64 - o.mass).abs() < 1e-4 * o.mass);
    hit(&mut w);
    assert_eq!(w.object(id).unwrap().damage, Some((1.0, 2)));
    let r = hit(&mut w);
    assert!(w.object(id).is_none(), "health 0: it breaks");
    // The fracture is queued by the hit and carried out in that step.
    assert_eq!(r.fractures.len(), 1);
    let f = &r.fractures[0];
    assert!((f.mass_before - 500.0 * volumes[2]).abs() < 1e-6 * f.mass_before);
}

#[test]
fn a_projectile_wears_a_damageable_crate_down() {
    let mut w = world(Budgets::default());
    let models: Vec<Solid> = [1.0f32, 0.9, 0.8].iter().map(|s| cube(*s)).collect();
    let states = DamageStates {
        models,
        thresholds: vec![2.0, 1.0],
        health: 3.0,
    };
    let material = Material {
        strength: 5_000.0,
        ..Default::default()
    };
    let id = w
        .add_damageable(states, [0.0, 0.5, 0.0], IDENTITY, Motion::Fixed, material)
        .unwrap();
    w.spawn_projectile([0.0, 0.5, 3.0], [0.0, 0.0, -30.0], 0.1, 7800.0)
        .unwrap();
    for _ in 0..30 {
        w.step();
    }
    let d = w.object(id).map(|o| o.damage);
    assert!(
        d.is_none() || d.unwrap().is_none() || d.unwrap().unwrap().0 < 3.0,
        "a 32 kg ball at 30 m/s did no damage: {d:?}"
    );
}

#[test]
fn prefractured_swap_uses_the_given_fragments() {
    let solid = cube(1.0);
    let made = fracture(
        &solid,
        &Method::Planar(PlanarOptions {
            pieces: 10,
            seed: 4,
            ..Default::default()
        }),
    )
    .unwrap();
    let triangles: Vec<usize> = made.iter().map(|f| f.mesh().triangle_count()).collect();
    let mut w = world(Budgets {
        tiny: TinyFragments::Keep,
        ..Default::default()
    });
    let material = Material {
        breakage: Breakage::Prefractured(Arc::new(made)),
        ..Default::default()
    };
    let id = w
        .add_destructible(solid, [0.0, 0.5, 0.0], IDENTITY, Motion::Dynamic, material)
        .unwrap();
    w.break_at(id, [0.0, 0.5, 0.0], [0.0; 3]).unwrap();
    let r = w.step();
    check_fracture_conserves(&r, "prefractured");
    let f = &r.fractures[0];
    let mut got: Vec<usize> = f
        .fragments
        .iter()
        .map(|id| w.object(*id).unwrap().meshes[0].triangle_count())
        .collect();
    let mut want = triangles.clone();
    got.sort_unstable();
    want.sort_unstable();
    assert_eq!(got, want);
    // Pre-fractured fragments do not break again.
    let child = f.fragments[0];
    for _ in 0..30 {
        w.step();
    }
    let c = w.object(child).unwrap().center_of_mass;
    w.break_at(child, c, [0.0; 3]).unwrap();
    assert!(w.step().fractures.is_empty());
}

#[test]
fn decals_lie_on_the_surface_and_are_capped() {
    let mut w = world(Budgets::default());
    let material = Material {
        strength: 1e9,
        decals: Some(DecalStyle {
            size: [0.2, 0.2],
            depth: 0.1,
            max_per_object: 3,
        }),
        ..Default::default()
    };
    // A fixed 2 m cube turned 30° about y: its +z face is at distance 1 along the turned
    // axis.
    let (s, c) = (15f32.to_radians().sin(), 15f32.to_radians().cos());
    let id = w
        .add_destructible(
            cube(2.0),
            [0.0, 2.0, 0.0],
            [0.0, s, 0.0, c],
            Motion::Fixed,
            material,
        )
        .unwrap();
    let axis = [(30f32.to_radians()).sin(), 0.0, (30f32.to_radians()).cos()];
    for i in 0..5 {
        let p = [axis[0], 2.0 + 0.1 * i as f32, axis[2]];
        assert!(w.add_decal(id, p, axis, None).unwrap(), "decal {i} missed");
    }
    let o = w.object(id).unwrap();
    assert_eq!(o.decals.len(), 3, "capped at 3");
    for d in &o.decals {
        assert!(d.triangle_count() >= 2);
        for p in &d.positions {
            // In the cube's frame the face is z = 1; lifted by the 1e-3 offset.
            assert!(
                (p[2] - 1.001).abs() < 1e-4,
                "decal vertex {p:?} off the face"
            );
        }
    }
    // A miss returns false and adds nothing.
    assert!(!w.add_decal(id, [10.0, 2.0, 10.0], axis, None).unwrap());
    // A hit between half the strength and the strength leaves a decal and no fracture.
    let weak = Material {
        strength: 1000.0,
        decals: Some(DecalStyle {
            size: [0.2, 0.2],
            depth: 0.1,
            max_per_object: 8,
        }),
        ..Default::default()
    };
    let id = w
        .add_destructible(cube(1.0), [5.0, 0.5, 0.0], IDENTITY, Motion::Fixed, weak)
        .unwrap();
    w.hit(id, [5.0, 0.5, 0.5], [0.0, 0.0, -1.0], 600.0).unwrap();
    let r = w.step();
    assert!(r.fractures.is_empty());
    assert_eq!(w.object(id).unwrap().decals.len(), 1);
}

#[test]
fn a_fast_projectile_does_not_tunnel_through_a_thin_pane() {
    let mut w = world(Budgets::default());
    let pane = Solid::new(
        builtin::cube(1.0)
            .map_positions(|p| [p[0] * 2.0, p[1] * 2.0, p[2] * 0.01])
            .unwrap(),
    )
    .unwrap();
    let unbreakable = Material {
        strength: f32::MAX,
        ..Default::default()
    };
    w.add_destructible(pane, [0.0, 1.5, 0.0], IDENTITY, Motion::Fixed, unbreakable)
        .unwrap();
    // 300 m/s: 5 m a step, 500 times the pane's thickness.
    let ball = w
        .spawn_projectile([0.0, 1.5, 10.0], [0.0, 0.0, -300.0], 0.02, 7800.0)
        .unwrap();
    for _ in 0..20 {
        w.step();
        let z = w.object(ball).unwrap().center_of_mass[2];
        assert!(z > 0.0, "the ball tunnelled to z = {z}");
    }
}

#[test]
fn the_glass_pane_breaks_into_a_pattern_and_the_wall_around_the_impact() {
    let mut s = scene("glass-pane", 1).unwrap();
    let mut frags = 0;
    for _ in 0..30 {
        let r = s.step();
        frags += r.fractures.iter().map(|f| f.fragments.len()).sum::<usize>();
    }
    assert!(frags >= 20, "glass broke into {frags}");
    let mut s = scene("wall-shot", 1).unwrap();
    let mut fragments = Vec::new();
    for _ in 0..30 {
        let r = s.step();
        for f in r.fractures {
            fragments.extend(f.fragments);
        }
    }
    assert!(fragments.len() >= 20);
    // Voronoi sites cluster within 0.8 m of the impact (0.3, 1.1, 0.15): the fragments
    // there are smaller than the ones far from it.
    let mut near = Vec::new();
    let mut far = Vec::new();
    for id in &fragments {
        let Some(o) = s.world.object(*id) else {
            continue;
        };
        let v: f64 = o.meshes.iter().map(|m| shardkit::volume(m)).sum();
        let (lo, hi) = o.meshes[0].bounds();
        let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) * 0.5);
        let d = ((c[0] - 0.3).powi(2) + (c[1] - 0.1).powi(2)).sqrt();
        if d < 0.5 {
            near.push(v);
        } else {
            far.push(v);
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    assert!(!near.is_empty() && !far.is_empty());
    assert!(mean(&near) < mean(&far), "near {near:?} far {far:?}");
}

#[test]
fn bad_options_are_errors() {
    let mut w = world(Budgets::default());
    let bad_pose = w.add_destructible(
        cube(1.0),
        [f32::NAN, 0.0, 0.0],
        IDENTITY,
        Motion::Dynamic,
        Material::default(),
    );
    assert!(matches!(bad_pose, Err(WorldError::InvalidOption(_))));
    let zero_quat = w.add_destructible(
        cube(1.0),
        [0.0; 3],
        [0.0; 4],
        Motion::Dynamic,
        Material::default(),
    );
    assert!(matches!(zero_quat, Err(WorldError::InvalidOption(_))));
    for m in [
        Material {
            density: 0.0,
            ..Default::default()
        },
        Material {
            strength: f32::NAN,
            ..Default::default()
        },
        Material {
            breakage: Breakage::Planar {
                pieces: 0,
                radius: 0.0,
                axes: [true; 3],
            },
            ..Default::default()
        },
        Material {
            breakage: Breakage::Prefractured(Arc::new(Vec::new())),
            ..Default::default()
        },
    ] {
        let r = w.add_destructible(cube(1.0), [0.0; 3], IDENTITY, Motion::Dynamic, m);
        assert!(matches!(r, Err(WorldError::InvalidOption(_))), "{r:?}");
    }
    assert!(w
        .spawn_projectile([0.0; 3], [f32::INFINITY, 0.0, 0.0], 0.1, 1.0)
        .is_err());
    assert!(w
        .spawn_projectile([0.0; 3], [1.0, 0.0, 0.0], 0.0, 1.0)
        .is_err());
    assert!(w.add_static_box([0.0; 3], [1.0, -1.0, 1.0]).is_err());
    assert_eq!(
        w.break_at(ObjectId(999), [0.0; 3], [0.0; 3]),
        Err(WorldError::UnknownObject(ObjectId(999)))
    );
    assert!(DestructionWorld::new(WorldOptions {
        dt: 0.0,
        ..Default::default()
    })
    .is_err());
    let bad_states = w.add_damageable(
        DamageStates {
            models: vec![cube(1.0), cube(0.9)],
            thresholds: vec![],
            health: 1.0,
        },
        [0.0; 3],
        IDENTITY,
        Motion::Fixed,
        Material::default(),
    );
    assert!(bad_states.is_err());
    assert!(scene("no-such-scene", 0).is_err());
}

#[test]
fn the_tower_stands_until_the_ball_hits_it() {
    // Regression: with a strength of 4,000 the lowest crates broke under the five above
    // them in the first steps, before the shot at step 30.
    let mut s = scene("tower", 0).unwrap();
    for step in 1..=29 {
        assert!(
            s.step().fractures.is_empty(),
            "broke by itself at step {step}"
        );
    }
    let mut broke = 0;
    for _ in 0..90 {
        broke += s.step().fractures.len();
    }
    assert!(broke >= 2, "the ball broke {broke} crates");
}

#[test]
fn a_hit_is_located_on_the_surface_of_what_was_hit() {
    // Regression: the contact point was the midpoint of both sides' points, which for a
    // fast ball with predictive contacts floats in front of the wall.
    let mut w = world(Budgets::default());
    // A fixed wall, its front face at z = 0.15 in its frame, that never breaks (depth 0
    // is its limit) and takes a decal from half its strength on, in a box only 5 cm deep.
    let material = Material {
        strength: 2.0e4,
        breakage: Breakage::Planar {
            pieces: 2,
            radius: 0.0,
            axes: [true; 3],
        },
        policy: BreakPolicy {
            max_depth: 0,
            ..Default::default()
        },
        decals: Some(DecalStyle {
            size: [0.3, 0.3],
            depth: 0.05,
            max_per_object: 4,
        }),
        ..Default::default()
    };
    let wall = builtin::cube(1.0)
        .map_positions(|p| [p[0] * 3.0, p[1] * 2.0, p[2] * 0.3])
        .unwrap();
    let id = w
        .add_destructible(
            Solid::new(wall).unwrap(),
            [0.0, 1.0, 0.0],
            IDENTITY,
            Motion::Fixed,
            material,
        )
        .unwrap();
    w.spawn_projectile([0.2, 1.1, 5.0], [0.0, 0.0, -60.0], 0.05, 7800.0)
        .unwrap();
    let mut decals = 0;
    for _ in 0..20 {
        w.step();
        decals = w.object(id).map_or(0, |o| o.decals.len());
        if decals > 0 {
            break;
        }
    }
    assert_eq!(
        decals, 1,
        "the shot left no decal within 5 cm of the wall's face"
    );
    let o = w.object(id).unwrap();
    let d = o.decals[0];
    // In the wall's frame the face is z = 0.15 (lifted by the 1e-3 offset).
    for p in &d.positions {
        assert!(
            (p[2] - 0.151).abs() < 1e-3,
            "decal vertex {p:?} off the face"
        );
    }
}

/// Issue 18: the world takes the meshes a user brings. Every three.js and Blender mesh of
/// `corpus/real` (seams that differ by rounding, collapsed pole triangles) becomes a
/// destructible through `Solid::new`'s welding and breaks at a hit into closed fragment
/// bodies whose masses add up to the welded input's.
#[test]
fn real_meshes_are_accepted_and_break_with_their_mass() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../corpus/real");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "obj" || x == "glb"))
        .collect();
    files.sort();
    assert!(files.len() >= 24);
    for path in files {
        let name = path.display().to_string();
        let scene = shardkit_io::read_scene(&path).unwrap();
        let solid = Solid::new(scene.merged().unwrap()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut w = world(Budgets {
            tiny: TinyFragments::Keep,
            ..Default::default()
        });
        let (lo, hi) = solid.mesh().bounds();
        let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        let size = (0..3).map(|k| (hi[k] - lo[k]) as f64).fold(0.0, f64::max);
        let material = Material {
            density: 500.0,
            breakage: Breakage::Voronoi {
                pieces: 8,
                radius: size,
                falloff: 0.0,
            },
            ..Default::default()
        };
        let id = w
            .add_destructible(solid, [0.0; 3], IDENTITY, Motion::Fixed, material)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let before = w.total_mass();
        w.break_at(id, centre, [0.0; 3]).unwrap();
        let r = w.step();
        assert_eq!(r.fractures.len(), 1, "{name}: {r:?}");
        let f = &r.fractures[0];
        assert!(
            f.fragments.len() >= 2,
            "{name}: {} fragments",
            f.fragments.len()
        );
        for id in &f.fragments {
            for m in &w.object(*id).unwrap().meshes {
                check_closed(m).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
        }
        let after = w.total_mass();
        assert!(
            (after - before).abs() <= 1e-5 * before,
            "{name}: {before} → {after}"
        );
    }
}
