//! Cutting planes, represented so that side tests are exact.
//!
//! A plane is stored as three points; the side of a point is the sign of an exact
//! `orient3d` against them (thesis 3.1: `d = (Px − P0) · n`). Planes built from
//! "nice" inputs (a vertex as origin; axis or small-integer normals; three mesh vertices)
//! pass exactly through the points they name, so cuts through vertices, edges and
//! coplanar faces are classified exactly.

use crate::predicates::{self, Sign};
use std::fmt;

/// Why a plane could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum PlaneError {
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// The normal is zero, or the three points are collinear.
    Degenerate,
    /// A coordinate exceeds 1e60 in magnitude, outside the exact predicates' range.
    OutOfRange,
}

impl fmt::Display for PlaneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlaneError::NonFinite => write!(f, "the plane has a NaN or infinite coordinate"),
            PlaneError::Degenerate => {
                write!(
                    f,
                    "the plane's normal is zero or its three points are collinear"
                )
            }
            PlaneError::OutOfRange => write!(f, "the plane's coordinates exceed 1e60"),
        }
    }
}

impl std::error::Error for PlaneError {}

/// An oriented plane: the side its normal points to is "above".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    origin: [f64; 3],
    normal: [f64; 3],
    /// Three points spanning the plane, counter-clockwise seen from above.
    frame: [[f64; 3]; 3],
    /// The filtered exact side test against `frame`.
    side: predicates::PlaneSide,
    /// In-plane unit axes with `u × v = normal`.
    u: [f64; 3],
    v: [f64; 3],
}

/// `polygon` clipped to the side of `plane` that its normal points to, points on the plane
/// kept (one step of Sutherland and Hodgman, "Reentrant polygon clipping", CACM 17(1),
/// 1974): each corner's side is exact, the crossing points are computed in `f64`.
pub(crate) fn clip_polygon(polygon: &[[f64; 3]], plane: &Plane, out: &mut Vec<[f64; 3]>) {
    out.clear();
    let n = polygon.len();
    for i in 0..n {
        let a = polygon[i];
        let b = polygon[(i + 1) % n];
        let sa = plane.side(a);
        let sb = plane.side(b);
        if sa != Sign::Negative {
            out.push(a);
        }
        if (sa == Sign::Positive && sb == Sign::Negative)
            || (sa == Sign::Negative && sb == Sign::Positive)
        {
            let da = plane.signed_distance(a);
            let db = plane.signed_distance(b);
            let s = (da / (da - db)).clamp(0.0, 1.0);
            out.push([0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * s));
        }
    }
}

#[inline]
pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub(crate) fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline]
pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
fn max_abs(a: [f64; 3]) -> f64 {
    a[0].abs().max(a[1].abs()).max(a[2].abs())
}
/// The binary exponent of a finite non-zero `x` (`x = m · 2^e`, `1 ≤ |m| < 2`), read
/// from its bits so that it is the same on every platform.
fn exponent(x: f64) -> i32 {
    let bits = x.abs().to_bits();
    let e = (bits >> 52) as i32;
    if e == 0 {
        // Subnormal: count from the leading bit of the mantissa.
        -1074 + (63 - bits.leading_zeros() as i32)
    } else {
        e - 1023
    }
}

/// Scales `t` by a power of two (exactly) so that its largest component is near `target`.
fn rescale_pow2(t: [f64; 3], target: f64) -> [f64; 3] {
    let e = (exponent(target) - exponent(max_abs(t))).clamp(-1000, 1000);
    // 2^e, split in two factors so that each stays a normal number.
    let (e1, e2) = (e / 2, e - e / 2);
    let f = |e: i32| f64::from_bits(((e + 1023) as u64) << 52);
    scale(scale(t, f(e1)), f(e2))
}

const MAX_COORD: f64 = 1e60;

impl Plane {
    /// The plane through `origin` with normal `normal` (any non-zero length).
    ///
    /// The plane passes exactly through `origin`; for axis or small-integer normals it is
    /// exactly the plane asked for.
    pub fn new(origin: [f64; 3], normal: [f64; 3]) -> Result<Plane, PlaneError> {
        if origin.iter().chain(&normal).any(|c| !c.is_finite()) {
            return Err(PlaneError::NonFinite);
        }
        if max_abs(origin) > MAX_COORD || max_abs(normal) > MAX_COORD {
            return Err(PlaneError::OutOfRange);
        }
        let len = norm(normal);
        if len == 0.0 || !len.is_finite() {
            return Err(PlaneError::Degenerate);
        }
        // t1 = e_k × n for the axis k where n is smallest: exact for integer-like normals.
        let k = (0..3)
            .min_by(|&a, &b| normal[a].abs().total_cmp(&normal[b].abs()))
            .unwrap_or(0);
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let t1 = cross(e, normal);
        let t2 = cross(normal, t1);
        let target = max_abs(origin)
            .max(max_abs(normal))
            .max(f64::MIN_POSITIVE.sqrt());
        let (t1, t2) = (rescale_pow2(t1, target), rescale_pow2(t2, target));
        let frame = [origin, add(origin, t1), add(origin, t2)];
        let n = scale(normal, 1.0 / len);
        let u = scale(t1, 1.0 / norm(t1));
        let v = cross(n, u);
        let plane = Plane {
            origin,
            normal: n,
            frame,
            side: predicates::PlaneSide::new(frame[0], frame[1], frame[2]),
            u,
            v,
        };
        if predicates::collinear3d(frame[0], frame[1], frame[2]) {
            return Err(PlaneError::Degenerate);
        }
        Ok(plane)
    }

    /// The plane through three points, with the normal `(b − a) × (c − a)`; exact.
    pub fn from_points(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Result<Plane, PlaneError> {
        if a.iter().chain(&b).chain(&c).any(|x| !x.is_finite()) {
            return Err(PlaneError::NonFinite);
        }
        if max_abs(a).max(max_abs(b)).max(max_abs(c)) > MAX_COORD {
            return Err(PlaneError::OutOfRange);
        }
        if predicates::collinear3d(a, b, c) {
            return Err(PlaneError::Degenerate);
        }
        let nr = cross(sub(b, a), sub(c, a));
        let n = scale(nr, 1.0 / norm(nr));
        let ab = sub(b, a);
        let u = scale(ab, 1.0 / norm(ab));
        let v = cross(n, u);
        Ok(Plane {
            origin: a,
            normal: n,
            frame: [a, b, c],
            side: predicates::PlaneSide::new(a, b, c),
            u,
            v,
        })
    }

    /// A point on the plane.
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// The unit normal; "above" is the side it points to.
    pub fn normal(&self) -> [f64; 3] {
        self.normal
    }

    /// The same plane facing the other way.
    pub fn flipped(&self) -> Plane {
        let [a, b, c] = self.frame;
        Plane {
            origin: self.origin,
            normal: scale(self.normal, -1.0),
            frame: [a, c, b],
            side: predicates::PlaneSide::new(a, c, b),
            u: self.v,
            v: self.u,
        }
    }

    /// Which side of the plane `p` lies on, exactly: `Positive` above, `Zero` on it.
    #[inline]
    pub fn side(&self, p: [f64; 3]) -> Sign {
        self.side.side(p)
    }

    /// The filtered side test: `1`, `-1`, or `2` where [`Plane::side`] must decide.
    #[inline]
    pub(crate) fn side_filter(&self, p: [f64; 3]) -> i8 {
        self.side.filter(p)
    }

    /// The signed distance of `p` from the plane, rounded (use [`Plane::side`] for signs).
    #[inline]
    pub fn signed_distance(&self, p: [f64; 3]) -> f64 {
        dot(sub(p, self.origin), self.normal)
    }

    /// Coordinates of `p` in the plane's 2D frame `(u, v)`, where `u × v` is the normal,
    /// so that counter-clockwise in 2D is counter-clockwise seen from above.
    #[inline]
    pub fn project(&self, p: [f64; 3]) -> [f64; 2] {
        let d = sub(p, self.origin);
        [dot(d, self.u), dot(d, self.v)]
    }

    /// World-anchored planar coordinates `(p · u, p · v)`, for cap UVs.
    #[inline]
    pub(crate) fn planar_uv(&self, p: [f64; 3]) -> [f64; 2] {
        [dot(p, self.u), dot(p, self.v)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_through_vertex_is_exact() {
        let o = [0.1f32 as f64, 0.7f32 as f64, -0.3f32 as f64];
        let p = Plane::new(o, [0.3, -0.2, 0.9]).unwrap();
        assert_eq!(p.side(o), Sign::Zero);
        assert_eq!(p.side(add(o, [0.3, -0.2, 0.9])), Sign::Positive);
        assert_eq!(p.side(sub(o, [0.3, -0.2, 0.9])), Sign::Negative);
    }

    #[test]
    fn axis_and_integer_normals_are_exact() {
        let p = Plane::new([0.5, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
        assert_eq!(p.side([0.5, 123.25, -7.0]), Sign::Zero);
        let d = Plane::new([0.0, 0.0, 0.0], [1.0, -1.0, 0.0]).unwrap();
        assert_eq!(d.side([0.5, 0.5, 0.5]), Sign::Zero);
        assert_eq!(d.side([0.5, 0.25, 0.5]), Sign::Positive);
        // Huge and tiny origins keep a valid frame.
        assert!(Plane::new([1e30, 0.0, 0.0], [0.0, 1.0, 0.0]).is_ok());
        assert!(Plane::new([1e-30, 0.0, 0.0], [0.0, 1e-20, 0.0]).is_ok());
    }

    #[test]
    fn bad_planes_are_errors() {
        assert_eq!(Plane::new([0.0; 3], [0.0; 3]), Err(PlaneError::Degenerate));
        assert_eq!(
            Plane::new([f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]),
            Err(PlaneError::NonFinite)
        );
        assert_eq!(
            Plane::from_points([0.0; 3], [1.0; 3], [2.0; 3]),
            Err(PlaneError::Degenerate)
        );
    }

    #[test]
    fn projection_is_right_handed() {
        let p = Plane::new([0.0; 3], [0.0, 0.0, 1.0]).unwrap();
        let a = p.project([0.0, 0.0, 0.0]);
        let b = p.project([1.0, 0.0, 0.0]);
        let c = p.project([0.0, 1.0, 0.0]);
        assert_eq!(predicates::orient2d(a, b, c), Sign::Positive);
        let f = p.flipped();
        assert_eq!(
            predicates::orient2d(
                f.project([0.0; 3]),
                f.project([1.0, 0.0, 0.0]),
                f.project([0.0, 1.0, 0.0])
            ),
            Sign::Negative
        );
        assert_eq!(f.side([0.0, 0.0, 1.0]), Sign::Negative);
    }
}
