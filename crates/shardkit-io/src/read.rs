//! Choosing a reader or writer by file name (and, for reading, by the first bytes).

use crate::error::{ReadError, ReadErrorKind, WriteError, WriteErrorKind};
use crate::gltf_write::{write_gltf, Group, WriteStats};
use crate::scene::Scene;
use std::io::Read as _;
use std::path::Path;

/// The file formats this crate reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ (with `.mtl` materials).
    Obj,
    /// glTF 2.0 JSON.
    Gltf,
    /// Binary glTF 2.0.
    Glb,
    /// Stanford PLY, ASCII or binary.
    Ply,
}

/// The extensions of the formats read, lower case.
pub const INPUT_EXTENSIONS: [&str; 4] = ["obj", "gltf", "glb", "ply"];

impl Format {
    /// The format that `path`'s extension names (any case).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_string_lossy().to_ascii_lowercase();
        Some(match ext.as_str() {
            "obj" => Format::Obj,
            "gltf" => Format::Gltf,
            "glb" => Format::Glb,
            "ply" => Format::Ply,
            _ => return None,
        })
    }

    /// The format that `path`'s first bytes show, for a file without a known extension.
    fn sniff(path: &Path) -> Result<Option<Format>, ReadError> {
        let mut head = [0u8; 4];
        let mut f =
            std::fs::File::open(path).map_err(|e| ReadError::new(path, ReadErrorKind::Open(e)))?;
        let n = f
            .read(&mut head)
            .map_err(|e| ReadError::new(path, ReadErrorKind::Open(e)))?;
        let head = &head[..n];
        Ok(if head.starts_with(b"glTF") {
            Some(Format::Glb)
        } else if head.starts_with(b"ply") {
            Some(Format::Ply)
        } else if head.first() == Some(&b'{') {
            Some(Format::Gltf)
        } else {
            None
        })
    }
}

/// Reads any supported file as a scene, by extension, else by its first bytes.
pub fn read_scene(path: &Path) -> Result<Scene, ReadError> {
    let format = match Format::from_path(path) {
        Some(f) => f,
        None => Format::sniff(path)?
            .ok_or_else(|| ReadError::new(path, ReadErrorKind::UnknownFormat))?,
    };
    match format {
        Format::Obj => crate::obj::read_obj(path),
        Format::Gltf | Format::Glb => crate::gltf_read::read_gltf(path),
        Format::Ply => crate::ply::read_ply(path),
    }
}

/// Writes pieces by `path`'s extension: `.glb` or `.gltf` ([`write_gltf`]), or `.obj`
/// (every piece an `o` block; groups, extras and colliders are not kept).
pub fn write_pieces(
    path: &Path,
    groups: &[Group],
    scene: &Scene,
) -> Result<WriteStats, WriteError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("glb" | "gltf") => write_gltf(path, groups, scene),
        Some("obj") => {
            let pieces: Vec<(String, &shardkit::Mesh)> = groups
                .iter()
                .flat_map(|g| g.pieces.iter().map(|p| (p.name.clone(), p.mesh)))
                .collect();
            if pieces.is_empty() {
                return Err(WriteError::new(path, WriteErrorKind::Empty));
            }
            crate::obj::write_obj(path, &pieces, scene)?;
            Ok(WriteStats {
                bytes: std::fs::metadata(path).map(|m| m.len()).unwrap_or(0),
                nodes: pieces.len(),
                triangles: pieces.iter().map(|(_, m)| m.triangle_count()).sum(),
            })
        }
        _ => Err(WriteError::new(path, WriteErrorKind::UnknownFormat)),
    }
}
