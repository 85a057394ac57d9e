//! Structures: fragments held together by bonds until load or impact breaks them.
//!
//! A structure is fragments made ahead of time and the bonds between them and to the
//! world: NVIDIA Blast's support graph, with bonds from the fragments' shared cap faces
//! ([`shardkit::fragment_bonds`]) and anchors from anchor volumes and the static boxes
//! they touch ([`shardkit::anchor_bonds`]). Each connected island of fragments is one
//! rigid body with the hulls of its fragments as colliders, fixed while a bond that holds
//! ties it to the world. Each step the core's stress solver (Blast 5's formulation,
//! [`StressSolver`]) finds the bond impulses that carry the step's loads (gravity in each
//! island's frame, and the contact impulses the island's colliders received); bonds past
//! their elastic limits wear, and break at their fatal limits. Contacts of at least
//! [`StructureMaterial::impact_strength`] are impacts instead: they wear the bonds near
//! the contact by their impulse spread over those bonds' area, as Chaos's strain does.
//! When bonds break, an island splits into new bodies with their fragments' exact mass
//! and inertia, moving with their parent's v + ω × r at that step; a fragment with no
//! bond left is free debris. A part that an impact knocks out of a fixed island moves on
//! with the body that struck it (a perfectly inelastic blow).

use crate::colliders::{fragment_mass, shrunk_fragment_shapes};
use crate::impacts::Hit;
use crate::material::ColliderKind;
use crate::world::{
    ColliderStyle, DestructionWorld, FractureReport, ObjectId, ObjectKind, StepReport, WorldError,
};
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;
use shardkit::{
    anchor_bonds, fragment_bonds, Anchor, Bond, BondOptions, Fragment, InvariantError, Mesh,
    NodeLoad, Solid, StressMaterial, StressNode, StressSettings, StressSolver, SupportGraph,
    ROOT_ID,
};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use web_time::Instant;

/// A structure's id: stable for its life, never reused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct StructureId(pub u64);

/// What a structure is made of, and how its bonds break.
#[derive(Clone, Debug, PartialEq)]
pub struct StructureMaterial {
    /// Mass per unit volume.
    pub density: f64,
    /// The stresses its bonds withstand (pascals).
    pub stress: StressMaterial,
    /// How hard the stress solver works each step.
    pub solver: StressSettings,
    /// How its fragments collide.
    pub collider: ColliderKind,
    /// Friction coefficient of its colliders.
    pub friction: f32,
    /// Restitution coefficient of its colliders.
    pub restitution: f32,
    /// The contact force (the sum of the contact forces' magnitudes) from which a contact
    /// is an impact, which wears the bonds near it; weaker contacts (a pile resting on a
    /// floor slab) are loads that the stress solve carries.
    pub impact_strength: f32,
    /// The impulse per unit of bond area (N·s/m²) that an impact must bring to break the
    /// bonds at its point: it spreads over the bonds within `impact_radius` by area.
    pub toughness: f64,
    /// Impacts wear the bonds within this distance of the contact point, less with
    /// distance (linearly, to nothing at this distance).
    pub impact_radius: f64,
}

impl Default for StructureMaterial {
    /// Concrete: 2,400 kg/m³ with [`StressMaterial::CONCRETE`]'s limits, the default
    /// solver settings (area-weighted), hulls of at most 32 points, impacts from 10 kN
    /// wearing the bonds within 0.5 m, which break under 1,000 N·s per m² of bond area.
    fn default() -> Self {
        StructureMaterial {
            density: 2400.0,
            stress: StressMaterial::CONCRETE,
            solver: StressSettings::default(),
            collider: ColliderKind::Hull { max_points: 32 },
            friction: 0.7,
            restitution: 0.05,
            impact_strength: 10_000.0,
            toughness: 1000.0,
            impact_radius: 0.5,
        }
    }
}

/// A structure's parts, in its own frame.
#[derive(Clone, Debug, Default)]
pub struct StructureParts {
    /// The fragments (closed solids that touch along shared cap faces: a fracture's
    /// output, or pieces read back from a file).
    pub fragments: Vec<Solid>,
    /// The bonds between fragments (by index) and to the world ([`shardkit::WORLD`]); `None`: found
    /// from the fragments' shared cap faces by [`fragment_bonds`].
    pub bonds: Option<Vec<Bond>>,
    /// Volumes that anchor the fragments whose surface reaches into them, added to the
    /// bonds.
    pub anchors: Vec<Anchor>,
    /// Whether the static boxes already in the world anchor the fragments whose surface
    /// lies in them or within [`ANCHOR_MARGIN`] of them (a wall standing on the floor).
    pub anchor_to_statics: bool,
}

impl StructureParts {
    /// The parts of a structure fractured ahead of time: `meshes` (fragments read back
    /// from a file, say `shardkit_io::read_fractured`'s pieces, in the structure's frame)
    /// held by `bonds` (by index into `meshes`, as written with them), no other anchor.
    ///
    /// # Errors
    /// The first mesh that is not a valid solid, with its index.
    pub fn prefractured(
        meshes: Vec<Mesh>,
        bonds: Vec<Bond>,
    ) -> Result<StructureParts, (usize, InvariantError)> {
        let fragments = meshes
            .into_iter()
            .enumerate()
            .map(|(i, m)| Solid::new(m).map_err(|e| (i, e)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(StructureParts {
            fragments,
            bonds: Some(bonds),
            ..Default::default()
        })
    }
}

/// How near (as a share of the structure's bounding-box diagonal) a fragment's surface
/// must come to a static box to be anchored to it: the `f32` rounding of moving the
/// fragments into the world, with room to spare.
pub const ANCHOR_MARGIN: f64 = 1e-4;

/// A read-only view of a structure.
pub struct StructureView<'a> {
    /// Its id.
    pub id: StructureId,
    /// Its stress solver: the support graph (bonds, which hold, islands), the bonds'
    /// health, impulses and stresses of the last solve.
    pub solver: &'a StressSolver,
    /// The world object of each island that has a body, by island id.
    pub islands: &'a BTreeMap<u32, ObjectId>,
    /// Bonds broken so far.
    pub bonds_broken: usize,
    /// Its fragments, in its frame, by node.
    pub fragments: &'a [Arc<Fragment>],
}

/// Each structure fragment's collider is its hull shrunk about its centre of mass so that
/// no face moves in by more than this (in metres) nor by more than 1% of the fragment's
/// size: neighbours that share a face then leave a gap between their colliders, and a
/// block knocked free slides out of a wall instead of being pressed against its
/// neighbours, while a structure resting on the ground settles by less than a millimetre.
pub const COLLIDER_GAP: f32 = 1e-3;

/// The scale about its centre of mass that shrinks `fragment`'s hull by
/// [`COLLIDER_GAP`] at most.
fn collider_scale(fragment: &Fragment) -> f32 {
    let c = fragment.mass.centroid;
    let reach = fragment
        .solid
        .mesh()
        .positions()
        .iter()
        .map(|p| {
            let d = [0, 1, 2].map(|k| p[k] as f64 - c[k]);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .fold(0.0, f64::max) as f32;
    if reach > 0.0 {
        1.0 - (COLLIDER_GAP / reach).min(0.01)
    } else {
        1.0
    }
}

/// A structure in the world.
pub(crate) struct StructureState {
    pub(crate) solver: StressSolver,
    pub(crate) fragments: Vec<Arc<Fragment>>,
    shapes: Vec<Vec<SharedShape>>,
    material: Arc<StructureMaterial>,
    /// The world object of each island with a body, by island id.
    pub(crate) objects: BTreeMap<u32, ObjectId>,
    /// Bonds broken so far.
    pub(crate) broken: usize,
    /// The loads of the last solve, and whether it wore any bond or ran out of
    /// iterations: a step with the same loads after a solve that converged and wore
    /// nothing would give the same answer, and is skipped.
    last_loads: Vec<NodeLoad>,
    wearing: bool,
}

pub(crate) fn check_structure_material(m: &StructureMaterial) -> Result<(), WorldError> {
    let ok = m.density.is_finite()
        && m.density > 0.0
        && m.impact_strength.is_finite()
        && m.impact_strength >= 0.0
        && m.toughness.is_finite()
        && m.toughness > 0.0
        && m.impact_radius.is_finite()
        && m.impact_radius >= 0.0;
    if ok {
        Ok(())
    } else {
        Err(WorldError::InvalidOption(
            "structure material: density and toughness must be finite and positive, \
             impact strength and radius finite and at least 0",
        ))
    }
}

impl DestructionWorld {
    /// Adds a structure: `parts` in its own frame, placed at `translation` and `rotation`
    /// (a quaternion x, y, z, w). Each island of bonded fragments becomes one body, fixed
    /// when it is anchored.
    ///
    /// # Errors
    /// [`WorldError::InvalidOption`] for bad numbers or no fragment, [`WorldError::NoCollider`] for a
    /// fragment that gets no hull, [`WorldError::Bonds`] for a bond that names a missing
    /// fragment or has a bad area, centroid or normal, and [`WorldError::Stress`] for a
    /// fragment without volume or a bad stress material.
    pub fn add_structure(
        &mut self,
        parts: StructureParts,
        translation: [f32; 3],
        rotation: [f32; 4],
        material: StructureMaterial,
    ) -> Result<StructureId, WorldError> {
        let pose = crate::world::pose_of(translation, rotation)?;
        check_structure_material(&material)?;
        if parts.fragments.is_empty() {
            return Err(WorldError::InvalidOption("a structure needs fragments"));
        }
        let fragments: Vec<Arc<Fragment>> = parts
            .fragments
            .into_iter()
            .enumerate()
            .map(|(i, solid)| {
                let mut f = Fragment::whole(solid);
                f.id = i as u64 + 1;
                f.parent = ROOT_ID;
                f.depth = 1;
                Arc::new(f)
            })
            .collect();
        let meshes: Vec<&shardkit::Mesh> = fragments.iter().map(|f| f.mesh()).collect();
        let mut bonds = match parts.bonds {
            Some(b) => b,
            None => fragment_bonds(&meshes, &BondOptions::default()),
        };
        bonds.extend(anchor_bonds(&meshes, &parts.anchors));
        if parts.anchor_to_statics {
            bonds.extend(self.static_anchor_bonds(&fragments, &pose));
        }
        let shapes = fragments
            .iter()
            .map(|f| {
                shrunk_fragment_shapes(f, &material.collider, collider_scale(f))
                    .ok_or(WorldError::NoCollider)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let nodes: Vec<StressNode> = fragments
            .iter()
            .map(|f| StressNode::of(&f.mass, material.density))
            .collect();
        let graph = SupportGraph::new(fragments.len(), bonds).map_err(WorldError::Bonds)?;
        let solver = StressSolver::new(graph, nodes, material.stress, material.solver)
            .map_err(WorldError::Stress)?;
        let id = StructureId(self.next_structure);
        self.next_structure += 1;
        let n = fragments.len();
        self.structures.insert(
            id,
            StructureState {
                solver,
                fragments,
                shapes,
                material: Arc::new(material),
                objects: BTreeMap::new(),
                broken: 0,
                last_loads: Vec::new(),
                wearing: true,
            },
        );
        let st = &self.structures[&id];
        let anchored = st.solver.graph().anchored_islands();
        let mut members: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
        for node in 0..n as u32 {
            members
                .entry(st.solver.graph().island_of(node))
                .or_default()
                .push(node);
        }
        for (island, nodes) in members {
            let motion = (!anchored[island as usize]).then_some(Motion::AT_REST);
            self.spawn_island(id, island, &nodes, pose, motion);
        }
        Ok(id)
    }

    /// The bonds from `fragments` (placed at `pose`) to the static boxes they touch, in
    /// the structure's frame.
    pub(crate) fn static_anchor_bonds(
        &self,
        fragments: &[Arc<Fragment>],
        pose: &Pose,
    ) -> Vec<Bond> {
        let to_world = |p: [f32; 3]| pose.transform_point(Vector::from_array(p)).to_array();
        let placed: Vec<shardkit::Mesh> = fragments
            .iter()
            .filter_map(|f| f.mesh().map_positions(to_world).ok())
            .collect();
        if placed.len() != fragments.len() {
            return Vec::new();
        }
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for m in &placed {
            let (a, b) = m.bounds();
            for k in 0..3 {
                lo[k] = lo[k].min(a[k] as f64);
                hi[k] = hi[k].max(b[k] as f64);
            }
        }
        let diagonal = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
        let margin = ANCHOR_MARGIN * diagonal;
        let boxes: Vec<Anchor> = self
            .objects
            .values()
            .filter(|o| o.kind == ObjectKind::Static)
            .filter_map(|o| {
                let p = self.physics.bodies[o.body].position();
                let (a, b) = o.pieces.first()?.mesh().bounds();
                let corners = [a, b].map(|c| p.transform_point(Vector::from_array(c)));
                let min = corners[0].min(corners[1]).to_array();
                let max = corners[0].max(corners[1]).to_array();
                Some(Anchor::Box {
                    min: min.map(|x| x as f64 - margin),
                    max: max.map(|x| x as f64 + margin),
                })
            })
            .collect();
        let refs: Vec<&shardkit::Mesh> = placed.iter().collect();
        let inverse = pose.inverse();
        anchor_bonds(&refs, &boxes)
            .into_iter()
            .map(|mut b| {
                let c = b.centroid.map(|x| x as f32);
                let n = b.normal.map(|x| x as f32);
                b.centroid = inverse
                    .transform_point(Vector::from_array(c))
                    .to_array()
                    .map(f64::from);
                b.normal = inverse
                    .transform_vector(Vector::from_array(n))
                    .to_array()
                    .map(f64::from);
                b
            })
            .collect()
    }

    /// A body for the nodes of `island`, at `pose`: fixed without `motion`, else moving
    /// with it.
    fn spawn_island(
        &mut self,
        id: StructureId,
        island: u32,
        nodes: &[u32],
        pose: Pose,
        motion: Option<Motion>,
    ) -> (ObjectId, f64, Vector) {
        let st = &self.structures[&id];
        let density = st.material.density;
        let mut mp = MassProperties::default();
        let mut mass = 0.0;
        let mut shapes = Vec::new();
        let mut pieces = Vec::with_capacity(nodes.len());
        for &n in nodes {
            let f = &st.fragments[n as usize];
            mp += fragment_mass(f, density);
            mass += f.mass.volume * density;
            shapes.extend(st.shapes[n as usize].iter().cloned());
            pieces.push(f.clone());
        }
        let graph = st.solver.graph();
        let free = nodes.len() == 1 && graph.neighbours(nodes[0]).next().is_none();
        let kind = if free {
            ObjectKind::Fragment
        } else {
            ObjectKind::Structure
        };
        let linvel = match motion {
            Some(m) => m.linvel + m.angvel.cross(pose.transform_point(mp.local_com) - m.com),
            None => Vector::ZERO,
        };
        let body = match motion {
            Some(m) => RigidBodyBuilder::dynamic()
                .linvel(linvel)
                .angvel(m.angvel)
                .ccd_enabled(true),
            None => RigidBodyBuilder::fixed(),
        }
        .pose(pose)
        .additional_mass_properties(mp)
        .build();
        let shape_counts: Vec<usize> = nodes.iter().map(|&n| st.shapes[n as usize].len()).collect();
        let style = ColliderStyle {
            friction: st.material.friction,
            restitution: st.material.restitution,
            force_events: Some(0.0),
        };
        let object = self.insert_styled(kind, body, shapes, pieces, None, mass, style);
        let o = self.objects.get_mut(&object).expect("just inserted");
        o.structure = Some(id);
        let mut colliders = o.colliders.iter();
        for (&n, &count) in nodes.iter().zip(&shape_counts) {
            for c in colliders.by_ref().take(count) {
                self.node_of.insert(*c, (id, n));
            }
        }
        if let Some(st) = self.structures.get_mut(&id) {
            st.objects.insert(island, object);
        }
        (object, mass, linvel)
    }

    /// One step of every structure: the loads from gravity and `hits` on its colliders,
    /// impact wear, the stress solve, and the splits. Returns the hits on other objects.
    pub(crate) fn step_structures(&mut self, hits: Vec<Hit>, report: &mut StepReport) -> Vec<Hit> {
        if self.structures.is_empty() {
            return hits;
        }
        let (ours, others): (Vec<Hit>, Vec<Hit>) = hits
            .into_iter()
            .partition(|h| self.node_of.contains_key(&h.collider));
        let ids: Vec<StructureId> = self.structures.keys().copied().collect();
        for id in ids {
            let mine: Vec<(u32, Hit)> = ours
                .iter()
                .filter_map(|h| match self.node_of.get(&h.collider) {
                    Some(&(s, node)) if s == id => Some((node, *h)),
                    _ => None,
                })
                .collect();
            let t0 = Instant::now();
            let (loads, wear) = self.structure_loads(id, &mine);
            let st = self.structures.get_mut(&id).expect("listed above");
            let (mut broken, mut splits) = st.solver.damage_bonds(&wear);
            let quiet = wear.is_empty() && !st.wearing && loads == st.last_loads;
            if !quiet {
                if let Ok(step) = solve_to_wear(&mut st.solver, &loads, &st.material.solver) {
                    report.residual = report.residual.max(step.solve.residual);
                    // A solve cut short by the iteration budget goes on from where it
                    // stopped at the next step (warm start), even under the same loads.
                    st.wearing = !step.damaged.is_empty()
                        || step.solve.iterations >= st.material.solver.max_iterations
                        || step.solve.residual > st.material.solver.wear_residual;
                    broken.extend(step.broken);
                    splits.extend(step.splits);
                }
                st.last_loads = loads;
            }
            st.broken += broken.len();
            report.stress_ms += t0.elapsed().as_secs_f64() * 1e3;
            if !broken.is_empty() {
                let roots = split_roots(&splits);
                let (splits, mut released) = self.apply_splits(id, &roots);
                report.splits.extend(splits);
                released.extend(self.release_unanchored(id));
                self.pass_on_impacts(id, &mine, &released);
            }
        }
        others
    }

    /// Each node's load (force and torque about its centroid, in its island's frame) from
    /// gravity and the step's hits, and the wear that hard hits put on bonds near them.
    fn structure_loads(
        &self,
        id: StructureId,
        hits: &[(u32, Hit)],
    ) -> (Vec<NodeLoad>, Vec<(u32, f64)>) {
        let st = &self.structures[&id];
        let graph = st.solver.graph();
        let nodes = st.solver.nodes();
        let g = Vector::from_array(self.options.gravity);
        let dt = self.options.dt;
        let pose_of_island: BTreeMap<u32, Pose> = st
            .objects
            .iter()
            .map(|(&island, object)| {
                let body = self.objects[object].body;
                (island, *self.physics.bodies[body].position())
            })
            .collect();
        let mut loads = vec![NodeLoad::default(); nodes.len()];
        for (i, load) in loads.iter_mut().enumerate() {
            if let Some(pose) = pose_of_island.get(&graph.island_of(i as u32)) {
                let local = pose.rotation.inverse() * g;
                load.force = local.to_array().map(|x| x as f64 * nodes[i].mass);
            }
        }
        let mut wear = Vec::new();
        let m = &st.material;
        for &(node, h) in hits {
            let Some(pose) = pose_of_island.get(&graph.island_of(node)) else {
                continue;
            };
            if h.force >= m.impact_strength {
                // An impact: its impulse wears the bonds near it (its force, over one
                // step, is not a load that the structure's bonds carry statically).
                if m.impact_radius > 0.0 {
                    let p = pose
                        .inverse_transform_point(h.point)
                        .to_array()
                        .map(f64::from);
                    impact_wear(graph, node, p, h.impulse.length() as f64, m, &mut wear);
                }
                continue;
            }
            let f = pose
                .inverse_transform_vector(h.impulse / dt)
                .to_array()
                .map(f64::from);
            let p = pose
                .inverse_transform_point(h.point)
                .to_array()
                .map(f64::from);
            let c = nodes[node as usize].centroid;
            let r = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            let l = &mut loads[node as usize];
            let t = [
                r[1] * f[2] - r[2] * f[1],
                r[2] * f[0] - r[0] * f[2],
                r[0] * f[1] - r[1] * f[0],
            ];
            for k in 0..3 {
                l.force[k] += f[k];
                l.torque[k] += t[k];
            }
        }
        (loads, wear)
    }

    /// Replaces the body of each split island by one body per part, at its pose and
    /// with its motion of this step.
    /// Returns the reports, and the new bodies that were part of a fixed island and now
    /// move.
    fn apply_splits(
        &mut self,
        id: StructureId,
        roots: &BTreeMap<u32, Vec<u32>>,
    ) -> (Vec<FractureReport>, Vec<ObjectId>) {
        let mut reports = Vec::new();
        let mut released = Vec::new();
        for (&root, parts) in roots {
            let Some(&parent) = self.structures[&id].objects.get(&root) else {
                continue;
            };
            let t0 = Instant::now();
            let o = &self.objects[&parent];
            let body = &self.physics.bodies[o.body];
            let pose = *body.position();
            let fixed = !body.is_dynamic();
            let motion = Motion {
                linvel: body.linvel(),
                angvel: body.angvel(),
                com: body.center_of_mass(),
            };
            let mass_before = o.mass;
            let momentum_before = [0, 1, 2].map(|k| mass_before * motion.linvel[k] as f64);
            self.remove_object(parent);
            let st = &self.structures[&id];
            let anchored = st.solver.graph().anchored_islands();
            let islands = st.solver.graph().islands();
            let mut members: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
            for (node, &island) in islands.iter().enumerate() {
                if parts.contains(&island) {
                    members.entry(island).or_default().push(node as u32);
                }
            }
            let mut made = Vec::new();
            let (mut mass_after, mut momentum_after) = (0.0, [0.0f64; 3]);
            for (island, nodes) in members {
                let moving = if fixed && anchored[island as usize] {
                    None
                } else if fixed {
                    Some(Motion::AT_REST)
                } else {
                    Some(motion)
                };
                let (object, mass, linvel) = self.spawn_island(id, island, &nodes, pose, moving);
                if fixed && moving.is_some() {
                    released.push(object);
                }
                made.push(object);
                mass_after += mass;
                for k in 0..3 {
                    momentum_after[k] += mass * linvel[k] as f64;
                }
            }
            reports.push(FractureReport {
                object: parent,
                fragments: made,
                tiny: 0,
                mass_before,
                mass_after,
                culled_mass: 0.0,
                momentum_before,
                momentum_after,
                impulse_added: [0.0; 3],
                fracture_ms: 0.0,
                collider_ms: t0.elapsed().as_secs_f64() * 1e3,
            });
        }
        (reports, released)
    }

    /// A hard impact on an island that was fixed went into the world, and the body that
    /// struck it bounced off. Where the impact broke parts free, those parts and the
    /// striker move on together instead (a perfectly inelastic blow, from the striker's
    /// strongest hit only). Each part released within `impact_radius` of the blow's point
    /// takes a share `k = 1 − d/r` of the striker's velocity after it, `u` (`d` the
    /// distance of its centre of mass), the part that was struck, if released, all of it;
    /// `u` follows
    /// from the striker's momentum before the blow, which is conserved:
    /// `u · (m_s + Σ k·m) = m_s · v_before`. Kinetic energy only falls (`k ≤ 1`).
    fn pass_on_impacts(&mut self, id: StructureId, hits: &[(u32, Hit)], released: &[ObjectId]) {
        let st = &self.structures[&id];
        let strength = st.material.impact_strength;
        let radius = st.material.impact_radius as f32;
        // The strongest hard hit of each striker.
        let mut blows: BTreeMap<ObjectId, (ObjectId, Hit)> = BTreeMap::new();
        for &(node, h) in hits {
            let island = st.solver.graph().island_of(node);
            let (Some(&part), Some(&striker)) =
                (st.objects.get(&island), self.by_collider.get(&h.other))
            else {
                continue;
            };
            if h.force < strength {
                continue;
            }
            let e = blows.entry(striker).or_insert((part, h));
            if h.force > e.1.force {
                *e = (part, h);
            }
        }
        let mut moved: BTreeSet<ObjectId> = BTreeSet::new();
        for (striker, (part, h)) in blows {
            let Some(s) = self.objects.get(&striker) else {
                continue;
            };
            let (sb, ms) = (s.body, s.mass as f32);
            if !self.physics.bodies[sb].is_dynamic() || ms <= 0.0 {
                continue;
            }
            // The parts that share the blow, with their shares; each moves once.
            let mut shares: Vec<(RigidBodyHandle, f32, f32)> = Vec::new();
            for &object in released {
                let Some(o) = self.objects.get(&object) else {
                    continue;
                };
                let body = &self.physics.bodies[o.body];
                let com = body.position().transform_point(o.local_com);
                let d = (com - h.point).length();
                let k = if object == part {
                    1.0
                } else if radius > 0.0 && d < radius {
                    1.0 - d / radius
                } else {
                    0.0
                };
                if k > 0.0 && o.mass > 0.0 && body.is_dynamic() && moved.insert(object) {
                    shares.push((o.body, o.mass as f32, k));
                }
            }
            if shares.is_empty() {
                continue;
            }
            // The striker's velocity before the blow: it received the opposite of the
            // struck part's impulse.
            let before = self.physics.bodies[sb].linvel() + h.impulse / ms;
            let weight: f32 = shares.iter().map(|&(_, m, k)| m * k).sum();
            let u = before * (ms / (ms + weight));
            self.physics.bodies[sb].set_linvel(u, true);
            for (body, _, k) in shares {
                // A part knocked out this fast can pass through the floor in one step.
                let b = &mut self.physics.bodies[body];
                b.set_linvel(u * k, true);
                b.enable_ccd(true);
            }
        }
    }

    /// Fixed islands whose last anchor bond broke start to move (from rest).
    fn release_unanchored(&mut self, id: StructureId) -> Vec<ObjectId> {
        let st = &self.structures[&id];
        let anchored = st.solver.graph().anchored_islands();
        let loose: Vec<ObjectId> = st
            .objects
            .iter()
            .filter(|(&island, _)| !anchored[island as usize])
            .map(|(_, object)| *object)
            .collect();
        let mut released = Vec::new();
        for object in loose {
            let body = self.objects[&object].body;
            let b = &mut self.physics.bodies[body];
            if !b.is_dynamic() {
                b.set_body_type(RigidBodyType::Dynamic, true);
                b.enable_ccd(true);
                released.push(object);
            }
        }
        released
    }

    /// Breaks `bonds` of structure `id` now (a script, a test, a cut by hand) and splits
    /// their islands into new bodies at once.
    ///
    /// # Errors
    /// [`WorldError::UnknownStructure`], or [`WorldError::InvalidOption`] for a bond index
    /// out of range.
    pub fn break_bonds(
        &mut self,
        id: StructureId,
        bonds: &[u32],
    ) -> Result<Vec<FractureReport>, WorldError> {
        let st = self
            .structures
            .get_mut(&id)
            .ok_or(WorldError::UnknownStructure(id))?;
        let count = st.solver.graph().bonds().len();
        if bonds.iter().any(|&b| b as usize >= count) {
            return Err(WorldError::InvalidOption("a bond index is out of range"));
        }
        let before = st.solver.graph().alive_bond_count();
        let splits = st.solver.break_bonds(bonds);
        st.broken += before - st.solver.graph().alive_bond_count();
        st.wearing = true;
        let (reports, _) = self.apply_splits(id, &split_roots(&splits));
        self.release_unanchored(id);
        Ok(reports)
    }

    /// One structure.
    pub fn structure(&self, id: StructureId) -> Option<StructureView<'_>> {
        self.structures.get(&id).map(|st| StructureView {
            id,
            solver: &st.solver,
            islands: &st.objects,
            bonds_broken: st.broken,
            fragments: &st.fragments,
        })
    }

    /// The bonds that hold, as line segments for drawing (x, y, z of one end, then of the
    /// other, world frame), structure by structure in bond order: from one fragment's
    /// centre of mass to the other's, or to the bond's centroid for an anchor. Writes
    /// into `out`, reusing its storage; returns the number of segments.
    pub fn write_bond_segments(&self, out: &mut Vec<f32>) -> usize {
        out.clear();
        for st in self.structures.values() {
            let graph = st.solver.graph();
            let islands = graph.islands();
            let pose_of = |node: u32| {
                let object = st.objects.get(&islands[node as usize])?;
                Some(*self.physics.bodies[self.objects.get(object)?.body].position())
            };
            let at = |pose: &Pose, p: [f64; 3]| {
                pose.transform_point(Vector::from_array(p.map(|x| x as f32)))
                    .to_array()
            };
            for (b, bond) in graph.bonds().iter().enumerate() {
                if !graph.is_alive(b as u32) {
                    continue;
                }
                let [a, c] = bond.fragments;
                let Some(pose) = pose_of(a) else {
                    continue;
                };
                let start = at(&pose, st.solver.nodes()[a as usize].centroid);
                let end = if c == shardkit::WORLD {
                    at(&pose, bond.centroid)
                } else {
                    at(&pose, st.solver.nodes()[c as usize].centroid)
                };
                out.extend(start);
                out.extend(end);
            }
        }
        out.len() / 6
    }

    /// The structures, in id order.
    pub fn structures(&self) -> impl Iterator<Item = StructureView<'_>> + '_ {
        self.structures.keys().filter_map(|id| self.structure(*id))
    }
}

/// Solves at most this many budgets in one step while a solve stays too far from balance
/// to wear bonds (its stresses would be wrong).
const MAX_SOLVES_PER_STEP: u32 = 4;

/// One stress step, solved again from its own warm start (at most
/// [`MAX_SOLVES_PER_STEP`] budgets in all) while its residual is above the settings'
/// `wear_residual`: under loads that change each step (contacts in a pile of debris), a
/// nearly loose structure would otherwise never come close enough to balance to wear,
/// and would hold whatever hangs from it.
fn solve_to_wear(
    solver: &mut StressSolver,
    loads: &[NodeLoad],
    settings: &StressSettings,
) -> Result<shardkit::StressStep, shardkit::StressError> {
    let mut step = solver.step(loads)?;
    for _ in 1..MAX_SOLVES_PER_STEP {
        if step.solve.residual <= settings.wear_residual {
            break;
        }
        step = solver.step(loads)?;
    }
    Ok(step)
}

/// A parent body's motion, passed to the bodies of its parts.
#[derive(Clone, Copy, Debug)]
struct Motion {
    linvel: Vector,
    angvel: Vector,
    /// The parent's centre of mass, in world coordinates.
    com: Vector,
}

impl Motion {
    const AT_REST: Motion = Motion {
        linvel: Vector::ZERO,
        angvel: Vector::ZERO,
        com: Vector::ZERO,
    };
}

/// For each island that had a body before `splits`, the islands its nodes are in now
/// (itself included): a split of a split goes back to the first.
fn split_roots(splits: &[shardkit::IslandSplit]) -> BTreeMap<u32, Vec<u32>> {
    let mut root_of: BTreeMap<u32, u32> = BTreeMap::new();
    let mut roots: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
    for s in splits {
        let root = *root_of.get(&s.island).unwrap_or(&s.island);
        let parts = roots.entry(root).or_default();
        parts.insert(s.island);
        for &n in &s.new_islands {
            root_of.insert(n, root);
            parts.insert(n);
        }
    }
    roots
        .into_iter()
        .map(|(root, parts)| (root, parts.into_iter().collect()))
        .collect()
}

/// The wear of an impulse `impulse` at `point` (in the frame of `node`'s island) on the
/// bonds of that island within the material's impact radius. The impulse spreads over
/// those bonds by area, falling linearly to nothing at the radius: each bond takes the
/// share `impulse · (1 − d/r) / (toughness · Σ area_k (1 − d_k/r))` of its health, so
/// that a blow breaks what is near it once it passes the toughness times the bond area
/// around it, and a sliver bond wears no faster than a wide one.
fn impact_wear(
    graph: &SupportGraph,
    node: u32,
    point: [f64; 3],
    impulse: f64,
    m: &StructureMaterial,
    wear: &mut Vec<(u32, f64)>,
) {
    let island = graph.island_of(node);
    let start = wear.len();
    let mut carried = 0.0;
    for (b, bond) in graph.bonds().iter().enumerate() {
        if !graph.is_alive(b as u32) || graph.island_of(bond.fragments[0]) != island {
            continue;
        }
        let d = (0..3)
            .map(|k| (bond.centroid[k] - point[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if d < m.impact_radius {
            let falloff = 1.0 - d / m.impact_radius;
            carried += bond.area * falloff;
            wear.push((b as u32, falloff));
        }
    }
    if carried > 0.0 {
        let scale = impulse / (m.toughness * carried);
        for w in &mut wear[start..] {
            w.1 *= scale;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::split_roots;
    use shardkit::IslandSplit;

    #[test]
    fn a_split_of_a_split_goes_back_to_its_first_island() {
        let splits = [
            IslandSplit {
                island: 0,
                new_islands: vec![3],
            },
            IslandSplit {
                island: 3,
                new_islands: vec![4],
            },
            IslandSplit {
                island: 1,
                new_islands: vec![5],
            },
        ];
        let roots = split_roots(&splits);
        assert_eq!(roots.len(), 2);
        assert_eq!(roots[&0], vec![0, 3, 4]);
        assert_eq!(roots[&1], vec![1, 5]);
    }
}
