//! Linearly implicit (Rosenbrock) integration of the continuous closed loop: the stiff-aware
//! alternative to [`crate::dopri5`], whose steps on the paper's loop are capped by the
//! stability of its fastest linear modes (the input filter of eq. 19, `zeta = 50`, and the
//! sliding term of eq. 10 near `x~ = 0`, slope `P m / delta0`), not by its accuracy.
//!
//! Each stage solves one linear system with `I / (h gamma) - J`, `J = df/dy` at the step's
//! start, so the steps are limited by the local error alone (the methods are L-stable).
//! `J` is taken by forward differences of the closed loop itself (one evaluation per state,
//! Hairer & Wanner's increments `sqrt(eps max(1e-5, |y_j|))`), `df/dt` likewise; both are
//! kept while rejected steps retry from the same state, so a rejection costs a factorization
//! and the stages only. Dense output: the cubic Hermite polynomial of `y0, f0, y1, f1`
//! (`f1` is the next step's first stage).
//!
//! Coefficients in the form of Sandu et al. (1997, *Benchmarking stiff ODE solvers for
//! atmospheric chemistry II: Rosenbrock solvers*, the KPP integrators): stage `i` solves
//! `(I/(h gamma) - J) K_i = f(t + alpha_i h, y + sum a_ij K_j) + sum (c_ij / h) K_j + gamma_i h f_t`,
//! `y1 = y + sum m_i K_i`, error `sum e_i K_i`. The step controller is theirs
//! (factor `0.9 err^(-1/elo)` in `[0.2, 6]`, no growth right after a rejection).
//!
//! Like dopri5, the stepper is driven one accepted step at a time by the engine, which
//! keeps the breakpoints, the projection and the restarts; the state is a `Copy` struct
//! and the linear algebra runs on fixed-size matrices, so a step does not allocate.

use nalgebra::{SMatrix, SVector};

use crate::dopri5::{Components, SolverStats, Tolerances};
use crate::error::Divergence;

/// A state of `N` components that converts to and from a fixed-size vector.
pub trait StateVector<const N: usize>: Components {
    fn to_vector(&self) -> SVector<f64, N>;
    fn from_vector(v: &SVector<f64, N>) -> Self;
}

/// A four-stage Rosenbrock method with an embedded error estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Method {
    /// The method's name, as the scenario's `"solver"` spells it.
    pub name: &'static str,
    gamma: f64,
    /// `a_ij` and `c_ij` row by row (`(2,1), (3,1), (3,2), (4,1), ...`).
    a: [f64; 6],
    c: [f64; 6],
    m: [f64; 4],
    e: [f64; 4],
    alpha: [f64; 4],
    gammas: [f64; 4],
    /// Whether stage `i` evaluates `f` (else it reuses the previous stage's value).
    new_f: [bool; 4],
    /// Order of the error estimate's leading term (the step controller's exponent `1/elo`).
    elo: f64,
}

/// RODAS3 (Sandu et al. 1997): order 3(2), stiffly accurate and L-stable, three evaluations of `f` per step.
pub const RODAS3: Method = Method {
    name: "rodas3",
    gamma: 0.5,
    a: [0.0, 2.0, 0.0, 2.0, 0.0, 1.0],
    c: [4.0, 1.0, -1.0, 1.0, -1.0, -8.0 / 3.0],
    m: [2.0, 0.0, 1.0, 1.0],
    e: [0.0, 0.0, 0.0, 1.0],
    alpha: [0.0, 0.0, 1.0, 1.0],
    gammas: [0.5, 1.5, 0.0, 0.0],
    new_f: [true, false, true, true],
    elo: 3.0,
};

// The coefficients as published (16 digits).
#[allow(clippy::excessive_precision)]
/// ROS4 (Hairer & Wanner, *Solving ODEs II*, section IV.7, with Shampine's L-stable
/// coefficients): order 4(3), three evaluations of `f` per step.
pub const ROS4: Method = Method {
    name: "ros4",
    gamma: 0.572_82,
    a: [2.0, 1.867_943_637_803_922, 0.234_444_971_139_915_6, 1.867_943_637_803_922, 0.234_444_971_139_915_6, 0.0],
    c: [
        -7.137_615_036_412_310,
        2.580_708_087_951_457,
        0.651_595_007_644_797_5,
        -2.137_148_994_382_534,
        -0.321_466_969_123_762_6,
        -0.694_974_250_178_177_9,
    ],
    m: [2.255_570_073_418_735, 0.287_049_326_218_679_2, 0.435_317_943_184_018, 1.093_502_252_409_163],
    e: [-0.281_543_193_214_115_5, -0.072_761_991_249_389_2, -0.108_219_620_149_531_1, -1.093_502_252_409_163],
    alpha: [0.0, 1.145_64, 0.655_216_863_815_59, 0.655_216_863_815_59],
    gammas: [0.572_82, -1.769_193_891_319_233, 0.759_263_343_792_048_2, -0.104_902_108_710_045],
    new_f: [true, true, true, false],
    elo: 4.0,
};

// Step-size controller (Sandu et al.).
const SAFETY: f64 = 0.9;
const MAX_GROWTH: f64 = 6.0;
const MAX_SHRINK: f64 = 5.0;
/// The step after two rejections in a row: a tenth.
const REPEATED_SHRINK: f64 = 10.0;

/// One accepted step `[t0, t1]` with its cubic Hermite continuous extension.
#[derive(Debug, Clone, Copy)]
pub struct Step<Y> {
    pub t0: f64,
    pub t1: f64,
    pub y1: Y,
    y0: Y,
    hf0: Y,
    hf1: Y,
}

impl<Y: Components> Step<Y> {
    /// The state at `t` in `[t0, t1]` (third order; exactly `y1` at `t1`).
    pub fn at(&self, t: f64) -> Y {
        if t >= self.t1 {
            return self.y1;
        }
        let th = (t - self.t0) / (self.t1 - self.t0);
        let dy = self.y1 + self.y0 * -1.0;
        self.y0 * (1.0 - th)
            + self.y1 * th
            + (dy * (1.0 - 2.0 * th) + self.hf0 * (th - 1.0) + self.hf1 * th) * (th * (th - 1.0))
    }
}

/// The stepper: the state at `t`, `f` there (evaluated at `t_eval`, the right-hand limit
/// after a breakpoint), and the proposed next step.
#[derive(Debug, Clone)]
pub struct Rosenbrock<Y, const N: usize> {
    method: Method,
    t: f64,
    t_eval: f64,
    y: Y,
    dy: Y,
    h: f64,
    h_max: f64,
    tol: Tolerances,
    max_steps: u64,
    rejected_last: bool,
    consecutive_rejections: u64,
    pub stats: SolverStats,
}

impl<Y: StateVector<N>, const N: usize> Rosenbrock<Y, N> {
    /// Starts at `(t, y)` with a first step of `h0` (the controller grows it sixfold per step).
    pub fn new<F>(
        method: Method,
        f: &mut F,
        t: f64,
        y: Y,
        tol: Tolerances,
        h_max: f64,
        max_steps: u64,
    ) -> Result<Self, Divergence>
    where
        F: FnMut(f64, &Y) -> Result<Y, &'static str>,
    {
        let dy = f(t, &y).map_err(|e| Divergence::new(t, e))?;
        let stats = SolverStats { rhs_evaluations: 1, ..SolverStats::default() };
        let h = (1e-4f64).min(h_max);
        Ok(Self {
            method,
            t,
            t_eval: t,
            y,
            dy,
            h,
            h_max,
            tol,
            max_steps,
            rejected_last: false,
            consecutive_rejections: 0,
            stats,
        })
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    /// Continues from `(t, y)` after the engine changed the state (a projection) or crossed
    /// a breakpoint: `f` (and the next Jacobian) is evaluated at `t_eval`.
    pub fn restart<F>(&mut self, f: &mut F, t: f64, t_eval: f64, y: Y) -> Result<(), Divergence>
    where
        F: FnMut(f64, &Y) -> Result<Y, &'static str>,
    {
        self.stats.rhs_evaluations += 1;
        self.dy = f(t_eval, &y).map_err(|e| Divergence::new(t, e))?;
        self.t = t;
        self.t_eval = t_eval;
        self.y = y;
        self.rejected_last = false;
        Ok(())
    }

    /// `df/dy` and `df/dt` at `(t_eval, y)` by forward differences.
    fn jacobian<F>(&mut self, f: &mut F) -> Result<(SMatrix<f64, N, N>, SVector<f64, N>), &'static str>
    where
        F: FnMut(f64, &Y) -> Result<Y, &'static str>,
    {
        let y = self.y.to_vector();
        let f0 = self.dy.to_vector();
        let mut jac = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            let delta = (f64::EPSILON * y[j].abs().max(1e-5)).sqrt();
            let mut yj = y;
            yj[j] += delta;
            let fj = f(self.t_eval, &Y::from_vector(&yj))?.to_vector();
            jac.set_column(j, &((fj - f0) / delta));
        }
        let dt = f64::EPSILON.sqrt() * self.t_eval.abs().max(1.0);
        let ft = (f(self.t_eval + dt, &self.y)?.to_vector() - f0) / dt;
        self.stats.rhs_evaluations += N as u64 + 1;
        self.stats.jacobian_evaluations += 1;
        Ok((jac, ft))
    }

    /// Takes one accepted step that ends at `t_stop` at the latest (exactly there when it
    /// reaches it), rejecting and retrying smaller steps as the error estimate asks. A stage
    /// `f` cannot evaluate (or a singular iteration matrix) counts as a rejection; the run
    /// fails when the step underflows or the step budget is spent.
    pub fn step<F>(&mut self, f: &mut F, t_stop: f64) -> Result<Step<Y>, Divergence>
    where
        F: FnMut(f64, &Y) -> Result<Y, &'static str>,
    {
        let t = self.t;
        let (jac, ft) = self.jacobian(f).map_err(|e| Divergence::new(t, e))?;
        loop {
            if self.stats.accepted + self.stats.rejected >= self.max_steps {
                return Err(Divergence::new(
                    t,
                    format!(
                        "{} exceeded the budget of {} steps; loosen rtol/atol or check the scenario",
                        self.method.name, self.max_steps
                    ),
                ));
            }
            let proposed = self.h.min(self.h_max);
            let reaches = t + 1.01 * proposed >= t_stop;
            let h = if reaches { t_stop - t } else { proposed };
            if h <= 1e-12 * t.abs().max(1.0) {
                return Err(Divergence::new(
                    t,
                    format!("{} step size underflow: the closed loop is singular here", self.method.name),
                ));
            }
            let t1 = if reaches { t_stop } else { t + h };
            let (y1, f1, err) = match self.trial(f, &jac, &ft, h, t1) {
                Ok(out) if out.2.is_finite() => out,
                _ => {
                    self.reject(h / MAX_SHRINK);
                    continue;
                }
            };
            let fac = (SAFETY / crate::math::powf(err, 1.0 / self.method.elo)).clamp(1.0 / MAX_SHRINK, MAX_GROWTH);
            if err <= 1.0 {
                let mut h_new = h * fac;
                if self.rejected_last {
                    h_new = h_new.min(h);
                }
                if reaches && h < proposed {
                    h_new = h_new.max(proposed);
                }
                self.rejected_last = false;
                self.consecutive_rejections = 0;
                self.stats.record_accepted(h);
                let step = Step { t0: t, t1, y1, y0: self.y, hf0: self.dy * h, hf1: f1 * h };
                self.t = t1;
                self.t_eval = t1;
                self.y = y1;
                self.dy = f1;
                self.h = h_new;
                return Ok(step);
            }
            let h_new = if self.consecutive_rejections > 0 { h / REPEATED_SHRINK } else { h * fac };
            self.reject(h_new);
        }
    }

    fn reject(&mut self, h_new: f64) {
        self.h = h_new;
        self.rejected_last = true;
        self.stats.rejected += 1;
        self.consecutive_rejections += 1;
        self.stats.max_consecutive_rejections = self.stats.max_consecutive_rejections.max(self.consecutive_rejections);
    }

    /// The stages of a step of size `h` ending at `t1`: the new state, `f` there and the
    /// scaled error norm; `Err` when a stage cannot be evaluated or the iteration matrix is
    /// singular (both retry a smaller step).
    #[allow(clippy::type_complexity)]
    fn trial<F>(
        &mut self,
        f: &mut F,
        jac: &SMatrix<f64, N, N>,
        ft: &SVector<f64, N>,
        h: f64,
        t1: f64,
    ) -> Result<(Y, Y, f64), ()>
    where
        F: FnMut(f64, &Y) -> Result<Y, &'static str>,
    {
        let m = &self.method;
        let iteration = SMatrix::<f64, N, N>::identity() / (h * m.gamma) - jac;
        self.stats.factorizations += 1;
        // Singular only where h gamma is close to 1 / (an eigenvalue of J): a smaller step is regular.
        let lu = Lu::new(iteration).ok_or(())?;
        let y = self.y.to_vector();
        let mut k = [SVector::<f64, N>::zeros(); 4];
        let mut fi = self.dy.to_vector();
        for i in 0..4usize {
            let row = i * i.saturating_sub(1) / 2;
            if i > 0 && m.new_f[i] {
                let mut yi = y;
                for (kj, a) in k[..i].iter().zip(&m.a[row..row + i]) {
                    yi += kj * *a;
                }
                self.stats.rhs_evaluations += 1;
                fi = f(self.t_eval + m.alpha[i] * h, &Y::from_vector(&yi)).map_err(drop)?.to_vector();
            }
            let mut rhs = fi + ft * (m.gammas[i] * h);
            for (kj, c) in k[..i].iter().zip(&m.c[row..row + i]) {
                rhs += kj * (c / h);
            }
            k[i] = lu.solve(rhs);
        }
        let (mut y1, mut error) = (y, SVector::<f64, N>::zeros());
        for (ki, (mi, ei)) in k.iter().zip(m.m.iter().zip(&m.e)) {
            y1 += ki * *mi;
            error += ki * *ei;
        }
        let y1 = Y::from_vector(&y1);
        self.stats.rhs_evaluations += 1;
        let f1 = f(t1, &y1).map_err(drop)?;
        let (a, b) = (self.y.components(), y1.components());
        let mut sum = 0.0;
        for i in 0..N {
            let scale = self.tol.atol + self.tol.rtol * a.as_ref()[i].abs().max(b.as_ref()[i].abs());
            sum += (error[i] / scale).powi(2);
        }
        Ok((y1, f1, (sum / N as f64).sqrt()))
    }
}

/// The LU factorization with partial pivoting of a fixed-size matrix, in place.
struct Lu<const N: usize> {
    lu: SMatrix<f64, N, N>,
    pivots: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorizes `a`; `None` when a pivot vanishes (or is not finite).
    fn new(mut a: SMatrix<f64, N, N>) -> Option<Self> {
        let mut pivots = [0; N];
        for k in 0..N {
            let p = (k..N).max_by(|&i, &j| a[(i, k)].abs().total_cmp(&a[(j, k)].abs()))?;
            let pivot = a[(p, k)];
            if pivot == 0.0 || !pivot.is_finite() {
                return None;
            }
            pivots[k] = p;
            a.swap_rows(k, p);
            for i in k + 1..N {
                let l = a[(i, k)] / pivot;
                a[(i, k)] = l;
                for j in k + 1..N {
                    a[(i, j)] -= l * a[(k, j)];
                }
            }
        }
        Some(Self { lu: a, pivots })
    }

    /// `x` with `A x = b`.
    fn solve(&self, mut b: SVector<f64, N>) -> SVector<f64, N> {
        for (k, &p) in self.pivots.iter().enumerate() {
            b.swap_rows(k, p);
        }
        for k in 0..N {
            for i in k + 1..N {
                b[i] -= self.lu[(i, k)] * b[k];
            }
        }
        for k in (0..N).rev() {
            b[k] /= self.lu[(k, k)];
            for i in 0..k {
                b[i] -= self.lu[(i, k)] * b[k];
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    impl StateVector<2> for Vector2<f64> {
        fn to_vector(&self) -> Vector2<f64> {
            *self
        }
        fn from_vector(v: &Vector2<f64>) -> Self {
            *v
        }
    }

    /// A non-autonomous nonlinear problem with a known solution: `y = (sin t, 1/(1+t))`.
    fn exact(t: f64) -> Vector2<f64> {
        Vector2::new(t.sin(), 1.0 / (1.0 + t))
    }

    /// Fixed steps of `h` over [0, 2] (a tolerance no step can violate); the final error.
    fn fixed_steps(method: Method, h: f64) -> f64 {
        // y0' = cos t - (y0 - sin t), y1' = -y1^2.
        let mut f = |t: f64, y: &Vector2<f64>| Ok(Vector2::new(t.cos() - (y[0] - t.sin()), -y[1] * y[1]));
        let tol = Tolerances { rtol: 1e3, atol: 1e3 };
        let mut s = Rosenbrock::new(method, &mut f, 0.0, exact(0.0), tol, h, 100_000).unwrap();
        s.h = h;
        while s.time() < 2.0 - 1e-12 {
            s.step(&mut f, 2.0).unwrap();
        }
        (s.y - exact(2.0)).norm()
    }

    #[test]
    fn convergence_orders() {
        for (method, order) in [(ROS4, 4.0), (RODAS3, 3.0)] {
            let (e1, e2) = (fixed_steps(method, 0.1), fixed_steps(method, 0.05));
            let observed = (e1 / e2).log2();
            assert!((observed - order).abs() < 0.5, "{}: errors {e1} {e2}, order {observed}", method.name);
        }
    }

    #[test]
    fn stiff_decay_takes_large_steps() {
        // y' = -1e4 (y - cos t): an explicit method needs h < 3e-4; the step follows the
        // slow solution cos t + 1e-4 sin t (to 1e-8).
        let slow = |t: f64| t.cos() + 1e-4 * t.sin();
        for method in [ROS4, RODAS3] {
            let mut f = |t: f64, y: &Vector2<f64>| Ok(Vector2::new(-1e4 * (y[0] - t.cos()), 0.0));
            let tol = Tolerances { rtol: 1e-6, atol: 1e-8 };
            let mut s = Rosenbrock::new(method, &mut f, 0.0, Vector2::new(1.0, 0.0), tol, 10.0, 100_000).unwrap();
            let mut dense: f64 = 0.0;
            while s.time() < 10.0 {
                let step = s.step(&mut f, 10.0).unwrap();
                let mid = 0.5 * (step.t0 + step.t1);
                if step.t0 > 0.01 {
                    dense = dense.max((step.at(mid)[0] - slow(mid)).abs());
                }
            }
            assert!((s.y[0] - slow(10.0)).abs() < 1e-5, "{}: {}", method.name, s.y[0]);
            assert!(dense < 1e-4, "{}: dense output error {dense}", method.name);
            assert!(s.stats.accepted < 2_000, "{}: {:?}", method.name, s.stats);
            assert_eq!(s.stats.jacobian_evaluations, s.stats.accepted);
            assert_eq!(s.stats.factorizations, s.stats.accepted + s.stats.rejected);
        }
    }

    #[test]
    fn lu_solves_with_pivoting() {
        let a = nalgebra::Matrix3::new(0.0, 2.0, 1.0, 1.0, -1.0, 4.0, 3.0, 0.5, -2.0);
        let b = nalgebra::Vector3::new(1.0, -2.0, 0.7);
        let x = Lu::new(a).unwrap().solve(b);
        assert!((a * x - b).norm() < 1e-14, "{x}");
        assert!(Lu::new(nalgebra::Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn lands_exactly_on_the_stop_time() {
        let mut f = |_t: f64, y: &Vector2<f64>| Ok(Vector2::new(-y[0], 0.0));
        let tol = Tolerances { rtol: 1e-6, atol: 1e-9 };
        let mut s = Rosenbrock::new(ROS4, &mut f, 0.0, Vector2::new(1.0, 0.0), tol, 10.0, 1000).unwrap();
        let mut last = 0.0;
        while s.time() < 0.3 {
            last = s.step(&mut f, 0.3).unwrap().t1;
        }
        assert_eq!(last, 0.3);
        assert!((s.y[0] - (-0.3f64).exp()).abs() < 1e-6);
    }
}
