//! A quadrotor's translational dynamics, the drone case of the paper's class (eq. 1-4):
//! states the velocity `x = (v_x, v_y, v_z)` in the world frame (z up), actuators the
//! collective thrust `T` and the roll and pitch commands `phi`, `theta`, yaw held at 0,
//! linear drag. With the applied input `sigma u` (eq. 2: a damaged propeller delivers
//! `sigma_T T`, a degraded attitude loop tilts by `sigma_phi phi`) and the thrust axis
//! `b3 = (sin theta cos phi, -sin phi, cos theta cos phi)` of the Z-Y-X rotation with yaw 0:
//!
//! ```text
//! v' = (sigma_T T / m) b3(sigma_phi phi, sigma_theta theta) - g e3 - (k / m) v
//! ```
//! The parameters default to the Crazyflie 2.0 nano quadrotor as identified by Förster
//! (2015), see `docs/plants.md`.

use nalgebra::Vector3;
use num_dual::DualNum;
use serde::{Deserialize, Serialize};

use crate::channels::{ChannelInfo, PlantChannels};
use crate::plant::{first_out_of_range, BuiltInPlant, NonAffinePlant, Plant};

/// The vehicle's constants and limits (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct QuadrotorParams {
    /// Mass m (kg).
    pub mass: f64,
    /// Gravity g (m/s^2).
    pub g: f64,
    /// Linear drag coefficient in x and y (kg/s): drag force `-k_xy v`.
    pub k_xy: f64,
    /// Linear drag coefficient in z (kg/s).
    pub k_z: f64,
    /// Largest collective thrust T_max (N).
    #[serde(rename = "T_max")]
    pub t_max: f64,
    /// Largest roll and pitch command (rad).
    pub tilt_max: f64,
    /// Clamp the commanded thrust to [0, T_max] and the tilt commands to [-tilt_max,
    /// tilt_max] at the actuator.
    pub saturate: bool,
}

/// Förster's drag matrix `K_aero` (kg/rad) times the sum of the four rotor speeds at hover
/// (rad/s): the drag force is `K_aero (sum omega_i) v`.
const HOVER_ROTOR_SPEED_SUM: f64 = 6064.0;

impl Default for QuadrotorParams {
    /// The Crazyflie 2.0 (`docs/plants.md`): 27 g, Förster's drag at hover, thrust-to-weight
    /// 2.25, tilt commands up to 30 deg.
    fn default() -> Self {
        let (mass, g) = (0.027, 9.81);
        Self {
            mass,
            g,
            k_xy: 9.1785e-7 * HOVER_ROTOR_SPEED_SUM,
            k_z: 10.311e-7 * HOVER_ROTOR_SPEED_SUM,
            t_max: 2.25 * mass * g,
            tilt_max: 30f64.to_radians(),
            saturate: false,
        }
    }
}

/// The quadrotor of [`QuadrotorParams`] as a plant of the class.
#[derive(Debug, Clone, PartialEq)]
pub struct Quadrotor {
    params: QuadrotorParams,
}

const CHANNELS: PlantChannels = PlantChannels::new(
    "quadrotor",
    [
        ChannelInfo::new("v_x", "m/s", "v_x", "Velocity along x"),
        ChannelInfo::new("v_y", "m/s", "v_y", "Velocity along y"),
        ChannelInfo::new("v_z", "m/s", "v_z", "Climb rate"),
    ],
    [
        ChannelInfo::new("T", "N", "T", "Collective thrust"),
        ChannelInfo::new("phi", "rad", "φ", "Roll command"),
        ChannelInfo::new("theta", "rad", "θ", "Pitch command"),
    ],
);

impl NonAffinePlant for Quadrotor {
    fn rhs<D: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &Vector3<D>,
        u: &Vector3<D>,
        sigma: &Vector3<D>,
    ) -> Vector3<D> {
        let QuadrotorParams { mass, g, k_xy, k_z, .. } = self.params;
        let specific = sigma[0] * u[0] / mass;
        let (sin_phi, cos_phi) = (sigma[1] * u[1]).sin_cos();
        let (sin_theta, cos_theta) = (sigma[2] * u[2]).sin_cos();
        Vector3::new(
            specific * sin_theta * cos_phi - x[0] * (k_xy / mass),
            -specific * sin_phi - x[1] * (k_xy / mass),
            specific * cos_theta * cos_phi - x[2] * (k_z / mass) - g,
        )
    }

    fn singular_state(&self, x: &Vector3<f64>) -> Option<&'static str> {
        (!x.iter().all(|v| v.is_finite())).then_some("plant state is not finite")
    }

    /// T in [0, T_max], |phi|, |theta| <= tilt_max.
    fn limit(&self, u: &Vector3<f64>) -> Vector3<f64> {
        let QuadrotorParams { t_max, tilt_max, .. } = self.params;
        Vector3::new(u[0].clamp(0.0, t_max), u[1].clamp(-tilt_max, tilt_max), u[2].clamp(-tilt_max, tilt_max))
    }
}

impl BuiltInPlant for Quadrotor {
    type Params = QuadrotorParams;
    const CHANNELS: &'static PlantChannels = &CHANNELS;

    fn new(params: QuadrotorParams) -> Self {
        Self { params }
    }

    fn invalid(p: &QuadrotorParams) -> Option<(&'static str, String)> {
        let positive = [("mass", p.mass), ("g", p.g), ("T_max", p.t_max), ("tilt_max", p.tilt_max)];
        let non_negative = [("k_xy", p.k_xy), ("k_z", p.k_z)];
        if let Some(bad) = first_out_of_range(&positive, &non_negative) {
            return Some(bad);
        }
        if p.tilt_max >= std::f64::consts::FRAC_PI_2 {
            return Some((
                "tilt_max",
                format!("must be below pi/2 rad (the thrust would point sideways); got {}", p.tilt_max),
            ));
        }
        (p.t_max <= p.mass * p.g)
            .then(|| ("T_max", format!("must exceed the weight m g = {} N to hover; got {}", p.mass * p.g, p.t_max)))
    }
}

impl Plant for Quadrotor {
    fn channels(&self) -> &'static PlantChannels {
        &CHANNELS
    }

    /// The thrust vector that holds the velocity `x` steady against gravity and drag:
    /// `F = m g e3 + k v`, `T = |F|`, `phi = -asin(F_y / T)`, `theta = atan2(F_x, F_z)`.
    fn trim(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let QuadrotorParams { mass, g, k_xy, k_z, .. } = self.params;
        let force = Vector3::new(k_xy * x[0], k_xy * x[1], mass * g + k_z * x[2]);
        let thrust = force.norm();
        Vector3::new(thrust, -(force[1] / thrust).asin(), force[0].atan2(force[2]))
    }

    fn saturates(&self) -> bool {
        self.params.saturate
    }

    fn at_limit(&self, u: &Vector3<f64>) -> [bool; 3] {
        let QuadrotorParams { t_max, tilt_max, .. } = self.params;
        [u[0] <= 0.0 || u[0] >= t_max, u[1].abs() >= tilt_max, u[2].abs() >= tilt_max]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::ad;

    #[test]
    fn trim_is_an_equilibrium_and_the_jacobian_is_invertible_at_hover() {
        let quad = Quadrotor::new(QuadrotorParams::default());
        for x in [Vector3::zeros(), Vector3::new(2.0, -0.5, 1.0)] {
            let u = quad.trim(&x);
            let rates = quad.f(&x, &u, &Vector3::repeat(1.0));
            assert!(rates.norm() < 1e-12, "trim at {x} gives {rates}");
        }
        let u = quad.trim(&Vector3::zeros());
        assert!((u[0] - 0.027 * 9.81).abs() < 1e-15 && u[1] == 0.0 && u[2] == 0.0);
        let (_, fd) = ad::f_and_jacobian(&quad, &Vector3::zeros(), &u, &Vector3::repeat(1.0), ad::Wrt::Input);
        // dv_z/dT = 1/m, dv_y/dphi = -g, dv_x/dtheta = g.
        assert!((fd[(2, 0)] - 1.0 / 0.027).abs() < 1e-9 && (fd[(1, 1)] + 9.81).abs() < 1e-12);
        assert!((fd[(0, 2)] - 9.81).abs() < 1e-12 && fd.determinant().abs() > 1.0);
    }
}
