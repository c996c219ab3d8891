//! An explicit exponential Runge-Kutta method for the continuous closed loop: the loop's
//! fast linear modes integrated exactly, the rest explicitly, so that the steps are limited
//! by accuracy and not by the stability of an explicit method (where [`crate::dopri5`] and
//! [`crate::dop853`] stop), without the Jacobian and the factorizations of
//! [`crate::rosenbrock`].
//!
//! The loop is split as `y' = L y + N(t, y)` with `L` diagonal, frozen at the start of each
//! step ([`LinearPart`]); `N = f - L y` is evaluated from `f` itself, so the split is exact
//! whatever `L` is and only the stability depends on it. On the paper's loop the stiff
//! modes are linear: the input filter of eq. (19), `u_n' = -zeta u_n + ...` (zeta = 50),
//! and the sliding term of eq. (10) near `x~ = 0`, which makes `x~` relax at
//! `A - P m / (||P x~|| + delta)` (about -63 and -70 for gamma and chi in the paper's run).
//!
//! The method is Hochbruck & Ostermann's five-stage scheme of stiff order four (*Explicit
//! exponential Runge-Kutta methods for semilinear parabolic problems*, SIAM J. Numer. Anal.
//! 43, 2005, eq. 5.19), with the functions `phi_k(z) = sum_j z^j / (j + k)!` of the scalar
//! `z = h lambda` component by component. Its error estimate is the difference to the
//! weights of Krogstad's scheme on the first four stages, `h (2 phi_2 - 4 phi_3)
//! (2 N_5 - N_2 - N_3)`; the dense output is the exact integral of the weights' quadratic
//! in time through `N_1`, `N_5`, `N_4`, which gives the step's end exactly. Each step
//! evaluates `f` five times (four stages and its end, the next step's first).

use nalgebra::SVector;

use crate::adaptive::{initial_step, Components, Control, Dense, Method, Rhs, SolverStats, Start, Tolerances};
use crate::math::exp;

/// A state with the fixed linear coordinates `z = T y` in which its system's stiff linear
/// part is diagonal (the identity where it is diagonal in `y` already).
pub trait ModalState<const N: usize>: Components + Sized {
    fn to_modal(&self) -> SVector<f64, N>;
    fn from_modal(z: &SVector<f64, N>) -> Self;
}

/// A system that names its stiff linear part at `(t, y)`: the rates `lambda` of
/// `z' = diag(lambda) z + N(t, z)` in the state's modal coordinates ([`ModalState`]),
/// zero where a component has none.
pub trait LinearPart<Y: ModalState<N>, const N: usize>: Rhs<Y> {
    fn linear_part(&self, t: f64, y: &Y) -> SVector<f64, N>;
}

/// `[e^z, phi_1(z), phi_2(z), phi_3(z)]`: by their series where `|z| < 1` (where the
/// closed forms cancel), else by `phi_{k+1}(z) = (phi_k(z) - 1/k!) / z`.
pub fn phi(z: f64) -> [f64; 4] {
    if z == 0.0 {
        [1.0, 1.0, 0.5, 1.0 / 6.0]
    } else if z.abs() < 1.0 {
        // phi_3(z) = sum_j z^j / (j + 3)!, to j = 15 (z^16 / 19! < 1e-17).
        let mut phi3 = 0.0;
        for j in (0..16).rev() {
            phi3 = phi3 * z + 1.0 / FACTORIALS[j + 3];
        }
        let phi2 = 0.5 + z * phi3;
        let phi1 = 1.0 + z * phi2;
        [1.0 + z * phi1, phi1, phi2, phi3]
    } else {
        let e = exp(z);
        let phi1 = (e - 1.0) / z;
        let phi2 = (phi1 - 1.0) / z;
        [e, phi1, phi2, (phi2 - 0.5) / z]
    }
}

/// `k!` for `k` in `0..19`.
const FACTORIALS: [f64; 19] = {
    let mut f = [1.0; 19];
    let mut k = 1;
    while k < 19 {
        f[k] = f[k - 1] * k as f64;
        k += 1;
    }
    f
};

/// `e^(tau L)` and `phi_k(tau L)` of a diagonal `L`, component by component.
#[derive(Debug, Clone, Copy)]
struct Phis<const N: usize> {
    e: SVector<f64, N>,
    phi1: SVector<f64, N>,
    phi2: SVector<f64, N>,
    phi3: SVector<f64, N>,
}

impl<const N: usize> Phis<N> {
    fn new(lambda: &SVector<f64, N>, tau: f64) -> Self {
        let mut p =
            Self { e: SVector::zeros(), phi1: SVector::zeros(), phi2: SVector::zeros(), phi3: SVector::zeros() };
        for i in 0..N {
            [p.e[i], p.phi1[i], p.phi2[i], p.phi3[i]] = phi(lambda[i] * tau);
        }
        p
    }
}

/// One accepted step `[t0, t0 + h]`: the end and what the continuous extension needs.
#[derive(Debug, Clone, Copy)]
pub struct Step<Y, const N: usize> {
    pub t0: f64,
    pub t1: f64,
    pub y1: Y,
    h: f64,
    y0: SVector<f64, N>,
    lambda: SVector<f64, N>,
    /// `N` at the step's start, and `h N'` and `h^2 N''` of the weights' quadratic.
    n: [SVector<f64, N>; 3],
}

impl<Y: ModalState<N>, const N: usize> Dense<Y> for Step<Y, N> {
    fn end(&self) -> (f64, Y) {
        (self.t1, self.y1)
    }

    /// `e^(tau L) y0 + tau (phi_1 N_1 + theta phi_2 h N' + theta^2 phi_3 h^2 N'')` at
    /// `tau = t - t0 = theta h`, the functions at `tau L`.
    fn at(&self, t: f64) -> Y {
        if t >= self.t1 {
            return self.y1;
        }
        let tau = t - self.t0;
        let theta = tau / self.h;
        let p = Phis::new(&self.lambda, tau);
        let [n0, n1, n2] = &self.n;
        let quadrature =
            p.phi1.component_mul(n0) + p.phi2.component_mul(n1) * theta + p.phi3.component_mul(n2) * (theta * theta);
        Y::from_modal(&(p.e.component_mul(&self.y0) + quadrature * tau))
    }
}

/// Hochbruck & Ostermann's exponential Runge-Kutta method of stiff order 4 (`"hochost4"`),
/// with the diagonal linear part `lambda` of the state the steps start from.
#[derive(Debug, Clone, Copy)]
pub struct HochOst4<const N: usize> {
    lambda: SVector<f64, N>,
}

impl<const N: usize> Default for HochOst4<N> {
    fn default() -> Self {
        Self { lambda: SVector::zeros() }
    }
}

/// The elementary controller with the order of the error estimate's step (four).
const CONTROL: Control = Control::Elementary { order: 4.0 };

impl<Y: ModalState<N>, S: LinearPart<Y, N> + ?Sized, const N: usize> Method<Y, S> for HochOst4<N> {
    type Step = Step<Y, N>;

    fn name(&self) -> &'static str {
        "hochost4"
    }

    fn control(&self) -> Control {
        CONTROL
    }

    fn initial_step(&self, sys: &S, at: &Start<Y>, tol: &Tolerances, h_max: f64, stats: &mut SolverStats) -> f64 {
        initial_step(sys, at, tol, h_max, 4.0, stats)
    }

    /// The linear part `L` at `(t_eval, y)`, kept while rejected steps retry from there.
    fn prepare(&mut self, sys: &S, at: &Start<Y>, _: &mut SolverStats) -> Result<(), &'static str> {
        self.lambda = sys.linear_part(at.t_eval, &at.y);
        Ok(())
    }

    /// The four new stages (`c = 1/2, 1/2, 1, 1/2`), the weights at `h L`, the error
    /// estimate and `f` at the end.
    fn trial(
        &mut self,
        sys: &S,
        at: &Start<Y>,
        h: f64,
        t1: f64,
        tol: &Tolerances,
        stats: &mut SolverStats,
    ) -> Option<(Self::Step, Y, f64)> {
        stats.rhs_evaluations += 5;
        let lambda = self.lambda;
        let (half, full) = (Phis::new(&lambda, 0.5 * h), Phis::new(&lambda, h));
        let t = at.t;
        // In modal coordinates: N = T f - diag(lambda) z at a stage.
        let y0 = at.y.to_modal();
        let nonlinear = |t: f64, z: SVector<f64, N>| -> Option<SVector<f64, N>> {
            Some(sys.rates(t, &Y::from_modal(&z)).ok()?.to_modal() - lambda.component_mul(&z))
        };
        let n1 = at.dy.to_modal() - lambda.component_mul(&y0);
        let half_y0 = half.e.component_mul(&y0);
        let n2 = nonlinear(t + 0.5 * h, half_y0 + half.phi1.component_mul(&n1) * (0.5 * h))?;
        let a31 = half.phi1 * 0.5 - half.phi2;
        let n3 = nonlinear(t + 0.5 * h, half_y0 + (a31.component_mul(&n1) + half.phi2.component_mul(&n2)) * h)?;
        let a41 = full.phi1 - full.phi2 * 2.0;
        let y4 = full.e.component_mul(&y0) + (a41.component_mul(&n1) + full.phi2.component_mul(&(n2 + n3))) * h;
        let n4 = nonlinear(t1, y4)?;
        let a52 = half.phi2 * 0.5 - full.phi3 + full.phi2 * 0.25 - half.phi3 * 0.5;
        let a54 = half.phi2 * 0.25 - a52;
        let a51 = half.phi1 * 0.5 - a52 * 2.0 - a54;
        let y5 = half_y0 + (a51.component_mul(&n1) + a52.component_mul(&(n2 + n3)) + a54.component_mul(&n4)) * h;
        let n5 = nonlinear(t + 0.5 * h, y5)?;
        // The weights' quadratic in time through N_1 (s = 0), N_5 (h/2), N_4 (h).
        let n = [n1, -n1 * 3.0 - n4 + n5 * 4.0, (n1 + n4) * 4.0 - n5 * 8.0];
        let quadrature =
            full.phi1.component_mul(&n[0]) + full.phi2.component_mul(&n[1]) + full.phi3.component_mul(&n[2]);
        let y1v = full.e.component_mul(&y0) + quadrature * h;
        let y1 = Y::from_modal(&y1v);
        let f1 = sys.rates(t1, &y1).ok()?;
        let error = (full.phi2 * 2.0 - full.phi3 * 4.0).component_mul(&(n5 * 2.0 - n2 - n3)) * h;
        // T is linear: the error in the state's own coordinates.
        let err = tol.error_norm(&at.y, &y1, &Y::from_modal(&error));
        Some((Step { t0: t, t1, y1, h, y0, lambda, n }, f1, err))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::Integrator;
    use nalgebra::Vector3;

    #[derive(Debug, Clone, Copy, PartialEq)]
    struct Pair(Vector3<f64>);

    impl std::ops::Add for Pair {
        type Output = Self;
        fn add(self, o: Self) -> Self {
            Self(self.0 + o.0)
        }
    }

    impl std::ops::Mul<f64> for Pair {
        type Output = Self;
        fn mul(self, k: f64) -> Self {
            Self(self.0 * k)
        }
    }

    impl Components for Pair {
        type Array = [f64; 3];
        fn components(&self) -> [f64; 3] {
            self.0.into()
        }
    }

    impl ModalState<3> for Pair {
        fn to_modal(&self) -> SVector<f64, 3> {
            self.0
        }
        fn from_modal(z: &SVector<f64, 3>) -> Self {
            Self(*z)
        }
    }

    /// A stiff filter of a slow state, as eq. (19) filters the law's `u`: `y0' = -k (y0 - y1)`
    /// with the oscillator `y1' = y2`, `y2' = -y1` (`y1 = cos t`).
    struct Filter {
        k: f64,
        linear: bool,
    }

    impl Rhs<Pair> for Filter {
        fn rates(&self, t: f64, y: &Pair) -> Result<Pair, &'static str> {
            let _ = t;
            Ok(Pair(Vector3::new(-self.k * (y.0[0] - y.0[1]), y.0[2], -y.0[1])))
        }
    }

    impl LinearPart<Pair, 3> for Filter {
        fn linear_part(&self, _: f64, _: &Pair) -> SVector<f64, 3> {
            Vector3::new(if self.linear { -self.k } else { 0.0 }, 0.0, 0.0)
        }
    }

    /// The exact solution from `(1, 1, 0)`.
    fn exact(k: f64, t: f64) -> Vector3<f64> {
        let a = k / (k * k + 1.0);
        let particular = a * (k * t.cos() + t.sin());
        let c = 1.0 - a * k;
        Vector3::new(particular + c * (-k * t).exp(), t.cos(), -t.sin())
    }

    fn solve(filter: &Filter, rtol: f64) -> (f64, f64, SolverStats) {
        let tol = Tolerances { rtol, atol: rtol };
        let y0 = Pair(Vector3::new(1.0, 1.0, 0.0));
        let mut s = Integrator::new(HochOst4::default(), filter, 0.0, y0, tol, 10.0, 100_000).unwrap();
        let mut dense_error: f64 = 0.0;
        while s.time() < 10.0 {
            let step = s.step(filter, 10.0).unwrap();
            let mid = 0.5 * (step.t0 + step.t1);
            dense_error = dense_error.max((step.at(mid).0 - exact(filter.k, mid)).abs().max());
        }
        ((s.state().0 - exact(filter.k, 10.0)).abs().max(), dense_error, s.stats)
    }

    #[test]
    fn phi_functions_are_continuous_at_the_series_switch() {
        for z in [-1.0f64, 1.0] {
            let (inside, outside) = (phi(z * (1.0 - 1e-15)), phi(z));
            for k in 0..4 {
                assert!((inside[k] - outside[k]).abs() < 1e-14, "phi_{k}({z}): {inside:?} vs {outside:?}");
            }
        }
        assert_eq!(phi(0.0), [1.0, 1.0, 0.5, 1.0 / 6.0]);
        let z = -40.0f64;
        assert!((phi(z)[1] - (exp(z) - 1.0) / z).abs() < 1e-15);
    }

    #[test]
    fn steps_are_not_limited_by_the_stiff_linear_part() {
        let (stiff, linear) = (Filter { k: 1e4, linear: false }, Filter { k: 1e4, linear: true });
        let (e, dense, exp) = solve(&linear, 1e-8);
        assert!(e < 1e-6 && dense < 1e-6, "errors {e} {dense}");
        // Without the linear part the method is explicit: its steps stay near 3 / k.
        let (_, _, explicit) = solve(&stiff, 1e-8);
        assert!(explicit.max_step < 5e-4, "{explicit:?}");
        assert!(exp.max_step > 0.02 && 20 * exp.accepted < explicit.accepted, "{exp:?} vs {explicit:?}");
    }

    #[test]
    fn error_follows_the_tolerance_with_fourth_order_steps() {
        let f = Filter { k: 50.0, linear: true };
        let (e6, _, s6) = solve(&f, 1e-6);
        let (e9, _, s9) = solve(&f, 1e-9);
        assert!(e6 < 1e-5 && e9 < 1e-8 && e9 < e6 / 100.0, "errors {e6} {e9}");
        // Steps grow like tol^(-1/4): 1000x tighter is about 5.6x the steps.
        let ratio = s9.accepted as f64 / s6.accepted as f64;
        assert!((3.0..9.0).contains(&ratio), "steps {} -> {}", s6.accepted, s9.accepted);
        assert_eq!(s6.rhs_evaluations, 2 + 5 * (s6.accepted + s6.rejected));
    }
}
