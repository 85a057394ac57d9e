//! `shardkit._native`: the Python bindings of shardkit. They translate types and call the
//! core, nothing more (STYLE.md, habit 11): buffers arrive as little-endian bytes of
//! `float32`/`uint32` that `python/shardkit/__init__.py` made from NumPy arrays (after
//! checking their shapes and dtypes), and leave the same way. Every error of the core
//! becomes the exception of the same name (a `ValueError`), carrying its message; the GIL
//! is released while the core works; a panic, which would be a bug, becomes a
//! `RuntimeError` instead of reaching the interpreter.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use shardkit as sk;

pyo3::create_exception!(
    shardkit,
    MeshError,
    PyValueError,
    "The buffers do not make a mesh (shardkit::MeshError)."
);
pyo3::create_exception!(
    shardkit,
    InvariantError,
    PyValueError,
    "The mesh is not a valid solid (shardkit::InvariantError)."
);
pyo3::create_exception!(
    shardkit,
    FractureError,
    PyValueError,
    "A fracture could not be made (shardkit::FractureError)."
);
pyo3::create_exception!(
    shardkit,
    CutError,
    PyValueError,
    "A cut could not close its pieces (shardkit::CutError)."
);
pyo3::create_exception!(
    shardkit,
    PlaneError,
    PyValueError,
    "The plane is not valid (shardkit::PlaneError)."
);
pyo3::create_exception!(
    shardkit,
    RepairError,
    PyValueError,
    "The mesh could not be repaired (shardkit::RepairError)."
);
pyo3::create_exception!(
    shardkit,
    OptionsError,
    PyValueError,
    "An argument of the Python API is of the wrong type, shape or range."
);

pyo3::create_exception!(
    shardkit,
    StressError,
    PyValueError,
    "Bonds, fragments, a material, settings or loads that make no structure (shardkit::StressError, shardkit::SupportGraphError)."
);

mod structures;

/// The most fragments (or sites) one call may ask for, as in the npm package.
const MAX_FRAGMENTS: usize = 10_000;

/// What went wrong, before it becomes a Python exception (built without the GIL).
enum Failure {
    Mesh(sk::MeshError),
    Invariant(sk::InvariantError),
    Fracture(sk::FractureError),
    Cut(sk::CutError),
    Plane(sk::PlaneError),
    Repair(sk::RepairError),
    Options(String),
    Panic(String),
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Mesh(e) => MeshError::new_err(e.to_string()),
            Failure::Invariant(e) => InvariantError::new_err(e.to_string()),
            Failure::Fracture(e) => FractureError::new_err(e.to_string()),
            Failure::Cut(e) => CutError::new_err(e.to_string()),
            Failure::Plane(e) => PlaneError::new_err(e.to_string()),
            Failure::Repair(e) => RepairError::new_err(e.to_string()),
            Failure::Options(m) => OptionsError::new_err(m),
            Failure::Panic(m) => PyRuntimeError::new_err(format!(
                "shardkit panicked (a bug, please report it with the input): {m}"
            )),
        }
    }
}

/// Runs `f` without the GIL, turning a panic into [`Failure::Panic`].
fn guarded<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, Failure> + Send,
) -> Result<T, Failure> {
    py.detach(|| match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let m = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(Failure::Panic(m))
        }
    })
}

fn items<const N: usize>(name: &str, bytes: &[u8]) -> Result<Vec<[f32; N]>, Failure> {
    if bytes.len() % (4 * N) != 0 {
        return Err(Failure::Options(format!(
            "{name} holds {} bytes, not a multiple of {} (n x {N} float32)",
            bytes.len(),
            4 * N
        )));
    }
    Ok(bytes
        .chunks_exact(4 * N)
        .map(|c| {
            std::array::from_fn(|k| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap()))
        })
        .collect())
}

fn words(name: &str, bytes: &[u8]) -> Result<Vec<u32>, Failure> {
    if bytes.len() % 4 != 0 {
        return Err(Failure::Options(format!(
            "{name} holds {} bytes, not a multiple of 4 (uint32)",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect())
}

/// The buffers of one mesh as bytes, before they are read.
struct Input {
    positions: Vec<[f32; 3]>,
    indices: Vec<u32>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Option<Vec<[f32; 2]>>,
    materials: Option<Vec<u32>>,
}

impl Input {
    fn read(
        positions: &[u8],
        indices: &[u8],
        normals: Option<&[u8]>,
        uvs: Option<&[u8]>,
        materials: Option<&[u8]>,
    ) -> Result<Input, Failure> {
        Ok(Input {
            positions: items::<3>("vertices", positions)?,
            indices: words("faces", indices)?,
            normals: normals.map(|b| items::<3>("normals", b)).transpose()?,
            uvs: uvs.map(|b| items::<2>("uvs", b)).transpose()?,
            materials: materials.map(|b| words("materials", b)).transpose()?,
        })
    }

    fn mesh(self) -> Result<sk::Mesh, Failure> {
        sk::Mesh::from_buffers(sk::MeshBuffers {
            positions: self.positions,
            normals: self.normals,
            uvs: self.uvs,
            indices: self.indices,
            materials: self.materials,
        })
        .map_err(Failure::Mesh)
    }
}

fn weld_of(mode: &str, tolerance: f64) -> Result<sk::Weld, Failure> {
    match mode {
        "auto" => Ok(sk::Weld::Auto),
        "off" => Ok(sk::Weld::Off),
        "within" => {
            let t = tolerance as f32;
            if tolerance >= 0.0 && t.is_finite() {
                Ok(sk::Weld::Within(t))
            } else {
                Err(Failure::Options(format!(
                    "weld must be True, False or a finite tolerance of 0 or more, got {tolerance}"
                )))
            }
        }
        other => Err(Failure::Options(format!("unknown weld mode {other:?}"))),
    }
}

fn f32_bytes<'py, const N: usize>(py: Python<'py>, v: &[[f32; N]]) -> Bound<'py, PyBytes> {
    let mut out = Vec::with_capacity(v.len() * N * 4);
    for x in v.iter().flatten() {
        out.extend_from_slice(&x.to_le_bytes());
    }
    PyBytes::new(py, &out)
}

fn u32_bytes<'py>(py: Python<'py>, v: &[u32]) -> Bound<'py, PyBytes> {
    let mut out = Vec::with_capacity(v.len() * 4);
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
    PyBytes::new(py, &out)
}

/// A mesh as a dict of bytes: `vertices`, `faces`, `normals` and `uvs` (or `None`),
/// `materials`.
fn mesh_dict<'py>(py: Python<'py>, mesh: &sk::Mesh) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("vertices", f32_bytes(py, mesh.positions()))?;
    d.set_item("faces", u32_bytes(py, mesh.indices()))?;
    d.set_item("normals", mesh.normals().map(|n| f32_bytes(py, n)))?;
    d.set_item("uvs", mesh.uvs().map(|u| f32_bytes(py, u)))?;
    d.set_item("materials", u32_bytes(py, mesh.materials()))?;
    Ok(d)
}

fn mass_dict<'py>(d: &Bound<'py, PyDict>, m: &sk::MassProperties) -> PyResult<()> {
    d.set_item("volume", m.volume)?;
    d.set_item("centroid", m.centroid.to_vec())?;
    d.set_item(
        "inertia",
        m.inertia.iter().map(|r| r.to_vec()).collect::<Vec<_>>(),
    )?;
    Ok(())
}

fn report_dict<'py>(py: Python<'py>, r: &sk::RepairReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("points_welded", r.points_welded)?;
    d.set_item("collapsed_removed", r.collapsed_removed)?;
    d.set_item("slivers_split", r.slivers_split)?;
    d.set_item("degenerate_removed", r.degenerate_removed)?;
    d.set_item("duplicates_removed", r.duplicates_removed)?;
    d.set_item("holes_closed", r.holes_closed)?;
    d.set_item("triangles_added", r.triangles_added)?;
    d.set_item("holes_left", r.holes_left)?;
    Ok(d)
}

/// The fracture options, named as the Rust ones (and the CLI's flags).
struct Options {
    method: String,
    pieces: usize,
    seed: u64,
    impact: Option<[f64; 3]>,
    radius: Option<f64>,
    falloff: Option<f64>,
    axes: Option<(bool, bool, bool)>,
    normal: Option<[f64; 3]>,
    sites: Option<Vec<[f64; 3]>>,
    max_attempts: u32,
}

fn method_of(o: Options, mesh: &sk::Mesh) -> Result<sk::Method, Failure> {
    if o.pieces < 1 || o.pieces > MAX_FRAGMENTS {
        return Err(Failure::Options(format!(
            "pieces must be from 1 to {MAX_FRAGMENTS}, got {}",
            o.pieces
        )));
    }
    let finite = |p: [f64; 3], name: &str| {
        if p.iter().all(|x| x.is_finite()) {
            Ok(p)
        } else {
            Err(Failure::Options(format!(
                "{name} must be finite, got {p:?}"
            )))
        }
    };
    let impact = o.impact.map(|p| finite(p, "impact")).transpose()?;
    if let Some(r) = o.radius {
        if !(r > 0.0 && r.is_finite()) {
            return Err(Failure::Options(format!(
                "radius must be positive and finite, got {r}"
            )));
        }
    }
    if let Some(f) = o.falloff {
        if !(f >= 0.0 && f.is_finite()) {
            return Err(Failure::Options(format!(
                "falloff must be 0 or more and finite, got {f}"
            )));
        }
    }
    let (lo, hi) = mesh.bounds();
    let size = (0..3)
        .map(|k| hi[k] as f64 - lo[k] as f64)
        .fold(0.0, f64::max);
    let caps = sk::CapOptions::default();
    match o.method.as_str() {
        "planar" => {
            let point = match (impact, o.radius) {
                (Some(point), Some(radius)) => sk::CutPoint::NearImpact { point, radius },
                (Some(point), None) => sk::CutPoint::Impact(point),
                (None, None) => sk::CutPoint::Centre,
                (None, Some(_)) => return Err(Failure::Options("radius needs impact".into())),
            };
            let normals = match o.axes {
                None => sk::Normals::Random,
                Some((x, y, z)) => {
                    if !(x || y || z) {
                        return Err(Failure::Options(
                            "axes must allow at least one of x, y, z".into(),
                        ));
                    }
                    sk::Normals::Axes { x, y, z }
                }
            };
            if !(1..=1000).contains(&o.max_attempts) {
                return Err(Failure::Options(format!(
                    "max_attempts must be from 1 to 1000, got {}",
                    o.max_attempts
                )));
            }
            Ok(sk::Method::Planar(sk::PlanarOptions {
                pieces: o.pieces,
                seed: o.seed,
                point,
                normals,
                caps,
                max_attempts: o.max_attempts,
                parallel: true,
            }))
        }
        "voronoi" => {
            let sites = match (o.sites, impact) {
                (Some(points), _) => {
                    if points.is_empty() || points.len() > MAX_FRAGMENTS {
                        return Err(Failure::Options(format!(
                            "sites must hold 1 to {MAX_FRAGMENTS} points, got {}",
                            points.len()
                        )));
                    }
                    for p in &points {
                        finite(*p, "sites")?;
                    }
                    sk::Sites::Given(points)
                }
                (None, Some(point)) => sk::Sites::Radial {
                    count: o.pieces,
                    point,
                    radius: o.radius.unwrap_or(0.5 * size),
                    falloff: o.falloff.unwrap_or(1.0),
                },
                (None, None) if o.radius.is_some() => {
                    return Err(Failure::Options("radius needs impact".into()))
                }
                (None, None) => sk::Sites::Uniform { count: o.pieces },
            };
            Ok(sk::Method::Voronoi(sk::VoronoiOptions {
                sites,
                seed: o.seed,
                caps,
                parallel: true,
            }))
        }
        "glass" => {
            let pattern = sk::GlassPattern::radial(&sk::PatternOptions {
                seed: o.seed,
                ..sk::PatternOptions::with_sites(o.pieces)
            })
            .map_err(Failure::Fracture)?;
            let normal = o.normal.map(|n| finite(n, "normal")).transpose()?;
            let impact = impact.unwrap_or_else(|| sk::mass_properties(mesh).centroid);
            Ok(sk::Method::Glass(
                pattern,
                sk::GlassOptions {
                    impact,
                    radius: o.radius.unwrap_or(0.5 * size),
                    rotation: 0.0,
                    normal,
                    caps,
                    parallel: true,
                },
            ))
        }
        other => Err(Failure::Options(format!(
            "method must be \"planar\", \"voronoi\" or \"glass\", got {other:?}"
        ))),
    }
}

/// Welds the mesh into a solid (`shardkit::Solid::with_options`) and breaks it
/// (`shardkit::fracture`). Returns the fragments (dicts of bytes and mass properties)
/// and what welding changed.
#[pyfunction]
#[pyo3(signature = (vertices, faces, normals, uvs, materials, method, pieces, seed, impact,
                    radius, falloff, axes, normal, sites, max_attempts, weld, weld_tolerance))]
#[allow(clippy::too_many_arguments)]
fn fracture<'py>(
    py: Python<'py>,
    vertices: &[u8],
    faces: &[u8],
    normals: Option<&[u8]>,
    uvs: Option<&[u8]>,
    materials: Option<&[u8]>,
    method: String,
    pieces: usize,
    seed: u64,
    impact: Option<[f64; 3]>,
    radius: Option<f64>,
    falloff: Option<f64>,
    axes: Option<(bool, bool, bool)>,
    normal: Option<[f64; 3]>,
    sites: Option<Vec<[f64; 3]>>,
    max_attempts: u32,
    weld: &str,
    weld_tolerance: f64,
) -> PyResult<(Vec<Bound<'py, PyDict>>, Bound<'py, PyDict>)> {
    let input = Input::read(vertices, faces, normals, uvs, materials)?;
    let weld = weld_of(weld, weld_tolerance)?;
    let options = Options {
        method,
        pieces,
        seed,
        impact,
        radius,
        falloff,
        axes,
        normal,
        sites,
        max_attempts,
    };
    let (fragments, welding) = guarded(py, move || {
        let mesh = input.mesh()?;
        let method = method_of(options, &mesh)?;
        let solid = sk::Solid::with_options(mesh, &sk::SolidOptions { weld })
            .map_err(Failure::Invariant)?;
        let welding = solid.welding().clone();
        let fragments = sk::fracture(&solid, &method).map_err(Failure::Fracture)?;
        Ok((fragments, welding))
    })?;
    let mut out = Vec::with_capacity(fragments.len());
    for f in &fragments {
        let d = mesh_dict(py, f.mesh())?;
        mass_dict(&d, &f.mass)?;
        d.set_item("id", f.id)?;
        d.set_item("parent", f.parent)?;
        d.set_item("depth", f.depth)?;
        out.push(d);
    }
    Ok((out, report_dict(py, &welding)?))
}

/// Checks and welds a mesh into a solid without breaking it: the welded mesh, its mass
/// properties and what welding changed.
#[pyfunction]
#[pyo3(signature = (vertices, faces, normals, uvs, materials, weld, weld_tolerance))]
#[allow(clippy::too_many_arguments)]
fn prepare<'py>(
    py: Python<'py>,
    vertices: &[u8],
    faces: &[u8],
    normals: Option<&[u8]>,
    uvs: Option<&[u8]>,
    materials: Option<&[u8]>,
    weld: &str,
    weld_tolerance: f64,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let input = Input::read(vertices, faces, normals, uvs, materials)?;
    let weld = weld_of(weld, weld_tolerance)?;
    let (solid, mass) = guarded(py, move || {
        let solid = sk::Solid::with_options(input.mesh()?, &sk::SolidOptions { weld })
            .map_err(Failure::Invariant)?;
        let mass = sk::mass_properties(solid.mesh());
        Ok((solid, mass))
    })?;
    let d = mesh_dict(py, solid.mesh())?;
    mass_dict(&d, &mass)?;
    Ok((d, report_dict(py, solid.welding())?))
}

/// The two sides of a cut, each `None` when empty.
type Halves<'py> = (Option<Bound<'py, PyDict>>, Option<Bound<'py, PyDict>>);

/// Cuts a mesh by the plane through `point` with `normal` (`shardkit::plane_split`, with
/// caps), after welding it as a solid is welded (`shardkit::weld`). Returns the part
/// below (behind the normal) and the part above, each `None` when empty.
#[pyfunction]
#[pyo3(signature = (vertices, faces, normals, uvs, materials, point, normal, weld, weld_tolerance))]
#[allow(clippy::too_many_arguments)]
fn slice<'py>(
    py: Python<'py>,
    vertices: &[u8],
    faces: &[u8],
    normals: Option<&[u8]>,
    uvs: Option<&[u8]>,
    materials: Option<&[u8]>,
    point: [f64; 3],
    normal: [f64; 3],
    weld: &str,
    weld_tolerance: f64,
) -> PyResult<Halves<'py>> {
    let input = Input::read(vertices, faces, normals, uvs, materials)?;
    let weld = weld_of(weld, weld_tolerance)?;
    let split = guarded(py, move || {
        let mesh = input.mesh()?;
        let plane = sk::Plane::new(point, normal).map_err(Failure::Plane)?;
        let (mesh, _) = sk::weld(&mesh, weld);
        sk::plane_split(&mesh, &plane, &sk::CutOptions::default()).map_err(Failure::Cut)
    })?;
    let below = split.below.as_ref().map(|m| mesh_dict(py, m)).transpose()?;
    let above = split.above.as_ref().map(|m| mesh_dict(py, m)).transpose()?;
    Ok((below, above))
}

/// `shardkit::inspect`: the same report as `shardkit validate --json`.
#[pyfunction]
fn inspect<'py>(py: Python<'py>, vertices: &[u8], faces: &[u8]) -> PyResult<Bound<'py, PyDict>> {
    let input = Input::read(vertices, faces, None, None, None)?;
    let r = guarded(py, move || Ok(sk::inspect(&input.mesh()?)))?;
    let d = PyDict::new(py);
    d.set_item("vertices", r.vertices)?;
    d.set_item("points", r.points)?;
    d.set_item("triangles", r.triangles)?;
    d.set_item("closed", r.closed)?;
    d.set_item("oriented", r.oriented)?;
    d.set_item("boundary_edges", r.boundary_edges)?;
    d.set_item("non_manifold_edges", r.non_manifold_edges)?;
    d.set_item("inconsistent_edges", r.inconsistent_edges)?;
    d.set_item("degenerate_triangles", r.degenerate_triangles)?;
    d.set_item("components", r.components)?;
    d.set_item("self_intersections", r.self_intersections)?;
    d.set_item("volume", r.volume)?;
    Ok(d)
}

/// `shardkit::mass_properties` of a closed mesh, for unit density.
#[pyfunction]
fn mass_properties<'py>(
    py: Python<'py>,
    vertices: &[u8],
    faces: &[u8],
) -> PyResult<Bound<'py, PyDict>> {
    let input = Input::read(vertices, faces, None, None, None)?;
    let m = guarded(py, move || Ok(sk::mass_properties(&input.mesh()?)))?;
    let d = PyDict::new(py);
    mass_dict(&d, &m)?;
    Ok(d)
}

/// `shardkit::repair`: the repaired mesh and its report.
#[pyfunction]
#[pyo3(signature = (vertices, faces, normals, uvs, materials, max_hole_edges, weld, weld_tolerance))]
#[allow(clippy::too_many_arguments)]
fn repair<'py>(
    py: Python<'py>,
    vertices: &[u8],
    faces: &[u8],
    normals: Option<&[u8]>,
    uvs: Option<&[u8]>,
    materials: Option<&[u8]>,
    max_hole_edges: usize,
    weld: &str,
    weld_tolerance: f64,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let input = Input::read(vertices, faces, normals, uvs, materials)?;
    let weld = weld_of(weld, weld_tolerance)?;
    let (mesh, report) = guarded(py, move || {
        sk::repair(
            &input.mesh()?,
            &sk::RepairOptions {
                max_hole_edges,
                weld,
            },
        )
        .map_err(Failure::Repair)
    })?;
    Ok((mesh_dict(py, &mesh)?, report_dict(py, &report)?))
}

/// One of the core's built-in meshes (`shardkit::builtin::builtin`).
#[pyfunction]
fn builtin<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let owned = name.to_string();
    let mesh = guarded(py, move || {
        sk::builtin::builtin(&owned).ok_or_else(|| {
            Failure::Options(format!(
                "no built-in mesh {owned:?}; there are {}",
                sk::builtin::BUILTIN_NAMES.join(", ")
            ))
        })
    })?;
    mesh_dict(py, &mesh)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("INSIDE_MATERIAL", sk::INSIDE_MATERIAL)?;
    m.add("BUILTIN_NAMES", sk::builtin::BUILTIN_NAMES.to_vec())?;
    m.add("MAX_FRAGMENTS", MAX_FRAGMENTS)?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add("InvariantError", py.get_type::<InvariantError>())?;
    m.add("FractureError", py.get_type::<FractureError>())?;
    m.add("CutError", py.get_type::<CutError>())?;
    m.add("PlaneError", py.get_type::<PlaneError>())?;
    m.add("RepairError", py.get_type::<RepairError>())?;
    m.add("OptionsError", py.get_type::<OptionsError>())?;
    m.add("StressError", py.get_type::<StressError>())?;
    m.add("WORLD", sk::WORLD)?;
    let c = sk::StressMaterial::CONCRETE;
    let limits = |l: sk::StressLimits| (l.elastic, l.fatal);
    m.add(
        "CONCRETE",
        (
            limits(c.compression),
            limits(c.tension),
            limits(c.shear),
            c.friction,
        ),
    )?;
    m.add_class::<structures::PyStressSolver>()?;
    m.add_function(wrap_pyfunction!(structures::bonds, m)?)?;
    m.add_function(wrap_pyfunction!(fracture, m)?)?;
    m.add_function(wrap_pyfunction!(prepare, m)?)?;
    m.add_function(wrap_pyfunction!(slice, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(mass_properties, m)?)?;
    m.add_function(wrap_pyfunction!(repair, m)?)?;
    m.add_function(wrap_pyfunction!(builtin, m)?)?;
    Ok(())
}
