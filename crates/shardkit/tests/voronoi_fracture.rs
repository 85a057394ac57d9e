//! 3D Voronoi fracture: every fragment closed, oriented and non-degenerate; volumes add
//! up; fragments do not overlap (each sample point inside the input lies inside exactly one
//! fragment, by winding number); sites outside the mesh give no empty fragments; the same
//! seed gives the same bytes.

mod common;

use common::{check_fragments, shared_mesh, SHARED_CLOSED};
use shardkit::{
    builtin, fracture_voronoi, voronoi_sites, FractureError, Mesh, PointInMesh, Sites, Solid,
    VoronoiError, VoronoiOptions,
};

fn check(
    mesh: &Mesh,
    opts: &VoronoiOptions,
    what: &str,
    samples: usize,
) -> Vec<shardkit::Fragment> {
    let solid = Solid::new(mesh.clone()).unwrap_or_else(|e| panic!("{what}: {e}"));
    let frags = fracture_voronoi(&solid, opts).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(!frags.is_empty(), "{what}: no fragments");
    check_fragments(mesh, &frags, what, samples, opts.seed);
    frags
}

#[test]
fn builtin_meshes_break_into_closed_disjoint_cells() {
    for name in builtin::BUILTIN_NAMES {
        let m = builtin::builtin(name).unwrap();
        for (count, seed) in [(1, 1), (7, 2), (40, 3)] {
            let opts = VoronoiOptions {
                sites: Sites::Uniform { count },
                seed,
                ..Default::default()
            };
            let frags = check(&m, &opts, &format!("{name}/{count}"), 60);
            // Every site lies inside the mesh, so every cell gives at least one fragment.
            assert!(
                frags.len() >= count,
                "{name}/{count}: {} fragments",
                frags.len()
            );
        }
    }
}

#[test]
fn uniform_sites_lie_inside_the_mesh() {
    let m = builtin::builtin("torus").unwrap();
    let sites = voronoi_sites(&m, &Sites::Uniform { count: 200 }, 4).unwrap();
    assert_eq!(sites.len(), 200);
    let inside = PointInMesh::new(&m);
    assert!(sites.iter().all(|&s| inside.contains(s) == Some(true)));
}

#[test]
fn radial_sites_cluster_at_the_impact_point() {
    let m = builtin::builtin("sphere").unwrap();
    let point = [0.3, 0.0, 0.0];
    let radial = |falloff: f64| {
        let s = Sites::Radial {
            count: 300,
            point,
            radius: 0.4,
            falloff,
        };
        let sites = voronoi_sites(&m, &s, 9).unwrap();
        assert_eq!(sites.len(), 300);
        let d: Vec<f64> = sites
            .iter()
            .map(|s| {
                (0..3)
                    .map(|k| (s[k] - point[k]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        assert!(d.iter().all(|&x| x <= 0.4 + 1e-12));
        d.iter().sum::<f64>() / d.len() as f64
    };
    // A uniform ball has mean distance 3/4 of its radius; a falloff pulls sites in.
    let (flat, steep) = (radial(0.0), radial(3.0));
    assert!(flat > 0.25 && steep < 0.6 * flat, "{flat} {steep}");
    let opts = VoronoiOptions {
        sites: Sites::Radial {
            count: 30,
            point,
            radius: 0.4,
            falloff: 2.0,
        },
        seed: 3,
        ..Default::default()
    };
    check(&m, &opts, "sphere radial", 60);
}

#[test]
fn sites_outside_the_mesh_give_no_empty_fragments() {
    let m = builtin::builtin("cube").unwrap();
    // Two sites inside, one far outside whose cell misses the cube, one outside whose
    // cell takes a corner of it.
    let sites = vec![
        [-0.2, 0.0, 0.0],
        [0.2, 0.1, 0.0],
        [30.0, 0.0, 0.0],
        [0.9, 0.9, 0.9],
    ];
    let opts = VoronoiOptions {
        sites: Sites::Given(sites),
        ..Default::default()
    };
    let frags = check(&m, &opts, "cube given", 200);
    assert_eq!(frags.len(), 3);
    assert!(frags.iter().all(|f| f.mass.volume > 0.0));
}

#[test]
fn same_seed_same_bytes_other_seed_other_fragments() {
    let m = Solid::new(builtin::builtin("bunny").unwrap()).unwrap();
    let opts = VoronoiOptions {
        sites: Sites::Uniform { count: 30 },
        seed: 42,
        ..Default::default()
    };
    let a = fracture_voronoi(&m, &opts).unwrap();
    let b = fracture_voronoi(&m, &opts).unwrap();
    assert_eq!(a, b);
    let bytes = |f: &[shardkit::Fragment]| {
        f.iter()
            .flat_map(|f| f.mesh().positions().iter().flatten().map(|c| c.to_bits()))
            .collect::<Vec<u32>>()
    };
    assert_eq!(bytes(&a), bytes(&b));
    let c = fracture_voronoi(&m, &VoronoiOptions { seed: 43, ..opts }).unwrap();
    assert_ne!(a, c);
}

#[cfg(feature = "parallel")]
#[test]
fn parallel_and_serial_fragments_are_identical() {
    let m = Solid::new(builtin::builtin("bunny").unwrap()).unwrap();
    for count in [5, 100] {
        let opts = VoronoiOptions {
            sites: Sites::Uniform { count },
            seed: 11,
            ..Default::default()
        };
        let par = fracture_voronoi(
            &m,
            &VoronoiOptions {
                parallel: true,
                ..opts.clone()
            },
        );
        let ser = fracture_voronoi(
            &m,
            &VoronoiOptions {
                parallel: false,
                ..opts
            },
        );
        assert_eq!(par.unwrap(), ser.unwrap(), "{count}");
    }
}

#[test]
fn bad_sites_are_typed_errors() {
    let m = Solid::new(builtin::builtin("cube").unwrap()).unwrap();
    let run = |sites: Sites| {
        fracture_voronoi(
            &m,
            &VoronoiOptions {
                sites,
                ..Default::default()
            },
        )
    };
    assert!(matches!(
        run(Sites::Uniform { count: 0 }),
        Err(FractureError::InvalidOptions(_))
    ));
    assert!(matches!(
        run(Sites::Given(vec![[f64::NAN, 0.0, 0.0]])),
        Err(FractureError::InvalidOptions(_))
    ));
    assert!(matches!(
        run(Sites::Given(vec![[0.1, 0.0, 0.0], [0.1, 0.0, 0.0]])),
        Err(FractureError::Voronoi(VoronoiError::DuplicateSite { .. }))
    ));
    assert!(matches!(
        run(Sites::Radial {
            count: 3,
            point: [0.0; 3],
            radius: -1.0,
            falloff: 0.0
        }),
        Err(FractureError::InvalidOptions(_))
    ));
    // Both sites outside: the cube lies in the nearer one's cell, whole.
    let far = run(Sites::Given(vec![[5.0, 0.0, 0.0], [6.0, 0.0, 0.0]])).unwrap();
    assert_eq!(far.len(), 1);
    assert!((far[0].mass.volume - 1.0).abs() < 1e-12);
}

#[test]
fn shared_closed_meshes_fracture() {
    for &name in SHARED_CLOSED {
        let Some(m) = shared_mesh(name) else { continue };
        let count = if m.triangle_count() > 100_000 { 30 } else { 60 };
        let opts = VoronoiOptions {
            sites: Sites::Uniform { count },
            seed: 5,
            ..Default::default()
        };
        let samples = if m.triangle_count() > 30_000 { 8 } else { 30 };
        check(&m, &opts, name, samples);
    }
}
