//! Colliders and mass properties of fragments.
//!
//! Collision uses convex shapes (thesis 3.6; Müller, Chentanez and Kim 2013): one hull
//! per fragment (decimated, [`Fragment::convex_hull`], or containing every vertex of the
//! fragment exactly, [`Fragment::collider_hull`]), or a V-HACD decomposition. Mass never comes from those
//! shapes: it is the density times the fragment's exact volume, with the inertia of its
//! closed mesh (thesis 5, against the thesis's bounding-box estimate).

use crate::material::ColliderKind;
use rapier3d::math::{Matrix, Rotation, Vector};
use rapier3d::prelude::{MassProperties, SharedShape};
use shardkit::{ConvexHull, Fragment};

/// The convex shapes of a fragment, in its object's frame; `None` when no hull can be
/// built (a fragment too thin to have volume).
pub(crate) fn fragment_shapes(
    fragment: &Fragment,
    kind: &ColliderKind,
) -> Option<Vec<SharedShape>> {
    let hulls = fragment_hulls(fragment, kind)?;
    let shapes: Vec<SharedShape> = hulls.iter().filter_map(hull_shape).collect();
    (!shapes.is_empty()).then_some(shapes)
}

/// [`fragment_shapes`] scaled by `scale` (below 1) about the fragment's centre of mass:
/// each face moves in by `1 − scale` of its distance from the centre, so that fragments
/// built against each other (a structure's) leave a gap between their colliders, and
/// one knocked free slides out past its neighbours instead of being pressed against
/// their shared faces (which Rapier resolves with large normal forces, and so large
/// friction).
pub(crate) fn shrunk_fragment_shapes(
    fragment: &Fragment,
    kind: &ColliderKind,
    scale: f32,
) -> Option<Vec<SharedShape>> {
    let c = fragment.mass.centroid.map(|v| v as f32);
    let mut hulls = fragment_hulls(fragment, kind)?;
    for hull in &mut hulls {
        for p in &mut hull.points {
            *p = [0, 1, 2].map(|k| c[k] + (p[k] - c[k]) * scale);
        }
    }
    let shapes: Vec<SharedShape> = hulls.iter().filter_map(hull_shape).collect();
    (!shapes.is_empty()).then_some(shapes)
}

/// The convex hulls that stand for a fragment's collider.
fn fragment_hulls(fragment: &Fragment, kind: &ColliderKind) -> Option<Vec<ConvexHull>> {
    Some(match kind {
        ColliderKind::Hull { max_points } => vec![fragment.convex_hull(*max_points).ok()?],
        ColliderKind::ContainingHull { max_points } => {
            vec![fragment.collider_hull(*max_points).ok()?]
        }
        ColliderKind::Decomposition(options) => fragment.convex_decomposition(options).ok()?,
    })
}

/// A hull as a parry convex polyhedron, taken as it is (it is convex already, checked
/// exactly by the core); through parry's own hull if parry rejects its topology.
fn hull_shape(hull: &ConvexHull) -> Option<SharedShape> {
    let points: Vec<Vector> = hull.points.iter().map(|p| Vector::from_array(*p)).collect();
    SharedShape::convex_mesh(points.clone(), &hull.triangles)
        .or_else(|| SharedShape::convex_hull(&points))
}

/// A fragment's mass properties at `density`, in its object's frame.
///
/// The principal axes come from the core's Jacobi rotations in `f64`
/// ([`shardkit::MassProperties::principal_axes`]), not from an `f32` eigen solver: for
/// nearly equal moments (wedges and slabs of a cut cube) those axes can come out
/// skewed, and a body with a skewed inertia frame gains energy in a pile and never
/// settles.
pub(crate) fn fragment_mass(fragment: &Fragment, density: f64) -> MassProperties {
    let m = &fragment.mass;
    let mass = m.volume * density;
    let c = m.centroid;
    let (moments, mut axes) = m.principal_axes();
    // A right-handed frame: the third axis is the cross product of the first two.
    let [a, b] = [axes[0], axes[1]];
    axes[2] = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    let col = |v: [f64; 3]| Vector::new(v[0] as f32, v[1] as f32, v[2] as f32);
    let frame = Rotation::from_mat3(&Matrix::from_cols(col(axes[0]), col(axes[1]), col(axes[2])))
        .normalize();
    let principal = Vector::new(
        (moments[0] * density).max(0.0) as f32,
        (moments[1] * density).max(0.0) as f32,
        (moments[2] * density).max(0.0) as f32,
    );
    MassProperties::with_principal_inertia_frame(
        Vector::new(c[0] as f32, c[1] as f32, c[2] as f32),
        mass as f32,
        principal,
        frame,
    )
}
