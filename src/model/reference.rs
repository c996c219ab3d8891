//! Reference models of Section 4 (eq. 5: `x_m' = Am x_m + Bm r`).
//!
//! - airspeed: `V_m' = -a_V (V_m - r_V)` (the paper only says V is held at 300 m/s);
//! - flight-path angle: `g_m'' = -9 g_m - 6 g_m' + 9 r_gamma` (states `g_m`, `g_m'`);
//! - heading: `chi_m' = -chi_m + r_chi`.

use nalgebra::{Vector3, Vector4};

use crate::plant::LoopScalar;

/// State `[V_m, gamma_m, gamma_m', chi_m]` of the three reference models (over `f64`, or
/// dual numbers for the Jacobians).
pub type ReferenceState<D = f64> = Vector4<D>;

/// The three reference models (eq. 5), with the airspeed model's bandwidth `a_V`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceModel {
    a_v: f64,
}

impl ReferenceModel {
    /// The models with the airspeed bandwidth `a_v` (1/s; `gains.a_V`).
    pub fn new(a_v: f64) -> Self {
        Self { a_v }
    }

    /// The state that starts at `x(0)` with `gamma_m' = 0`.
    pub fn initial(x0: &Vector3<f64>) -> ReferenceState {
        Vector4::new(x0[0], x0[1], 0.0, x0[2])
    }

    /// The model output `x_m = [V_m, gamma_m, chi_m]`.
    pub fn output<D: LoopScalar>(s: &ReferenceState<D>) -> Vector3<D> {
        Vector3::new(s[0], s[1], s[3])
    }

    /// The state derivative for the reference `r = [r_V, r_gamma, r_chi]`.
    pub fn rates<D: LoopScalar>(&self, s: &ReferenceState<D>, r: &Vector3<D>) -> ReferenceState<D> {
        Vector4::new((s[0] - r[0]) * -self.a_v, s[2], s[1] * -9.0 - s[2] * 6.0 + r[1] * 9.0, -s[3] + r[2])
    }

    /// `x_m' = Am x_m + Bm r`, the feed-forward term of eq. (21), from the state rates.
    pub fn output_rate<D: LoopScalar>(rates: &ReferenceState<D>) -> Vector3<D> {
        Vector3::new(rates[0], rates[1], rates[3])
    }
}
