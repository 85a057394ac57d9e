//! Islands and mass properties.

mod common;

use common::{cut_and_check, shared_mesh};
use shardkit::{builtin, mass_properties, split_islands, volume, Mesh, MeshBuffers, Plane};

fn two_cubes() -> Mesh {
    let a = builtin::cube(1.0).to_buffers();
    let mut b = a.clone();
    let n = a.positions.len() as u32;
    b.positions
        .extend(a.positions.iter().map(|p| [p[0] + 3.0, p[1], p[2]]));
    if let (Some(x), Some(y)) = (&mut b.normals, &a.normals) {
        x.extend(y);
    }
    if let (Some(x), Some(y)) = (&mut b.uvs, &a.uvs) {
        x.extend(y);
    }
    b.indices.extend(a.indices.iter().map(|i| i + n));
    b.materials.as_mut().unwrap().extend(a.materials.unwrap());
    Mesh::from_buffers(MeshBuffers { ..b }).unwrap()
}

#[test]
fn disjoint_parts_become_islands() {
    let m = two_cubes();
    let parts = split_islands(&m);
    assert_eq!(parts.len(), 2);
    for p in &parts {
        assert!((volume(p) - 1.0).abs() < 1e-12);
        assert_eq!(p.triangle_count(), 12);
    }
    // A connected mesh comes back unchanged.
    let c = builtin::cube(1.0);
    assert_eq!(split_islands(&c), vec![c]);
}

#[test]
fn cutting_a_u_shape_across_its_arms_gives_two_islands() {
    // box_with_hole(2, 1): outer walls at ±1, hole walls at ±0.5, hole along z.
    let m = builtin::box_with_hole(2.0, 1.0);
    let half = Plane::new([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
    let pieces = cut_and_check(&m, &half, "box-with-hole");
    assert_eq!(pieces.len(), 2);
    // The x > 0 half is a U whose arms reach to x = 0; cut them off at x = 0.25.
    let u = &pieces[1];
    assert_eq!(split_islands(u).len(), 1);
    let arms = Plane::new([0.25, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
    let s = cut_and_check(u, &arms, "U");
    assert_eq!(split_islands(&s[0]).len(), 2, "the two arm stubs");
    assert_eq!(split_islands(&s[1]).len(), 1);
}

#[test]
fn bunny_ears_cut_off_are_two_islands() {
    let Some(m) = shared_mesh("bunny-reduced.obj") else {
        return;
    };
    let (lo, hi) = m.bounds();
    // Slice just under the top: only the two ear tips lie above.
    let y = lo[1] as f64 + 0.9 * (hi[1] - lo[1]) as f64;
    let plane = Plane::new([0.0, y, 0.0], [0.0, 1.0, 0.0]).unwrap();
    let pieces = cut_and_check(&m, &plane, "bunny-reduced");
    let ears = split_islands(&pieces[1]);
    assert_eq!(ears.len(), 2, "ear tips");
    let sum: f64 = ears.iter().map(volume).sum();
    assert!((sum - volume(&pieces[1])).abs() < 1e-12);
}

#[test]
fn cube_mass_properties_are_analytic() {
    let c = builtin::cube(2.0)
        .map_positions(|p| [p[0] + 10.0, p[1] - 5.0, p[2]])
        .unwrap();
    let mp = mass_properties(&c);
    assert!((mp.volume - 8.0).abs() < 1e-12);
    for (k, want) in [10.0, -5.0, 0.0].into_iter().enumerate() {
        assert!((mp.centroid[k] - want).abs() < 1e-12, "{:?}", mp.centroid);
    }
    // Solid cube of side 2, mass 8: I = m (a² + a²) / 12 = 8 · 8 / 12.
    let i = 8.0 * 8.0 / 12.0;
    for r in 0..3 {
        for k in 0..3 {
            let want = if r == k { i } else { 0.0 };
            assert!((mp.inertia[r][k] - want).abs() < 1e-9, "{:?}", mp.inertia);
        }
    }
}

#[test]
fn sphere_mass_properties_approach_analytic() {
    let s = builtin::uv_sphere(1.0, 128, 64);
    let mp = mass_properties(&s);
    let v = 4.0 / 3.0 * std::f64::consts::PI;
    assert!((mp.volume - v).abs() / v < 2e-3, "{}", mp.volume);
    let i = 0.4 * v; // 2/5 m r²
    for k in 0..3 {
        assert!((mp.inertia[k][k] - i).abs() / i < 5e-3, "{:?}", mp.inertia);
        assert!(mp.centroid[k].abs() < 1e-6);
    }
}

#[test]
fn pieces_mass_properties_add_up() {
    let m = builtin::torus(1.0, 0.4, 48, 24);
    let plane = Plane::new([0.3, 0.1, 0.0], [1.0, 0.5, 0.25]).unwrap();
    let pieces = cut_and_check(&m, &plane, "torus");
    let whole = mass_properties(&m);
    let mut c = [0.0; 3];
    let mut vol = 0.0;
    for p in &pieces {
        let mp = mass_properties(p);
        vol += mp.volume;
        for k in 0..3 {
            c[k] += mp.centroid[k] * mp.volume;
        }
    }
    for k in 0..3 {
        assert!((c[k] / vol - whole.centroid[k]).abs() < 1e-5);
    }
}
