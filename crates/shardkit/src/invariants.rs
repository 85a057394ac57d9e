//! Public invariant checkers: closed, consistently oriented, edge-manifold, free of
//! degenerate triangles, volume conserved. Tests, fuzzers, debug assertions and the
//! `shardkit validate` command all use these.
//!
//! Topology is judged on points (position classes), so UV and normal seams are not
//! boundaries.

use crate::islands::triangle_components;
use crate::mass_properties::volume;
use crate::mesh::{FastMap, Mesh};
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

/// Directed-edge counts per undirected point edge: `(lo → hi, hi → lo)`.
fn edge_counts(mesh: &Mesh) -> FastMap<u64, (u32, u32)> {
    let mut map: FastMap<u64, (u32, u32)> = FastMap::default();
    map.reserve(mesh.triangles.len() * 3 / 2);
    for t in &mesh.triangles {
        let p = t.map(|v| mesh.points[v as usize]);
        for k in 0..3 {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            if a == b {
                continue;
            }
            let e = map
                .entry(((a.min(b) as u64) << 32) | a.max(b) as u64)
                .or_insert((0, 0));
            if a < b {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    map
}

/// Checks that the mesh is a closed, consistently oriented, edge-manifold surface:
/// every edge is used exactly twice, once in each direction.
pub fn check_closed(mesh: &Mesh) -> Result<(), InvariantError> {
    let mut bad: Option<(u64, InvariantError)> = None;
    for (&k, &(f, b)) in &edge_counts(mesh) {
        let (a, c) = ((k >> 32) as u32, k as u32);
        let err = match (f, b) {
            (1, 1) => continue,
            _ if f + b == 1 => InvariantError::OpenEdge { a, b: c },
            _ if f + b > 2 => InvariantError::NonManifoldEdge {
                a,
                b: c,
                count: f + b,
            },
            _ => InvariantError::InconsistentOrientation { a, b: c },
        };
        // Report the smallest edge, so the message does not depend on hash order.
        if bad.as_ref().is_none_or(|(bk, _)| k < *bk) {
            bad = Some((k, err));
        }
    }
    bad.map_or(Ok(()), |(_, e)| Err(e))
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
    for &(f, b) in edge_counts(mesh).values() {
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
