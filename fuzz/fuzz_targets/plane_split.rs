//! The plane cut on arbitrary meshes and planes.
//!
//! Raw buffers (anything `Mesh::from_buffers` accepts, open, non-manifold or degenerate)
//! must never make `plane_split` panic, with or without caps. For a solid (closed,
//! oriented, non-degenerate, outward) that does not pass through itself, a successful
//! cut gives closed, non-degenerate pieces whose volumes add up to the input's; the only
//! errors allowed are `CutError::SelfIntersecting` (touching itself along the cut),
//! `CutError::Unrepresentable` and `CutError::DegenerateCap` (a mesh a few f32 ulps
//! across, or spanning 10^70: the cut vertices cannot be told apart).
#![no_main]

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use shardkit::{plane_split, CutError, CutOptions, Mesh};
use shardkit_fuzz::{check_pieces, clean_solid, closed_mesh, plane, raw_buffers};

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok(raw) = u.arbitrary::<bool>() else {
        return;
    };
    if raw {
        let Ok(buffers) = raw_buffers(&mut u) else {
            return;
        };
        let Ok(mesh) = Mesh::from_buffers(buffers) else {
            return;
        };
        let Ok(Some(p)) = plane(&mut u, &mesh) else {
            return;
        };
        let _ = plane_split(&mesh, &p, &CutOptions::default());
        let _ = plane_split(&mesh, &p, &CutOptions { caps: None });
        return;
    }
    let Ok(mesh) = closed_mesh(&mut u) else {
        return;
    };
    let Ok(Some(p)) = plane(&mut u, &mesh) else {
        return;
    };
    let Some(solid) = clean_solid(mesh) else {
        return;
    };
    shardkit_fuzz::dump(solid.mesh(), &p);
    match plane_split(solid.mesh(), &p, &CutOptions::default()) {
        Ok(split) => {
            let pieces: Vec<&Mesh> = [&split.below, &split.above].into_iter().flatten().collect();
            check_pieces(solid.mesh(), &pieces, "plane_split");
        }
        Err(
            CutError::SelfIntersecting { .. }
            | CutError::Unrepresentable { .. }
            | CutError::DegenerateCap { .. },
        ) => {}
        // Self-intersecting solids (SHARDKIT_FUZZ_ALL) may get any typed error; only
        // broken pieces fail there.
        Err(_) if shardkit_fuzz::fuzz_all() => {}
        Err(e) => panic!("plane_split of a solid without self-intersections failed: {e}"),
    }
});
