//! What the world tells JS: a step's report, its fractures, one object's state, its
//! decals' geometry and the world's events, as wasm-bindgen classes of plain fields.

use shardkit::Decal;
use shardkit_rapier::{ObjectKind, ObjectView, WorldEvent};
use wasm_bindgen::prelude::*;

/// `drainEvents()` codes: an object was added (fetch its meshes).
pub const EVENT_ADDED: f64 = 0.0;
/// An object was removed.
pub const EVENT_REMOVED: f64 = 1.0;
/// An object's meshes were swapped (a damaged model).
pub const EVENT_MESH_CHANGED: f64 = 2.0;
/// An object got a new decal.
pub const EVENT_DECAL: f64 = 3.0;

/// The events as (code, object id) pairs, flat.
pub fn flat_events(events: &[WorldEvent]) -> Vec<f64> {
    let mut out = Vec::with_capacity(events.len() * 2);
    for e in events {
        let (code, id) = match e {
            WorldEvent::Added(id) => (EVENT_ADDED, id),
            WorldEvent::Removed(id) => (EVENT_REMOVED, id),
            WorldEvent::MeshChanged(id) => (EVENT_MESH_CHANGED, id),
            WorldEvent::Decal(id) => (EVENT_DECAL, id),
        };
        out.extend([code, id.0 as f64]);
    }
    out
}

/// The name JS sees for an object kind.
pub fn kind_name(kind: ObjectKind) -> &'static str {
    match kind {
        ObjectKind::Static => "static",
        ObjectKind::Dynamic => "dynamic",
        ObjectKind::Projectile => "projectile",
        ObjectKind::Destructible => "destructible",
        ObjectKind::Fragment => "fragment",
        ObjectKind::Structure => "structure",
    }
}

/// One fracture carried out in a step (`shardkit_rapier::FractureReport`).
#[wasm_bindgen]
#[derive(Clone, Debug, PartialEq)]
pub struct FractureReport {
    object: f64,
    fragments: Vec<f64>,
    /// Fragments merged into a sibling's body or culled.
    pub tiny: usize,
    /// Mass of what broke.
    #[wasm_bindgen(js_name = massBefore)]
    pub mass_before: f64,
    /// Mass of the fragment bodies made.
    #[wasm_bindgen(js_name = massAfter)]
    pub mass_after: f64,
    /// Milliseconds in the core's fracture.
    #[wasm_bindgen(js_name = fractureMs)]
    pub fracture_ms: f64,
    /// Milliseconds building colliders and bodies.
    #[wasm_bindgen(js_name = colliderMs)]
    pub collider_ms: f64,
}

#[wasm_bindgen]
impl FractureReport {
    /// The id of what broke.
    #[wasm_bindgen(getter)]
    pub fn object(&self) -> f64 {
        self.object
    }

    /// The ids of the fragment bodies made.
    #[wasm_bindgen(getter)]
    pub fn fragments(&self) -> Vec<f64> {
        self.fragments.clone()
    }
}

impl From<&shardkit_rapier::FractureReport> for FractureReport {
    fn from(r: &shardkit_rapier::FractureReport) -> FractureReport {
        FractureReport {
            object: r.object.0 as f64,
            fragments: r.fragments.iter().map(|id| id.0 as f64).collect(),
            tiny: r.tiny,
            mass_before: r.mass_before,
            mass_after: r.mass_after,
            fracture_ms: r.fracture_ms,
            collider_ms: r.collider_ms,
        }
    }
}

/// What one step did (`shardkit_rapier::StepReport`).
#[wasm_bindgen]
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    /// The step's number, from 1.
    pub step: f64,
    /// Milliseconds in Rapier's step.
    #[wasm_bindgen(js_name = physicsMs)]
    pub physics_ms: f64,
    /// Milliseconds in fractures, colliders included.
    #[wasm_bindgen(js_name = fractureMs)]
    pub fracture_ms: f64,
    /// Impacts waiting for a fracture (over the per-step budget).
    pub queued: usize,
    /// Fractures refused (over the fragment cap, or failed).
    pub refused: usize,
    /// Fragments removed by the budgets.
    pub removed: usize,
    /// Mass culled as tiny fragments in this step.
    #[wasm_bindgen(js_name = culledMass)]
    pub culled_mass: f64,
    /// Rigid bodies in the world.
    pub bodies: usize,
    /// Fragment bodies alive.
    pub fragments: usize,
    /// Fragment bodies awake.
    #[wasm_bindgen(js_name = activeFragments)]
    pub active_fragments: usize,
    /// Triangles over all objects' meshes.
    pub triangles: usize,
    /// Bonds that hold, over all structures.
    pub bonds: usize,
    /// Bonds broken so far, over all structures.
    #[wasm_bindgen(js_name = bondsBroken)]
    pub bonds_broken: usize,
    /// Structure islands with a body.
    pub islands: usize,
    /// Structure islands split in this step.
    pub splits: usize,
    /// Milliseconds in the structures' stress solves.
    #[wasm_bindgen(js_name = stressMs)]
    pub stress_ms: f64,
    /// The largest share of the loads that the stress solves left unbalanced.
    pub residual: f64,
    fractures: Vec<FractureReport>,
}

#[wasm_bindgen]
impl StepReport {
    /// The fractures carried out.
    #[wasm_bindgen(getter)]
    pub fn fractures(&self) -> Vec<FractureReport> {
        self.fractures.clone()
    }
}

impl From<&shardkit_rapier::StepReport> for StepReport {
    fn from(r: &shardkit_rapier::StepReport) -> StepReport {
        StepReport {
            step: r.step as f64,
            physics_ms: r.physics_ms,
            fracture_ms: r.fracture_ms,
            queued: r.queued,
            refused: r.refused,
            removed: r.removed,
            culled_mass: r.culled_mass,
            bodies: r.bodies,
            fragments: r.fragments,
            active_fragments: r.active_fragments,
            triangles: r.triangles,
            bonds: r.bonds,
            bonds_broken: r.bonds_broken,
            islands: r.islands,
            splits: r.splits.len(),
            stress_ms: r.stress_ms,
            residual: r.residual,
            fractures: r.fractures.iter().map(FractureReport::from).collect(),
        }
    }
}

impl StepReport {
    /// The fractures, for Rust callers.
    pub fn fracture_reports(&self) -> &[FractureReport] {
        &self.fractures
    }
}

impl FractureReport {
    /// The fragment ids, for Rust callers.
    pub fn fragment_ids(&self) -> &[f64] {
        &self.fragments
    }
}

/// One object's state (`shardkit_rapier::ObjectView`, without its meshes).
#[wasm_bindgen]
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectInfo {
    /// Its id.
    pub id: f64,
    kind: &'static str,
    /// Its fracture depth: 0 unbroken, 1 for a first fragment.
    pub depth: u32,
    /// Its mass (0 for static geometry).
    pub mass: f64,
    /// Whether its body sleeps.
    pub sleeping: bool,
    /// Health left, for an object with damage states.
    pub health: Option<f32>,
    /// The damaged model shown (0 intact), for an object with damage states.
    pub model: Option<u32>,
    /// Its meshes (more than one where tiny fragments were merged into it).
    pub meshes: usize,
    /// Triangles over its meshes.
    pub triangles: usize,
    /// Its decals.
    pub decals: usize,
    position: [f32; 3],
    rotation: [f32; 4],
    linvel: [f32; 3],
    center_of_mass: [f32; 3],
}

#[wasm_bindgen]
impl ObjectInfo {
    /// `"static"`, `"dynamic"`, `"projectile"`, `"destructible"`, `"fragment"` or
    /// `"structure"`.
    #[wasm_bindgen(getter)]
    pub fn kind(&self) -> String {
        self.kind.to_string()
    }

    /// Position of its frame (its meshes are given in it).
    #[wasm_bindgen(getter)]
    pub fn position(&self) -> Vec<f32> {
        self.position.to_vec()
    }

    /// Rotation of its frame, a quaternion (x, y, z, w).
    #[wasm_bindgen(getter)]
    pub fn rotation(&self) -> Vec<f32> {
        self.rotation.to_vec()
    }

    /// Linear velocity of its centre of mass.
    #[wasm_bindgen(getter)]
    pub fn linvel(&self) -> Vec<f32> {
        self.linvel.to_vec()
    }

    /// Its centre of mass, in world coordinates.
    #[wasm_bindgen(getter, js_name = centerOfMass)]
    pub fn center_of_mass(&self) -> Vec<f32> {
        self.center_of_mass.to_vec()
    }
}

impl From<&ObjectView<'_>> for ObjectInfo {
    fn from(v: &ObjectView<'_>) -> ObjectInfo {
        ObjectInfo {
            id: v.id.0 as f64,
            kind: kind_name(v.kind),
            depth: v.depth,
            mass: v.mass,
            sleeping: v.sleeping,
            health: v.damage.map(|(h, _)| h),
            model: v.damage.map(|(_, m)| m as u32),
            meshes: v.meshes.len(),
            triangles: v.meshes.iter().map(|m| m.triangle_count()).sum(),
            decals: v.decals.len(),
            position: v.pose.0,
            rotation: v.pose.1,
            linvel: v.linvel,
            center_of_mass: v.center_of_mass,
        }
    }
}

impl ObjectInfo {
    /// The kind's name, for Rust callers.
    pub fn kind_str(&self) -> &'static str {
        self.kind
    }
}

/// An object's decals as one mesh in its frame: positions, normals, UVs (across each
/// decal's quad) and indices, oldest decal first. `take*` moves a buffer out to JS.
#[wasm_bindgen]
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DecalMeshes {
    /// How many decals.
    pub count: usize,
    positions: Vec<f32>,
    normals: Vec<f32>,
    uvs: Vec<f32>,
    indices: Vec<u32>,
}

impl DecalMeshes {
    /// The decals, concatenated.
    pub fn new(decals: &[&Decal]) -> DecalMeshes {
        let mut out = DecalMeshes {
            count: decals.len(),
            ..Default::default()
        };
        for d in decals {
            let base = (out.positions.len() / 3) as u32;
            out.positions.extend(d.positions.iter().flatten());
            out.normals.extend(d.normals.iter().flatten());
            out.uvs.extend(d.uvs.iter().flatten());
            out.indices.extend(d.indices.iter().map(|i| i + base));
        }
        out
    }

    /// The indices, for Rust callers.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// The positions, for Rust callers.
    pub fn positions(&self) -> &[f32] {
        &self.positions
    }
}

#[wasm_bindgen]
impl DecalMeshes {
    /// Positions, 3 floats per vertex.
    #[wasm_bindgen(js_name = takePositions)]
    pub fn take_positions(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.positions)
    }

    /// Normals, 3 floats per vertex.
    #[wasm_bindgen(js_name = takeNormals)]
    pub fn take_normals(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.normals)
    }

    /// UVs, 2 floats per vertex.
    #[wasm_bindgen(js_name = takeUvs)]
    pub fn take_uvs(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.uvs)
    }

    /// Triangle indices into the concatenated vertices.
    #[wasm_bindgen(js_name = takeIndices)]
    pub fn take_indices(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.indices)
    }
}
