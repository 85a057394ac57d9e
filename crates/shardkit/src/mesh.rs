//! The triangle mesh that every algorithm reads and writes.
//!
//! A [`Mesh`] holds render vertices (a position, and optionally a normal and a UV each),
//! triangles as `u32` index triples, and one material index per triangle. Vertices that
//! share a position but differ in normal or UV (a seam) are distinct render vertices, but
//! one *point*: [`Mesh::point_ids`] maps every vertex to its point, and all topology
//! (closedness, islands, cut edges) works on points, never on coordinates.

use std::collections::HashMap;
use std::fmt;

/// Material index that cap (inside) triangles get unless [`crate::CapOptions`] says
/// otherwise. Renderers map it to their "inside" material.
pub const INSIDE_MATERIAL: u32 = u32::MAX;

/// Raw buffers to build a [`Mesh`] from, as a loader or a binding has them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshBuffers {
    /// One position per vertex.
    pub positions: Vec<[f32; 3]>,
    /// One normal per vertex, or none.
    pub normals: Option<Vec<[f32; 3]>>,
    /// One UV per vertex, or none.
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Three vertex indices per triangle, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
    /// One material index per triangle, or none (all 0).
    pub materials: Option<Vec<u32>>,
}

/// Why buffers do not make a [`Mesh`].
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// There is no triangle.
    Empty,
    /// The index buffer's length is not a multiple of three.
    IndexCount {
        /// The length of the index buffer.
        len: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// The triangle.
        triangle: usize,
        /// The index it holds.
        index: u32,
        /// How many vertices there are.
        vertex_count: usize,
    },
    /// A position has a NaN or infinite coordinate.
    NonFinitePosition {
        /// The vertex.
        vertex: usize,
    },
    /// A normal or UV has a NaN or infinite component.
    NonFiniteAttribute {
        /// `"normal"` or `"uv"`.
        attribute: &'static str,
        /// The vertex.
        vertex: usize,
    },
    /// An attribute buffer's length does not match the vertex or triangle count.
    AttributeLength {
        /// `"normals"`, `"uvs"` or `"materials"`.
        attribute: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        found: usize,
    },
    /// More vertices or triangles than `u32` indices can address.
    TooLarge {
        /// How many vertices there are.
        vertices: usize,
    },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::Empty => write!(f, "the mesh has no triangles"),
            MeshError::IndexCount { len } => {
                write!(f, "index count {len} is not a multiple of 3")
            }
            MeshError::IndexOutOfRange {
                triangle,
                index,
                vertex_count,
            } => write!(
                f,
                "triangle {triangle} refers to vertex {index}, but there are only {vertex_count} vertices"
            ),
            MeshError::NonFinitePosition { vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite coordinate")
            }
            MeshError::NonFiniteAttribute { attribute, vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite {attribute}")
            }
            MeshError::AttributeLength {
                attribute,
                expected,
                found,
            } => write!(f, "{attribute} has {found} entries, expected {expected}"),
            MeshError::TooLarge { vertices } => {
                write!(f, "{vertices} vertices exceed the u32 index range")
            }
        }
    }
}

impl std::error::Error for MeshError {}

/// A triangle mesh with optional normals and UVs, a material per triangle, and the
/// vertex-to-point map that topology uses.
///
/// A `Mesh` is always structurally valid: finite coordinates, indices in range, attribute
/// buffers of the right length. Whether it is closed, oriented and free of degenerate
/// triangles is checked separately ([`crate::check_closed`], [`crate::check_degenerate`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub(crate) positions: Vec<[f32; 3]>,
    pub(crate) normals: Option<Vec<[f32; 3]>>,
    pub(crate) uvs: Option<Vec<[f32; 2]>>,
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) materials: Vec<u32>,
    /// Vertex → point (position class); points are numbered `0..point_count`.
    pub(crate) points: Vec<u32>,
    pub(crate) point_count: u32,
}

/// Bit pattern of a position, with -0.0 folded into 0.0, for exact-equality welding.
#[inline]
fn position_key(p: [f32; 3]) -> [u32; 3] {
    p.map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// A small multiplicative hasher for integer keys (positions' bit patterns, edge ids).
#[derive(Default, Clone, Copy)]
pub(crate) struct FastHasher(u64);

impl std::hash::Hasher for FastHasher {
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.write_u64(i as u64);
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// `HashMap` with [`FastHasher`].
pub(crate) type FastMap<K, V> = HashMap<K, V, std::hash::BuildHasherDefault<FastHasher>>;

/// Groups vertices by exactly equal position: returns vertex → point and the point count.
pub(crate) fn weld_points(positions: &[[f32; 3]]) -> (Vec<u32>, u32) {
    let mut map: FastMap<[u32; 3], u32> = FastMap::default();
    map.reserve(positions.len());
    let mut points = Vec::with_capacity(positions.len());
    for &p in positions {
        let next = map.len() as u32;
        points.push(*map.entry(position_key(p)).or_insert(next));
    }
    let count = map.len() as u32;
    (points, count)
}

impl Mesh {
    /// Builds a mesh from buffers, checking that they are structurally valid.
    ///
    /// Vertices with bit-identical positions (-0.0 and 0.0 alike) become one point.
    pub fn from_buffers(buffers: MeshBuffers) -> Result<Mesh, MeshError> {
        let MeshBuffers {
            positions,
            normals,
            uvs,
            indices,
            materials,
        } = buffers;
        let n = positions.len();
        if n >= u32::MAX as usize || indices.len() / 3 >= u32::MAX as usize {
            return Err(MeshError::TooLarge { vertices: n });
        }
        if indices.len() % 3 != 0 {
            return Err(MeshError::IndexCount { len: indices.len() });
        }
        if indices.is_empty() {
            return Err(MeshError::Empty);
        }
        if let Some(v) = positions
            .iter()
            .position(|p| p.iter().any(|c| !c.is_finite()))
        {
            return Err(MeshError::NonFinitePosition { vertex: v });
        }
        if let Some(ns) = &normals {
            if ns.len() != n {
                return Err(MeshError::AttributeLength {
                    attribute: "normals",
                    expected: n,
                    found: ns.len(),
                });
            }
            if let Some(v) = ns.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
                return Err(MeshError::NonFiniteAttribute {
                    attribute: "normal",
                    vertex: v,
                });
            }
        }
        if let Some(ts) = &uvs {
            if ts.len() != n {
                return Err(MeshError::AttributeLength {
                    attribute: "uvs",
                    expected: n,
                    found: ts.len(),
                });
            }
            if let Some(v) = ts.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
                return Err(MeshError::NonFiniteAttribute {
                    attribute: "uv",
                    vertex: v,
                });
            }
        }
        let tri_count = indices.len() / 3;
        let materials = match materials {
            Some(m) if m.len() != tri_count => {
                return Err(MeshError::AttributeLength {
                    attribute: "materials",
                    expected: tri_count,
                    found: m.len(),
                })
            }
            Some(m) => m,
            None => vec![0; tri_count],
        };
        let mut triangles = Vec::with_capacity(tri_count);
        for (t, c) in indices.chunks_exact(3).enumerate() {
            for &index in c {
                if index as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle: t,
                        index,
                        vertex_count: n,
                    });
                }
            }
            triangles.push([c[0], c[1], c[2]]);
        }
        let (points, point_count) = weld_points(&positions);
        Ok(Mesh {
            positions,
            normals,
            uvs,
            triangles,
            materials,
            points,
            point_count,
        })
    }

    /// Builds a mesh from positions and triangles only (material 0, no normals or UVs).
    pub fn from_triangles(
        positions: Vec<[f32; 3]>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Mesh, MeshError> {
        Mesh::from_buffers(MeshBuffers {
            positions,
            indices: triangles.into_iter().flatten().collect(),
            ..MeshBuffers::default()
        })
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[[f32; 3]] {
        &self.positions
    }

    /// Vertex normals, if the mesh has them.
    pub fn normals(&self) -> Option<&[[f32; 3]]> {
        self.normals.as_deref()
    }

    /// Vertex UVs, if the mesh has them.
    pub fn uvs(&self) -> Option<&[[f32; 2]]> {
        self.uvs.as_deref()
    }

    /// Triangles as vertex index triples.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Triangles as a flat index buffer, as GPUs take it.
    pub fn indices(&self) -> &[u32] {
        self.triangles.as_flattened()
    }

    /// The material of each triangle.
    pub fn materials(&self) -> &[u32] {
        &self.materials
    }

    /// The point (position class) of each vertex; points are `0..point_count()`.
    pub fn point_ids(&self) -> &[u32] {
        &self.points
    }

    /// How many distinct positions the mesh has.
    pub fn point_count(&self) -> usize {
        self.point_count as usize
    }

    /// How many render vertices the mesh has.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// How many triangles the mesh has.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The axis-aligned bounds `(min, max)` of the positions.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// Gives the buffers back, as a renderer or writer wants them.
    pub fn to_buffers(&self) -> MeshBuffers {
        MeshBuffers {
            positions: self.positions.clone(),
            normals: self.normals.clone(),
            uvs: self.uvs.clone(),
            indices: self.indices().to_vec(),
            materials: Some(self.materials.clone()),
        }
    }

    /// A copy with every position mapped by `f` (for example, scaled).
    ///
    /// Returns an error if `f` makes a coordinate NaN or infinite. Normals are kept as
    /// they are, which is right for uniform scales, rotations and translations.
    pub fn map_positions(&self, f: impl Fn([f32; 3]) -> [f32; 3]) -> Result<Mesh, MeshError> {
        let mut b = self.to_buffers();
        for p in &mut b.positions {
            *p = f(*p);
        }
        Mesh::from_buffers(b)
    }

    /// The same mesh without the vertices no triangle uses (and their points); unchanged
    /// if every vertex is used.
    pub(crate) fn compacted(self) -> Mesh {
        let mut used = vec![false; self.positions.len()];
        for t in &self.triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        if used.iter().all(|&u| u) {
            return self;
        }
        self.extract(&(0..self.triangles.len() as u32).collect::<Vec<_>>())
    }

    /// The subset of triangles `tris` (indices into `self.triangles()`), with its
    /// vertices renumbered compactly in first-use order and its points kept as one point
    /// per position.
    pub(crate) fn extract(&self, tris: &[u32]) -> Mesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut point_remap = vec![u32::MAX; self.point_count as usize];
        let mut out = MeshParts::with_capacity(self, tris.len() * 3 / 2 + 2, tris.len());
        for &t in tris {
            let tri = self.triangles[t as usize];
            let mut nt = [0u32; 3];
            for k in 0..3 {
                let v = tri[k] as usize;
                if remap[v] == u32::MAX {
                    remap[v] = out.positions.len() as u32;
                    let p = self.points[v] as usize;
                    if point_remap[p] == u32::MAX {
                        point_remap[p] = out.point_count;
                        out.point_count += 1;
                    }
                    out.push_vertex_from(self, v, point_remap[p]);
                }
                nt[k] = remap[v];
            }
            out.triangles.push(nt);
            out.materials.push(self.materials[t as usize]);
        }
        out.finish()
    }
}

/// Growable buffers of a mesh under construction; [`MeshParts::finish`] makes the `Mesh`.
pub(crate) struct MeshParts {
    pub positions: Vec<[f32; 3]>,
    pub normals: Option<Vec<[f32; 3]>>,
    pub uvs: Option<Vec<[f32; 2]>>,
    pub triangles: Vec<[u32; 3]>,
    pub materials: Vec<u32>,
    pub points: Vec<u32>,
    pub point_count: u32,
}

impl MeshParts {
    /// Empty buffers with the same attributes as `like`.
    pub fn with_capacity(like: &Mesh, vertices: usize, triangles: usize) -> MeshParts {
        MeshParts {
            positions: Vec::with_capacity(vertices),
            normals: like.normals.as_ref().map(|_| Vec::with_capacity(vertices)),
            uvs: like.uvs.as_ref().map(|_| Vec::with_capacity(vertices)),
            triangles: Vec::with_capacity(triangles),
            materials: Vec::with_capacity(triangles),
            points: Vec::with_capacity(vertices),
            point_count: 0,
        }
    }

    /// Makes room for `vertices` more vertices and `triangles` more triangles.
    pub fn reserve(&mut self, vertices: usize, triangles: usize) {
        self.positions.reserve(vertices);
        if let Some(n) = &mut self.normals {
            n.reserve(vertices);
        }
        if let Some(t) = &mut self.uvs {
            t.reserve(vertices);
        }
        self.points.reserve(vertices);
        self.triangles.reserve(triangles);
        self.materials.reserve(triangles);
    }

    /// Appends a copy of `src`'s vertex `v` as point `point`.
    #[inline]
    pub fn push_vertex_from(&mut self, src: &Mesh, v: usize, point: u32) {
        self.positions.push(src.positions[v]);
        if let (Some(out), Some(inp)) = (&mut self.normals, &src.normals) {
            out.push(inp[v]);
        }
        if let (Some(out), Some(inp)) = (&mut self.uvs, &src.uvs) {
            out.push(inp[v]);
        }
        self.points.push(point);
    }

    /// Appends a vertex with explicit attributes (ignored where the mesh lacks them).
    #[inline]
    pub fn push_vertex(&mut self, p: [f32; 3], n: [f32; 3], uv: [f32; 2], point: u32) {
        self.positions.push(p);
        if let Some(out) = &mut self.normals {
            out.push(n);
        }
        if let Some(out) = &mut self.uvs {
            out.push(uv);
        }
        self.points.push(point);
    }

    /// The finished mesh, without the vertices no triangle uses (and their points).
    pub fn finish_compact(self) -> Mesh {
        self.finish().compacted()
    }

    /// The finished mesh.
    pub fn finish(self) -> Mesh {
        Mesh {
            positions: self.positions,
            normals: self.normals,
            uvs: self.uvs,
            triangles: self.triangles,
            materials: self.materials,
            points: self.points,
            point_count: self.point_count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> MeshBuffers {
        MeshBuffers {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            indices: vec![0, 1, 2],
            ..Default::default()
        }
    }

    #[test]
    fn rejects_bad_buffers_with_typed_errors() {
        let mut b = tri();
        b.indices = vec![0, 1, 5];
        assert_eq!(
            Mesh::from_buffers(b),
            Err(MeshError::IndexOutOfRange {
                triangle: 0,
                index: 5,
                vertex_count: 3
            })
        );
        let mut b = tri();
        b.positions[1][2] = f32::NAN;
        assert_eq!(
            Mesh::from_buffers(b),
            Err(MeshError::NonFinitePosition { vertex: 1 })
        );
        let mut b = tri();
        b.indices.clear();
        assert_eq!(Mesh::from_buffers(b), Err(MeshError::Empty));
        let mut b = tri();
        b.indices.push(1);
        assert_eq!(Mesh::from_buffers(b), Err(MeshError::IndexCount { len: 4 }));
        let mut b = tri();
        b.uvs = Some(vec![[0.0; 2]; 2]);
        assert!(matches!(
            Mesh::from_buffers(b),
            Err(MeshError::AttributeLength {
                attribute: "uvs",
                ..
            })
        ));
        let mut b = tri();
        b.normals = Some(vec![[0.0, 0.0, f32::INFINITY]; 3]);
        assert!(matches!(
            Mesh::from_buffers(b),
            Err(MeshError::NonFiniteAttribute {
                attribute: "normal",
                vertex: 0
            })
        ));
    }

    #[test]
    fn seam_vertices_share_a_point() {
        let mut b = tri();
        b.positions.push([1.0, 0.0, 0.0]);
        b.positions.push([-0.0, 0.0, 0.0]);
        b.indices.extend([3, 2, 4]);
        let m = Mesh::from_buffers(b).unwrap();
        assert_eq!(m.point_count(), 3);
        assert_eq!(m.point_ids()[3], m.point_ids()[1]);
        assert_eq!(m.point_ids()[4], m.point_ids()[0]);
    }
}
