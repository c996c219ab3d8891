//! The Dormand-Prince 5(4) pair with PI step-size control and dense output, the
//! error-controlled alternative to fixed-step [`crate::rk4`] for the continuous closed loop.
//!
//! Written by hand rather than taken from a crate: the closed loop needs to stop
//! exactly at the signals' breakpoints and restart there with the right-hand limit of
//! the exogenous signals, to project the state after each accepted step (eq. 9's
//! `Proj`, the bound on `m`) and restart from the projected state, and to step a
//! `Copy` state struct without allocating. This is the stepper; the driver of
//! [`crate::adaptive`] controls the step, and the engine keeps the loop's policy.
//!
//! Coefficients, error estimate, dense output and the PI controller follow Hairer,
//! Norsett & Wanner, *Solving Ordinary Differential Equations I*, section II.5 and the
//! `DOPRI5` code (`safe = 0.9`, step factor in `[0.2, 10]`, `beta = 0.04`).

use crate::adaptive::{initial_step, Components, Control, Dense, Method, Rhs, SolverStats, Start, Tolerances};
use crate::rk4::OdeState;

// Butcher tableau of Dormand & Prince (1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Fifth minus fourth order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output of order 4 (Shampine 1986, as in DOPRI5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Hairer's PI controller of DOPRI5 (`safe = 0.9`, step factor in `[0.2, 10]`, `beta = 0.04`).
const CONTROL: Control =
    Control::Pi { exponent: 0.2 - 0.04 * 0.75, beta: 0.04, max_growth: 10.0, max_shrink: 5.0, observed_order: false };

/// One accepted step `[t0, t0 + h]` with its continuous extension.
#[derive(Debug, Clone, Copy)]
pub struct Step<Y> {
    /// The step's start (s).
    pub t0: f64,
    /// The step's end (s).
    pub t1: f64,
    /// The state at `t1`.
    pub y1: Y,
    h: f64,
    /// Coefficients of the dense output polynomial.
    r: [Y; 5],
}

impl<Y: OdeState> Dense<Y> for Step<Y> {
    fn end(&self) -> (f64, Y) {
        (self.t1, self.y1)
    }

    /// Fourth order.
    fn at(&self, t: f64) -> Y {
        if t >= self.t1 {
            return self.y1;
        }
        let theta = (t - self.t0) / self.h;
        let theta1 = 1.0 - theta;
        let [r1, r2, r3, r4, r5] = self.r;
        r1 + (r2 + (r3 + (r4 + r5 * theta1) * theta) * theta1) * theta
    }
}

/// The Dormand-Prince 5(4) pair: six evaluations of `f` per step (the seventh is the next
/// step's first, FSAL).
#[derive(Debug, Clone, Copy, Default)]
pub struct Dopri5;

impl<Y: Components, S: Rhs<Y> + ?Sized> Method<Y, S> for Dopri5 {
    type Step = Step<Y>;

    fn name(&self) -> &'static str {
        "dopri5"
    }

    fn control(&self) -> Control {
        CONTROL
    }

    fn initial_step(&self, sys: &S, at: &Start<Y>, tol: &Tolerances, h_max: f64, stats: &mut SolverStats) -> f64 {
        initial_step(sys, at, tol, h_max, 5.0, stats)
    }

    /// The six new stages of a step of size `h`: the fifth-order solution with its dense
    /// output, its derivative (FSAL) and the scaled error norm.
    fn trial(
        &mut self,
        sys: &S,
        at: &Start<Y>,
        h: f64,
        t1: f64,
        tol: &Tolerances,
        stats: &mut SolverStats,
    ) -> Option<(Step<Y>, Y, f64)> {
        stats.rhs_evaluations += 6;
        let (t, y, k1) = (at.t, at.y, at.dy);
        let f = |t: f64, y: &Y| sys.rates(t, y).ok();
        let k2 = f(t + C2 * h, &(y + k1 * (A21 * h)))?;
        let k3 = f(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h))?;
        let k4 = f(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h))?;
        let k5 = f(t + C5 * h, &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h))?;
        let k6 = f(t + h, &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h))?;
        let y1 = y + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
        let k7 = f(t + h, &y1)?;
        let error = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
        let r5 = (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h;
        let ydiff = y1 + y * -1.0;
        let bspl = k1 * h + ydiff * -1.0;
        let r = [y, ydiff, bspl, ydiff + k7 * -h + bspl * -1.0, r5];
        Some((Step { t0: t, t1, y1, h, r }, k7, tol.error_norm(&y, &y1, &error)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::Integrator;
    use nalgebra::Vector2;

    impl Components for Vector2<f64> {
        type Array = [f64; 2];
        fn components(&self) -> [f64; 2] {
            [self[0], self[1]]
        }
    }

    /// The harmonic oscillator y'' = -y from (1, 0) to t = 10 at `rtol`; returns the error and the stats.
    fn oscillator(rtol: f64) -> (f64, SolverStats, f64) {
        let f = |_t: f64, y: &Vector2<f64>| Ok(Vector2::new(y[1], -y[0]));
        let tol = Tolerances { rtol, atol: rtol };
        let mut s = Integrator::new(Dopri5, &f, 0.0, Vector2::new(1.0, 0.0), tol, 1.0, 100_000).unwrap();
        let mut dense_error: f64 = 0.0;
        while s.time() < 10.0 {
            let step = s.step(&f, 10.0).unwrap();
            let mid = 0.5 * (step.t0 + step.t1);
            dense_error = dense_error.max((step.at(mid)[0] - mid.cos()).abs());
        }
        let y = *s.state();
        (((y[0] - 10f64.cos()).powi(2) + (y[1] + 10f64.sin()).powi(2)).sqrt(), s.stats, dense_error)
    }

    #[test]
    fn error_follows_the_tolerance_with_fifth_order_steps() {
        let (e6, s6, d6) = oscillator(1e-6);
        let (e9, s9, d9) = oscillator(1e-9);
        assert!(e6 < 1e-4 && e6 > 1e-9, "rtol 1e-6: error {e6}");
        assert!(e9 < 1e-7 && e9 < e6 / 100.0, "rtol 1e-9: error {e9}");
        // Step count grows like tol^(-1/5): 1000x tighter is about 4x the steps.
        let ratio = s9.accepted as f64 / s6.accepted as f64;
        assert!((2.5..6.5).contains(&ratio), "steps {} -> {}", s6.accepted, s9.accepted);
        assert!(d6 < 1e-4 && d9 < 1e-7, "dense output errors {d6} {d9}");
        assert_eq!(s6.rhs_evaluations, 2 + 6 * (s6.accepted + s6.rejected));
    }

    #[test]
    fn lands_exactly_on_the_stop_time() {
        let f = |_t: f64, y: &Vector2<f64>| Ok(Vector2::new(-y[0], 0.0));
        let tol = Tolerances { rtol: 1e-6, atol: 1e-9 };
        let mut s = Integrator::new(Dopri5, &f, 0.0, Vector2::new(1.0, 0.0), tol, 10.0, 1000).unwrap();
        let mut last = 0.0;
        while s.time() < 0.3 {
            last = s.step(&f, 0.3).unwrap().t1;
        }
        assert_eq!(last, 0.3);
        assert!((s.state()[0] - (-0.3f64).exp()).abs() < 1e-7);
    }

    #[test]
    fn a_failing_stage_shrinks_the_step() {
        // f fails beyond y = 2 (as the control law fails near a singular state): the steps shrink.
        let f = |_t: f64, y: &Vector2<f64>| if y[0] > 2.0 { Err("singular") } else { Ok(Vector2::new(1.0, 0.0)) };
        let tol = Tolerances { rtol: 1e-6, atol: 1e-6 };
        let mut s = Integrator::new(Dopri5, &f, 0.0, Vector2::new(0.0, 0.0), tol, 10.0, 10_000).unwrap();
        let err = loop {
            match s.step(&f, 10.0) {
                Ok(_) => continue,
                Err(e) => break e,
            }
        };
        assert!(err.reason.contains("underflow"), "{}", err.reason);
        assert!((err.time - 2.0).abs() < 1e-6, "stops at the singularity: {}", err.time);
        assert!(s.stats.rejected > 0);
    }
}
