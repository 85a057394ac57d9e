//! `PointInMesh` against a brute-force generalized winding number (sum of solid angles) on
//! the built-in meshes, its `None` cases on the surface, and its timings.

mod common;

use common::{shared_mesh, winding_number, Rng};
use shardkit::{builtin, Mesh, PointInMesh};
use std::time::Instant;

/// Random points in the mesh's bounds enlarged by 5% on every side.
fn random_points(mesh: &Mesh, n: usize, rng: &mut Rng) -> Vec<[f64; 3]> {
    let (lo, hi) = mesh.bounds();
    (0..n)
        .map(|_| {
            [0, 1, 2].map(|k| {
                let (a, b) = (lo[k] as f64, hi[k] as f64);
                let m = 0.05 * (b - a);
                rng.range(a - m, b + m)
            })
        })
        .collect()
}

/// Checks `PointInMesh` against the solid-angle winding number at `n` random points: they
/// agree wherever the latter is not within 0.05 of 0.5 and the former is not `None`, and
/// `None` comes at fewer than 1% of the points. Returns how many points were compared.
fn agrees_with_solid_angles(name: &str, mesh: &Mesh, n: usize, seed: u64) -> usize {
    let pim = PointInMesh::new(mesh);
    let mut rng = Rng(seed);
    let (mut compared, mut ambiguous, mut inside) = (0, 0, 0);
    for p in random_points(mesh, n, &mut rng) {
        let w = winding_number(mesh, p);
        let Some(answer) = pim.contains(p) else {
            ambiguous += 1;
            continue;
        };
        if (w - 0.5).abs() <= 0.05 {
            continue;
        }
        assert_eq!(answer, w > 0.5, "{name}: {p:?}: solid angles give {w}");
        let signed = pim.winding_number(p).unwrap();
        assert_eq!(
            signed,
            w.round() as i32,
            "{name}: {p:?}: solid angles give {w}"
        );
        compared += 1;
        inside += answer as usize;
    }
    assert!(
        ambiguous * 100 < n,
        "{name}: {ambiguous} of {n} points ambiguous"
    );
    assert!(
        compared * 10 > n * 9,
        "{name}: only {compared} of {n} compared"
    );
    assert!(inside > 0 && inside < compared, "{name}: {inside} inside");
    compared
}

#[test]
fn torus_agrees_with_solid_angles() {
    agrees_with_solid_angles("torus", &builtin::torus(1.0, 0.4, 48, 24), 2000, 1);
}

#[test]
fn uv_sphere_agrees_with_solid_angles() {
    agrees_with_solid_angles("uv_sphere", &builtin::uv_sphere(1.0, 32, 16), 2000, 2);
}

#[test]
fn bunny_agrees_with_solid_angles() {
    agrees_with_solid_angles("bunny", &builtin::bunny(), 2000, 3);
}

#[test]
fn box_with_hole_agrees_with_solid_angles() {
    let mesh = builtin::box_with_hole(2.0, 1.0);
    agrees_with_solid_angles("box_with_hole", &mesh, 2000, 4);
    // The hole is outside, along its axis too.
    let pim = PointInMesh::new(&mesh);
    for z in [-0.9, -0.3, 0.0, 0.4, 0.95] {
        assert_eq!(pim.contains([0.1, 0.13, z]), Some(false), "z {z}");
        assert_eq!(pim.contains([0.75, 0.13, z]), Some(true), "z {z}");
    }
}

#[test]
fn scaled_bunny_agrees_with_solid_angles() {
    for s in [1e-6f32, 1e6] {
        let mesh = builtin::bunny()
            .map_positions(|p| p.map(|c| c * s))
            .unwrap();
        agrees_with_solid_angles(&format!("bunny × {s}"), &mesh, 500, 5);
    }
}

#[test]
fn points_on_the_surface_are_ambiguous() {
    let meshes = [
        ("torus", builtin::torus(1.0, 0.4, 48, 24)),
        ("uv_sphere", builtin::uv_sphere(1.0, 32, 16)),
        ("box_with_hole", builtin::box_with_hole(2.0, 1.0)),
        ("bunny", builtin::bunny()),
    ];
    for (name, mesh) in &meshes {
        let pim = PointInMesh::new(mesh);
        let pos = |v: u32| mesh.positions()[v as usize].map(f64::from);
        let mut midpoints = 0;
        for t in mesh.triangles() {
            let [a, b, c] = t.map(pos);
            // Corners, and edge midpoints where f64 holds them exactly, lie on the surface.
            assert_eq!(pim.contains(a), None, "{name}: corner {a:?}");
            if let Some(mid) = exact_midpoint(a, b) {
                assert_eq!(pim.contains(mid), None, "{name}: edge midpoint {mid:?}");
                midpoints += 1;
            }
            // A ray through a corner, from outside the bounds.
            let (lo, _) = mesh.bounds();
            let before = [lo[0] as f64 - 1.0, c[1], c[2]];
            assert_eq!(pim.contains(before), None, "{name}: ray through {c:?}");
        }
        assert!(
            midpoints * 2 > mesh.triangle_count(),
            "{name}: {midpoints} exact midpoints"
        );
    }
}

/// The midpoint of `a` and `b`, if every coordinate's sum is exact in `f64` (TwoSum's
/// error term is zero; halving is then exact too).
fn exact_midpoint(a: [f64; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let mut mid = [0.0; 3];
    for k in 0..3 {
        let s = a[k] + b[k];
        let bb = s - a[k];
        let err = (a[k] - (s - bb)) + (b[k] - bb);
        if err != 0.0 {
            return None;
        }
        mid[k] = 0.5 * s;
    }
    Some(mid)
}

/// The best of five runs of `f`, in milliseconds (the first pays for page faults, and
/// machines are shared).
fn best_ms<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..5 {
        let start = Instant::now();
        let r = f();
        best = best.min(start.elapsed().as_secs_f64() * 1e3);
        out = Some(r);
    }
    (best, out.unwrap())
}

/// Prints the build time and the time of 1,000 queries (random points in the enlarged
/// bounds), with two peers measured in the same run: cloning the mesh (a copy) and
/// `volume` (one pass over the triangles).
fn time_queries(name: &str, mesh: &Mesh) {
    let (build, pim) = best_ms(|| PointInMesh::new(mesh));
    let points = random_points(mesh, 1000, &mut Rng(9));
    let (queries, inside) = best_ms(|| {
        points
            .iter()
            .filter(|&&p| pim.contains(p) == Some(true))
            .count()
    });
    let (clone, _) = best_ms(|| mesh.clone());
    let (volume, _) = best_ms(|| shardkit::volume(mesh));
    eprintln!(
        "{name}: {} triangles, {pim:?}: build {build:.3} ms, 1000 queries {queries:.3} ms \
         ({inside} inside); peers: Mesh::clone {clone:.3} ms (build ×{:.1}), volume \
         {volume:.3} ms (build ×{:.1})",
        mesh.triangle_count(),
        build / clone,
        build / volume,
    );
}

#[test]
fn timings() {
    time_queries("bunny", &builtin::bunny());
    if let Some(mesh) = shared_mesh("bunny-large.obj") {
        time_queries("bunny-large", &mesh);
        // A few points against the brute force too (it costs T per point).
        agrees_with_solid_angles("bunny-large", &mesh, 200, 6);
    }
}
