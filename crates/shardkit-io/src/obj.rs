//! Wavefront OBJ reading (through `tobj`, with its `.mtl` materials) and writing.
//!
//! Reading triangulates polygons, ignores points and lines, and keeps one render vertex
//! per distinct `v/vt/vn` triple (`tobj`'s `single_index`). Writing puts each piece in
//! its own `o` block with 1-based global indices and a `usemtl` line wherever the
//! material changes; it writes a temporary file and renames it into place.

use crate::atomic::write_atomic;
use crate::error::{ReadError, ReadErrorKind, WriteError};
use crate::scene::{concat, unique_name, Material, Object, Scene, Texture};
use shardkit::{Mesh, MeshBuffers, INSIDE_MATERIAL};
use std::collections::HashSet;
use std::fs;
use std::io::Write;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;

/// Reads an OBJ file (and the `.mtl` files it names, where they exist) as a scene.
///
/// Consecutive `tobj` models with the same name (an `o`/`g` block that `usemtl` split)
/// form one object. Objects without faces are skipped; faces before any `o`/`g` line get
/// `tobj`'s name `unnamed_object`. An object keeps normals (UVs) only if every part of
/// it has a `vn` (`vt`) on every face corner. A face without a material from a `.mtl`
/// file gets a plain material named `default`.
pub fn read_obj(path: &Path) -> Result<Scene, ReadError> {
    let bytes = fs::read(path).map_err(|e| ReadError::new(path, ReadErrorKind::Open(e)))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        ReadError::new(path, ReadErrorKind::NotText { line })
    })?;
    check_face_indices(text).map_err(|kind| ReadError::new(path, kind))?;
    // `..Default::default()` covers the fields of tobj's optional `merging` and
    // `reordering` features, should another crate switch them on.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let dir = path.parent().map(Path::to_path_buf);
    // What `tobj::load_obj` does, on the text already read. `check_face_indices` keeps
    // out the indices that make tobj 4.0.5 overflow; `catch_unwind` is the backstop.
    let loaded = panic::catch_unwind(AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut text.as_bytes(), &options, |mtl| match &dir {
            Some(d) => tobj::load_mtl(d.join(mtl)),
            None => tobj::load_mtl(mtl),
        })
    }));
    let (models, mtl) = match loaded {
        Ok(Ok(loaded)) => loaded,
        Ok(Err(e)) => {
            return Err(ReadError::new(
                path,
                ReadErrorKind::Parse {
                    line: rejected_line(text, e),
                    message: format!("not a valid OBJ file: {e}"),
                },
            ))
        }
        Err(_) => {
            return Err(ReadError::new(
                path,
                ReadErrorKind::Parse {
                    line: None,
                    message: "not a valid OBJ file: the OBJ parser failed".into(),
                },
            ))
        }
    };
    // A missing or broken .mtl file leaves the faces with the default material.
    let mut materials: Vec<Material> = mtl
        .unwrap_or_default()
        .iter()
        .map(|m| material_from_mtl(m, dir.as_deref()))
        .collect();
    let mut default_material = None;
    let mut runs: Vec<(String, Vec<Mesh>)> = Vec::new();
    for (n, model) in models.into_iter().enumerate() {
        let m = model.mesh;
        if m.indices.is_empty() {
            continue;
        }
        let name = if model.name.trim().is_empty() {
            format!("object_{n}")
        } else {
            model.name
        };
        let material = match m.material_id.filter(|&k| k < materials.len()) {
            Some(k) => k as u32,
            None => *default_material.get_or_insert_with(|| {
                materials.push(Material::plain("default"));
                materials.len() as u32 - 1
            }),
        };
        let vertices = m.positions.len() / 3;
        let positions: Vec<[f32; 3]> = m
            .positions
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        // `tobj` leaves an attribute short when some face corners lack it: drop it then.
        let normals = (m.normals.len() == 3 * vertices).then(|| {
            m.normals
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect()
        });
        let uvs = (m.texcoords.len() == 2 * vertices)
            .then(|| m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]).collect());
        let triangles = m.indices.len() / 3;
        let mesh = Mesh::from_buffers(MeshBuffers {
            positions,
            normals,
            uvs,
            indices: m.indices,
            materials: Some(vec![material; triangles]),
        })
        .map_err(|error| ReadError::mesh(path, &name, error))?;
        match runs.last_mut() {
            Some((last, run)) if *last == name => run.push(mesh),
            _ => runs.push((name, vec![mesh])),
        }
    }
    if runs.is_empty() {
        return Err(ReadError::new(path, ReadErrorKind::NoTriangles));
    }
    let mut taken = HashSet::new();
    let objects = runs
        .into_iter()
        .map(|(name, run)| {
            let refs: Vec<&Mesh> = run.iter().collect();
            let mesh = concat(&refs).map_err(|error| ReadError::mesh(path, &name, error))?;
            Ok(Object {
                name: unique_name(&name, &mut taken),
                mesh,
            })
        })
        .collect::<Result<Vec<_>, ReadError>>()?;
    Ok(Scene {
        objects,
        materials,
        inside: None,
    })
}

/// An MTL material as a [`Material`]: `Kd` and `d` make the base colour; a PNG or JPEG
/// `map_Kd` that exists beside the file becomes its texture.
fn material_from_mtl(m: &tobj::Material, dir: Option<&Path>) -> Material {
    let [r, g, b] = m.diffuse.unwrap_or([0.8, 0.8, 0.8]);
    let alpha = m.dissolve.unwrap_or(1.0).clamp(0.0, 1.0);
    let clamp = |c: f32| {
        if c.is_finite() {
            c.clamp(0.0, 1.0)
        } else {
            0.8
        }
    };
    let texture = m.diffuse_texture.as_ref().and_then(|file| {
        let p = dir.map_or_else(|| Path::new(file).to_path_buf(), |d| d.join(file));
        let bytes = fs::read(p).ok()?;
        crate::gltf_read::sniff_image(&bytes).map(|mime| Texture {
            bytes,
            mime_type: mime.to_owned(),
        })
    });
    Material {
        name: m.name.clone(),
        base_color: [clamp(r), clamp(g), clamp(b), clamp(alpha)],
        metallic: 0.0,
        roughness: 0.8,
        double_sided: false,
        base_color_texture: texture,
    }
}

/// Checks every face index against the `v`, `vt` and `vn` lines, as `tobj` counts them:
/// relative (negative) indices against those before the face, 1-based ones against the
/// whole file. `tobj` 4.0.5 checks these too, but computes `index * 3` unchecked first, so
/// some huge indices make it overflow or index out of bounds instead of failing cleanly.
///
/// Tokens that are not integers are left for `tobj` to report, and so is everything from
/// the first `v`, `vt` or `vn` line `tobj` cannot parse on (1-based indices are then
/// checked against what came before it).
fn check_face_indices(text: &str) -> Result<(), ReadErrorKind> {
    const WHAT: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    let mut count = [0usize; 3];
    // Largest 1-based index of each kind, and its line.
    let mut largest = [(0u64, 0usize); 3];
    let floats = |words: std::str::SplitWhitespace<'_>, n: usize| {
        words.take(n).filter(|w| w.parse::<f32>().is_ok()).count() == n
    };
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let kind = match words.next() {
            Some("v") => 0,
            Some("vt") => 1,
            Some("vn") => 2,
            Some("f") => {
                for word in words {
                    for (k, part) in word.split('/').enumerate().take(3) {
                        let Ok(index) = part.parse::<i64>() else {
                            continue;
                        };
                        if index == 0 || (index < 0 && index.unsigned_abs() > count[k] as u64) {
                            return Err(ReadErrorKind::BadIndex {
                                line: n + 1,
                                what: WHAT[k],
                                index,
                                count: count[k],
                            });
                        }
                        if index > 0 && index as u64 > largest[k].0 {
                            largest[k] = (index as u64, n + 1);
                        }
                    }
                }
                continue;
            }
            _ => continue,
        };
        if !floats(words, [3, 2, 3][kind]) {
            break;
        }
        count[kind] += 1;
    }
    for k in 0..3 {
        let (index, line) = largest[k];
        if index > count[k] as u64 {
            return Err(ReadErrorKind::BadIndex {
                line,
                what: WHAT[k],
                index: index as i64,
                count: count[k],
            });
        }
    }
    Ok(())
}

/// The 1-based line at which `tobj` 4.0.5 stopped with `error`, found by reading `text`
/// as it does: the first line it rejects on its own (a `v`, `vt`, `vn`, `f` or `l` line
/// whose numbers do not parse, a `v` with a zero `w` or two colour components, a
/// `usemtl` without a name), or the first face that refers past the vertices,
/// coordinates, normals or colours there are when its object ends (at an `o` or `g`
/// line, or the end of the file), or the first empty `f`. `None` where the error is of
/// another kind, or where an object that `usemtl` ended (which this does not follow)
/// holds the face.
fn rejected_line(text: &str, error: tobj::LoadError) -> Option<usize> {
    use tobj::LoadError as E;
    let float = |w: &str| w.parse::<f32>().is_ok();
    let floats = |words: &mut std::str::SplitWhitespace<'_>, n: usize| {
        words.take(n).filter(|w| float(w)).count() == n
    };
    // How many `v`, `vt`, `vn` and colour components there are so far.
    let (mut pos, mut tex, mut norm, mut colors) = (0usize, 0usize, 0usize, 0usize);
    // The object's faces of three corners or more: the line and largest 0-based index of
    // each kind (`None` for an empty face); and whether it has any face at all.
    let mut faces: Vec<(usize, Option<[Option<usize>; 3]>)> = Vec::new();
    let mut any_face = false;
    let out_of_bounds = [
        E::FaceVertexOutOfBounds,
        E::FaceTexCoordOutOfBounds,
        E::FaceNormalOutOfBounds,
        E::FaceColorOutOfBounds,
        E::InvalidPolygon,
    ];
    let object_end = |faces: &[(usize, Option<[Option<usize>; 3]>)], counts: [usize; 4]| {
        let [pos, tex, norm, colors] = counts;
        faces.iter().find_map(|&(line, largest)| {
            let bad = match largest {
                None => true,
                Some([v, t, n]) => {
                    let v = v.unwrap_or(usize::MAX);
                    v >= pos
                        || t.is_some_and(|t| tex > 0 && t >= tex)
                        || n.is_some_and(|n| norm > 0 && n >= norm)
                        || (colors > 0 && v.saturating_mul(3).saturating_add(2) >= colors)
                }
            };
            bad.then_some(line)
        })
    };
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let rejected = match words.next() {
            Some("v") => {
                if !floats(&mut words, 3) {
                    Some(E::PositionParseError)
                } else {
                    pos += 1;
                    match (words.next(), words.next(), words.next(), words.next()) {
                        (None, ..) => None,
                        (Some(w), None, ..) => match w.parse::<f32>() {
                            Err(_) => Some(E::PositionParseError),
                            Ok(0.0) => Some(E::ScalingByZeroError),
                            Ok(_) => None,
                        },
                        (Some(_), Some(_), None, _) | (.., Some(_)) => Some(E::ColorParseError),
                        (Some(r), Some(g), Some(b), None) => {
                            colors += [r, g, b].iter().take_while(|c| float(c)).count();
                            None
                        }
                    }
                }
            }
            Some("vt") => {
                tex += 1;
                (!floats(&mut words, 2)).then_some(E::TexcoordParseError)
            }
            Some("vn") => {
                norm += 1;
                (!floats(&mut words, 3)).then_some(E::NormalParseError)
            }
            Some("f" | "l") => {
                let counts = [pos, tex, norm];
                let mut largest = [None::<usize>; 3];
                let mut corners = 0;
                let mut parsed = true;
                for word in words {
                    corners += 1;
                    if word.starts_with('/') {
                        // No vertex: out of bounds whatever there is.
                        largest[0] = Some(usize::MAX);
                    }
                    for (k, part) in word.split('/').enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        match (part.parse::<isize>(), largest.get_mut(k)) {
                            (Ok(i), Some(l)) => {
                                let i = if i < 0 {
                                    (counts[k] as isize).wrapping_add(i) as usize
                                } else {
                                    i.wrapping_sub(1) as usize
                                };
                                *l = Some(l.map_or(i, |l: usize| l.max(i)));
                            }
                            _ => parsed = false,
                        }
                    }
                }
                any_face = true;
                match corners {
                    _ if !parsed => Some(E::FaceParseError),
                    0 => {
                        faces.push((n + 1, None));
                        None
                    }
                    // Points and lines, which the reader ignores.
                    1 | 2 => None,
                    _ => {
                        faces.push((n + 1, Some(largest)));
                        None
                    }
                }
            }
            Some("o" | "g") if any_face => {
                if let Some(line) = object_end(&faces, [pos, tex, norm, colors]) {
                    return out_of_bounds.contains(&error).then_some(line);
                }
                faces.clear();
                any_face = false;
                None
            }
            Some("usemtl") => line
                .split_once(' ')
                .unwrap_or_default()
                .1
                .trim()
                .is_empty()
                .then_some(E::MaterialParseError),
            _ => None,
        };
        if let Some(kind) = rejected {
            return (kind == error).then_some(n + 1);
        }
    }
    object_end(&faces, [pos, tex, norm, colors]).filter(|_| out_of_bounds.contains(&error))
}

/// A name that fits on an `o` or `usemtl` line: whitespace and control characters
/// become `_`, and an empty name becomes `fallback`.
fn line_name(name: &str, fallback: &str) -> String {
    let clean: String = name
        .trim()
        .chars()
        .map(|c| {
            if c.is_control() || c.is_whitespace() {
                '_'
            } else {
                c
            }
        })
        .collect();
    if clean.is_empty() {
        fallback.to_owned()
    } else {
        clean
    }
}

/// `name` as a part of a file name: ASCII letters, digits, `-`, `_` and `.` kept, anything
/// else (path separators, spaces) made `_`, so that no name leaves the OBJ's folder.
fn file_part(name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean.is_empty() || clean.chars().all(|c| c == '.') {
        "pieces".to_owned()
    } else {
        clean
    }
}

/// Writes `pieces` to `path` as OBJ: one `o name` block per piece with its `v`, then
/// `vt` and `vn` if the piece has UVs or normals, and its faces with 1-based indices
/// global to the file, preceded by `usemtl <name>` (the name of `scene.material(k)`)
/// wherever the material changes.
///
/// Beside it, `<stem>.mtl` (named by a `mtllib` line) gives each material used its base
/// colour (`Kd`, and `d` for alpha), and a base colour texture (`map_Kd`) written as
/// `<stem>_<material>.png` or `.jpg`, as [`read_obj`] reads them back.
///
/// Missing parent folders are created. Each file is written to a temporary file beside
/// it, flushed to disk and renamed over it, so a reader never sees half a file (the
/// `.mtl` and textures first, the OBJ last).
pub fn write_obj(path: &Path, pieces: &[(String, &Mesh)], scene: &Scene) -> Result<(), WriteError> {
    let names: Vec<String> = (0..=scene.materials.len())
        .map(|k| {
            let index = if k == scene.materials.len() {
                INSIDE_MATERIAL
            } else {
                k as u32
            };
            line_name(&scene.material(index).name, &format!("material_{k}"))
        })
        .collect();
    let material_name = |m: u32| {
        if m == INSIDE_MATERIAL {
            names[scene.materials.len()].clone()
        } else {
            names
                .get(m as usize)
                .cloned()
                .unwrap_or_else(|| format!("outer_{m}"))
        }
    };
    // The materials the pieces use, in order of first use.
    let mut used: Vec<u32> = Vec::new();
    for (_, mesh) in pieces {
        for &m in mesh.materials() {
            if !used.contains(&m) {
                used.push(m);
            }
        }
    }
    let stem = path
        .file_stem()
        .map_or_else(|| "pieces".to_owned(), |s| file_part(&s.to_string_lossy()));
    let mtl_name = format!("{stem}.mtl");
    let mtl_path = path.with_file_name(&mtl_name);
    let mut mtl = String::from("# written by shardkit\n");
    for &m in &used {
        let name = material_name(m);
        let material = scene.material(m);
        let [r, g, b, a] = material.base_color;
        mtl += &format!("newmtl {name}\nKd {r} {g} {b}\nd {a}\n");
        if let Some(t) = &material.base_color_texture {
            let ext = if t.mime_type == "image/jpeg" {
                "jpg"
            } else {
                "png"
            };
            let file = format!("{stem}_{}.{ext}", file_part(&name));
            mtl += &format!("map_Kd {file}\n");
            write_atomic(&path.with_file_name(&file), |w| w.write_all(&t.bytes))?;
        }
    }
    write_atomic(&mtl_path, |w| w.write_all(mtl.as_bytes()))?;
    write_atomic(path, |w| {
        writeln!(w, "# written by shardkit: {} piece(s)", pieces.len())?;
        writeln!(w, "mtllib {mtl_name}")?;
        // Next free 1-based index of each kind, global to the file.
        let (mut v0, mut vt0, mut vn0) = (1u64, 1u64, 1u64);
        for (index, (name, mesh)) in pieces.iter().enumerate() {
            writeln!(w, "o {}", line_name(name, &format!("piece_{index}")))?;
            for p in mesh.positions() {
                writeln!(w, "v {} {} {}", p[0], p[1], p[2])?;
            }
            if let Some(uvs) = mesh.uvs() {
                for t in uvs {
                    writeln!(w, "vt {} {}", t[0], t[1])?;
                }
            }
            if let Some(normals) = mesh.normals() {
                for n in normals {
                    writeln!(w, "vn {} {} {}", n[0], n[1], n[2])?;
                }
            }
            let (has_uv, has_n) = (mesh.uvs().is_some(), mesh.normals().is_some());
            let mut current = None;
            for (tri, &material) in mesh.triangles().iter().zip(mesh.materials()) {
                if current != Some(material) {
                    writeln!(w, "usemtl {}", material_name(material))?;
                    current = Some(material);
                }
                w.write_all(b"f")?;
                for &i in tri {
                    let i = i as u64;
                    match (has_uv, has_n) {
                        (true, true) => write!(w, " {}/{}/{}", v0 + i, vt0 + i, vn0 + i)?,
                        (true, false) => write!(w, " {}/{}", v0 + i, vt0 + i)?,
                        (false, true) => write!(w, " {}//{}", v0 + i, vn0 + i)?,
                        (false, false) => write!(w, " {}", v0 + i)?,
                    }
                }
                w.write_all(b"\n")?;
            }
            let n = mesh.vertex_count() as u64;
            v0 += n;
            if has_uv {
                vt0 += n;
            }
            if has_n {
                vn0 += n;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ReadErrorKind;

    fn write(path: &Path, pieces: &[(String, &Mesh)]) -> Result<(), WriteError> {
        let scene = Scene {
            objects: Vec::new(),
            materials: vec![Material::plain("outer_0"), Material::plain("outer_1")],
            inside: None,
        };
        write_obj(path, pieces, &scene)
    }

    fn objects(path: &Path) -> Result<Vec<(String, Mesh)>, ReadError> {
        Ok(read_obj(path)?
            .objects
            .into_iter()
            .map(|o| (o.name, o.mesh))
            .collect())
    }

    /// A fresh, empty directory for one test.
    fn scratch(test: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("shardkit-obj-{}-{test}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("create test dir");
        dir
    }

    /// A closed tetrahedron with a UV seam: vertex 4 shares vertex 0's position.
    fn tetra(with_attributes: bool, materials: Vec<u32>) -> Mesh {
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.5],
            [0.0, 0.0, 0.0],
        ];
        let n = 5;
        Mesh::from_buffers(MeshBuffers {
            positions,
            normals: with_attributes.then(|| vec![[0.0, 0.0, 1.0]; n]),
            uvs: with_attributes
                .then(|| vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 0.25], [0.1, 0.9]]),
            indices: vec![0, 2, 1, 0, 1, 3, 1, 2, 3, 4, 3, 2],
            materials: Some(materials),
        })
        .expect("valid test mesh")
    }

    /// The position, UV and normal at every triangle corner, in order.
    #[allow(clippy::type_complexity)]
    fn corners(m: &Mesh) -> Vec<([f32; 3], Option<[f32; 2]>, Option<[f32; 3]>)> {
        m.indices()
            .iter()
            .map(|&i| {
                let i = i as usize;
                (
                    m.positions()[i],
                    m.uvs().map(|t| t[i]),
                    m.normals().map(|n| n[i]),
                )
            })
            .collect()
    }

    #[test]
    fn round_trip_keeps_geometry_attributes_and_names() {
        let dir = scratch("round-trip");
        let path = dir.join("pieces.obj");
        let a = tetra(true, vec![0, 1, INSIDE_MATERIAL, INSIDE_MATERIAL]);
        let b = tetra(false, vec![0; 4])
            .map_positions(|p| [p[0] + 0.1, p[1], p[2] * 3.0])
            .unwrap();
        write(&path, &[("left".into(), &a), ("right\nside".into(), &b)]).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.contains("usemtl outer_1\n") && text.contains("usemtl inside\n"));
        assert!(text.contains("o right_side\n"));
        // The OBJ and its .mtl, no temporary left behind.
        assert!(text.contains("mtllib pieces.mtl\n"));
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 2);

        let read = objects(&path).unwrap();
        assert_eq!(read.len(), 2);
        assert_eq!(read[0].0, "left");
        assert_eq!(read[1].0, "right_side");
        let (ra, rb) = (&read[0].1, &read[1].1);
        assert_eq!(ra.triangle_count(), 4);
        assert_eq!(rb.triangle_count(), 4);
        assert!(ra.uvs().is_some() && ra.normals().is_some());
        assert!(rb.uvs().is_none() && rb.normals().is_none());
        assert_eq!(corners(ra), corners(&a));
        assert_eq!(corners(rb), corners(&b));
        assert_eq!(ra.point_count(), 4);

        // Merged: one mesh with the materials of the .mtl file, by name; attributes are
        // dropped (b has none).
        let scene = read_obj(&path).unwrap();
        let names: Vec<&str> = scene.materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["outer_0", "outer_1", "inside"]);
        assert_eq!(scene.materials[2].base_color, Material::inside().base_color);
        let merged = scene.merged().unwrap();
        assert_eq!(merged.triangle_count(), 8);
        assert_eq!(merged.materials(), &[0, 1, 2, 2, 0, 0, 0, 0]);
        assert!(merged.uvs().is_none() && merged.normals().is_none());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn mtl_carries_colours_and_textures_back() {
        let dir = scratch("mtl");
        let path = dir.join("crate pieces.obj");
        let mut png_bytes = Vec::new();
        {
            let mut e = png::Encoder::new(&mut png_bytes, 1, 1);
            e.set_color(png::ColorType::Rgba);
            e.write_header()
                .unwrap()
                .write_image_data(&[200, 100, 50, 255])
                .unwrap();
        }
        let mut wood = Material::plain("wood");
        let mut escape = Material::plain("../../escape");
        escape.base_color_texture = Some(crate::scene::Texture {
            bytes: png_bytes.clone(),
            mime_type: "image/png".into(),
        });
        wood.base_color = [0.5, 0.25, 0.125, 0.75];
        wood.base_color_texture = Some(crate::scene::Texture {
            bytes: png_bytes.clone(),
            mime_type: "image/png".into(),
        });
        let scene = Scene {
            objects: Vec::new(),
            materials: vec![wood, Material::plain("unused"), escape],
            inside: None,
        };
        let a = tetra(true, vec![0, 2, INSIDE_MATERIAL, 0]);
        write_obj(&path, &[("a".into(), &a)], &scene).unwrap();
        let mut files: Vec<String> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        files.sort();
        // A material name never leads a texture out of the folder.
        assert_eq!(
            files,
            [
                "crate pieces.obj",
                "crate_pieces.mtl",
                "crate_pieces_.._.._escape.png",
                "crate_pieces_wood.png"
            ]
        );
        let mtl = fs::read_to_string(dir.join("crate_pieces.mtl")).unwrap();
        assert!(!mtl.contains("unused"), "only the materials used: {mtl}");
        let back = read_obj(&path).unwrap();
        let wood = back.materials.iter().find(|m| m.name == "wood").unwrap();
        assert_eq!(wood.base_color, [0.5, 0.25, 0.125, 0.75]);
        assert_eq!(wood.base_color_texture.as_ref().unwrap().bytes, png_bytes);
        let inside = back.materials.iter().find(|m| m.name == "inside").unwrap();
        assert_eq!(inside.base_color, Material::inside().base_color);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn round_trip_is_exact_for_awkward_floats() {
        let dir = scratch("floats");
        let path = dir.join("f.obj");
        let m = tetra(true, vec![0; 4])
            .map_positions(|p| [p[0] * 1e-7 + 0.1, p[1] * 3.0e7 - 1.0 / 3.0, -p[2] * 1.1])
            .unwrap();
        write(&path, &[("x".into(), &m)]).unwrap();
        let back = objects(&path).unwrap();
        assert_eq!(corners(&back[0].1), corners(&m));
        // Writing again replaces the file.
        write(&path, &[("y".into(), &m)]).unwrap();
        assert_eq!(objects(&path).unwrap()[0].0, "y");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn usemtl_with_an_mtl_file_splits_into_materials() {
        let dir = scratch("mtl");
        fs::write(
            dir.join("m.mtl"),
            "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n",
        )
        .unwrap();
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\no thing\n\
                   usemtl red\nf 1 3 2\nf 1 2 4\nusemtl blue\nf 2 3 4\nf 1 4 3\n";
        let path = dir.join("thing.obj");
        fs::write(&path, obj).unwrap();
        let read = objects(&path).unwrap();
        assert_eq!(read.len(), 1);
        assert_eq!(read[0].0, "thing");
        assert_eq!(read[0].1.materials(), &[0, 0, 1, 1]);
        let scene = read_obj(&path).unwrap();
        assert_eq!(scene.materials[0].base_color, [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(scene.merged().unwrap().materials(), &[0, 0, 1, 1]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn quads_and_partial_attributes() {
        let dir = scratch("quads");
        // A quad (triangulated), and a vt on only some corners: UVs are dropped.
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n\
                   f 1/1/1 2//1 3//1 4//1\n";
        let path = dir.join("q.obj");
        fs::write(&path, obj).unwrap();
        let read = objects(&path).unwrap();
        let m = &read[0].1;
        assert_eq!(m.triangle_count(), 2);
        assert!(m.uvs().is_none());
        assert!(m.normals().is_some());
        assert_eq!(read[0].0, "unnamed_object");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn malformed_files_are_errors_not_panics() {
        let dir = scratch("malformed");
        let cases: &[(&str, &[u8], &str)] = &[
            (
                "bad-index.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n",
                "line 4: face refers to vertex 99, but there are only 3",
            ),
            (
                "zero-index.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
                "line 4: face index 0",
            ),
            ("garbage.obj", b"v banana 1 2\nf 1 2 3\n", "position parse"),
            (
                "bad-face.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n",
                "face parse",
            ),
            (
                "binary.obj",
                b"v 0 0 0\n\xff\xfe\x00\x01garbage\n\x80\n",
                "line 2: not UTF-8",
            ),
            (
                "bad-relative.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-100 2/-100 3/-100\n",
                "line 5: face refers to texture coordinate -100, but there are only 1 before it",
            ),
            // Made tobj 4.0.5 index out of bounds (3 · index wraps to 2^64 - 2) in release.
            (
                "wrapping-normal.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//-6148914691236517207 2//1 3//1\n",
                "normal -6148914691236517207",
            ),
            (
                "huge-normal.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//6148914691236517206 2//1 3//1\n",
                "normal 6148914691236517206, but there are only 1",
            ),
            (
                "bad-vt.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/2 2/1 3/1\n",
                "texture coordinate 2",
            ),
            (
                "nan.obj",
                b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                "vertex 0 has a NaN",
            ),
            ("no-faces.obj", b"v 0 0 0\nv 1 0 0\nl 1 2\n", "no faces"),
            ("empty.obj", b"", "no faces"),
        ];
        for (name, bytes, expect) in cases {
            let path = dir.join(name);
            fs::write(&path, bytes).unwrap();
            let err = objects(&path).expect_err(name);
            let msg = err.to_string();
            assert!(msg.contains(name), "{name}: {msg}");
            assert!(msg.contains(expect), "{name}: {msg}");
        }
        let missing = objects(&dir.join("missing.obj")).unwrap_err();
        assert!(
            matches!(missing.kind(), ReadErrorKind::Open(_)),
            "{missing}"
        );
        assert!(missing.to_string().contains("missing.obj"));
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn write_errors_leave_nothing_behind() {
        let dir = scratch("write-error");
        let m = tetra(false, vec![0; 4]);
        // A parent that is a file cannot be created as a directory.
        fs::write(dir.join("file"), "x").unwrap();
        let path = dir.join("file").join("out.obj");
        assert!(write(&path, &[("a".into(), &m)]).is_err());
        assert!(write(Path::new("/"), &[("a".into(), &m)]).is_err());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }
}
