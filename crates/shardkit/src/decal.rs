//! Damage decals: a textured quad projected onto a mesh and clipped to its surface.
//!
//! Thesis 1 ("damage textures"): a bullet hole or crack is an extra texture drawn over
//! part of an object. The classic way to place one on an arbitrary mesh is the *decal
//! box* of E. Lengyel, "Applying Decals to Arbitrary Surfaces", Game Programming Gems 2
//! (2001), §4.8: take the triangles that face the projection direction and lie in an
//! oriented box at the impact point, clip them to the box's six planes (Sutherland and
//! Hodgman, "Reentrant Polygon Clipping", CACM 1974), and give each clipped vertex UVs
//! from its position across the box. Which side of a box plane a vertex lies on is
//! decided exactly (by [`Plane::side`]); only the new vertices' positions are rounded.

use crate::math;
use crate::mesh::Mesh;
use crate::plane::{clip_polygon, cross, dot, scale, sub, Plane};
use std::fmt;

/// Where and how a decal is placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecalOptions {
    /// The impact point, on or near the surface.
    pub center: [f64; 3],
    /// The direction the decal faces: out of the surface (the decal is projected along
    /// its negation). It need not be unit length.
    pub normal: [f64; 3],
    /// Width and height of the quad, along its tangent and bitangent.
    pub size: [f64; 2],
    /// Depth of the box along the normal, centred on `center`: surface farther than
    /// half of it in front of or behind the point is not decorated.
    pub depth: f64,
    /// Turn of the quad about the normal, in radians.
    pub rotation: f64,
    /// Triangles whose normal is farther than this angle (radians) from `normal` are
    /// skipped, so a decal does not smear over sides it would stretch across.
    pub max_angle: f64,
    /// How far the decal's vertices are lifted along their face's normal, against depth
    /// fighting with the surface beneath.
    pub offset: f64,
}

impl Default for DecalOptions {
    fn default() -> Self {
        DecalOptions {
            center: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            size: [0.2, 0.2],
            depth: 0.2,
            rotation: 0.0,
            max_angle: 80f64.to_radians(),
            offset: 1e-3,
        }
    }
}

/// The decal's own mesh: an open surface lying on the decorated one, with UVs in
/// `[0, 1]²` across the quad.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Decal {
    /// Vertex positions (lifted by the offset).
    pub positions: Vec<[f32; 3]>,
    /// Vertex normals: those of the faces they lie on.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates across the quad: `(0, 0)` at its first corner.
    pub uvs: Vec<[f32; 2]>,
    /// Triangles, three indices each, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl Decal {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Whether the decal hit no surface.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }
}

/// Why a decal could not be placed.
#[derive(Clone, Debug, PartialEq)]
pub enum DecalError {
    /// A coordinate or size is NaN or infinite.
    NonFinite,
    /// The normal is zero, or a size or the depth is not positive.
    Degenerate,
}

impl fmt::Display for DecalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DecalError::NonFinite => write!(f, "the decal has a NaN or infinite option"),
            DecalError::Degenerate => write!(
                f,
                "the decal's normal is zero, or its size or depth is not positive"
            ),
        }
    }
}

impl std::error::Error for DecalError {}

/// `a` scaled to unit length; `None` when it is zero (or too small to divide by).
fn normalize(a: [f64; 3]) -> Option<[f64; 3]> {
    let l = dot(a, a).sqrt();
    (l > 1e-300 && l.is_finite()).then(|| scale(a, 1.0 / l))
}

/// The decal that `options` places on `mesh`: possibly empty, when no facing surface
/// lies within the box.
///
/// # Errors
/// [`DecalError`] for a non-finite option, a zero normal, or a size or depth that is not
/// positive.
pub fn project_decal(mesh: &Mesh, options: &DecalOptions) -> Result<Decal, DecalError> {
    let o = options;
    let finite = o
        .center
        .iter()
        .chain(&o.normal)
        .chain(&o.size)
        .all(|v| v.is_finite())
        && [o.depth, o.rotation, o.max_angle, o.offset]
            .iter()
            .all(|v| v.is_finite());
    if !finite {
        return Err(DecalError::NonFinite);
    }
    let n = normalize(o.normal).ok_or(DecalError::Degenerate)?;
    if !(o.size[0] > 0.0 && o.size[1] > 0.0 && o.depth > 0.0) {
        return Err(DecalError::Degenerate);
    }
    // The quad's axes: any tangent, turned by the rotation about the normal.
    let seed = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let t0 = normalize(cross(seed, n)).ok_or(DecalError::Degenerate)?;
    let b0 = cross(n, t0);
    let (s, c) = math::sin_cos(o.rotation);
    let t = [0, 1, 2].map(|k| c * t0[k] + s * b0[k]);
    let b = cross(n, t);
    let half = [o.size[0] * 0.5, o.size[1] * 0.5, o.depth * 0.5];
    // The six box planes, each facing into the box: a vertex is kept where it is on or
    // above all of them.
    let at = |axis: [f64; 3], d: f64| [0, 1, 2].map(|k| o.center[k] + axis[k] * d);
    let mut planes = Vec::with_capacity(6);
    for (axis, h) in [(t, half[0]), (b, half[1]), (n, half[2])] {
        planes.push(Plane::new(at(axis, -h), axis).map_err(|_| DecalError::Degenerate)?);
        planes
            .push(Plane::new(at(axis, h), scale(axis, -1.0)).map_err(|_| DecalError::Degenerate)?);
    }
    let cos_max = math::cos(o.max_angle);
    let reach = (half[0] * half[0] + half[1] * half[1] + half[2] * half[2]).sqrt();
    let mut decal = Decal::default();
    let mut poly: Vec<[f64; 3]> = Vec::with_capacity(12);
    let mut next: Vec<[f64; 3]> = Vec::with_capacity(12);
    for tri in mesh.triangles() {
        let q = tri.map(|v| mesh.positions()[v as usize].map(f64::from));
        // Outside the box's bounding sphere: no part of it can be kept.
        let lo = [0, 1, 2].map(|k| q[0][k].min(q[1][k]).min(q[2][k]));
        let hi = [0, 1, 2].map(|k| q[0][k].max(q[1][k]).max(q[2][k]));
        let gap: f64 = (0..3)
            .map(|k| {
                let d = (lo[k] - o.center[k]).max(o.center[k] - hi[k]).max(0.0);
                d * d
            })
            .sum();
        if gap > reach * reach {
            continue;
        }
        let Some(f) = normalize(cross(sub(q[1], q[0]), sub(q[2], q[0]))) else {
            continue;
        };
        if dot(f, n) < cos_max {
            continue;
        }
        poly.clear();
        poly.extend_from_slice(&q);
        for plane in &planes {
            clip_polygon(&poly, plane, &mut next);
            std::mem::swap(&mut poly, &mut next);
            if poly.len() < 3 {
                break;
            }
        }
        if poly.len() < 3 {
            continue;
        }
        let base = decal.positions.len() as u32;
        let lift = scale(f, o.offset);
        for v in &poly {
            let d = sub(*v, o.center);
            let p = [0, 1, 2].map(|k| v[k] + lift[k]);
            decal.positions.push(p.map(|x| x as f32));
            decal.normals.push(f.map(|x| x as f32));
            decal.uvs.push([
                (dot(d, t) / o.size[0] + 0.5) as f32,
                (dot(d, b) / o.size[1] + 0.5) as f32,
            ]);
        }
        // A clipped triangle is convex: a fan covers it.
        for i in 1..poly.len() as u32 - 1 {
            decal.indices.extend([base, base + i, base + i + 1]);
        }
    }
    Ok(decal)
}

/// One Sutherland–Hodgman pass: the part of the convex polygon `poly` on or above
/// `plane`, into `out`.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin;

    fn area(d: &Decal) -> f64 {
        d.indices
            .chunks(3)
            .map(|t| {
                let p = [0, 1, 2].map(|i| d.positions[t[i] as usize].map(f64::from));
                let c = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                dot(c, c).sqrt() * 0.5
            })
            .sum()
    }

    #[test]
    fn decal_on_a_flat_face_is_the_whole_quad() {
        // The unit cube's +z face is at z = 0.5 (builtin cube is centred, side 1).
        let cube = builtin::cube(1.0);
        let options = DecalOptions {
            center: [0.1, -0.05, 0.5],
            normal: [0.0, 0.0, 1.0],
            size: [0.3, 0.2],
            depth: 0.1,
            rotation: 0.4,
            offset: 0.0,
            ..Default::default()
        };
        let d = project_decal(&cube, &options).unwrap();
        assert!((area(&d) - 0.06).abs() < 1e-6, "area {}", area(&d));
        for (uv, p) in d.uvs.iter().zip(&d.positions) {
            assert!(uv.iter().all(|&c| (-1e-6..=1.0 + 1e-6).contains(&c)));
            assert!((p[2] - 0.5).abs() < 1e-6);
        }
        for nrm in &d.normals {
            assert_eq!(*nrm, [0.0, 0.0, 1.0]);
        }
    }

    #[test]
    fn decal_over_an_edge_skips_the_side_it_would_stretch_over() {
        let cube = builtin::cube(1.0);
        // Centred on the top edge between +z and +y faces, facing +z.
        let options = DecalOptions {
            center: [0.0, 0.5, 0.5],
            normal: [0.0, 0.0, 1.0],
            size: [0.2, 0.2],
            depth: 0.4,
            offset: 0.0,
            ..Default::default()
        };
        let d = project_decal(&cube, &options).unwrap();
        // Only the half of the quad on the +z face: the +y face is at 90°.
        assert!((area(&d) - 0.02).abs() < 1e-6, "area {}", area(&d));
        let wide = DecalOptions {
            max_angle: 91f64.to_radians(),
            ..options
        };
        let d = project_decal(&cube, &wide).unwrap();
        // Now the +y face's strip inside the box counts too: 0.2 wide and 0.2 deep (the
        // box reaches half its depth, 0.2, below the edge), 0.04 on top of the 0.02.
        assert!((area(&d) - 0.06).abs() < 1e-6, "area {}", area(&d));
    }

    #[test]
    fn decal_that_misses_is_empty_and_bad_options_are_errors() {
        let cube = builtin::cube(1.0);
        let far = DecalOptions {
            center: [5.0, 0.0, 0.0],
            ..Default::default()
        };
        assert!(project_decal(&cube, &far).unwrap().is_empty());
        let nan = DecalOptions {
            center: [f64::NAN, 0.0, 0.0],
            ..Default::default()
        };
        assert_eq!(project_decal(&cube, &nan), Err(DecalError::NonFinite));
        let flat = DecalOptions {
            normal: [0.0; 3],
            ..Default::default()
        };
        assert_eq!(project_decal(&cube, &flat), Err(DecalError::Degenerate));
        let thin = DecalOptions {
            depth: 0.0,
            ..Default::default()
        };
        assert_eq!(project_decal(&cube, &thin), Err(DecalError::Degenerate));
    }

    #[test]
    fn decal_on_the_sphere_covers_about_the_quad() {
        let sphere = builtin::uv_sphere(1.0, 64, 32);
        let options = DecalOptions {
            center: [0.0, 0.0, 1.0],
            normal: [0.0, 0.0, 1.0],
            size: [0.2, 0.2],
            depth: 0.2,
            offset: 0.0,
            ..Default::default()
        };
        let d = project_decal(&sphere, &options).unwrap();
        // The sphere's cap under a 0.2 × 0.2 square is a little more than 0.04.
        let a = area(&d);
        assert!(a > 0.04 && a < 0.042, "area {a}");
    }
}
