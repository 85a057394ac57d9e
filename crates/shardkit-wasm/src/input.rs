//! Flat typed-array contents into the core's [`MeshBuffers`].

use crate::error::{BindError, ErrorKind};
use shardkit::{Mesh, MeshBuffers};

/// Groups a flat buffer into items of `N` floats.
fn items<const N: usize>(name: &str, flat: &[f32]) -> Result<Vec<[f32; N]>, BindError> {
    if flat.len() % N != 0 {
        return Err(BindError::new(
            ErrorKind::Mesh,
            format!("{name} holds {} numbers, not a multiple of {N}", flat.len()),
        ));
    }
    Ok(flat
        .chunks_exact(N)
        .map(|c| std::array::from_fn(|k| c[k]))
        .collect())
}

/// A mesh from flat buffers: 3 floats per position and normal, 2 per UV, 3 indices per
/// triangle and one material per triangle. Checked by [`Mesh::from_buffers`] (NaN,
/// indices out of range, lengths).
///
/// # Errors
/// [`ErrorKind::Mesh`]: a length that is not a multiple of its item size, or any
/// [`shardkit::MeshError`].
pub fn mesh(
    positions: &[f32],
    normals: Option<&[f32]>,
    uvs: Option<&[f32]>,
    indices: &[u32],
    materials: Option<&[u32]>,
) -> Result<Mesh, BindError> {
    let buffers = MeshBuffers {
        positions: items::<3>("positions", positions)?,
        normals: normals.map(|n| items::<3>("normals", n)).transpose()?,
        uvs: uvs.map(|t| items::<2>("uvs", t)).transpose()?,
        indices: indices.to_vec(),
        materials: materials.map(<[u32]>::to_vec),
    };
    Ok(Mesh::from_buffers(buffers)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA: [f32; 12] = [0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1.];
    const TETRA_INDICES: [u32; 12] = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];

    #[test]
    fn a_tetrahedron_is_read() {
        let m = mesh(&TETRA, None, None, &TETRA_INDICES, None).unwrap();
        assert_eq!((m.vertex_count(), m.triangle_count()), (4, 4));
        shardkit::check_closed(&m).unwrap();
    }

    #[test]
    fn bad_buffers_are_mesh_errors_with_the_core_message() {
        let e = mesh(&TETRA[..11], None, None, &TETRA_INDICES, None).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Mesh);
        assert_eq!(e.message, "positions holds 11 numbers, not a multiple of 3");
        let e = mesh(&TETRA, None, Some(&[0.0; 7]), &TETRA_INDICES, None).unwrap_err();
        assert_eq!(e.message, "uvs holds 7 numbers, not a multiple of 2");
        let mut far = TETRA_INDICES;
        far[4] = 9;
        let e = mesh(&TETRA, None, None, &far, None).unwrap_err();
        assert_eq!(
            e.message,
            shardkit::MeshError::IndexOutOfRange {
                triangle: 1,
                index: 9,
                vertex_count: 4
            }
            .to_string()
        );
        let mut nan = TETRA;
        nan[7] = f32::NAN;
        let e = mesh(&nan, None, None, &TETRA_INDICES, None).unwrap_err();
        assert_eq!(e.message, "vertex 2 has a NaN or infinite coordinate");
        let e = mesh(&TETRA, None, None, &TETRA_INDICES[..10], None).unwrap_err();
        assert_eq!(e.message, "index count 10 is not a multiple of 3");
        let e = mesh(&[], None, None, &[], None).unwrap_err();
        assert_eq!(e.message, "the mesh has no triangles");
        let e = mesh(&TETRA, None, None, &TETRA_INDICES, Some(&[0, 0])).unwrap_err();
        assert_eq!(e.message, "materials has 2 entries, expected 4");
    }
}
