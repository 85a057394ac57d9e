//! The limits a destruction world keeps, as real engines do (Chaos's remove-on-sleep,
//! Blast's fracture budgets).

/// What happens to fragments too small to be worth a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TinyFragments {
    /// Give them bodies like any other fragment.
    Keep,
    /// Attach each to the body of the nearest large sibling (as more colliders and
    /// meshes on it), so that no mass is lost. Such a compound body does not break again.
    Merge,
    /// Drop them; their mass is counted in [`crate::StepReport::culled_mass`].
    Cull,
}

/// Limits of a destruction world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budgets {
    /// Fractures carried out per step; later impacts wait in a queue (first in, first
    /// out), the strongest impact per object kept.
    pub fractures_per_step: usize,
    /// Most fragment bodies alive at once. Before a fracture would pass it, the oldest
    /// fragments are removed; a fracture that alone would pass it is refused.
    pub max_fragments: usize,
    /// Remove a fragment after it has been at rest this many seconds: asleep in Rapier,
    /// or slower than `rest_speed` and `rest_spin` (Rapier puts a whole island of
    /// touching bodies to sleep at once, and one body creeping down a pile of wedges
    /// keeps the pile awake).
    pub remove_after_sleep: Option<f32>,
    /// Speed below which a fragment counts as at rest.
    pub rest_speed: f32,
    /// Angular speed (radians per second) below which a fragment counts as at rest.
    pub rest_spin: f32,
    /// Remove a fragment this many seconds after it was made.
    pub lifetime: Option<f32>,
    /// Fragments below this share of their parent's volume are tiny.
    pub tiny_volume: f64,
    /// What becomes of tiny fragments.
    pub tiny: TinyFragments,
}

impl Default for Budgets {
    /// Two fractures per step, 400 fragments, removal after 5 s at rest (below 5 cm/s and
    /// 0.5 rad/s), no lifetime, tiny below 0.1% of the parent, merged.
    fn default() -> Self {
        Budgets {
            fractures_per_step: 2,
            max_fragments: 400,
            remove_after_sleep: Some(5.0),
            rest_speed: 0.05,
            rest_spin: 0.5,
            lifetime: None,
            tiny_volume: 1e-3,
            tiny: TinyFragments::Merge,
        }
    }
}
