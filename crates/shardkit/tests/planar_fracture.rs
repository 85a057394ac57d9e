//! Planar fracture (thesis 3.4): N fragments or more, each closed, oriented and
//! non-degenerate; volumes add up; fragments do not overlap (every sample point inside
//! the input is inside exactly one fragment, by winding number); the same seed gives the
//! same fragments.

mod common;

use common::{check_fragments, shared_mesh, SHARED_CLOSED};
use shardkit::{
    builtin, fracture_planar, CutPoint, FractureError, Mesh, Normals, PlanarOptions, Solid,
};

fn check_fracture(mesh: &Mesh, opts: &PlanarOptions, what: &str, samples: usize) {
    let solid = Solid::new(mesh.clone()).unwrap_or_else(|e| panic!("{what}: {e}"));
    let frags = fracture_planar(&solid, opts).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        frags.len() >= opts.pieces,
        "{what}: {} fragments for {} asked",
        frags.len(),
        opts.pieces
    );
    check_fragments(mesh, &frags, what, samples, opts.seed);
}

#[test]
fn builtin_meshes_break_into_n_closed_disjoint_fragments() {
    for name in builtin::BUILTIN_NAMES {
        let m = builtin::builtin(name).unwrap();
        for (pieces, seed) in [(2, 1), (10, 2), (50, 3)] {
            let opts = PlanarOptions {
                pieces,
                seed,
                ..Default::default()
            };
            check_fracture(&m, &opts, &format!("{name}/{pieces}"), 60);
        }
    }
}

#[test]
fn impact_points_and_axis_limited_normals() {
    let m = builtin::builtin("box-with-hole").unwrap();
    for (i, point) in [
        CutPoint::Impact([0.3, 0.3, 0.0]),
        CutPoint::NearImpact {
            point: [0.4, -0.3, 0.1],
            radius: 0.1,
        },
    ]
    .into_iter()
    .enumerate()
    {
        for normals in [
            Normals::Random,
            Normals::Axes {
                x: true,
                y: true,
                z: false,
            },
            Normals::Axes {
                x: false,
                y: false,
                z: true,
            },
        ] {
            let opts = PlanarOptions {
                pieces: 12,
                seed: 7 + i as u64,
                point,
                normals,
                ..Default::default()
            };
            check_fracture(&m, &opts, &format!("box {point:?} {normals:?}"), 40);
        }
    }
}

#[test]
fn axis_limited_normals_are_respected() {
    // With only z allowed, every cut is horizontal: each fragment's cap normals are ±z.
    let m = builtin::builtin("sphere").unwrap();
    let opts = PlanarOptions {
        pieces: 6,
        normals: Normals::Axes {
            x: false,
            y: false,
            z: true,
        },
        ..Default::default()
    };
    let frags = fracture_planar(&Solid::new(m).unwrap(), &opts).unwrap();
    for f in &frags {
        let n = f.mesh().normals().unwrap();
        for (t, tri) in f.mesh().triangles().iter().enumerate() {
            if f.mesh().materials()[t] == shardkit::INSIDE_MATERIAL {
                for &v in tri {
                    let c = n[v as usize];
                    assert!(c[0] == 0.0 && c[1] == 0.0 && c[2].abs() == 1.0, "{c:?}");
                }
            }
        }
    }
}

#[test]
fn same_seed_same_fragments_other_seed_other_fragments() {
    let m = builtin::builtin("bunny").unwrap();
    let opts = PlanarOptions {
        pieces: 20,
        seed: 42,
        ..Default::default()
    };
    let m = Solid::new(m).unwrap();
    let a = fracture_planar(&m, &opts).unwrap();
    let b = fracture_planar(&m, &opts).unwrap();
    assert_eq!(a, b);
    let c = fracture_planar(&m, &PlanarOptions { seed: 43, ..opts }).unwrap();
    assert_ne!(a, c);
}

#[test]
fn bad_options_and_open_meshes_are_typed_errors() {
    let cube = builtin::builtin("cube").unwrap();
    let m = Solid::new(cube.clone()).unwrap();
    let zero = PlanarOptions {
        pieces: 0,
        ..Default::default()
    };
    assert!(matches!(
        fracture_planar(&m, &zero),
        Err(FractureError::InvalidOptions(_))
    ));
    let no_axis = PlanarOptions {
        normals: Normals::Axes {
            x: false,
            y: false,
            z: false,
        },
        ..Default::default()
    };
    assert!(matches!(
        fracture_planar(&m, &no_axis),
        Err(FractureError::InvalidOptions(_))
    ));
    let nan = PlanarOptions {
        point: CutPoint::Impact([f64::NAN, 0.0, 0.0]),
        ..Default::default()
    };
    assert!(matches!(
        fracture_planar(&m, &nan),
        Err(FractureError::InvalidOptions(_))
    ));
    let mut b = cube.to_buffers();
    b.indices.truncate(b.indices.len() - 3);
    b.materials.as_mut().unwrap().pop();
    let open = Mesh::from_buffers(b).unwrap();
    assert!(matches!(
        Solid::new(open),
        Err(shardkit::InvariantError::OpenEdge { .. })
    ));
}

#[test]
fn shared_closed_meshes_fracture() {
    for &name in SHARED_CLOSED {
        let Some(m) = shared_mesh(name) else { continue };
        let pieces = if m.triangle_count() > 100_000 { 20 } else { 40 };
        let opts = PlanarOptions {
            pieces,
            seed: 5,
            ..Default::default()
        };
        let samples = if m.triangle_count() > 30_000 { 8 } else { 30 };
        check_fracture(&m, &opts, name, samples);
    }
}

/// Fragments are solids: they break again without another check, and stay closed.
#[test]
fn fragments_break_again() {
    let m = Solid::new(builtin::builtin("bunny").unwrap()).unwrap();
    let first = fracture_planar(
        &m,
        &PlanarOptions {
            pieces: 4,
            seed: 9,
            ..Default::default()
        },
    )
    .unwrap();
    for (i, f) in first.iter().enumerate() {
        let opts = PlanarOptions {
            pieces: 5,
            seed: i as u64,
            ..Default::default()
        };
        check_fracture(f.mesh(), &opts, &format!("refracture {i}"), 20);
    }
}

/// With the `parallel` feature, a round's pieces are cut on several threads: the
/// fragments must be the same as the serial run's, bit for bit.
#[cfg(feature = "parallel")]
#[test]
fn parallel_and_serial_fragments_are_identical() {
    for name in ["bunny", "torus", "box-with-hole"] {
        let m = Solid::new(builtin::builtin(name).unwrap()).unwrap();
        for pieces in [7, 64] {
            let opts = PlanarOptions {
                pieces,
                seed: 11,
                ..Default::default()
            };
            let par = fracture_planar(
                &m,
                &PlanarOptions {
                    parallel: true,
                    ..opts
                },
            )
            .unwrap();
            let ser = fracture_planar(
                &m,
                &PlanarOptions {
                    parallel: false,
                    ..opts
                },
            )
            .unwrap();
            assert_eq!(par, ser, "{name}/{pieces}");
        }
    }
}
