//! The functions and classes that JS sees. Each translates types and calls the core (or
//! `input`, `options`, `packed`); errors become JS `Error`s named by their kind.

use crate::error::BindError;
use crate::packed::Packed;
use crate::value::{self, Value};
use crate::{input, options};
use wasm_bindgen::prelude::*;

/// A mesh checked once to be a solid (closed, consistently oriented, no degenerate
/// triangle), to be broken as often as needed without checking it again.
#[wasm_bindgen(js_name = Solid)]
pub struct JsSolid {
    solid: shardkit::Solid,
}

#[wasm_bindgen(js_class = Solid)]
impl JsSolid {
    /// Welds and checks flat buffers (3 floats per position and normal, 2 per UV, 3
    /// indices per triangle, one material per triangle; `undefined` for none) and keeps
    /// the solid. `options` (`undefined` for the defaults) is `{ weld }`: `true` (the
    /// default) joins positions equal to within rounding at the mesh's scale, `false`
    /// nothing, a number of 0 or more those within that distance (the core's `Weld`).
    ///
    /// Throws `MeshError` for buffers that make no mesh, `OptionsError` for bad options,
    /// `InvariantError` for a mesh that is not a solid once welded.
    #[wasm_bindgen(constructor)]
    pub fn new(
        positions: &[f32],
        normals: Option<Vec<f32>>,
        uvs: Option<Vec<f32>>,
        indices: &[u32],
        materials: Option<Vec<u32>>,
        options: &JsValue,
    ) -> Result<JsSolid, JsValue> {
        let options = options::solid_options(&value::from_js(options)?)?;
        Ok(JsSolid::with_options(
            positions, normals, uvs, indices, materials, &options,
        )?)
    }

    /// What welding changed when the solid was made.
    #[wasm_bindgen(getter)]
    pub fn welding(&self) -> WeldReport {
        WeldReport::from(self.solid.welding())
    }

    /// Breaks the solid by `options` (see the npm package's `FractureOptions`).
    ///
    /// Throws `OptionsError` for bad options, `FractureError` when the core fails.
    pub fn fracture(&self, options: &JsValue) -> Result<PackedMeshes, JsValue> {
        Ok(fracture_solid(&self.solid, &value::from_js(options)?)?)
    }

    /// The part of the solid below the plane through `point` with `normal` (on the side
    /// the normal points away from), closed by a cap in the inside material: the core's
    /// `plane_split`. Throws `OptionsError` for a plane with a zero normal or a
    /// non-finite value, `FractureError` when the cut fails or leaves nothing below.
    #[wasm_bindgen(js_name = cutBelow)]
    pub fn cut_below(&self, point: &[f64], normal: &[f64]) -> Result<JsSolid, BindError> {
        let three = |v: &[f64], name: &str| -> Result<[f64; 3], BindError> {
            <[f64; 3]>::try_from(v).map_err(|_| {
                BindError::options(format!("{name} must hold 3 numbers, got {}", v.len()))
            })
        };
        let plane = shardkit::Plane::new(three(point, "point")?, three(normal, "normal")?)?;
        let split = shardkit::plane_split(self.solid.mesh(), &plane, &Default::default())?;
        let below = split.below.ok_or_else(|| {
            BindError::new(
                crate::error::ErrorKind::Fracture,
                "nothing of the solid lies below the plane",
            )
        })?;
        // A piece of a solid's cut is a solid as it is: welded already, checked again.
        let as_is = shardkit::SolidOptions {
            weld: shardkit::Weld::Off,
        };
        Ok(JsSolid::from_solid(shardkit::Solid::with_options(
            below, &as_is,
        )?))
    }

    /// The solid's mesh, packed (one mesh).
    pub fn mesh(&self) -> Result<PackedMeshes, JsValue> {
        Ok(PackedMeshes::new(Packed::from_mesh(self.solid.mesh())?))
    }

    /// How many render vertices the mesh has.
    #[wasm_bindgen(getter, js_name = vertexCount)]
    pub fn vertex_count(&self) -> usize {
        self.solid.mesh().vertex_count()
    }

    /// How many triangles the mesh has.
    #[wasm_bindgen(getter, js_name = triangleCount)]
    pub fn triangle_count(&self) -> usize {
        self.solid.mesh().triangle_count()
    }
}

impl JsSolid {
    /// Welds and checks flat buffers as `options` say (see the constructor).
    ///
    /// # Errors
    /// [`crate::ErrorKind::Mesh`] for buffers that make no mesh,
    /// [`crate::ErrorKind::Invariant`] for a mesh that is not a solid once welded.
    pub fn with_options(
        positions: &[f32],
        normals: Option<Vec<f32>>,
        uvs: Option<Vec<f32>>,
        indices: &[u32],
        materials: Option<Vec<u32>>,
        options: &shardkit::SolidOptions,
    ) -> Result<JsSolid, BindError> {
        let mesh = input::mesh(
            positions,
            normals.as_deref(),
            uvs.as_deref(),
            indices,
            materials.as_deref(),
        )?;
        Ok(JsSolid {
            solid: shardkit::Solid::with_options(mesh, options)?,
        })
    }

    /// Wraps a checked solid.
    pub fn from_solid(solid: shardkit::Solid) -> JsSolid {
        JsSolid { solid }
    }

    /// The solid.
    pub fn solid(&self) -> &shardkit::Solid {
        &self.solid
    }

    /// The solid, moved out.
    pub fn into_solid(self) -> shardkit::Solid {
        self.solid
    }
}

/// Breaks `solid` by the options in `options`.
pub(crate) fn fracture_solid(
    solid: &shardkit::Solid,
    options: &Value,
) -> Result<PackedMeshes, BindError> {
    let method = options::method(options, solid.mesh())?;
    let fragments = shardkit::fracture(solid, &method)?;
    Ok(PackedMeshes::new(Packed::from_fragments(&fragments)?))
}

/// Welds and checks the buffers and breaks them by `options` in one call: `new Solid(…,
/// { weld })` then `fracture(options)` with the other options.
#[wasm_bindgen]
pub fn fracture(
    positions: &[f32],
    normals: Option<Vec<f32>>,
    uvs: Option<Vec<f32>>,
    indices: &[u32],
    materials: Option<Vec<u32>>,
    options: &JsValue,
) -> Result<PackedMeshes, JsValue> {
    let (solid, rest) = options::split_solid_options(&value::from_js(options)?)?;
    let solid = JsSolid::with_options(positions, normals, uvs, indices, materials, &solid)?;
    Ok(fracture_solid(solid.solid(), &rest)?)
}

/// Throws `InvariantError` (the core's `check_closed` message) unless the mesh is closed
/// and consistently oriented: every edge between distinct positions used exactly twice,
/// once in each direction. Throws `MeshError` for buffers that make no mesh.
#[wasm_bindgen(js_name = checkClosed)]
pub fn check_closed(positions: &[f32], indices: &[u32]) -> Result<(), JsValue> {
    let mesh = input::mesh(positions, None, None, indices, None)?;
    shardkit::check_closed(&mesh).map_err(BindError::from)?;
    Ok(())
}

/// Every kind of problem of a mesh at once (the core's `inspect`). Throws `MeshError` for
/// buffers that make no mesh.
#[wasm_bindgen]
pub fn inspect(positions: &[f32], indices: &[u32]) -> Result<MeshReport, JsValue> {
    let mesh = input::mesh(positions, None, None, indices, None)?;
    Ok(MeshReport::from(shardkit::inspect(&mesh)))
}

/// A built-in mesh (one of `builtinNames()`), packed; with normals and UVs, about one unit
/// across. Throws `OptionsError` for an unknown name.
#[wasm_bindgen]
pub fn builtin(name: &str) -> Result<PackedMeshes, JsValue> {
    Ok(builtin_mesh(name)?)
}

pub(crate) fn builtin_mesh(name: &str) -> Result<PackedMeshes, BindError> {
    let mesh = shardkit::builtin::builtin(name).ok_or_else(|| {
        BindError::options(format!(
            "unknown built-in mesh \"{name}\" (known: {})",
            shardkit::builtin::BUILTIN_NAMES.join(", ")
        ))
    })?;
    Ok(PackedMeshes::new(Packed::from_mesh(&mesh)?))
}

/// The names `builtin` knows.
#[wasm_bindgen(js_name = builtinNames)]
pub fn builtin_names() -> Vec<String> {
    shardkit::builtin::BUILTIN_NAMES
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// The material of inside (cap) triangles in the packed groups: `0xFFFFFFFF`.
#[wasm_bindgen(js_name = insideMaterial)]
pub fn inside_material() -> u32 {
    shardkit::INSIDE_MATERIAL
}

/// The most fragments one call may ask for.
#[wasm_bindgen(js_name = maxFragments)]
pub fn max_fragments() -> usize {
    options::MAX_FRAGMENTS
}

/// Meshes packed in shared flat buffers with per-mesh offsets (see the npm package's
/// `PackedMeshes` type). Each `take*` method moves its buffer out to JS (one copy for
/// all meshes together) and leaves an empty one behind.
#[wasm_bindgen]
pub struct PackedMeshes {
    packed: Packed,
    count: usize,
}

impl PackedMeshes {
    pub(crate) fn new(packed: Packed) -> PackedMeshes {
        let count = packed.count();
        PackedMeshes { packed, count }
    }

    /// The packed buffers.
    pub fn packed(&self) -> &Packed {
        &self.packed
    }
}

#[wasm_bindgen]
impl PackedMeshes {
    /// How many meshes are packed.
    #[wasm_bindgen(getter)]
    pub fn count(&self) -> usize {
        self.count
    }

    /// Whether every mesh has normals.
    #[wasm_bindgen(getter, js_name = hasNormals)]
    pub fn has_normals(&self) -> bool {
        self.packed.has_normals
    }

    /// Whether every mesh has UVs.
    #[wasm_bindgen(getter, js_name = hasUvs)]
    pub fn has_uvs(&self) -> bool {
        self.packed.has_uvs
    }

    /// Positions, 3 floats per vertex, every mesh's in turn.
    #[wasm_bindgen(js_name = takePositions)]
    pub fn take_positions(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.packed.positions)
    }

    /// Normals, 3 floats per vertex; empty unless `hasNormals`.
    #[wasm_bindgen(js_name = takeNormals)]
    pub fn take_normals(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.packed.normals)
    }

    /// UVs, 2 floats per vertex; empty unless `hasUvs`.
    #[wasm_bindgen(js_name = takeUvs)]
    pub fn take_uvs(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.packed.uvs)
    }

    /// Triangle indices, local to each mesh's vertices, ordered by material.
    #[wasm_bindgen(js_name = takeIndices)]
    pub fn take_indices(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.packed.indices)
    }

    /// Draw groups as (first index, index count, material) triples.
    #[wasm_bindgen(js_name = takeGroups)]
    pub fn take_groups(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.packed.groups)
    }

    /// First vertex of each mesh, and the total at the end (`count + 1` entries).
    #[wasm_bindgen(js_name = takeVertexOffsets)]
    pub fn take_vertex_offsets(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.packed.vertex_offsets)
    }

    /// First index of each mesh, and the total at the end.
    #[wasm_bindgen(js_name = takeIndexOffsets)]
    pub fn take_index_offsets(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.packed.index_offsets)
    }

    /// First group of each mesh, and the total at the end.
    #[wasm_bindgen(js_name = takeGroupOffsets)]
    pub fn take_group_offsets(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.packed.group_offsets)
    }

    /// Signed volume of each mesh.
    #[wasm_bindgen(js_name = takeVolumes)]
    pub fn take_volumes(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.packed.volumes)
    }

    /// Centre of mass of each mesh, 3 per mesh.
    #[wasm_bindgen(js_name = takeCentroids)]
    pub fn take_centroids(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.packed.centroids)
    }

    /// Inertia tensor about the centroid for unit density, 9 per mesh, row-major.
    #[wasm_bindgen(js_name = takeInertia)]
    pub fn take_inertia(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.packed.inertia)
    }

    /// Fragment id of each mesh.
    #[wasm_bindgen(js_name = takeIds)]
    pub fn take_ids(&mut self) -> Vec<u64> {
        std::mem::take(&mut self.packed.ids)
    }

    /// Parent fragment id of each mesh.
    #[wasm_bindgen(js_name = takeParents)]
    pub fn take_parents(&mut self) -> Vec<u64> {
        std::mem::take(&mut self.packed.parents)
    }

    /// Depth of each mesh: 0 for an unbroken mesh, 1 for a first fracture's fragments.
    #[wasm_bindgen(js_name = takeDepths)]
    pub fn take_depths(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.packed.depths)
    }
}

/// What welding changed when a solid was made (the welding counts of the core's
/// `RepairReport`; welding leaves its other counts at 0).
#[wasm_bindgen]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WeldReport {
    /// Points joined into another because their positions were within the tolerance.
    #[wasm_bindgen(js_name = pointsWelded)]
    pub points_welded: usize,
    /// Triangles removed because two of their corners became one point.
    #[wasm_bindgen(js_name = collapsedRemoved)]
    pub collapsed_removed: usize,
    /// Triangles removed because another used the same three points (or the same three
    /// in reverse: both go).
    #[wasm_bindgen(js_name = duplicatesRemoved)]
    pub duplicates_removed: usize,
    /// Zero-area triangles of three distinct collinear points, removed by splitting the
    /// neighbour across their long edge.
    #[wasm_bindgen(js_name = sliversSplit)]
    pub slivers_split: usize,
}

impl From<&shardkit::RepairReport> for WeldReport {
    fn from(r: &shardkit::RepairReport) -> WeldReport {
        WeldReport {
            points_welded: r.points_welded,
            collapsed_removed: r.collapsed_removed,
            duplicates_removed: r.duplicates_removed,
            slivers_split: r.slivers_split,
        }
    }
}

/// What `inspect` found (the core's `MeshReport`).
#[wasm_bindgen]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshReport {
    /// Render vertices.
    pub vertices: usize,
    /// Distinct positions.
    pub points: usize,
    /// Triangles.
    pub triangles: usize,
    /// Edges with a triangle on one side only.
    #[wasm_bindgen(js_name = boundaryEdges)]
    pub boundary_edges: usize,
    /// Edges shared by more than two triangles.
    #[wasm_bindgen(js_name = nonManifoldEdges)]
    pub non_manifold_edges: usize,
    /// Edges used twice in the same direction.
    #[wasm_bindgen(js_name = inconsistentEdges)]
    pub inconsistent_edges: usize,
    /// Zero-area triangles.
    #[wasm_bindgen(js_name = degenerateTriangles)]
    pub degenerate_triangles: usize,
    /// Connected components.
    pub components: usize,
    /// Pairs of triangles that pass through each other (counted up to 1,000).
    #[wasm_bindgen(js_name = selfIntersections)]
    pub self_intersections: usize,
    /// Signed volume (meaningful when closed and oriented).
    pub volume: f64,
    /// No boundary and no non-manifold edge.
    pub closed: bool,
    /// No edge used twice in one direction, and positive volume when closed.
    pub oriented: bool,
}

impl From<shardkit::MeshReport> for MeshReport {
    fn from(r: shardkit::MeshReport) -> MeshReport {
        MeshReport {
            vertices: r.vertices,
            points: r.points,
            triangles: r.triangles,
            boundary_edges: r.boundary_edges,
            non_manifold_edges: r.non_manifold_edges,
            inconsistent_edges: r.inconsistent_edges,
            degenerate_triangles: r.degenerate_triangles,
            components: r.components,
            self_intersections: r.self_intersections,
            volume: r.volume,
            closed: r.closed,
            oriented: r.oriented,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::ErrorKind;

    #[test]
    fn every_builtin_fractures_into_closed_fragments() {
        for name in builtin_names() {
            let mesh = shardkit::builtin::builtin(&name).unwrap();
            let solid = shardkit::Solid::new(mesh).unwrap();
            let options = Value::Map(vec![
                ("fractureMethod".into(), Value::String("planar".into())),
                ("fragmentCount".into(), Value::Number(5.0)),
            ]);
            let out = fracture_solid(&solid, &options).unwrap();
            let p = out.packed();
            assert!(out.count() >= 5, "{name}: {}", out.count());
            for i in 0..out.count() {
                let (v0, v1) = (
                    p.vertex_offsets[i] as usize,
                    p.vertex_offsets[i + 1] as usize,
                );
                let (i0, i1) = (p.index_offsets[i] as usize, p.index_offsets[i + 1] as usize);
                let m = input::mesh(
                    &p.positions[3 * v0..3 * v1],
                    None,
                    None,
                    &p.indices[i0..i1],
                    None,
                )
                .unwrap();
                shardkit::check_closed(&m).unwrap_or_else(|e| panic!("{name} {i}: {e}"));
            }
        }
    }

    /// A tetrahedron whose faces use copies of two corners: one at `-0` where the corner
    /// is at `+0` (one point already: exact welding folds the zeros), one a rounding step
    /// (1 ulp) off, which only welding with a tolerance joins.
    fn tetrahedron_with_seams() -> (Vec<f32>, Vec<u32>) {
        let one_up = f32::from_bits(1.0f32.to_bits() + 1);
        #[rustfmt::skip]
        let positions = vec![
            0., 0., 0.,  1., 0., 0.,  0., 1., 0.,  0., 0., 1.,
            -0., -0., -0.,  0., 0., one_up,
        ];
        // Face (0, 3, 2) uses the copy 4 of 0; face (1, 2, 3) the copy 5 of 3.
        let indices = vec![0, 2, 1, 0, 1, 3, 4, 3, 2, 1, 2, 5];
        (positions, indices)
    }

    #[test]
    fn solids_are_welded_by_default_and_say_what_changed() {
        let (p, i) = tetrahedron_with_seams();
        let solid = JsSolid::with_options(&p, None, None, &i, None, &Default::default()).unwrap();
        assert_eq!(
            solid.welding(),
            WeldReport {
                points_welded: 1,
                ..WeldReport::default()
            }
        );
        assert_eq!(
            solid.vertex_count(),
            6,
            "vertices stay, for their attributes"
        );
        shardkit::check_closed(solid.solid().mesh()).unwrap();
        let out = fracture_solid(
            solid.solid(),
            &Value::Map(vec![("fragmentCount".into(), Value::Number(4.0))]),
        )
        .unwrap();
        assert_eq!(out.count(), 4);

        // Without welding, or with equal positions only, the copy a step off is a hole.
        for weld in [shardkit::Weld::Off, shardkit::Weld::Within(0.0)] {
            let options = shardkit::SolidOptions { weld };
            let e = JsSolid::with_options(&p, None, None, &i, None, &options)
                .err()
                .unwrap();
            assert_eq!(e.kind, ErrorKind::Invariant, "{weld:?}: {e}");
            assert!(
                e.message.ends_with("is a boundary: the mesh is open"),
                "{e}"
            );
        }
        let mut exact = p.clone();
        exact[17] = 1.0;
        for weld in [shardkit::Weld::Off, shardkit::Weld::Within(0.0)] {
            let options = shardkit::SolidOptions { weld };
            let s = JsSolid::with_options(&exact, None, None, &i, None, &options).unwrap();
            assert_eq!(s.welding(), WeldReport::default(), "{weld:?}");
        }
    }

    #[test]
    fn a_cut_piece_is_not_welded_again() {
        let mesh = shardkit::builtin::builtin("sphere").unwrap();
        let solid = JsSolid::from_solid(shardkit::Solid::new(mesh).unwrap());
        let below = solid.cut_below(&[0.0, 0.1, 0.0], &[0.3, 1.0, 0.2]).unwrap();
        assert_eq!(below.welding(), WeldReport::default());
        assert!(below.triangle_count() > 0);
    }

    #[test]
    fn unknown_builtin_is_an_options_error() {
        let e = builtin_mesh("teapot").err().unwrap();
        assert_eq!(e.kind, ErrorKind::Options);
        assert!(e.message.contains("\"teapot\"") && e.message.contains("bunny"));
        assert_eq!(builtin_mesh("bunny").unwrap().count(), 1);
    }

    #[test]
    fn take_moves_the_buffer_out_once() {
        let mut b = builtin_mesh("cube").unwrap();
        let n = b.packed().positions.len();
        assert!(n > 0);
        assert_eq!(b.take_positions().len(), n);
        assert!(b.take_positions().is_empty());
        assert_eq!(b.count(), 1);
    }
}
