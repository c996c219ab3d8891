//! An explicit exponential Runge-Kutta method for the continuous closed loop: the loop's
//! fast linear modes integrated exactly, the rest explicitly, so that the steps are limited
//! by accuracy and not by the stability of an explicit method (where [`crate::dopri5`] and
//! [`crate::dop853`] stop), without the Jacobian and the factorizations of
//! [`crate::rosenbrock`].
//!
//! The loop is split as `z' = L z + N(t, z)` in fixed modal coordinates `z = T y`
//! ([`ModalState`]), with `L` diagonal but for one 2x2 block, frozen at the start of each
//! step ([`LinearPart`]); `N = T f - L z` is evaluated from `f` itself, so the split is
//! exact whatever `L` is and only the stability depends on it. On the paper's loop the
//! stiff modes are linear (measured: the eigenvalues of the exact Jacobian along the run):
//! the input filter of eq. (19), `u_n' = -zeta u_n + ...` (zeta = 50); the sliding term of
//! eq. (10) near `x~ = 0`, which makes `x - x^ = -x~` relax at `A - P m / (||P x~|| + delta)`
//! (about -63 and -70 for gamma and chi); and the thrust's adaptation (eq. 9), a lightly
//! damped pair `((x - x^)_V, sigma^_T)` at 30-80 rad/s, the block.
//!
//! The method is Hochbruck & Ostermann's five-stage scheme of stiff order four (*Explicit
//! exponential Runge-Kutta methods for semilinear parabolic problems*, SIAM J. Numer. Anal.
//! 43, 2005, eq. 5.19), with the functions `phi_k(z) = sum_j z^j / (j + k)!` of `h L`:
//! component by component, and on the block in closed form from its eigenvalues. Its error estimate is the difference to the
//! weights of Krogstad's scheme on the first four stages, `h (2 phi_2 - 4 phi_3)
//! (2 N_5 - N_2 - N_3)`; the dense output is the exact integral of the weights' quadratic
//! in time through `N_1`, `N_5`, `N_4`, which gives the step's end exactly. Each step
//! evaluates `f` five times (four stages and its end, the next step's first).

use std::ops::{Add, Mul, Sub};

use nalgebra::{Complex, Matrix2, SVector};

use crate::adaptive::{initial_step, Components, Control, Dense, Method, Rhs, SolverStats, Start, Tolerances};
use crate::math::{exp, sin_cos};

/// A state with the fixed linear coordinates `z = T y` in which its system's stiff linear
/// part is (nearly) diagonal (the identity where it is in `y` already).
pub trait ModalState<const N: usize>: Components + Sized {
    /// `z = T y`.
    fn to_modal(&self) -> SVector<f64, N>;
    /// `y = T^-1 z`.
    fn from_modal(z: &SVector<f64, N>) -> Self;
}

/// A system that names its stiff linear part at `(t, y)`: `L` of `z' = L z + N(t, z)` in
/// the state's modal coordinates ([`ModalState`]).
pub trait LinearPart<Y: ModalState<N>, const N: usize>: Rhs<Y> {
    /// `L` at `(t, y)`, in the modal coordinates.
    fn linear_part(&self, t: f64, y: &Y) -> Linear<N>;
}

/// A linear part: diagonal (`diag`, zero where a component has none) but for at most one
/// coupled pair of components, an oscillatory mode that a diagonal cannot hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear<const N: usize> {
    /// The diagonal of `L`.
    pub diag: SVector<f64, N>,
    /// The 2x2 part of `L` on the components `(i, j)` (their `diag` entries are not used).
    pub block: Option<(usize, usize, Matrix2<f64>)>,
}

impl<const N: usize> Linear<N> {
    fn apply(&self, v: &SVector<f64, N>) -> SVector<f64, N> {
        let mut w = self.diag.component_mul(v);
        if let Some((i, j, m)) = self.block {
            w[i] = m[(0, 0)] * v[i] + m[(0, 1)] * v[j];
            w[j] = m[(1, 0)] * v[i] + m[(1, 1)] * v[j];
        }
        w
    }
}

impl<const N: usize> Add for Linear<N> {
    type Output = Self;
    /// Of two operators of the same shape.
    fn add(self, o: Self) -> Self {
        let block = self.block.zip(o.block).map(|((i, j, m), (_, _, n))| (i, j, m + n));
        Self { diag: self.diag + o.diag, block }
    }
}

impl<const N: usize> Sub for Linear<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + o * -1.0
    }
}

impl<const N: usize> Mul<f64> for Linear<N> {
    type Output = Self;
    fn mul(self, a: f64) -> Self {
        Self { diag: self.diag * a, block: self.block.map(|(i, j, m)| (i, j, m * a)) }
    }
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

/// [`phi`] of a complex `z`.
fn phi_complex(z: Complex<f64>) -> [Complex<f64>; 4] {
    let one = Complex::new(1.0, 0.0);
    if z.norm_sqr() < 1.0 {
        let mut phi3 = Complex::new(0.0, 0.0);
        for j in (0..16).rev() {
            phi3 = phi3 * z + one / FACTORIALS[j + 3];
        }
        let phi2 = phi3 * z + 0.5;
        let phi1 = phi2 * z + 1.0;
        [phi1 * z + 1.0, phi1, phi2, phi3]
    } else {
        let (sin, cos) = sin_cos(z.im);
        let e = Complex::new(cos, sin) * exp(z.re);
        let phi1 = (e - one) / z;
        let phi2 = (phi1 - one) / z;
        [e, phi1, phi2, (phi2 - 0.5) / z]
    }
}

/// `[e^M, phi_1(M), phi_2(M), phi_3(M)]` of a real 2x2 `M` with eigenvalues `c +- s`:
/// `f(M) = (f(c + s) + f(c - s)) / 2 I + (f(c + s) - f(c - s)) / (2 s) (M - c I)`, real
/// also where `s` is imaginary. Where the eigenvalues (nearly) coincide, `|s|` is taken at
/// least `1e-4 (1 + |c|)`, which moves `f(M)` by `O(s^2)` times `(M - c I)^2 = s_true^2 I`.
fn phi_matrix(m: &Matrix2<f64>) -> [Matrix2<f64>; 4] {
    let c = 0.5 * m.trace();
    let disc = c * c - m.determinant();
    let floor = 1e-4 * (1.0 + c.abs());
    let s = if disc >= 0.0 {
        Complex::new(disc.sqrt().max(floor), 0.0)
    } else {
        Complex::new(0.0, (-disc).sqrt().max(floor))
    };
    let plus = phi_complex(s + c);
    // Complex eigenvalues are conjugate, and so are their functions.
    let minus = if disc >= 0.0 { phi_complex(-s + c) } else { plus.map(|p| p.conj()) };
    let shifted = m - Matrix2::identity() * c;
    std::array::from_fn(|k| {
        let alpha = ((plus[k] + minus[k]) * 0.5).re;
        let beta = ((plus[k] - minus[k]) / (s * 2.0)).re;
        Matrix2::identity() * alpha + shifted * beta
    })
}

/// `e^(tau L)` and `phi_k(tau L)`: component by component, and on the block by [`phi_matrix`].
#[derive(Debug, Clone, Copy)]
struct Phis<const N: usize> {
    e: Linear<N>,
    phi1: Linear<N>,
    phi2: Linear<N>,
    phi3: Linear<N>,
}

impl<const N: usize> Phis<N> {
    fn new(linear: &Linear<N>, tau: f64) -> Self {
        let mut d = [SVector::<f64, N>::zeros(); 4];
        for (i, lambda) in linear.diag.iter().enumerate() {
            for (dk, pk) in d.iter_mut().zip(phi(lambda * tau)) {
                dk[i] = pk;
            }
        }
        let blocks = linear.block.map(|(i, j, m)| (i, j, phi_matrix(&(m * tau))));
        let op = |k: usize| Linear { diag: d[k], block: blocks.map(|(i, j, m)| (i, j, m[k])) };
        Self { e: op(0), phi1: op(1), phi2: op(2), phi3: op(3) }
    }
}

/// One accepted step `[t0, t0 + h]`: the end and what the continuous extension needs.
#[derive(Debug, Clone, Copy)]
pub struct Step<Y, const N: usize> {
    /// The step's start (s).
    pub t0: f64,
    /// The step's end (s).
    pub t1: f64,
    /// The state at `t1`.
    pub y1: Y,
    h: f64,
    y0: SVector<f64, N>,
    linear: Linear<N>,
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
        let p = Phis::new(&self.linear, tau);
        let [n0, n1, n2] = &self.n;
        let quadrature = p.phi1.apply(n0) + p.phi2.apply(n1) * theta + p.phi3.apply(n2) * (theta * theta);
        Y::from_modal(&(p.e.apply(&self.y0) + quadrature * tau))
    }
}

/// Hochbruck & Ostermann's exponential Runge-Kutta method of stiff order 4 (`"hochost4"`),
/// with the linear part of the state the steps start from.
#[derive(Debug, Clone, Copy)]
pub struct HochOst4<const N: usize> {
    linear: Linear<N>,
}

impl<const N: usize> Default for HochOst4<N> {
    fn default() -> Self {
        Self { linear: Linear { diag: SVector::zeros(), block: None } }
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
        self.linear = sys.linear_part(at.t_eval, &at.y);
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
        let l = self.linear;
        let (half, full) = (Phis::new(&l, 0.5 * h), Phis::new(&l, h));
        let t = at.t;
        // In modal coordinates: N = T f - L z at a stage.
        let y0 = at.y.to_modal();
        let nonlinear = |t: f64, z: SVector<f64, N>| -> Option<SVector<f64, N>> {
            Some(sys.rates(t, &Y::from_modal(&z)).ok()?.to_modal() - l.apply(&z))
        };
        let n1 = at.dy.to_modal() - l.apply(&y0);
        let half_y0 = half.e.apply(&y0);
        let n2 = nonlinear(t + 0.5 * h, half_y0 + half.phi1.apply(&n1) * (0.5 * h))?;
        let a31 = half.phi1 * 0.5 - half.phi2;
        let n3 = nonlinear(t + 0.5 * h, half_y0 + (a31.apply(&n1) + half.phi2.apply(&n2)) * h)?;
        let a41 = full.phi1 - full.phi2 * 2.0;
        let y4 = full.e.apply(&y0) + (a41.apply(&n1) + full.phi2.apply(&(n2 + n3))) * h;
        let n4 = nonlinear(t1, y4)?;
        let a52 = half.phi2 * 0.5 - full.phi3 + full.phi2 * 0.25 - half.phi3 * 0.5;
        let a54 = half.phi2 * 0.25 - a52;
        let a51 = half.phi1 * 0.5 - a52 * 2.0 - a54;
        let y5 = half_y0 + (a51.apply(&n1) + a52.apply(&(n2 + n3)) + a54.apply(&n4)) * h;
        let n5 = nonlinear(t + 0.5 * h, y5)?;
        // The weights' quadratic in time through N_1 (s = 0), N_5 (h/2), N_4 (h).
        let n = [n1, -n1 * 3.0 - n4 + n5 * 4.0, (n1 + n4) * 4.0 - n5 * 8.0];
        let quadrature = full.phi1.apply(&n[0]) + full.phi2.apply(&n[1]) + full.phi3.apply(&n[2]);
        let y1v = full.e.apply(&y0) + quadrature * h;
        let y1 = Y::from_modal(&y1v);
        let f1 = sys.rates(t1, &y1).ok()?;
        let error = (full.phi2 * 2.0 - full.phi3 * 4.0).apply(&(n5 * 2.0 - n2 - n3)) * h;
        // T is linear: the error in the state's own coordinates.
        let err = tol.error_norm(&at.y, &y1, &Y::from_modal(&error));
        Some((Step { t0: t, t1, y1, h, y0, linear: l, n }, f1, err))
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
        fn linear_part(&self, _: f64, _: &Pair) -> Linear<3> {
            Linear { diag: Vector3::new(if self.linear { -self.k } else { 0.0 }, 0.0, 0.0), block: None }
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
    fn phi_of_a_block_matches_its_closed_forms() {
        // A rotation: e^M = [[cos w, -sin w], [sin w, cos w]], phi_1(M) = M^-1 (e^M - I).
        let w = 3.0f64;
        let m = Matrix2::new(0.0, -w, w, 0.0);
        let [e, phi1, ..] = phi_matrix(&m);
        let rotation = Matrix2::new(w.cos(), -w.sin(), w.sin(), w.cos());
        assert!((e - rotation).abs().max() < 1e-14, "{e}");
        let expected = m.try_inverse().unwrap() * (rotation - Matrix2::identity());
        assert!((phi1 - expected).abs().max() < 1e-14, "{phi1}");
        // A Jordan block (coincident eigenvalues): e^M = e^-1 [[1, 1], [0, 1]].
        let [e, ..] = phi_matrix(&Matrix2::new(-1.0, 1.0, 0.0, -1.0));
        let jordan = Matrix2::new(1.0, 1.0, 0.0, 1.0) * (-1.0f64).exp();
        assert!((e - jordan).abs().max() < 1e-7, "{e}");
        // Real distinct eigenvalues, small and large: against the diagonal's own functions.
        for scale in [0.1, 30.0] {
            let d = Matrix2::new(-scale, 0.0, 0.0, -2.0 * scale);
            let (p, q, got) = (phi(-scale), phi(-2.0 * scale), phi_matrix(&d));
            for k in 0..4 {
                assert!((got[k][(0, 0)] - p[k]).abs() < 1e-12 && (got[k][(1, 1)] - q[k]).abs() < 1e-12, "{k}");
            }
        }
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
