//! The transcendental functions the model calls, from one implementation on every target.
//!
//! `f64::sin` and friends call the platform's C library (glibc, the Windows CRT, Apple's
//! libm), whose last bits differ; the pure-Rust `libm` crate computes the same bits on
//! every target, so a closed loop flown by the Windows or macOS FMUs equals the Linux one
//! bit for bit. The plant (eq. 26), the trim (`docs/model.md` section 4), the reference governor, the sine signals and the
//! step-size control of the error-controlled and the stiff integrators and the exponential integrator's `phi` functions call these; `sqrt` and the
//! arithmetic are correctly rounded by IEEE 754 everywhere and need no wrapper.

/// The implementation: `libm` (what the same bits everywhere cost against the platform's
/// library was measured: `docs/performance.md`, "`libm` against the platform's maths").
use libm as imp;

/// `sin(x)`.
#[inline]
pub fn sin(x: f64) -> f64 {
    imp::sin(x)
}

/// `cos(x)`.
#[inline]
pub fn cos(x: f64) -> f64 {
    imp::cos(x)
}

/// `(sin(x), cos(x))` in one argument reduction.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    imp::sincos(x)
}

/// `asin(x)`.
#[inline]
pub fn asin(x: f64) -> f64 {
    imp::asin(x)
}

/// `x^y`.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    imp::pow(x, y)
}

/// `e^x`.
#[inline]
pub fn exp(x: f64) -> f64 {
    imp::exp(x)
}

/// `tan(x)` (plants from equations, [`crate::equations`]).
#[inline]
pub fn tan(x: f64) -> f64 {
    imp::tan(x)
}

/// The natural logarithm `ln(x)` (plants from equations).
#[inline]
pub fn ln(x: f64) -> f64 {
    imp::log(x)
}

/// `tanh(x)` (plants from equations).
#[inline]
pub fn tanh(x: f64) -> f64 {
    imp::tanh(x)
}

/// `atan2(y, x)`, the angle of the point `(x, y)` (plants from equations).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    imp::atan2(y, x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_platform_library_to_an_ulp() {
        for i in -2000..2000 {
            let x = i as f64 * 0.0137;
            let (s, c) = sin_cos(x);
            assert_eq!((s, c), (sin(x), cos(x)), "sin_cos({x})");
            assert!((s - x.sin()).abs() <= f64::EPSILON * x.sin().abs().max(f64::MIN_POSITIVE), "sin({x})");
            assert!((c - x.cos()).abs() <= f64::EPSILON * x.cos().abs().max(f64::MIN_POSITIVE), "cos({x})");
            let b = 1e-3 + (i + 2000) as f64 * 1e-3;
            assert!((powf(b, 0.2) - b.powf(0.2)).abs() <= f64::EPSILON * b.powf(0.2), "powf({b}, 0.2)");
        }
    }
}
