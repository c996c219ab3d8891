//! The classic fourth-order Runge-Kutta step both closed-loop semantics use.

use std::ops::{Add, Mul};

/// A state RK4 can integrate: a vector space over `f64`.
pub trait OdeState: Copy + Add<Output = Self> + Mul<f64, Output = Self> {}

impl<T: Copy + Add<Output = T> + Mul<f64, Output = T>> OdeState for T {}

/// One RK4 step of `y' = f(t, y)` from `(t, y)` over `h`; an error from `f` ends the step.
#[inline]
pub fn step<Y: OdeState, E>(mut f: impl FnMut(f64, &Y) -> Result<Y, E>, t: f64, y: &Y, h: f64) -> Result<Y, E> {
    let k1 = f(t, y)?;
    step_from(f, t, y, &k1, h)
}

/// [`step`] with the first stage `k1 = f(t, y)` already evaluated by the caller.
#[inline]
pub fn step_from<Y: OdeState, E>(
    mut f: impl FnMut(f64, &Y) -> Result<Y, E>,
    t: f64,
    y: &Y,
    k1: &Y,
    h: f64,
) -> Result<Y, E> {
    let k2 = f(t + 0.5 * h, &(*y + *k1 * (0.5 * h)))?;
    let k3 = f(t + 0.5 * h, &(*y + k2 * (0.5 * h)))?;
    let k4 = f(t + h, &(*y + k3 * h))?;
    Ok(*y + (*k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0))
}

/// How an interval `h` is cut into equal sub-steps of at most `max_step`.
pub fn substeps(h: f64, max_step: f64) -> (usize, f64) {
    let n = ((h / max_step) - 1e-9).ceil().max(1.0) as usize;
    (n, h / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    #[test]
    fn fourth_order_on_exponential() {
        let f = |_t: f64, y: &SVector<f64, 1>| Ok::<_, ()>(-*y);
        let mut y = SVector::<f64, 1>::new(1.0);
        for k in 0..10 {
            y = step(f, k as f64 * 0.1, &y, 0.1).unwrap();
        }
        let err = (y[0] - (-1.0f64).exp()).abs();
        assert!(err < 1e-6 && err > 1e-9, "RK4 error {err}");
    }

    #[test]
    fn substeps_cover_the_interval() {
        assert_eq!(substeps(0.001, 0.001), (1, 0.001));
        assert_eq!(substeps(0.01, 0.001).0, 10);
        let (n, h) = substeps(0.0025, 0.001);
        assert_eq!(n, 3);
        assert!((h * 3.0 - 0.0025).abs() < 1e-18);
    }
}
