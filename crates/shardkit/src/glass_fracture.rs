//! Breaking thin objects (glass) along a 2D fracture pattern placed at the impact point
//! (thesis 4).
//!
//! A pattern is made ahead of time, once per material: Voronoi sites in the plane, on
//! concentric rings whose radii grow as `(k / rings)^growth` (denser near the centre),
//! each ring holding one site per ray, jittered. The Voronoi cells of such sites are the
//! pattern of broken glass: radial cracks between the rays, concentric ones between the
//! rings, small shards at the centre and long ones farther out.
//!
//! At impact the pattern is scaled, turned about the pane's normal and moved to the
//! impact point, and the pane is cut through its whole thickness along the cells' edges.
//! The 3D Voronoi cells of sites that lie in one plane are prisms at right angles to it:
//! so the pane is broken by [`crate::fracture_voronoi`]'s clipping with the pattern's sites
//! placed in the plane through the impact point. The pane's normal is given, or taken as
//! the axis of its largest principal moment of inertia (the thin direction of a plate),
//! so a pane of any outline and orientation breaks across its thickness.

use crate::fragment::{FractureError, Fragment, Lineage, SplitMix64};
use crate::mass_properties::mass_properties;
use crate::math;
use crate::mesh::Mesh;
use crate::plane::{cross, dot, norm, scale};
use crate::plane_split::CapOptions;
use crate::point_in_mesh::PointInMesh;
use crate::solid::Solid;
use crate::voronoi_fracture::voronoi_pieces;

/// How a radial and concentric glass pattern is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternOptions {
    /// Sites per ring (the number of radial cracks).
    pub rays: u32,
    /// Rings inside the unit disc (the number of concentric cracks).
    pub rings: u32,
    /// Ring `k` has radius `(k / rings)^growth`: above 1 the rings crowd the centre.
    pub growth: f64,
    /// Random displacement of each site, as a fraction of its ring's spacing (0 to 0.5).
    pub jitter: f64,
    /// Seed of the jitter.
    pub seed: u64,
}

impl Default for PatternOptions {
    fn default() -> Self {
        PatternOptions {
            rays: 12,
            rings: 5,
            growth: 1.6,
            jitter: 0.25,
            seed: 0,
        }
    }
}

impl PatternOptions {
    /// The default pattern with about `sites` sites in all: `rings` about
    /// `√(sites / 6)`, and as many rays as share the rest (at least 3).
    pub fn with_sites(sites: usize) -> PatternOptions {
        let sites = sites.clamp(1, 1 << 24) as f64;
        let rings = ((sites / 6.0).sqrt().round() as u32).clamp(1, 4096);
        // A centre site, `rings` rings of `rays` and an outer ring of `rays / 2`.
        let rays = (((sites - 1.0) / (rings as f64 + 0.5)).round() as u32).clamp(3, 4096);
        PatternOptions {
            rays,
            rings,
            ..PatternOptions::default()
        }
    }
}

/// A 2D fracture pattern: sites in the plane, about the origin, at the scale of the unit
/// disc.
#[derive(Clone, Debug, PartialEq)]
pub struct GlassPattern {
    points: Vec<[f64; 2]>,
}

impl GlassPattern {
    /// The radial and concentric pattern of `options`: a site at the centre, `rings`
    /// rings of `rays` sites, and an outer ring at radius 1.6 that ends the cracks.
    ///
    /// # Errors
    /// [`FractureError::InvalidOptions`] for no rays or rings, more than 4,096 of either, a
    /// growth outside (0, 8] or a jitter outside [0, 0.5].
    pub fn radial(options: &PatternOptions) -> Result<GlassPattern, FractureError> {
        let PatternOptions {
            rays,
            rings,
            growth,
            jitter,
            seed,
        } = *options;
        if !(1..=4096).contains(&rays) || !(1..=4096).contains(&rings) {
            return Err(FractureError::InvalidOptions(
                "a glass pattern needs 1 to 4,096 rays and rings",
            ));
        }
        let growth_ok = (0.0..=8.0).contains(&growth) && growth > 0.0;
        if !(growth_ok && (0.0..=0.5).contains(&jitter)) {
            return Err(FractureError::InvalidOptions(
                "the growth must lie in (0, 8] and the jitter in [0, 0.5]",
            ));
        }
        let mut rng = SplitMix64::new(seed, 0x91a55);
        let mut points = vec![[0.0, 0.0]];
        let tau = std::f64::consts::TAU;
        let radius = |k: f64| math::powf(k / rings as f64, growth);
        for k in 1..=rings {
            let r = radius(k as f64);
            let dr = r - radius(k as f64 - 1.0);
            // Alternate rings are turned by half a ray so that shards interlock.
            let turn = if k % 2 == 0 { 0.5 } else { 0.0 };
            for j in 0..rays {
                let a = tau * (j as f64 + turn + jitter * rng.signed()) / rays as f64;
                let rr = r + jitter * dr * rng.signed();
                let (s, c) = math::sin_cos(a);
                points.push([rr * c, rr * s]);
            }
        }
        let outer = rays.div_ceil(2).max(3);
        for j in 0..outer {
            let a = tau * (j as f64 + 0.5 * rng.signed()) / outer as f64;
            let (s, c) = math::sin_cos(a);
            points.push([1.6 * c, 1.6 * s]);
        }
        Ok(GlassPattern { points })
    }

    /// A pattern of given sites (any 2D point set).
    ///
    /// # Errors
    /// [`FractureError::InvalidOptions`] when there are no points or one is not finite.
    pub fn from_points(points: Vec<[f64; 2]>) -> Result<GlassPattern, FractureError> {
        if points.is_empty() || points.iter().flatten().any(|c| !c.is_finite()) {
            return Err(FractureError::InvalidOptions(
                "a glass pattern needs finite points",
            ));
        }
        Ok(GlassPattern { points })
    }

    /// The pattern's sites.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }
}

/// Where and how a pattern is placed on a pane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlassOptions {
    /// The impact point (on or near the pane).
    pub impact: [f64; 3],
    /// The size of the pattern's unit disc on the pane.
    pub radius: f64,
    /// Turn of the pattern about the pane's normal, in radians.
    pub rotation: f64,
    /// The pane's normal; `None` takes the pane's thin direction.
    pub normal: Option<[f64; 3]>,
    /// How the inside faces are made.
    pub caps: CapOptions,
    /// Clip on several threads, when the crate's `parallel` feature is on.
    pub parallel: bool,
}

impl Default for GlassOptions {
    fn default() -> Self {
        GlassOptions {
            impact: [0.0; 3],
            radius: 1.0,
            rotation: 0.0,
            normal: None,
            caps: CapOptions::default(),
            parallel: true,
        }
    }
}

/// The thin direction of a plate: the unit axis of its largest principal moment of
/// inertia.
pub fn pane_normal(mesh: &Mesh) -> [f64; 3] {
    let mass = mass_properties(mesh);
    let (_, axes) = mass.principal_axes();
    // An inside-out mesh has a negated tensor: its largest moment comes first.
    if mass.volume < 0.0 {
        axes[0]
    } else {
        axes[2]
    }
}

/// The pattern's sites placed on the pane: scaled by `radius`, turned by `rotation` and
/// moved to the impact point, in the plane through it at right angles to the normal.
///
/// # Errors
/// [`FractureError::InvalidOptions`] for a non-finite impact point, rotation or normal, a
/// zero normal, or a radius that is not positive and finite.
pub fn glass_sites(
    mesh: &Mesh,
    pattern: &GlassPattern,
    options: &GlassOptions,
) -> Result<Vec<[f64; 3]>, FractureError> {
    if options.impact.iter().any(|c| !c.is_finite()) || !options.rotation.is_finite() {
        return Err(FractureError::InvalidOptions(
            "the impact point and rotation must be finite",
        ));
    }
    if !(options.radius.is_finite() && options.radius > 0.0) {
        return Err(FractureError::InvalidOptions(
            "the pattern's radius must be positive",
        ));
    }
    let n = options.normal.unwrap_or_else(|| pane_normal(mesh));
    let len = norm(n);
    if !(len.is_finite() && len > 0.0) {
        return Err(FractureError::InvalidOptions(
            "the pane's normal must be finite and non-zero",
        ));
    }
    let n = scale(n, 1.0 / len);
    // In-plane axes: u across the axis where n is smallest, then v = n × u.
    let k = (0..3)
        .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let u = cross(e, n);
    let u = scale(u, 1.0 / norm(u));
    let v = cross(n, u);
    let (s, c) = math::sin_cos(options.rotation);
    let (u, v) = (
        [0, 1, 2].map(|i| c * u[i] + s * v[i]),
        [0, 1, 2].map(|i| c * v[i] - s * u[i]),
    );
    debug_assert!(dot(u, n).abs() < 1e-9);
    let r = options.radius;
    Ok(pattern
        .points
        .iter()
        .map(|p| [0, 1, 2].map(|i| options.impact[i] + r * (p[0] * u[i] + p[1] * v[i])))
        .collect())
}

/// Breaks a thin solid along `pattern` placed at the impact point, through its whole
/// thickness. Fragments are closed, split into islands, in the order of the pattern's
/// sites.
///
/// # Errors
/// As for [`glass_sites`], and as [`crate::fracture_voronoi`] for the clipping.
pub fn fracture_glass(
    solid: &Solid,
    pattern: &GlassPattern,
    options: &GlassOptions,
) -> Result<Vec<Fragment>, FractureError> {
    glass_fragments(solid, pattern, options, Lineage::ROOT)
}

/// [`fracture_glass`] for fragments of `lineage`.
pub(crate) fn glass_fragments(
    solid: &Solid,
    pattern: &GlassPattern,
    options: &GlassOptions,
    lineage: Lineage,
) -> Result<Vec<Fragment>, FractureError> {
    let sites = glass_sites(solid.mesh(), pattern, options)?;
    let inside = PointInMesh::new(solid.mesh());
    let meshes = voronoi_pieces(solid.mesh(), &sites, inside, options.caps, options.parallel)?;
    lineage.fragments(meshes, options.parallel)
}
