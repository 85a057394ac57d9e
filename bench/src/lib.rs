//! What the benchmark runners share.

pub mod stress;

use shardkit::{Mesh, MeshBuffers};
use std::path::Path;

/// Every object of an OBJ file as one mesh (positions and triangles; tobj's
/// `single_index`, so split vertices stay split and the core rebuilds point identity).
///
/// # Errors
/// The file's path and what tobj or the core rejected.
pub fn load_obj(path: &Path) -> Result<Mesh, String> {
    let (models, _) = tobj::load_obj(
        path,
        &tobj::LoadOptions {
            single_index: true,
            triangulate: true,
            ..Default::default()
        },
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    let mut b = MeshBuffers::default();
    for m in &models {
        let base = b.positions.len() as u32;
        b.positions
            .extend(m.mesh.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        b.indices.extend(m.mesh.indices.iter().map(|i| i + base));
    }
    Mesh::from_buffers(b).map_err(|e| format!("{}: {e}", path.display()))
}
