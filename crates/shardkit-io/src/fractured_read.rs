//! Pre-fractured structures from glTF: each group node's fragments and the bonds between
//! them, as [`crate::write_gltf`] writes them (and so `shardkit fracture --bonds`).

use crate::bonds_read::parse_bonds;
use crate::error::{ReadError, ReadErrorKind};
use crate::gltf_read::{local_transform, read_document, walk};
use crate::gltf_write::BONDS_KEY;
use shardkit::{Bond, Mesh};
use std::path::Path;

/// The fragments of one group node and the bonds between them.
#[derive(Clone, Debug)]
pub struct Fractured {
    /// The group node's name (`node_<index>` if it has none).
    pub name: String,
    /// Its fragments: its children with a mesh, colliders aside, in node order, each
    /// named as [`crate::read_gltf`] names an object (node name, else mesh name, else
    /// `node_<index>`) and in the group's frame.
    pub pieces: Vec<(String, Mesh)>,
    /// Its bonds (`extras.shardkit_bonds`), by index into `pieces`, with
    /// [`shardkit::WORLD`] for the world; empty where it has none.
    pub bonds: Vec<Bond>,
}

/// Reads every group of a `.gltf` or `.glb` file: each node of the default scene (or the
/// first, or every root node) that has children with triangle meshes, depth first.
///
/// A fragment comes back in its group's frame: its own node's transform applied, the
/// group's and its ancestors' not. [`crate::write_gltf`] puts no transform on a group
/// node and no exploded offset on a piece; it stores each piece's vertices relative to
/// the node's translation (the piece's centroid, rounded to `f32`). So each piece comes
/// back in the frame it was given in (the frame of the bonds' centroids and normals
/// too), with the triangles and materials of
/// [`crate::read_gltf`]'s object, and each coordinate is the written one less the
/// translation, rounded to `f32`, plus the translation, rounded to `f32` again. The
/// material indices are those of [`crate::read_gltf`]'s [`crate::Scene`] of the same file
/// ([`shardkit::INSIDE_MATERIAL`] for the inside faces).
///
/// A file without such a node is an [`ReadErrorKind::Invalid`] error; bonds that do not
/// parse are a [`ReadErrorKind::Bonds`] error that names the group and the bond.
pub fn read_fractured(path: &Path) -> Result<Vec<Fractured>, ReadError> {
    read_document(path, |document, meshes| {
        let mut groups = Vec::new();
        walk(path, document, |node, _| {
            let mut pieces = Vec::new();
            for child in node.children() {
                if let Some(piece) = meshes.node_mesh(path, &child, &local_transform(&child))? {
                    pieces.push(piece);
                }
            }
            if pieces.is_empty() {
                return Ok(());
            }
            let name = node
                .name()
                .map_or_else(|| format!("node_{}", node.index()), str::to_owned);
            let bonds = group_bonds(path, node, &name, &pieces)?;
            groups.push(Fractured {
                name,
                pieces,
                bonds,
            });
            Ok(())
        })?;
        if groups.is_empty() {
            return Err(ReadError::invalid(
                path,
                "scene",
                "no node has children with triangle meshes (no group of fragments)",
            ));
        }
        Ok(groups)
    })
}

/// The bonds in `node`'s `extras`, resolved against `pieces`; none without the key.
fn group_bonds(
    path: &Path,
    node: &gltf::Node,
    name: &str,
    pieces: &[(String, Mesh)],
) -> Result<Vec<Bond>, ReadError> {
    let Some(raw) = node.extras() else {
        return Ok(Vec::new());
    };
    let extras: serde_json::Value = serde_json::from_str(raw.get()).map_err(|e| {
        ReadError::invalid(path, format!("node {} extras", node.index()), e.to_string())
    })?;
    let Some(value) = extras.get(BONDS_KEY) else {
        return Ok(Vec::new());
    };
    let names: Vec<&str> = pieces.iter().map(|(n, _)| n.as_str()).collect();
    parse_bonds(value, &names).map_err(|error| {
        ReadError::new(
            path,
            ReadErrorKind::Bonds {
                group: name.to_owned(),
                error,
            },
        )
    })
}
