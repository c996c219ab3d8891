//! Linearly implicit (Rosenbrock) integration of the continuous closed loop: the stiff-aware
//! alternative to [`crate::dopri5`], whose steps on the paper's loop are capped by the
//! stability of its fastest linear modes (the input filter of eq. 19, `zeta = 50`, and the
//! sliding term of eq. 10 near `x~ = 0`, slope `P m / delta0`), not by its accuracy.
//!
//! Each stage solves one linear system with `I / (h gamma) - J`, `J = df/dy` at the step's
//! start, so the steps are limited by the local error alone (the methods are L-stable).
//! `J` is taken by forward differences of the closed loop itself (one evaluation per state,
//! Hairer & Wanner's increments `sqrt(eps max(1e-5, |y_j|))`): measured on the paper's run,
//! the same steps and accuracy as with the exact Jacobian by dual numbers
//! ([`crate::engine::ClosedLoopSystem::jacobian`]), in a quarter of the time (a dual
//! Jacobian carries 17 partials through every operation and differentiates `Fd` of eq. 17
//! once more, about 80 evaluations of `f`; differences cost 17). `df/dt` is one forward
//! difference in time (one evaluation of `f`: the loop depends on
//! time only through its piecewise linear signals, whose corners are breakpoints the steps
//! stop on). Both are kept while rejected steps retry from the same state, so a rejection
//! costs a factorization and the stages only. Dense output: the cubic Hermite polynomial of
//! `y0, f0, y1, f1` (`f1` is the next step's first stage).
//!
//! Coefficients in the form of Sandu et al. (1997, *Benchmarking stiff ODE solvers for
//! atmospheric chemistry II: Rosenbrock solvers*, the KPP integrators): stage `i` solves
//! `(I/(h gamma) - J) K_i = f(t + alpha_i h, y + sum a_ij K_j) + sum (c_ij / h) K_j + gamma_i h f_t`,
//! `y1 = y + sum m_i K_i`, error `sum e_i K_i`. The step controller is theirs
//! (factor `0.9 err^(-1/elo)` in `[0.2, 6]`, no growth right after a rejection), in the
//! driver of [`crate::adaptive`]; the linear algebra runs on fixed-size matrices, so a step
//! does not allocate.

use nalgebra::{SMatrix, SVector};

use crate::adaptive::{Components, Control, Dense, Method, Rhs, SolverStats, Start, Tolerances};

/// A state of `N` components that converts to and from a fixed-size vector.
pub trait StateVector<const N: usize>: Components {
    /// The components as a vector.
    fn to_vector(&self) -> SVector<f64, N>;
    /// The state of the components `v`.
    fn from_vector(v: &SVector<f64, N>) -> Self;
}

/// A four-stage Rosenbrock method with an embedded error estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tableau {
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
pub const RODAS3: Tableau = Tableau {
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
pub const ROS4: Tableau = Tableau {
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

/// One accepted step `[t0, t1]` with its cubic Hermite continuous extension.
#[derive(Debug, Clone, Copy)]
pub struct Step<Y> {
    /// The step's start (s).
    pub t0: f64,
    /// The step's end (s).
    pub t1: f64,
    /// The state at `t1`.
    pub y1: Y,
    y0: Y,
    hf0: Y,
    hf1: Y,
}

impl<Y: Components> Dense<Y> for Step<Y> {
    fn end(&self) -> (f64, Y) {
        (self.t1, self.y1)
    }

    /// Third order.
    fn at(&self, t: f64) -> Y {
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

/// The stepper: a tableau, and `J`, `df/dt` at the state steps are tried from.
#[derive(Debug, Clone)]
pub struct Rosenbrock<const N: usize> {
    tableau: Tableau,
    jac: SMatrix<f64, N, N>,
    ft: SVector<f64, N>,
}

impl<const N: usize> Rosenbrock<N> {
    /// A stepper of the method `tableau` (its Jacobian is evaluated before the first step).
    pub fn new(tableau: Tableau) -> Self {
        Self { tableau, jac: SMatrix::zeros(), ft: SVector::zeros() }
    }
}

impl<Y: StateVector<N>, S: Rhs<Y> + ?Sized, const N: usize> Method<Y, S> for Rosenbrock<N> {
    type Step = Step<Y>;

    fn name(&self) -> &'static str {
        self.tableau.name
    }

    fn control(&self) -> Control {
        Control::Elementary { order: self.tableau.elo }
    }

    /// A tenth of a millisecond (the controller grows it sixfold per step).
    fn initial_step(&self, _: &S, _: &Start<Y>, _: &Tolerances, h_max: f64, _: &mut SolverStats) -> f64 {
        (1e-4f64).min(h_max)
    }

    /// `df/dy` (one forward difference per state) and `df/dt` (one in time) at `(t_eval, y)`.
    fn prepare(&mut self, sys: &S, at: &Start<Y>, stats: &mut SolverStats) -> Result<(), &'static str> {
        let (y, f0) = (at.y.to_vector(), at.dy.to_vector());
        for j in 0..N {
            let delta = (f64::EPSILON * y[j].abs().max(1e-5)).sqrt();
            let mut yj = y;
            yj[j] += delta;
            let fj = sys.rates(at.t_eval, &Y::from_vector(&yj))?.to_vector();
            self.jac.set_column(j, &((fj - f0) / delta));
        }
        stats.rhs_evaluations += N as u64;
        let dt = f64::EPSILON.sqrt() * at.t_eval.abs().max(1.0);
        self.ft = (sys.rates(at.t_eval + dt, &at.y)?.to_vector() - at.dy.to_vector()) / dt;
        stats.rhs_evaluations += 1;
        stats.jacobian_evaluations += 1;
        Ok(())
    }

    /// The stages of a step of size `h` ending at `t1`; when a stage cannot be
    /// evaluated or the iteration matrix is singular (both retry a smaller step): `None`.
    fn trial(
        &mut self,
        sys: &S,
        at: &Start<Y>,
        h: f64,
        t1: f64,
        tol: &Tolerances,
        stats: &mut SolverStats,
    ) -> Option<(Step<Y>, Y, f64)> {
        let m = &self.tableau;
        let iteration = SMatrix::<f64, N, N>::identity() / (h * m.gamma) - self.jac;
        stats.factorizations += 1;
        // Singular only where h gamma is close to 1 / (an eigenvalue of J): a smaller step is regular.
        let lu = Lu::new(iteration)?;
        let y = at.y.to_vector();
        let mut k = [SVector::<f64, N>::zeros(); 4];
        let mut fi = at.dy.to_vector();
        for i in 0..4usize {
            let row = i * i.saturating_sub(1) / 2;
            if i > 0 && m.new_f[i] {
                let mut yi = y;
                for (kj, a) in k[..i].iter().zip(&m.a[row..row + i]) {
                    yi += kj * *a;
                }
                stats.rhs_evaluations += 1;
                fi = sys.rates(at.t_eval + m.alpha[i] * h, &Y::from_vector(&yi)).ok()?.to_vector();
            }
            let mut rhs = fi + self.ft * (m.gammas[i] * h);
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
        stats.rhs_evaluations += 1;
        let f1 = sys.rates(t1, &y1).ok()?;
        let err = tol.error_norm(&at.y, &y1, &Y::from_vector(&error));
        Some((Step { t0: at.t, t1, y1, y0: at.y, hf0: at.dy * h, hf1: f1 * h }, f1, err))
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
    use crate::adaptive::Integrator;
    use nalgebra::Vector2;

    impl StateVector<2> for Vector2<f64> {
        fn to_vector(&self) -> Vector2<f64> {
            *self
        }
        fn from_vector(v: &Vector2<f64>) -> Self {
            *v
        }
    }

    /// A test problem.
    struct Problem<F>(F);

    impl<F: Fn(f64, &Vector2<f64>) -> Vector2<f64>> Rhs<Vector2<f64>> for Problem<F> {
        fn rates(&self, t: f64, y: &Vector2<f64>) -> Result<Vector2<f64>, &'static str> {
            Ok((self.0)(t, y))
        }
    }

    /// A non-autonomous nonlinear problem with a known solution: `y = (sin t, 1/(1+t))`.
    fn exact(t: f64) -> Vector2<f64> {
        Vector2::new(t.sin(), 1.0 / (1.0 + t))
    }

    /// Steps of `h` over [0, 2] (after the first steps' growth from 1e-4, under a tolerance
    /// no step can violate); the final error.
    fn fixed_steps(tableau: Tableau, h: f64) -> f64 {
        // y0' = cos t - (y0 - sin t), y1' = -y1^2.
        let p = Problem(|t: f64, y: &Vector2<f64>| Vector2::new(t.cos() - (y[0] - t.sin()), -y[1] * y[1]));
        let tol = Tolerances { rtol: 1e3, atol: 1e3 };
        let mut s = Integrator::new(Rosenbrock::new(tableau), &p, 0.0, exact(0.0), tol, h, 100_000).unwrap();
        while s.time() < 2.0 - 1e-12 {
            s.step(&p, 2.0).unwrap();
        }
        (s.state() - exact(2.0)).norm()
    }

    #[test]
    fn convergence_orders() {
        for (tableau, order) in [(ROS4, 4.0), (RODAS3, 3.0)] {
            let (e1, e2) = (fixed_steps(tableau, 0.1), fixed_steps(tableau, 0.05));
            let observed = (e1 / e2).log2();
            assert!((observed - order).abs() < 0.5, "{}: errors {e1} {e2}, order {observed}", tableau.name);
        }
    }

    #[test]
    fn stiff_decay_takes_large_steps() {
        // y' = -1e4 (y - cos t): an explicit method needs h < 3e-4; the step follows the
        // slow solution cos t + 1e-4 sin t (to 1e-8).
        let slow = |t: f64| t.cos() + 1e-4 * t.sin();
        for tableau in [ROS4, RODAS3] {
            let p = Problem(|t: f64, y: &Vector2<f64>| Vector2::new(-1e4 * (y[0] - t.cos()), 0.0));
            let tol = Tolerances { rtol: 1e-6, atol: 1e-8 };
            let mut s =
                Integrator::new(Rosenbrock::new(tableau), &p, 0.0, Vector2::new(1.0, 0.0), tol, 10.0, 100_000).unwrap();
            let mut dense: f64 = 0.0;
            while s.time() < 10.0 {
                let step = s.step(&p, 10.0).unwrap();
                let mid = 0.5 * (step.t0 + step.t1);
                if step.t0 > 0.01 {
                    dense = dense.max((step.at(mid)[0] - slow(mid)).abs());
                }
            }
            let y = s.state();
            assert!((y[0] - slow(10.0)).abs() < 1e-5, "{}: {}", tableau.name, y[0]);
            assert!(dense < 1e-4, "{}: dense output error {dense}", tableau.name);
            assert!(s.stats.accepted < 2_000, "{}: {:?}", tableau.name, s.stats);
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
        let p = Problem(|_t: f64, y: &Vector2<f64>| Vector2::new(-y[0], 0.0));
        let tol = Tolerances { rtol: 1e-6, atol: 1e-9 };
        let mut s = Integrator::new(Rosenbrock::new(ROS4), &p, 0.0, Vector2::new(1.0, 0.0), tol, 10.0, 1000).unwrap();
        let mut last = 0.0;
        while s.time() < 0.3 {
            last = s.step(&p, 0.3).unwrap().t1;
        }
        assert_eq!(last, 0.3);
        assert!((s.state()[0] - (-0.3f64).exp()).abs() < 1e-6);
    }
}
