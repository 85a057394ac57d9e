//! Property tests of the plane cut: for many random planes, on the built-in meshes and on
//! every closed mesh of ../shared/meshes, every piece is closed, oriented and free of
//! degenerate triangles, and the pieces' volumes add up to the input's (relative 1e-5);
//! also with the input scaled by 1e-6 and by 1e6.

mod common;

use common::{
    cut_and_check, cut_and_check_allowing_self_intersection, random_plane, shared_mesh, Rng,
    SHARED_CLOSED,
};
use proptest::prelude::*;
use shardkit::{builtin, check_closed, self_intersections, Mesh, Plane};
use std::sync::OnceLock;

fn builtins() -> &'static Vec<(String, Mesh)> {
    static B: OnceLock<Vec<(String, Mesh)>> = OnceLock::new();
    B.get_or_init(|| {
        builtin::BUILTIN_NAMES
            .iter()
            .map(|n| (n.to_string(), builtin::builtin(n).unwrap()))
            .collect()
    })
}

fn scaled(s: f32) -> Vec<(String, Mesh)> {
    builtins()
        .iter()
        .map(|(n, m)| {
            (
                format!("{n}×{s:e}"),
                m.map_positions(|p| p.map(|c| c * s)).unwrap(),
            )
        })
        .collect()
}

fn scaled_builtins(big: bool) -> &'static Vec<(String, Mesh)> {
    static SMALL: OnceLock<Vec<(String, Mesh)>> = OnceLock::new();
    static BIG: OnceLock<Vec<(String, Mesh)>> = OnceLock::new();
    if big {
        BIG.get_or_init(|| scaled(1e6))
    } else {
        SMALL.get_or_init(|| scaled(1e-6))
    }
}

fn check_all(meshes: &[(String, Mesh)], seed: u64) {
    for (name, mesh) in meshes {
        let mut rng = Rng(seed ^ name.len() as u64);
        let plane = random_plane(mesh, &mut rng);
        cut_and_check(mesh, &plane, name);
    }
}

#[test]
fn builtin_meshes_are_closed() {
    for (name, m) in builtins() {
        check_closed(m).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_planes_on_builtin_meshes(seed in any::<u64>()) {
        check_all(builtins(), seed);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_planes_on_builtins_scaled_1e_minus_6(seed in any::<u64>()) {
        check_all(scaled_builtins(false), seed);
    }

    #[test]
    fn random_planes_on_builtins_scaled_1e6(seed in any::<u64>()) {
        check_all(scaled_builtins(true), seed);
    }

    /// Planes passing within a few ulps to a few thousand ulps of a vertex, where cut
    /// vertices nearly coincide with existing ones.
    #[test]
    fn planes_grazing_vertices(seed in any::<u64>(), ulps in -4000i32..4000) {
        let mut rng = Rng(seed);
        for (name, mesh) in builtins() {
            let v = (rng.next_u64() % mesh.vertex_count() as u64) as usize;
            let p = mesh.positions()[v].map(|c| c as f64);
            let n = rng.unit();
            let scale = p.iter().fold(1e-30f64, |m, c| m.max(c.abs()));
            let d = ulps as f64 * scale * f32::EPSILON as f64 / 8.0;
            let o = [0, 1, 2].map(|k| p[k] + n[k] * d);
            let plane = Plane::new(o, n).unwrap();
            cut_and_check(mesh, &plane, name);
        }
    }

    /// Planes through a mesh vertex, where the exact "on the plane" case is hit.
    #[test]
    fn planes_through_vertices(seed in any::<u64>()) {
        let mut rng = Rng(seed);
        for (name, mesh) in builtins() {
            let v = (rng.next_u64() % mesh.vertex_count() as u64) as usize;
            let o = mesh.positions()[v].map(|c| c as f64);
            let plane = Plane::new(o, rng.unit()).unwrap();
            cut_and_check(mesh, &plane, name);
        }
    }
}

/// Every closed mesh of ../shared/meshes, cut by many random planes (fewer for the big
/// ones), plus scaled copies. A cut may be refused with `SelfIntersecting` only where
/// the mesh passes through itself, and rarely (none of them does since the bunnies were
/// remade; `self_intersecting_mesh_is_refused_where_it_crosses` covers that path).
/// One thread per mesh: this is the longest test of the crate (a minute on one core).
#[test]
fn random_planes_on_shared_closed_meshes() {
    std::thread::scope(|scope| {
        for &name in SHARED_CLOSED {
            scope.spawn(move || random_planes_on_shared_mesh(name));
        }
    });
}

fn random_planes_on_shared_mesh(name: &str) {
    let Some(mesh) = shared_mesh(name) else {
        return;
    };
    check_closed(&mesh).unwrap_or_else(|e| panic!("{name}: input not closed: {e}"));
    let pairs = self_intersections(&mesh, 1000);
    let cases: usize = match mesh.triangle_count() {
        n if n > 100_000 => 24,
        n if n > 30_000 => 100,
        _ => 300,
    };
    let mut rng = Rng(0x5eed ^ name.len() as u64);
    let planes: Vec<Plane> = (0..cases).map(|_| random_plane(&mesh, &mut rng)).collect();
    // The cuts of one mesh on two threads too: the largest mesh alone takes most of the
    // test's time.
    let refused: usize = std::thread::scope(|scope| {
        let checks: Vec<_> = planes
            .chunks(cases.div_ceil(2))
            .map(|chunk| {
                scope.spawn(|| {
                    chunk
                        .iter()
                        .filter(|plane| {
                            !cut_and_check_allowing_self_intersection(&mesh, plane, name, &pairs)
                        })
                        .count()
                })
            })
            .collect();
        checks.into_iter().map(|c| c.join().unwrap()).sum()
    });
    assert!(
        refused * 20 <= cases,
        "{name}: {refused} of {cases} cuts refused"
    );
    if mesh.triangle_count() <= 30_000 {
        for s in [1e-6f32, 1e6] {
            let m = mesh.map_positions(|p| p.map(|c| c * s)).unwrap();
            for _ in 0..30 {
                let plane = random_plane(&m, &mut rng);
                cut_and_check_allowing_self_intersection(
                    &m,
                    &plane,
                    &format!("{name}×{s:e}"),
                    &pairs,
                );
            }
        }
    }
}

/// Two unit cubes, the second moved by (0.5, 0.3, 0.2): one closed, outward mesh whose
/// two shells pass through each other, so its inside is undefined where they overlap.
fn interpenetrating_cubes() -> Mesh {
    let cube = builtin::cube(1.0);
    let moved = cube
        .map_positions(|p| [p[0] + 0.5, p[1] + 0.3, p[2] + 0.2])
        .unwrap();
    let mut b = cube.to_buffers();
    let more = moved.to_buffers();
    let base = b.positions.len() as u32;
    b.positions.extend(more.positions);
    if let Some((n, m)) = b.normals.as_mut().zip(more.normals) {
        n.extend(m);
    }
    if let Some((t, m)) = b.uvs.as_mut().zip(more.uvs) {
        t.extend(m);
    }
    b.indices.extend(more.indices.iter().map(|i| i + base));
    if let Some((a, m)) = b.materials.as_mut().zip(more.materials) {
        a.extend(m);
    }
    Mesh::from_buffers(b).unwrap()
}

/// The `SelfIntersecting` path, on a mesh made here (the shared bunnies that once passed
/// through themselves were remade without it): the checker finds the crossing
/// triangles, a cut through the overlap is refused there with `SelfIntersecting`, a cut
/// that misses it gives closed pieces, and the shared and built-in meshes that the tests
/// above treat as clean have no crossing at all.
#[test]
fn self_intersecting_mesh_is_refused_where_it_crosses() {
    let mesh = interpenetrating_cubes();
    check_closed(&mesh).unwrap();
    let pairs = self_intersections(&mesh, 1000);
    assert!(!pairs.is_empty());
    assert!(
        pairs.iter().all(|p| (p[0] < 12) != (p[1] < 12)),
        "{pairs:?}"
    );
    // Through both shells, across their overlap.
    let through = Plane::new([0.0, 0.0, 0.1], [0.0, 0.0, 1.0]).unwrap();
    match shardkit::plane_split(&mesh, &through, &Default::default()) {
        Err(shardkit::CutError::SelfIntersecting { near }) => {
            // On the cut plane, within the two cubes' bounds.
            assert!((near[2] - 0.1).abs() < 1e-6, "{near:?}");
            assert!(
                (-0.5..=1.0).contains(&near[0]) && (-0.5..=0.8).contains(&near[1]),
                "{near:?}"
            );
        }
        other => panic!("expected SelfIntersecting, got {other:?}"),
    }
    // Through the first cube only, below the second.
    let below = Plane::new([0.0, -0.4, 0.0], [0.0, 1.0, 0.0]).unwrap();
    cut_and_check(&mesh, &below, "cubes below the overlap");
    for name in SHARED_CLOSED {
        let Some(m) = shared_mesh(name) else {
            continue;
        };
        assert!(self_intersections(&m, 10).is_empty(), "{name}");
    }
    for name in builtin::BUILTIN_NAMES {
        assert!(
            self_intersections(&builtin::builtin(name).unwrap(), 10).is_empty(),
            "{name}"
        );
    }
}
