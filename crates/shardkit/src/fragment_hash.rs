//! A 64-bit hash of a fracture's output, bit for bit, for determinism goldens.
//!
//! Two runs agree on [`fragments_hash`] exactly when they made the same fragments: the
//! same lineage, the same vertices (positions, normals and UVs to the bit), the same
//! triangles and materials, and the same mass properties. The golden tests compare it
//! between native x86-64 and wasm32, and between serial and parallel runs.
//!
//! The hash is FNV-1a with 64 bits (G. Fowler, L. C. Noll, K.-P. Vo; offset basis
//! `0xcbf29ce484222325`, prime `0x100000001b3`; see draft-eastlake-fnv) over the byte
//! stream below, every number little-endian, every float as its IEEE 754 bits:
//!
//! ```text
//! u32 fragment count
//! for each fragment, in order:
//!     u64 id, u64 parent, u32 depth
//!     u32 vertex count V, u32 triangle count T
//!     u32 flags: 1 if it has normals, + 2 if it has UVs
//!     V × 3 f32  positions
//!     V × 3 f32  normals   (only if flag 1)
//!     V × 2 f32  UVs       (only if flag 2)
//!     T × (u32 material, u32 a, u32 b, u32 c): the triangles ordered by material,
//!         ascending, and stably (in mesh order within one material)
//!     f64 volume, 3 × f64 centroid, 9 × f64 inertia (row-major)
//! ```
//!
//! The triangle order is the one in which the npm package hands out each fragment's
//! index buffer (one draw group per material), so that JavaScript can recompute the hash
//! from `fracture()`'s geometries (`web/shardkit/test/fragments-hash.mjs`) without a
//! binding of its own.

use crate::fragment::Fragment;

/// FNV-1a, 64 bits.
struct Fnv1a64(u64);

impl Fnv1a64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(Self::PRIME);
        }
    }

    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }

    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }

    fn f32s(&mut self, v: &[f32]) {
        for x in v {
            self.u32(x.to_bits());
        }
    }

    fn f64s(&mut self, v: &[f64]) {
        for x in v {
            self.u64(x.to_bits());
        }
    }
}

/// The FNV-1a/64 hash of `fragments` over the byte layout in this module's
/// documentation. Equal hashes mean equal fragments (up to a 2⁻⁶⁴ chance).
pub fn fragments_hash(fragments: &[Fragment]) -> u64 {
    let mut h = Fnv1a64(Fnv1a64::OFFSET);
    h.u32(fragments.len() as u32);
    for f in fragments {
        let mesh = f.mesh();
        h.u64(f.id);
        h.u64(f.parent);
        h.u32(f.depth);
        h.u32(mesh.vertex_count() as u32);
        h.u32(mesh.triangle_count() as u32);
        let flags = mesh.normals().is_some() as u32 | (mesh.uvs().is_some() as u32) << 1;
        h.u32(flags);
        h.f32s(mesh.positions().as_flattened());
        if let Some(n) = mesh.normals() {
            h.f32s(n.as_flattened());
        }
        if let Some(t) = mesh.uvs() {
            h.f32s(t.as_flattened());
        }
        let materials = mesh.materials();
        let mut order: Vec<usize> = (0..mesh.triangle_count()).collect();
        order.sort_by_key(|&t| materials[t]); // stable
        for t in order {
            h.u32(materials[t]);
            for v in mesh.triangles()[t] {
                h.u32(v);
            }
        }
        h.f64s(&[f.mass.volume]);
        h.f64s(&f.mass.centroid);
        h.f64s(f.mass.inertia.as_flattened());
    }
    h.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_reference_values() {
        // From the FNV reference test suite (draft-eastlake-fnv, section 8.3).
        let hash = |s: &[u8]| {
            let mut h = Fnv1a64(Fnv1a64::OFFSET);
            h.bytes(s);
            h.0
        };
        assert_eq!(hash(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(hash(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(hash(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn the_hash_sees_every_part() {
        let solid = crate::Solid::new(crate::builtin::cube(1.0)).unwrap();
        let frags = crate::fracture_planar(
            &solid,
            &crate::PlanarOptions {
                pieces: 3,
                seed: 1,
                parallel: false,
                ..Default::default()
            },
        )
        .unwrap();
        let h = fragments_hash(&frags);
        assert_eq!(h, fragments_hash(&frags.clone()));
        assert_ne!(h, fragments_hash(&frags[1..]));
        let mut other = frags.clone();
        other[0].id ^= 1;
        assert_ne!(h, fragments_hash(&other));
        let mut other = frags.clone();
        other[0].mass.inertia[2][1] += 1e-12;
        assert_ne!(h, fragments_hash(&other));
        let mut other = frags.clone();
        other.swap(0, 1);
        assert_ne!(h, fragments_hash(&other));
        let moved = frags[0]
            .mesh()
            .map_positions(|p| [p[0] + 0.25, p[1], p[2]])
            .unwrap();
        let mut other = frags.clone();
        other[0].solid = crate::Solid::new(moved).unwrap();
        assert_ne!(h, fragments_hash(&other));
    }
}
