//! Input decoders and property checks shared by the fuzz targets (issue 7).
//!
//! The decoders turn libFuzzer's bytes into the inputs that break geometry code: closed
//! meshes made from the built-in ones with every point moved, snapped to a coarse grid
//! (so that points, edges and faces fall exactly on cut planes), scaled by powers of two
//! from 2⁻⁶⁰ to 2⁶⁰; raw buffers with NaN, infinities and wild indices; planes through
//! mesh points with small integer normals. The checks are the core's public invariant
//! checkers (STYLE.md, habit 7): a fuzz target must never panic, and whatever the core
//! returns as fragments must be closed, free of degenerate triangles, of finite mass and
//! add up to the input's volume.

use arbitrary::{Result, Unstructured};
use shardkit::{
    builtin, check_closed, check_degenerate, volume, Fragment, Mesh, MeshBuffers, Plane, Solid,
};
use std::path::PathBuf;

/// Coordinates that often sit on a boundary case.
const SPECIAL: [f32; 12] = [
    0.0,
    -0.0,
    0.5,
    -0.5,
    1.0,
    1e-30,
    -1e-30,
    1e30,
    3.0e38,
    f32::NAN,
    f32::INFINITY,
    1e-45,
];

/// A coordinate: usually a small grid value, sometimes a special one, sometimes any f32.
pub fn coordinate(u: &mut Unstructured) -> Result<f32> {
    Ok(match u.int_in_range(0u8..=9)? {
        0 => SPECIAL[u.choose_index(SPECIAL.len())?],
        1 => f32::from_bits(u.arbitrary()?),
        _ => u.int_in_range(-8i8..=8)? as f32 * 0.25,
    })
}

/// Raw mesh buffers, valid or not: up to 48 vertices and 64 triangles, indices that may
/// point past the end, optional normals and UVs of any length.
pub fn raw_buffers(u: &mut Unstructured) -> Result<MeshBuffers> {
    let n = u.int_in_range(0usize..=48)?;
    let mut positions = Vec::with_capacity(n);
    for _ in 0..n {
        positions.push([coordinate(u)?, coordinate(u)?, coordinate(u)?]);
    }
    let t = u.int_in_range(0usize..=64)?;
    let mut indices = Vec::with_capacity(3 * t);
    for _ in 0..3 * t {
        indices.push(if u.ratio(1u8, 50)? {
            u.arbitrary()?
        } else {
            u.int_in_range(0..=(n as u32).max(1) - 1)?
        });
    }
    let normals = if u.ratio(1u8, 4)? {
        let m = if u.ratio(1u8, 8)? { n + 1 } else { n };
        Some((0..m).map(|_| [0.0, 0.0, 1.0]).collect())
    } else {
        None
    };
    Ok(MeshBuffers {
        positions,
        normals,
        uvs: None,
        indices,
        materials: None,
    })
}

/// A closed, outward-oriented mesh built from a small built-in one, every point moved (all
/// vertices of one point alike, so seams stay welded), then perhaps snapped to a grid and
/// scaled. Moving may fold it into a self-intersecting or degenerate mesh: the caller
/// checks with `Solid::new` and tests the properties only for solids.
pub fn closed_mesh(u: &mut Unstructured) -> Result<Mesh> {
    let base = match u.int_in_range(0u8..=4)? {
        0 => builtin::cube(1.0),
        1 => builtin::uv_sphere(0.5, u.int_in_range(3..=8)?, u.int_in_range(2..=6)?),
        2 => builtin::torus(0.375, 0.125, u.int_in_range(3..=8)?, u.int_in_range(3..=6)?),
        3 => builtin::box_with_hole(1.0, 0.5),
        _ => Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .expect("a tetrahedron"),
    };
    let amplitude = [0.0f32, 0.05, 0.2, 0.5][u.choose_index(4)?];
    let grid = [0.0f32, 0.5, 0.25, 0.125, 1.0 / 64.0][u.choose_index(5)?];
    let scale = 2f32.powi(u.int_in_range(-60i32..=60)?);
    let shift = [0.0f32, 1.0, -3.0, 1e6, 0.5][u.choose_index(5)?];
    let mut moved = vec![None; base.point_count()];
    let mut pick = |p: usize, at: [f32; 3], u: &mut Unstructured| -> Result<[f32; 3]> {
        if let Some(q) = moved[p] {
            return Ok(q);
        }
        let mut q = at;
        for c in &mut q {
            let d = u.int_in_range(-128i16..=127)? as f32 / 128.0;
            *c += amplitude * d;
            if grid > 0.0 {
                *c = (*c / grid).round() * grid;
            }
            *c = (*c + shift) * scale;
        }
        moved[p] = Some(q);
        Ok(q)
    };
    let pid = base.point_ids();
    let mut positions = Vec::with_capacity(base.vertex_count());
    for (v, &at) in base.positions().iter().enumerate() {
        positions.push(pick(pid[v] as usize, at, u)?);
    }
    let b = base.to_buffers();
    let keep_attributes = u.arbitrary::<bool>()?;
    Mesh::from_buffers(MeshBuffers {
        positions,
        normals: b.normals.filter(|_| keep_attributes),
        uvs: b.uvs.filter(|_| keep_attributes),
        indices: b.indices,
        materials: b.materials,
    })
    .map_err(|_| arbitrary::Error::IncorrectFormat)
}

/// The mesh as a solid that does not pass through itself, or `None`.
///
/// The properties are checked on these only. A cut of a self-intersecting solid may fail
/// where it meets the intersection (`CutError::SelfIntersecting`: its inside is not
/// defined there, or `NonManifold`), but never returns an open or non-manifold piece (the
/// inputs that once did are in fuzz/regressions/known-self-intersecting/).
///
/// With `SHARDKIT_FUZZ_ALL` set ([`fuzz_all`]), self-intersecting solids are taken too,
/// and any typed error is accepted for them.
pub fn clean_solid(mesh: Mesh) -> Option<Solid> {
    let solid = Solid::new(mesh).ok()?;
    if !fuzz_all() {
        shardkit::check_self_intersections(solid.mesh()).ok()?;
    }
    Some(solid)
}

/// Whether `SHARDKIT_FUZZ_ALL` is set: self-intersecting solids are fuzzed too.
pub fn fuzz_all() -> bool {
    std::env::var_os("SHARDKIT_FUZZ_ALL").is_some()
}

/// A plane: through one of the mesh's points, its bounds' centre or anywhere in its box,
/// with a small integer normal (axis-aligned, diagonal…) or any direction.
pub fn plane(u: &mut Unstructured, mesh: &Mesh) -> Result<Option<Plane>> {
    let (lo, hi) = mesh.bounds();
    let at = |t: [f64; 3]| [0, 1, 2].map(|k| lo[k] as f64 + t[k] * (hi[k] as f64 - lo[k] as f64));
    let origin = match u.int_in_range(0u8..=2)? {
        0 => {
            let v = u.choose_index(mesh.vertex_count())?;
            mesh.positions()[v].map(|c| c as f64)
        }
        1 => at([0.5; 3]),
        _ => {
            let mut t = [0.0; 3];
            for c in &mut t {
                *c = u.int_in_range(0u16..=1024)? as f64 / 1024.0;
            }
            at(t)
        }
    };
    let small = u.arbitrary::<bool>()?;
    let mut normal = [0.0; 3];
    for c in &mut normal {
        *c = if small {
            u.int_in_range(-3i8..=3)? as f64
        } else {
            u.int_in_range(-32768i32..=32767)? as f64 / 4096.0
        };
    }
    Ok(Plane::new(origin, normal).ok())
}

/// With `SHARDKIT_FUZZ_DUMP` set, prints `mesh` as Rust source (for a regression test)
/// and `extra` (the options) to stderr: run a crash input with it to see the case.
pub fn dump(mesh: &Mesh, extra: &dyn std::fmt::Debug) {
    if std::env::var_os("SHARDKIT_FUZZ_DUMP").is_none() {
        return;
    }
    let b = mesh.to_buffers();
    let bits: Vec<String> = b
        .positions
        .iter()
        .map(|p| {
            format!(
                "[{:#010x}, {:#010x}, {:#010x}]",
                p[0].to_bits(),
                p[1].to_bits(),
                p[2].to_bits()
            )
        })
        .collect();
    let tris: Vec<String> = mesh.triangles().iter().map(|t| format!("{t:?}")).collect();
    eprintln!(
        "SHARDKIT_FUZZ_DUMP\n// positions as f32 bits\nlet bits: &[[u32; 3]] = &[{}];\nlet triangles: Vec<[u32; 3]> = vec![{}];\n// {:?}\n// {extra:?}",
        bits.join(", "),
        tris.join(", "),
        b.positions,
    );
}

/// The total area of the meshes' triangles.
pub fn area(meshes: &[&Mesh]) -> f64 {
    let mut total = 0.0;
    for m in meshes {
        for t in m.triangles() {
            let [a, b, c] = t.map(|v| m.positions()[v as usize].map(|x| x as f64));
            let (u, w) = (
                [0, 1, 2].map(|k| b[k] - a[k]),
                [0, 1, 2].map(|k| c[k] - a[k]),
            );
            let n = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            total += 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        }
    }
    total
}

/// Whether the pieces' volume `found` agrees with the input's `expected` to what f32 cut
/// vertices allow: each cut vertex is rounded by at most half an ulp of the largest
/// coordinate (and snapped by a few), which moves the volume by at most that distance
/// times the area of the faces around it.
pub fn volumes_agree(found: f64, expected: f64, input: &Mesh, pieces: &[&Mesh]) -> bool {
    let (lo, hi) = input.bounds();
    let big = lo
        .iter()
        .chain(&hi)
        .fold(0.0f64, |m, &c| m.max(c.abs() as f64));
    let ulp = f32::EPSILON as f64 * big;
    (found - expected).abs() <= 1e-6 * expected.abs() + 16.0 * ulp * area(pieces)
}

/// Panics unless every piece is closed, free of degenerate triangles, and the pieces'
/// volumes add up to `input`'s.
pub fn check_pieces(input: &Mesh, pieces: &[&Mesh], what: &str) {
    let mut total = 0.0;
    for (i, p) in pieces.iter().enumerate() {
        if let Err(e) = check_closed(p) {
            panic!("{what}: piece {i} is not closed: {e}");
        }
        if let Err(e) = check_degenerate(p) {
            panic!("{what}: piece {i}: {e}");
        }
        total += volume(p);
    }
    let v = volume(input);
    assert!(
        volumes_agree(total, v, input, pieces),
        "{what}: pieces' volume {total} vs {v}"
    );
}

/// Panics unless the fragments are closed, non-degenerate, of finite mass, and conserve
/// the solid's volume.
pub fn check_fragments(solid: &Solid, fragments: &[Fragment], what: &str) {
    assert!(!fragments.is_empty(), "{what}: no fragments");
    for (i, f) in fragments.iter().enumerate() {
        let m = &f.mass;
        assert!(
            m.volume.is_finite()
                && m.centroid.iter().all(|c| c.is_finite())
                && m.inertia.iter().flatten().all(|c| c.is_finite()),
            "{what}: fragment {i} has non-finite mass properties {m:?}"
        );
    }
    let meshes: Vec<&Mesh> = fragments.iter().map(|f| f.mesh()).collect();
    check_pieces(solid.mesh(), &meshes, what);
}

/// A file in a per-process temporary folder (memory-backed where `/dev/shm` exists), for
/// the readers, which take paths.
pub fn temp_file(ext: &str) -> PathBuf {
    let dir = if std::path::Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    dir.join(format!("shardkit-fuzz-{}.{ext}", std::process::id()))
}

/// Reads `data` as a file with extension `ext` through `shardkit_io::read_scene`; for each
/// object read: `inspect`, then, for a solid of at most 2,000 triangles, a planar fracture
/// into two pieces, checked.
pub fn read_and_use(ext: &str, data: &[u8]) {
    let path = temp_file(ext);
    if std::fs::write(&path, data).is_err() {
        return;
    }
    let scene = shardkit_io::read_scene(&path);
    let _ = std::fs::remove_file(&path);
    let Ok(scene) = scene else { return };
    for o in &scene.objects {
        let _ = shardkit::inspect(&o.mesh);
        if o.mesh.triangle_count() > 2000 {
            continue;
        }
        if let Some(solid) = clean_solid(o.mesh.clone()) {
            dump(solid.mesh(), &"planar, 2 pieces");
            let options = shardkit::PlanarOptions {
                pieces: 2,
                parallel: false,
                ..Default::default()
            };
            if let Ok(frags) = shardkit::fracture_planar(&solid, &options) {
                check_fragments(&solid, &frags, "read, then planar fracture");
            }
        }
    }
}
