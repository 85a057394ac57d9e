//! Meshes packed into one set of flat buffers with per-mesh offsets, as three.js takes
//! them: each mesh's triangles ordered by material, so that each material is one
//! contiguous draw group.

use crate::error::{BindError, ErrorKind};
use shardkit::{Fragment, MassProperties, Mesh};

/// Several meshes in shared flat buffers. Mesh `i` owns vertices
/// `vertex_offsets[i]..vertex_offsets[i + 1]` (3 floats per position and normal, 2 per
/// UV), indices `index_offsets[i]..index_offsets[i + 1]` (local to the mesh's vertices)
/// and draw groups `group_offsets[i]..group_offsets[i + 1]`, each group three `u32`s:
/// first index, index count, material (cap faces have [`shardkit::INSIDE_MATERIAL`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Packed {
    /// Positions of every mesh, 3 floats per vertex.
    pub positions: Vec<f32>,
    /// Normals, 3 floats per vertex; empty unless every mesh has normals.
    pub normals: Vec<f32>,
    /// UVs, 2 floats per vertex; empty unless every mesh has UVs.
    pub uvs: Vec<f32>,
    /// Triangle indices, local to each mesh, triangles ordered by material.
    pub indices: Vec<u32>,
    /// Draw groups: (first index, index count, material) triples.
    pub groups: Vec<u32>,
    /// First vertex of each mesh, and the total at the end.
    pub vertex_offsets: Vec<u32>,
    /// First index of each mesh, and the total at the end.
    pub index_offsets: Vec<u32>,
    /// First group (triple) of each mesh, and the total at the end.
    pub group_offsets: Vec<u32>,
    /// Signed volume of each mesh.
    pub volumes: Vec<f64>,
    /// Centre of mass of each mesh, 3 per mesh.
    pub centroids: Vec<f64>,
    /// Inertia tensor about the centroid for unit density, 9 per mesh (row-major).
    pub inertia: Vec<f64>,
    /// Fragment id of each mesh ([`shardkit::ROOT_ID`] for an unbroken mesh).
    pub ids: Vec<u64>,
    /// Parent id of each mesh.
    pub parents: Vec<u64>,
    /// Depth of each mesh (0 unbroken, 1 for a first fracture's fragments).
    pub depths: Vec<u32>,
    /// Whether `normals` is filled.
    pub has_normals: bool,
    /// Whether `uvs` is filled.
    pub has_uvs: bool,
}

fn offset(n: usize) -> Result<u32, BindError> {
    u32::try_from(n).map_err(|_| {
        BindError::new(
            ErrorKind::Mesh,
            format!("{n} vertices or indices exceed the u32 range"),
        )
    })
}

/// Materials of a mesh with at most this many take one pass per material; more, a sort.
const FEW_MATERIALS: usize = 16;

/// Appends the mesh's triangles to `indices` ordered by material (stably), and returns
/// each material's run: (material, first index, index count), materials ascending.
fn by_material(mesh: &Mesh, indices: &mut Vec<u32>) -> Vec<(u32, usize, usize)> {
    let materials = mesh.materials();
    let triangles = mesh.triangles();
    let mut distinct: Vec<u32> = Vec::new();
    for &m in materials {
        if !distinct.contains(&m) {
            distinct.push(m);
            if distinct.len() > FEW_MATERIALS {
                break;
            }
        }
    }
    let mut runs = Vec::new();
    if distinct.len() <= FEW_MATERIALS {
        distinct.sort_unstable();
        for material in distinct {
            let start = indices.len();
            for (t, _) in materials
                .iter()
                .enumerate()
                .filter(|&(_, &m)| m == material)
            {
                indices.extend_from_slice(&triangles[t]);
            }
            runs.push((material, start, indices.len() - start));
        }
    } else {
        let mut order: Vec<usize> = (0..triangles.len()).collect();
        order.sort_by_key(|&t| materials[t]);
        for t in order {
            let m = materials[t];
            match runs.last_mut() {
                Some((last, _, count)) if *last == m => *count += 3,
                _ => runs.push((m, indices.len(), 3)),
            }
            indices.extend_from_slice(&triangles[t]);
        }
    }
    runs
}

impl Packed {
    /// Packs fragments, in their order.
    ///
    /// # Errors
    /// [`ErrorKind::Mesh`] where the totals exceed the `u32` range.
    pub fn from_fragments(fragments: &[Fragment]) -> Result<Packed, BindError> {
        Packed::from_meshes(
            fragments
                .iter()
                .map(|f| (f.mesh(), &f.mass, f.id, f.parent, f.depth)),
        )
    }

    /// Packs one unbroken mesh.
    ///
    /// # Errors
    /// As [`Packed::from_fragments`].
    pub fn from_mesh(mesh: &Mesh) -> Result<Packed, BindError> {
        let mass = shardkit::mass_properties(mesh);
        Packed::from_meshes([(mesh, &mass, shardkit::ROOT_ID, shardkit::ROOT_ID, 0)])
    }

    /// Packs the meshes of one world object (in its frame), each with its mass
    /// properties, all at the object's fracture `depth`.
    ///
    /// # Errors
    /// As [`Packed::from_fragments`].
    pub fn from_object(meshes: &[&Mesh], depth: u32) -> Result<Packed, BindError> {
        let masses: Vec<MassProperties> = meshes
            .iter()
            .map(|m| shardkit::mass_properties(m))
            .collect();
        Packed::from_meshes(
            meshes
                .iter()
                .zip(&masses)
                .map(|(m, mass)| (*m, mass, shardkit::ROOT_ID, shardkit::ROOT_ID, depth)),
        )
    }

    fn from_meshes<'a>(
        meshes: impl IntoIterator<Item = (&'a Mesh, &'a MassProperties, u64, u64, u32)> + Clone,
    ) -> Result<Packed, BindError> {
        let (mut vertices, mut triangles, mut count) = (0, 0, 0);
        let (mut has_normals, mut has_uvs) = (true, true);
        for (m, ..) in meshes.clone() {
            vertices += m.vertex_count();
            triangles += m.triangle_count();
            count += 1;
            has_normals &= m.normals().is_some();
            has_uvs &= m.uvs().is_some();
        }
        let mut p = Packed {
            positions: Vec::with_capacity(vertices * 3),
            normals: Vec::with_capacity(if has_normals { vertices * 3 } else { 0 }),
            uvs: Vec::with_capacity(if has_uvs { vertices * 2 } else { 0 }),
            indices: Vec::with_capacity(triangles * 3),
            vertex_offsets: Vec::with_capacity(count + 1),
            index_offsets: Vec::with_capacity(count + 1),
            group_offsets: Vec::with_capacity(count + 1),
            has_normals,
            has_uvs,
            ..Packed::default()
        };
        for (mesh, mass, id, parent, depth) in meshes {
            p.vertex_offsets.push(offset(p.positions.len() / 3)?);
            p.index_offsets.push(offset(p.indices.len())?);
            p.group_offsets.push(offset(p.groups.len() / 3)?);
            p.positions
                .extend_from_slice(mesh.positions().as_flattened());
            if let (true, Some(n)) = (has_normals, mesh.normals()) {
                p.normals.extend_from_slice(n.as_flattened());
            }
            if let (true, Some(t)) = (has_uvs, mesh.uvs()) {
                p.uvs.extend_from_slice(t.as_flattened());
            }
            // Triangles by material, stably: one draw group per material.
            let first = p.indices.len();
            for (material, start, count) in by_material(mesh, &mut p.indices) {
                p.groups
                    .extend([offset(start - first)?, offset(count)?, material]);
            }
            p.volumes.push(mass.volume);
            p.centroids.extend_from_slice(&mass.centroid);
            p.inertia.extend(mass.inertia.iter().flatten());
            p.ids.push(id);
            p.parents.push(parent);
            p.depths.push(depth);
        }
        p.vertex_offsets.push(offset(p.positions.len() / 3)?);
        p.index_offsets.push(offset(p.indices.len())?);
        p.group_offsets.push(offset(p.groups.len() / 3)?);
        Ok(p)
    }

    /// How many meshes are packed.
    pub fn count(&self) -> usize {
        self.volumes.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shardkit::{fracture, Method, PlanarOptions, Solid, INSIDE_MATERIAL};

    #[test]
    fn fragments_pack_with_one_group_per_material() {
        let solid = Solid::new(shardkit::builtin::uv_sphere(1.0, 24, 12)).unwrap();
        let options = PlanarOptions {
            pieces: 6,
            seed: 3,
            ..Default::default()
        };
        let frags = fracture(&solid, &Method::Planar(options)).unwrap();
        let p = Packed::from_fragments(&frags).unwrap();
        assert_eq!(p.count(), frags.len());
        assert!(p.has_normals && p.has_uvs);
        assert_eq!(p.vertex_offsets.len(), frags.len() + 1);
        assert_eq!(
            p.positions.len(),
            3 * *p.vertex_offsets.last().unwrap() as usize
        );
        assert_eq!(p.uvs.len(), 2 * *p.vertex_offsets.last().unwrap() as usize);
        for (i, f) in frags.iter().enumerate() {
            let (v0, v1) = (
                p.vertex_offsets[i] as usize,
                p.vertex_offsets[i + 1] as usize,
            );
            let (i0, i1) = (p.index_offsets[i] as usize, p.index_offsets[i + 1] as usize);
            let (g0, g1) = (p.group_offsets[i] as usize, p.group_offsets[i + 1] as usize);
            assert_eq!(v1 - v0, f.mesh().vertex_count());
            assert_eq!(i1 - i0, 3 * f.mesh().triangle_count());
            // Two groups, outside (0) then inside, covering every index in order.
            let groups: Vec<&[u32]> = p.groups[3 * g0..3 * g1].chunks(3).collect();
            assert_eq!(groups.len(), 2, "fragment {i}: {groups:?}");
            assert_eq!((groups[0][0], groups[0][2]), (0, 0));
            assert_eq!(groups[1][0], groups[0][1]);
            assert_eq!(groups[1][2], INSIDE_MATERIAL);
            assert_eq!((groups[1][0] + groups[1][1]) as usize, i1 - i0);
            // The same triangles, as a multiset, with their materials.
            let mut ours: Vec<([u32; 3], u32)> = Vec::new();
            for g in &groups {
                for t in (g[0]..g[0] + g[1]).step_by(3) {
                    let s = i0 + t as usize;
                    ours.push(([p.indices[s], p.indices[s + 1], p.indices[s + 2]], g[2]));
                }
            }
            let mut theirs: Vec<([u32; 3], u32)> = f
                .mesh()
                .triangles()
                .iter()
                .copied()
                .zip(f.mesh().materials().iter().copied())
                .collect();
            ours.sort();
            theirs.sort();
            assert_eq!(ours, theirs);
            assert_eq!(p.volumes[i], f.mass.volume);
            assert_eq!(p.centroids[3 * i..3 * i + 3], f.mass.centroid);
            assert_eq!((p.ids[i], p.parents[i], p.depths[i]), (f.id, f.parent, 1));
        }
    }

    #[test]
    fn many_materials_sort_into_one_group_each() {
        let sphere = shardkit::builtin::uv_sphere(1.0, 16, 8);
        for materials in [20u32, 3] {
            let mut b = sphere.to_buffers();
            let n = sphere.triangle_count() as u32;
            b.materials = Some((0..n).map(|t| (t * 7) % materials).collect());
            let mesh = Mesh::from_buffers(b).unwrap();
            let p = Packed::from_mesh(&mesh).unwrap();
            let groups: Vec<&[u32]> = p.groups.chunks(3).collect();
            assert_eq!(groups.len(), materials as usize);
            let mut next = 0;
            for (k, g) in groups.iter().enumerate() {
                assert_eq!((g[0], g[2]), (next, k as u32));
                for i in (g[0]..g[0] + g[1]).step_by(3) {
                    let tri = &p.indices[i as usize..i as usize + 3];
                    let t = mesh.triangles().iter().position(|x| x == tri).unwrap();
                    assert_eq!(mesh.materials()[t], k as u32);
                }
                next += g[1];
            }
            assert_eq!(next as usize, p.indices.len());
        }
    }

    #[test]
    fn a_mesh_without_attributes_packs_without_them() {
        let cube = shardkit::builtin::cube(1.0);
        let bare =
            Mesh::from_triangles(cube.positions().to_vec(), cube.triangles().to_vec()).unwrap();
        let p = Packed::from_mesh(&bare).unwrap();
        assert!(!p.has_normals && !p.has_uvs);
        assert!(p.normals.is_empty() && p.uvs.is_empty());
        assert_eq!(p.groups, vec![0, 3 * bare.triangle_count() as u32, 0]);
        assert_eq!((p.ids[0], p.depths[0]), (shardkit::ROOT_ID, 0));
        assert!((p.volumes[0] - 1.0).abs() < 1e-6);
    }
}
