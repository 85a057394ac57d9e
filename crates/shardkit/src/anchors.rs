//! Bonds to the world: the part of each fragment's surface that lies in an anchor volume
//! (everything below a plane, or a box), as one bond per fragment and volume.
//!
//! Each triangle is clipped to the volume, one bounding plane at a time (Sutherland and
//! Hodgman, "Reentrant polygon clipping", CACM 17(1), 1974, as decals are); which side of
//! a plane a corner lies on is decided exactly ([`Plane::side`]), and the crossing points
//! are computed in `f64`. A bond's area is the clipped surface's, its centroid the clipped
//! surface's, and its normal the area-weighted mean of the fragment's outward normals
//! there, pointing from the fragment into the anchor, so it reads as the bonds between
//! fragments do. Where those normals cancel (a fragment wholly inside a box, say) the
//! normal is the plane's own, or points from the fragment to the box's centre.

use crate::bonds::Bond;
use crate::mesh::Mesh;
use crate::plane::{add, clip_polygon, cross, norm, scale, sub, Plane};
use crate::support_graph::WORLD;

/// A region of the world that holds the fragments whose surface reaches into it.
#[derive(Clone, Debug, PartialEq)]
// A structure has a handful of anchors: a plane's exact-arithmetic size is no cost here.
#[allow(clippy::large_enum_variant)]
pub enum Anchor {
    /// Everything on the side of the plane that its normal points away from (below a
    /// ground plane whose normal points up).
    Below(Plane),
    /// An axis-aligned box.
    Box {
        /// The corner with the smallest coordinates.
        min: [f64; 3],
        /// The corner with the largest coordinates.
        max: [f64; 3],
    },
}

impl Anchor {
    /// The planes bounding the volume, each facing into it.
    fn planes(&self) -> Vec<Plane> {
        match self {
            Anchor::Below(plane) => vec![plane.flipped()],
            Anchor::Box { min, max } => {
                let mut planes = Vec::with_capacity(6);
                for axis in 0..3 {
                    let mut n = [0.0; 3];
                    n[axis] = -1.0;
                    planes.extend(Plane::new(*max, n));
                    n[axis] = 1.0;
                    planes.extend(Plane::new(*min, n));
                }
                planes
            }
        }
    }

    /// The normal of a bond whose surface normals cancel out.
    fn fallback_normal(&self, centroid: [f64; 3]) -> [f64; 3] {
        let towards = match self {
            Anchor::Below(plane) => scale(plane.normal(), -1.0),
            Anchor::Box { min, max } => sub(scale(add(*min, *max), 0.5), centroid),
        };
        let len = norm(towards);
        if len > 0.0 {
            scale(towards, 1.0 / len)
        } else {
            [0.0, -1.0, 0.0]
        }
    }
}

/// The bonds between `meshes` (fragments, by index) and the world ([`WORLD`]): one for
/// each fragment and anchor whose volume holds part of the fragment's surface, sorted by
/// fragment, then anchor. A box whose `min` is not below its `max` on every axis holds
/// nothing.
pub fn anchor_bonds(meshes: &[&Mesh], anchors: &[Anchor]) -> Vec<Bond> {
    let volumes: Vec<(&Anchor, Vec<Plane>)> = anchors
        .iter()
        .filter(|a| match a {
            Anchor::Below(_) => true,
            Anchor::Box { min, max } => (0..3).all(|k| min[k] < max[k]),
        })
        .map(|a| (a, a.planes()))
        .collect();
    let mut bonds = Vec::new();
    for (i, mesh) in meshes.iter().enumerate() {
        for (anchor, planes) in &volumes {
            if let Some(bond) = surface_inside(mesh, planes) {
                bonds.push(finish(i as u32, anchor, bond));
            }
        }
    }
    bonds
}

/// Area, area-weighted centroid sum and area-weighted normal sum of a surface part.
struct Part {
    area: f64,
    moment: [f64; 3],
    normal: [f64; 3],
}

fn finish(fragment: u32, anchor: &Anchor, part: Part) -> Bond {
    let centroid = scale(part.moment, 1.0 / part.area);
    let len = norm(part.normal);
    let normal = if len > 1e-9 * part.area {
        scale(part.normal, 1.0 / len)
    } else {
        anchor.fallback_normal(centroid)
    };
    Bond {
        fragments: [fragment, WORLD],
        area: part.area,
        centroid,
        normal,
    }
}

/// The part of `mesh`'s surface inside every plane of `planes`, or `None` when it has no
/// area.
fn surface_inside(mesh: &Mesh, planes: &[Plane]) -> Option<Part> {
    let mut part = Part {
        area: 0.0,
        moment: [0.0; 3],
        normal: [0.0; 3],
    };
    let positions = mesh.positions();
    let mut polygon = Vec::with_capacity(12);
    let mut next = Vec::with_capacity(12);
    for t in mesh.triangles() {
        polygon.clear();
        polygon.extend(t.iter().map(|&v| positions[v as usize].map(f64::from)));
        for plane in planes {
            clip_polygon(&polygon, plane, &mut next);
            std::mem::swap(&mut polygon, &mut next);
            if polygon.len() < 3 {
                break;
            }
        }
        if polygon.len() >= 3 {
            add_polygon(&mut part, &polygon);
        }
    }
    (part.area > 0.0).then_some(part)
}

/// Adds a planar convex polygon's area, centroid moment and area-weighted normal (a fan
/// from its first corner).
fn add_polygon(part: &mut Part, polygon: &[[f64; 3]]) {
    let o = polygon[0];
    for k in 1..polygon.len() - 1 {
        let (a, b) = (polygon[k], polygon[k + 1]);
        let n = cross(sub(a, o), sub(b, o));
        let area = 0.5 * norm(n);
        part.area += area;
        part.moment = add(part.moment, scale(add(add(o, a), b), area / 3.0));
        part.normal = add(part.normal, scale(n, 0.5));
    }
}
