//! Shared helpers for the integration tests: loading ../shared/meshes (skipping cleanly
//! when absent), checking pieces, and a seeded RNG.
#![allow(dead_code)]

use shardkit::{
    check_closed, check_degenerate, plane_split, volume, CutOptions, Mesh, MeshBuffers, Plane,
    INSIDE_MATERIAL,
};
use std::collections::HashMap;
use std::path::PathBuf;

/// The shared mesh folder: `$SHARDKIT_SHARED/meshes`, or `../shared/meshes` beside the
/// checkout.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("SHARDKIT_SHARED") {
        Some(d) => PathBuf::from(d).join("meshes"),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes"),
    };
    dir.is_dir().then_some(dir)
}

/// Loads an OBJ from the shared folder, or prints why it is skipped and returns `None`.
pub fn shared_mesh(name: &str) -> Option<Mesh> {
    let Some(dir) = shared_dir() else {
        eprintln!("SKIP: ../shared/meshes is absent; {name} not tested");
        return None;
    };
    let path = dir.join(name);
    if !path.is_file() {
        eprintln!("SKIP: {} is absent", path.display());
        return None;
    }
    Some(load_obj(&path))
}

/// Loads an OBJ with tobj, one material per object, splitting vertices at seams.
pub fn load_obj(path: &std::path::Path) -> Mesh {
    let (models, _) = tobj::load_obj(
        path,
        &tobj::LoadOptions {
            single_index: true,
            triangulate: true,
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let all_uv = models.iter().all(|m| !m.mesh.texcoords.is_empty());
    let all_n = models.iter().all(|m| !m.mesh.normals.is_empty());
    let mut b = MeshBuffers {
        normals: all_n.then(Vec::new),
        uvs: all_uv.then(Vec::new),
        materials: Some(Vec::new()),
        ..Default::default()
    };
    for (k, m) in models.iter().enumerate() {
        let base = b.positions.len() as u32;
        let mm = &m.mesh;
        b.positions
            .extend(mm.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        if let Some(n) = &mut b.normals {
            n.extend(mm.normals.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        }
        if let Some(t) = &mut b.uvs {
            t.extend(mm.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]));
        }
        b.indices.extend(mm.indices.iter().map(|i| i + base));
        b.materials
            .as_mut()
            .unwrap()
            .extend(std::iter::repeat_n(k as u32, mm.indices.len() / 3));
    }
    Mesh::from_buffers(b).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The closed meshes of ../shared/meshes that the tests cut.
pub const SHARED_CLOSED: &[&str] = &[
    "armadillo.obj",
    "bunny-reduced.obj",
    "bunny-small.obj",
    "bunny-medium.obj",
    "bunny-large.obj",
    "cube.obj",
    "fandisk.obj",
    "rocker-arm.obj",
    "sphere.obj",
    "spot-uv.obj",
    "torus.obj",
];

/// A small, fast, seeded generator (SplitMix64), so tests are reproducible.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    /// A uniformly random unit vector.
    pub fn unit(&mut self) -> [f64; 3] {
        loop {
            let v = [
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            ];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.1 && l <= 1.0 {
                return v.map(|c| c / l);
            }
        }
    }
}

/// A plane through a random point of the mesh's bounds (shrunk a little) with a random
/// normal.
pub fn random_plane(mesh: &Mesh, rng: &mut Rng) -> Plane {
    let (lo, hi) = mesh.bounds();
    let o = [0, 1, 2].map(|k| {
        let (a, b) = (lo[k] as f64, hi[k] as f64);
        let m = (b - a) * 0.1;
        rng.range(a + m, b - m)
    });
    Plane::new(o, rng.unit()).unwrap()
}

/// Cuts `mesh` by `plane` and checks every piece: closed, oriented, no degenerate
/// triangles, volumes adding up (relative 1e-5). Returns the pieces.
pub fn cut_and_check(mesh: &Mesh, plane: &Plane, what: &str) -> Vec<Mesh> {
    let split = plane_split(mesh, plane, &CutOptions::default())
        .unwrap_or_else(|e| panic!("{what}: cut failed: {e} (plane {plane:?})"));
    let pieces: Vec<Mesh> = [split.below, split.above].into_iter().flatten().collect();
    assert!(!pieces.is_empty(), "{what}: no pieces");
    check_pieces(mesh, &pieces, what, plane);
    pieces
}

/// Like [`cut_and_check`], but a mesh that passes through itself may refuse the cut with
/// `CutError::SelfIntersecting`: accepted only where one of the mesh's intersecting
/// triangle pairs (`pairs`, from `self_intersections`) lies within 1% of the mesh's size
/// of the reported point. Returns whether the cut was made.
pub fn cut_and_check_allowing_self_intersection(
    mesh: &Mesh,
    plane: &Plane,
    what: &str,
    pairs: &[[u32; 2]],
) -> bool {
    match plane_split(mesh, plane, &CutOptions::default()) {
        Ok(split) => {
            let pieces: Vec<Mesh> = [split.below, split.above].into_iter().flatten().collect();
            check_pieces(mesh, &pieces, what, plane);
            true
        }
        Err(shardkit::CutError::SelfIntersecting { near }) => {
            let (lo, hi) = mesh.bounds();
            let size = (0..3).map(|k| (hi[k] - lo[k]) as f64).fold(0.0, f64::max);
            let close = pairs.iter().flatten().any(|&t| {
                mesh.triangles()[t as usize].iter().any(|&v| {
                    let p = mesh.positions()[v as usize];
                    (0..3).all(|k| (p[k] as f64 - near[k]).abs() <= 0.01 * size)
                })
            });
            assert!(close, "{what}: SelfIntersecting at {near:?}, but no intersecting triangles there (plane {plane:?})");
            false
        }
        Err(e) => panic!("{what}: cut failed: {e} (plane {plane:?})"),
    }
}

pub fn check_pieces(mesh: &Mesh, pieces: &[Mesh], what: &str, plane: &Plane) {
    let v0 = volume(mesh);
    let input_all_used = all_vertices_used(mesh);
    let mut total = 0.0;
    for (i, p) in pieces.iter().enumerate() {
        check_closed(p)
            .unwrap_or_else(|e| panic!("{what}: piece {i} not closed: {e} (plane {plane:?})"));
        check_degenerate(p).unwrap_or_else(|e| panic!("{what}: piece {i}: {e} (plane {plane:?})"));
        assert!(
            !input_all_used || all_vertices_used(p),
            "{what}: piece {i} has unused vertices"
        );
        // Re-weld by exact position: the topology must not change, so no two cut
        // vertices that should meet differ in position (no crack), and no two points share
        // a position.
        let rewelded = Mesh::from_buffers(p.to_buffers()).unwrap();
        assert_eq!(
            rewelded.point_count(),
            p.point_count(),
            "{what}: piece {i}: point ids disagree with positions"
        );
        check_closed(&rewelded)
            .unwrap_or_else(|e| panic!("{what}: piece {i} cracks when re-welded: {e}"));
        let v = volume(p);
        assert!(
            v > 0.0,
            "{what}: piece {i} has volume {v} (plane {plane:?})"
        );
        total += v;
    }
    let rel = (total - v0).abs() / v0.abs();
    assert!(
        rel <= 1e-5,
        "{what}: volume {total} vs {v0} (rel {rel:e}) (plane {plane:?})"
    );
}

/// The cap polygons of a piece: the boundary of its inside-material triangles, as 2D
/// points in the plane's frame and directed constraint edges (inside on the left when the
/// cap faces the plane's normal, i.e. for the piece below).
pub fn cap_polygons(piece: &Mesh, plane: &Plane) -> (Vec<[f64; 2]>, Vec<[u32; 2]>) {
    let mut directed: HashMap<(u32, u32), i32> = HashMap::new();
    for (t, tri) in piece.triangles().iter().enumerate() {
        if piece.materials()[t] != INSIDE_MATERIAL {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            *directed.entry((a.min(b), a.max(b))).or_insert(0) += if a < b { 1 } else { -1 };
        }
    }
    let mut keys: Vec<_> = directed.into_iter().filter(|&(_, n)| n != 0).collect();
    keys.sort();
    let mut local: HashMap<u32, u32> = HashMap::new();
    let mut pts = Vec::new();
    let mut edges = Vec::new();
    for ((lo, hi), n) in keys {
        let (a, b) = if n > 0 { (lo, hi) } else { (hi, lo) };
        let mut id = |v: u32| {
            *local.entry(v).or_insert_with(|| {
                pts.push(plane.project(piece.positions()[v as usize].map(|c| c as f64)));
                (pts.len() - 1) as u32
            })
        };
        edges.push([id(a), id(b)]);
    }
    (pts, edges)
}

/// The winding number of a closed mesh around `q` (sum of signed solid angles / 4π, by
/// Van Oosterom and Strackee's formula): about 1 inside, 0 outside.
pub fn winding_number(mesh: &Mesh, q: [f64; 3]) -> f64 {
    let mut total = 0.0;
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|v| {
            let p = mesh.positions()[v as usize];
            [p[0] as f64 - q[0], p[1] as f64 - q[1], p[2] as f64 - q[2]]
        });
        let la = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let lb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        let lc = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0]);
        let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        let den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
        total += 2.0 * det.atan2(den);
    }
    total / (4.0 * std::f64::consts::PI)
}

/// Random points in the mesh's bounds that lie clearly inside it (winding number > 0.9).
pub fn inside_samples(mesh: &Mesh, n: usize, rng: &mut Rng) -> Vec<[f64; 3]> {
    let (lo, hi) = mesh.bounds();
    let mut out = Vec::new();
    for _ in 0..n * 50 {
        if out.len() == n {
            break;
        }
        let p = [0, 1, 2].map(|k| rng.range(lo[k] as f64, hi[k] as f64));
        if winding_number(mesh, p) > 0.9 {
            out.push(p);
        }
    }
    out
}

/// Whether every vertex is used by some triangle.
pub fn all_vertices_used(m: &Mesh) -> bool {
    let mut referenced = vec![false; m.vertex_count()];
    for t in m.triangles() {
        for &v in t {
            referenced[v as usize] = true;
        }
    }
    referenced.iter().all(|&r| r)
}

/// Checks the fragments of `mesh`: each closed, oriented, non-degenerate and without
/// cracks, volumes adding up, mass properties matching, and every one of `samples` random
/// points inside the input inside exactly one fragment, by winding number.
pub fn check_fragments(
    mesh: &Mesh,
    frags: &[shardkit::Fragment],
    what: &str,
    samples: usize,
    seed: u64,
) {
    let meshes: Vec<Mesh> = frags.iter().map(|f| f.mesh().clone()).collect();
    let any_plane = Plane::new([0.0; 3], [0.0, 0.0, 1.0]).unwrap();
    check_pieces(mesh, &meshes, what, &any_plane);
    for f in frags {
        assert!((f.mass.volume - volume(f.mesh())).abs() < 1e-12);
    }
    let mut rng = Rng(seed ^ 0xabc);
    for p in inside_samples(mesh, samples, &mut rng) {
        let inside: Vec<usize> = meshes
            .iter()
            .enumerate()
            .filter(|(_, m)| winding_number(m, p) > 0.5)
            .map(|(i, _)| i)
            .collect();
        assert_eq!(
            inside.len(),
            1,
            "{what}: sample {p:?} inside fragments {inside:?}"
        );
    }
}

/// The median time of `runs` calls of `f`, in ms (for the benchmarks, which print it).
pub fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let s = std::time::Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}
