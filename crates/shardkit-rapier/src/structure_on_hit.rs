//! Structures whose fragments are made at their first hard hit.
//!
//! Such an object stands as one body, fixed if it is anchored, until a contact of at least
//! its material's [`StructureMaterial::impact_strength`]. In that step its solid is broken
//! by its fracture method in its own frame, and the pieces become a structure at its pose
//! ([`DestructionWorld::add_structure`]: bonds from the pieces' shared caps, anchors
//! found again); a moving object's islands move on with its v + ω × r. The hit then
//! counts as an impact on the piece nearest its point: it wears the bonds near it, and
//! what it knocks free moves on with the striker, as on any structure.

use crate::colliders::{fragment_mass, fragment_shapes};
use crate::impacts::Hit;
use crate::structure::{StructureId, StructureMaterial, StructureParts};
use crate::world::{ColliderStyle, DestructionWorld, ObjectId, ObjectKind, WorldError};
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;
use shardkit::{anchor_bonds, fracture, Anchor, Fragment, Method, Solid};
use std::collections::BTreeSet;
use std::sync::Arc;

/// An object that becomes a structure at its first hard hit.
#[derive(Clone, Debug)]
pub struct StructureOnHit {
    /// The whole object, in its own frame.
    pub solid: Solid,
    /// How it breaks at the hit.
    pub method: Method,
    /// Anchor volumes, in its frame: it is fixed while it reaches into one, and so are
    /// its fragments that do.
    pub anchors: Vec<Anchor>,
    /// Whether the static boxes it touches anchor it (within
    /// [`crate::ANCHOR_MARGIN`]).
    pub anchor_to_statics: bool,
}

/// A waiting structure, by the object that stands for it.
#[derive(Clone, Debug)]
pub(crate) struct Latent {
    method: Method,
    anchors: Vec<Anchor>,
    anchor_to_statics: bool,
    material: StructureMaterial,
}

impl DestructionWorld {
    /// Adds `parts.solid` at `translation` and `rotation` (a quaternion x, y, z, w) as one
    /// body that becomes a structure of `material` at its first hit of at least
    /// `material.impact_strength`; returns the object. It is fixed when its anchors or the
    /// static boxes it touches hold it, else dynamic.
    ///
    /// # Errors
    /// [`WorldError::InvalidOption`] for bad numbers, [`WorldError::NoCollider`] for a
    /// solid that gets no hull.
    pub fn add_structure_on_hit(
        &mut self,
        parts: StructureOnHit,
        translation: [f32; 3],
        rotation: [f32; 4],
        material: StructureMaterial,
    ) -> Result<ObjectId, WorldError> {
        let pose = crate::world::pose_of(translation, rotation)?;
        crate::structure::check_structure_material(&material)?;
        let whole = Arc::new(Fragment::whole(parts.solid));
        let shapes = fragment_shapes(&whole, &material.collider).ok_or(WorldError::NoCollider)?;
        let mut anchored = !anchor_bonds(&[whole.mesh()], &parts.anchors).is_empty();
        if parts.anchor_to_statics && !anchored {
            anchored = !self
                .static_anchor_bonds(std::slice::from_ref(&whole), &pose)
                .is_empty();
        }
        let mp = fragment_mass(&whole, material.density);
        let mass = whole.mass.volume * material.density;
        let body = if anchored {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        }
        .pose(pose)
        .additional_mass_properties(mp)
        .build();
        let style = ColliderStyle {
            friction: material.friction,
            restitution: material.restitution,
            force_events: Some(0.0),
        };
        let id = self.insert_styled(
            ObjectKind::Structure,
            body,
            shapes,
            vec![whole],
            None,
            mass,
            style,
        );
        self.latent.insert(
            id,
            Latent {
                method: parts.method,
                anchors: parts.anchors,
                anchor_to_statics: parts.anchor_to_statics,
                material,
            },
        );
        Ok(id)
    }

    /// Turns each waiting structure that `hits` struck hard enough into a structure, and
    /// points those hits at the piece nearest their point, so that they count as impacts
    /// on it. A solid that its method cannot break, or whose pieces cannot make a
    /// structure, stays whole and no longer waits.
    pub(crate) fn wake_struck_structures(&mut self, hits: &mut [Hit]) {
        if self.latent.is_empty() {
            return;
        }
        let mut struck: BTreeSet<ObjectId> = BTreeSet::new();
        for h in hits.iter() {
            let Some(&object) = self.by_collider.get(&h.collider) else {
                continue;
            };
            if let Some(l) = self.latent.get(&object) {
                if h.force >= l.material.impact_strength {
                    struck.insert(object);
                }
            }
        }
        for object in struck {
            let old = self.objects[&object].colliders.clone();
            let Some((id, pose)) = self.wake(object) else {
                continue;
            };
            for h in hits.iter_mut().filter(|h| old.contains(&h.collider)) {
                if let Some(c) =
                    self.nearest_piece_collider(id, pose.inverse_transform_point(h.point))
                {
                    h.collider = c;
                }
            }
        }
    }

    /// Breaks the waiting structure `object` and puts the structure in its place; returns
    /// it and its pose.
    fn wake(&mut self, object: ObjectId) -> Option<(StructureId, Pose)> {
        let latent = self.latent.get(&object)?.clone();
        let o = self.objects.get(&object)?;
        let whole = o.pieces.first()?.clone();
        let body = &self.physics.bodies[o.body];
        let (pose, fixed) = (*body.position(), !body.is_dynamic());
        let (linvel, angvel, com) = (body.linvel(), body.angvel(), body.center_of_mass());
        let pieces = match fracture(&whole.solid, &latent.method) {
            Ok(pieces) if pieces.len() >= 2 => pieces,
            // A solid its method cannot break stays whole, and no longer waits.
            _ => {
                self.latent.remove(&object);
                return None;
            }
        };
        let parts = StructureParts {
            fragments: pieces.into_iter().map(|f| f.solid).collect(),
            bonds: None,
            anchors: latent.anchors,
            anchor_to_statics: latent.anchor_to_statics,
        };
        let t = pose.translation.to_array();
        let r = pose.rotation.to_array();
        // The structure first, so that the object stays whole if it cannot be built
        // (a piece too thin for a hull, say).
        let Ok(id) = self.add_structure(parts, t, r, latent.material) else {
            self.latent.remove(&object);
            return None;
        };
        self.latent.remove(&object);
        self.remove_object(object);
        if !fixed {
            // Its islands move on as the body moved (their centres of mass from their
            // own frames: a body made this step has no world centre yet).
            let objects: Vec<ObjectId> = self.structures[&id].objects.values().copied().collect();
            for part in objects {
                let o = &self.objects[&part];
                let c = pose.transform_point(o.local_com);
                let b = &mut self.physics.bodies[o.body];
                if b.is_dynamic() {
                    b.set_linvel(linvel + angvel.cross(c - com), true);
                    b.set_angvel(angvel, true);
                }
            }
        }
        Some((id, pose))
    }

    /// A collider of the piece of structure `id` whose centroid lies nearest `point` (in
    /// the structure's frame); ties go to the lowest node and collider.
    fn nearest_piece_collider(&self, id: StructureId, point: Vector) -> Option<ColliderHandle> {
        let fragments = &self.structures.get(&id)?.fragments;
        let p = point.to_array().map(f64::from);
        let mut best: Option<(f64, u32, (u32, u32), ColliderHandle)> = None;
        for (&collider, &(s, node)) in &self.node_of {
            if s != id {
                continue;
            }
            let c = fragments[node as usize].mass.centroid;
            let d: f64 = (0..3).map(|k| (c[k] - p[k]).powi(2)).sum();
            let key = (d, node, collider.into_raw_parts());
            if best.is_none_or(|b| {
                key.0
                    .total_cmp(&b.0)
                    .then((key.1, key.2).cmp(&(b.1, b.2)))
                    .is_lt()
            }) {
                best = Some((key.0, key.1, key.2, collider));
            }
        }
        best.map(|b| b.3)
    }
}
