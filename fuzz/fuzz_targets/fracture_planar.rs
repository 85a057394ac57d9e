//! Planar fracture of arbitrary solids (that do not pass through themselves) with arbitrary options: never a panic; every
//! fragment closed, non-degenerate, of finite mass, the volumes adding up; and the same
//! fragments on one and on several threads.
#![no_main]

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use shardkit::{fracture_planar, fragments_hash, CutPoint, Normals, PlanarOptions};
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
    let Ok(pieces) = u.int_in_range(0usize..=12) else {
        return;
    };
    let Ok(seed) = u.arbitrary::<u64>() else {
        return;
    };
    let Ok(mode) = u.int_in_range(0u8..=3) else {
        return;
    };
    let mut t = [0.0f64; 3];
    for c in &mut t {
        *c = u.int_in_range(-256i16..=1280).unwrap_or(512) as f64 / 1024.0;
    }
    let impact = [0, 1, 2].map(|k| lo[k] as f64 + t[k] * (hi[k] as f64 - lo[k] as f64));
    let size = (0..3)
        .map(|k| hi[k] as f64 - lo[k] as f64)
        .fold(0.0, f64::max);
    let point = match mode {
        0 => CutPoint::Centre,
        1 => CutPoint::Impact(impact),
        2 => CutPoint::NearImpact {
            point: impact,
            radius: size * 0.1,
        },
        _ => CutPoint::NearImpact {
            point: impact,
            radius: -1.0,
        },
    };
    let normals = match u.int_in_range(0u8..=2).unwrap_or(0) {
        0 => Normals::Random,
        1 => Normals::Axes {
            x: true,
            y: false,
            z: true,
        },
        _ => Normals::Axes {
            x: false,
            y: false,
            z: false,
        },
    };
    let options = PlanarOptions {
        pieces,
        seed,
        point,
        normals,
        max_attempts: u.int_in_range(0u32..=8).unwrap_or(8),
        parallel: false,
        ..Default::default()
    };
    shardkit_fuzz::dump(solid.mesh(), &options);
    let Ok(frags) = fracture_planar(&solid, &options) else {
        return;
    };
    check_fragments(&solid, &frags, "fracture_planar");
    assert!(frags.len() >= pieces.min(1), "{} fragments", frags.len());
    let parallel = fracture_planar(
        &solid,
        &PlanarOptions {
            parallel: true,
            ..options
        },
    )
    .expect("the parallel run fails where the serial one did not");
    assert_eq!(
        fragments_hash(&frags),
        fragments_hash(&parallel),
        "serial and parallel differ"
    );
});
