//! Wavefront OBJ reading (through `tobj`) and writing for the CLI.
//!
//! Reading triangulates polygons, ignores points and lines, and keeps one render vertex per
//! distinct `v/vt/vn` triple (`tobj`'s `single_index`). Writing puts each piece in its own
//! `o` block with 1-based global indices and names materials `outer_<k>` and `inside`
//! ([`shardkit::INSIDE_MATERIAL`]); it writes a temporary file and renames it into place.

use shardkit::{Mesh, MeshBuffers, MeshError, INSIDE_MATERIAL};
use std::fmt;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// Why an OBJ file could not be read; its `Display` starts with the file's path.
#[derive(Debug)]
pub struct ObjError {
    path: PathBuf,
    kind: ObjErrorKind,
}

/// What was wrong with an OBJ file.
#[derive(Debug)]
pub enum ObjErrorKind {
    /// The file could not be opened or read.
    Open(io::Error),
    /// The file is not UTF-8 text (from this 1-based line on).
    NotText {
        /// The first line that is not valid UTF-8.
        line: usize,
    },
    /// A face refers to a vertex, texture coordinate or normal that does not exist.
    BadIndex {
        /// The 1-based line of the face.
        line: usize,
        /// `"vertex"`, `"texture coordinate"` or `"normal"`.
        what: &'static str,
        /// The index as written (1-based, or negative for relative).
        index: i64,
        /// How many of them there are (before the face, for a relative index).
        count: usize,
    },
    /// `tobj` rejected the file (a parse error, an out-of-range index, unreadable text…).
    Parse(tobj::LoadError),
    /// `tobj` panicked on the file (it can, on some malformed indices, in debug builds).
    ParserPanicked,
    /// The file has no faces with three or more vertices.
    NoTriangles,
    /// An object's data does not make a valid mesh (a NaN coordinate, for example).
    Mesh {
        /// The object's name.
        object: String,
        /// What `shardkit` found wrong.
        error: MeshError,
    },
}

impl ObjError {
    fn new(path: &Path, kind: ObjErrorKind) -> ObjError {
        ObjError {
            path: path.to_path_buf(),
            kind,
        }
    }

    /// What was wrong with it.
    #[cfg(test)]
    pub fn kind(&self) -> &ObjErrorKind {
        &self.kind
    }
}

impl fmt::Display for ObjError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = self.path.display();
        match &self.kind {
            ObjErrorKind::Open(e) => write!(f, "{path}: cannot read: {e}"),
            ObjErrorKind::NotText { line } => {
                write!(f, "{path}: line {line}: not UTF-8 text (not an OBJ file?)")
            }
            ObjErrorKind::BadIndex { line, index: 0, .. } => write!(
                f,
                "{path}: line {line}: face index 0 (OBJ indices start at 1)"
            ),
            ObjErrorKind::BadIndex {
                line,
                what,
                index,
                count,
            } => write!(
                f,
                "{path}: line {line}: face refers to {what} {index}, but there are only {count}{}",
                if *index < 0 { " before it" } else { "" }
            ),
            ObjErrorKind::Parse(e) => write!(f, "{path}: not a valid OBJ file: {e}"),
            ObjErrorKind::ParserPanicked => {
                write!(f, "{path}: not a valid OBJ file: the OBJ parser failed")
            }
            ObjErrorKind::NoTriangles => write!(f, "{path}: no faces (no triangles to read)"),
            ObjErrorKind::Mesh { object, error } => write!(f, "{path}: object {object:?}: {error}"),
        }
    }
}

impl std::error::Error for ObjError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            ObjErrorKind::Open(e) => Some(e),
            ObjErrorKind::Parse(e) => Some(e),
            ObjErrorKind::Mesh { error, .. } => Some(error),
            ObjErrorKind::NotText { .. }
            | ObjErrorKind::BadIndex { .. }
            | ObjErrorKind::ParserPanicked
            | ObjErrorKind::NoTriangles => None,
        }
    }
}

/// Reads `path` as one mesh per object: consecutive `tobj` models with the same name (an
/// `o`/`g` block that `usemtl` split, which `tobj` does only for materials its `.mtl`
/// file defines) form one entry, with material `k` on the triangles of its `k`-th part.
///
/// Objects without faces are skipped; faces before any `o`/`g` line get `tobj`'s name
/// `unnamed_object` (an empty name becomes `object_<n>`). An entry keeps
/// normals (UVs) only if every part of it has a `vn` (`vt`) on every face corner.
pub fn read_obj(path: &Path) -> Result<Vec<(String, Mesh)>, ObjError> {
    let mut runs: Vec<(String, Vec<Mesh>)> = Vec::new();
    for (name, mesh) in load_parts(path)? {
        match runs.last_mut() {
            Some((last, run)) if *last == name => run.push(mesh),
            _ => runs.push((name, vec![mesh])),
        }
    }
    runs.into_iter()
        .map(|(name, run)| match <[Mesh; 1]>::try_from(run) {
            Ok([mesh]) => Ok((name, mesh)),
            Err(run) => match merge(&run) {
                Ok(mesh) => Ok((name, mesh)),
                Err(error) => Err(mesh_error(path, &name, error)),
            },
        })
        .collect()
}

/// Reads `path` as one mesh, with material `k` on the triangles of the `k`-th `tobj`
/// model that has faces (objects, groups and `usemtl` parts, in file order), so that
/// several submeshes stay apart through a cut.
///
/// Normals (UVs) are kept only if every model has a `vn` (`vt`) on every face corner.
pub fn read_obj_merged(path: &Path) -> Result<Mesh, ObjError> {
    let parts: Vec<Mesh> = load_parts(path)?.into_iter().map(|(_, m)| m).collect();
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    merge(&parts).map_err(|error| mesh_error(path, &name, error))
}

fn mesh_error(path: &Path, object: &str, error: MeshError) -> ObjError {
    ObjError::new(
        path,
        ObjErrorKind::Mesh {
            object: object.to_owned(),
            error,
        },
    )
}

/// Every `tobj` model of `path` that has triangles, as a named, validated mesh.
fn load_parts(path: &Path) -> Result<Vec<(String, Mesh)>, ObjError> {
    let bytes = fs::read(path).map_err(|e| ObjError::new(path, ObjErrorKind::Open(e)))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        ObjError::new(path, ObjErrorKind::NotText { line })
    })?;
    check_face_indices(text).map_err(|kind| ObjError::new(path, kind))?;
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
    let models = match loaded {
        Ok(Ok((models, _materials))) => models,
        Ok(Err(e)) => return Err(ObjError::new(path, ObjErrorKind::Parse(e))),
        Err(_) => return Err(ObjError::new(path, ObjErrorKind::ParserPanicked)),
    };
    let mut parts = Vec::new();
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
        let mesh = Mesh::from_buffers(MeshBuffers {
            positions,
            normals,
            uvs,
            indices: m.indices,
            materials: None,
        })
        .map_err(|error| mesh_error(path, &name, error))?;
        parts.push((name, mesh));
    }
    if parts.is_empty() {
        return Err(ObjError::new(path, ObjErrorKind::NoTriangles));
    }
    Ok(parts)
}

/// Checks every face index against the `v`, `vt` and `vn` lines, as `tobj` counts them:
/// relative (negative) indices against those before the face, 1-based ones against the
/// whole file. `tobj` 4.0.5 checks these too, but computes `index * 3` unchecked first, so
/// some huge indices make it overflow or index out of bounds instead of failing cleanly.
///
/// Tokens that are not integers are left for `tobj` to report, and so is everything from
/// the first `v`, `vt` or `vn` line `tobj` cannot parse on (1-based indices are then
/// checked against what came before it).
fn check_face_indices(text: &str) -> Result<(), ObjErrorKind> {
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
                            return Err(ObjErrorKind::BadIndex {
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
            return Err(ObjErrorKind::BadIndex {
                line,
                what: WHAT[k],
                index: index as i64,
                count: count[k],
            });
        }
    }
    Ok(())
}

/// Concatenates `parts` into one mesh, material `k` on part `k`'s triangles, keeping an
/// attribute only if every part has it.
fn merge(parts: &[Mesh]) -> Result<Mesh, MeshError> {
    let keep_normals = parts.iter().all(|m| m.normals().is_some());
    let keep_uvs = parts.iter().all(|m| m.uvs().is_some());
    let mut out = MeshBuffers {
        normals: keep_normals.then(Vec::new),
        uvs: keep_uvs.then(Vec::new),
        materials: Some(Vec::new()),
        ..MeshBuffers::default()
    };
    for (k, m) in parts.iter().enumerate() {
        let base = u32::try_from(out.positions.len()).map_err(|_| MeshError::TooLarge {
            vertices: out.positions.len(),
        })?;
        let material = u32::try_from(k).unwrap_or(u32::MAX - 1);
        out.positions.extend_from_slice(m.positions());
        if let (Some(dst), Some(src)) = (&mut out.normals, m.normals()) {
            dst.extend_from_slice(src);
        }
        if let (Some(dst), Some(src)) = (&mut out.uvs, m.uvs()) {
            dst.extend_from_slice(src);
        }
        for &i in m.indices() {
            let i = base.checked_add(i).ok_or(MeshError::TooLarge {
                vertices: out.positions.len(),
            })?;
            out.indices.push(i);
        }
        if let Some(mats) = &mut out.materials {
            mats.extend(std::iter::repeat_n(material, m.triangle_count()));
        }
    }
    Mesh::from_buffers(out)
}

/// The `usemtl` name of a material: `inside` for [`INSIDE_MATERIAL`], else `outer_<k>`.
pub fn material_name(material: u32) -> String {
    if material == INSIDE_MATERIAL {
        "inside".to_owned()
    } else {
        format!("outer_{material}")
    }
}

/// A name that fits on an `o` line: control characters become `_`, the ends are
/// trimmed, and an empty name becomes `piece_<index>`.
fn object_name(name: &str, index: usize) -> String {
    let clean: String = name
        .chars()
        .map(|c| if c.is_control() { '_' } else { c })
        .collect();
    let clean = clean.trim();
    if clean.is_empty() {
        format!("piece_{index}")
    } else {
        clean.to_owned()
    }
}

/// Writes `pieces` to `path` as OBJ: one `o name` block per piece with its `v`, then `vt`
/// and `vn` if the piece has UVs or normals, and its faces with 1-based indices global to
/// the file, preceded by `usemtl outer_<k>` or `usemtl inside` wherever the material
/// changes. No `.mtl` file is written.
///
/// Missing parent directories are created. The file is written to a temporary file
/// beside `path`, flushed to disk and renamed
/// over `path`, so a reader never sees half a file; on error the temporary is removed.
pub fn write_obj(path: &Path, pieces: &[(String, &Mesh)]) -> io::Result<()> {
    let file_name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{}: not a file path", path.display()),
        )
    })?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir)?;
    }
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = write_to(&tmp, pieces).and_then(|()| fs::rename(&tmp, path));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn write_to(tmp: &Path, pieces: &[(String, &Mesh)]) -> io::Result<()> {
    let file = File::create(tmp)?;
    let mut w = BufWriter::new(file);
    writeln!(w, "# written by shardkit: {} piece(s)", pieces.len())?;
    // Next free 1-based index of each kind, global to the file.
    let (mut v0, mut vt0, mut vn0) = (1u64, 1u64, 1u64);
    for (index, (name, mesh)) in pieces.iter().enumerate() {
        writeln!(w, "o {}", object_name(name, index))?;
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
    let file = w.into_inner().map_err(|e| e.into_error())?;
    file.sync_all()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh, empty directory for one test.
    fn scratch(test: &str) -> PathBuf {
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
        write_obj(&path, &[("left".into(), &a), ("right\nside".into(), &b)]).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.contains("usemtl outer_1\n") && text.contains("usemtl inside\n"));
        assert!(text.contains("o right_side\n"));
        // No temporary left behind.
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);

        let read = read_obj(&path).unwrap();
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

        // Merged: one mesh, material = model index, attributes dropped (b has none).
        let merged = read_obj_merged(&path).unwrap();
        assert_eq!(merged.triangle_count(), 8);
        assert_eq!(merged.materials(), &[0, 0, 0, 0, 1, 1, 1, 1]);
        assert!(merged.uvs().is_none() && merged.normals().is_none());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn round_trip_is_exact_for_awkward_floats() {
        let dir = scratch("floats");
        let path = dir.join("f.obj");
        let m = tetra(true, vec![0; 4])
            .map_positions(|p| [p[0] * 1e-7 + 0.1, p[1] * 3.0e7 - 1.0 / 3.0, -p[2] * 1.1])
            .unwrap();
        write_obj(&path, &[("x".into(), &m)]).unwrap();
        let back = read_obj(&path).unwrap();
        assert_eq!(corners(&back[0].1), corners(&m));
        // Writing again replaces the file.
        write_obj(&path, &[("y".into(), &m)]).unwrap();
        assert_eq!(read_obj(&path).unwrap()[0].0, "y");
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
        let read = read_obj(&path).unwrap();
        assert_eq!(read.len(), 1);
        assert_eq!(read[0].0, "thing");
        assert_eq!(read[0].1.materials(), &[0, 0, 1, 1]);
        assert_eq!(read_obj_merged(&path).unwrap().materials(), &[0, 0, 1, 1]);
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
        let read = read_obj(&path).unwrap();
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
            let err = read_obj(&path).expect_err(name);
            let msg = err.to_string();
            assert!(msg.contains(name), "{name}: {msg}");
            assert!(msg.contains(expect), "{name}: {msg}");
            assert!(read_obj_merged(&path).is_err(), "{name}");
        }
        let missing = read_obj(&dir.join("missing.obj")).unwrap_err();
        assert!(matches!(missing.kind(), ObjErrorKind::Open(_)), "{missing}");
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
        assert!(write_obj(&path, &[("a".into(), &m)]).is_err());
        assert!(write_obj(Path::new("/"), &[("a".into(), &m)]).is_err());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }
}
