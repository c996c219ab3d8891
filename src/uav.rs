//! The 3-DOF point-mass UAV of Section 4, eq. (25)-(26), with Table 1 as defaults.

use nalgebra::Vector3;
use num_dual::DualNum;
use serde::{Deserialize, Serialize};

use crate::plant::NonAffinePlant;

/// Table 1 of the paper plus gravity and actuator saturation.
///
/// **Units of `W`.** Table 1 calls `W` a weight but gives kilograms; the default
/// substitutes `W = 14515` into the constants exactly as printed, which is the
/// reading under which the paper's gains work. With `W` as a force
/// (`14515 * 9.81` N) the FTC loop reaches a singular `dF/du` (see README).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct UavParams {
    /// Air density rho (kg/m^3).
    pub rho: f64,
    /// "Weight" W as printed in Table 1 (see the note on its units).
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
    /// Clamp commanded thrust to [0, T_max] and load factor to [-n_max, n_max] at the actuator.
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
            saturate: false,
        }
    }
}

/// The coefficients `c_ij` of eq. (26).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uav {
    params: UavParams,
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
            c11: -0.5 * rho * g * s * cd0 / w,
            c12: -2.0 * k * g * w / (rho * s),
            c13: -g,
            c14: g / w,
            c21: -g,
            c22: g,
            c31: g,
        }
    }

    pub fn params(&self) -> &UavParams {
        &self.params
    }

    /// The input trimmed for level, unaccelerated flight at `x` with `sigma = 1`
    /// (SPEC section 4): `n = cos(gamma)`, `mu = 0`, `T` from `V' = 0`.
    pub fn trim(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let (v, gamma) = (x[0], x[1]);
        let n = gamma.cos();
        let thrust = -(self.c11 * v * v + self.c12 * n * n / (v * v) + self.c13 * gamma.sin()) / self.c14;
        Vector3::new(thrust, n, 0.0)
    }

    /// The commanded input as the actuators deliver it (before LOE), saturated when configured.
    pub fn actuate(&self, u: &Vector3<f64>) -> Vector3<f64> {
        if !self.params.saturate {
            return *u;
        }
        let n_max = self.params.n_max;
        Vector3::new(u[0].clamp(0.0, self.params.t_max), u[1].clamp(-n_max, n_max), u[2])
    }
}

impl Uav {
    /// Eq. (26) with the disturbance: `x' = f(x, sigma sat(u)) + w`, or why `x` is singular.
    pub fn rates(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        sigma: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> Result<Vector3<f64>, &'static str> {
        if let Some(reason) = self.singular_state(x) {
            return Err(reason);
        }
        Ok(self.f(x, &self.actuate(u), sigma) + w)
    }
}

impl NonAffinePlant for Uav {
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

    fn singular_state(&self, x: &Vector3<f64>) -> Option<&'static str> {
        if !x.iter().all(|v| v.is_finite()) {
            Some("plant state is not finite")
        } else if x[0] <= 1e-6 {
            Some("airspeed V reached zero")
        } else if x[1].cos() <= 1e-9 {
            Some("flight-path angle gamma reached +-90 deg (cos(gamma) = 0)")
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn finite_difference(
        f: impl Fn(&Vector3<f64>) -> Vector3<f64>,
        at: &Vector3<f64>,
    ) -> Matrix3<f64> {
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
            assert_eq!(f_u, uav.f(&x, &u, &s));
            assert_eq!(f_s, uav.f(&x, &u, &s));
            assert_close(&jac_u, &finite_difference(|u| uav.f(&x, u, &s), &u));
            assert_close(&jac_s, &finite_difference(|s| uav.f(&x, &u, s), &s));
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
