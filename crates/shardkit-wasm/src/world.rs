//! The destruction world for JS: `shardkit_rapier::DestructionWorld`, or one of its named
//! scenes, behind the class `World`.
//!
//! Bindings only: each method checks and translates its arguments (`world_options`) and
//! calls the world. Poses cross without a copy per body: `writePoses()` fills two
//! buffers in wasm memory once a frame (7 floats per object: position, then rotation as
//! x, y, z, w; and the objects' ids as u64), which JS reads through typed-array views
//! made from `posesPointer`, `idsPointer` and `wasmMemory()`, rebuilt only when the
//! pointers move or the memory grows.

use crate::bindings::{JsSolid, PackedMeshes};
use crate::error::BindError;
use crate::options::check_keys;
use crate::packed::Packed;
use crate::structure_options as structure;
use crate::value::{self, Value};
use crate::world_options::{self as opts, MAX_COORDINATE, MAX_FORCE};
use crate::world_report::{flat_events, DecalMeshes, ObjectInfo, StepReport};
use shardkit::Solid;
use shardkit_rapier::{
    DamageStates, DestructionWorld, ObjectId, Scene, StructureOnHit, StructureParts, SCENE_NAMES,
};
use wasm_bindgen::prelude::*;

enum Inner {
    World(DestructionWorld),
    /// A named scene; `scripted`: its scripted actions (shots at given steps) run.
    Scene {
        scene: Scene,
        scripted: bool,
    },
}

/// A destruction world (see the npm package's `World`, which wraps this one for
/// three.js). Object ids are positive integers, increasing, never reused.
#[wasm_bindgen]
pub struct World {
    inner: Inner,
    ids: Vec<u64>,
    poses: Vec<f32>,
}

/// wasm-bindgen's memory, for views into the pose buffers.
#[wasm_bindgen(js_name = wasmMemory)]
pub fn wasm_memory() -> JsValue {
    wasm_bindgen::memory()
}

/// The named scenes `World.scene` knows.
#[wasm_bindgen(js_name = sceneNames)]
pub fn scene_names() -> Vec<String> {
    SCENE_NAMES.iter().map(|s| s.to_string()).collect()
}

impl World {
    fn wrap(inner: Inner) -> World {
        World {
            inner,
            ids: Vec::new(),
            poses: Vec::new(),
        }
    }

    /// An empty world with options read from a [`Value`]: `{ gravity, dt, seed, budgets }`
    /// (the npm package's `WorldOptions`).
    ///
    /// # Errors
    /// [`crate::ErrorKind::Options`] naming the option.
    pub fn with_options(options: &Value) -> Result<World, BindError> {
        let o = opts::world_options(options)?;
        Ok(World::wrap(Inner::World(DestructionWorld::new(o)?)))
    }

    /// The world, to read.
    pub fn world(&self) -> &DestructionWorld {
        match &self.inner {
            Inner::World(w) => w,
            Inner::Scene { scene, .. } => &scene.world,
        }
    }

    fn world_mut(&mut self) -> &mut DestructionWorld {
        match &mut self.inner {
            Inner::World(w) => w,
            Inner::Scene { scene, .. } => &mut scene.world,
        }
    }

    fn existing(&self, id: f64) -> Result<ObjectId, BindError> {
        let id = opts::object_id(id)?;
        if self.world().object(id).is_none() {
            return Err(shardkit_rapier::WorldError::UnknownObject(id).into());
        }
        Ok(id)
    }

    /// [`World::add_destructible`] with the material as a [`Value`].
    ///
    /// # Errors
    /// See [`World::add_destructible`].
    pub fn add_destructible_value(
        &mut self,
        solid: &JsSolid,
        position: &[f32],
        rotation: &[f32],
        motion: &str,
        material: &Value,
    ) -> Result<f64, BindError> {
        let (t, r, m) = placement(position, rotation, motion)?;
        opts::check_extent(solid.solid().mesh(), "the mesh")?;
        let material = opts::material(material, None)?;
        let id = self
            .world_mut()
            .add_destructible(solid.solid().clone(), t, r, m, material)?;
        Ok(id.0 as f64)
    }

    /// [`World::add_damageable`] with the material as a [`Value`].
    ///
    /// # Errors
    /// See [`World::add_damageable`].
    #[allow(clippy::too_many_arguments)]
    pub fn add_damageable_value(
        &mut self,
        models: Vec<JsSolid>,
        health: f32,
        thresholds: &[f32],
        position: &[f32],
        rotation: &[f32],
        motion: &str,
        material: &Value,
    ) -> Result<f64, BindError> {
        let (t, r, m) = placement(position, rotation, motion)?;
        let models: Vec<Solid> = models.into_iter().map(JsSolid::into_solid).collect();
        for (i, s) in models.iter().enumerate() {
            opts::check_extent(s.mesh(), &format!("model {i}"))?;
        }
        let health = opts::scalar(health, "health", 0.0, 1e9, true)?;
        for (i, t) in thresholds.iter().enumerate() {
            opts::scalar(*t, &format!("thresholds[{i}]"), 0.0, 1e9, true)?;
        }
        let states = DamageStates {
            models,
            thresholds: thresholds.to_vec(),
            health,
        };
        let material = opts::material(material, None)?;
        Ok(self
            .world_mut()
            .add_damageable(states, t, r, m, material)?
            .0 as f64)
    }

    /// [`World::add_prefractured`] with the material as a [`Value`].
    ///
    /// # Errors
    /// See [`World::add_prefractured`].
    pub fn add_prefractured_value(
        &mut self,
        whole: &JsSolid,
        fragments: Vec<JsSolid>,
        position: &[f32],
        rotation: &[f32],
        motion: &str,
        material: &Value,
    ) -> Result<f64, BindError> {
        let (t, r, m) = placement(position, rotation, motion)?;
        opts::check_extent(whole.solid().mesh(), "the whole mesh")?;
        let fragments =
            opts::prefractured_fragments(fragments.into_iter().map(JsSolid::into_solid).collect())?;
        let material = opts::material(material, Some(fragments))?;
        let id = self
            .world_mut()
            .add_destructible(whole.solid().clone(), t, r, m, material)?;
        Ok(id.0 as f64)
    }

    /// [`World::add_structure`] with the options as a [`Value`]: `{ material, anchors,
    /// anchorToStatics, bonds }` (`structure_options`'s; `anchorToStatics` is true
    /// unless `false`).
    ///
    /// # Errors
    /// See [`World::add_structure`].
    pub fn add_structure_value(
        &mut self,
        fragments: Vec<JsSolid>,
        position: &[f32],
        rotation: &[f32],
        options: &Value,
    ) -> Result<f64, BindError> {
        let (t, r) = (
            opts::point(position, "position")?,
            opts::quaternion(rotation, "rotation")?,
        );
        let options = opts::object_or_null(options, "options")?;
        check_keys(options, STRUCTURE_KEYS, "")?;
        let fragments: Vec<Solid> = fragments.into_iter().map(JsSolid::into_solid).collect();
        for (i, s) in fragments.iter().enumerate() {
            opts::check_extent(s.mesh(), &format!("fragment {i}"))?;
        }
        let parts = StructureParts {
            bonds: structure::bonds(options.get("bonds"), fragments.len())?,
            fragments,
            anchors: structure::anchors(options.get("anchors"))?,
            anchor_to_statics: anchor_to_statics(options)?,
        };
        let material =
            structure::structure_material(options.get("material").unwrap_or(&Value::Null))?;
        Ok(self.world_mut().add_structure(parts, t, r, material)?.0 as f64)
    }

    /// [`World::add_structure_on_hit`] with the options as a [`Value`]: `{ material,
    /// anchors, anchorToStatics, fracture }`, `fracture` being `fracture()`'s options.
    ///
    /// # Errors
    /// See [`World::add_structure_on_hit`].
    pub fn add_structure_on_hit_value(
        &mut self,
        solid: &JsSolid,
        position: &[f32],
        rotation: &[f32],
        options: &Value,
    ) -> Result<f64, BindError> {
        let (t, r) = (
            opts::point(position, "position")?,
            opts::quaternion(rotation, "rotation")?,
        );
        let options = opts::object_or_null(options, "options")?;
        check_keys(options, STRUCTURE_ON_HIT_KEYS, "")?;
        let solid = solid.solid().clone();
        opts::check_extent(solid.mesh(), "the mesh")?;
        let method = crate::options::method(
            options.get("fracture").unwrap_or(&Value::Null),
            solid.mesh(),
        )?;
        let parts = StructureOnHit {
            solid,
            method,
            anchors: structure::anchors(options.get("anchors"))?,
            anchor_to_statics: anchor_to_statics(options)?,
        };
        let material =
            structure::structure_material(options.get("material").unwrap_or(&Value::Null))?;
        Ok(self
            .world_mut()
            .add_structure_on_hit(parts, t, r, material)?
            .0 as f64)
    }

    /// [`World::add_decal`] with the style as a [`Value`] (`Null`: the material's).
    ///
    /// # Errors
    /// See [`World::add_decal`].
    pub fn add_decal_value(
        &mut self,
        id: f64,
        point: &[f32],
        normal: &[f32],
        style: &Value,
    ) -> Result<bool, BindError> {
        let id = self.existing(id)?;
        let p = opts::point(point, "point")?;
        let n = opts::point(normal, "normal")?;
        let style = match style {
            Value::Null => None,
            s => Some(opts::decal_style(s, "style")?),
        };
        Ok(self.world_mut().add_decal(id, p, n, style)?)
    }
}

const STRUCTURE_KEYS: &[&str] = &["material", "anchors", "anchorToStatics", "bonds"];
const STRUCTURE_ON_HIT_KEYS: &[&str] = &["material", "anchors", "anchorToStatics", "fracture"];

/// `anchorToStatics`: true unless given as `false`.
fn anchor_to_statics(options: &Value) -> Result<bool, BindError> {
    match options.get("anchorToStatics") {
        None => Ok(true),
        Some(Value::Bool(b)) => Ok(*b),
        Some(other) => Err(crate::options::wrong_type(
            "anchorToStatics",
            "a boolean",
            other,
        )),
    }
}

/// Position, rotation and motion of an object to add.
fn placement(
    position: &[f32],
    rotation: &[f32],
    motion: &str,
) -> Result<([f32; 3], [f32; 4], shardkit_rapier::Motion), BindError> {
    Ok((
        opts::point(position, "position")?,
        opts::quaternion(rotation, "rotation")?,
        opts::motion(motion)?,
    ))
}

#[wasm_bindgen]
impl World {
    /// An empty world: `{ gravity, dt, seed, budgets }` (see the npm package's
    /// `WorldOptions`). Throws `OptionsError` naming a bad option.
    #[wasm_bindgen(constructor)]
    pub fn new(options: &JsValue) -> Result<World, BindError> {
        World::with_options(&value::from_js(options)?)
    }

    /// The named scene `name` (one of `sceneNames()`), its fractures seeded by `seed`.
    /// With `scripted`, its scripted shots are fired at their steps; without, nothing
    /// happens until something is shot or broken. Throws `OptionsError` for an unknown
    /// name or a seed that is not an integer from 0 to 2^53 − 1.
    pub fn scene(name: &str, seed: f64, scripted: bool) -> Result<World, BindError> {
        if !SCENE_NAMES.contains(&name) {
            return Err(BindError::options(format!(
                "unknown scene \"{name}\" (known: {})",
                SCENE_NAMES.join(", ")
            )));
        }
        if !(seed.fract() == 0.0 && (0.0..=crate::options::MAX_SAFE_INTEGER).contains(&seed)) {
            return Err(BindError::options(format!(
                "seed must be an integer from 0 to 9007199254740991, got {seed}"
            )));
        }
        // The scenes ask for parallel fracture, which the wasm build (without the core's
        // `parallel` feature) ignores; the result is the same bit for bit.
        let scene = shardkit_rapier::scene(name, seed as u64)?;
        Ok(World::wrap(Inner::Scene { scene, scripted }))
    }

    /// Adds a fixed box (centre, half extents) that never breaks. Returns its id.
    #[wasm_bindgen(js_name = addStaticBox)]
    pub fn add_static_box(
        &mut self,
        center: &[f32],
        half_extents: &[f32],
    ) -> Result<f64, BindError> {
        let c = opts::point(center, "center")?;
        let h = opts::point(half_extents, "halfExtents")?;
        Ok(self.world_mut().add_static_box(c, h)?.0 as f64)
    }

    /// Adds a destructible object: `solid` (its own frame) at `position` and `rotation`
    /// (x, y, z, w), `motion` `"dynamic"` or `"fixed"` (until it breaks), with `material`
    /// (see the npm package's `MaterialOptions`). Returns its id.
    #[wasm_bindgen(js_name = addDestructible)]
    pub fn add_destructible(
        &mut self,
        solid: &JsSolid,
        position: &[f32],
        rotation: &[f32],
        motion: &str,
        material: &JsValue,
    ) -> Result<f64, BindError> {
        let material = value::from_js(material)?;
        self.add_destructible_value(solid, position, rotation, motion, &material)
    }

    /// Adds an object that swaps to its next model (`models`, intact first) as its health
    /// (`health`) falls past each of `thresholds` (one fewer than the models,
    /// decreasing), and breaks by `material` at 0. Each impact of at least the
    /// material's strength takes `force / strength`. The models are moved into the
    /// world: those `Solid`s cannot be used after. Returns its id.
    #[wasm_bindgen(js_name = addDamageable)]
    #[allow(clippy::too_many_arguments)]
    pub fn add_damageable(
        &mut self,
        models: Vec<JsSolid>,
        health: f32,
        thresholds: &[f32],
        position: &[f32],
        rotation: &[f32],
        motion: &str,
        material: &JsValue,
    ) -> Result<f64, BindError> {
        let material = value::from_js(material)?;
        self.add_damageable_value(
            models, health, thresholds, position, rotation, motion, &material,
        )
    }

    /// Adds an object (`whole`) that swaps to fragments made ahead of time (in its
    /// frame) when it breaks. The fragments are moved into the world. Returns its id.
    #[wasm_bindgen(js_name = addPrefractured)]
    pub fn add_prefractured(
        &mut self,
        whole: &JsSolid,
        fragments: Vec<JsSolid>,
        position: &[f32],
        rotation: &[f32],
        motion: &str,
        material: &JsValue,
    ) -> Result<f64, BindError> {
        let material = value::from_js(material)?;
        self.add_prefractured_value(whole, fragments, position, rotation, motion, &material)
    }

    /// Adds a structure: `fragments` (closed solids in its frame that touch along shared
    /// cap faces, as a fracture makes them; moved into the world) at `position` and
    /// `rotation` (x, y, z, w), held by their bonds, with `options` `{ material, anchors,
    /// anchorToStatics, bonds }` (see the npm package's `StructureOptions`). Each island
    /// of bonded fragments is one object, fixed while it is anchored. Returns the
    /// structure's id (not an object id).
    #[wasm_bindgen(js_name = addStructure)]
    pub fn add_structure(
        &mut self,
        fragments: Vec<JsSolid>,
        position: &[f32],
        rotation: &[f32],
        options: &JsValue,
    ) -> Result<f64, BindError> {
        let options = value::from_js(options)?;
        self.add_structure_value(fragments, position, rotation, &options)
    }

    /// Adds `solid` at `position` and `rotation` as one object that becomes a structure
    /// at its first hit of at least its material's `impactStrength`, broken by
    /// `options.fracture` (`fracture()`'s options). `options`: `{ material, anchors,
    /// anchorToStatics, fracture }`. Returns the object's id.
    #[wasm_bindgen(js_name = addStructureOnHit)]
    pub fn add_structure_on_hit(
        &mut self,
        solid: &JsSolid,
        position: &[f32],
        rotation: &[f32],
        options: &JsValue,
    ) -> Result<f64, BindError> {
        let options = value::from_js(options)?;
        self.add_structure_on_hit_value(solid, position, rotation, &options)
    }

    /// Fires a ball (continuous collision detection) from `origin` at `velocity`.
    /// Returns its id.
    #[wasm_bindgen(js_name = spawnProjectile)]
    pub fn spawn_projectile(
        &mut self,
        origin: &[f32],
        velocity: &[f32],
        radius: f32,
        density: f32,
    ) -> Result<f64, BindError> {
        let o = opts::point(origin, "origin")?;
        let v = opts::velocity(velocity, "velocity")?;
        let r = opts::scalar(radius, "radius", 0.0, 100.0, true)?;
        let d = opts::scalar(density, "density", 0.0, 1e6, true)?;
        Ok(self.world_mut().spawn_projectile(o, v, r, d)?.0 as f64)
    }

    /// Hits object `id` at `point` with `impulse` as a contact of its material's strength
    /// would: it breaks at the next step, or loses one unit of health.
    #[wasm_bindgen(js_name = breakAt)]
    pub fn break_at(&mut self, id: f64, point: &[f32], impulse: &[f32]) -> Result<(), BindError> {
        let id = self.existing(id)?;
        let p = opts::point(point, "point")?;
        let j = opts::impulse(impulse, "impulse")?;
        Ok(self.world_mut().break_at(id, p, j)?)
    }

    /// Hits object `id` at `point` with `impulse` and a contact force `force`: a decal
    /// from half its strength, damage or a fracture from its strength on.
    pub fn hit(
        &mut self,
        id: f64,
        point: &[f32],
        impulse: &[f32],
        force: f32,
    ) -> Result<(), BindError> {
        let id = self.existing(id)?;
        let p = opts::point(point, "point")?;
        let j = opts::impulse(impulse, "impulse")?;
        let f = opts::scalar(force, "force", 0.0, MAX_FORCE, false)?;
        Ok(self.world_mut().hit(id, p, j, f)?)
    }

    /// Leaves a decal on object `id` at `point` facing `normal` (world frame), in
    /// `style` (`{ size, depth, maxPerObject }`) or its material's. Returns whether it
    /// hit the object's surface.
    #[wasm_bindgen(js_name = addDecal)]
    pub fn add_decal(
        &mut self,
        id: f64,
        point: &[f32],
        normal: &[f32],
        style: &JsValue,
    ) -> Result<bool, BindError> {
        let style = value::from_js(style)?;
        self.add_decal_value(id, point, normal, &style)
    }

    /// Removes object `id`.
    pub fn remove(&mut self, id: f64) -> Result<(), BindError> {
        let id = self.existing(id)?;
        Ok(self.world_mut().remove(id)?)
    }

    /// Sets object `id`'s linear and angular velocity.
    #[wasm_bindgen(js_name = setVelocity)]
    pub fn set_velocity(
        &mut self,
        id: f64,
        linvel: &[f32],
        angvel: &[f32],
    ) -> Result<(), BindError> {
        let id = self.existing(id)?;
        let v = opts::velocity(linvel, "linvel")?;
        let w = opts::velocity(angvel, "angvel")?;
        Ok(self.world_mut().set_velocity(id, v, w)?)
    }

    /// One step: Rapier's, then the impacts' decals, damage and fractures (within the
    /// budgets), then debris removal; and, in a scripted scene, its actions first.
    pub fn step(&mut self) -> StepReport {
        let r = match &mut self.inner {
            Inner::World(w) => w.step(),
            Inner::Scene { scene, scripted } => {
                if *scripted {
                    scene.step()
                } else {
                    scene.world.step()
                }
            }
        };
        StepReport::from(&r)
    }

    /// The changes to the set of objects since the last call, as flat (code, id) pairs:
    /// 0 added, 1 removed, 2 meshes changed, 3 new decal.
    #[wasm_bindgen(js_name = drainEvents)]
    pub fn drain_events(&mut self) -> Vec<f64> {
        flat_events(&self.world_mut().drain_events())
    }

    /// Writes every object's pose (x, y, z, qx, qy, qz, qw) and id, in id order, into the
    /// buffers at `posesPointer` and `idsPointer`; returns how many objects.
    #[wasm_bindgen(js_name = writePoses)]
    pub fn write_poses(&mut self) -> usize {
        let (ids, poses) = (&mut self.ids, &mut self.poses);
        match &self.inner {
            Inner::World(w) => w.write_poses(ids, poses),
            Inner::Scene { scene, .. } => scene.world.write_poses(ids, poses),
        }
        self.ids.len()
    }

    /// Byte address in wasm memory of the poses `writePoses` wrote (f32, 7 per object).
    #[wasm_bindgen(getter, js_name = posesPointer)]
    pub fn poses_pointer(&self) -> usize {
        self.poses.as_ptr() as usize
    }

    /// Byte address in wasm memory of the ids `writePoses` wrote (u64, 1 per object).
    #[wasm_bindgen(getter, js_name = idsPointer)]
    pub fn ids_pointer(&self) -> usize {
        self.ids.as_ptr() as usize
    }

    /// The meshes of object `id` in its frame, packed as `fracture`'s output is (inside
    /// faces in `INSIDE_MATERIAL`'s group). Throws `WorldError` for an unknown id.
    #[wasm_bindgen(js_name = objectMeshes)]
    pub fn object_meshes(&self, id: f64) -> Result<PackedMeshes, BindError> {
        let id = self.existing(id)?;
        let view = self
            .world()
            .object(id)
            .ok_or(shardkit_rapier::WorldError::UnknownObject(id))?;
        Ok(PackedMeshes::new(Packed::from_object(
            &view.meshes,
            view.depth,
        )?))
    }

    /// The decals of object `id`, in its frame, as one mesh.
    #[wasm_bindgen(js_name = objectDecals)]
    pub fn object_decals(&self, id: f64) -> Result<DecalMeshes, BindError> {
        let id = self.existing(id)?;
        let view = self
            .world()
            .object(id)
            .ok_or(shardkit_rapier::WorldError::UnknownObject(id))?;
        Ok(DecalMeshes::new(&view.decals))
    }

    /// Object `id`'s kind, depth, mass, pose, velocity and damage.
    #[wasm_bindgen(js_name = objectInfo)]
    pub fn object_info(&self, id: f64) -> Result<ObjectInfo, BindError> {
        let id = self.existing(id)?;
        let view = self
            .world()
            .object(id)
            .ok_or(shardkit_rapier::WorldError::UnknownObject(id))?;
        Ok(ObjectInfo::from(&view))
    }

    /// Every object's id, in id order.
    #[wasm_bindgen(js_name = objectIds)]
    pub fn object_ids(&self) -> Vec<f64> {
        self.world().objects().map(|o| o.id.0 as f64).collect()
    }

    /// How many objects the world holds.
    #[wasm_bindgen(getter, js_name = objectCount)]
    pub fn object_count(&self) -> usize {
        self.world().len()
    }

    /// Seconds per step.
    #[wasm_bindgen(getter)]
    pub fn dt(&self) -> f32 {
        self.world().options().dt
    }

    /// Seconds simulated so far.
    #[wasm_bindgen(getter)]
    pub fn time(&self) -> f64 {
        self.world().time()
    }

    /// Total mass of the objects that move.
    #[wasm_bindgen(getter, js_name = totalMass)]
    pub fn total_mass(&self) -> f64 {
        self.world().total_mass()
    }

    /// A hash of every object's id, kind, pose and velocities, bit for bit.
    #[wasm_bindgen(js_name = stateHash)]
    pub fn state_hash(&self) -> u64 {
        self.world().state_hash()
    }

    /// The structures' bonds that hold, as line segments: six numbers each, one end then
    /// the other (world frame).
    #[wasm_bindgen(js_name = bondSegments)]
    pub fn bond_segments(&self) -> Vec<f32> {
        let mut out = Vec::new();
        self.world().write_bond_segments(&mut out);
        out
    }

    /// The largest coordinate (in magnitude) a position or mesh vertex may have.
    #[wasm_bindgen(js_name = maxCoordinate)]
    pub fn max_coordinate() -> f64 {
        MAX_COORDINATE
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ErrorKind;
    use crate::world_report::{EVENT_ADDED, EVENT_REMOVED};

    const IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

    fn solid(mesh: shardkit::Mesh) -> JsSolid {
        JsSolid::from_solid(Solid::new(mesh).unwrap())
    }

    fn map(entries: &[(&str, Value)]) -> Value {
        Value::Map(
            entries
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect(),
        )
    }

    fn poses_are_finite(w: &mut World) -> usize {
        let n = w.write_poses();
        assert_eq!(w.poses.len(), 7 * n);
        assert!(
            w.poses.iter().all(|x| x.is_finite()),
            "a pose is not finite"
        );
        assert!(w.ids.windows(2).all(|p| p[0] < p[1]), "ids in order");
        n
    }

    #[test]
    fn every_named_scene_runs_with_finite_poses() {
        for name in scene_names() {
            let mut w = World::scene(&name, 1.0, true).unwrap();
            for _ in 0..40 {
                w.step();
            }
            assert!(poses_are_finite(&mut w) > 1, "{name}");
        }
    }

    #[test]
    fn a_scripted_shot_breaks_the_wall_and_its_fragments_come_as_events() {
        let mut w = World::scene("wall-shot", 3.0, true).unwrap();
        let first = w.drain_events();
        assert!(first.chunks(2).all(|e| e[0] == EVENT_ADDED));
        let mut fractures = Vec::new();
        for _ in 0..40 {
            let r = w.step();
            fractures.extend(r.fracture_reports().iter().cloned());
        }
        assert!(!fractures.is_empty(), "the wall broke");
        let events = w.drain_events();
        let f = &fractures[0];
        assert!(events.chunks(2).any(|e| e == [EVENT_REMOVED, f.object()]));
        for id in f.fragment_ids() {
            if w.world().object(opts::object_id(*id).unwrap()).is_none() {
                continue; // removed since by the budgets
            }
            assert!(events.chunks(2).any(|e| e == [EVENT_ADDED, *id]));
            let info = w.object_info(*id).unwrap();
            assert_eq!((info.kind_str(), info.depth), ("fragment", 1));
            let packed = w.object_meshes(*id).unwrap();
            assert_eq!(packed.count(), info.meshes);
            let p = packed.packed();
            let inside = p
                .groups
                .chunks(3)
                .any(|g| g[2] == shardkit::INSIDE_MATERIAL);
            assert!(inside, "fragment {id} has inside faces");
        }
    }

    #[test]
    fn an_unscripted_scene_waits_for_a_hit() {
        let mut w = World::scene("wall-shot", 3.0, false).unwrap();
        for _ in 0..30 {
            assert!(w.step().fracture_reports().is_empty());
        }
        let wall = w
            .object_ids()
            .into_iter()
            .find(|id| w.object_info(*id).unwrap().kind_str() == "destructible")
            .unwrap();
        w.break_at(wall, &[0.0, 1.0, 0.15], &[0.0, 0.0, -100.0])
            .unwrap();
        let r = w.step();
        assert_eq!(r.fracture_reports().len(), 1);
        assert!(r.fragments > 10);
    }

    #[test]
    fn the_same_seed_gives_the_same_hash() {
        let run = |seed: f64| {
            let mut w = World::scene("tower", seed, true).unwrap();
            for _ in 0..90 {
                w.step();
            }
            w.state_hash()
        };
        assert_eq!(run(5.0), run(5.0));
        assert_ne!(run(5.0), run(6.0));
    }

    #[test]
    fn pose_buffers_are_reused_and_follow_the_objects() {
        let mut w = World::with_options(&Value::Null).unwrap();
        w.add_static_box(&[0.0, -0.5, 0.0], &[10.0, 0.5, 10.0])
            .unwrap();
        let cube = solid(shardkit::builtin::cube(0.5));
        let id = w
            .add_destructible_value(&cube, &[0.0, 2.0, 0.0], &IDENTITY, "dynamic", &Value::Null)
            .unwrap();
        assert_eq!(w.write_poses(), 2);
        let (p, i) = (w.poses_pointer(), w.ids_pointer());
        assert_eq!(w.ids, [1, id as u64]);
        assert_eq!(&w.poses[7..10], &[0.0, 2.0, 0.0]);
        w.step();
        assert_eq!(w.write_poses(), 2);
        assert_eq!(
            (w.poses_pointer(), w.ids_pointer()),
            (p, i),
            "no new buffers"
        );
        assert!(w.poses[8] < 2.0, "it falls");
    }

    #[test]
    fn damage_states_and_prefractured_fragments_through_the_bindings() {
        let mut w = World::with_options(&Value::Null).unwrap();
        let models = [1.0f32, 0.9, 0.8]
            .iter()
            .map(|s| solid(shardkit::builtin::cube(*s)))
            .collect();
        let material = map(&[("strength", Value::Number(1000.0))]);
        let crate_id = w
            .add_damageable_value(
                models,
                3.0,
                &[2.0, 1.0],
                &[0.0, 0.5, 0.0],
                &IDENTITY,
                "fixed",
                &material,
            )
            .unwrap();
        for model in 1..=2 {
            w.break_at(crate_id, &[0.0, 1.0, 0.0], &[0.0, -1.0, 0.0])
                .unwrap();
            w.step();
            assert_eq!(w.object_info(crate_id).unwrap().model, Some(model));
        }
        w.break_at(crate_id, &[0.0, 1.0, 0.0], &[0.0, -1.0, 0.0])
            .unwrap();
        assert_eq!(w.step().fracture_reports().len(), 1);

        let whole = Solid::new(shardkit::builtin::cube(1.0)).unwrap();
        let made = shardkit::fracture(
            &whole,
            &shardkit::Method::Planar(shardkit::PlanarOptions {
                pieces: 6,
                ..Default::default()
            }),
        )
        .unwrap();
        let n = made.len();
        let fragments = made
            .into_iter()
            .map(|f| JsSolid::from_solid(f.solid))
            .collect();
        let id = w
            .add_prefractured_value(
                &JsSolid::from_solid(whole),
                fragments,
                &[3.0, 0.5, 0.0],
                &IDENTITY,
                "dynamic",
                &Value::Null,
            )
            .unwrap();
        w.break_at(id, &[3.0, 0.5, 0.0], &[0.0; 3]).unwrap();
        let r = w.step();
        assert_eq!(r.fracture_reports()[0].fragment_ids().len(), n);
    }

    #[test]
    fn bad_calls_are_errors_with_the_rust_message() {
        let mut w = World::with_options(&Value::Null).unwrap();
        let e = w.break_at(99.0, &[0.0; 3], &[0.0; 3]).unwrap_err();
        assert_eq!(
            (e.kind, e.message.as_str()),
            (ErrorKind::World, "no object has id 99")
        );
        let e = w.object_meshes(0.0).err().unwrap();
        assert_eq!(e.kind, ErrorKind::Options);
        let e = w.add_static_box(&[0.0; 3], &[1.0, -1.0, 1.0]).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Options);
        assert!(e.message.contains("positive half extents"), "{e}");
        let e = w
            .spawn_projectile(&[0.0; 3], &[f32::NAN, 0.0, 0.0], 0.1, 1.0)
            .unwrap_err();
        assert_eq!(
            e.message,
            "velocity[0] must be finite and within ±10000, got NaN"
        );
        let e = w
            .spawn_projectile(&[0.0; 3], &[0.0; 3], 0.0, 1.0)
            .unwrap_err();
        assert!(e.message.starts_with("radius must be a number more than 0"));
        let cube = solid(shardkit::builtin::cube(1.0));
        let e = w
            .add_destructible_value(&cube, &[0.0; 3], &[0.0; 4], "dynamic", &Value::Null)
            .unwrap_err();
        assert!(e.message.contains("not zero"), "{e}");
        let e = w
            .add_destructible_value(&cube, &[0.0; 3], &IDENTITY, "flying", &Value::Null)
            .unwrap_err();
        assert!(e.message.contains("\"flying\""), "{e}");
        let e = w
            .add_damageable_value(
                vec![solid(shardkit::builtin::cube(1.0))],
                1.0,
                &[0.5],
                &[0.0; 3],
                &IDENTITY,
                "fixed",
                &Value::Null,
            )
            .unwrap_err();
        assert_eq!(
            e.message,
            "invalid option: damage states need one threshold fewer than models"
        );
        let e = World::scene("bunny-jump", 0.0, true).err().unwrap();
        assert!(e
            .message
            .starts_with("unknown scene \"bunny-jump\" (known: bunny-drop"));
        assert!(World::scene("tower", -1.0, true).is_err());
        // The world still works.
        w.add_destructible_value(&cube, &[0.0; 3], &IDENTITY, "dynamic", &Value::Null)
            .unwrap();
        w.step();
        assert!(poses_are_finite(&mut w) == 1);
    }

    /// A seeded generator (SplitMix64).
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }

        /// A float that is often extreme: NaN, infinities, huge, tiny, zero, or ordinary.
        fn wild(&mut self) -> f32 {
            const SPECIAL: [f32; 9] = [
                f32::NAN,
                f32::INFINITY,
                f32::NEG_INFINITY,
                1e30,
                -1e30,
                1e5,
                -1e5,
                1e-30,
                0.0,
            ];
            if self.next() % 4 == 0 {
                SPECIAL[(self.next() % SPECIAL.len() as u64) as usize]
            } else {
                ((self.next() % 2000) as f32 - 1000.0) / 100.0
            }
        }

        fn vec(&mut self, n: usize) -> Vec<f32> {
            let len = if self.next() % 10 == 0 { n - 1 } else { n };
            (0..len).map(|_| self.wild()).collect()
        }
    }

    /// Random calls with random, often absurd, arguments never panic (a panic would trap
    /// the wasm module and kill the page): each is accepted or refused with an error.
    #[test]
    fn random_calls_never_panic() {
        let mut rng = Rng(20240);
        let (mut ok, mut refused) = (0, 0);
        for round in 0..6 {
            let mut w = World::scene(
                ["tower", "stress", "glass-pane"][round % 3],
                round as f64,
                round % 2 == 0,
            )
            .unwrap();
            for _ in 0..120 {
                let id = (rng.next() % (w.object_count() as u64 + 3)) as f64;
                let r: Result<(), BindError> = match rng.next() % 8 {
                    0 => w
                        .spawn_projectile(&rng.vec(3), &rng.vec(3), rng.wild(), rng.wild())
                        .map(drop),
                    1 => w.break_at(id, &rng.vec(3), &rng.vec(3)),
                    2 => w.hit(id, &rng.vec(3), &rng.vec(3), rng.wild()),
                    3 => w
                        .add_decal_value(id, &rng.vec(3), &rng.vec(3), &Value::Bool(true))
                        .map(drop),
                    4 => w.set_velocity(id, &rng.vec(3), &rng.vec(3)),
                    5 => w.add_static_box(&rng.vec(3), &rng.vec(3)).map(drop),
                    6 => {
                        let s = rng.wild().abs();
                        let s = if s.is_finite() {
                            s.clamp(1e-3, 1e3)
                        } else {
                            1.0
                        };
                        let cube = solid(shardkit::builtin::cube(s));
                        let q = rng.vec(4);
                        w.add_destructible_value(&cube, &rng.vec(3), &q, "dynamic", &Value::Null)
                            .map(drop)
                    }
                    _ => w.remove(id),
                };
                match r {
                    Ok(()) => ok += 1,
                    Err(_) => refused += 1,
                }
                w.step();
                let n = w.write_poses();
                assert_eq!(w.poses.len(), 7 * n);
                let _ = w.drain_events();
            }
        }
        assert!(ok > 50 && refused > 50, "ok {ok}, refused {refused}");
    }
}
