//! Exact geometric predicates: every sign test on floats in shardkit goes through here.
//!
//! Built on Shewchuk's adaptive exact arithmetic (J. R. Shewchuk, "Adaptive Precision
//! Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997) through the
//! `robust` crate.
//!
//! # Valid input range
//! The signs are exact for any finite `f64` coordinates whose pairwise differences and
//! products neither overflow nor underflow: every finite `f32` input qualifies, and so do
//! `f64` values with magnitudes in `[1e-60, 1e60]` or exactly zero. NaN or infinite inputs
//! give unspecified signs; callers reject them before (see `Mesh::from_buffers`).

use robust::{Coord, Coord3D};

/// The sign of a predicate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Sign {
    /// Strictly negative.
    Negative = -1,
    /// Exactly zero.
    Zero = 0,
    /// Strictly positive.
    Positive = 1,
}

impl Sign {
    #[inline]
    fn of(v: f64) -> Sign {
        if v > 0.0 {
            Sign::Positive
        } else if v < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The opposite sign.
    #[inline]
    pub fn flip(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }
}

#[inline]
fn c2(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

#[inline]
fn c3(p: [f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Orientation of `c` relative to the directed line `a → b`:
/// `Positive` when `a, b, c` turn counter-clockwise (c on the left), exact.
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    // Shewchuk's first stage, inline: the rounded determinant where its error bound
    // decides the sign, the adaptive exact evaluation otherwise.
    let left = (a[0] - c[0]) * (b[1] - c[1]);
    let right = (a[1] - c[1]) * (b[0] - c[0]);
    let det = left - right;
    let bound = CCW_BOUND_A * (left.abs() + right.abs());
    if det > bound {
        Sign::Positive
    } else if -det > bound {
        Sign::Negative
    } else {
        Sign::of(robust::orient2d(c2(a), c2(b), c2(c)))
    }
}

/// Half an ulp of 1, Shewchuk's ε.
const EPS: f64 = f64::EPSILON * 0.5;
/// Shewchuk's error bound of the rounded [`orient2d`] determinant, per unit of
/// `|left| + |right|`.
const CCW_BOUND_A: f64 = (3.0 + 16.0 * EPS) * EPS;
/// Shewchuk's error bound of the rounded [`incircle`] determinant, per unit of its
/// permanent.
const ICC_BOUND_A: f64 = (10.0 + 96.0 * EPS) * EPS;

/// Side of `d` relative to the plane through `a, b, c`: `Positive` when `d` lies on the
/// side that `(b − a) × (c − a)` points to, exact.
#[inline]
pub fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Sign {
    // robust's orient3d is positive when d is *below* (opposite to the normal).
    Sign::of(-robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
}

/// The side of points relative to one fixed plane through `a, b, c`, with the same exact
/// signs as [`orient3d`], but a precomputed floating-point filter first: only points
/// within rounding distance of the plane pay for the exact evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneSide {
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    /// `(b − a) × (c − a)`, rounded.
    n: [f64; 3],
    /// Per component, `16ε (|t1_j t2_k| + |t1_k t2_j| + |n_i|)`: with `q = p − a`,
    /// `|rounded − exact| ≤ Σ bound_i |q_i|` (Shewchuk-style forward error analysis:
    /// the true constant is below 8ε, so 16ε leaves a factor of two).
    bound: [f64; 3],
}

impl PlaneSide {
    /// Precomputes the filter for the plane through `a, b, c`.
    pub fn new(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> PlaneSide {
        let t1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let t2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            t1[1] * t2[2] - t1[2] * t2[1],
            t1[2] * t2[0] - t1[0] * t2[2],
            t1[0] * t2[1] - t1[1] * t2[0],
        ];
        let perm = [
            (t1[1] * t2[2]).abs() + (t1[2] * t2[1]).abs(),
            (t1[2] * t2[0]).abs() + (t1[0] * t2[2]).abs(),
            (t1[0] * t2[1]).abs() + (t1[1] * t2[0]).abs(),
        ];
        let eps = f64::EPSILON * 0.5;
        let bound = [0, 1, 2].map(|i| 16.0 * eps * (perm[i] + n[i].abs()));
        PlaneSide { a, b, c, n, bound }
    }

    /// The filter alone: `1`, `-1`, or `2` where the rounded value is too close to zero
    /// to trust and [`PlaneSide::side`] must decide. Branch-free, so that loops over many
    /// points vectorise.
    #[inline]
    pub fn filter(&self, p: [f64; 3]) -> i8 {
        let q = [p[0] - self.a[0], p[1] - self.a[1], p[2] - self.a[2]];
        let d = self.n[0] * q[0] + self.n[1] * q[1] + self.n[2] * q[2];
        let err =
            self.bound[0] * q[0].abs() + self.bound[1] * q[1].abs() + self.bound[2] * q[2].abs();
        (d > err) as i8 - (d < -err) as i8 + 2 * (d.abs() <= err) as i8
    }

    /// Whether `p` lies strictly on the positive side, exactly, and the rounded value
    /// whose sign the filter tests (`|n|` times the signed distance from the plane, for
    /// ranking points only).
    #[inline]
    #[cfg_attr(not(feature = "hulls"), allow(dead_code))]
    pub fn above(&self, p: [f64; 3]) -> (bool, f64) {
        let q = [p[0] - self.a[0], p[1] - self.a[1], p[2] - self.a[2]];
        let d = self.n[0] * q[0] + self.n[1] * q[1] + self.n[2] * q[2];
        let err =
            self.bound[0] * q[0].abs() + self.bound[1] * q[1].abs() + self.bound[2] * q[2].abs();
        if d > err {
            (true, d)
        } else if d < -err {
            (false, d)
        } else {
            (orient3d(self.a, self.b, self.c, p) == Sign::Positive, d)
        }
    }

    /// `|n|`, the length of the rounded normal `(b − a) × (c − a)`.
    #[inline]
    #[cfg_attr(not(feature = "hulls"), allow(dead_code))]
    pub fn normal_length(&self) -> f64 {
        (self.n[0] * self.n[0] + self.n[1] * self.n[1] + self.n[2] * self.n[2]).sqrt()
    }

    /// The sign of [`orient3d`]`(a, b, c, p)`, exact.
    #[inline]
    pub fn side(&self, p: [f64; 3]) -> Sign {
        match self.filter(p) {
            1 => Sign::Positive,
            -1 => Sign::Negative,
            _ => orient3d(self.a, self.b, self.c, p),
        }
    }
}

/// `Positive` when `d` lies strictly inside the circle through the counter-clockwise
/// triangle `a, b, c`, `Zero` when on it, exact.
#[inline]
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> Sign {
    // Shewchuk's first stage, inline, as in `orient2d`.
    let (adx, ady) = (a[0] - d[0], a[1] - d[1]);
    let (bdx, bdy) = (b[0] - d[0], b[1] - d[1]);
    let (cdx, cdy) = (c[0] - d[0], c[1] - d[1]);
    let (bdxcdy, cdxbdy) = (bdx * cdy, cdx * bdy);
    let (cdxady, adxcdy) = (cdx * ady, adx * cdy);
    let (adxbdy, bdxady) = (adx * bdy, bdx * ady);
    let alift = adx * adx + ady * ady;
    let blift = bdx * bdx + bdy * bdy;
    let clift = cdx * cdx + cdy * cdy;
    let det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * alift
        + (cdxady.abs() + adxcdy.abs()) * blift
        + (adxbdy.abs() + bdxady.abs()) * clift;
    let bound = ICC_BOUND_A * permanent;
    if det > bound {
        Sign::Positive
    } else if -det > bound {
        Sign::Negative
    } else {
        Sign::of(robust::incircle(c2(a), c2(b), c2(c), c2(d)))
    }
}

/// Whether the segments `a–b` and `c–d` cross properly: their interiors meet in exactly
/// one point that is not an endpoint of either, exact.
pub fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let d1 = orient2d(a, b, c);
    let d2 = orient2d(a, b, d);
    let d3 = orient2d(c, d, a);
    let d4 = orient2d(c, d, b);
    d1 != Sign::Zero && d2 == d1.flip() && d3 != Sign::Zero && d4 == d3.flip()
}

/// Whether `p` lies strictly inside the segment `a–b` (collinear and between, endpoints
/// excluded), exact.
pub fn on_segment_interior(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    if orient2d(a, b, p) != Sign::Zero || p == a || p == b {
        return false;
    }
    let ax = if (a[0] - b[0]).abs() >= (a[1] - b[1]).abs() {
        0
    } else {
        1
    };
    let (lo, hi) = (a[ax].min(b[ax]), a[ax].max(b[ax]));
    lo < p[ax] && p[ax] < hi
}

/// Whether the three points are collinear in 3D (or coincide), exact: the triangle they
/// span has zero area.
pub fn collinear3d(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let xy = |p: [f64; 3]| [p[0], p[1]];
    let yz = |p: [f64; 3]| [p[1], p[2]];
    let zx = |p: [f64; 3]| [p[2], p[0]];
    orient2d(xy(a), xy(b), xy(c)) == Sign::Zero
        && orient2d(yz(a), yz(b), yz(c)) == Sign::Zero
        && orient2d(zx(a), zx(b), zx(c)) == Sign::Zero
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orient2d_is_exact_on_nearly_collinear_points() {
        // A classic failure case for naive evaluation.
        let a = [0.5, 0.5];
        let b = [12.0, 12.0];
        let c = [24.0, 24.0];
        assert_eq!(orient2d(a, b, c), Sign::Zero);
        let c2 = [24.0, 24.000000000000004];
        assert_eq!(orient2d(a, b, c2), Sign::Positive);
    }

    #[test]
    fn orient3d_sign_follows_normal() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(orient3d(a, b, c, [0.0, 0.0, 1.0]), Sign::Positive);
        assert_eq!(orient3d(a, b, c, [0.0, 0.0, -1.0]), Sign::Negative);
        assert_eq!(orient3d(a, b, c, [7.0, -3.0, 0.0]), Sign::Zero);
    }

    #[test]
    fn plane_side_filter_agrees_with_exact_orient3d() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..200 {
            let (a, b, c) = ([r(), r(), r()], [r(), r(), r()], [r(), r(), r()]);
            let ps = PlaneSide::new(a, b, c);
            for _ in 0..200 {
                // Random points, and points nearly on the plane (affine combinations).
                let (u, v) = (r(), r());
                let on = [0, 1, 2].map(|k| a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k]));
                for p in [[r(), r(), r()], on, a, b] {
                    let exact = orient3d(a, b, c, p);
                    assert_eq!(ps.side(p), exact);
                    let f = ps.filter(p);
                    assert!(f == 2 || f == exact as i8, "filter {f} vs {exact:?}");
                }
            }
        }
    }

    #[test]
    fn inline_filters_agree_with_the_adaptive_predicates() {
        // Random points, and points made nearly degenerate (on a line, on a circle), at
        // scales from 1e-6 to 1e6: the inline first stage must give robust's sign.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let exact2 =
            |a: [f64; 2], b: [f64; 2], c: [f64; 2]| Sign::of(robust::orient2d(c2(a), c2(b), c2(c)));
        let exact_circle = |a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]| {
            Sign::of(robust::incircle(c2(a), c2(b), c2(c), c2(d)))
        };
        let mut undecided = 0;
        for scale in [1e-6, 1.0, 1e6] {
            for _ in 0..20_000 {
                let p = |r: &mut dyn FnMut() -> f64| [r() * scale, r() * scale];
                let (a, b) = (p(&mut r), p(&mut r));
                let t = r();
                let on_line = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                let c = p(&mut r);
                for q in [c, on_line, a] {
                    let e = exact2(a, b, q);
                    undecided += (e == Sign::Zero) as usize;
                    assert_eq!(orient2d(a, b, q), e, "orient2d {a:?} {b:?} {q:?}");
                }
                // A point on (or a rounding error off) the circle of three others.
                let (ang, rad) = (r() * std::f64::consts::TAU, scale * 0.3);
                let circle = |u: f64| [rad * u.cos(), rad * u.sin()];
                let (ca, cb, cc) = (circle(ang), circle(ang + 2.0), circle(ang + 4.0));
                for d in [circle(ang + 1.0), c, ca] {
                    assert_eq!(
                        incircle(ca, cb, cc, d),
                        exact_circle(ca, cb, cc, d),
                        "incircle {ca:?} {cb:?} {cc:?} {d:?}"
                    );
                    assert_eq!(incircle(a, b, c, d), exact_circle(a, b, c, d));
                }
            }
        }
        // The degenerate cases were reached, so the exact fallback ran.
        assert!(undecided > 1000, "{undecided}");
    }

    #[test]
    fn incircle_detects_inside() {
        let (a, b, c) = ([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
        assert_eq!(incircle(a, b, c, [0.5, 0.5]), Sign::Positive);
        assert_eq!(incircle(a, b, c, [1.0, 1.0]), Sign::Zero);
        assert_eq!(incircle(a, b, c, [2.0, 2.0]), Sign::Negative);
    }

    #[test]
    fn segment_tests() {
        assert!(segments_cross(
            [0.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [2.0, 0.0]
        ));
        // Sharing an endpoint, touching, or collinear overlap is not a proper crossing.
        assert!(!segments_cross(
            [0.0, 0.0],
            [1.0, 1.0],
            [1.0, 1.0],
            [2.0, 0.0]
        ));
        assert!(!segments_cross(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0]
        ));
        assert!(!segments_cross(
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [3.0, 0.0]
        ));
        assert!(on_segment_interior([0.0, 0.0], [2.0, 0.0], [1.0, 0.0]));
        assert!(!on_segment_interior([0.0, 0.0], [2.0, 0.0], [2.0, 0.0]));
        assert!(collinear3d(
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 1.0],
            [3.0, 3.0, 3.0]
        ));
        assert!(!collinear3d(
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 1.0],
            [3.0, 3.0, 3.5]
        ));
    }
}
