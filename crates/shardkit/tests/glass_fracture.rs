//! Glass: a radial and concentric 2D pattern placed at the impact point breaks a pane of
//! any outline and orientation through its whole thickness, into closed, disjoint
//! fragments whose volumes add up.

mod common;

use common::check_fragments;
use shardkit::{
    builtin, fracture_glass, glass_sites, pane_normal, FractureError, GlassOptions, GlassPattern,
    Mesh, PatternOptions, Solid,
};

/// A rotation taking z to `n` (unit), by Rodrigues' formula about z × n.
fn rotate_z_to(p: [f32; 3], n: [f64; 3]) -> [f32; 3] {
    let z = [0.0, 0.0, 1.0];
    let axis = [
        z[1] * n[2] - z[2] * n[1],
        z[2] * n[0] - z[0] * n[2],
        z[0] * n[1] - z[1] * n[0],
    ];
    let s = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let c = n[2];
    let p = p.map(|x| x as f64);
    if s < 1e-12 {
        return p.map(|x| x as f32);
    }
    let k = axis.map(|a| a / s);
    let kxp = [
        k[1] * p[2] - k[2] * p[1],
        k[2] * p[0] - k[0] * p[2],
        k[0] * p[1] - k[1] * p[0],
    ];
    let kdp = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
    [0, 1, 2].map(|i| (p[i] * c + kxp[i] * s + k[i] * kdp * (1.0 - c)) as f32)
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / l)
}

/// Panes: a rectangle and a round one (a flattened sphere), each tilted arbitrarily.
fn panes() -> Vec<(String, Mesh, [f64; 3], f64)> {
    let mut out = Vec::new();
    for (i, n) in [[0.0, 0.0, 1.0], [0.3, -0.5, 0.8], [1.0, 1.0, 0.2]]
        .into_iter()
        .enumerate()
    {
        let n = unit(n);
        let thick = 0.02;
        let rect = builtin::cube(1.0)
            .map_positions(|p| rotate_z_to([p[0] * 1.6, p[1], p[2] * thick as f32], n))
            .unwrap();
        out.push((format!("rectangle {i}"), rect, n, thick));
        let disc = builtin::uv_sphere(0.5, 48, 24)
            .map_positions(|p| {
                // The builtin sphere's axis is y: flatten along y, then turn y to z.
                let q = [p[0], -p[2], p[1] * (thick as f32)];
                rotate_z_to(q, n)
            })
            .unwrap();
        out.push((format!("disc {i}"), disc, n, thick));
    }
    out
}

#[test]
fn panes_of_any_outline_and_orientation_break_through_their_thickness() {
    let pattern = GlassPattern::radial(&PatternOptions::default()).unwrap();
    for (what, pane, n, _) in panes() {
        let solid = Solid::new(pane.clone()).unwrap_or_else(|e| panic!("{what}: {e}"));
        // The thin direction is found from the pane alone.
        let found = pane_normal(&pane);
        let dot = (0..3).map(|k| found[k] * n[k]).sum::<f64>();
        assert!(dot.abs() > 1.0 - 1e-6, "{what}: normal {found:?} vs {n:?}");
        let impact = [0.1 * n[1], 0.1 * n[2], 0.1 * n[0]];
        let opts = GlassOptions {
            impact,
            radius: 0.4,
            rotation: 0.3,
            ..Default::default()
        };
        let frags =
            fracture_glass(&solid, &pattern, &opts).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(frags.len() > 30, "{what}: {} fragments", frags.len());
        check_fragments(&pane, &frags, &what, 150, 3);
        // Every fragment spans the pane's thickness: its extent along the normal is the
        // pane's, wherever it lies.
        let extent = |m: &Mesh| {
            let d: Vec<f64> = m
                .positions()
                .iter()
                .map(|p| (0..3).map(|k| p[k] as f64 * n[k]).sum::<f64>())
                .collect();
            d.iter().cloned().fold(f64::MIN, f64::max) - d.iter().cloned().fold(f64::MAX, f64::min)
        };
        let full = extent(&pane);
        for (i, f) in frags.iter().enumerate() {
            // Every cut face is at right angles to the pane: no fragment is thinner than
            // the pane where it lies (the disc thins towards its rim, so only require a
            // part of its full thickness there).
            let e = extent(f.mesh());
            let floor = if what.starts_with("rectangle") {
                1.0 - 1e-4
            } else {
                0.05
            };
            assert!(
                e >= floor * full,
                "{what}: fragment {i} is {e} thick, the pane {full}"
            );
        }
    }
}

#[test]
fn shards_are_smaller_near_the_impact() {
    let pattern = GlassPattern::radial(&PatternOptions::default()).unwrap();
    let pane = builtin::cube(1.0)
        .map_positions(|p| [p[0] * 2.0, p[1] * 2.0, p[2] * 0.01])
        .unwrap();
    let solid = Solid::new(pane).unwrap();
    let impact = [0.2, -0.1, 0.005];
    let frags = fracture_glass(
        &solid,
        &pattern,
        &GlassOptions {
            impact,
            radius: 0.6,
            ..Default::default()
        },
    )
    .unwrap();
    let dist = |c: [f64; 3]| ((c[0] - impact[0]).powi(2) + (c[1] - impact[1]).powi(2)).sqrt();
    let (mut near, mut far) = (Vec::new(), Vec::new());
    for f in &frags {
        if dist(f.mass.centroid) < 0.2 {
            near.push(f.mass.volume);
        } else if dist(f.mass.centroid) > 0.4 {
            far.push(f.mass.volume);
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(!near.is_empty() && !far.is_empty());
    assert!(
        mean(&near) * 4.0 < mean(&far),
        "{} vs {}",
        mean(&near),
        mean(&far)
    );
}

#[test]
fn pattern_sites_are_placed_scaled_and_turned() {
    let pattern = GlassPattern::from_points(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap();
    let pane = builtin::cube(1.0);
    let opts = GlassOptions {
        impact: [0.1, 0.2, 0.3],
        radius: 2.0,
        rotation: std::f64::consts::FRAC_PI_2,
        normal: Some([0.0, 0.0, 3.0]),
        ..Default::default()
    };
    let s = glass_sites(&pane, &pattern, &opts).unwrap();
    assert_eq!(s[0], [0.1, 0.2, 0.3]);
    for p in &s {
        assert!((p[2] - 0.3).abs() < 1e-12, "{p:?} leaves the plane");
    }
    let d = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
    assert!((d(s[0], s[1]) - 2.0).abs() < 1e-12 && (d(s[0], s[2]) - 2.0).abs() < 1e-12);
    // A quarter turn takes the pattern's x axis onto its y axis.
    let unturned = glass_sites(
        &pane,
        &pattern,
        &GlassOptions {
            rotation: 0.0,
            ..opts
        },
    )
    .unwrap();
    assert!(
        d(s[1], unturned[2]) < 1e-12,
        "{:?} vs {:?}",
        s[1],
        unturned[2]
    );
}

#[test]
fn same_seed_same_pattern_and_fragments() {
    let p = PatternOptions {
        seed: 5,
        ..Default::default()
    };
    let a = GlassPattern::radial(&p).unwrap();
    assert_eq!(a, GlassPattern::radial(&p).unwrap());
    assert_ne!(
        a,
        GlassPattern::radial(&PatternOptions { seed: 6, ..p }).unwrap()
    );
    let (_, pane, _, _) = panes().remove(2);
    let solid = Solid::new(pane).unwrap();
    let o = GlassOptions::default();
    assert_eq!(
        fracture_glass(&solid, &a, &o).unwrap(),
        fracture_glass(&solid, &a, &o).unwrap()
    );
}

#[test]
fn bad_patterns_and_placements_are_typed_errors() {
    let bad = |p: PatternOptions| {
        matches!(
            GlassPattern::radial(&p),
            Err(FractureError::InvalidOptions(_))
        )
    };
    let d = PatternOptions::default();
    assert!(bad(PatternOptions { rays: 0, ..d }));
    assert!(bad(PatternOptions { rings: 0, ..d }));
    assert!(bad(PatternOptions {
        growth: f64::NAN,
        ..d
    }));
    assert!(bad(PatternOptions { jitter: 0.9, ..d }));
    assert!(GlassPattern::from_points(vec![]).is_err());
    assert!(GlassPattern::from_points(vec![[f64::INFINITY, 0.0]]).is_err());
    let pattern = GlassPattern::radial(&d).unwrap();
    let solid = Solid::new(builtin::cube(1.0)).unwrap();
    for o in [
        GlassOptions {
            radius: 0.0,
            ..Default::default()
        },
        GlassOptions {
            impact: [f64::NAN, 0.0, 0.0],
            ..Default::default()
        },
        GlassOptions {
            normal: Some([0.0; 3]),
            ..Default::default()
        },
    ] {
        assert!(matches!(
            fracture_glass(&solid, &pattern, &o),
            Err(FractureError::InvalidOptions(_))
        ));
    }
}
