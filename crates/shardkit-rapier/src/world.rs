//! A destruction world: a Rapier pipeline holding static geometry, dynamic bodies,
//! projectiles and destructible objects, which break at impacts (thesis 3, 5), swap to
//! damaged models (thesis 2), swap to fragments made ahead of time (thesis 2.1) and take
//! damage decals (thesis 1).

use crate::budget::{Budgets, TinyFragments};
use crate::colliders::{fragment_mass, fragment_shapes};
use crate::debris::Debris;
use crate::impacts::{Hit, HitCollector};
use crate::jobs::{Outcome, Running, Work};
use crate::material::{Breakage, Material};
use crate::structure::{StructureId, StructureState};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;
use shardkit::{
    builtin, project_decal, CapOptions, CutPoint, Decal, DecalOptions, Fragment, GlassOptions,
    InvariantError, Mesh, Method, Normals, PlanarOptions, Sites, Solid, StressError,
    SupportGraphError, VoronoiOptions,
};
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::fmt;
use std::sync::Arc;
use web_time::Instant;

/// A world object's id: stable for its life, never reused, increasing in creation order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ObjectId(pub u64);

/// What a world object is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectKind {
    /// Fixed geometry that never breaks (a floor, a wall's footing).
    Static,
    /// A rigid body that never breaks.
    Dynamic,
    /// A fast body with continuous collision detection, so that it does not tunnel.
    Projectile,
    /// An unbroken destructible object.
    Destructible,
    /// A fragment of a destructible object (it may break again, under its policy), or a
    /// structure's fragment whose bonds are all gone (free debris).
    Fragment,
    /// An island of a structure's fragments held by bonds: fixed while a bond ties it to
    /// the world.
    Structure,
}

/// Whether a destructible object moves before it breaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// A dynamic body.
    Dynamic,
    /// Fixed in place until it breaks (a wall, a window pane); its fragments move.
    Fixed,
}

/// Why an object could not be added.
#[derive(Clone, Debug, PartialEq)]
pub enum WorldError {
    /// The mesh is not a valid solid.
    Mesh(InvariantError),
    /// A number is NaN, infinite, or out of its range.
    InvalidOption(&'static str),
    /// No collider could be built for the mesh (it has no volume).
    NoCollider,
    /// No object has this id.
    UnknownObject(ObjectId),
    /// No structure has this id.
    UnknownStructure(StructureId),
    /// A structure's bonds do not make a support graph.
    Bonds(SupportGraphError),
    /// A structure's fragments or material do not make a stress solver.
    Stress(StressError),
}

impl fmt::Display for WorldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WorldError::Mesh(e) => write!(f, "the mesh is not a valid solid: {e}"),
            WorldError::InvalidOption(what) => write!(f, "invalid option: {what}"),
            WorldError::NoCollider => write!(f, "no convex collider can be built for the mesh"),
            WorldError::UnknownObject(id) => write!(f, "no object has id {}", id.0),
            WorldError::UnknownStructure(id) => write!(f, "no structure has id {}", id.0),
            WorldError::Bonds(e) => write!(f, "the structure's bonds: {e}"),
            WorldError::Stress(e) => write!(f, "the structure's stress solver: {e}"),
        }
    }
}

impl std::error::Error for WorldError {}

/// Options of a destruction world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldOptions {
    /// Gravity.
    pub gravity: [f32; 3],
    /// Seconds per step.
    pub dt: f32,
    /// Limits on fractures and fragments.
    pub budgets: Budgets,
    /// Seed of every fracture's random planes or sites.
    pub seed: u64,
    /// Fracture on several threads (the core's `parallel` feature must be on; the
    /// result is the same).
    pub parallel: bool,
    /// Steps between a hit and the swap of the broken object for its fragments, 0 to 3.
    /// With 0 the fracture is done in the step of the hit, which then carries its whole
    /// cost. With 1 to 3 it is a job on the worker pool (with this crate's `parallel`
    /// feature and `parallel` on; computed at once otherwise), and the object simulates on
    /// whole until the fragments replace it, `fracture_delay` steps after the hit, at its
    /// pose and velocity of that step. A step whose job is not done waits for it. The
    /// result does not depend on threads: the same seed gives the same world.
    pub fracture_delay: u32,
    /// How fragment bodies simulate (debris against debris).
    pub debris: Debris,
}

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            gravity: [0.0, -9.81, 0.0],
            dt: 1.0 / 60.0,
            budgets: Budgets::default(),
            seed: 0,
            parallel: true,
            fracture_delay: 0,
            debris: Debris::default(),
        }
    }
}

/// Prepared models of an object that swaps to the next as it takes damage (thesis 2).
#[derive(Clone, Debug)]
pub struct DamageStates {
    /// The models, from intact to most damaged.
    pub models: Vec<Solid>,
    /// Health at which each model after the first takes over, decreasing: one fewer than
    /// the models.
    pub thresholds: Vec<f32>,
    /// Starting health. Each impact at or above the material's strength takes
    /// `force / strength` from it; at 0 the object breaks by its material.
    pub health: f32,
}

/// A change to the world's set of objects, for renderers to follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorldEvent {
    /// An object was added: fetch its meshes.
    Added(ObjectId),
    /// An object was removed.
    Removed(ObjectId),
    /// An object's meshes were swapped (a damaged model).
    MeshChanged(ObjectId),
    /// An object got a new decal.
    Decal(ObjectId),
}

/// One fracture carried out in a step.
#[derive(Clone, Debug, PartialEq)]
pub struct FractureReport {
    /// What broke.
    pub object: ObjectId,
    /// The fragment bodies made.
    pub fragments: Vec<ObjectId>,
    /// Fragments merged into a sibling's body or culled, by [`Budgets::tiny`].
    pub tiny: usize,
    /// Mass of what broke.
    pub mass_before: f64,
    /// Mass of the fragment bodies made (culled fragments excluded).
    pub mass_after: f64,
    /// Mass of culled fragments.
    pub culled_mass: f64,
    /// Linear momentum of what broke, just before.
    pub momentum_before: [f64; 3],
    /// Linear momentum of its fragments, just after (culled fragments excluded).
    pub momentum_after: [f64; 3],
    /// The impulse added to the fragments ([`Material::impulse_transfer`] of the impact's).
    pub impulse_added: [f64; 3],
    /// Milliseconds in the core's fracture.
    pub fracture_ms: f64,
    /// Milliseconds building colliders and bodies.
    pub collider_ms: f64,
}

/// What one step did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// The step's number, from 1.
    pub step: u64,
    /// Milliseconds the step held the caller's thread: Rapier's step, the fractures
    /// and swaps, any wait for a fracture job, and the budgets' removals.
    pub frame_ms: f64,
    /// Milliseconds in Rapier's step.
    pub physics_ms: f64,
    /// Milliseconds in fractures on this thread, colliders included (jobs: the swap, and
    /// the wait in `wait_ms`).
    pub fracture_ms: f64,
    /// Milliseconds this step waited for fracture jobs not done when their step came.
    pub wait_ms: f64,
    /// The objects whose fracture jobs started in this step (with
    /// [`WorldOptions::fracture_delay`] > 0); their fragments come `fracture_delay` steps
    /// later, in [`StepReport::fractures`].
    pub jobs_started: Vec<ObjectId>,
    /// Fracture jobs still running after this step.
    pub jobs_in_flight: usize,
    /// The fractures carried out.
    pub fractures: Vec<FractureReport>,
    /// Impacts still waiting for a fracture (over the per-step budget).
    pub queued: usize,
    /// Fractures refused because they alone would pass the fragment cap, or failed.
    pub refused: usize,
    /// Fragments removed by the budgets (sleep, lifetime, cap).
    pub removed: usize,
    /// Mass culled as tiny fragments in this step.
    pub culled_mass: f64,
    /// Rigid bodies in the world.
    pub bodies: usize,
    /// Fragment bodies alive.
    pub fragments: usize,
    /// Fragment bodies awake.
    pub active_fragments: usize,
    /// Triangles over all objects' meshes.
    pub triangles: usize,
    /// Bonds that hold, over all structures, after the step.
    pub bonds: usize,
    /// Bonds broken so far, over all structures.
    pub bonds_broken: usize,
    /// Structure islands with a body (debris fragments of one node included).
    pub islands: usize,
    /// Milliseconds in the structures' stress solves, in this step.
    pub stress_ms: f64,
    /// The largest force imbalance the stress solves left, as a share of the loads (0
    /// when no structure was solved in this step).
    pub residual: f64,
    /// Structure islands split in this step: `object` is the island that split,
    /// `fragments` the bodies that replace it (nothing is culled, no impulse added, and
    /// `fracture_ms` is 0).
    pub splits: Vec<FractureReport>,
}

/// Where a decal goes, kept in the object's frame.
#[derive(Clone, Debug)]
pub(crate) struct ObjectDecals {
    pub(crate) decals: VecDeque<Decal>,
}

pub(crate) struct Object {
    pub(crate) kind: ObjectKind,
    pub(crate) body: RigidBodyHandle,
    pub(crate) colliders: Vec<ColliderHandle>,
    /// Meshes drawn at the body's pose; the first is the one that breaks.
    pub(crate) pieces: Vec<Arc<Fragment>>,
    pub(crate) material: Option<Arc<Material>>,
    /// Mass, from the pieces' exact volumes (0 for static geometry).
    pub(crate) mass: f64,
    /// Centre of mass in the body's frame, from the pieces' exact volumes (Rapier's own
    /// is filled in only at the body's first step).
    pub(crate) local_com: Vector,
    pub(crate) born: f64,
    pub(crate) asleep: f32,
    pub(crate) damage: Option<(Arc<DamageStates>, f32, usize)>,
    pub(crate) decals: ObjectDecals,
    /// The structure whose island this is.
    pub(crate) structure: Option<StructureId>,
}

impl Object {
    fn breakable(&self, time: f64) -> bool {
        let Some(material) = &self.material else {
            return false;
        };
        if self.pieces.len() != 1 {
            return false;
        }
        match self.kind {
            ObjectKind::Destructible => self.damage.is_none(),
            ObjectKind::Fragment => {
                time - self.born >= material.cooldown as f64
                    && material.policy.allows(&self.pieces[0])
                    && !matches!(material.breakage, Breakage::Prefractured(_))
            }
            _ => false,
        }
    }
}

/// How an object's colliders touch.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ColliderStyle {
    pub(crate) friction: f32,
    pub(crate) restitution: f32,
    /// Contact forces from this on are reported as hits.
    pub(crate) force_events: Option<f32>,
}

/// An impact waiting for its fracture.
#[derive(Clone, Copy, Debug)]
struct Pending {
    object: ObjectId,
    point: Vector,
    impulse: Vector,
    force: f32,
}

/// A fracture job in flight (see [`WorldOptions::fracture_delay`]).
struct Job {
    pending: Pending,
    /// The piece it breaks: the job is dropped if the object no longer holds it.
    piece: Arc<Fragment>,
    material: Arc<Material>,
    /// The step at whose end the fragments enter the world.
    due: u64,
    running: Running,
}

/// A read-only view of one object, for renderers and tests.
pub struct ObjectView<'a> {
    /// Its id.
    pub id: ObjectId,
    /// Its Rapier body, in [`DestructionWorld::physics`].
    pub body: RigidBodyHandle,
    /// What it is.
    pub kind: ObjectKind,
    /// Position and rotation (x, y, z, w) of its frame: its meshes are given in it.
    pub pose: ([f32; 3], [f32; 4]),
    /// Its linear velocity (of the centre of mass).
    pub linvel: [f32; 3],
    /// Its mass (0 for static geometry).
    pub mass: f64,
    /// Its centre of mass, in world coordinates.
    pub center_of_mass: [f32; 3],
    /// Its fracture depth: 0 unbroken, 1 for a first fragment, and so on.
    pub depth: u32,
    /// Its meshes, in its frame.
    pub meshes: Vec<&'a Mesh>,
    /// Its decals, in its frame, oldest first.
    pub decals: Vec<&'a Decal>,
    /// Whether its body sleeps.
    pub sleeping: bool,
    /// Health left and the damaged model shown, for an object with damage states.
    pub damage: Option<(f32, usize)>,
}

/// A Rapier world whose destructible objects break at impacts.
pub struct DestructionWorld {
    pub(crate) physics: PhysicsWorld,
    hits: HitCollector,
    pub(crate) objects: BTreeMap<ObjectId, Object>,
    pub(crate) by_collider: HashMap<ColliderHandle, ObjectId>,
    next_id: u64,
    queue: VecDeque<Pending>,
    jobs: Vec<Job>,
    pub(crate) options: WorldOptions,
    pub(crate) time: f64,
    steps: u64,
    pub(crate) events: Vec<WorldEvent>,
    decal_count: u64,
    pub(crate) structures: BTreeMap<StructureId, StructureState>,
    /// The structure and node of each structure collider.
    pub(crate) node_of: HashMap<ColliderHandle, (StructureId, u32)>,
    pub(crate) next_structure: u64,
    /// Objects that become structures at their first hard hit.
    pub(crate) latent: BTreeMap<ObjectId, crate::structure_on_hit::Latent>,
}

fn finite3(v: [f32; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

pub(crate) fn pose_of(translation: [f32; 3], rotation: [f32; 4]) -> Result<Pose, WorldError> {
    if !finite3(translation) || !rotation.iter().all(|x| x.is_finite()) {
        return Err(WorldError::InvalidOption(
            "a pose has a NaN or infinite coordinate",
        ));
    }
    let q = Rotation::from_array(rotation);
    if q.length_squared() < 1e-12 {
        return Err(WorldError::InvalidOption("a rotation quaternion is zero"));
    }
    Ok(Pose::from_parts(
        Vector::from_array(translation),
        q.normalize(),
    ))
}

fn check_material(m: &Material) -> Result<(), WorldError> {
    if !(m.density.is_finite() && m.density > 0.0) {
        return Err(WorldError::InvalidOption(
            "density must be finite and positive",
        ));
    }
    if !(m.strength.is_finite() && m.strength > 0.0) {
        return Err(WorldError::InvalidOption(
            "strength must be finite and positive",
        ));
    }
    if !(m.impulse_transfer.is_finite() && m.impulse_transfer >= 0.0) {
        return Err(WorldError::InvalidOption(
            "impulse_transfer must be finite and at least 0",
        ));
    }
    if !(m.cooldown.is_finite() && m.cooldown >= 0.0) {
        return Err(WorldError::InvalidOption(
            "cooldown must be finite and at least 0",
        ));
    }
    let ok = match &m.breakage {
        Breakage::Planar { pieces, radius, .. } => {
            *pieces >= 1 && radius.is_finite() && *radius >= 0.0
        }
        Breakage::Voronoi {
            pieces,
            radius,
            falloff,
        } => {
            *pieces >= 1
                && radius.is_finite()
                && *radius > 0.0
                && falloff.is_finite()
                && *falloff >= 0.0
        }
        Breakage::Glass { radius, .. } => radius.is_finite() && *radius > 0.0,
        Breakage::Prefractured(f) => !f.is_empty(),
    };
    if !ok {
        return Err(WorldError::InvalidOption(
            "breakage: pieces must be at least 1, radii finite and positive, fragments given",
        ));
    }
    Ok(())
}

impl DestructionWorld {
    /// An empty world.
    ///
    /// # Errors
    /// [`WorldError::InvalidOption`] for a non-finite gravity or a step that is not
    /// finite and positive.
    pub fn new(options: WorldOptions) -> Result<DestructionWorld, WorldError> {
        if !finite3(options.gravity) {
            return Err(WorldError::InvalidOption("gravity must be finite"));
        }
        if !(options.dt.is_finite() && options.dt > 0.0) {
            return Err(WorldError::InvalidOption("dt must be finite and positive"));
        }
        if options.fracture_delay > 3 {
            return Err(WorldError::InvalidOption(
                "fracture_delay must be 0 to 3 steps",
            ));
        }
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::from_array(options.gravity);
        physics.integration_parameters.dt = options.dt;
        Ok(DestructionWorld {
            physics,
            hits: HitCollector::default(),
            objects: BTreeMap::new(),
            by_collider: HashMap::new(),
            next_id: 1,
            queue: VecDeque::new(),
            jobs: Vec::new(),
            options,
            time: 0.0,
            steps: 0,
            events: Vec::new(),
            decal_count: 0,
            structures: BTreeMap::new(),
            node_of: HashMap::new(),
            next_structure: 1,
            latent: BTreeMap::new(),
        })
    }

    /// The world's options.
    pub fn options(&self) -> &WorldOptions {
        &self.options
    }

    /// Seconds simulated so far.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The Rapier world, to read (bodies, colliders, queries).
    pub fn physics(&self) -> &PhysicsWorld {
        &self.physics
    }

    pub(crate) fn insert(
        &mut self,
        kind: ObjectKind,
        body: RigidBody,
        shapes: Vec<SharedShape>,
        pieces: Vec<Arc<Fragment>>,
        material: Option<Arc<Material>>,
        mass: f64,
    ) -> ObjectId {
        // Report forces from half the strength on, for decals; fracture checks the
        // strength itself.
        let style = match &material {
            Some(m) => ColliderStyle {
                friction: m.friction,
                restitution: m.restitution,
                force_events: Some(m.strength * 0.5),
            },
            None => ColliderStyle {
                friction: 0.6,
                restitution: 0.1,
                force_events: None,
            },
        };
        self.insert_styled(kind, body, shapes, pieces, material, mass, style)
    }

    /// [`DestructionWorld::insert`] with colliders of `style`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn insert_styled(
        &mut self,
        kind: ObjectKind,
        body: RigidBody,
        shapes: Vec<SharedShape>,
        pieces: Vec<Arc<Fragment>>,
        material: Option<Arc<Material>>,
        mass: f64,
        style: ColliderStyle,
    ) -> ObjectId {
        let id = ObjectId(self.next_id);
        self.next_id += 1;
        let handle = self.physics.insert_body(body);
        let (friction, restitution, threshold) =
            (style.friction, style.restitution, style.force_events);
        let mut colliders = Vec::with_capacity(shapes.len());
        for shape in shapes {
            let mut b = ColliderBuilder::new(shape)
                .density(0.0)
                .friction(friction)
                .restitution(restitution);
            if kind == ObjectKind::Fragment {
                let groups = self.options.debris.groups();
                b = b.collision_groups(groups).solver_groups(groups);
            }
            if let Some(t) = threshold {
                b = b
                    .active_events(ActiveEvents::CONTACT_FORCE_EVENTS)
                    .contact_force_event_threshold(t);
            }
            let c = self.physics.insert_collider(b, Some(handle));
            self.by_collider.insert(c, id);
            colliders.push(c);
        }
        let local_com = pieces_com(&pieces);
        self.objects.insert(
            id,
            Object {
                kind,
                body: handle,
                colliders,
                local_com,
                pieces,
                material,
                mass,
                born: self.time,
                asleep: 0.0,
                damage: None,
                decals: ObjectDecals {
                    decals: VecDeque::new(),
                },
                structure: None,
            },
        );
        self.events.push(WorldEvent::Added(id));
        id
    }

    /// Adds a fixed box (centre, half extents) that never breaks: floors and walls.
    ///
    /// # Errors
    /// [`WorldError::InvalidOption`] for a non-finite centre or half extents that are not
    /// finite and positive.
    pub fn add_static_box(
        &mut self,
        center: [f32; 3],
        half_extents: [f32; 3],
    ) -> Result<ObjectId, WorldError> {
        if !finite3(center) || !half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
            return Err(WorldError::InvalidOption(
                "a box needs a finite centre and positive half extents",
            ));
        }
        let h = half_extents;
        let mesh = builtin::cube(2.0)
            .map_positions(|p| [p[0] * h[0], p[1] * h[1], p[2] * h[2]])
            .map_err(|_| WorldError::InvalidOption("box too large"))?;
        let solid = Solid::new(mesh).map_err(WorldError::Mesh)?;
        let body = RigidBodyBuilder::fixed()
            .translation(Vector::from_array(center))
            .build();
        let shape = SharedShape::cuboid(h[0], h[1], h[2]);
        Ok(self.insert(
            ObjectKind::Static,
            body,
            vec![shape],
            vec![Arc::new(Fragment::whole(solid))],
            None,
            0.0,
        ))
    }

    /// Adds a destructible object: `solid` in its own frame, placed at `translation` and
    /// `rotation` (a quaternion x, y, z, w).
    ///
    /// # Errors
    /// [`WorldError`] for bad options or a mesh that gets no collider.
    pub fn add_destructible(
        &mut self,
        solid: Solid,
        translation: [f32; 3],
        rotation: [f32; 4],
        motion: Motion,
        material: Material,
    ) -> Result<ObjectId, WorldError> {
        let pose = pose_of(translation, rotation)?;
        check_material(&material)?;
        let whole = Fragment::whole(solid);
        let shapes = fragment_shapes(&whole, &material.collider).ok_or(WorldError::NoCollider)?;
        let mass = whole.mass.volume * material.density;
        let body = match motion {
            Motion::Dynamic => RigidBodyBuilder::dynamic(),
            Motion::Fixed => RigidBodyBuilder::fixed(),
        }
        .pose(pose)
        .additional_mass_properties(fragment_mass(&whole, material.density))
        .build();
        Ok(self.insert(
            ObjectKind::Destructible,
            body,
            shapes,
            vec![Arc::new(whole)],
            Some(Arc::new(material)),
            mass,
        ))
    }

    /// Adds an object that swaps to its next prepared model at each health threshold
    /// (thesis 2) and breaks by its material when its health runs out.
    ///
    /// # Errors
    /// [`WorldError`] for bad options (no model, thresholds not one fewer than the
    /// models or not decreasing in `(0, health)`), or a model that gets no collider.
    pub fn add_damageable(
        &mut self,
        states: DamageStates,
        translation: [f32; 3],
        rotation: [f32; 4],
        motion: Motion,
        material: Material,
    ) -> Result<ObjectId, WorldError> {
        if states.models.is_empty() || states.thresholds.len() + 1 != states.models.len() {
            return Err(WorldError::InvalidOption(
                "damage states need one threshold fewer than models",
            ));
        }
        let valid = states.health.is_finite()
            && states.health > 0.0
            && states.thresholds.windows(2).all(|w| w[0] > w[1])
            && states
                .thresholds
                .iter()
                .all(|t| t.is_finite() && *t > 0.0 && *t < states.health);
        if !valid {
            return Err(WorldError::InvalidOption(
                "damage thresholds must decrease within (0, health)",
            ));
        }
        let first = states.models[0].clone();
        let health = states.health;
        let id = self.add_destructible(first, translation, rotation, motion, material)?;
        if let Some(o) = self.objects.get_mut(&id) {
            o.damage = Some((Arc::new(states), health, 0));
        }
        Ok(id)
    }

    /// Adds a projectile: a ball with continuous collision detection.
    ///
    /// # Errors
    /// [`WorldError::InvalidOption`] for non-finite values or a radius or density that
    /// is not positive.
    pub fn spawn_projectile(
        &mut self,
        origin: [f32; 3],
        velocity: [f32; 3],
        radius: f32,
        density: f32,
    ) -> Result<ObjectId, WorldError> {
        let valid = finite3(origin)
            && finite3(velocity)
            && radius.is_finite()
            && radius > 0.0
            && density.is_finite()
            && density > 0.0;
        if !valid {
            return Err(WorldError::InvalidOption(
                "a projectile needs finite values and a positive radius and density",
            ));
        }
        let mesh = builtin::uv_sphere(radius, 16, 8);
        let solid = Solid::new(mesh).map_err(WorldError::Mesh)?;
        let speed = Vector::from_array(velocity).length();
        let whole = Fragment::whole(solid);
        let volume = 4.0 / 3.0 * std::f64::consts::PI * (radius as f64).powi(3);
        let mass = volume * density as f64;
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::from_array(origin))
            .linvel(Vector::from_array(velocity))
            .ccd_enabled(true)
            // Predictive contacts a step ahead as well: the shape-cast CCD alone stops a
            // ball at a thin pane's face, but the next step's solver can push it through.
            .soft_ccd_prediction(speed * self.options.dt)
            .additional_mass_properties(MassProperties::from_ball(density, radius))
            .build();
        Ok(self.insert(
            ObjectKind::Projectile,
            body,
            vec![SharedShape::ball(radius)],
            vec![Arc::new(whole)],
            None,
            mass,
        ))
    }

    /// Hits `object` at `point` (world frame) with `impulse`, as a contact of the
    /// material's strength would: a destructible breaks at the next step (the per-step
    /// budget applies), a damageable one loses one unit of health.
    ///
    /// # Errors
    /// [`WorldError::UnknownObject`], or [`WorldError::InvalidOption`] for non-finite values.
    pub fn break_at(
        &mut self,
        object: ObjectId,
        point: [f32; 3],
        impulse: [f32; 3],
    ) -> Result<(), WorldError> {
        let strength = self
            .objects
            .get(&object)
            .ok_or(WorldError::UnknownObject(object))?
            .material
            .as_ref()
            .map_or(0.0, |m| m.strength);
        self.hit(object, point, impulse, strength)
    }

    /// Hits `object` at `point` (world frame) with `impulse` and a contact force of
    /// `force`, as a contact would: a decal from half its material's strength, damage or
    /// a fracture from the strength on.
    ///
    /// # Errors
    /// [`WorldError::UnknownObject`], or [`WorldError::InvalidOption`] for non-finite values
    /// or a negative force.
    pub fn hit(
        &mut self,
        object: ObjectId,
        point: [f32; 3],
        impulse: [f32; 3],
        force: f32,
    ) -> Result<(), WorldError> {
        if !(finite3(point) && finite3(impulse) && force.is_finite() && force >= 0.0) {
            return Err(WorldError::InvalidOption(
                "point and impulse must be finite, force finite and at least 0",
            ));
        }
        if !self.objects.contains_key(&object) {
            return Err(WorldError::UnknownObject(object));
        }
        let impulse = Vector::from_array(impulse);
        self.handle_hit(
            object,
            Hit {
                collider: ColliderHandle::invalid(),
                other: ColliderHandle::invalid(),
                force,
                impulse,
                point: Vector::from_array(point),
                push: impulse.normalize_or_zero(),
            },
        );
        Ok(())
    }

    /// Sets an object's linear velocity (of its centre of mass) and angular velocity.
    ///
    /// # Errors
    /// [`WorldError::UnknownObject`], or [`WorldError::InvalidOption`] for non-finite values.
    pub fn set_velocity(
        &mut self,
        object: ObjectId,
        linvel: [f32; 3],
        angvel: [f32; 3],
    ) -> Result<(), WorldError> {
        if !finite3(linvel) || !finite3(angvel) {
            return Err(WorldError::InvalidOption("velocities must be finite"));
        }
        let o = self
            .objects
            .get(&object)
            .ok_or(WorldError::UnknownObject(object))?;
        let b = &mut self.physics.bodies[o.body];
        b.set_linvel(Vector::from_array(linvel), true);
        b.set_angvel(Vector::from_array(angvel), true);
        Ok(())
    }

    /// Leaves a decal on `object` at `point`, facing `normal` (world frame), in the style
    /// of its material (or `style` if given). Returns whether the decal hit its surface.
    ///
    /// # Errors
    /// [`WorldError::UnknownObject`], or [`WorldError::InvalidOption`] for bad values or
    /// an object with no decal style.
    pub fn add_decal(
        &mut self,
        object: ObjectId,
        point: [f32; 3],
        normal: [f32; 3],
        style: Option<crate::DecalStyle>,
    ) -> Result<bool, WorldError> {
        if !finite3(point) || !finite3(normal) {
            return Err(WorldError::InvalidOption(
                "decal point and normal must be finite",
            ));
        }
        let o = self
            .objects
            .get(&object)
            .ok_or(WorldError::UnknownObject(object))?;
        let style = style
            .or_else(|| o.material.as_ref().and_then(|m| m.decals))
            .ok_or(WorldError::InvalidOption("the object has no decal style"))?;
        let pose = *self.physics.bodies[o.body].position();
        let c = pose.inverse_transform_point(Vector::from_array(point));
        let n = pose.inverse_transform_vector(Vector::from_array(normal));
        let options = DecalOptions {
            center: c.to_array().map(f64::from),
            normal: n.to_array().map(f64::from),
            size: style.size,
            depth: style.depth,
            rotation: (self.decal_count as f64 * 2.399963).rem_euclid(std::f64::consts::TAU),
            ..Default::default()
        };
        let mut decal = Decal::default();
        for piece in &o.pieces {
            let d = project_decal(piece.mesh(), &options)
                .map_err(|_| WorldError::InvalidOption("decal options"))?;
            let base = decal.positions.len() as u32;
            decal.positions.extend(d.positions);
            decal.normals.extend(d.normals);
            decal.uvs.extend(d.uvs);
            decal.indices.extend(d.indices.iter().map(|i| i + base));
        }
        if decal.is_empty() {
            return Ok(false);
        }
        self.decal_count = self.decal_count.wrapping_add(1);
        let o = self.objects.get_mut(&object).expect("looked up above");
        let q = &mut o.decals.decals;
        q.push_back(decal);
        while q.len() > style.max_per_object.max(1) {
            q.pop_front();
        }
        self.events.push(WorldEvent::Decal(object));
        Ok(true)
    }

    fn enqueue(&mut self, p: Pending) {
        if let Some(q) = self.queue.iter_mut().find(|q| q.object == p.object) {
            if p.force > q.force {
                *q = p;
            }
        } else {
            self.queue.push_back(p);
        }
    }

    /// Advances the world by one step: Rapier's step, then the impacts' consequences
    /// (decals, damage, fractures within the budget, or fracture jobs started and those
    /// due swapped in), then debris removal.
    pub fn step(&mut self) -> StepReport {
        let frame = Instant::now();
        self.steps += 1;
        let mut report = StepReport {
            step: self.steps,
            ..Default::default()
        };
        let t0 = Instant::now();
        self.physics.step_with_events(&(), &self.hits);
        report.physics_ms = t0.elapsed().as_secs_f64() * 1e3;
        self.time += self.options.dt as f64;
        let mut hits = self.hits.take();
        self.wake_struck_structures(&mut hits);
        let hits = self.step_structures(hits, &mut report);
        self.handle_hits(&hits);
        let t1 = Instant::now();
        self.finish_due_jobs(&mut report);
        let budget = self.options.budgets.fractures_per_step;
        if self.options.fracture_delay == 0 {
            let mut done = 0;
            while done < budget {
                let Some(p) = self.queue.pop_front() else {
                    break;
                };
                if let Some(r) = self.fracture_object(p, &mut report) {
                    report.culled_mass += r.culled_mass;
                    report.fractures.push(r);
                    done += 1;
                }
            }
        } else {
            while report.jobs_started.len() < budget {
                let Some(p) = self.queue.pop_front() else {
                    break;
                };
                if let Some((work, piece)) = self.work_for(&p) {
                    let material = work.material.clone();
                    let pool = self.options.parallel;
                    self.jobs.push(Job {
                        pending: p,
                        piece,
                        material,
                        due: self.steps + self.options.fracture_delay as u64,
                        running: Running::start(work, pool),
                    });
                    report.jobs_started.push(p.object);
                }
            }
        }
        report.fracture_ms = t1.elapsed().as_secs_f64() * 1e3;
        report.queued = self.queue.len();
        report.jobs_in_flight = self.jobs.len();
        report.removed += self.remove_debris();
        self.count(&mut report);
        report.frame_ms = frame.elapsed().as_secs_f64() * 1e3;
        report
    }

    /// Swaps in the fragments of the jobs due at this step, in the order they started.
    fn finish_due_jobs(&mut self, report: &mut StepReport) {
        if !self.jobs.iter().any(|j| j.due <= self.steps) {
            return;
        }
        let steps = self.steps;
        let (due, later): (Vec<Job>, Vec<Job>) = std::mem::take(&mut self.jobs)
            .into_iter()
            .partition(|j| j.due <= steps);
        self.jobs = later;
        for job in due {
            let (outcome, waited) = job.running.finish();
            report.wait_ms += waited;
            if let Some(r) = self.apply(job.pending, &job.piece, job.material, outcome, report) {
                report.culled_mass += r.culled_mass;
                report.fractures.push(r);
            }
        }
    }

    fn count(&self, r: &mut StepReport) {
        r.bodies = self.physics.bodies.len();
        for st in self.structures.values() {
            r.bonds += st.solver.graph().alive_bond_count();
            r.bonds_broken += st.broken;
            r.islands += st.objects.len();
        }
        for o in self.objects.values() {
            if o.kind == ObjectKind::Fragment {
                r.fragments += 1;
                if !self.physics.bodies[o.body].is_sleeping() {
                    r.active_fragments += 1;
                }
            }
            r.triangles += o
                .pieces
                .iter()
                .map(|p| p.mesh().triangle_count())
                .sum::<usize>();
        }
    }

    fn handle_hits(&mut self, hits: &[Hit]) {
        // The strongest hit per object.
        let mut strongest: BTreeMap<ObjectId, Hit> = BTreeMap::new();
        for h in hits {
            let Some(&id) = self.by_collider.get(&h.collider) else {
                continue;
            };
            let e = strongest.entry(id).or_insert(*h);
            if h.force > e.force {
                *e = *h;
            }
        }
        for (id, h) in strongest {
            self.handle_hit(id, h);
        }
    }

    /// A hit's consequences for one object: decal, damage, queued fracture.
    fn handle_hit(&mut self, id: ObjectId, h: Hit) {
        let Some(o) = self.objects.get(&id) else {
            return;
        };
        let Some(material) = o.material.clone() else {
            return;
        };
        if material.decals.is_some() && h.force >= material.strength * 0.5 && h.push != Vector::ZERO
        {
            let _ = self.add_decal(id, h.point.to_array(), (-h.push).to_array(), None);
        }
        if h.force < material.strength {
            return;
        }
        let o = self.objects.get_mut(&id).expect("present");
        if let Some((states, health, model)) = &mut o.damage {
            *health -= h.force / material.strength;
            let next = states
                .thresholds
                .iter()
                .take_while(|t| *health <= **t)
                .count();
            let (states, health, changed) = (states.clone(), *health, next != *model);
            if changed {
                self.swap_model(id, &states, next);
            }
            if health > 0.0 {
                return;
            }
            if let Some(o) = self.objects.get_mut(&id) {
                o.damage = None;
            }
        }
        let in_flight = self.jobs.iter().any(|j| j.pending.object == id);
        if !in_flight && self.objects[&id].breakable(self.time) {
            self.enqueue(Pending {
                object: id,
                point: h.point,
                impulse: h.impulse,
                force: h.force,
            });
        }
    }

    fn swap_model(&mut self, id: ObjectId, states: &DamageStates, model: usize) {
        let Some(o) = self.objects.get(&id) else {
            return;
        };
        let Some(material) = o.material.clone() else {
            return;
        };
        let whole = Fragment::whole(states.models[model].clone());
        let Some(shapes) = fragment_shapes(&whole, &material.collider) else {
            return;
        };
        let body = o.body;
        let old = o.colliders.clone();
        for c in old {
            self.physics.remove_collider(c);
            self.by_collider.remove(&c);
        }
        let mut colliders = Vec::new();
        for shape in shapes {
            let b = ColliderBuilder::new(shape)
                .density(0.0)
                .friction(material.friction)
                .restitution(material.restitution)
                .active_events(ActiveEvents::CONTACT_FORCE_EVENTS)
                .contact_force_event_threshold(material.strength * 0.5);
            let c = self.physics.insert_collider(b, Some(body));
            self.by_collider.insert(c, id);
            colliders.push(c);
        }
        self.physics.bodies[body]
            .set_additional_mass_properties(fragment_mass(&whole, material.density), true);
        let o = self.objects.get_mut(&id).expect("present");
        o.mass = whole.mass.volume * material.density;
        o.colliders = colliders;
        o.pieces = vec![Arc::new(whole)];
        o.local_com = pieces_com(&o.pieces);
        o.decals.decals.clear();
        if let Some((_, _, m)) = &mut o.damage {
            *m = model;
        }
        self.events.push(WorldEvent::MeshChanged(id));
    }

    fn method(&self, material: &Material, local: Vector, fragment: &Fragment) -> Option<Method> {
        let seed = self.options.seed ^ fragment.id.rotate_left(17) ^ self.steps;
        let point = local.to_array().map(f64::from);
        let parallel = self.options.parallel;
        Some(match &material.breakage {
            Breakage::Planar {
                pieces,
                radius,
                axes,
            } => Method::Planar(PlanarOptions {
                pieces: *pieces,
                seed,
                point: if *radius > 0.0 {
                    CutPoint::NearImpact {
                        point,
                        radius: *radius,
                    }
                } else {
                    CutPoint::Impact(point)
                },
                normals: if axes.iter().all(|a| *a) {
                    Normals::Random
                } else {
                    Normals::Axes {
                        x: axes[0],
                        y: axes[1],
                        z: axes[2],
                    }
                },
                caps: CapOptions::default(),
                parallel,
                ..Default::default()
            }),
            Breakage::Voronoi {
                pieces,
                radius,
                falloff,
            } => Method::Voronoi(VoronoiOptions {
                sites: Sites::Radial {
                    count: *pieces,
                    point,
                    radius: *radius,
                    falloff: *falloff,
                },
                seed,
                caps: CapOptions::default(),
                parallel,
            }),
            Breakage::Glass { pattern, radius } => Method::Glass(
                (**pattern).clone(),
                GlassOptions {
                    impact: point,
                    radius: *radius,
                    rotation: (seed % 6283) as f64 * 1e-3,
                    parallel,
                    ..Default::default()
                },
            ),
            Breakage::Prefractured(_) => return None,
        })
    }

    /// What a fracture of `p`'s object needs, owned (and the piece it breaks); `None`
    /// when the object cannot break now.
    fn work_for(&self, p: &Pending) -> Option<(Work, Arc<Fragment>)> {
        let o = self.objects.get(&p.object)?;
        let material = o.material.clone()?;
        if o.pieces.len() != 1 {
            return None;
        }
        let piece = o.pieces[0].clone();
        let pose = *self.physics.bodies[o.body].position();
        let local = pose.inverse_transform_point(p.point);
        let method = match &material.breakage {
            Breakage::Prefractured(_) => None,
            _ => Some(self.method(&material, local, &piece)?),
        };
        let budgets = self.options.budgets;
        let cull_below = if budgets.tiny == TinyFragments::Cull {
            piece.mass.volume * budgets.tiny_volume
        } else {
            0.0
        };
        let work = Work {
            piece: piece.clone(),
            material,
            method,
            parallel: self.options.parallel,
            cull_below,
        };
        Some((work, piece))
    }

    /// Breaks `p`'s object in this step.
    fn fracture_object(&mut self, p: Pending, report: &mut StepReport) -> Option<FractureReport> {
        let (work, piece) = self.work_for(&p)?;
        let material = work.material.clone();
        let outcome = work.run();
        self.apply(p, &piece, material, outcome, report)
    }

    /// Replaces `p`'s object by the fragments of `outcome`, at its pose and velocity of
    /// this step; nothing if the object is gone or no longer holds `piece`.
    fn apply(
        &mut self,
        p: Pending,
        piece: &Arc<Fragment>,
        material: Arc<Material>,
        outcome: Outcome,
        report: &mut StepReport,
    ) -> Option<FractureReport> {
        let o = self.objects.get(&p.object)?;
        if o.pieces.len() != 1 || !Arc::ptr_eq(&o.pieces[0], piece) {
            return None;
        }
        if outcome.refused {
            report.refused += 1;
            return None;
        }
        let (fragments, mut shapes) = outcome.broken?;
        let fracture_ms = outcome.fracture_ms;
        let body = &self.physics.bodies[o.body];
        let pose = *body.position();
        let (v, w) = (body.linvel(), body.angvel());
        let com = body.center_of_mass();
        let parent_mass = o.mass;
        let local = pose.inverse_transform_point(p.point);
        let t1 = Instant::now();
        // Tiny fragments, and which large sibling each merges into.
        let budgets = self.options.budgets;
        let tiny_below = piece.mass.volume * budgets.tiny_volume;
        let is_tiny: Vec<bool> = fragments
            .iter()
            .map(|f| budgets.tiny != TinyFragments::Keep && f.mass.volume < tiny_below)
            .collect();
        let large: Vec<usize> = (0..fragments.len()).filter(|&i| !is_tiny[i]).collect();
        if large.is_empty() {
            report.refused += 1;
            return None;
        }
        // The fragment cap: make room by removing the oldest fragments.
        let alive = self
            .objects
            .values()
            .filter(|o| o.kind == ObjectKind::Fragment)
            .count()
            - usize::from(self.objects[&p.object].kind == ObjectKind::Fragment);
        if large.len() > budgets.max_fragments {
            report.refused += 1;
            return None;
        }
        let excess = (alive + large.len()).saturating_sub(budgets.max_fragments);
        if excess > 0 {
            report.removed += self.remove_oldest_fragments(excess, p.object);
        }
        // Colliders: shapes per large fragment; tiny ones join the nearest large one.
        let mut groups: Vec<Vec<usize>> = large.iter().map(|&i| vec![i]).collect();
        let mut culled_mass = 0.0;
        let mut tiny = 0;
        for i in 0..fragments.len() {
            if !is_tiny[i] {
                continue;
            }
            tiny += 1;
            match budgets.tiny {
                TinyFragments::Cull => culled_mass += fragments[i].mass.volume * material.density,
                _ => {
                    let c = fragments[i].mass.centroid;
                    let nearest = (0..large.len())
                        .min_by(|&a, &b| {
                            let da = dist2(fragments[large[a]].mass.centroid, c);
                            let db = dist2(fragments[large[b]].mass.centroid, c);
                            da.total_cmp(&db)
                        })
                        .expect("some large fragment");
                    groups[nearest].push(i);
                }
            }
        }
        // The share of the impact's impulse: by mass, more for fragments near the impact.
        let j = p.impulse * material.impulse_transfer;
        let reach = (piece.size() * 0.25).max(1e-9);
        let weights: Vec<f64> = groups
            .iter()
            .map(|g| {
                g.iter()
                    .map(|&i| {
                        let f = &fragments[i];
                        let d = dist2(f.mass.centroid, local.to_array().map(f64::from)).sqrt();
                        f.mass.volume * material.density / (1.0 + d / reach)
                    })
                    .sum()
            })
            .collect();
        let total_weight: f64 = weights.iter().sum();
        let mut made = Vec::with_capacity(groups.len());
        let mut mass_after = 0.0;
        let mut momentum_after = [0.0f64; 3];
        let mut pieces_left = Vec::new();
        // Each fragment's shapes, made with it; a group takes its members'.
        let shapes_of: Vec<Vec<SharedShape>> = groups
            .iter()
            .map(|g| {
                g.iter()
                    .filter_map(|&i| shapes[i].take())
                    .flatten()
                    .collect()
            })
            .collect();
        for ((g, weight), shapes) in groups.iter().zip(&weights).zip(shapes_of) {
            let mut mp = MassProperties::default();
            let mut mass = 0.0;
            for &i in g {
                let f = &fragments[i];
                mp += fragment_mass(f, material.density);
                mass += f.mass.volume * material.density;
            }
            if shapes.is_empty() {
                // No volume to collide with: the fragment is culled.
                culled_mass += mass;
                continue;
            }
            let com_f = pose.transform_point(mp.local_com);
            let dv = if total_weight > 0.0 && mass > 0.0 {
                j * ((weight / total_weight) / mass) as f32
            } else {
                Vector::ZERO
            };
            let linvel = v + w.cross(com_f - com) + dv;
            let rb = RigidBodyBuilder::dynamic()
                .pose(pose)
                .linvel(linvel)
                .angvel(w)
                .additional_mass_properties(mp)
                .build();
            let pieces: Vec<Arc<Fragment>> =
                g.iter().map(|&i| Arc::new(fragments[i].clone())).collect();
            for k in 0..3 {
                momentum_after[k] += mass * linvel[k] as f64;
            }
            mass_after += mass;
            pieces_left.push((rb, shapes, pieces, mass));
        }
        let momentum_before = [0, 1, 2].map(|k| parent_mass * v[k] as f64);
        // The parent goes in the same step as its fragments come.
        self.remove_object(p.object);
        for (rb, shapes, pieces, mass) in pieces_left {
            let id = self.insert(
                ObjectKind::Fragment,
                rb,
                shapes,
                pieces,
                Some(material.clone()),
                mass,
            );
            made.push(id);
        }
        Some(FractureReport {
            object: p.object,
            fragments: made,
            tiny,
            mass_before: parent_mass,
            mass_after,
            culled_mass,
            momentum_before,
            momentum_after,
            impulse_added: j.to_array().map(f64::from),
            fracture_ms,
            collider_ms: outcome.shape_ms + t1.elapsed().as_secs_f64() * 1e3,
        })
    }

    pub(crate) fn remove_object(&mut self, id: ObjectId) -> bool {
        let Some(o) = self.objects.remove(&id) else {
            return false;
        };
        self.latent.remove(&id);
        for c in &o.colliders {
            self.by_collider.remove(c);
            self.node_of.remove(c);
        }
        if let Some(structure) = o.structure.and_then(|s| self.structures.get_mut(&s)) {
            structure.objects.retain(|_, object| *object != id);
        }
        self.physics.remove_body_with_colliders(o.body, true);
        self.events.push(WorldEvent::Removed(id));
        true
    }

    /// Removes a world object and its body.
    ///
    /// # Errors
    /// [`WorldError::UnknownObject`].
    pub fn remove(&mut self, id: ObjectId) -> Result<(), WorldError> {
        if self.remove_object(id) {
            Ok(())
        } else {
            Err(WorldError::UnknownObject(id))
        }
    }

    fn remove_oldest_fragments(&mut self, n: usize, keep: ObjectId) -> usize {
        // Ids grow with creation, so the smallest fragment ids are the oldest.
        let oldest: Vec<ObjectId> = self
            .objects
            .iter()
            .filter(|(id, o)| o.kind == ObjectKind::Fragment && **id != keep)
            .map(|(id, _)| *id)
            .take(n)
            .collect();
        oldest.iter().filter(|id| self.remove_object(**id)).count()
    }

    fn remove_debris(&mut self) -> usize {
        let b = self.options.budgets;
        let dt = self.options.dt;
        let mut gone = Vec::new();
        for (id, o) in self.objects.iter_mut() {
            if o.kind != ObjectKind::Fragment {
                continue;
            }
            let body = &self.physics.bodies[o.body];
            let resting = body.is_sleeping()
                || (body.linvel().length() < b.rest_speed && body.angvel().length() < b.rest_spin);
            if resting {
                o.asleep += dt;
            } else {
                o.asleep = 0.0;
            }
            let slept = b.remove_after_sleep.is_some_and(|s| o.asleep >= s);
            let old = b.lifetime.is_some_and(|l| self.time - o.born >= l as f64);
            if slept || old {
                gone.push(*id);
            }
        }
        gone.iter().filter(|id| self.remove_object(**id)).count()
    }

    /// The changes to the set of objects since the last call.
    pub fn drain_events(&mut self) -> Vec<WorldEvent> {
        std::mem::take(&mut self.events)
    }

    /// The objects, in id order.
    pub fn objects(&self) -> impl Iterator<Item = ObjectView<'_>> + '_ {
        self.objects.iter().map(|(id, o)| self.view(*id, o))
    }

    /// One object.
    pub fn object(&self, id: ObjectId) -> Option<ObjectView<'_>> {
        self.objects.get(&id).map(|o| self.view(id, o))
    }

    fn view<'a>(&'a self, id: ObjectId, o: &'a Object) -> ObjectView<'a> {
        let body = &self.physics.bodies[o.body];
        let pose = body.position();
        ObjectView {
            id,
            body: o.body,
            kind: o.kind,
            pose: (pose.translation.to_array(), pose.rotation.to_array()),
            linvel: body.linvel().to_array(),
            mass: o.mass,
            center_of_mass: pose.transform_point(o.local_com).to_array(),
            depth: o.pieces.first().map_or(0, |p| p.depth),
            meshes: o.pieces.iter().map(|p| p.mesh()).collect(),
            decals: o.decals.decals.iter().collect(),
            sleeping: body.is_sleeping(),
            damage: o.damage.as_ref().map(|(_, h, m)| (*h, *m)),
        }
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// Whether the world has no object.
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// Writes every object's id into `ids` and its pose (x, y, z, qx, qy, qz, qw) into
    /// `poses`, in id order, reusing their storage: one call a frame, no copy per body.
    pub fn write_poses(&self, ids: &mut Vec<u64>, poses: &mut Vec<f32>) {
        ids.clear();
        poses.clear();
        for (id, o) in &self.objects {
            let p = self.physics.bodies[o.body].position();
            ids.push(id.0);
            poses.extend(p.translation.to_array());
            poses.extend(p.rotation.to_array());
        }
    }

    /// Total mass of the objects that move (from exact volumes).
    pub fn total_mass(&self) -> f64 {
        self.objects.values().map(|o| o.mass).sum()
    }

    /// A hash of the world's state: every object's id, kind, pose and velocities, bit for
    /// bit. Equal hashes mean equal worlds, as far as one can tell.
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv::default();
        for (id, o) in &self.objects {
            let b = &self.physics.bodies[o.body];
            h.u64(id.0);
            h.u64(o.kind as u64);
            h.u64(o.pieces.len() as u64);
            let p = b.position();
            for x in p
                .translation
                .to_array()
                .into_iter()
                .chain(p.rotation.to_array())
                .chain(b.linvel().to_array())
                .chain(b.angvel().to_array())
            {
                h.u64(x.to_bits() as u64);
            }
        }
        for (id, st) in &self.structures {
            h.u64(id.0);
            for health in st.solver.health() {
                h.u64(health.to_bits());
            }
        }
        h.0
    }
}

/// The volume-weighted centroid of `pieces`.
fn pieces_com(pieces: &[Arc<Fragment>]) -> Vector {
    let mut c = [0.0f64; 3];
    let mut v = 0.0;
    for p in pieces {
        for k in 0..3 {
            c[k] += p.mass.centroid[k] * p.mass.volume;
        }
        v += p.mass.volume;
    }
    if v.abs() > 0.0 {
        Vector::new((c[0] / v) as f32, (c[1] / v) as f32, (c[2] / v) as f32)
    } else {
        Vector::ZERO
    }
}

fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]) * (a[k] - b[k])).sum()
}

/// FNV-1a, 64 bits.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}
