//! How fragment bodies simulate: what a world full of debris costs on the step.
//!
//! A pile of fragments costs the narrow phase a contact manifold per pair of touching
//! neighbours, and the solver their constraints: with 400 pieces awake that is most of a
//! step. Games commonly let debris collide with the world but not with other debris
//! (collision groups, as in PhysX's and Chaos's debris settings); [`Debris`] makes that a
//! choice.

use rapier3d::prelude::{Group, InteractionGroups};

/// Settings of fragment bodies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Debris {
    /// Whether fragments collide with one another. Off, a fragment touches only static
    /// boxes, whole objects and projectiles, so a pile of n pieces costs about n floor
    /// contacts instead of several per pair of neighbours; the pieces then pass through
    /// each other, and settle side by side on the floor instead of in a heap.
    pub collide_with_each_other: bool,
}

impl Default for Debris {
    /// Fragments collide with one another.
    fn default() -> Self {
        Debris {
            collide_with_each_other: true,
        }
    }
}

/// The collision group of fragment colliders: every other collider keeps Rapier's
/// default (member of all groups, interacting with all).
const FRAGMENTS: Group = Group::GROUP_32;

impl Debris {
    /// The interaction groups of a fragment's colliders.
    pub(crate) fn groups(&self) -> InteractionGroups {
        if self.collide_with_each_other {
            InteractionGroups::all()
        } else {
            InteractionGroups::all()
                .with_memberships(FRAGMENTS)
                .with_filter(Group::ALL.difference(FRAGMENTS))
        }
    }
}
