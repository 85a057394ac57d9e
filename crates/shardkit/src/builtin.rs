//! Built-in meshes that need no file: a cube, a UV sphere, a torus, a box with a hole and
//! the Stanford Bunny.
//!
//! Every mesh here is closed and consistently outward-oriented (each edge between points
//! is used by exactly two triangles, in opposite directions), has no zero-area triangle,
//! and carries unit normals, UVs and material 0 on every triangle. Seams (vertices that
//! share a position but not a normal or UV) are welded into one point by [`Mesh`].

use crate::math;
use crate::mesh::{Mesh, MeshBuffers, MeshError};
use std::f64::consts::PI;
use std::fmt;

/// The names [`builtin`] knows, in a stable order.
pub const BUILTIN_NAMES: &[&str] = &["cube", "sphere", "torus", "box-with-hole", "bunny"];

/// The built-in mesh called `name` (one of [`BUILTIN_NAMES`]) at its default size, about
/// one unit across, or `None` for an unknown name.
///
/// The defaults are `cube(1.0)`, `uv_sphere(0.5, 32, 16)`, `torus(0.375, 0.125, 48, 24)`,
/// `box_with_hole(1.0, 0.5)`, and [`bunny`] scaled by exactly 1/8 (it then stands on
/// `y = 0` and is about 1.2 units tall, wide and 0.95 deep).
pub fn builtin(name: &str) -> Option<Mesh> {
    match name {
        "cube" => Some(cube(1.0)),
        "sphere" => Some(uv_sphere(0.5, 32, 16)),
        "torus" => Some(torus(0.375, 0.125, 48, 24)),
        "box-with-hole" => Some(box_with_hole(1.0, 0.5)),
        "bunny" => Some(bunny_mesh(0.125)),
        _ => None,
    }
}

/// Largest `segments`, `rings` or `sides` the generators use; larger values are clamped.
pub const MAX_SUBDIVISIONS: u32 = 4096;

/// Growable buffers of a generated mesh.
#[derive(Default)]
struct Builder {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
}

impl Builder {
    fn vertex(&mut self, p: [f32; 3], n: [f32; 3], uv: [f32; 2]) -> u32 {
        let i = self.positions.len() as u32;
        self.positions.push(p);
        self.normals.push(n);
        self.uvs.push(uv);
        i
    }

    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.indices.extend([a, b, c]);
    }

    /// Two triangles for the quad `q`, counter-clockwise seen from outside.
    fn quad(&mut self, q: [u32; 4]) {
        self.triangle(q[0], q[1], q[2]);
        self.triangle(q[0], q[2], q[3]);
    }

    /// The finished mesh. The public generators check their parameters first, so every
    /// position, normal and UV is finite, every index is in range and there is at least
    /// one triangle: `from_buffers` cannot fail here.
    fn finish(self) -> Mesh {
        Mesh::from_buffers(MeshBuffers {
            positions: self.positions,
            normals: Some(self.normals),
            uvs: Some(self.uvs),
            indices: self.indices,
            materials: None,
        })
        .expect("generated buffers are valid")
    }
}

fn f32_of(v: [f64; 3]) -> [f32; 3] {
    v.map(|c| c as f32)
}

fn check_size(what: &str, value: f32) {
    assert!(
        value.is_finite() && value > 0.0,
        "shardkit::builtin: {what} must be finite and positive, got {value}"
    );
}

/// A plane for flat faces: outward normal `n`, in-plane axes `t` and `w` with
/// `t × w = n` (so counter-clockwise in `(t, w)` is counter-clockwise seen from outside).
/// [`Builder::flat_face`] places a face in the plane `n · p = d`. `w` is "up" (+y) on the
/// four vertical planes.
#[derive(Clone, Copy)]
struct Plane {
    n: [f32; 3],
    t: [f32; 3],
    w: [f32; 3],
}

const X_POS: Plane = Plane {
    n: [1.0, 0.0, 0.0],
    t: [0.0, 0.0, -1.0],
    w: [0.0, 1.0, 0.0],
};
const X_NEG: Plane = Plane {
    n: [-1.0, 0.0, 0.0],
    t: [0.0, 0.0, 1.0],
    w: [0.0, 1.0, 0.0],
};
const Y_POS: Plane = Plane {
    n: [0.0, 1.0, 0.0],
    t: [1.0, 0.0, 0.0],
    w: [0.0, 0.0, -1.0],
};
const Y_NEG: Plane = Plane {
    n: [0.0, -1.0, 0.0],
    t: [1.0, 0.0, 0.0],
    w: [0.0, 0.0, 1.0],
};
const Z_POS: Plane = Plane {
    n: [0.0, 0.0, 1.0],
    t: [1.0, 0.0, 0.0],
    w: [0.0, 1.0, 0.0],
};
const Z_NEG: Plane = Plane {
    n: [0.0, 0.0, -1.0],
    t: [-1.0, 0.0, 0.0],
    w: [0.0, 1.0, 0.0],
};
const CUBE_PLANES: [Plane; 6] = [X_POS, X_NEG, Y_POS, Y_NEG, Z_POS, Z_NEG];

impl Builder {
    /// Adds one flat face of `plane` at offset `d`: its vertices at the in-plane
    /// coordinates `pts` (UV = `pts / uv_size + 0.5`), and its quads as indices into `pts`,
    /// each counter-clockwise in `(t, w)`. Every coordinate has exactly one non-zero term,
    /// so equal corners of different faces get bit-identical positions.
    fn flat_face(
        &mut self,
        plane: Plane,
        d: f32,
        pts: &[[f32; 2]],
        quads: &[[usize; 4]],
        uv_size: f32,
    ) {
        let base = self.positions.len() as u32;
        for &[a, b] in pts {
            let p = [0, 1, 2].map(|k| plane.n[k] * d + plane.t[k] * a + plane.w[k] * b);
            self.vertex(p, plane.n, [a / uv_size + 0.5, b / uv_size + 0.5]);
        }
        for q in quads {
            self.quad(q.map(|i| base + i as u32));
        }
    }
}

/// The rectangle `[a0, a1] × [b0, b1]`, counter-clockwise.
fn rect(a0: f32, a1: f32, b0: f32, b1: f32) -> [[f32; 2]; 4] {
    [[a0, b0], [a1, b0], [a1, b1], [a0, b1]]
}

/// A cube of edge length `size` centred at the origin: 6 faces of 4 vertices each (24
/// vertices, 12 triangles), with per-face normals and each face's UVs spanning `[0, 1]²`.
///
/// # Panics
/// If `size` is not finite and positive.
pub fn cube(size: f32) -> Mesh {
    check_size("size", size);
    let h = size * 0.5;
    let mut b = Builder::default();
    for plane in CUBE_PLANES {
        b.flat_face(plane, h, &rect(-h, h, -h, h), &[[0, 1, 2, 3]], size);
    }
    b.finish()
}

/// A UV sphere of `radius` centred at the origin with +y as its axis: `segments`
/// meridians (clamped to `3..=MAX_SUBDIVISIONS`) and `rings` latitude bands (clamped to
/// `2..=MAX_SUBDIVISIONS`).
///
/// Each pole has one vertex per segment, all at the same position (one point), so the
/// pole triangles are not degenerate; the seam meridian (u = 0 and u = 1) is duplicated.
/// Normals point radially; `u` runs around the axis, `v` from 0 (south pole) to 1 (north
/// pole). It has `2·segments + (rings − 1)(segments + 1)` vertices and
/// `2·segments·(rings − 1)` triangles.
///
/// # Panics
/// If `radius` is not finite and positive.
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
    check_size("radius", radius);
    let segments = segments.clamp(3, MAX_SUBDIVISIONS);
    let rings = rings.clamp(2, MAX_SUBDIVISIONS);
    let r = radius as f64;
    let mut b = Builder::default();
    // Row i = 0 is the north pole, row `rings` the south pole; v = 1 - i / rings.
    let north: Vec<u32> = (0..segments)
        .map(|j| {
            let u = (j as f32 + 0.5) / segments as f32;
            b.vertex([0.0, radius, 0.0], [0.0, 1.0, 0.0], [u, 1.0])
        })
        .collect();
    let row_len = segments + 1;
    let first_ring = b.positions.len() as u32;
    for i in 1..rings {
        let theta = PI * i as f64 / rings as f64;
        let (st, ct) = math::sin_cos(theta);
        for j in 0..=segments {
            // `j % segments` makes the seam column bit-identical to column 0.
            let phi = 2.0 * PI * (j % segments) as f64 / segments as f64;
            let (sp, cp) = math::sin_cos(phi);
            let n = [st * cp, ct, -st * sp];
            let uv = [j as f32 / segments as f32, 1.0 - i as f32 / rings as f32];
            b.vertex(f32_of(n.map(|c| c * r)), f32_of(n), uv);
        }
    }
    let south: Vec<u32> = (0..segments)
        .map(|j| {
            let u = (j as f32 + 0.5) / segments as f32;
            b.vertex([0.0, -radius, 0.0], [0.0, -1.0, 0.0], [u, 0.0])
        })
        .collect();
    let ring = |i: u32, j: u32| first_ring + (i - 1) * row_len + j;
    for j in 0..segments {
        b.triangle(north[j as usize], ring(1, j), ring(1, j + 1));
    }
    for i in 1..rings - 1 {
        for j in 0..segments {
            // Counter-clockwise in (u, v): lower row is i + 1.
            b.quad([
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
                ring(i, j),
            ]);
        }
    }
    for j in 0..segments {
        b.triangle(
            ring(rings - 1, j),
            south[j as usize],
            ring(rings - 1, j + 1),
        );
    }
    b.finish()
}

/// A torus centred at the origin around the +y axis: tube centre-line radius `major`,
/// tube radius `minor`, `segments` steps around the axis and `sides` around the tube
/// (each clamped to `3..=MAX_SUBDIVISIONS`). Genus 1.
///
/// Both seams are duplicated: `(segments + 1)(sides + 1)` vertices, `2·segments·sides`
/// triangles. `u` runs around the axis, `v` around the tube (0 at the outer equator).
///
/// # Panics
/// If `minor` is not finite and positive, or `major` is not finite and greater than
/// `minor`.
pub fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> Mesh {
    check_size("minor", minor);
    assert!(
        major.is_finite() && major > minor,
        "shardkit::builtin: major must be finite and greater than minor ({minor}), got {major}"
    );
    let segments = segments.clamp(3, MAX_SUBDIVISIONS);
    let sides = sides.clamp(3, MAX_SUBDIVISIONS);
    let (big, small) = (major as f64, minor as f64);
    let mut b = Builder::default();
    for j in 0..=segments {
        let phi = 2.0 * PI * (j % segments) as f64 / segments as f64;
        let (sp, cp) = math::sin_cos(phi);
        for k in 0..=sides {
            let psi = 2.0 * PI * (k % sides) as f64 / sides as f64;
            let (ss, cs) = math::sin_cos(psi);
            let ring = big + small * cs;
            let p = [ring * cp, small * ss, -ring * sp];
            let n = [cs * cp, ss, -cs * sp];
            let uv = [j as f32 / segments as f32, k as f32 / sides as f32];
            b.vertex(f32_of(p), f32_of(n), uv);
        }
    }
    let at = |j: u32, k: u32| j * (sides + 1) + k;
    for j in 0..segments {
        for k in 0..sides {
            b.quad([at(j, k), at(j + 1, k), at(j + 1, k + 1), at(j, k + 1)]);
        }
    }
    b.finish()
}

/// A cube of edge length `size` centred at the origin with a square hole of side `hole`
/// through it along the z axis, the full depth (genus 1; volume `size³ − hole²·size`).
///
/// Built from 16 flat quads (32 triangles) with per-face normals: the four outer sides,
/// the four walls of the hole, and the two end faces, each split into four trapezoids
/// between the outer and the hole's square. UVs are each face's coordinates divided by
/// `size`, offset by 0.5.
///
/// # Panics
/// If `size` or `hole` is not finite and positive, or `hole >= size`.
pub fn box_with_hole(size: f32, hole: f32) -> Mesh {
    check_size("size", size);
    check_size("hole", hole);
    assert!(
        hole < size,
        "shardkit::builtin: hole ({hole}) must be smaller than size ({size})"
    );
    let h = size * 0.5;
    let g = hole * 0.5;
    let mut b = Builder::default();
    let one = &[[0, 1, 2, 3]];
    // Outer sides: both in-plane extents are h.
    for plane in [X_POS, X_NEG, Y_POS, Y_NEG] {
        b.flat_face(plane, h, &rect(-h, h, -h, h), one, size);
    }
    // Walls of the hole face the axis, at distance g: on X planes t is ±z and w is y, on
    // Y planes t is x and w is ∓z.
    b.flat_face(X_POS, -g, &rect(-h, h, -g, g), one, size);
    b.flat_face(X_NEG, -g, &rect(-h, h, -g, g), one, size);
    b.flat_face(Y_POS, -g, &rect(-g, g, -h, h), one, size);
    b.flat_face(Y_NEG, -g, &rect(-g, g, -h, h), one, size);
    // End faces: outer square 0..4, hole square 4..8, four trapezoids between them.
    let mut ring = [[0.0f32; 2]; 8];
    ring[..4].copy_from_slice(&rect(-h, h, -h, h));
    ring[4..].copy_from_slice(&rect(-g, g, -g, g));
    let trapezoids = [0, 1, 2, 3].map(|k| [k, (k + 1) % 4, 4 + (k + 1) % 4, 4 + k]);
    for plane in [Z_POS, Z_NEG] {
        b.flat_face(plane, h, &ring, &trapezoids, size);
    }
    b.finish()
}

/// The embedded bunny: see [`bunny`] and `scripts/convert-bunny.mjs`.
static BUNNY_BIN: &[u8] = include_bytes!("../assets/bunny.bin");

/// How many triangles [`bunny`] has.
pub const BUNNY_TRIANGLES: usize = 3674;

/// How many vertices [`bunny`] has.
pub const BUNNY_VERTICES: usize = 1839;

/// The Stanford Bunny: 1,839 vertices and 3,674 triangles, closed, genus 0, in the
/// source's units (about 9.9 × 9.7 × 7.5, standing on `y ≈ 0`, volume ≈ 194.29).
///
/// Stanford Bunny, Stanford 3D Scanning Repository, Stanford Computer Graphics Laboratory
/// (via the npm package `bunny`).
///
/// The positions and triangles are exactly those of `bunny@1.0.1` (rounded to `f32`),
/// converted by `scripts/convert-bunny.mjs` into `assets/bunny.bin`. That package's mesh
/// is already closed, manifold and outward-oriented, so nothing was repaired. Normals are
/// area-weighted averages of the adjacent triangles' normals; UVs are the x and y
/// coordinates mapped from the bounding box onto `[0, 1]²` (a planar projection).
pub fn bunny() -> Mesh {
    bunny_mesh(1.0)
}

/// The embedded bunny with every position multiplied by `scale` (a power of two keeps it
/// exact).
fn bunny_mesh(scale: f32) -> Mesh {
    match mesh_from_blob(BUNNY_BIN, scale) {
        Ok(m) => m,
        // The embedded blob is checked by `tests::bunny_*`.
        Err(e) => panic!("embedded bunny.bin is invalid: {e}"),
    }
}

/// Why a `bunny.bin`-format blob does not make a mesh.
#[derive(Clone, Debug, PartialEq)]
enum BlobError {
    /// Fewer than the 8 header bytes.
    NoHeader { len: usize },
    /// The length does not match the header's counts.
    Length {
        expected: Option<usize>,
        found: usize,
    },
    /// The blob does not make a valid mesh (out-of-range index, NaN, no triangle…).
    Mesh(MeshError),
}

impl fmt::Display for BlobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BlobError::NoHeader { len } => {
                write!(f, "{len} bytes is too short for the 8-byte header")
            }
            BlobError::Length {
                expected: Some(e),
                found,
            } => write!(f, "the header's counts need {e} bytes, found {found}"),
            BlobError::Length {
                expected: None,
                found,
            } => write!(f, "the header's counts overflow (blob of {found} bytes)"),
            BlobError::Mesh(e) => write!(f, "{e}"),
        }
    }
}

fn read_u32(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

/// Parses `u32 vertex_count, u32 triangle_count, f32 positions[3·V], u32 indices[3·T]`
/// (little-endian) into a mesh scaled by `scale`, with area-weighted normals and planar
/// xy UVs. Every length is checked before any read, so no input panics.
fn mesh_from_blob(bytes: &[u8], scale: f32) -> Result<Mesh, BlobError> {
    if bytes.len() < 8 {
        return Err(BlobError::NoHeader { len: bytes.len() });
    }
    let nv = read_u32(bytes, 0) as usize;
    let nt = read_u32(bytes, 4) as usize;
    let expected = nv
        .checked_add(nt)
        .and_then(|n| n.checked_mul(12))
        .and_then(|n| n.checked_add(8));
    if expected != Some(bytes.len()) {
        return Err(BlobError::Length {
            expected,
            found: bytes.len(),
        });
    }
    let f = |i: usize| f32::from_le_bytes(read_u32(bytes, 8 + 4 * i).to_le_bytes()) * scale;
    let positions: Vec<[f32; 3]> = (0..nv)
        .map(|v| [f(3 * v), f(3 * v + 1), f(3 * v + 2)])
        .collect();
    let base = 8 + 12 * nv;
    let indices: Vec<u32> = (0..3 * nt).map(|i| read_u32(bytes, base + 4 * i)).collect();
    // `Mesh` checks indices and finiteness before the normals index into the positions.
    let buffers = MeshBuffers {
        positions,
        indices,
        ..MeshBuffers::default()
    };
    let checked = Mesh::from_buffers(buffers).map_err(BlobError::Mesh)?;
    let mut b = checked.to_buffers();
    b.normals = Some(smooth_normals(checked.positions(), checked.triangles()));
    b.uvs = Some(planar_uvs(checked.positions(), checked.bounds()));
    b.materials = None;
    Mesh::from_buffers(b).map_err(BlobError::Mesh)
}

/// Area-weighted vertex normals (the sum of adjacent triangles' cross products,
/// normalised in f64); `[0, 0, 1]` for a vertex whose sum vanishes.
fn smooth_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut sum = vec![[0.0f64; 3]; positions.len()];
    let p = |i: u32| positions[i as usize].map(f64::from);
    for t in triangles {
        let [a, b, c] = t.map(p);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        for &v in t {
            for k in 0..3 {
                sum[v as usize][k] += n[k];
            }
        }
    }
    sum.into_iter()
        .map(|n| {
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len > 0.0 && len.is_finite() {
                f32_of(n.map(|c| c / len))
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect()
}

/// UVs from x and y, mapped from the bounds onto `[0, 1]²`.
fn planar_uvs(positions: &[[f32; 3]], (lo, hi): ([f32; 3], [f32; 3])) -> Vec<[f32; 2]> {
    let span = |k: usize| {
        let s = hi[k] as f64 - lo[k] as f64;
        if s > 0.0 {
            s
        } else {
            1.0
        }
    };
    let (sx, sy) = (span(0), span(1));
    positions
        .iter()
        .map(|p| {
            [
                ((p[0] as f64 - lo[0] as f64) / sx) as f32,
                ((p[1] as f64 - lo[1] as f64) / sy) as f32,
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// Closed, consistently oriented 2-manifold over points; returns (V, E, F).
    fn check_closed(m: &Mesh) -> Result<(usize, usize, usize), String> {
        let pid = m.point_ids();
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        let mut fans: Vec<HashMap<u32, u32>> = vec![HashMap::new(); m.point_count()];
        for (t, tri) in m.triangles().iter().enumerate() {
            let p = tri.map(|v| pid[v as usize]);
            if p[0] == p[1] || p[1] == p[2] || p[0] == p[2] {
                return Err(format!("triangle {t} repeats a point"));
            }
            for k in 0..3 {
                let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
                if let Some(u) = directed.insert((a, b), t) {
                    return Err(format!("edge {a}->{b} used by triangles {u} and {t}"));
                }
                fans[a as usize].insert(b, c);
            }
        }
        for &(a, b) in directed.keys() {
            if !directed.contains_key(&(b, a)) {
                return Err(format!("edge {a}->{b} has no opposite (a hole)"));
            }
        }
        for (v, fan) in fans.iter().enumerate() {
            let Some(&start) = fan.keys().next() else {
                return Err(format!("point {v} is unused"));
            };
            let (mut c, mut steps) = (start, 0);
            loop {
                c = fan[&c];
                steps += 1;
                if c == start || steps > fan.len() {
                    break;
                }
            }
            if c != start || steps != fan.len() {
                return Err(format!("point {v}'s fan is not one cycle"));
            }
        }
        Ok((m.point_count(), directed.len() / 2, m.triangle_count()))
    }

    fn signed_volume(m: &Mesh) -> f64 {
        let p = |i: u32| m.positions()[i as usize].map(f64::from);
        m.triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(p);
                (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]))
                    / 6.0
            })
            .sum()
    }

    /// Twice-area vector of each triangle, in f64.
    fn face_normals(m: &Mesh) -> Vec<[f64; 3]> {
        let p = |i: u32| m.positions()[i as usize].map(f64::from);
        m.triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(p);
                let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                [
                    u[1] * w[2] - u[2] * w[1],
                    u[2] * w[0] - u[0] * w[2],
                    u[0] * w[1] - u[1] * w[0],
                ]
            })
            .collect()
    }

    fn len(v: [f64; 3]) -> f64 {
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
    }

    /// Everything every builtin promises, with `genus` and the expected volume.
    fn check_all(name: &str, m: &Mesh, genus: i64, volume: f64, rel_tol: f64) {
        let (v, e, f) = check_closed(m).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            v as i64 - e as i64 + f as i64,
            2 - 2 * genus,
            "{name}: Euler characteristic"
        );
        let vol = signed_volume(m);
        assert!(vol > 0.0, "{name}: signed volume {vol} is not positive");
        assert!(
            ((vol - volume) / volume).abs() <= rel_tol,
            "{name}: volume {vol}, expected {volume} ± {rel_tol}"
        );
        let (lo, hi) = m.bounds();
        let diag2: f64 = (0..3).map(|k| (hi[k] as f64 - lo[k] as f64).powi(2)).sum();
        let normals = m.normals().unwrap_or_else(|| panic!("{name}: no normals"));
        let uvs = m.uvs().unwrap_or_else(|| panic!("{name}: no UVs"));
        assert_eq!(uvs.len(), m.vertex_count());
        for (i, uv) in uvs.iter().enumerate() {
            assert!(
                uv.iter().all(|c| (0.0..=1.0).contains(c)),
                "{name}: uv {i} = {uv:?} outside [0, 1]"
            );
        }
        for (i, n) in normals.iter().enumerate() {
            let l = len(n.map(f64::from));
            assert!((l - 1.0).abs() < 1e-5, "{name}: normal {i} has length {l}");
        }
        let mut agree = 0usize;
        for (t, fnorm) in face_normals(m).iter().enumerate() {
            let a = len(*fnorm) / 2.0;
            assert!(a > 1e-9 * diag2, "{name}: triangle {t} has area {a}");
            for &vi in &m.triangles()[t] {
                let n = normals[vi as usize].map(f64::from);
                let dot = (n[0] * fnorm[0] + n[1] * fnorm[1] + n[2] * fnorm[2]) / (2.0 * a);
                if dot > 0.0 {
                    agree += 1;
                }
            }
        }
        // Vertex normals point to the side the winding says is outside.
        assert_eq!(
            agree,
            3 * m.triangle_count(),
            "{name}: normals against winding"
        );
        assert!(m.materials().iter().all(|&x| x == 0), "{name}: materials");
    }

    #[test]
    fn cube_is_closed_with_per_face_attributes() {
        for size in [1.0f32, 2.5] {
            let m = cube(size);
            assert_eq!(
                (m.vertex_count(), m.triangle_count(), m.point_count()),
                (24, 12, 8)
            );
            check_all("cube", &m, 0, (size as f64).powi(3), 1e-6);
            // Per-face normals: exactly the triangle's direction.
            for (t, fnorm) in face_normals(&m).iter().enumerate() {
                for &v in &m.triangles()[t] {
                    let n = m.normals().unwrap()[v as usize].map(f64::from);
                    let l = len(*fnorm);
                    assert!((0..3).all(|k| (n[k] - fnorm[k] / l).abs() < 1e-6));
                }
            }
            let (lo, hi) = m.bounds();
            assert_eq!((lo, hi), ([-size / 2.0; 3], [size / 2.0; 3]));
        }
    }

    #[test]
    fn planes_are_right_handed() {
        for p in CUBE_PLANES {
            let c = [
                p.t[1] * p.w[2] - p.t[2] * p.w[1],
                p.t[2] * p.w[0] - p.t[0] * p.w[2],
                p.t[0] * p.w[1] - p.t[1] * p.w[0],
            ];
            assert_eq!(c, p.n);
        }
    }

    /// Exact volume of the polyhedron that joins copies of the closed `profile` polygon
    /// (points `(ρ, y)` in a meridian half-plane) at `segments` equal angles about the y
    /// axis by planar quads: each wedge is the union of chords between its two copies, of
    /// volume `sin(2π/segments) · ∫∫ ρ dρ dy` over the profile.
    fn revolved_volume(segments: u32, profile: &[(f64, f64)]) -> f64 {
        let moment: f64 = (0..profile.len())
            .map(|i| {
                let (x0, y0) = profile[i];
                let (x1, y1) = profile[(i + 1) % profile.len()];
                (x0 + x1) * (x0 * y1 - x1 * y0) / 6.0
            })
            .sum();
        segments as f64 * (2.0 * PI / segments as f64).sin() * moment.abs()
    }

    #[test]
    fn sphere_is_closed_with_the_exact_faceted_volume() {
        for (r, seg, rings) in [
            (0.5f32, 32u32, 16u32),
            (2.0, 7, 3),
            (1.0, 3, 2),
            (1.0, 64, 48),
        ] {
            let m = uv_sphere(r, seg, rings);
            assert_eq!(m.triangle_count() as u32, 2 * seg * (rings - 1));
            assert_eq!(m.vertex_count() as u32, 2 * seg + (rings - 1) * (seg + 1));
            assert_eq!(m.point_count() as u32, 2 + (rings - 1) * seg);
            let r64 = r as f64;
            let profile: Vec<(f64, f64)> = (0..=rings)
                .map(|i| {
                    let t = PI * i as f64 / rings as f64;
                    (r64 * t.sin(), r64 * t.cos())
                })
                .collect();
            check_all("sphere", &m, 0, revolved_volume(seg, &profile), 1e-5);
        }
        // The default sphere is within its faceting error (1.6%) of the round one.
        let m = uv_sphere(0.5, 32, 16);
        let ratio = signed_volume(&m) / (4.0 / 3.0 * PI * 0.125);
        assert!((0.98..1.0).contains(&ratio), "{ratio}");
        // Degenerate subdivision counts are clamped, not rejected.
        let m = uv_sphere(1.0, 0, 0);
        assert_eq!(m.triangle_count(), 2 * 3);
        check_closed(&m).unwrap();
    }

    #[test]
    fn torus_is_genus_one_with_the_exact_faceted_volume() {
        for (big, small, seg, sides) in [
            (0.375f32, 0.125f32, 48u32, 24u32),
            (2.0, 1.0, 5, 3),
            (1.0, 0.1, 96, 12),
        ] {
            let m = torus(big, small, seg, sides);
            assert_eq!(m.triangle_count() as u32, 2 * seg * sides);
            assert_eq!(m.vertex_count() as u32, (seg + 1) * (sides + 1));
            assert_eq!(m.point_count() as u32, seg * sides);
            let (b64, s64) = (big as f64, small as f64);
            let profile: Vec<(f64, f64)> = (0..sides)
                .map(|k| {
                    let t = 2.0 * PI * k as f64 / sides as f64;
                    (b64 + s64 * t.cos(), s64 * t.sin())
                })
                .collect();
            check_all("torus", &m, 1, revolved_volume(seg, &profile), 1e-5);
        }
        // The default torus is within its faceting error (1.4%) of 2π²Rr².
        let m = torus(0.375, 0.125, 48, 24);
        let ratio = signed_volume(&m) / (2.0 * PI * PI * 0.375 * 0.125 * 0.125);
        assert!((0.98..1.0).contains(&ratio), "{ratio}");
        check_closed(&torus(1.0, 0.5, 1, 1)).unwrap();
    }

    #[test]
    fn box_with_hole_is_genus_one_with_exact_volume() {
        for (size, hole) in [(1.0f32, 0.5f32), (3.0, 0.25), (2.0, 1.9)] {
            let m = box_with_hole(size, hole);
            assert_eq!(
                (m.triangle_count(), m.vertex_count(), m.point_count()),
                (32, 48, 16)
            );
            let (s, h) = (size as f64, hole as f64);
            check_all("box-with-hole", &m, 1, s * s * s - h * h * s, 1e-6);
            // Flat faces: every vertex normal equals its triangle's direction.
            for (t, fnorm) in face_normals(&m).iter().enumerate() {
                for &v in &m.triangles()[t] {
                    let n = m.normals().unwrap()[v as usize].map(f64::from);
                    let l = len(*fnorm);
                    assert!((0..3).all(|k| (n[k] - fnorm[k] / l).abs() < 1e-6));
                }
            }
        }
    }

    #[test]
    fn bunny_is_closed_with_the_expected_counts() {
        let m = bunny();
        assert_eq!(m.triangle_count(), BUNNY_TRIANGLES);
        assert_eq!(m.vertex_count(), BUNNY_VERTICES);
        assert_eq!(m.point_count(), BUNNY_VERTICES);
        // Volume computed from the npm package's own (f64) data: 194.28837.
        check_all("bunny", &m, 0, 194.288_37, 1e-5);
    }

    #[test]
    fn bunny_blob_first_vertex_matches_the_package() {
        // bunny@1.0.1 positions[0] = [1.301895, 0.122622, 2.550061], cells end with
        // [816, 589, 1838].
        let m = bunny();
        assert_eq!(m.positions()[0], [1.301895f32, 0.122622, 2.550061]);
        assert_eq!(m.triangles()[BUNNY_TRIANGLES - 1], [816, 589, 1838]);
    }

    #[test]
    fn malformed_blobs_are_errors() {
        let good = BUNNY_BIN.to_vec();
        assert!(mesh_from_blob(&good, 1.0).is_ok());
        assert!(matches!(
            mesh_from_blob(&good[..5], 1.0),
            Err(BlobError::NoHeader { len: 5 })
        ));
        assert!(matches!(
            mesh_from_blob(&good[..good.len() - 1], 1.0),
            Err(BlobError::Length { .. })
        ));
        let mut huge = good.clone();
        huge[0..4].copy_from_slice(&u32::MAX.to_le_bytes());
        huge[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(matches!(
            mesh_from_blob(&huge, 1.0),
            Err(BlobError::Length { .. })
        ));
        // An index out of range.
        let mut bad = good.clone();
        let last = bad.len() - 4;
        bad[last..].copy_from_slice(&5000u32.to_le_bytes());
        let err = mesh_from_blob(&bad, 1.0).unwrap_err();
        assert!(matches!(
            err,
            BlobError::Mesh(MeshError::IndexOutOfRange { index: 5000, .. })
        ));
        assert!(err.to_string().contains("5000"), "{err}");
        // A NaN coordinate.
        let mut nan = good.clone();
        nan[8..12].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(matches!(
            mesh_from_blob(&nan, 1.0),
            Err(BlobError::Mesh(MeshError::NonFinitePosition { vertex: 0 }))
        ));
        // No triangles.
        let mut empty = Vec::new();
        empty.extend(1u32.to_le_bytes());
        empty.extend(0u32.to_le_bytes());
        empty.extend([0u8; 12]);
        assert!(matches!(
            mesh_from_blob(&empty, 1.0),
            Err(BlobError::Mesh(MeshError::Empty))
        ));
    }

    #[test]
    fn builtin_names_resolve_to_unit_sized_meshes() {
        for &name in BUILTIN_NAMES {
            let m = builtin(name).unwrap_or_else(|| panic!("{name} missing"));
            check_closed(&m).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(signed_volume(&m) > 0.0);
            let (lo, hi) = m.bounds();
            let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f32, f32::max);
            assert!((0.9..=1.3).contains(&extent), "{name}: extent {extent}");
        }
        assert!(builtin("teapot").is_none());
        // The default bunny is the embedded one scaled by exactly 1/8.
        let (small, big) = (builtin("bunny").unwrap(), bunny());
        for (a, b) in small.positions().iter().zip(big.positions()) {
            assert_eq!(*a, b.map(|c| c * 0.125));
        }
        assert_eq!(small.triangles(), big.triangles());
    }

    #[test]
    #[should_panic(expected = "hole")]
    fn box_with_hole_rejects_a_hole_wider_than_the_box() {
        let _ = box_with_hole(1.0, 1.0);
    }
}
