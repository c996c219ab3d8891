//! The 3-DOF point-mass UAV of Section 4, eq. (25)-(26), with Table 1 as defaults.

use std::cell::Cell;

use nalgebra::{Matrix3, Vector3, Vector4};
use num_dual::DualNum;
use serde::{Deserialize, Serialize};

use crate::channels::{PlantChannels, UAV};
use crate::governor::{self, Deliverable, Envelope, GovernorGains, MARGIN};
use crate::math;
use crate::plant::{first_out_of_range, BuiltInPlant, NonAffinePlant, Plant};

/// Default bank-angle command limit (rad): 160 deg. Table 1 gives none. The LOE model
/// scales the commanded angle (the aircraft banks sigma_mu mu): the paper's own run
/// commands up to 94 deg (banking 75 deg at sigma_mu = 0.8), and flying the paper's
/// heading profile with sigma_mu = 0.5 takes commands up to about 150 deg. With 150 deg
/// one such case in ten missed RMS e_gamma <= 0.05 deg (`abrupt-single-mu` campaign);
/// 160 deg flies them all and keeps the command short of 180 deg.
pub const MU_MAX: f64 = 160.0 * std::f64::consts::PI / 180.0;

/// Table 1 of the paper plus gravity and actuator saturation.
///
/// **Units of `W`.** Table 1 calls `W` a weight but gives kilograms; the default
/// substitutes `W = 14515` into the constants exactly as printed, which is the
/// reading under which the paper's gains work. With `W` as a force
/// (`14515 * 9.81` N) the FTC loop reaches a singular `dF/du` (`docs/model.md` section 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct UavParams {
    /// Air density rho (kg/m^3).
    pub rho: f64,
    /// "Weight" W as printed in Table 1 (14,515, given in kg), substituted in eq. 25 where
    /// a force belongs: the reading under which the paper's gains work (docs/model.md,
    /// The units of W).
    #[serde(rename = "W")]
    pub w: f64,
    /// Reference area S (m^2).
    #[serde(rename = "S")]
    pub s: f64,
    /// Parasite drag coefficient CD0.
    #[serde(rename = "CD0")]
    pub cd0: f64,
    /// Induced drag coefficient k.
    pub k: f64,
    /// Gravity g (m/s^2).
    pub g: f64,
    /// Maximum thrust T_max (N).
    #[serde(rename = "T_max")]
    pub t_max: f64,
    /// Maximum load factor n_max.
    pub n_max: f64,
    /// Largest commanded bank angle mu_max (rad); not in Table 1 (160 deg by default).
    pub mu_max: f64,
    /// Clamp commanded thrust to [0, T_max], load factor to [-n_max, n_max] and bank angle
    /// to [-mu_max, mu_max] at the actuator.
    pub saturate: bool,
}

impl Default for UavParams {
    fn default() -> Self {
        Self {
            rho: 1.2251,
            w: 14515.0,
            s: 37.16,
            cd0: 0.02,
            k: 0.1,
            g: 9.81,
            t_max: 113_868.0,
            n_max: 7.0,
            mu_max: MU_MAX,
            saturate: false,
        }
    }
}

/// The coefficients `c_ij` of eq. (26).
#[derive(Debug, Clone, PartialEq)]
pub struct Uav {
    params: UavParams,
    /// The terms of the last state asked for: one stage of the closed loop
    /// evaluates `f` three times at the same state (law, auxiliary system, plant).
    state_terms: Cell<StateTerms>,
    c11: f64,
    c12: f64,
    c13: f64,
    c14: f64,
    c21: f64,
    c22: f64,
    c31: f64,
}

impl Uav {
    /// The plant of eq. (26) for the given Table 1 parameters.
    pub fn new(params: UavParams) -> Self {
        let UavParams { rho, w, s, cd0, k, g, .. } = params;
        Self {
            params,
            state_terms: Cell::new(StateTerms { v: f64::NAN, ..StateTerms::default() }),
            c11: -0.5 * rho * g * s * cd0 / w,
            c12: -2.0 * k * g * w / (rho * s),
            c13: -g,
            c14: g / w,
            c21: -g,
            c22: g,
            c31: g,
        }
    }

    /// Its constants (Table 1).
    pub fn params(&self) -> &UavParams {
        &self.params
    }
}

/// `m diag(d)`: column `j` of `m` times `d[j]`.
#[inline]
fn scale_columns(m: Matrix3<f64>, d: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_columns(&[m.column(0) * d[0], m.column(1) * d[1], m.column(2) * d[2]])
}

/// Terms of eq. (26) that depend on the state `(V, gamma)` alone.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct StateTerms {
    v: f64,
    gamma: f64,
    sin_gamma: f64,
    cos_gamma: f64,
    inv_v: f64,
    inv_vcg: f64,
}

/// Terms of eq. (26) shared by `f` and its hand-derived Jacobians.
struct Partials {
    f: Vector3<f64>,
    load: f64,
    sin_mu: f64,
    cos_mu: f64,
    inv_v: f64,
    inv_v2: f64,
    inv_vcg: f64,
}

impl Uav {
    fn state_terms(&self, x: &Vector3<f64>) -> StateTerms {
        let cached = self.state_terms.get();
        if cached.v == x[0] && cached.gamma == x[1] {
            return cached;
        }
        let (sin_gamma, cos_gamma) = math::sin_cos(x[1]);
        let inv_v = x[0].recip();
        let terms = StateTerms { v: x[0], gamma: x[1], sin_gamma, cos_gamma, inv_v, inv_vcg: inv_v / cos_gamma };
        self.state_terms.set(terms);
        terms
    }

    fn partials(&self, x: &Vector3<f64>, u: &Vector3<f64>, sigma: &Vector3<f64>) -> Partials {
        let StateTerms { sin_gamma, cos_gamma, inv_v, inv_vcg, .. } = self.state_terms(x);
        let (sin_mu, cos_mu) = math::sin_cos(sigma[2] * u[2]);
        let load = sigma[1] * u[1];
        let inv_v2 = inv_v * inv_v;
        let f = Vector3::new(
            self.c11 * x[0] * x[0]
                + self.c12 * load * load * inv_v2
                + self.c13 * sin_gamma
                + self.c14 * sigma[0] * u[0],
            (self.c21 * cos_gamma + self.c22 * load * cos_mu) * inv_v,
            self.c31 * load * sin_mu * inv_vcg,
        );
        Partials { f, load, sin_mu, cos_mu, inv_v, inv_v2, inv_vcg }
    }

    /// `f` and its Jacobian with respect to the applied input `sigma * u` (eq. 3:
    /// `f(x, u, sigma) = f(x, sigma u)`), so that `df/du = H diag(sigma)` and
    /// `df/dsigma = H diag(u)`.
    #[inline]
    fn f_and_jacobian_applied(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let p = self.partials(x, u, sigma);
        let h = Matrix3::new(
            self.c14,
            2.0 * self.c12 * p.load * p.inv_v2,
            0.0,
            0.0,
            self.c22 * p.cos_mu * p.inv_v,
            -self.c22 * p.load * p.sin_mu * p.inv_v,
            0.0,
            self.c31 * p.sin_mu * p.inv_vcg,
            self.c31 * p.load * p.cos_mu * p.inv_vcg,
        );
        (p.f, h)
    }
}

impl NonAffinePlant for Uav {
    /// [`crate::governor::govern`] with the envelope of eq. (26).
    fn govern(
        &self,
        k: &Vector3<f64>,
        a_v: f64,
        s: &Vector4<f64>,
        x_hat: &Vector3<f64>,
        sigma_hat: &Vector3<f64>,
        r: &Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        Some(governor::govern(self, &GovernorGains { k: *k, a_v }, s, x_hat, sigma_hat, r))
    }

    /// Eq. (26): the right-hand side without the disturbance `w`.
    fn rhs<D: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &Vector3<D>,
        u: &Vector3<D>,
        sigma: &Vector3<D>,
    ) -> Vector3<D> {
        let (v, gamma) = (x[0], x[1]);
        let thrust = sigma[0] * u[0];
        let load = sigma[1] * u[1];
        let (sin_mu, cos_mu) = (sigma[2] * u[2]).sin_cos();
        let inv_v = v.recip();
        let (sin_gamma, cos_gamma) = gamma.sin_cos();
        Vector3::new(
            v * v * self.c11 + load * load * inv_v * inv_v * self.c12 + sin_gamma * self.c13 + thrust * self.c14,
            (cos_gamma * self.c21 + load * cos_mu * self.c22) * inv_v,
            load * sin_mu * self.c31 * inv_v / cos_gamma,
        )
    }

    /// Eq. (26) in plain floating point, over [`crate::math`] (the same bits on every target).
    fn f(&self, x: &Vector3<f64>, u: &Vector3<f64>, sigma: &Vector3<f64>) -> Vector3<f64> {
        self.partials(x, u, sigma).f
    }

    /// Hand-derived `(f, df/du)` of eq. (26): the benchmark in `benches/scenario.rs`
    /// shows it about 3x faster than automatic differentiation; the tests check it
    /// against both automatic differentiation and finite differences.
    fn f_and_jacobian_u(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (f, h) = self.f_and_jacobian_applied(x, u, sigma);
        (f, scale_columns(h, sigma))
    }

    /// Hand-derived `(f, df/dsigma)` of eq. (26), see [`Uav::f_and_jacobian_u`].
    fn f_and_jacobian_sigma(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (f, h) = self.f_and_jacobian_applied(x, u, sigma);
        (f, scale_columns(h, u))
    }

    /// T in [0, T_max], |n| <= n_max, |mu| <= mu_max.
    fn limit(&self, u: &Vector3<f64>) -> Vector3<f64> {
        let UavParams { t_max, n_max, mu_max, .. } = self.params;
        Vector3::new(u[0].clamp(0.0, t_max), u[1].clamp(-n_max, n_max), u[2].clamp(-mu_max, mu_max))
    }

    fn f_and_applied_jacobian_times(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (f, h) = self.f_and_jacobian_applied(x, u, sigma);
        (f, scale_columns(h, w))
    }

    fn singular_state(&self, x: &Vector3<f64>) -> Option<&'static str> {
        if !x.iter().all(|v| v.is_finite()) {
            Some("plant state is not finite")
        } else if x[0] <= 1e-6 {
            Some("airspeed V reached zero")
        } else if x[1].abs() >= std::f64::consts::FRAC_PI_2 - 1e-9 {
            Some("flight-path angle gamma reached +-90 deg (cos(gamma) = 0)")
        } else {
            None
        }
    }
}

impl BuiltInPlant for Uav {
    type Params = UavParams;
    const CHANNELS: &'static PlantChannels = &UAV;

    fn new(params: UavParams) -> Self {
        Uav::new(params)
    }

    fn invalid(p: &UavParams) -> Option<(&'static str, String)> {
        let positive = [("rho", p.rho), ("W", p.w), ("S", p.s), ("g", p.g), ("T_max", p.t_max), ("n_max", p.n_max)];
        first_out_of_range(&positive, &[("CD0", p.cd0), ("k", p.k)]).or_else(|| {
            let v = p.mu_max;
            let message = if v.is_finite() {
                format!("must be a finite number > 0 (rad); got {v}")
            } else {
                "must be a finite number".into()
            };
            (!(v.is_finite() && v > 0.0)).then_some(("mu_max", message))
        })
    }
}

impl Plant for Uav {
    const GOVERNOR: bool = true;

    fn channels(&self) -> &'static PlantChannels {
        &UAV
    }

    /// The input trimmed for level, unaccelerated flight at `x` with `sigma = 1`
    /// (`docs/model.md` section 4): `n = cos(gamma)`, `mu = 0`, `T` from `V' = 0`.
    fn trim(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let (v, gamma) = (x[0], x[1]);
        let n = math::cos(gamma);
        let thrust = -(self.c11 * v * v + self.c12 * n * n / (v * v) + self.c13 * math::sin(gamma)) / self.c14;
        Vector3::new(thrust, n, 0.0)
    }

    fn saturates(&self) -> bool {
        self.params.saturate
    }

    fn at_limit(&self, u: &Vector3<f64>) -> [bool; 3] {
        let UavParams { t_max, n_max, mu_max, .. } = self.params;
        [u[0] <= 0.0 || u[0] >= t_max, u[1].abs() >= n_max, u[2].abs() >= mu_max]
    }

    /// `V > 0`, `|gamma| < pi/2`.
    fn invalid_initial(&self, x: &Vector3<f64>) -> Option<(usize, String)> {
        let finite = |i: usize, v: f64, ok: bool, message: &str| match (v.is_finite(), ok) {
            (false, _) => Some((i, "must be a finite number".to_owned())),
            (true, false) => Some((i, format!("{message}; got {v}"))),
            (true, true) => None,
        };
        finite(0, x[0], x[0] > 0.0, "must be a finite number > 0")
            .or_else(|| {
                finite(
                    1,
                    x[1],
                    x[1].abs() < std::f64::consts::FRAC_PI_2,
                    "must lie strictly between -pi/2 and pi/2 rad",
                )
            })
            .or_else(|| finite(2, x[2], true, ""))
    }
}

impl Uav {
    /// With [`MARGIN`] of the delivered limits: the largest load factor `sigma_n n_max` and
    /// the tangent of the steepest bank `sigma_mu mu_max` (infinite from 90 deg).
    fn delivered_turn(&self, sigma: &Vector3<f64>) -> (f64, f64) {
        let UavParams { n_max, mu_max, .. } = self.params;
        let bank = MARGIN * sigma[2] * mu_max;
        let tan_bank = if bank < std::f64::consts::FRAC_PI_2 {
            let (s, c) = math::sin_cos(bank.max(0.0));
            s / c
        } else {
            f64::INFINITY
        };
        (MARGIN * sigma[1] * n_max, tan_bank)
    }
}

/// The envelope of eq. (26) with [`MARGIN`] of the delivered limits `sigma T_max`,
/// `sigma n_max`, `sigma mu_max` (the LOE scales the commanded input, eq. 3).
impl Deliverable for Uav {
    fn envelope(&self, x: &Vector3<f64>, sigma: &Vector3<f64>) -> Envelope {
        let UavParams { t_max, g, .. } = self.params;
        let (v, cos_gamma) = (x[0], math::cos(x[1]));
        // Level turn: the drag at the load factor cos(gamma) (the turn's extra induced drag
        // is below 0.1 % of the parasite drag at 300 m/s), thrust 0 or the delivered maximum.
        let v_dot_idle = self.c11 * v * v + self.c12 * cos_gamma * cos_gamma / (v * v) + self.c13 * math::sin(x[1]);
        let thrust = MARGIN * sigma[0] * t_max;
        // c11 V^4 + c14 T V^2 + c12 = 0: the faster root is the fastest level flight.
        let disc = (self.c14 * thrust).powi(2) - 4.0 * self.c11 * self.c12;
        let v_level = if disc >= 0.0 { ((self.c14 * thrust + disc.sqrt()) / (-2.0 * self.c11)).sqrt() } else { 0.0 };
        // chi' = g L sin(mu) / (V cos(gamma)) with L cos(mu) = cos(gamma) holding the flight
        // path: chi' = g tan(mu) / V, mu at most the delivered bank and at most the bank at
        // which the delivered load factor L still holds the path, tan = sqrt(L^2 - cos^2) / cos.
        let (load, tan_bank) = self.delivered_turn(sigma);
        let tan_load = (load * load - cos_gamma * cos_gamma).max(0.0).sqrt() / cos_gamma;
        Envelope {
            v_dot: [v_dot_idle, v_dot_idle + self.c14 * thrust],
            v_level,
            chi_dot_max: g * tan_load.min(tan_bank) / v,
        }
    }

    /// `gamma' = g (L_v - cos(gamma)) / V` with the turn's horizontal load
    /// `L_h = V chi' cos(gamma) / g`: the vertical load `L_v` at most `sqrt(L^2 - L_h^2)` (the
    /// delivered load factor) and at least `|L_h| / tan(mu)` (the delivered bank; a negative
    /// vertical load, a push-over, is not planned with).
    fn gamma_dot(&self, x: &Vector3<f64>, sigma: &Vector3<f64>, chi_dot: f64) -> [f64; 2] {
        let g = self.params.g;
        let (v, cos_gamma) = (x[0], math::cos(x[1]));
        let (load, tan_bank) = self.delivered_turn(sigma);
        let horizontal = v * chi_dot * cos_gamma / g;
        let most = (load * load - horizontal * horizontal).max(0.0).sqrt();
        // The least vertical load is the bank's (none from 90 deg): no push-over is planned.
        let least = (horizontal.abs() / tan_bank).min(most);
        [g * (least - cos_gamma) / v, g * (most - cos_gamma) / v]
    }

    fn gamma_sustained(&self, v: f64, sigma: &Vector3<f64>) -> f64 {
        let thrust = MARGIN * sigma[0] * self.params.t_max;
        let excess = (self.c11 * v * v + self.c12 / (v * v) + self.c14 * thrust) / self.params.g;
        math::asin(excess.clamp(-1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::ad;

    fn finite_difference(f: impl Fn(&Vector3<f64>) -> Vector3<f64>, at: &Vector3<f64>) -> Matrix3<f64> {
        let mut jac = Matrix3::zeros();
        for j in 0..3 {
            let h = 1e-6 * at[j].abs().max(1.0);
            let mut plus = *at;
            let mut minus = *at;
            plus[j] += h;
            minus[j] -= h;
            jac.set_column(j, &((f(&plus) - f(&minus)) / (2.0 * h)));
        }
        jac
    }

    fn assert_close(a: &Matrix3<f64>, b: &Matrix3<f64>) {
        for (x, y) in a.iter().zip(b.iter()) {
            assert!((x - y).abs() <= 1e-6 * (1.0 + y.abs()), "AD {a} vs FD {b}");
        }
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let uav = Uav::new(UavParams::default());
        for (x, u, s) in [
            (Vector3::new(300.0, 0.0, 0.0), Vector3::new(41_000.0, 1.0, 0.0), Vector3::new(1.0, 1.0, 1.0)),
            (Vector3::new(280.0, 0.08, 0.4), Vector3::new(60_000.0, 2.5, 0.7), Vector3::new(0.4, 0.6, 0.8)),
            (Vector3::new(320.0, -0.05, -1.0), Vector3::new(90_000.0, 4.0, -1.4), Vector3::new(1.1, 0.9, 0.3)),
        ] {
            let (f_u, jac_u) = uav.f_and_jacobian_u(&x, &u, &s);
            let (f_s, jac_s) = uav.f_and_jacobian_sigma(&x, &u, &s);
            let (ad_f_u, ad_jac_u) = ad::f_and_jacobian(&uav, &x, &u, &s, ad::Wrt::Input);
            let (ad_f_s, ad_jac_s) = ad::f_and_jacobian(&uav, &x, &u, &s, ad::Wrt::Loe);
            for f in [f_u, f_s, ad_f_u, ad_f_s] {
                assert!((f - uav.f(&x, &u, &s)).norm() <= 1e-12 * f.norm().max(1.0));
            }
            assert_close(&ad_jac_u, &finite_difference(|u| uav.f(&x, u, &s), &u));
            assert_close(&ad_jac_s, &finite_difference(|s| uav.f(&x, &u, s), &s));
            assert_close(&jac_u, &ad_jac_u);
            assert_close(&jac_s, &ad_jac_s);
        }
    }

    #[test]
    fn eq26_constants_and_trim() {
        let uav = Uav::new(UavParams::default());
        // c11 = -0.5 rho g S CD0 / W with W as printed.
        assert!((uav.c11 - (-0.5 * 1.2251 * 9.81 * 37.16 * 0.02 / 14515.0)).abs() < 1e-15);
        let x = Vector3::new(300.0, 0.0, 0.0);
        let u = uav.trim(&x);
        assert!((u[0] - 40_982.0).abs() < 5.0, "trim thrust {}", u[0]);
        let xdot = uav.f(&x, &u, &Vector3::repeat(1.0));
        assert!(xdot.norm() < 1e-9, "trim is not an equilibrium: {xdot}");
    }

    #[test]
    fn singular_states_are_named() {
        let uav = Uav::new(UavParams::default());
        assert!(uav.singular_state(&Vector3::new(300.0, 0.1, 2.0)).is_none());
        assert!(uav.singular_state(&Vector3::new(0.0, 0.1, 2.0)).unwrap().contains("airspeed"));
        assert!(uav.singular_state(&Vector3::new(300.0, std::f64::consts::FRAC_PI_2, 0.0)).is_some());
        assert!(uav.singular_state(&Vector3::new(f64::NAN, 0.0, 0.0)).is_some());
    }
}
