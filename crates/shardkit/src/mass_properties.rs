//! Volume, centroid and inertia of a closed mesh by the divergence theorem.
//!
//! After D. Eberly, "Polyhedral Mass Properties (Revisited)", Geometric Tools, 2002
//! (itself after B. Mirtich, "Fast and Accurate Computation of Polyhedral Mass
//! Properties", 1996). Integrals are taken in `f64` relative to the bounds' centre, so
//! that far-from-origin meshes keep their precision. This replaces the thesis's
//! bounding-box mass estimate (thesis 5).

use crate::mesh::Mesh;

/// Mass properties of a solid of unit density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Signed volume: positive for an outward-oriented closed mesh.
    pub volume: f64,
    /// Centre of mass.
    pub centroid: [f64; 3],
    /// Inertia tensor about the centroid, for unit density (multiply by the density).
    pub inertia: [[f64; 3]; 3],
}

/// The signed volume of a closed mesh (positive when its faces point outward).
pub fn volume(mesh: &Mesh) -> f64 {
    mass_properties(mesh).volume
}

/// Volume, centroid and inertia tensor of the solid that a closed, consistently
/// oriented mesh bounds. For an open mesh the numbers are those of the surface's
/// cone from the bounds' centre, and mean little.
pub fn mass_properties(mesh: &Mesh) -> MassProperties {
    let (lo, hi) = mesh.bounds();
    let r = [0, 1, 2].map(|k| (lo[k] as f64 + hi[k] as f64) * 0.5);
    let mut it = [0.0f64; 10];
    for t in &mesh.triangles {
        let p = t.map(|v| {
            let q = mesh.positions[v as usize];
            [q[0] as f64 - r[0], q[1] as f64 - r[1], q[2] as f64 - r[2]]
        });
        let [[x0, y0, z0], [x1, y1, z1], [x2, y2, z2]] = p;
        let (a1, b1, c1) = (x1 - x0, y1 - y0, z1 - z0);
        let (a2, b2, c2) = (x2 - x0, y2 - y0, z2 - z0);
        let d0 = b1 * c2 - b2 * c1;
        let d1 = a2 * c1 - a1 * c2;
        let d2 = a1 * b2 - a2 * b1;
        let sub = |w0: f64, w1: f64, w2: f64| {
            let t0 = w0 + w1;
            let f1 = t0 + w2;
            let t1 = w0 * w0;
            let t2 = t1 + w1 * t0;
            let f2 = t2 + w2 * f1;
            let f3 = w0 * t1 + w1 * t2 + w2 * f2;
            let g0 = f2 + w0 * (f1 + w0);
            let g1 = f2 + w1 * (f1 + w1);
            let g2 = f2 + w2 * (f1 + w2);
            (f1, f2, f3, g0, g1, g2)
        };
        let (f1x, f2x, f3x, g0x, g1x, g2x) = sub(x0, x1, x2);
        let (_, f2y, f3y, g0y, g1y, g2y) = sub(y0, y1, y2);
        let (_, f2z, f3z, g0z, g1z, g2z) = sub(z0, z1, z2);
        it[0] += d0 * f1x;
        it[1] += d0 * f2x;
        it[2] += d1 * f2y;
        it[3] += d2 * f2z;
        it[4] += d0 * f3x;
        it[5] += d1 * f3y;
        it[6] += d2 * f3z;
        it[7] += d0 * (y0 * g0x + y1 * g1x + y2 * g2x);
        it[8] += d1 * (z0 * g0y + z1 * g1y + z2 * g2y);
        it[9] += d2 * (x0 * g0z + x1 * g1z + x2 * g2z);
    }
    let mult = [
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 24.0,
        1.0 / 24.0,
        1.0 / 60.0,
        1.0 / 60.0,
        1.0 / 60.0,
        1.0 / 120.0,
        1.0 / 120.0,
        1.0 / 120.0,
    ];
    for k in 0..10 {
        it[k] *= mult[k];
    }
    let m = it[0];
    if m == 0.0 {
        return MassProperties {
            volume: 0.0,
            centroid: r,
            inertia: [[0.0; 3]; 3],
        };
    }
    let c = [it[1] / m, it[2] / m, it[3] / m];
    let ixx = it[5] + it[6] - m * (c[1] * c[1] + c[2] * c[2]);
    let iyy = it[4] + it[6] - m * (c[2] * c[2] + c[0] * c[0]);
    let izz = it[4] + it[5] - m * (c[0] * c[0] + c[1] * c[1]);
    let ixy = -(it[7] - m * c[0] * c[1]);
    let iyz = -(it[8] - m * c[1] * c[2]);
    let ixz = -(it[9] - m * c[2] * c[0]);
    MassProperties {
        volume: m,
        centroid: [c[0] + r[0], c[1] + r[1], c[2] + r[2]],
        inertia: [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
    }
}

impl MassProperties {
    /// The principal moments of inertia, in increasing order, and their unit axes
    /// (`axes[k]` goes with `moments[k]`), by cyclic Jacobi rotations of the tensor.
    pub fn principal_axes(&self) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut a = self.inertia;
        let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for _sweep in 0..32 {
            let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
            let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
            if off <= 1e-15 * scale || off == 0.0 {
                break;
            }
            for (p, q) in [(0, 1), (0, 2), (1, 2)] {
                if a[p][q] == 0.0 {
                    continue;
                }
                // The rotation that zeroes a[p][q] (Golub and Van Loan, 8.4.2).
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..3 {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..3 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
        let mut order = [0usize, 1, 2];
        order.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
        let moments = order.map(|i| a[i][i]);
        let axes = order.map(|i| [v[0][i], v[1][i], v[2][i]]);
        (moments, axes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_axes_of_a_rotated_plate() {
        // A 4 × 2 × 0.1 box turned about z by 30°: its thin axis stays z, its long one
        // turns with it.
        let (s, c) = (0.5f64, 0.75f64.sqrt());
        let b = crate::builtin::cube(1.0)
            .map_positions(|p| {
                let (x, y, z) = (p[0] as f64 * 4.0, p[1] as f64 * 2.0, p[2] as f64 * 0.1);
                [(c * x - s * y) as f32, (s * x + c * y) as f32, z as f32]
            })
            .unwrap();
        let (moments, axes) = mass_properties(&b).principal_axes();
        assert!(moments[0] < moments[1] && moments[1] < moments[2]);
        // The largest moment is about the plate's normal, the smallest about its long side.
        assert!(axes[2][2].abs() > 1.0 - 1e-9, "{axes:?}");
        assert!((axes[0][0].abs() - c).abs() < 1e-6 && (axes[0][1].abs() - s).abs() < 1e-6);
        let m = 0.8;
        assert!(
            (moments[2] - m * (16.0 + 4.0) / 12.0).abs() < 1e-5,
            "{moments:?}"
        );
    }
}
