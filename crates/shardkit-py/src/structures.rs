//! Bonds and the stress solver for Python: `shardkit::fragment_bonds`,
//! `shardkit::anchor_bonds` and `shardkit::StressSolver`, with arrays as little-endian
//! bytes (`float64` for geometry and loads, `uint32` for indices) that
//! `python/shardkit/__init__.py` makes and reads.

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use shardkit as sk;

use crate::{guarded, u32_bytes, words, Failure, Input, StressError};

/// `n x N` `float64` values from bytes.
fn doubles<const N: usize>(name: &str, bytes: &[u8]) -> Result<Vec<[f64; N]>, Failure> {
    if bytes.len() % (8 * N) != 0 {
        return Err(Failure::Options(format!(
            "{name} holds {} bytes, not a multiple of {} (n x {N} float64)",
            bytes.len(),
            8 * N
        )));
    }
    Ok(bytes
        .chunks_exact(8 * N)
        .map(|c| {
            std::array::from_fn(|k| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().unwrap()))
        })
        .collect())
}

fn f64_bytes<'py>(py: Python<'py>, v: impl IntoIterator<Item = f64>) -> Bound<'py, PyBytes> {
    let out: Vec<u8> = v.into_iter().flat_map(f64::to_le_bytes).collect();
    PyBytes::new(py, &out)
}

/// A bond list as a dict of bytes: `pairs` (k x 2 uint32, the world as `WORLD`),
/// `area` (k), `centroid` and `normal` (k x 3).
fn bonds_dict<'py>(py: Python<'py>, bonds: &[sk::Bond]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let pairs: Vec<u32> = bonds.iter().flat_map(|b| b.fragments).collect();
    d.set_item("pairs", u32_bytes(py, &pairs))?;
    d.set_item("area", f64_bytes(py, bonds.iter().map(|b| b.area)))?;
    d.set_item(
        "centroid",
        f64_bytes(py, bonds.iter().flat_map(|b| b.centroid)),
    )?;
    d.set_item("normal", f64_bytes(py, bonds.iter().flat_map(|b| b.normal)))?;
    Ok(d)
}

/// The bonds between `meshes` where their faces of `material` meet
/// (`shardkit::fragment_bonds`), then those to the anchors (`shardkit::anchor_bonds`):
/// the volumes below the planes `below` (point, normal) and the boxes `boxes` (min, max).
#[pyfunction]
#[pyo3(signature = (meshes, material, min_area, below, boxes))]
pub(crate) fn bonds<'py>(
    py: Python<'py>,
    meshes: Vec<(Vec<u8>, Vec<u8>, Vec<u8>)>,
    material: u32,
    min_area: f64,
    below: Vec<([f64; 3], [f64; 3])>,
    boxes: Vec<([f64; 3], [f64; 3])>,
) -> PyResult<Bound<'py, PyDict>> {
    let bonds = guarded(py, move || {
        let meshes = meshes
            .iter()
            .map(|(v, f, m)| Input::read(v, f, None, None, Some(&m[..]))?.mesh())
            .collect::<Result<Vec<_>, _>>()?;
        let mut anchors = Vec::with_capacity(below.len() + boxes.len());
        for (point, normal) in below {
            let plane = sk::Plane::new(point, normal).map_err(Failure::Plane)?;
            anchors.push(sk::Anchor::Below(plane));
        }
        for (min, max) in boxes {
            anchors.push(sk::Anchor::Box { min, max });
        }
        let refs: Vec<&sk::Mesh> = meshes.iter().collect();
        let options = sk::BondOptions { material, min_area };
        let mut bonds = sk::fragment_bonds(&refs, &options);
        bonds.extend(sk::anchor_bonds(&refs, &anchors));
        Ok(bonds)
    })?;
    bonds_dict(py, &bonds)
}

/// `shardkit::StressSolver`: a structure's bonds under load.
#[pyclass(name = "StressSolver", module = "shardkit._native")]
pub(crate) struct PyStressSolver {
    inner: sk::StressSolver,
}

fn stress_failure(e: impl std::fmt::Display) -> PyErr {
    StressError::new_err(e.to_string())
}

/// Nodes from `centroids` (n x 3), `masses` and `inertias` (n).
fn nodes(centroids: &[u8], masses: &[u8], inertias: &[u8]) -> Result<Vec<sk::StressNode>, Failure> {
    let centroids = doubles::<3>("centroids", centroids)?;
    let masses = doubles::<1>("masses", masses)?;
    let inertias = doubles::<1>("inertias", inertias)?;
    if masses.len() != centroids.len() || inertias.len() != centroids.len() {
        return Err(Failure::Options(format!(
            "{} centroids, {} masses and {} inertias: one of each per fragment",
            centroids.len(),
            masses.len(),
            inertias.len()
        )));
    }
    Ok(centroids
        .iter()
        .zip(masses.iter().zip(&inertias))
        .map(|(&centroid, (m, i))| sk::StressNode {
            centroid,
            mass: m[0],
            inertia: i[0],
        })
        .collect())
}

/// Bonds from the arrays of a bonds dict.
fn bond_list(
    pairs: &[u8],
    area: &[u8],
    centroid: &[u8],
    normal: &[u8],
) -> Result<Vec<sk::Bond>, Failure> {
    let pairs = words("pairs", pairs)?;
    let area = doubles::<1>("area", area)?;
    let centroid = doubles::<3>("centroid", centroid)?;
    let normal = doubles::<3>("normal", normal)?;
    let k = area.len();
    if pairs.len() != 2 * k || centroid.len() != k || normal.len() != k {
        return Err(Failure::Options(format!(
            "bonds: {} pairs, {} areas, {} centroids and {} normals: one of each per bond",
            pairs.len() / 2,
            k,
            centroid.len(),
            normal.len()
        )));
    }
    Ok((0..k)
        .map(|b| sk::Bond {
            fragments: [pairs[2 * b], pairs[2 * b + 1]],
            area: area[b][0],
            centroid: centroid[b],
            normal: normal[b],
        })
        .collect())
}

/// Force and torque per node from `forces` and `torques` (n x 3 each).
fn loads(forces: &[u8], torques: &[u8]) -> Result<Vec<sk::NodeLoad>, Failure> {
    let forces = doubles::<3>("forces", forces)?;
    let torques = doubles::<3>("torques", torques)?;
    if forces.len() != torques.len() {
        return Err(Failure::Options(format!(
            "{} forces and {} torques: one of each per fragment",
            forces.len(),
            torques.len()
        )));
    }
    Ok(forces
        .into_iter()
        .zip(torques)
        .map(|(force, torque)| sk::NodeLoad { force, torque })
        .collect())
}

/// A step as Python gets it: iterations, residual, damaged and broken bonds (uint32
/// bytes), and `(island, new_islands)` per split.
type StepOut<'py> = (
    u32,
    f64,
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
    Vec<(u32, Vec<u32>)>,
);

fn splits_list(splits: &[sk::IslandSplit]) -> Vec<(u32, Vec<u32>)> {
    splits
        .iter()
        .map(|s| (s.island, s.new_islands.clone()))
        .collect()
}

#[pymethods]
impl PyStressSolver {
    /// The solver of the structure whose fragments are the nodes (`centroids`, `masses`,
    /// `inertias`) joined by the bonds (`pairs`, `area`, `centroid`, `normal`), of a
    /// material with limits `[compression, tension, shear]` (each `(elastic, fatal)`) and
    /// `friction`, solved as `settings` say.
    #[new]
    #[pyo3(signature = (centroids, masses, inertias, pairs, area, centroid, normal, limits,
                        friction, max_iterations, tolerance, area_weighted, max_breaks,
                        wear_residual))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        centroids: &[u8],
        masses: &[u8],
        inertias: &[u8],
        pairs: &[u8],
        area: &[u8],
        centroid: &[u8],
        normal: &[u8],
        limits: [(f64, f64); 3],
        friction: f64,
        max_iterations: u32,
        tolerance: f64,
        area_weighted: bool,
        max_breaks: u32,
        wear_residual: f64,
    ) -> PyResult<Self> {
        let nodes = nodes(centroids, masses, inertias)?;
        let bonds = bond_list(pairs, area, centroid, normal)?;
        let graph = sk::SupportGraph::new(nodes.len(), bonds).map_err(stress_failure)?;
        let limit = |(elastic, fatal): (f64, f64)| sk::StressLimits { elastic, fatal };
        let material = sk::StressMaterial {
            compression: limit(limits[0]),
            tension: limit(limits[1]),
            shear: limit(limits[2]),
            friction,
        };
        let settings = sk::StressSettings {
            max_iterations,
            tolerance,
            area_weighted,
            max_breaks,
            wear_residual,
        };
        let inner =
            sk::StressSolver::new(graph, nodes, material, settings).map_err(stress_failure)?;
        Ok(PyStressSolver { inner })
    }

    /// One step under the loads: solves, wears and breaks bonds, splits islands. Returns
    /// `(iterations, residual, damaged, broken, splits)`: bond indices as uint32 bytes,
    /// and `(island, new_islands)` per split.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        forces: &[u8],
        torques: &[u8],
    ) -> PyResult<StepOut<'py>> {
        let loads = loads(forces, torques)?;
        let inner = &mut self.inner;
        let step = py.detach(|| inner.step(&loads)).map_err(stress_failure)?;
        Ok((
            step.solve.iterations,
            step.solve.residual,
            u32_bytes(py, &step.damaged),
            u32_bytes(py, &step.broken),
            splits_list(&step.splits),
        ))
    }

    /// Solves under the loads without wearing any bond: `(iterations, residual)`.
    fn solve(&mut self, py: Python<'_>, forces: &[u8], torques: &[u8]) -> PyResult<(u32, f64)> {
        let loads = loads(forces, torques)?;
        let inner = &mut self.inner;
        let report = py.detach(|| inner.solve(&loads)).map_err(stress_failure)?;
        Ok((report.iterations, report.residual))
    }

    /// Breaks the bonds now (indices past the end are ignored); the islands that split.
    fn break_bonds(&mut self, bonds: Vec<u32>) -> Vec<(u32, Vec<u32>)> {
        splits_list(&self.inner.break_bonds(&bonds))
    }

    /// Each bond's health (1 whole, 0 broken), float64 bytes.
    fn health<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        f64_bytes(py, self.inner.health().iter().copied())
    }

    /// Each bond's last stress, `[compression, tension, shear]` in pascals, float64 bytes.
    fn stresses<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let s = self.inner.stresses();
        f64_bytes(
            py,
            s.iter().flat_map(|s| [s.compression, s.tension, s.shear]),
        )
    }

    /// Each bond's last impulse, `[force, torque]` on its first fragment, float64 bytes.
    fn impulses<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let i = self.inner.impulses();
        f64_bytes(
            py,
            i.iter().flat_map(|i| i.force.into_iter().chain(i.torque)),
        )
    }

    /// Each fragment's island, uint32 bytes.
    fn islands<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        u32_bytes(py, self.inner.graph().islands())
    }

    /// Whether each island has a bond to the world.
    fn anchored_islands(&self) -> Vec<bool> {
        self.inner.graph().anchored_islands()
    }

    /// How many bonds hold.
    fn alive_bond_count(&self) -> usize {
        self.inner.graph().alive_bond_count()
    }
}
