//! Bonds between fragments: the area where two fragments' caps meet, whatever later cuts
//! did to the cap triangles on either side. Every fragment's cap area is bonded to its
//! neighbours, exactly once, and the bond graph of one broken piece is connected.

mod common;

use common::cut_and_check;
use shardkit::{
    builtin, fracture_glass, fracture_planar, fracture_voronoi, fragment_bonds, Bond, BondOptions,
    GlassOptions, GlassPattern, Mesh, PatternOptions, PlanarOptions, Plane, Sites, Solid,
    VoronoiOptions, INSIDE_MATERIAL,
};
use std::collections::HashMap;

/// The positions of a triangle, in f64.
fn corners(m: &Mesh, t: usize) -> [[f64; 3]; 3] {
    m.triangles()[t].map(|v| m.positions()[v as usize].map(f64::from))
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Twice the area vector of a triangle.
fn cross(p: [[f64; 3]; 3]) -> [f64; 3] {
    let u = [0, 1, 2].map(|k| p[1][k] - p[0][k]);
    let v = [0, 1, 2].map(|k| p[2][k] - p[0][k]);
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

fn area(p: [[f64; 3]; 3]) -> f64 {
    0.5 * dot(cross(p), cross(p)).sqrt()
}

/// The triangles of a mesh's cap material.
fn caps(m: &Mesh) -> impl Iterator<Item = usize> + '_ {
    (0..m.triangle_count()).filter(|&t| m.materials()[t] == INSIDE_MATERIAL)
}

/// The total area of a mesh's triangles of the cap material.
fn cap_area(m: &Mesh) -> f64 {
    caps(m).map(|t| area(corners(m, t))).sum()
}

/// The length of the edges where a mesh's caps end or fold, counted once per cap
/// triangle beside them: all but those shared by two cap triangles in one plane.
fn cap_boundary(m: &Mesh) -> f64 {
    let mut edges: HashMap<[u32; 2], (f64, Vec<[f64; 3]>)> = HashMap::new();
    for t in caps(m) {
        let p = corners(m, t);
        let c = cross(p);
        let normal = c.map(|x| x / dot(c, c).sqrt());
        let ids = m.triangles()[t].map(|v| m.point_ids()[v as usize]);
        for k in 0..3 {
            let (a, b) = (ids[k], ids[(k + 1) % 3]);
            let d = [0, 1, 2].map(|i| p[(k + 1) % 3][i] - p[k][i]);
            let (_, normals) = edges
                .entry([a.min(b), a.max(b)])
                .or_insert((dot(d, d).sqrt(), Vec::new()));
            normals.push(normal);
        }
    }
    edges
        .values()
        .filter(|(_, n)| !(n.len() == 2 && dot(n[0], n[1]) > 0.9999))
        .map(|(length, n)| length * n.len() as f64)
        .sum()
}

fn bonds_of(meshes: &[Mesh]) -> Vec<Bond> {
    let refs: Vec<&Mesh> = meshes.iter().collect();
    fragment_bonds(&refs, &BondOptions::default())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The properties of any list of bonds: sorted, unique, smaller fragment first, in
/// range, unit normals.
fn check_list(count: usize, bonds: &[Bond], what: &str) {
    for w in bonds.windows(2) {
        assert!(
            w[0].fragments < w[1].fragments,
            "{what}: unsorted or repeated"
        );
    }
    for b in bonds {
        let [i, j] = b.fragments.map(|f| f as usize);
        assert!(i < j && j < count, "{what}: {:?}", b.fragments);
        let len = dot(b.normal, b.normal).sqrt();
        assert!((len - 1.0).abs() < 1e-12, "{what}: normal {:?}", b.normal);
    }
}

/// The properties every set of bonds of one broken piece has: those of [`check_list`], a
/// connected graph, and each fragment's bonds adding up to its cap area.
///
/// The only error is the f32 rounding of the cut vertices: a later cut of one side puts a
/// new vertex, rounded, on a cap edge that the other side keeps whole, so the two sides'
/// caps differ by slivers at most half an f32 spacing wide along the caps' boundaries.
/// That is the bound: for the bunny at its own scale it is about 1e-6 of a fragment's cap
/// area, and the worst fragments come to a sixth of it; moved by 1e4, its f32 spacing is
/// 2,000 times coarser relative to its size, and so are the bound and the mismatch.
fn check_bonds(meshes: &[Mesh], bonds: &[Bond], what: &str) {
    check_list(meshes.len(), bonds, what);
    let max_abs = meshes.iter().fold(0.0f64, |m, mesh| {
        let (lo, hi) = mesh.bounds();
        (0..3).fold(m, |m, k| m.max(lo[k].abs() as f64).max(hi[k].abs() as f64))
    });
    let spacing = max_abs * f32::EPSILON as f64;
    let mut bonded = vec![0.0; meshes.len()];
    let mut parent: Vec<usize> = (0..meshes.len()).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for b in bonds {
        let [i, j] = b.fragments.map(|f| f as usize);
        bonded[i] += b.area;
        bonded[j] += b.area;
        let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
        parent[ri] = rj;
    }
    for (i, m) in meshes.iter().enumerate() {
        let own = cap_area(m);
        let bound = 0.5 * spacing * cap_boundary(m) + 1e-9 * own;
        assert!(
            (bonded[i] - own).abs() <= bound,
            "{what}: fragment {i} bonds {} of its cap area {own} (rel {:e}, bound {:e})",
            bonded[i],
            rel(bonded[i], own),
            bound / own
        );
    }
    let r0 = root(&mut parent, 0);
    for i in 0..meshes.len() {
        assert_eq!(root(&mut parent, i), r0, "{what}: fragment {i} is cut off");
    }
}

fn meshes(frags: &[shardkit::Fragment]) -> Vec<Mesh> {
    frags.iter().map(|f| f.mesh().clone()).collect()
}

fn planar(mesh: &Mesh, pieces: usize, seed: u64) -> Vec<Mesh> {
    let solid = Solid::new(mesh.clone()).unwrap();
    let opts = PlanarOptions {
        pieces,
        seed,
        ..Default::default()
    };
    meshes(&fracture_planar(&solid, &opts).unwrap())
}

fn voronoi(mesh: &Mesh, sites: usize, seed: u64) -> Vec<Mesh> {
    let solid = Solid::new(mesh.clone()).unwrap();
    let opts = VoronoiOptions {
        sites: Sites::Uniform { count: sites },
        seed,
        ..Default::default()
    };
    meshes(&fracture_voronoi(&solid, &opts).unwrap())
}

fn centre(m: &Mesh) -> [f64; 3] {
    let (lo, hi) = m.bounds();
    [0, 1, 2].map(|k| 0.5 * (lo[k] as f64 + hi[k] as f64))
}

/// The cube cut through its centre along x, each half along y, each quarter along z.
fn octants(cube: &Mesh) -> Vec<Mesh> {
    let c = centre(cube);
    let mut pieces = vec![cube.clone()];
    for axis in 0..3 {
        let mut n = [0.0; 3];
        n[axis] = 1.0;
        let plane = Plane::new(c, n).unwrap();
        pieces = pieces
            .iter()
            .flat_map(|p| cut_and_check(p, &plane, "octants"))
            .collect();
    }
    pieces
}

fn check_octants(cube: &Mesh, what: &str) {
    let (lo, hi) = cube.bounds();
    let side = (hi[0] - lo[0]) as f64;
    let pieces = octants(cube);
    assert_eq!(pieces.len(), 8, "{what}");
    let bonds = bonds_of(&pieces);
    assert_eq!(bonds.len(), 12, "{what}: {bonds:?}");
    check_bonds(&pieces, &bonds, what);
    let reach = side + centre(cube).iter().fold(0.0f64, |m, c| m.max(c.abs()));
    for b in &bonds {
        let [p, q] = b.fragments.map(|f| centre(&pieces[f as usize]));
        assert!(rel(b.area, side * side / 4.0) <= 1e-9, "{what}: {b:?}");
        // One axis, pointing from the first octant to the second.
        let axis = (0..3).find(|&k| b.normal[k].abs() == 1.0);
        let Some(axis) = axis else {
            panic!("{what}: normal {:?} is not an axis", b.normal)
        };
        assert!(
            (0..3).all(|k| k == axis || b.normal[k] == 0.0),
            "{what}: {b:?}"
        );
        assert!((q[axis] - p[axis]) * b.normal[axis] > 0.0, "{what}: {b:?}");
        // The shared square's centre: halfway between the two octants' centres.
        for k in 0..3 {
            let mid = 0.5 * (p[k] + q[k]);
            assert!((b.centroid[k] - mid).abs() <= 1e-9 * reach, "{what}: {b:?}");
        }
    }
}

#[test]
fn cube_octants_bond_by_quarter_faces() {
    let cube = builtin::cube(1.0);
    assert_eq!(cube.bounds(), ([-0.5; 3], [0.5; 3]));
    check_octants(&cube, "cube");
}

#[test]
fn octant_bonds_hold_at_any_scale_and_offset() {
    let cube = builtin::cube(1.0);
    for s in [1e-6f32, 1e6] {
        let scaled = cube.map_positions(|p| p.map(|c| c * s)).unwrap();
        check_octants(&scaled, &format!("cube scaled by {s}"));
    }
    let moved = cube.map_positions(|p| p.map(|c| c + 1e4)).unwrap();
    check_octants(&moved, "cube moved by 1e4");
}

#[test]
fn one_cut_bond_equals_the_cap() {
    let bunny = builtin::bunny();
    let plane = Plane::new(centre(&bunny), [0.3, 1.0, -0.2]).unwrap();
    let halves = cut_and_check(&bunny, &plane, "bunny");
    assert_eq!(halves.len(), 2);
    let bonds = bonds_of(&halves);
    assert_eq!(bonds.len(), 1, "{bonds:?}");
    let b = &bonds[0];
    assert_eq!(b.fragments, [0, 1]);
    for h in &halves {
        assert!(
            rel(b.area, cap_area(h)) <= 1e-9,
            "{} vs {}",
            b.area,
            cap_area(h)
        );
    }
    // Pointing from the piece below the plane (the first) to the one above.
    let n = plane.normal();
    let d: f64 = (0..3).map(|k| b.normal[k] * n[k]).sum();
    assert!(d > 1.0 - 1e-9, "{:?}", b.normal);
    assert!(plane.signed_distance(b.centroid).abs() < 1e-6);
    // A bond below `min_area` is dropped.
    let (lo, hi) = bunny.bounds();
    let diag2: f64 = (0..3).map(|k| ((hi[k] - lo[k]) as f64).powi(2)).sum();
    let refs: Vec<&Mesh> = halves.iter().collect();
    let strict = BondOptions {
        min_area: 2.0 * b.area / diag2,
        ..Default::default()
    };
    assert!(fragment_bonds(&refs, &strict).is_empty());
    // Moved apart along the normal by a thousandth of the bunny's size, they do not touch.
    let gap = 1e-3 * diag2.sqrt();
    let apart = halves[1]
        .map_positions(|p| [0, 1, 2].map(|k| (p[k] as f64 + gap * n[k]) as f32))
        .unwrap();
    assert!(fragment_bonds(&[&halves[0], &apart], &BondOptions::default()).is_empty());
}

#[test]
fn planar_fragments_bond_all_their_cap_area() {
    let frags = planar(&builtin::bunny(), 30, 11);
    assert!(frags.len() >= 30);
    check_bonds(&frags, &bonds_of(&frags), "bunny planar 30");
}

#[test]
fn voronoi_fragments_bond_all_their_cap_area() {
    let frags = voronoi(&builtin::bunny(), 30, 5);
    assert!(frags.len() >= 30);
    check_bonds(&frags, &bonds_of(&frags), "bunny voronoi 30");
}

#[test]
fn glass_fragments_bond_all_their_cap_area() {
    let pattern = GlassPattern::radial(&PatternOptions::default()).unwrap();
    let pane = builtin::cube(1.0)
        .map_positions(|p| [p[0] * 2.0, p[1] * 2.0, p[2] * 0.01])
        .unwrap();
    let opts = GlassOptions {
        impact: [0.2, -0.1, 0.005],
        radius: 0.6,
        ..Default::default()
    };
    let frags = meshes(&fracture_glass(&Solid::new(pane).unwrap(), &pattern, &opts).unwrap());
    assert!(frags.len() > 30, "{}", frags.len());
    check_bonds(&frags, &bonds_of(&frags), "glass pane");
}

#[test]
fn bunny_bonds_hold_at_any_scale_and_offset() {
    let bunny = builtin::bunny();
    for s in [1e-6f32, 1e6] {
        let scaled = bunny.map_positions(|p| p.map(|c| c * s)).unwrap();
        let frags = planar(&scaled, 30, 11);
        check_bonds(&frags, &bonds_of(&frags), &format!("bunny scaled by {s}"));
    }
    let moved = bunny.map_positions(|p| p.map(|c| c + 1e4)).unwrap();
    let frags = planar(&moved, 30, 11);
    check_bonds(&frags, &bonds_of(&frags), "bunny moved by 1e4");
}

#[test]
fn refractured_fragment_splits_its_bonds() {
    let frags = planar(&builtin::bunny(), 8, 3);
    let bonds = bonds_of(&frags);
    // The largest bond (P, Q).
    let Some(old) = bonds.iter().max_by(|a, b| a.area.total_cmp(&b.area)) else {
        panic!("no bond")
    };
    let [p, q] = old.fragments.map(|f| f as usize);
    let mut next = planar(&frags[p], 6, 4);
    let children = next.len();
    next.push(frags[q].clone());
    let new = bonds_of(&next);
    check_list(next.len(), &new, "P's children and Q");
    let to_q: Vec<&Bond> = new
        .iter()
        .filter(|b| b.fragments[1] as usize == children)
        .collect();
    assert!(to_q.len() >= 2, "the bond was not split: {to_q:?}");
    let sum: f64 = to_q.iter().map(|b| b.area).sum();
    assert!(rel(sum, old.area) <= 1e-6, "{sum} vs {}", old.area);
    // They point from P's children to Q: along the old normal where P came first.
    let d = |b: &Bond| (0..3).map(|k| b.normal[k] * old.normal[k]).sum::<f64>();
    let sign = if p < q { 1.0 } else { -1.0 };
    assert!(to_q.iter().all(|b| sign * d(b) > 0.999), "{to_q:?}");
}

/// A cube of side 1 centred at `[0, 0, z]`, with the faces at `z = cap` of the cap
/// material when `cap` is given.
fn cube_at(z: f32, cap: Option<f32>) -> Mesh {
    let cube = builtin::cube(1.0)
        .map_positions(|p| [p[0], p[1], p[2] + z])
        .unwrap();
    let mut b = cube.to_buffers();
    if let (Some(cap), Some(materials)) = (cap, &mut b.materials) {
        for (t, m) in materials.iter_mut().enumerate() {
            if (0..3).all(|k| b.positions[b.indices[3 * t + k] as usize][2] == cap) {
                *m = INSIDE_MATERIAL;
            }
        }
    }
    Mesh::from_buffers(b).unwrap()
}

#[test]
fn only_cap_material_bonds() {
    let (lower, upper) = (cube_at(0.0, None), cube_at(1.0, None));
    assert!(bonds_of(&[lower.clone(), upper.clone()]).is_empty());
    // Material 0 everywhere: asked to bond faces of material 0, the touching faces do,
    // and the side faces, coplanar but facing the same way, do not.
    let zero = BondOptions {
        material: 0,
        ..Default::default()
    };
    let bonds = fragment_bonds(&[&lower, &upper], &zero);
    assert_eq!(bonds.len(), 1, "{bonds:?}");
    assert!(rel(bonds[0].area, 1.0) < 1e-12);
    let (lower, upper) = (cube_at(0.0, Some(0.5)), cube_at(1.0, Some(0.5)));
    assert!(rel(cap_area(&lower), 1.0) < 1e-12);
    let bonds = bonds_of(&[lower, upper]);
    assert_eq!(bonds.len(), 1, "{bonds:?}");
    let b = &bonds[0];
    assert_eq!(b.fragments, [0, 1]);
    assert!(rel(b.area, 1.0) < 1e-12, "{b:?}");
    let near = |u: [f64; 3], v: [f64; 3]| (0..3).all(|k| (u[k] - v[k]).abs() < 1e-12);
    assert!(near(b.centroid, [0.0, 0.0, 0.5]), "{b:?}");
    assert!(near(b.normal, [0.0, 0.0, 1.0]), "{b:?}");
}

#[test]
fn bonds_are_deterministic_and_empty_input_gives_none() {
    let frags = voronoi(&builtin::bunny(), 30, 9);
    let once = bonds_of(&frags);
    assert!(!once.is_empty());
    assert_eq!(once, bonds_of(&frags));
    assert!(fragment_bonds(&[], &BondOptions::default()).is_empty());
    // A mesh alone, or meshes without caps, have nothing to bond to.
    assert!(bonds_of(&frags[..1]).is_empty());
    assert!(bonds_of(&[builtin::bunny(), builtin::bunny()]).is_empty());
}
