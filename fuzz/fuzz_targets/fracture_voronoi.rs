//! Voronoi fracture of arbitrary solids (that do not pass through themselves) with arbitrary sites (uniform, radial at an
//! impact, or given, duplicates and outside points included): never a panic; every
//! fragment closed, non-degenerate, of finite mass, the volumes adding up.
#![no_main]

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use shardkit::{fracture_voronoi, Sites, VoronoiOptions};
use shardkit_fuzz::{check_fragments, clean_solid, closed_mesh};

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok(mesh) = closed_mesh(&mut u) else {
        return;
    };
    let Some(solid) = clean_solid(mesh) else {
        return;
    };
    let (lo, hi) = solid.mesh().bounds();
    let point = |u: &mut Unstructured| {
        [0, 1, 2].map(|k| {
            let t = u.int_in_range(-256i16..=1280).unwrap_or(512) as f64 / 1024.0;
            lo[k] as f64 + t * (hi[k] as f64 - lo[k] as f64)
        })
    };
    let size = (0..3)
        .map(|k| hi[k] as f64 - lo[k] as f64)
        .fold(0.0, f64::max);
    let sites = match u.int_in_range(0u8..=2).unwrap_or(0) {
        0 => Sites::Uniform {
            count: u.int_in_range(0usize..=12).unwrap_or(4),
        },
        1 => Sites::Radial {
            count: u.int_in_range(0usize..=12).unwrap_or(4),
            point: point(&mut u),
            radius: size * [0.05, 0.3, 1.0, 0.0][u.choose_index(4).unwrap_or(1)],
            falloff: [0.0, 1.0, 3.0][u.choose_index(3).unwrap_or(1)],
        },
        _ => {
            let n = u.int_in_range(0usize..=10).unwrap_or(3);
            let mut pts = Vec::with_capacity(n);
            for i in 0..n {
                // Repeat an earlier site now and then: duplicates must be handled.
                if i > 0 && u.ratio(1u8, 6).unwrap_or(false) {
                    pts.push(pts[i - 1]);
                } else {
                    pts.push(point(&mut u));
                }
            }
            Sites::Given(pts)
        }
    };
    let options = VoronoiOptions {
        sites,
        seed: u.arbitrary().unwrap_or(0),
        parallel: false,
        ..Default::default()
    };
    shardkit_fuzz::dump(solid.mesh(), &options);
    let Ok(frags) = fracture_voronoi(&solid, &options) else {
        return;
    };
    check_fragments(&solid, &frags, "fracture_voronoi");
});
