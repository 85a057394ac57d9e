//! glTF 2.0 reading (`.gltf` with embedded or external buffers, and `.glb`), through the
//! `gltf` crate: every triangle primitive of every mesh node of the default scene, with
//! the node transforms applied and the materials kept.
//!
//! Each node's primitives become one [`Object`]. A GLB stores a vertex per corner
//! attribute set, so one position appears on several vertices (and primitives); the
//! core's exact position welding in [`Mesh::from_buffers`] makes them one point again,
//! and a closed mesh written by [`crate::write_gltf`] reads back closed. Every accessor
//! is checked against its buffer before it is read. UVs are turned from glTF's
//! convention (v down) to OBJ's and the core's (v up): `v' = 1 - v`.

use crate::error::{ReadError, ReadErrorKind};
use crate::scene::{unique_name, Material, Object, Scene, Texture};
use base64::Engine as _;
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::Semantic;
use shardkit::{Mesh, MeshBuffers, INSIDE_MATERIAL};
use std::collections::HashSet;
use std::fs;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;

/// The `extras` key and value that mark the inside material in files this crate writes.
pub(crate) const INSIDE_EXTRAS: (&str, &str) = ("shardkit", "inside");

/// Reads a `.gltf` or `.glb` file as a scene.
pub fn read_gltf(path: &Path) -> Result<Scene, ReadError> {
    read_document(path, |document, meshes| {
        let mut objects = Vec::new();
        let mut taken = HashSet::new();
        walk(path, document, |node, world| {
            if let Some((name, mesh)) = meshes.node_mesh(path, node, world)? {
                objects.push(Object {
                    name: unique_name(&name, &mut taken),
                    mesh,
                });
            }
            Ok(())
        })?;
        if objects.is_empty() {
            return Err(ReadError::new(path, ReadErrorKind::NoTriangles));
        }
        Ok(Scene {
            objects,
            materials: std::mem::take(&mut meshes.materials),
            inside: meshes.inside.take(),
        })
    })
}

/// Reads and parses the glTF or GLB file `path` and runs `read` on its document; a panic
/// inside (of the `gltf` crate, on a file it does not expect) becomes a
/// [`ReadErrorKind::Parse`] error.
pub(crate) fn read_document<T>(
    path: &Path,
    read: impl FnOnce(&gltf::Document, &mut Meshes) -> Result<T, ReadError>,
) -> Result<T, ReadError> {
    let bytes = fs::read(path).map_err(|e| ReadError::new(path, ReadErrorKind::Open(e)))?;
    panic::catch_unwind(AssertUnwindSafe(|| {
        let (document, mut meshes) = parse(path, &bytes)?;
        read(&document, &mut meshes)
    }))
    .unwrap_or_else(|_| {
        Err(ReadError::new(
            path,
            ReadErrorKind::Parse {
                line: None,
                message: "the glTF parser failed on this file".into(),
            },
        ))
    })
}

fn parse_error(path: &Path, e: gltf::Error) -> ReadError {
    match e {
        gltf::Error::Validation(errors) => {
            let (at, what) = errors
                .first()
                .map(|(p, e)| (p.to_string(), e.to_string()))
                .unwrap_or_default();
            ReadError::invalid(
                path,
                at,
                format!("{what} ({} problem(s) in all)", errors.len()),
            )
        }
        gltf::Error::Deserialize(e) => ReadError::new(
            path,
            ReadErrorKind::Parse {
                line: Some(e.line()).filter(|&l| l > 0),
                message: format!("not valid glTF JSON: {e}"),
            },
        ),
        e => ReadError::new(
            path,
            ReadErrorKind::Parse {
                line: None,
                message: format!("not a valid glTF file: {e}"),
            },
        ),
    }
}

/// The buffers and materials of a document: what reads a node's mesh.
pub(crate) struct Meshes {
    buffers: Vec<Vec<u8>>,
    /// The outer materials, in the order of their scene indices.
    pub(crate) materials: Vec<Material>,
    /// The inside material, where one is marked.
    pub(crate) inside: Option<Material>,
    /// glTF material → scene material index.
    material_ids: Vec<u32>,
    /// The scene index of the material of primitives that name none, once added.
    default_material: Option<u32>,
}

/// Parses and checks a glTF or GLB file's bytes and loads its buffers and materials.
fn parse(path: &Path, bytes: &[u8]) -> Result<(gltf::Document, Meshes), ReadError> {
    // gltf 1.4.1 subtracts the 12-byte header from the GLB's declared length unchecked
    // (an overflow panic in debug builds): refuse a shorter length first (issue 7, found
    // by fuzzing; a panic must not be the way bad input is refused).
    if let Some(length) = bytes
        .strip_prefix(b"glTF")
        .and_then(|rest| rest.get(4..8))
        .map(|l| u32::from_le_bytes([l[0], l[1], l[2], l[3]]))
    {
        if length < 12 {
            return Err(ReadError::invalid(
                path,
                "GLB header",
                format!("its length {length} is less than the header's 12 bytes"),
            ));
        }
    }
    let unchecked =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| parse_error(path, e))?;
    // gltf-json 1.4.1's validation indexes each POSITION accessor unchecked: check first.
    let root = unchecked.document.as_json();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    return Err(ReadError::invalid(
                        path,
                        format!(
                            "mesh {m} primitive {p}: attribute {}",
                            serde_json::to_value(semantic)
                                .ok()
                                .and_then(|v| v.as_str().map(str::to_owned))
                                .unwrap_or_default()
                        ),
                        format!(
                            "refers to accessor {}, but there are only {}",
                            index.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    let gltf = gltf::Gltf {
        document: gltf::Document::from_json(unchecked.document.into_json())
            .map_err(|e| parse_error(path, e))?,
        blob: unchecked.blob,
    };
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut buffers = Vec::new();
    for buffer in gltf.document.buffers() {
        let at = format!("buffer {}", buffer.index());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| ReadError::invalid(path, &at, "the GLB has no BIN chunk"))?,
            gltf::buffer::Source::Uri(uri) => {
                load_uri(dir, uri).map_err(|m| ReadError::invalid(path, &at, m))?
            }
        };
        if data.len() < buffer.length() {
            return Err(ReadError::invalid(
                path,
                &at,
                format!(
                    "declares {} bytes but holds {} (truncated?)",
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        buffers.push(data);
    }
    let mut materials: Vec<Material> = Vec::new();
    let mut inside = None;
    let mut material_ids = Vec::new();
    for m in gltf.document.materials() {
        let material = convert_material(&m, &buffers, dir);
        if is_inside(m.extras()) {
            material_ids.push(INSIDE_MATERIAL);
            inside = Some(material);
        } else {
            material_ids.push(materials.len() as u32);
            materials.push(material);
        }
    }
    let meshes = Meshes {
        buffers,
        materials,
        inside,
        material_ids,
        default_material: None,
    };
    Ok((gltf.document, meshes))
}

/// Visits the nodes of the default scene (or the first, or every root node), depth first,
/// each with its transform to the file's world space (`m[column][row]`); a cycle in the
/// node hierarchy is an error.
pub(crate) fn walk<'a>(
    path: &Path,
    document: &'a gltf::Document,
    mut visit: impl FnMut(&gltf::Node<'a>, &[[f64; 4]; 4]) -> Result<(), ReadError>,
) -> Result<(), ReadError> {
    let roots: Vec<gltf::Node> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut child = vec![false; document.nodes().len()];
            for n in document.nodes() {
                for c in n.children() {
                    child[c.index()] = true;
                }
            }
            document.nodes().filter(|n| !child[n.index()]).collect()
        }
    };
    let node_count = document.nodes().len();
    let mut stack: Vec<(gltf::Node, [[f64; 4]; 4], usize)> =
        roots.into_iter().rev().map(|n| (n, IDENTITY, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > node_count {
            return Err(ReadError::invalid(
                path,
                format!("node {}", node.index()),
                "the node hierarchy has a cycle",
            ));
        }
        let world = mul(&parent, &local_transform(&node));
        let children: Vec<gltf::Node> = node.children().collect();
        for child in children.into_iter().rev() {
            stack.push((child, world, depth + 1));
        }
        visit(&node, &world)?;
    }
    Ok(())
}

/// `node`'s transform to its parent's frame (`m[column][row]`).
pub(crate) fn local_transform(node: &gltf::Node) -> [[f64; 4]; 4] {
    to_f64(node.transform().matrix())
}

/// Whether `node` is collision only (Godot's `-colonly`/`-convcolonly` suffixes, as this
/// crate writes colliders), not render geometry.
fn is_collider(node: &gltf::Node) -> bool {
    node.name()
        .is_some_and(|n| n.contains("-colonly") || n.contains("-convcolonly"))
}

impl Meshes {
    /// The name of `node` (else of its mesh, else `node_<index>`) and the triangles of
    /// its mesh's primitives with `transform` applied; `None` for a node without a mesh,
    /// a collider, or a mesh of points and lines only.
    pub(crate) fn node_mesh(
        &mut self,
        path: &Path,
        node: &gltf::Node,
        transform: &[[f64; 4]; 4],
    ) -> Result<Option<(String, Mesh)>, ReadError> {
        let Some(mesh) = node.mesh() else {
            return Ok(None);
        };
        if is_collider(node) {
            return Ok(None);
        }
        let mut parts: Vec<([Option<usize>; 3], Mesh)> = Vec::new();
        for prim in mesh.primitives() {
            let at = format!("mesh {} primitive {}", mesh.index(), prim.index());
            let material = match prim.material().index() {
                Some(k) => self.material_ids[k],
                None => *self.default_material.get_or_insert_with(|| {
                    self.materials.push(Material::plain("default"));
                    self.materials.len() as u32 - 1
                }),
            };
            let Some(part) = read_primitive(path, &at, &prim, &self.buffers, transform, material)?
            else {
                continue;
            };
            // Primitives that share their vertex accessors (one per material, as this
            // crate writes them) share their vertices too.
            let key = [
                Semantic::Positions,
                Semantic::Normals,
                Semantic::TexCoords(0),
            ]
            .map(|s| prim.get(&s).map(|a| a.index()));
            match parts.iter_mut().find(|(k, _)| *k == key) {
                Some((_, mesh)) => {
                    let mut b = mesh.to_buffers();
                    b.indices.extend_from_slice(part.indices());
                    if let Some(m) = &mut b.materials {
                        m.extend_from_slice(part.materials());
                    }
                    *mesh = Mesh::from_buffers(b)
                        .map_err(|e| ReadError::invalid(path, &at, e.to_string()))?;
                }
                None => parts.push((key, part)),
            }
        }
        if parts.is_empty() {
            return Ok(None);
        }
        let name = node
            .name()
            .or(mesh.name())
            .map(str::to_owned)
            .unwrap_or_else(|| format!("node_{}", node.index()));
        let refs: Vec<&Mesh> = parts.iter().map(|(_, m)| m).collect();
        let mesh = crate::scene::concat(&refs).map_err(|e| ReadError::mesh(path, &name, e))?;
        Ok(Some((name, mesh)))
    }
}

const IDENTITY: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn to_f64(m: [[f32; 4]; 4]) -> [[f64; 4]; 4] {
    m.map(|c| c.map(|x| x as f64))
}

/// `a · b` for column-major matrices (`m[column][row]`).
fn mul(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    for c in 0..4 {
        for r in 0..4 {
            out[c][r] = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    out
}

fn is_inside(extras: &gltf::json::Extras) -> bool {
    extras.as_ref().is_some_and(|raw| {
        serde_json::from_str::<serde_json::Value>(raw.get())
            .ok()
            .and_then(|v| v.get(INSIDE_EXTRAS.0).cloned())
            .is_some_and(|v| v == INSIDE_EXTRAS.1)
    })
}

/// The bytes of a buffer or image URI: a base64 `data:` URI, or a file relative to `dir`.
fn load_uri(dir: &Path, uri: &str) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest
            .split_once(";base64,")
            .ok_or("a data: URI that is not base64")?;
        return base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| format!("bad base64 in the data: URI: {e}"));
    }
    if uri.contains("://") {
        return Err(format!(
            "URI {uri:?}: only data: URIs and relative files are read"
        ));
    }
    let file = dir.join(percent_decode(uri));
    fs::read(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))
}

/// Decodes `%XX` escapes of a relative URI (others are kept as they are).
fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// `image/png` or `image/jpeg` if the bytes start like one.
pub(crate) fn sniff_image(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xff, 0xd8, 0xff]) {
        Some("image/jpeg")
    } else {
        None
    }
}

fn convert_material(m: &gltf::Material, buffers: &[Vec<u8>], dir: &Path) -> Material {
    let pbr = m.pbr_metallic_roughness();
    // A texture that cannot be loaded is dropped: the colour factors still hold.
    let texture = pbr.base_color_texture().and_then(|info| {
        let bytes = match info.texture().source().source() {
            gltf::image::Source::View { view, .. } => {
                let data = buffers.get(view.buffer().index())?;
                data.get(view.offset()..view.offset().checked_add(view.length())?)?
                    .to_vec()
            }
            gltf::image::Source::Uri { uri, .. } => load_uri(dir, uri).ok()?,
        };
        sniff_image(&bytes).map(|mime| Texture {
            bytes,
            mime_type: mime.to_owned(),
        })
    });
    Material {
        name: m
            .name()
            .map(str::to_owned)
            .unwrap_or_else(|| format!("material_{}", m.index().unwrap_or(0))),
        base_color: pbr.base_color_factor(),
        metallic: pbr.metallic_factor(),
        roughness: pbr.roughness_factor(),
        double_sided: m.double_sided(),
        base_color_texture: texture,
    }
}

/// Checks that `accessor` has one of the `types` and `dims`, is dense, and lies inside
/// its buffer view and buffer.
fn check_accessor(
    accessor: &gltf::Accessor,
    buffers: &[Vec<u8>],
    dims: Dimensions,
    types: &[DataType],
) -> Result<(), String> {
    if accessor.sparse().is_some() {
        return Err("sparse accessors are not supported".into());
    }
    if accessor.dimensions() != dims {
        return Err(format!("is {:?}, expected {dims:?}", accessor.dimensions()));
    }
    if !types.contains(&accessor.data_type()) {
        return Err(format!(
            "has components of type {:?}, expected one of {types:?}",
            accessor.data_type()
        ));
    }
    if accessor.count() == 0 {
        return Err("is empty".into());
    }
    let view = accessor.view().ok_or("has no buffer view")?;
    let data = buffers
        .get(view.buffer().index())
        .ok_or("refers to a missing buffer")?;
    view.offset()
        .checked_add(view.length())
        .filter(|&e| e <= data.len())
        .ok_or_else(|| {
            format!(
                "buffer view {} (bytes {}+{}) runs past its buffer ({} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                data.len()
            )
        })?;
    let size = accessor.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "stride {stride} is smaller than an element ({size} bytes)"
        ));
    }
    let end = stride
        .checked_mul(accessor.count() - 1)
        .and_then(|x| x.checked_add(size))
        .and_then(|x| x.checked_add(accessor.offset()));
    match end {
        Some(end) if end <= view.length() => Ok(()),
        _ => Err(format!(
            "{} elements from byte {} run past buffer view {} ({} bytes)",
            accessor.count(),
            accessor.offset(),
            view.index(),
            view.length()
        )),
    }
}

/// One primitive's triangles with `transform` applied, or `None` for points and lines.
fn read_primitive(
    path: &Path,
    at: &str,
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    transform: &[[f64; 4]; 4],
    material: u32,
) -> Result<Option<Mesh>, ReadError> {
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        return Ok(None);
    }
    let bad = |what: &str, accessor: &gltf::Accessor, message: String| {
        ReadError::invalid(
            path,
            format!("{at}: accessor {} ({what})", accessor.index()),
            message,
        )
    };
    let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let pos_acc = prim
        .get(&Semantic::Positions)
        .ok_or_else(|| ReadError::invalid(path, at, "has no POSITION attribute"))?;
    check_accessor(&pos_acc, buffers, Dimensions::Vec3, &[DataType::F32])
        .map_err(|m| bad("POSITION", &pos_acc, m))?;
    let count = pos_acc.count();
    let local: Vec<[f32; 3]> = reader
        .read_positions()
        .ok_or_else(|| bad("POSITION", &pos_acc, "cannot be read".into()))?
        .collect();
    let mut normals = None;
    if let Some(acc) = prim.get(&Semantic::Normals) {
        check_accessor(&acc, buffers, Dimensions::Vec3, &[DataType::F32])
            .map_err(|m| bad("NORMAL", &acc, m))?;
        if acc.count() != count {
            return Err(bad(
                "NORMAL",
                &acc,
                format!("has {} elements, POSITION has {count}", acc.count()),
            ));
        }
        normals = reader.read_normals().map(|it| it.collect::<Vec<_>>());
    }
    let mut uvs = None;
    if let Some(acc) = prim.get(&Semantic::TexCoords(0)) {
        check_accessor(
            &acc,
            buffers,
            Dimensions::Vec2,
            &[DataType::F32, DataType::U8, DataType::U16],
        )
        .map_err(|m| bad("TEXCOORD_0", &acc, m))?;
        if acc.count() != count {
            return Err(bad(
                "TEXCOORD_0",
                &acc,
                format!("has {} elements, POSITION has {count}", acc.count()),
            ));
        }
        uvs = reader
            .read_tex_coords(0)
            .map(|t| t.into_f32().map(|[u, v]| [u, 1.0 - v]).collect::<Vec<_>>());
    }
    let order: Vec<u32> = match prim.indices() {
        Some(acc) => {
            check_accessor(
                &acc,
                buffers,
                Dimensions::Scalar,
                &[DataType::U8, DataType::U16, DataType::U32],
            )
            .map_err(|m| bad("indices", &acc, m))?;
            let idx: Vec<u32> = reader
                .read_indices()
                .ok_or_else(|| bad("indices", &acc, "cannot be read".into()))?
                .into_u32()
                .collect();
            if let Some((k, &i)) = idx.iter().enumerate().find(|(_, &i)| i as usize >= count) {
                return Err(bad(
                    "indices",
                    &acc,
                    format!("index {i} at element {k} is out of range ({count} vertices)"),
                ));
            }
            idx
        }
        None => (0..count as u32).collect(),
    };
    let mut indices = match mode {
        Mode::Triangles => {
            if order.len() % 3 != 0 {
                return Err(ReadError::invalid(
                    path,
                    at,
                    format!("{} indices is not a multiple of 3", order.len()),
                ));
            }
            order
        }
        Mode::TriangleStrip => (2..order.len())
            .flat_map(|k| {
                if k % 2 == 0 {
                    [order[k - 2], order[k - 1], order[k]]
                } else {
                    [order[k - 1], order[k - 2], order[k]]
                }
            })
            .collect(),
        _ => (2..order.len())
            .flat_map(|k| [order[0], order[k - 1], order[k]])
            .collect(),
    };
    if indices.is_empty() {
        return Ok(None);
    }
    // Positions transformed in f64, rounded once; normals by the inverse transpose.
    let m = transform;
    let positions: Vec<[f32; 3]> = local
        .iter()
        .map(|p| {
            let p = p.map(|c| c as f64);
            [0, 1, 2].map(|r| (m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r]) as f32)
        })
        .collect();
    let (inv_t, det) = normal_matrix(m);
    if let Some(ns) = &mut normals {
        for n in ns.iter_mut() {
            let v = [0, 1, 2].map(|r| (0..3).map(|k| inv_t[k][r] * n[k] as f64).sum::<f64>());
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            *n = if len > 0.0 && len.is_finite() {
                v.map(|c| (c / len) as f32)
            } else {
                [0.0, 0.0, 1.0]
            };
        }
    }
    if det < 0.0 {
        for t in indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    let triangles = indices.len() / 3;
    Mesh::from_buffers(MeshBuffers {
        positions,
        normals,
        uvs,
        indices,
        materials: Some(vec![material; triangles]),
    })
    .map(Some)
    .map_err(|e| ReadError::invalid(path, at, e.to_string()))
}

/// The inverse transpose of the upper 3×3 of `m` (column-major) and its determinant.
fn normal_matrix(m: &[[f64; 4]; 4]) -> ([[f64; 3]; 3], f64) {
    let a = |c: usize, r: usize| m[c][r];
    // Cofactor matrix = det · inverse transpose.
    let mut cof = [[0.0; 3]; 3];
    for c in 0..3 {
        for r in 0..3 {
            let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            cof[c][r] = a(c1, r1) * a(c2, r2) - a(c1, r2) * a(c2, r1);
        }
    }
    let det = (0..3).map(|r| a(0, r) * cof[0][r]).sum::<f64>();
    // Normals are renormalised after, so the cofactors serve (sign of det kept).
    let s = if det < 0.0 { -1.0 } else { 1.0 };
    (cof.map(|c| c.map(|x| x * s)), det)
}
