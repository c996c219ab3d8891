//! The auxiliary system (observer) of Section 3.1, eq. (8)-(11) with Remark 1:
//!
//! ```text
//! x^'     = A x~ + f(x, u, sigma^) + nu                            (8)
//! sigma^' = Proj[sigma_min, sigma_max](-2 gamma1 g1^T P x~)        (9)
//! nu      = -P x~ / (||P x~|| + delta0 + delta1 ||x~||) m          (10), Remark 1
//! m'      = G x~^T x~                                              (11)
//! ```
//! with `x~ = x^ - x` and `g1 = df/dsigma` at `sigma^`.
//!
//! Robust design (not in the paper): `g1 = H diag(u)` (`H` the Jacobian with respect to
//! the applied input) may be scaled by the filtered command `u_n` of eq. (19) instead of
//! `u`. The law reacts at once to measurement noise in `x~`, so `g1(u)` correlates with
//! `x~` and the gradient of eq. (9) drifts sigma^ even at the true sigma; `u_n` lags the
//! noise by the filter and the drift (measured: 0.05 -> 0.01 on sigma_n) mostly goes.

use nalgebra::{Matrix2, Vector3};

use crate::gains::Gains;
use crate::plant::{LoopScalar, NonAffinePlant};

/// Time derivatives of the auxiliary system's states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverRates<D = f64> {
    /// `x^'` (eq. 8).
    pub x_hat: Vector3<D>,
    /// `sigma^'` (eq. 9).
    pub sigma_hat: Vector3<D>,
    /// `m'` (eq. 11).
    pub m: D,
}

/// `A x~` and the sliding term `nu` (eq. 8, 10) at one `x~` and `m`: the law (eq. 21) and
/// the auxiliary system's rates both add them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AuxiliaryTerms<D = f64> {
    /// `A x~` (eq. 8).
    pub a_x_tilde: Vector3<D>,
    /// The sliding term `nu` (eq. 10, Remark 1).
    pub nu: Vector3<D>,
}

/// `||v||^2`, summed as nalgebra's `norm_squared` sums it (the same bits on `f64`).
#[inline]
pub fn norm_squared<D: LoopScalar>(v: &Vector3<D>) -> D {
    v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
}

/// `||v||`; at `v = 0`, where it has no derivative, zero with none (see
/// [`AuxiliarySystem::sliding_term`], the only place it matters).
#[inline]
pub fn norm<D: LoopScalar>(v: &Vector3<D>) -> D {
    let sq = norm_squared(v);
    if sq.re() == 0.0 {
        D::from(0.0)
    } else {
        sq.sqrt()
    }
}

/// The adaptive sliding-mode auxiliary system that estimates the LOE factors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AuxiliarySystem {
    a: Vector3<f64>,
    p: Vector3<f64>,
    gamma1: f64,
    g: f64,
    delta0: f64,
    delta1: f64,
    sigma_min: Vector3<f64>,
    sigma_max: Vector3<f64>,
    m_max: Option<f64>,
}

impl AuxiliarySystem {
    /// The auxiliary system of the design's `gains` (`A`, `P`, `gamma1`, `G`, `delta0`,
    /// `delta1`, the projection's bounds, `m_max`).
    pub fn new(gains: &Gains) -> Self {
        Self {
            a: gains.a.into(),
            p: gains.p.into(),
            gamma1: gains.gamma1,
            g: gains.g,
            delta0: gains.delta0,
            delta1: gains.delta1,
            sigma_min: gains.sigma_min.into(),
            sigma_max: gains.sigma_max.into(),
            m_max: gains.m_max,
        }
    }

    /// `A x~` with the diagonal `A`.
    pub fn a_times<D: LoopScalar>(&self, x_tilde: &Vector3<D>) -> Vector3<D> {
        x_tilde.zip_map(&self.a, |x, a| x * a)
    }

    /// The sliding-mode term `nu` of eq. (10) in the smoothed form of Remark 1.
    ///
    /// Its derivative at `x~ = 0` (where the norms have none) is `-P m / delta0`: both norms
    /// are multiplied by `P x~ = 0` there, so [`norm`] gives them none.
    pub fn sliding_term<D: LoopScalar>(&self, x_tilde: &Vector3<D>, m: D) -> Vector3<D> {
        let (px, gain) = self.sliding_gain(x_tilde, m);
        -px * gain
    }

    /// `P x~` and the gain `m / (||P x~|| + delta)` of the sliding term.
    fn sliding_gain<D: LoopScalar>(&self, x_tilde: &Vector3<D>, m: D) -> (Vector3<D>, D) {
        let px = x_tilde.zip_map(&self.p, |x, p| x * p);
        let delta = norm(x_tilde) * self.delta1 + self.delta0;
        let gain = m / (norm(&px) + delta);
        (px, gain)
    }

    /// The rates at which the components of `x~` relax under `A x~ + nu` (eq. 8, 10):
    /// `A - P m / (||P x~|| + delta)`, the diagonal of the linear part near `x~ = 0` (where
    /// `nu = -P m x~ / delta0`), and the stiff modes of the closed loop for the paper's `P`.
    pub fn relaxation(&self, x_tilde: &Vector3<f64>, m: f64) -> Vector3<f64> {
        self.a - self.p * self.sliding_gain(x_tilde, m).1
    }

    /// The linear part on `(x - x^)_V, sigma^_T` of the thrust's adaptation (eq. 8, 9), with
    /// `x - x^` relaxing at `relaxation_v` and `g = g1_VT`, the regressor's sensitivity of
    /// `V'` to `sigma_T`: under the law (eq. 21) `V'` changes by `-g` per unit of
    /// `sigma^_T`, and `sigma^_T' = -2 gamma1 g P_V x~_V`. A lightly damped mode at
    /// `sqrt(2 gamma1 P_V) g` rad/s (30-80 on the paper's run, where `g = c14 T`). None
    /// where `sigma^_T` sits on a bound of its projection (eq. 9), which holds it there.
    pub fn thrust_adaptation(&self, relaxation_v: f64, g: f64, sigma_hat_t: f64) -> Option<Matrix2<f64>> {
        let free = sigma_hat_t > self.sigma_min[0] && sigma_hat_t < self.sigma_max[0];
        free.then(|| Matrix2::new(relaxation_v, -g, 2.0 * self.gamma1 * self.p[0] * g, 0.0))
    }

    /// Eq. (8), (9) and (11) at measured state `x`, applied input `u` and estimates, with
    /// the regressor of eq. (9) `H diag(u_g1)` (the paper: `u_g1 = u`, i.e. `g1`).
    ///
    /// Over dual numbers, the projection of eq. (9) and the bound on `m` take the branch of
    /// the real parts: a rate the projection stops is zero with a zero derivative.
    #[allow(clippy::too_many_arguments)]
    pub fn rates<D: LoopScalar, P: NonAffinePlant>(
        &self,
        plant: &P,
        x: &Vector3<D>,
        u: &Vector3<D>,
        u_g1: &Vector3<D>,
        x_hat: &Vector3<D>,
        sigma_hat: &Vector3<D>,
        m: D,
    ) -> ObserverRates<D> {
        let terms = self.shared(&(x_hat - x), m);
        self.rates_given(plant, x, u, u_g1, x_hat, sigma_hat, m, &terms)
    }

    /// The terms of eq. (8) the law (eq. 21) shares at `x~` and `m`: `A x~` and `nu`.
    #[inline(always)]
    pub fn shared<D: LoopScalar>(&self, x_tilde: &Vector3<D>, m: D) -> AuxiliaryTerms<D> {
        AuxiliaryTerms { a_x_tilde: self.a_times(x_tilde), nu: self.sliding_term(x_tilde, m) }
    }

    /// [`Self::rates`] with the [`Self::shared`] terms at `x~ = x_hat - x` and `m` given.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn rates_given<D: LoopScalar, P: NonAffinePlant>(
        &self,
        plant: &P,
        x: &Vector3<D>,
        u: &Vector3<D>,
        u_g1: &Vector3<D>,
        x_hat: &Vector3<D>,
        sigma_hat: &Vector3<D>,
        m: D,
        terms: &AuxiliaryTerms<D>,
    ) -> ObserverRates<D> {
        let x_tilde = x_hat - x;
        let (f, g1) = if u_g1 == u {
            D::f_and_jacobian_sigma(plant, x, u, sigma_hat)
        } else {
            D::f_and_applied_jacobian_times(plant, x, u, sigma_hat, u_g1)
        };
        let px = x_tilde.zip_map(&self.p, |x, p| x * p);
        let sigma_rate = g1.tr_mul(&px) * D::from(-2.0 * self.gamma1);
        let mut m_rate = norm_squared(&x_tilde) * self.g;
        // `min(0)` (a NaN rate stops too, as `f64::min` has it).
        if self.m_max.is_some_and(|m_max| m.re() >= m_max) && (m_rate.re() > 0.0 || m_rate.re().is_nan()) {
            m_rate = D::from(0.0);
        }
        ObserverRates {
            x_hat: terms.a_x_tilde + f + terms.nu,
            sigma_hat: Vector3::from_fn(|i, _| {
                let (rate, s) = (sigma_rate[i], sigma_hat[i].re());
                let at_lower = s <= self.sigma_min[i] && rate.re() < 0.0;
                let at_upper = s >= self.sigma_max[i] && rate.re() > 0.0;
                if at_lower || at_upper {
                    D::from(0.0)
                } else {
                    rate
                }
            }),
            m: m_rate,
        }
    }

    /// Clamps the estimates after an integration step (the projection's state part).
    pub fn project(&self, sigma_hat: &mut Vector3<f64>, m: &mut f64) {
        *sigma_hat = sigma_hat.zip_zip_map(&self.sigma_min, &self.sigma_max, |s, lo, hi| s.clamp(lo, hi));
        if let Some(m_max) = self.m_max {
            *m = m.min(m_max);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Plant;
    use crate::uav::{Uav, UavParams};

    #[test]
    fn projection_stops_at_the_bounds() {
        let obs = AuxiliarySystem::new(&Gains::default());
        let uav = Uav::new(UavParams::default());
        let x = Vector3::new(300.0, 0.0, 0.0);
        let u = uav.trim(&x);
        // x^ far above x: x~ > 0 drives sigma^ downwards (g1 >= 0 in the thrust channel).
        let x_hat = x + Vector3::new(50.0, 0.0, 0.0);
        let free = obs.rates(&uav, &x, &u, &u, &x_hat, &Vector3::repeat(1.0), 0.15);
        assert!(free.sigma_hat[0] < 0.0);
        let at_min = obs.rates(&uav, &x, &u, &u, &x_hat, &Vector3::new(0.2, 1.0, 1.0), 0.15);
        assert_eq!(at_min.sigma_hat[0], 0.0);
        let mut s = Vector3::new(0.1, 1.3, 0.7);
        let mut m = 5.0;
        obs.project(&mut s, &mut m);
        assert_eq!(s, Vector3::new(0.2, 1.2, 0.7));
        assert_eq!(m, 5.0, "m is unbounded by default");
    }

    #[test]
    fn sliding_gain_bound() {
        let gains = Gains { m_max: Some(0.3), ..Gains::default() };
        let obs = AuxiliarySystem::new(&gains);
        let uav = Uav::new(UavParams::default());
        let x = Vector3::new(300.0, 0.0, 0.0);
        let x_hat = x + Vector3::new(1.0, 0.0, 0.0);
        let rates = obs.rates(&uav, &x, &uav.trim(&x), &uav.trim(&x), &x_hat, &Vector3::repeat(1.0), 0.3);
        assert_eq!(rates.m, 0.0);
        let below = obs.rates(&uav, &x, &uav.trim(&x), &uav.trim(&x), &x_hat, &Vector3::repeat(1.0), 0.2);
        assert!((below.m - 1000.0).abs() < 1e-9, "m' = G x~^T x~");
        let mut m = 0.5;
        let mut s = Vector3::repeat(1.0);
        obs.project(&mut s, &mut m);
        assert_eq!(m, 0.3);
    }

    #[test]
    fn sliding_term_is_bounded_by_m() {
        let obs = AuxiliarySystem::new(&Gains::default());
        let nu = obs.sliding_term(&Vector3::new(1e3, -1e3, 1e3), 0.7);
        assert!(nu.norm() < 0.7 && nu.norm() > 0.69);
        assert_eq!(obs.sliding_term(&Vector3::zeros(), 0.7), Vector3::zeros());
    }
}
