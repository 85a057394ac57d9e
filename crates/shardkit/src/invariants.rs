//! Public invariant checkers: closed, consistently oriented, edge-manifold, free of
//! degenerate triangles, volume conserved. Tests, fuzzers, debug assertions and the
//! `shardkit validate` command all use these.
//!
//! Topology is judged on points (position classes), so UV and normal seams are not
//! boundaries.

use crate::islands::triangle_components;
use crate::mass_properties::volume;
use crate::mesh::Mesh;
use crate::predicates;
use std::fmt;

/// A broken invariant, naming where.
#[derive(Clone, Debug, PartialEq)]
pub enum InvariantError {
    /// The edge between points `a` and `b` has a triangle on one side only.
    OpenEdge {
        /// First point.
        a: u32,
        /// Second point.
        b: u32,
    },
    /// The edge between points `a` and `b` is used by `count` (more than two) triangles.
    NonManifoldEdge {
        /// First point.
        a: u32,
        /// Second point.
        b: u32,
        /// How many triangles use it.
        count: u32,
    },
    /// The two triangles at the edge `a → b` both use it in the same direction.
    InconsistentOrientation {
        /// First point.
        a: u32,
        /// Second point.
        b: u32,
    },
    /// The triangle has zero area (repeated point or collinear corners).
    DegenerateTriangle {
        /// The triangle.
        triangle: usize,
    },
    /// Two triangles that share no point pass through each other.
    SelfIntersection {
        /// The first triangle.
        first: usize,
        /// The second triangle.
        second: usize,
    },
    /// A closed component lies in one plane (a triangle and its reverse, say): it
    /// encloses no volume, and a cut through it cannot make closed pieces.
    FlatComponent {
        /// A triangle of the component.
        triangle: usize,
    },
    /// The closed mesh's signed volume is not positive: its faces point inward.
    InsideOut {
        /// The signed volume.
        volume: f64,
    },
    /// No triangle is left once welding has removed those of zero area.
    NothingLeft,
    /// The pieces' volumes do not add up to the expected volume.
    VolumeMismatch {
        /// The expected volume.
        expected: f64,
        /// The pieces' total.
        found: f64,
    },
}

impl fmt::Display for InvariantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InvariantError::OpenEdge { a, b } => {
                write!(f, "edge {a}-{b} is a boundary: the mesh is open")
            }
            InvariantError::NonManifoldEdge { a, b, count } => {
                write!(
                    f,
                    "edge {a}-{b} is shared by {count} triangles (non-manifold)"
                )
            }
            InvariantError::InconsistentOrientation { a, b } => write!(
                f,
                "edge {a}-{b} is used twice in the same direction: orientation is inconsistent"
            ),
            InvariantError::DegenerateTriangle { triangle } => {
                write!(f, "triangle {triangle} has zero area")
            }
            InvariantError::SelfIntersection { first, second } => {
                write!(f, "triangles {first} and {second} pass through each other")
            }
            InvariantError::FlatComponent { triangle } => write!(
                f,
                "the component of triangle {triangle} is flat: it encloses no volume"
            ),
            InvariantError::InsideOut { volume } => write!(
                f,
                "the mesh is inside out: its volume {volume} is not positive (its faces point inward)"
            ),
            InvariantError::NothingLeft => write!(
                f,
                "no triangle is left once welding removes those of zero area"
            ),
            InvariantError::VolumeMismatch { expected, found } => {
                write!(
                    f,
                    "pieces' volume {found} differs from the expected {expected}"
                )
            }
        }
    }
}

impl std::error::Error for InvariantError {}

/// Directed-edge counts per undirected point edge, `(lo << 32 | hi, lo → hi, hi → lo)`,
/// in increasing key order. The half-edges of each direction are sorted apart and then
/// merged: on large meshes this is several times faster than a hash map of the edges,
/// whose inserts each miss the cache.
fn edge_counts(mesh: &Mesh) -> Vec<(u64, u32, u32)> {
    let mut up: Vec<u64> = Vec::with_capacity(mesh.triangles.len() * 3 / 2 + 1);
    let mut down: Vec<u64> = Vec::with_capacity(mesh.triangles.len() * 3 / 2 + 1);
    for t in &mesh.triangles {
        let p = t.map(|v| mesh.points[v as usize]);
        for k in 0..3 {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            if a == b {
                continue;
            }
            let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
            if a < b {
                up.push(key);
            } else {
                down.push(key);
            }
        }
    }
    up.sort_unstable();
    down.sort_unstable();
    let mut out = Vec::with_capacity(up.len().max(down.len()));
    let (mut i, mut j) = (0, 0);
    while i < up.len() || j < down.len() {
        let key = match (up.get(i), down.get(j)) {
            (Some(&u), Some(&d)) => u.min(d),
            (Some(&u), None) => u,
            (None, Some(&d)) => d,
            (None, None) => unreachable!(),
        };
        let start = (i, j);
        while up.get(i) == Some(&key) {
            i += 1;
        }
        while down.get(j) == Some(&key) {
            j += 1;
        }
        out.push((key, (i - start.0) as u32, (j - start.1) as u32));
    }
    out
}

/// Checks that the mesh is a closed, consistently oriented, edge-manifold surface:
/// every edge is used exactly twice, once in each direction.
pub fn check_closed(mesh: &Mesh) -> Result<(), InvariantError> {
    // The counts come in key order: the first bad edge is the smallest, as reported.
    for (k, f, b) in edge_counts(mesh) {
        let (a, c) = ((k >> 32) as u32, k as u32);
        return Err(match (f, b) {
            (1, 1) => continue,
            _ if f + b == 1 => InvariantError::OpenEdge { a, b: c },
            _ if f + b > 2 => InvariantError::NonManifoldEdge {
                a,
                b: c,
                count: f + b,
            },
            _ => InvariantError::InconsistentOrientation { a, b: c },
        });
    }
    Ok(())
}

/// Whether triangle `t` has zero area: a repeated point, or exactly collinear corners.
pub fn is_degenerate(mesh: &Mesh, t: usize) -> bool {
    let tri = mesh.triangles[t];
    let p = tri.map(|v| mesh.points[v as usize]);
    if p[0] == p[1] || p[1] == p[2] || p[2] == p[0] {
        return true;
    }
    let q = tri.map(|v| mesh.positions[v as usize].map(|c| c as f64));
    predicates::collinear3d(q[0], q[1], q[2])
}

/// Checks that no triangle has zero area (exactly).
pub fn check_degenerate(mesh: &Mesh) -> Result<(), InvariantError> {
    match (0..mesh.triangles.len()).find(|&t| is_degenerate(mesh, t)) {
        Some(triangle) => Err(InvariantError::DegenerateTriangle { triangle }),
        None => Ok(()),
    }
}

/// Checks that a closed mesh bounds a volume, faces outward: no component is flat (all
/// its points in one plane, judged exactly), and the signed volume is positive. A
/// component of negative volume is allowed (a cavity inside another); only the total
/// must be positive. Degenerate triangles are skipped as planes (see
/// [`check_degenerate`]).
pub fn check_outward(mesh: &Mesh) -> Result<(), InvariantError> {
    let (component, count) = triangle_components(mesh);
    let corners =
        |t: usize| mesh.triangles[t].map(|v| mesh.positions[v as usize].map(|c| c as f64));
    // Per component: a non-degenerate triangle as its plane, and whether a point is off it.
    let mut base: Vec<Option<[[f64; 3]; 3]>> = vec![None; count];
    let mut first = vec![usize::MAX; count];
    let mut spans = vec![false; count];
    for (t, &c) in component.iter().enumerate() {
        let c = c as usize;
        first[c] = first[c].min(t);
        if spans[c] {
            continue;
        }
        match base[c] {
            None if !is_degenerate(mesh, t) => base[c] = Some(corners(t)),
            None => {}
            Some([a, b, d]) => {
                spans[c] = corners(t)
                    .iter()
                    .any(|&q| predicates::orient3d(a, b, d, q) != predicates::Sign::Zero);
            }
        }
    }
    if let Some(c) = (0..count).find(|&c| !spans[c]) {
        return Err(InvariantError::FlatComponent { triangle: first[c] });
    }
    let v = volume(mesh);
    if v > 0.0 {
        Ok(())
    } else {
        Err(InvariantError::InsideOut { volume: v })
    }
}

/// Checks that no two triangles that share no point pass through each other (exact;
/// see [`self_intersections`](crate::self_intersections)).
pub fn check_self_intersections(mesh: &Mesh) -> Result<(), InvariantError> {
    match crate::self_intersections::self_intersections(mesh, 1).first() {
        Some(&[a, b]) => Err(InvariantError::SelfIntersection {
            first: a as usize,
            second: b as usize,
        }),
        None => Ok(()),
    }
}

/// Checks that the pieces' volumes add up to `expected` within `rel_tol` (relative).
pub fn check_volume(pieces: &[Mesh], expected: f64, rel_tol: f64) -> Result<(), InvariantError> {
    let found: f64 = pieces.iter().map(volume).sum();
    if (found - expected).abs() <= rel_tol * expected.abs() {
        Ok(())
    } else {
        Err(InvariantError::VolumeMismatch { expected, found })
    }
}

/// What [`inspect`] finds in a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshReport {
    /// Render vertices.
    pub vertices: usize,
    /// Distinct positions.
    pub points: usize,
    /// Triangles.
    pub triangles: usize,
    /// Edges with a triangle on one side only.
    pub boundary_edges: usize,
    /// Edges shared by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges used twice in the same direction.
    pub inconsistent_edges: usize,
    /// Zero-area triangles.
    pub degenerate_triangles: usize,
    /// Connected components.
    pub components: usize,
    /// Pairs of triangles that pass through each other (counted up to 1,000).
    pub self_intersections: usize,
    /// Signed volume (meaningful when closed and oriented).
    pub volume: f64,
    /// No boundary and no non-manifold edge.
    pub closed: bool,
    /// No edge used twice in one direction, and positive volume when closed.
    pub oriented: bool,
}

/// Counts every kind of problem in a mesh at once.
pub fn inspect(mesh: &Mesh) -> MeshReport {
    let (mut boundary, mut non_manifold, mut inconsistent) = (0, 0, 0);
    for (_, f, b) in edge_counts(mesh) {
        match (f, b) {
            (1, 1) => {}
            _ if f + b == 1 => boundary += 1,
            _ if f + b > 2 => non_manifold += 1,
            _ => inconsistent += 1,
        }
    }
    let degenerate = (0..mesh.triangles.len())
        .filter(|&t| is_degenerate(mesh, t))
        .count();
    let v = volume(mesh);
    let closed = boundary == 0 && non_manifold == 0;
    MeshReport {
        vertices: mesh.vertex_count(),
        points: mesh.point_count(),
        triangles: mesh.triangle_count(),
        boundary_edges: boundary,
        non_manifold_edges: non_manifold,
        inconsistent_edges: inconsistent,
        degenerate_triangles: degenerate,
        components: triangle_components(mesh).1,
        self_intersections: crate::self_intersections::self_intersections(mesh, 1000).len(),
        volume: v,
        closed,
        oriented: inconsistent == 0 && (!closed || v > 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::MeshBuffers;
    use std::collections::BTreeMap;

    /// A triangle soup over `n` grid points, `t` random triangles (some with a repeated
    /// corner), from a small LCG.
    fn soup(seed: u64, n: u32, t: usize) -> Mesh {
        let mut s = seed;
        let mut next = |m: u32| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) % m as u64) as u32
        };
        let positions = (0..n)
            .map(|i| [i as f32, (i * i % 7) as f32, (i % 3) as f32])
            .collect();
        let indices = (0..3 * t).map(|_| next(n)).collect();
        Mesh::from_buffers(MeshBuffers {
            positions,
            normals: None,
            uvs: None,
            indices,
            materials: None,
        })
        .unwrap()
    }

    /// The counts the straightforward way: an ordered map of every half-edge.
    fn reference(mesh: &Mesh) -> Vec<(u64, u32, u32)> {
        let mut map: BTreeMap<u64, (u32, u32)> = BTreeMap::new();
        for t in &mesh.triangles {
            let p = t.map(|v| mesh.points[v as usize]);
            for k in 0..3 {
                let (a, b) = (p[k], p[(k + 1) % 3]);
                if a != b {
                    let e = map
                        .entry(((a.min(b) as u64) << 32) | a.max(b) as u64)
                        .or_default();
                    if a < b {
                        e.0 += 1;
                    } else {
                        e.1 += 1;
                    }
                }
            }
        }
        map.into_iter().map(|(k, (f, b))| (k, f, b)).collect()
    }

    #[test]
    fn sorted_edge_counts_match_a_map_of_half_edges() {
        for seed in 0..200 {
            let mesh = soup(seed, 3 + (seed % 40) as u32, 1 + (seed as usize * 7) % 90);
            assert_eq!(edge_counts(&mesh), reference(&mesh), "seed {seed}");
        }
        let cube = crate::builtin::cube(1.0);
        assert!(edge_counts(&cube).iter().all(|&(_, f, b)| (f, b) == (1, 1)));
        assert_eq!(check_closed(&cube), Ok(()));
    }

    #[test]
    fn check_closed_reports_the_smallest_bad_edge() {
        for seed in 0..200 {
            let mesh = soup(seed, 3 + (seed % 40) as u32, 1 + (seed as usize * 7) % 90);
            let first_bad = reference(&mesh)
                .into_iter()
                .find(|&(_, f, b)| (f, b) != (1, 1));
            match (check_closed(&mesh), first_bad) {
                (Ok(()), None) => {}
                (Err(e), Some((k, f, b))) => {
                    let (a, c) = ((k >> 32) as u32, k as u32);
                    let expected = if f + b == 1 {
                        InvariantError::OpenEdge { a, b: c }
                    } else if f + b > 2 {
                        InvariantError::NonManifoldEdge {
                            a,
                            b: c,
                            count: f + b,
                        }
                    } else {
                        InvariantError::InconsistentOrientation { a, b: c }
                    };
                    assert_eq!(e, expected, "seed {seed}");
                }
                (got, want) => panic!("seed {seed}: {got:?} against {want:?}"),
            }
        }
    }
}
