//! The named scenes of structures that stand and collapse by load: `wall-collapse`,
//! `bridge`, `house` and `glass-frame`. Their fragments are made at load, seeded by the
//! world's seed (the wall's bricks are laid the same for every seed).

use crate::scenes::{floor, Action};
use crate::structure::{StructureMaterial, StructureParts};
use crate::world::{DestructionWorld, WorldError, WorldOptions};
use shardkit::{
    builtin, fracture, Anchor, CapOptions, GlassOptions, GlassPattern, Mesh, MeshBuffers, Method,
    PatternOptions, Sites, Solid, StressLimits, StressMaterial, VoronoiOptions, INSIDE_MATERIAL,
};

const IDENTITY: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// A box of `size` with its least corner at `min`.
fn box_mesh(min: [f32; 3], size: [f32; 3]) -> Result<Mesh, WorldError> {
    builtin::cube(1.0)
        .map_positions(|p| [0, 1, 2].map(|k| min[k] + (p[k] + 0.5) * size[k]))
        .map_err(|_| WorldError::InvalidOption("scene mesh"))
}

fn solid(mesh: Mesh) -> Result<Solid, WorldError> {
    Solid::new(mesh).map_err(WorldError::Mesh)
}

/// A world of `options` with the scenes' floor.
fn floored(options: WorldOptions) -> Result<DestructionWorld, WorldError> {
    let mut w = DestructionWorld::new(options)?;
    floor(&mut w)?;
    Ok(w)
}

/// Fires a steel ball of `radius` from `origin` at `velocity` at step `step`.
fn fire_steel(
    script: &mut Vec<(u64, Action)>,
    step: u64,
    origin: [f32; 3],
    velocity: [f32; 3],
    radius: f32,
) {
    script.push((
        step,
        Action::Fire {
            origin,
            velocity,
            radius,
            density: 7800.0,
        },
    ));
}

/// `mesh` broken into the Voronoi cells of `count` uniform sites, seeded by `seed`.
fn voronoi_pieces(mesh: Mesh, count: usize, seed: u64) -> Result<Vec<Solid>, WorldError> {
    let method = Method::Voronoi(VoronoiOptions {
        sites: Sites::Uniform { count },
        seed,
        caps: CapOptions::default(),
        parallel: false,
    });
    let pieces = fracture(&solid(mesh)?, &method)
        .map_err(|_| WorldError::InvalidOption("scene fracture"))?;
    Ok(pieces.into_iter().map(|f| f.solid).collect())
}

/// A wall of `courses` courses of bricks laid in running bond (each course shifted by
/// half a brick, with half bricks at its ends) in the box of `size` at `min`, `per_course`
/// whole bricks long, and the bonds where the bricks' faces meet (the mortar joints).
/// At each x of `control_joints` every course has a joint: a straight vertical joint
/// from the floor to the top (a movement joint), across which the courses do not
/// overlap, so that the panels on either side hold to each other by head joints alone.
fn brick_wall(
    min: [f32; 3],
    size: [f32; 3],
    courses: usize,
    per_course: usize,
    control_joints: &[f32],
) -> Result<(Vec<Solid>, Vec<shardkit::Bond>), WorldError> {
    let (length, height) = (size[0] / per_course as f32, size[1] / courses as f32);
    let mut meshes = Vec::new();
    for course in 0..courses {
        let y = min[1] + course as f32 * height;
        // Joints along the course, from one end to the other.
        let mut joints: Vec<f32> = (0..=per_course).map(|i| i as f32 * length).collect();
        if course % 2 == 1 {
            joints = std::iter::once(0.0)
                .chain((0..per_course).map(|i| (i as f32 + 0.5) * length))
                .chain(std::iter::once(size[0]))
                .collect();
        }
        for &x in control_joints {
            let at = x - min[0];
            if !joints.iter().any(|j| (j - at).abs() < 1e-4 * size[0]) {
                joints.push(at);
            }
        }
        joints.sort_by(f32::total_cmp);
        for pair in joints.windows(2) {
            let brick = box_mesh(
                [min[0] + pair[0], y, min[2]],
                [pair[1] - pair[0], height, size[2]],
            )?;
            meshes.push(all_faces_bond(&brick)?);
        }
    }
    let refs: Vec<&Mesh> = meshes.iter().collect();
    let bonds = shardkit::fragment_bonds(&refs, &shardkit::BondOptions::default());
    let solids = meshes
        .into_iter()
        .map(solid)
        .collect::<Result<Vec<_>, _>>()?;
    Ok((solids, bonds))
}

/// `mesh` with every face of the cap material, so that parts built apart (a wall and the
/// slab it stands on) bond where their faces meet, as fragments of one body do.
fn all_faces_bond(mesh: &Mesh) -> Result<Mesh, WorldError> {
    let mut b: MeshBuffers = mesh.to_buffers();
    b.materials = Some(vec![INSIDE_MATERIAL; b.indices.len() / 3]);
    Mesh::from_buffers(b).map_err(|_| WorldError::InvalidOption("scene mesh"))
}

/// Limits of brittle masonry (no wear before the fatal limit): 4 MPa in compression,
/// 0.2 MPa in tension and in shear, several times the largest stress that a standing
/// Voronoi wall of 80 pieces puts on its bonds.
fn masonry() -> StressMaterial {
    let limits = |fatal: f64| StressLimits {
        elastic: fatal,
        fatal,
    };
    StressMaterial {
        compression: limits(4e6),
        tension: limits(2e5),
        shear: limits(2e5),
        friction: 0.0,
    }
}

/// The scenes' masonry: [`masonry`]'s limits; impacts from 20 kN wear the bonds within
/// 0.9 m, which break under 1,000 N·s per m² of bond area.
fn masonry_structure() -> StructureMaterial {
    StructureMaterial {
        stress: masonry(),
        toughness: 1000.0,
        impact_strength: 20_000.0,
        impact_radius: 0.9,
        ..Default::default()
    }
}

/// Brickwork in lime mortar: the mortar holds 20 kPa in tension and 5 kPa in shear
/// (both fatal at once), and a joint pressed shut grips by Coulomb friction 0.7, so a bed
/// joint under the wall's weight holds where a joint that hangs lets go. Impacts from
/// 60 kN (a shot, not a falling brick) wear the joints within 0.6 m, which break under
/// 8,000 N·s per m² of joint; at
/// most two joints break by stress in one step, the most overstressed first, so that
/// cracks run from where the load is worst; joints are judged on solves within 3% of
/// balance, as the debris piled against the wall keeps its loads moving.
fn brickwork() -> StructureMaterial {
    let limits = |fatal: f64| StressLimits {
        elastic: fatal,
        fatal,
    };
    StructureMaterial {
        stress: StressMaterial {
            compression: limits(4e6),
            tension: limits(2e4),
            shear: limits(5e3),
            friction: 0.7,
        },
        solver: shardkit::StressSettings {
            max_breaks: 2,
            wear_residual: 3e-2,
            ..Default::default()
        },
        toughness: 8000.0,
        impact_strength: 60_000.0,
        impact_radius: 0.6,
        ..Default::default()
    }
}

/// The structure scene `name`, or `None` when it is not one.
pub(crate) fn structure_scene(
    name: &str,
    options: WorldOptions,
    script: &mut Vec<(u64, Action)>,
) -> Option<Result<DestructionWorld, WorldError>> {
    let build = match name {
        "wall-collapse" => wall_collapse,
        "bridge" => bridge,
        "house" => house,
        "glass-frame" => glass_frame,
        _ => return None,
    };
    Some(build(options, script))
}

/// A 4 × 2.5 × 0.3 m brick wall (10 courses of 0.5 × 0.25 m bricks in running bond,
/// [`brickwork`], with movement joints 1 m either side of its middle) standing on the
/// floor (anchored where it touches it), its lower middle shot out by four 0.25 m steel
/// balls at 30 m/s, a quarter of a second apart: the middle panel above the hole hangs
/// on its head joints, which let go, and it falls; the side panels stand.
fn wall_collapse(
    options: WorldOptions,
    script: &mut Vec<(u64, Action)>,
) -> Result<DestructionWorld, WorldError> {
    let mut w = floored(options)?;
    let (fragments, bonds) = brick_wall([-2.0, 0.0, -0.15], [4.0, 2.5, 0.3], 10, 8, &[-1.0, 1.0])?;
    let parts = StructureParts {
        fragments,
        bonds: Some(bonds),
        anchor_to_statics: true,
        ..Default::default()
    };
    w.add_structure(parts, [0.0; 3], IDENTITY, brickwork())?;
    for (i, (x, y)) in [(-0.4, 0.35), (0.4, 0.35), (-0.4, 0.85), (0.4, 0.85)]
        .into_iter()
        .enumerate()
    {
        fire_steel(
            script,
            10 + 15 * i as u64,
            [x, y, 4.0],
            [0.0, 0.0, -30.0],
            0.25,
        );
    }
    Ok(w)
}

/// An 8 m concrete span (0.4 m deep, 1.5 m wide, 2 m up) of 48 Voronoi pieces, anchored
/// in its last half metre at each end, hit at its middle from above by a 0.25 m steel
/// ball at 30 m/s.
fn bridge(
    options: WorldOptions,
    script: &mut Vec<(u64, Action)>,
) -> Result<DestructionWorld, WorldError> {
    let mut w = floored(options)?;
    let span = box_mesh([-4.0, 1.8, -0.75], [8.0, 0.4, 1.5])?;
    let anchors = vec![
        Anchor::Box {
            min: [-4.1, 1.7, -0.85],
            max: [-3.5, 2.3, 0.85],
        },
        Anchor::Box {
            min: [3.5, 1.7, -0.85],
            max: [4.1, 2.3, 0.85],
        },
    ];
    // Piers under the anchored ends, for the eye.
    w.add_static_box([-3.75, 0.9, 0.0], [0.25, 0.9, 0.75])?;
    w.add_static_box([3.75, 0.9, 0.0], [0.25, 0.9, 0.75])?;
    let parts = StructureParts {
        fragments: voronoi_pieces(span, 48, options.seed)?,
        anchors,
        ..Default::default()
    };
    let material = StructureMaterial {
        stress: StressMaterial::CONCRETE,
        impact_radius: 0.8,
        ..masonry_structure()
    };
    w.add_structure(parts, [0.0; 3], IDENTITY, material)?;
    fire_steel(script, 10, [0.0, 5.0, 0.0], [0.0, -30.0, 0.0], 0.25);
    Ok(w)
}

/// A 4 × 3 × 4 m house: a floor slab on the ground (anchored), four walls 0.2 m thick and
/// a roof slab, each broken into Voronoi pieces and bonded where they meet; a heavy ball
/// knocks out the corner at (+x, +z).
fn house(
    options: WorldOptions,
    script: &mut Vec<(u64, Action)>,
) -> Result<DestructionWorld, WorldError> {
    let mut w = floored(options)?;
    let t = 0.2;
    let parts: [([f32; 3], [f32; 3], usize); 6] = [
        ([-2.0, 0.0, -2.0], [4.0, t, 4.0], 12),
        ([-2.0, t, -2.0], [4.0, 2.6, t], 16),
        ([-2.0, t, 2.0 - t], [4.0, 2.6, t], 16),
        ([-2.0, t, -2.0 + t], [t, 2.6, 4.0 - 2.0 * t], 14),
        ([2.0 - t, t, -2.0 + t], [t, 2.6, 4.0 - 2.0 * t], 14),
        ([-2.0, 2.6 + t, -2.0], [4.0, t, 4.0], 16),
    ];
    let mut fragments = Vec::new();
    for (i, (min, size, count)) in parts.into_iter().enumerate() {
        let pieces = voronoi_pieces(box_mesh(min, size)?, count, options.seed ^ i as u64)?;
        fragments.extend(pieces);
    }
    let meshes = fragments
        .iter()
        .map(|s| all_faces_bond(s.mesh()))
        .collect::<Result<Vec<_>, _>>()?;
    let refs: Vec<&Mesh> = meshes.iter().collect();
    let bonds = shardkit::fragment_bonds(&refs, &shardkit::BondOptions::default());
    let parts = StructureParts {
        fragments,
        bonds: Some(bonds),
        anchor_to_statics: true,
        ..Default::default()
    };
    w.add_structure(parts, [0.0; 3], IDENTITY, masonry_structure())?;
    fire_steel(script, 10, [5.0, 1.0, 5.0], [-20.0, 0.0, -20.0], 0.35);
    Ok(w)
}

/// The `glass-pane` pane (1.5 × 1 m, 1 cm thick) broken ahead of time by a radial glass
/// pattern of 60 shards around where the ball will hit, held in a frame of four static
/// bars that anchor the rim's shards; the ball at 30 m/s breaks the bonds near it.
fn glass_frame(
    options: WorldOptions,
    script: &mut Vec<(u64, Action)>,
) -> Result<DestructionWorld, WorldError> {
    let mut w = floored(options)?;
    let (half_w, half_h, y) = (0.75f32, 0.5f32, 1.2f32);
    let bar = 0.05;
    w.add_static_box(
        [0.0, y + half_h + bar, 0.0],
        [half_w + 2.0 * bar, bar, 0.03],
    )?;
    w.add_static_box(
        [0.0, y - half_h - bar, 0.0],
        [half_w + 2.0 * bar, bar, 0.03],
    )?;
    w.add_static_box([half_w + bar, y, 0.0], [bar, half_h, 0.03])?;
    w.add_static_box([-half_w - bar, y, 0.0], [bar, half_h, 0.03])?;
    let pane = box_mesh(
        [-half_w, y - half_h, -0.005],
        [2.0 * half_w, 2.0 * half_h, 0.01],
    )?;
    let pattern = GlassPattern::radial(&PatternOptions::with_sites(60))
        .map_err(|_| WorldError::InvalidOption("glass pattern"))?;
    let glass = GlassOptions {
        impact: [0.2, 1.3, 0.0],
        radius: 0.6,
        rotation: (options.seed % 6283) as f64 * 1e-3,
        ..Default::default()
    };
    let shards = fracture(&solid(pane)?, &Method::Glass(pattern, glass))
        .map_err(|_| WorldError::InvalidOption("scene fracture"))?;
    let parts = StructureParts {
        fragments: shards.into_iter().map(|f| f.solid).collect(),
        anchor_to_statics: true,
        ..Default::default()
    };
    let glass_limits = |fatal: f64| StressLimits {
        elastic: fatal,
        fatal,
    };
    let material = StructureMaterial {
        density: 2500.0,
        stress: StressMaterial {
            compression: glass_limits(1e8),
            tension: glass_limits(3e5),
            shear: glass_limits(3e5),
            friction: 0.0,
        },
        impact_strength: 200.0,
        toughness: 2000.0,
        impact_radius: 0.25,
        restitution: 0.2,
        ..Default::default()
    };
    w.add_structure(parts, [0.0; 3], IDENTITY, material)?;
    fire_steel(script, 10, [0.2, 1.3, 3.0], [0.0, 0.0, -30.0], 0.05);
    Ok(w)
}
