//! Soak test (issue 7): a spawner drops a destructible every 18 steps (crates by plane
//! cuts, every fourth a bunny into Voronoi cells), each breaking where it lands, under the
//! default budgets: 20,000 steps and more than 1,000 fractures in the full run.
//!
//! Every step: every body's pose, velocity and centre of mass finite and nothing below
//! the floor (no body falls out of the world), the fragment cap held. Every body accounted for through the
//! world's events: alive, broken (its fracture reported) or removed by the budgets, with
//! counts. Memory bounded: a counting allocator's live heap must level off once the
//! fragment cap is reached (the last quarter's peak within 1.5× the second quarter's,
//! plus 16 MiB); the peak heap and the process's peak RSS are printed.
//!
//! CI runs 2,000 steps (about 100 fractures). The full run:
//! `SHARDKIT_SOAK_STEPS=20000 cargo test --release -p shardkit-rapier --test soak -- --nocapture`.

use shardkit::{builtin, BreakPolicy, Solid};
use shardkit_rapier::{
    Breakage, Budgets, DestructionWorld, Material, Motion, ObjectId, ObjectKind, WorldEvent,
    WorldOptions,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting live and peak bytes.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

const SPAWN_EVERY: u64 = 18;
const FLOOR_HALF: f32 = 60.0;

/// The process's peak resident set in KiB (Linux), if known.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn soak_fractures_stay_finite_accounted_and_bounded() {
    let steps: u64 = std::env::var("SHARDKIT_SOAK_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let budgets = Budgets::default();
    let mut world = DestructionWorld::new(WorldOptions {
        seed: 11,
        budgets,
        ..Default::default()
    })
    .unwrap();
    world
        .add_static_box([0.0, -0.5, 0.0], [FLOOR_HALF, 0.5, FLOOR_HALF])
        .unwrap();
    let crate_box = Solid::new(builtin::cube(0.3)).unwrap();
    let bunny = {
        let m = builtin::bunny();
        Solid::new(m.map_positions(|p| p.map(|c| c * 0.3)).unwrap()).unwrap()
    };
    let policy = BreakPolicy {
        max_depth: 1,
        ..Default::default()
    };
    let crates = Material {
        density: 800.0,
        strength: 300.0,
        breakage: Breakage::Planar {
            pieces: 8,
            radius: 0.05,
            axes: [true; 3],
        },
        policy,
        ..Default::default()
    };
    let bunnies = Material {
        breakage: Breakage::Voronoi {
            pieces: 8,
            radius: 0.2,
            falloff: 1.0,
        },
        ..crates.clone()
    };

    // Accounting, from the world's events.
    // The floor's own Added event comes with the first step's.
    let mut alive: BTreeSet<ObjectId> = BTreeSet::new();
    let statics = world.len();
    let mut spawned: BTreeSet<ObjectId> = BTreeSet::new();
    let mut broken: BTreeSet<ObjectId> = BTreeSet::new();
    let mut made: BTreeSet<ObjectId> = BTreeSet::new();
    let (mut added, mut removed, mut budget_removed, mut refused) =
        (0usize, 0usize, 0usize, 0usize);
    let mut live_samples: Vec<usize> = Vec::new();
    let mut max_fragments_seen = 0;
    let start = std::time::Instant::now();

    for step in 1..=steps {
        if step % SPAWN_EVERY == 1 && step + 200 < steps {
            let k = (step / SPAWN_EVERY) as usize;
            let (x, z) = ((k % 7) as f32 * 1.6 - 4.8, ((k / 7) % 7) as f32 * 1.6 - 4.8);
            let (solid, material) = if k % 4 == 3 {
                (&bunny, &bunnies)
            } else {
                (&crate_box, &crates)
            };
            let turn = [0.0, (k as f32 * 0.37).sin() * 0.5, 0.0];
            let w = (1.0 - turn[1] * turn[1]).sqrt();
            let id = world
                .add_destructible(
                    solid.clone(),
                    [x, 2.5, z],
                    [turn[0], turn[1], turn[2], w],
                    Motion::Dynamic,
                    material.clone(),
                )
                .unwrap();
            spawned.insert(id);
        }
        let report = world.step();
        refused += report.refused;
        budget_removed += report.removed;
        for f in &report.fractures {
            assert!(
                broken.insert(f.object),
                "step {step}: {:?} broke twice",
                f.object
            );
            made.extend(f.fragments.iter().copied());
        }
        for e in world.drain_events() {
            match e {
                WorldEvent::Added(id) => {
                    added += 1;
                    assert!(alive.insert(id), "step {step}: {id:?} added twice");
                }
                WorldEvent::Removed(id) => {
                    removed += 1;
                    assert!(
                        alive.remove(&id),
                        "step {step}: {id:?} removed but not alive"
                    );
                }
                WorldEvent::MeshChanged(_) | WorldEvent::Decal(_) => {}
            }
        }
        assert!(
            report.fragments <= budgets.max_fragments,
            "step {step}: {} fragments over the cap of {}",
            report.fragments,
            budgets.max_fragments
        );
        max_fragments_seen = max_fragments_seen.max(report.fragments);
        // Every body finite and above the floor.
        let mut count = 0;
        for o in world.objects() {
            count += 1;
            let finite = o
                .pose
                .0
                .iter()
                .chain(&o.pose.1)
                .chain(&o.linvel)
                .all(|c| c.is_finite())
                && o.mass.is_finite();
            assert!(
                finite,
                "step {step}: {:?} ({:?}) is not finite: {:?}",
                o.id, o.kind, o.pose
            );
            // The centre of mass above the floor's bottom (y = -1): nothing fell through.
            // (The frame's origin is not enough: a fragment's frame is its parent's, and
            // it swings around the centre as the fragment turns.)
            assert!(
                o.center_of_mass[1] > -1.0 && o.center_of_mass.iter().all(|c| c.is_finite()),
                "step {step}: {:?} ({:?}) fell through the floor: centre of mass {:?}",
                o.id,
                o.kind,
                o.center_of_mass
            );
        }
        assert_eq!(
            count,
            alive.len(),
            "step {step}: the world holds bodies its events did not add"
        );
        if step % 250 == 0 {
            live_samples.push(LIVE.load(Ordering::Relaxed));
        }
    }

    // Every body accounted for.
    let alive_destructibles = world
        .objects()
        .filter(|o| o.kind == ObjectKind::Destructible)
        .count();
    let alive_fragments = world
        .objects()
        .filter(|o| o.kind == ObjectKind::Fragment)
        .count();
    let unbroken: Vec<_> = spawned.difference(&broken).collect();
    assert_eq!(
        unbroken.len(),
        alive_destructibles,
        "unbroken destructibles are all still there"
    );
    for id in &broken {
        assert!(
            !alive.contains(id),
            "{id:?} broke but is still in the world"
        );
    }
    let fragments_gone = made.iter().filter(|id| !alive.contains(id)).count();
    assert_eq!(made.len(), alive_fragments + fragments_gone);
    assert_eq!(
        fragments_gone, budget_removed,
        "every fragment gone was removed by the budgets"
    );
    assert_eq!(
        added,
        statics + spawned.len() + made.len(),
        "every body added was spawned or made by a fracture"
    );
    assert_eq!(removed, broken.len() + budget_removed);
    let fractures = broken.len();
    assert!(
        fractures as u64 >= steps / 20,
        "{fractures} fractures in {steps} steps ({} spawned, {refused} refused)",
        spawned.len()
    );

    // Memory levels off once the cap is reached.
    let q = live_samples.len() / 4;
    let second = live_samples[q..2 * q].iter().copied().max().unwrap_or(0);
    let last = live_samples[3 * q..].iter().copied().max().unwrap_or(0);
    let mib = |b: usize| b as f64 / (1 << 20) as f64;
    assert!(
        last as f64 <= 1.5 * second as f64 + 16.0 * (1 << 20) as f64,
        "live heap grows: {:.1} MiB in the second quarter, {:.1} MiB in the last",
        mib(second),
        mib(last)
    );
    eprintln!(
        "soak: {steps} steps in {:.1} s: {} spawned, {fractures} fractures, {} fragments made, \
         {budget_removed} removed by the budgets, {refused} refused; alive at the end: \
         {alive_destructibles} unbroken, {alive_fragments} fragments (cap {}, most at once \
         {max_fragments_seen}); live heap {:.1} MiB at the end, peak {:.1} MiB; peak RSS {} KiB",
        start.elapsed().as_secs_f64(),
        spawned.len(),
        made.len(),
        budgets.max_fragments,
        mib(LIVE.load(Ordering::Relaxed)),
        mib(PEAK.load(Ordering::Relaxed)),
        peak_rss_kib().map_or("unknown".into(), |k| k.to_string()),
    );
}
