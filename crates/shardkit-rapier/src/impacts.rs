//! Contact-force events turned into impacts: where two colliders hit, how hard, and
//! with what impulse.

use rapier3d::prelude::*;
use std::sync::Mutex;

/// One side of a hard contact: the collider hit, the impulse it received and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Hit {
    /// The collider that received the impulse.
    pub collider: ColliderHandle,
    /// The collider that gave it (invalid for a hit made by hand).
    pub other: ColliderHandle,
    /// Sum of the contact forces' magnitudes (Rapier's `total_force_magnitude`).
    pub force: f32,
    /// The impulse the collider's body received during the step (world frame).
    pub impulse: Vector,
    /// The contact point on the hit collider's surface, weighted by impulse (world frame).
    pub point: Vector,
    /// The unit direction the collider was pushed in: the negated outward normal of its
    /// surface at the contact (world frame).
    pub push: Vector,
}

/// Collects the hits of one step (Rapier calls it from the solver, possibly on several
/// threads, so the list is behind a lock).
#[derive(Default)]
pub(crate) struct HitCollector {
    hits: Mutex<Vec<Hit>>,
}

impl HitCollector {
    /// The hits gathered since the last call, in a fixed order (by collider handle, then
    /// force), so that a threaded solver gives the same world.
    pub fn take(&self) -> Vec<Hit> {
        let mut hits = std::mem::take(&mut *self.hits.lock().unwrap_or_else(|e| e.into_inner()));
        hits.sort_by(|a, b| {
            a.collider
                .into_raw_parts()
                .cmp(&b.collider.into_raw_parts())
                .then(a.force.total_cmp(&b.force))
        });
        hits
    }
}

impl EventHandler for HitCollector {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        colliders: &ColliderSet,
        contact_pair: &ContactPair,
        total_force_magnitude: Real,
    ) {
        let (Some(c1), Some(c2)) = (
            colliders.get(contact_pair.collider1),
            colliders.get(contact_pair.collider2),
        ) else {
            return;
        };
        let mut impulse = Vector::ZERO;
        // Each side's own contact points: with predictive contacts, the two points of a
        // fast body's contact can be a step's travel apart, and their midpoint floats in
        // front of the surface hit.
        let mut weighted = [Vector::ZERO; 2];
        let mut weight = 0.0;
        let mut normal = Vector::ZERO;
        for m in contact_pair.solver_manifolds() {
            let mut sum = 0.0;
            for pt in m.contacts() {
                let w = pt.data.impulse.abs();
                weighted[0] += c1.position().transform_point(pt.local_p1) * w;
                weighted[1] += c2.position().transform_point(pt.local_p2) * w;
                weight += w;
                sum += pt.data.impulse;
            }
            impulse += m.data.normal * sum;
            normal += m.data.normal * sum.abs();
        }
        if weight <= 0.0 || !weighted.iter().all(|p| p.is_finite()) {
            return;
        }
        let [point1, point2] = weighted.map(|p| p / weight);
        let normal = normal.normalize_or_zero();
        // The normal points from the first collider to the second: the second is pushed
        // along it, the first against it.
        let mut hits = self.hits.lock().unwrap_or_else(|e| e.into_inner());
        hits.push(Hit {
            collider: contact_pair.collider1,
            other: contact_pair.collider2,
            force: total_force_magnitude,
            impulse: -impulse,
            point: point1,
            push: -normal,
        });
        hits.push(Hit {
            collider: contact_pair.collider2,
            other: contact_pair.collider1,
            force: total_force_magnitude,
            impulse,
            point: point2,
            push: normal,
        });
    }

    fn handle_soft_body_tear_event(&self, _soft_bodies: &SoftBodySet, _event: &SoftBodyTearEvent) {}
}
