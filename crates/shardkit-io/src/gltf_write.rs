//! glTF 2.0 writing through `gltf-json`: `.glb` (binary) or `.gltf` (JSON with the
//! buffer embedded as a base64 `data:` URI), written atomically.
//!
//! Layout: one node per [`Group`] (a source object), with one child node per
//! [`Piece`], named, translated to the piece's centroid (its vertices are stored
//! relative to it), with one primitive per material. The outer materials are the
//! scene's; the inside material ([`shardkit::INSIDE_MATERIAL`]) is added, marked
//! `"extras": {"shardkit": "inside"}`. A piece's [`FragmentInfo`] goes into its
//! node's `extras`. Each collider becomes a child node named `<piece>-convcolonly`
//! (the suffix that Godot imports as a convex collision shape only) with a mesh of
//! positions and indices and `"extras": {"collider": "convex"}`. UVs are written with
//! the glTF convention (v down): `v' = 1 - v`.
//!
//! A group's bonds (from `shardkit::fragment_bonds` and `anchor_bonds`) go into its node's
//! `extras` as `"shardkit_bonds": [{"pieces": ["fragment_0", "fragment_3"], "area": …,
//! "centroid": [x, y, z], "normal": [x, y, z]}, …]`, with pieces named as their nodes are
//! and `"world"` for an anchor; the normal points from the first piece to the second.
//! [`crate::read_fractured`] reads the pieces and bonds back.

use crate::atomic::write_atomic;
use crate::error::{WriteError, WriteErrorKind};
use crate::gltf_read::INSIDE_EXTRAS;
use crate::scene::Scene;
use base64::Engine as _;
use gltf::json;
use json::validation::{Checked::Valid, USize64};
use serde_json::json as value;
use shardkit::{Bond, Mesh, INSIDE_MATERIAL, WORLD};
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::Path;

/// What a fragment's node records in its `extras`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FragmentInfo {
    /// Its volume.
    pub volume: f64,
    /// Its mass: volume × density.
    pub mass: f64,
    /// Its centre of mass, in the file's (world) space.
    pub centroid: [f64; 3],
    /// How many times it and its ancestors broke.
    pub depth: u32,
    /// Its id (written as 16 hex digits, since JSON readers lose u64 precision).
    pub id: u64,
    /// Its parent's id (likewise).
    pub parent: u64,
}

/// One mesh to write as a node.
#[derive(Clone, Debug)]
pub struct Piece<'a> {
    /// The node's name.
    pub name: String,
    /// Its triangles, in world space.
    pub mesh: &'a Mesh,
    /// Its fragment record; `None` writes no `extras` (the node still sits at the
    /// mesh's centroid).
    pub info: Option<FragmentInfo>,
    /// Convex colliders, in world space, each written as its own mesh.
    pub colliders: Vec<Mesh>,
}

/// The pieces of one source object, written under one parent node.
#[derive(Clone, Debug)]
pub struct Group<'a> {
    /// The parent node's name.
    pub name: String,
    /// Its children.
    pub pieces: Vec<Piece<'a>>,
    /// Bonds between its pieces (by index into `pieces`; [`shardkit::WORLD`] for the
    /// world), written to the parent node's `extras` as `shardkit_bonds` (see the module
    /// documentation); none writes nothing.
    pub bonds: Vec<Bond>,
}

/// The size of what [`write_gltf`] wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WriteStats {
    /// Bytes of the file.
    pub bytes: u64,
    /// Nodes in the scene: groups, pieces and colliders.
    pub nodes: usize,
    /// Triangles of the pieces (colliders not counted).
    pub triangles: usize,
}

/// Writes `groups` to `path` as `.glb` or `.gltf` (by extension), with the materials
/// that `scene` names for the pieces' material indices.
pub fn write_gltf(path: &Path, groups: &[Group], scene: &Scene) -> Result<WriteStats, WriteError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let binary = match ext.as_deref() {
        Some("glb") => true,
        Some("gltf") => false,
        _ => return Err(WriteError::new(path, WriteErrorKind::UnknownFormat)),
    };
    if groups.iter().all(|g| g.pieces.is_empty()) {
        return Err(WriteError::new(path, WriteErrorKind::Empty));
    }
    let too_large = |what: &str| WriteError::new(path, WriteErrorKind::TooLarge(what.into()));
    let mut b = Builder::default();
    let stats = b.build(groups, scene);
    if b.bin.len() > u32::MAX as usize - 1024 {
        return Err(too_large("the binary buffer exceeds 4 GiB"));
    }
    let bytes = if binary {
        b.root.buffers[0].uri = None;
        let json = json::serialize::to_vec(&b.root).map_err(|_| too_large("JSON"))?;
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                // `to_vec` computes the real length.
                length: 0,
            },
            json: json.into(),
            bin: Some(std::mem::take(&mut b.bin).into()),
        };
        glb.to_vec().map_err(|_| too_large("the GLB container"))?
    } else {
        b.root.buffers[0].uri = Some(format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&b.bin)
        ));
        json::serialize::to_vec_pretty(&b.root).map_err(|_| too_large("JSON"))?
    };
    write_atomic(path, |w| w.write_all(&bytes))?;
    Ok(WriteStats {
        bytes: bytes.len() as u64,
        ..stats
    })
}

fn extras(v: serde_json::Value) -> json::Extras {
    serde_json::value::to_raw_value(&v).ok()
}

#[derive(Default)]
struct Builder {
    root: json::Root,
    bin: Vec<u8>,
    /// Scene material index → glTF material.
    materials: BTreeMap<u32, json::Index<json::Material>>,
}

impl Builder {
    fn build(&mut self, groups: &[Group], scene: &Scene) -> WriteStats {
        self.root.asset = json::Asset {
            generator: Some(format!("shardkit {}", env!("CARGO_PKG_VERSION"))),
            version: "2.0".into(),
            ..Default::default()
        };
        self.root.buffers.push(json::Buffer {
            byte_length: USize64(0),
            name: None,
            uri: None,
            extensions: None,
            extras: None,
        });
        let all_uvs = groups
            .iter()
            .flat_map(|g| &g.pieces)
            .all(|p| p.mesh.uvs().is_some());
        let mut used: Vec<u32> = groups
            .iter()
            .flat_map(|g| &g.pieces)
            .flat_map(|p| p.mesh.materials().iter().copied())
            .collect();
        used.sort_unstable();
        used.dedup();
        for m in used {
            let index = self.material(scene, m, all_uvs);
            self.materials.insert(m, index);
        }
        let mut stats = WriteStats {
            bytes: 0,
            nodes: 0,
            triangles: 0,
        };
        let mut scene_nodes = Vec::new();
        for g in groups {
            let mut children = Vec::new();
            for p in &g.pieces {
                children.push(self.piece(p));
                stats.nodes += 1 + p.colliders.len();
                stats.triangles += p.mesh.triangle_count();
            }
            scene_nodes.push(
                self.root.push(json::Node {
                    name: Some(g.name.clone()),
                    children: Some(children),
                    extras: (!g.bonds.is_empty())
                        .then(|| extras(value!({ BONDS_KEY: bonds_json(g) })))
                        .flatten(),
                    ..Default::default()
                }),
            );
            stats.nodes += 1;
        }
        let s = self.root.push(json::Scene {
            extensions: None,
            extras: None,
            name: None,
            nodes: scene_nodes,
        });
        self.root.scene = Some(s);
        self.root.buffers[0].byte_length = USize64(self.bin.len() as u64);
        stats
    }

    fn material(
        &mut self,
        scene: &Scene,
        m: u32,
        with_texture: bool,
    ) -> json::Index<json::Material> {
        let mat = scene.material(m);
        let texture = mat
            .base_color_texture
            .as_ref()
            .filter(|_| with_texture)
            .map(|t| {
                let view = self.view(&t.bytes, None);
                let image = self.root.push(json::Image {
                    buffer_view: Some(view),
                    mime_type: Some(json::image::MimeType(t.mime_type.clone())),
                    name: None,
                    uri: None,
                    extensions: None,
                    extras: None,
                });
                let texture = self.root.push(json::Texture {
                    name: None,
                    sampler: None,
                    source: image,
                    extensions: None,
                    extras: None,
                });
                json::texture::Info {
                    index: texture,
                    tex_coord: 0,
                    extensions: None,
                    extras: None,
                }
            });
        let clamp = |x: f32| x.clamp(0.0, 1.0);
        self.root.push(json::Material {
            name: Some(mat.name.clone()),
            double_sided: mat.double_sided,
            alpha_mode: Valid(if mat.base_color[3] < 1.0 {
                json::material::AlphaMode::Blend
            } else {
                json::material::AlphaMode::Opaque
            }),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(mat.base_color.map(clamp)),
                base_color_texture: texture,
                metallic_factor: json::material::StrengthFactor(clamp(mat.metallic)),
                roughness_factor: json::material::StrengthFactor(clamp(mat.roughness)),
                ..Default::default()
            },
            extras: (m == INSIDE_MATERIAL)
                .then(|| extras(value!({INSIDE_EXTRAS.0: INSIDE_EXTRAS.1})))
                .flatten(),
            ..Default::default()
        })
    }

    /// Appends `data` (4-byte aligned) as a buffer view.
    fn view(
        &mut self,
        data: &[u8],
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(data);
        self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64(data.len() as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: None,
        })
    }

    fn accessor(
        &mut self,
        data: &[u8],
        count: usize,
        component: json::accessor::ComponentType,
        type_: json::accessor::Type,
        target: json::buffer::Target,
        bounds: Option<([f32; 3], [f32; 3])>,
    ) -> json::Index<json::Accessor> {
        let view = self.view(data, Some(target));
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64(count as u64),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: None,
            type_: Valid(type_),
            min: bounds.map(|b| value!(b.0)),
            max: bounds.map(|b| value!(b.1)),
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// POSITION (relative to `origin`, with bounds) of `positions`.
    fn positions(
        &mut self,
        positions: &[[f32; 3]],
        origin: [f64; 3],
    ) -> json::Index<json::Accessor> {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        let mut data = Vec::with_capacity(positions.len() * 12);
        for p in positions {
            for k in 0..3 {
                let c = (p[k] as f64 - origin[k]) as f32;
                lo[k] = lo[k].min(c);
                hi[k] = hi[k].max(c);
                data.extend_from_slice(&c.to_le_bytes());
            }
        }
        self.accessor(
            &data,
            positions.len(),
            json::accessor::ComponentType::F32,
            json::accessor::Type::Vec3,
            json::buffer::Target::ArrayBuffer,
            Some((lo, hi)),
        )
    }

    /// One primitive per material of `mesh`'s triangles (inside faces last), sharing
    /// the vertex attributes; indices are u16 where they fit.
    fn mesh(
        &mut self,
        name: &str,
        mesh: &Mesh,
        origin: [f64; 3],
        with_materials: bool,
    ) -> json::Index<json::Mesh> {
        let mut attributes = BTreeMap::new();
        attributes.insert(
            Valid(json::mesh::Semantic::Positions),
            self.positions(mesh.positions(), origin),
        );
        if with_materials {
            let normals = unit_normals(mesh);
            if let Some(ns) = normals {
                let data: Vec<u8> = ns.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
                let a = self.accessor(
                    &data,
                    ns.len(),
                    json::accessor::ComponentType::F32,
                    json::accessor::Type::Vec3,
                    json::buffer::Target::ArrayBuffer,
                    None,
                );
                attributes.insert(Valid(json::mesh::Semantic::Normals), a);
            }
            if let Some(uvs) = mesh.uvs() {
                let data: Vec<u8> = uvs
                    .iter()
                    .flat_map(|t| [t[0], 1.0 - t[1]])
                    .flat_map(|c| c.to_le_bytes())
                    .collect();
                let a = self.accessor(
                    &data,
                    uvs.len(),
                    json::accessor::ComponentType::F32,
                    json::accessor::Type::Vec2,
                    json::buffer::Target::ArrayBuffer,
                    None,
                );
                attributes.insert(Valid(json::mesh::Semantic::TexCoords(0)), a);
            }
        }
        let mut by_material: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
        for (t, &m) in mesh.triangles().iter().zip(mesh.materials()) {
            let key = if with_materials { m } else { 0 };
            by_material.entry(key).or_default().extend_from_slice(t);
        }
        let small = mesh.vertex_count() <= u16::MAX as usize;
        let mut primitives = Vec::new();
        for (m, idx) in by_material {
            let (data, component): (Vec<u8>, _) = if small {
                (
                    idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
                    json::accessor::ComponentType::U16,
                )
            } else {
                (
                    idx.iter().flat_map(|&i| i.to_le_bytes()).collect(),
                    json::accessor::ComponentType::U32,
                )
            };
            let indices = self.accessor(
                &data,
                idx.len(),
                component,
                json::accessor::Type::Scalar,
                json::buffer::Target::ElementArrayBuffer,
                None,
            );
            primitives.push(json::mesh::Primitive {
                attributes: attributes.clone(),
                extensions: None,
                extras: None,
                indices: Some(indices),
                material: if with_materials {
                    self.materials.get(&m).copied()
                } else {
                    None
                },
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            });
        }
        self.root.push(json::Mesh {
            extensions: None,
            extras: None,
            name: Some(name.to_owned()),
            primitives,
            weights: None,
        })
    }

    fn piece(&mut self, p: &Piece) -> json::Index<json::Node> {
        let origin = match &p.info {
            Some(info) => info.centroid,
            None => shardkit::mass_properties(p.mesh).centroid,
        };
        // The node's translation is f32: store vertices relative to that f32 value.
        let t = origin.map(|c| c as f32);
        let origin = t.map(|c| c as f64);
        let mesh = self.mesh(&p.name, p.mesh, origin, true);
        let mut colliders = Vec::new();
        for (k, c) in p.colliders.iter().enumerate() {
            let name = format!("{}-convcolonly", p.name);
            let cm = self.mesh(&format!("{name}_{k}"), c, origin, false);
            colliders.push(self.root.push(json::Node {
                name: Some(if p.colliders.len() == 1 {
                    name
                } else {
                    format!("{name}_{k}")
                }),
                mesh: Some(cm),
                extras: extras(value!({"collider": "convex"})),
                ..Default::default()
            }));
        }
        let info = p.info.map(|i| {
            extras(value!({
                "volume": i.volume,
                "mass": i.mass,
                "centroid": i.centroid,
                "depth": i.depth,
                "id": format!("{:016x}", i.id),
                "parent": format!("{:016x}", i.parent),
            }))
        });
        self.root.push(json::Node {
            name: Some(p.name.clone()),
            mesh: Some(mesh),
            translation: Some(t),
            children: (!colliders.is_empty()).then_some(colliders),
            extras: info.flatten(),
            ..Default::default()
        })
    }
}

/// The `extras` key of a group's bonds.
pub const BONDS_KEY: &str = "shardkit_bonds";

/// A group's bonds as JSON: pieces by name (`"world"` for an anchor).
pub fn bonds_json(group: &Group) -> serde_json::Value {
    let name = |i: u32| {
        if i == WORLD {
            "world".to_owned()
        } else {
            group
                .pieces
                .get(i as usize)
                .map_or_else(|| format!("piece_{i}"), |p| p.name.clone())
        }
    };
    serde_json::Value::Array(
        group
            .bonds
            .iter()
            .map(|b| {
                value!({
                    "pieces": [name(b.fragments[0]), name(b.fragments[1])],
                    "area": b.area,
                    "centroid": b.centroid,
                    "normal": b.normal,
                })
            })
            .collect(),
    )
}

/// The mesh's normals made unit length (glTF requires it); a zero or broken normal
/// becomes the normal of the first triangle that uses the vertex.
fn unit_normals(mesh: &Mesh) -> Option<Vec<[f32; 3]>> {
    let normals = mesh.normals()?;
    let mut fallback: Vec<Option<[f64; 3]>> = vec![None; normals.len()];
    let mut faces_done = false;
    let mut out = Vec::with_capacity(normals.len());
    let unit = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        (l > 1e-20 && l.is_finite()).then(|| v.map(|c| c / l))
    };
    for (v, n) in normals.iter().enumerate() {
        match unit(n.map(|c| c as f64)) {
            Some(u) => out.push(u.map(|c| c as f32)),
            None => {
                if !faces_done {
                    faces_done = true;
                    // Face normals, computed once and only when some normal is broken.
                    let pos = mesh.positions();
                    for t in mesh.triangles() {
                        let p = t.map(|i| pos[i as usize].map(|c| c as f64));
                        let a = [0, 1, 2].map(|k| p[1][k] - p[0][k]);
                        let b = [0, 1, 2].map(|k| p[2][k] - p[0][k]);
                        let c = [
                            a[1] * b[2] - a[2] * b[1],
                            a[2] * b[0] - a[0] * b[2],
                            a[0] * b[1] - a[1] * b[0],
                        ];
                        for &i in t {
                            if fallback[i as usize].is_none() {
                                fallback[i as usize] = unit(c);
                            }
                        }
                    }
                }
                out.push(fallback[v].unwrap_or([0.0, 0.0, 1.0]).map(|c| c as f32));
            }
        }
    }
    Some(out)
}
