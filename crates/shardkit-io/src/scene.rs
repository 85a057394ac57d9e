//! What a file holds once read: named objects (each a [`Mesh`] in world space) and the
//! materials their triangles refer to.

use shardkit::{Mesh, MeshBuffers, MeshError, INSIDE_MATERIAL};

/// A texture image, kept as the file stored it (PNG or JPEG bytes), never decoded.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// The encoded image.
    pub bytes: Vec<u8>,
    /// `image/png` or `image/jpeg`.
    pub mime_type: String,
}

/// A surface material: what glTF's metallic-roughness model and OBJ's `Kd`/`d` say.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Its name in the file.
    pub name: String,
    /// Linear RGBA base colour.
    pub base_color: [f32; 4],
    /// Metalness, 0 to 1.
    pub metallic: f32,
    /// Roughness, 0 to 1.
    pub roughness: f32,
    /// Whether back faces are drawn too.
    pub double_sided: bool,
    /// The base colour texture, read through `TEXCOORD_0`.
    pub base_color_texture: Option<Texture>,
}

impl Material {
    /// A plain light grey material named `name`.
    pub fn plain(name: &str) -> Material {
        Material {
            name: name.to_owned(),
            base_color: [0.8, 0.8, 0.8, 1.0],
            metallic: 0.0,
            roughness: 0.8,
            double_sided: false,
            base_color_texture: None,
        }
    }

    /// The default material of inside (cap) faces: a rough terracotta red.
    pub fn inside() -> Material {
        Material {
            name: "inside".to_owned(),
            base_color: [0.75, 0.28, 0.16, 1.0],
            metallic: 0.0,
            roughness: 0.95,
            double_sided: false,
            base_color_texture: None,
        }
    }
}

/// One mesh of a file, in world space (node transforms applied).
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Its name (the node's, mesh's or OBJ object's), unique within the scene.
    pub name: String,
    /// Its triangles; material `k` is [`Scene::materials`]`[k]`, and
    /// [`INSIDE_MATERIAL`] is [`Scene::inside`].
    pub mesh: Mesh,
}

/// Every object of a file and the materials they use.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The objects, in file order.
    pub objects: Vec<Object>,
    /// The materials that triangles' material indices name.
    pub materials: Vec<Material>,
    /// The material of triangles marked [`INSIDE_MATERIAL`], if the file named one.
    pub inside: Option<Material>,
}

impl Scene {
    /// A scene of one object with one plain material, as a built-in mesh is.
    pub fn single(name: &str, mesh: Mesh) -> Scene {
        let count = mesh
            .materials()
            .iter()
            .filter(|&&m| m != INSIDE_MATERIAL)
            .max()
            .map_or(1, |&m| m as usize + 1);
        Scene {
            objects: vec![Object {
                name: name.to_owned(),
                mesh,
            }],
            materials: (0..count)
                .map(|k| Material::plain(&format!("outer_{k}")))
                .collect(),
            inside: None,
        }
    }

    /// The material that material index `index` names: [`Scene::inside`] (or
    /// [`Material::inside`]) for [`INSIDE_MATERIAL`], a plain one past the list's end.
    pub fn material(&self, index: u32) -> Material {
        if index == INSIDE_MATERIAL {
            return self.inside.clone().unwrap_or_else(Material::inside);
        }
        self.materials
            .get(index as usize)
            .cloned()
            .unwrap_or_else(|| Material::plain(&format!("outer_{index}")))
    }

    /// All objects as one mesh (materials keep their indices). Normals or UVs are kept
    /// only if every object has them.
    pub fn merged(&self) -> Result<Mesh, MeshError> {
        let meshes: Vec<&Mesh> = self.objects.iter().map(|o| &o.mesh).collect();
        concat(&meshes)
    }
}

/// Concatenates meshes into one, keeping each triangle's material; an attribute is kept
/// only if every mesh has it. Vertices of equal position become one point again.
pub(crate) fn concat(meshes: &[&Mesh]) -> Result<Mesh, MeshError> {
    if let [one] = meshes {
        return Ok((*one).clone());
    }
    let keep_normals = meshes.iter().all(|m| m.normals().is_some());
    let keep_uvs = meshes.iter().all(|m| m.uvs().is_some());
    let mut out = MeshBuffers {
        normals: keep_normals.then(Vec::new),
        uvs: keep_uvs.then(Vec::new),
        materials: Some(Vec::new()),
        ..MeshBuffers::default()
    };
    for m in meshes {
        let base = u32::try_from(out.positions.len()).map_err(|_| MeshError::TooLarge {
            vertices: out.positions.len(),
        })?;
        out.positions.extend_from_slice(m.positions());
        if let (Some(dst), Some(src)) = (&mut out.normals, m.normals()) {
            dst.extend_from_slice(src);
        }
        if let (Some(dst), Some(src)) = (&mut out.uvs, m.uvs()) {
            dst.extend_from_slice(src);
        }
        for &i in m.indices() {
            out.indices
                .push(base.checked_add(i).ok_or(MeshError::TooLarge {
                    vertices: out.positions.len(),
                })?);
        }
        if let Some(mats) = &mut out.materials {
            mats.extend_from_slice(m.materials());
        }
    }
    Mesh::from_buffers(out)
}

/// `name`, or `name_2`, `name_3`… if `taken` already holds it; the result is added to
/// `taken`.
pub(crate) fn unique_name(name: &str, taken: &mut std::collections::HashSet<String>) -> String {
    let mut candidate = name.to_owned();
    let mut n = 2;
    while taken.contains(&candidate) {
        candidate = format!("{name}_{n}");
        n += 1;
    }
    taken.insert(candidate.clone());
    candidate
}
