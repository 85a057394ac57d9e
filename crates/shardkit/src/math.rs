//! Transcendental functions with the same bits on every platform.
//!
//! `f64::sin`, `cos`, `powf`, `cbrt`, `atan2` and the like are not IEEE 754
//! correctly-rounded operations: the standard library hands them to the platform's C
//! library (glibc on Linux x86-64, the Rust port of musl's libm on wasm32, the system's
//! on macOS and Windows), and those may differ in the last bit. One differing bit in a
//! sphere's vertex or a Voronoi site changes every fragment after it, which breaks
//! networked games that fracture on each peer. So every transcendental that reaches the
//! core's output goes through this module, built on the `libm` crate (a pure-Rust port
//! of musl's libm, itself from FreeBSD's msun): the same code, hence the same bits, on
//! every target.
//!
//! `sqrt`, `+`, `-`, `*`, `/`, `floor`, `ceil`, `round`, `abs` and `mul_add` stay on the
//! standard library: IEEE 754 makes them correctly rounded, so they are already the same
//! everywhere (Rust never contracts `a * b + c` into a fused multiply-add on its own).
//!
//! Valid input: any `f64`; NaN and infinities behave as in C99 Annex F.

/// Cosine of `x` (radians).
#[inline]
pub(crate) fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `(sin x, cos x)`, as `f64::sin_cos` but the same bits everywhere.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `x` to the power `y`.
#[inline]
pub(crate) fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// Cube root of `x`.
#[inline]
pub(crate) fn cbrt(x: f64) -> f64 {
    libm::cbrt(x)
}

/// Four-quadrant arctangent of `y / x`.
#[cfg_attr(not(feature = "hulls"), allow(dead_code))]
#[inline]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn agrees_with_std_to_an_ulp_or_two() {
        // Not bit for bit (that is the point of the module), but close: a wrong wiring
        // (sin for cos, arguments swapped) is far off.
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1.0);
        for i in -64..=64 {
            let x = i as f64 * PI / 16.0 + 0.1;
            let (s, c) = sin_cos(x);
            assert!(close(s, x.sin()), "sin {x}");
            assert!(close(c, x.cos()), "cos {x}");
            assert_eq!(c, cos(x), "sin_cos and cos {x}");
            assert!(close(cbrt(x), x.cbrt()), "cbrt {x}");
            assert!(close(atan2(x, 0.7), x.atan2(0.7)), "atan2 {x}");
            let y = (i as f64 / 8.0).abs() + 0.5;
            assert!(close(powf(y, 1.7), y.powf(1.7)), "powf {y}");
        }
    }

    #[test]
    fn known_bits() {
        // Exact results that any correct libm must give, and the values fracture's
        // patterns rely on.
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(cos(0.0), 1.0);
        assert_eq!(powf(0.25, 0.5), 0.5);
        assert_eq!(cbrt(27.0), 3.0);
        assert_eq!(atan2(0.0, -1.0), PI);
        assert!(sin_cos(f64::NAN).0.is_nan() && powf(-1.0, 0.5).is_nan());
    }
}
