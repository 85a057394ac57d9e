//! A PNG preview of fragments: an exploded view, lit, from a three-quarter view, drawn
//! by a small software rasteriser (a z-buffer, 2×2 supersampled), so that no GPU or
//! browser is needed. Outer faces take their material's base colour, inside faces
//! ([`shardkit::INSIDE_MATERIAL`]) the inside material's.

use crate::atomic::write_atomic;
use crate::error::{WriteError, WriteErrorKind};
use crate::scene::Scene;
use shardkit::{mass_properties, Mesh};
use std::path::Path;

/// How to draw a preview.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreviewOptions {
    /// Width of the picture in pixels.
    pub width: u32,
    /// Height of the picture in pixels.
    pub height: u32,
    /// How far pieces move out from the common centre, as a multiple of their
    /// centroid's distance from it (0: assembled).
    pub explode: f64,
    /// Camera azimuth about the up (+y) axis, in degrees from +z towards +x.
    pub azimuth: f64,
    /// Camera elevation above the horizon, in degrees.
    pub elevation: f64,
}

impl Default for PreviewOptions {
    fn default() -> Self {
        PreviewOptions {
            width: 800,
            height: 600,
            explode: 0.6,
            azimuth: 35.0,
            elevation: 25.0,
        }
    }
}

/// An RGB picture, 8 bits per channel, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Picture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 3` bytes.
    pub rgb: Vec<u8>,
}

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    if l > 0.0 {
        a.map(|c| c / l)
    } else {
        a
    }
}

/// Draws `pieces` exploded about their common centroid; `scene` gives the colours.
pub fn render_preview(pieces: &[&Mesh], scene: &Scene, options: &PreviewOptions) -> Picture {
    let ss = 2usize;
    let (w, h) = (
        options.width.max(1) as usize * ss,
        options.height.max(1) as usize * ss,
    );
    // Exploded offsets: each piece moves along its centroid's direction from the centre.
    let props: Vec<_> = pieces.iter().map(|m| mass_properties(m)).collect();
    let total: f64 = props.iter().map(|p| p.volume.abs()).sum();
    let centre = if total > 0.0 {
        [0, 1, 2].map(|k| {
            props
                .iter()
                .map(|p| p.volume.abs() * p.centroid[k])
                .sum::<f64>()
                / total
        })
    } else {
        [0.0; 3]
    };
    let offsets: Vec<V3> = props
        .iter()
        .map(|p| sub(p.centroid, centre).map(|c| c * options.explode))
        .collect();
    // Bounding sphere of the exploded pieces.
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (m, o) in pieces.iter().zip(&offsets) {
        for p in m.positions() {
            for k in 0..3 {
                let c = p[k] as f64 + o[k];
                lo[k] = lo[k].min(c);
                hi[k] = hi[k].max(c);
            }
        }
    }
    let mid = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    let radius = (0.5 * dot(sub(hi, lo), sub(hi, lo)).sqrt()).max(1e-30);
    let fov = 30f64.to_radians();
    // Far enough that the bounding sphere is in front of the camera.
    let distance = radius / (fov * 0.5).sin();
    let (az, el) = (options.azimuth.to_radians(), options.elevation.to_radians());
    let dir = [el.cos() * az.sin(), el.sin(), el.cos() * az.cos()];
    let eye = [0, 1, 2].map(|k| mid[k] + dir[k] * distance);
    let forward = unit(sub(mid, eye));
    let right = unit(cross(forward, [0.0, 1.0, 0.0]));
    let up = cross(right, forward);
    let focal = 0.5 * h as f64 / (fov * 0.5).tan();
    // Key light from the upper left of the camera, fill from the right, in world space.
    let key = unit([0, 1, 2].map(|k| -0.5 * right[k] + 0.8 * up[k] - 0.6 * forward[k]));
    let fill = unit([0, 1, 2].map(|k| 0.7 * right[k] - 0.2 * up[k] - 0.5 * forward[k]));

    let mut depth = vec![f64::INFINITY; w * h];
    let mut colour = vec![[0f32; 3]; w * h];
    for y in 0..h {
        let t = y as f32 / h as f32;
        let bg = [0.93 - 0.18 * t, 0.94 - 0.17 * t, 0.96 - 0.14 * t];
        for x in 0..w {
            colour[y * w + x] = bg.map(|c| c * c);
        }
    }
    // Project every piece, then zoom and shift the picture so the pieces fill 90% of
    // it (the same as choosing the focal length and principal point to fit).
    let screens: Vec<Vec<(f64, f64, f64)>> = pieces
        .iter()
        .zip(&offsets)
        .map(|(m, o)| {
            m.positions()
                .iter()
                .map(|p| {
                    let v = sub([0, 1, 2].map(|k| p[k] as f64 + o[k]), eye);
                    let z = dot(v, forward).max(1e-9);
                    (focal * dot(v, right) / z, -focal * dot(v, up) / z, z)
                })
                .collect()
        })
        .collect();
    let (mut sx, mut sy) = (
        [f64::INFINITY, f64::NEG_INFINITY],
        [f64::INFINITY, f64::NEG_INFINITY],
    );
    for v in screens.iter().flatten() {
        sx = [sx[0].min(v.0), sx[1].max(v.0)];
        sy = [sy[0].min(v.1), sy[1].max(v.1)];
    }
    let zoom = (0.9 * w as f64 / (sx[1] - sx[0]).max(1e-30))
        .min(0.9 * h as f64 / (sy[1] - sy[0]).max(1e-30));
    let (cx, cy) = (0.5 * (sx[0] + sx[1]), 0.5 * (sy[0] + sy[1]));
    for (m, screen) in pieces.iter().zip(&mut screens.into_iter()) {
        let screen: Vec<(f64, f64, f64)> = screen
            .into_iter()
            .map(|(x, y, z)| {
                (
                    0.5 * w as f64 + zoom * (x - cx),
                    0.5 * h as f64 + zoom * (y - cy),
                    z,
                )
            })
            .collect();
        for (t, &mat) in m.triangles().iter().zip(m.materials()) {
            let p = t.map(|i| m.positions()[i as usize].map(|c| c as f64));
            let n = unit(cross(sub(p[1], p[0]), sub(p[2], p[0])));
            let s = t.map(|i| screen[i as usize]);
            // Back faces of closed pieces are hidden: skip them (screen-space winding).
            let area =
                (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (s[1].1 - s[0].1);
            if area >= 0.0 {
                continue;
            }
            let base = scene.material(mat).base_color;
            let lit = 0.22 + 0.68 * dot(n, key).max(0.0) + 0.25 * dot(n, fill).max(0.0);
            let rgb = [0, 1, 2].map(|k| (base[k] as f64 * lit).min(1.0) as f32);
            let min_x = s
                .iter()
                .map(|v| v.0)
                .fold(f64::INFINITY, f64::min)
                .floor()
                .max(0.0) as usize;
            let max_x = s
                .iter()
                .map(|v| v.0)
                .fold(f64::NEG_INFINITY, f64::max)
                .ceil()
                .min(w as f64 - 1.0);
            let min_y = s
                .iter()
                .map(|v| v.1)
                .fold(f64::INFINITY, f64::min)
                .floor()
                .max(0.0) as usize;
            let max_y = s
                .iter()
                .map(|v| v.1)
                .fold(f64::NEG_INFINITY, f64::max)
                .ceil()
                .min(h as f64 - 1.0);
            if max_x < 0.0 || max_y < 0.0 {
                continue;
            }
            let (max_x, max_y) = (max_x as usize, max_y as usize);
            for y in min_y..=max_y {
                for x in min_x..=max_x {
                    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                    let edge = |a: (f64, f64, f64), b: (f64, f64, f64)| {
                        (b.0 - a.0) * (py - a.1) - (b.1 - a.1) * (px - a.0)
                    };
                    let (w0, w1, w2) = (edge(s[1], s[2]), edge(s[2], s[0]), edge(s[0], s[1]));
                    if w0 > 0.0 || w1 > 0.0 || w2 > 0.0 {
                        continue;
                    }
                    // Perspective-correct depth: interpolate 1/z.
                    let inv = (w0 / s[0].2 + w1 / s[1].2 + w2 / s[2].2) / area;
                    let z = 1.0 / inv;
                    let i = y * w + x;
                    if z < depth[i] {
                        depth[i] = z;
                        colour[i] = rgb;
                    }
                }
            }
        }
    }
    // Box-filter the supersamples, then linear to sRGB.
    let (ow, oh) = (w / ss, h / ss);
    let mut rgb = Vec::with_capacity(ow * oh * 3);
    for y in 0..oh {
        for x in 0..ow {
            for k in 0..3 {
                let mut sum = 0.0;
                for dy in 0..ss {
                    for dx in 0..ss {
                        sum += colour[(y * ss + dy) * w + x * ss + dx][k];
                    }
                }
                let lin = sum / (ss * ss) as f32;
                let srgb = if lin <= 0.003_130_8 {
                    12.92 * lin
                } else {
                    1.055 * lin.powf(1.0 / 2.4) - 0.055
                };
                rgb.push((srgb.clamp(0.0, 1.0) * 255.0).round() as u8);
            }
        }
    }
    Picture {
        width: ow as u32,
        height: oh as u32,
        rgb,
    }
}

/// Draws the preview and writes it to `path` as PNG, atomically.
pub fn write_preview(
    path: &Path,
    pieces: &[&Mesh],
    scene: &Scene,
    options: &PreviewOptions,
) -> Result<Picture, WriteError> {
    if pieces.is_empty() {
        return Err(WriteError::new(path, WriteErrorKind::Empty));
    }
    let picture = render_preview(pieces, scene, options);
    write_atomic(path, |w| {
        let mut enc = png::Encoder::new(w, picture.width, picture.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        writer
            .write_image_data(&picture.rgb)
            .map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    })?;
    Ok(picture)
}
