//! Design parameters of the auxiliary system and the reconfigurable controller (Section 4).

use serde::{Deserialize, Serialize};

use crate::fdi::FdiRule;

/// Every gain of eq. (8)-(11), (19)-(21) and Remark 1, with the paper's values as default.
/// Matrices `A`, `K` and `P` are diagonal and given by their diagonals.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct Gains {
    /// Adaptation gain gamma1 of the LOE estimate, eq. (9).
    pub gamma1: f64,
    /// Growth rate G of the sliding gain m, eq. (11).
    #[serde(rename = "G")]
    pub g: f64,
    /// delta0 of Remark 1 (smoothing of the sliding term).
    pub delta0: f64,
    /// delta1 of Remark 1 (the paper leaves it open; 0 by default).
    pub delta1: f64,
    /// Bandwidth zeta of the input filter, eq. (19).
    pub zeta: f64,
    /// Diagonal of the Hurwitz matrix A of the auxiliary system, eq. (8).
    #[serde(rename = "A")]
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub a: [f64; 3],
    /// Diagonal of the tracking gain K, eq. (21); the estimated error obeys e^' = -K e^.
    #[serde(rename = "K")]
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub k: [f64; 3],
    /// Diagonal of P = P^T > 0 in eq. (9)-(10).
    #[serde(rename = "P")]
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub p: [f64; 3],
    /// Bandwidth a_V of the airspeed reference model (1/s).
    #[serde(rename = "a_V")]
    pub a_v: f64,
    /// Initial sliding gain m(0) > 0, eq. (11).
    pub m0: f64,
    /// Upper bound on the sliding gain m (not in the paper; null = unbounded).
    pub m_max: Option<f64>,
    /// Lower projection bounds of sigma^, eq. (9).
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub sigma_min: [f64; 3],
    /// Upper projection bounds of sigma^, eq. (9).
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub sigma_max: [f64; 3],
    /// Initial LOE estimate sigma^(0).
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub sigma_hat0: [f64; 3],
    /// Limit the command to the plant's T in [0, T_max], |n| <= n_max, |mu| <= mu_max, with
    /// the input filter (eq. 19) and the auxiliary system fed the limited command (not in
    /// the paper; false = the paper's unlimited law).
    pub command_limits: bool,
    /// In a communication step of the sampled loop, extrapolate the held measurement with
    /// the model, `x(t) = x_k + (t - t_k) f(x_k, u_k, sigma^_k)`, instead of holding it, so
    /// that x~ does not ramp with the plant's motion over the step; an output read before the
    /// new measurement is set (a Jacobi master) takes the law at that extrapolation (not in
    /// the paper; no effect in continuous mode).
    pub predict_measurement: bool,
    /// Scale the regressor `g1 = df/dsigma = H diag(u)` of eq. (9) by the filtered command
    /// `u_n` (eq. 19) instead of `u`, so that measurement noise, to which `u` reacts at once,
    /// does not bias sigma^ (not in the paper).
    pub filtered_regressor: bool,
    /// The fault detection and isolation rule on sigma^ (docs/designs.md, Fault detection
    /// and isolation); it only flags,
    /// the loop does not depend on it.
    pub fdi: FdiRule,
    /// Bound the reference models' commands to what the aircraft delivers with the
    /// estimated effectiveness and the command limits (docs/designs.md, The reference
    /// governor; not in the paper): signals `r_gov_*`, metrics `mission_error`.
    pub governor: bool,
}

impl Default for Gains {
    /// Section 4 of the paper; the open bounds as fixed in `docs/model.md` section 3.
    fn default() -> Self {
        Self {
            gamma1: 2.0,
            g: 1000.0,
            delta0: 5.0,
            delta1: 0.0,
            zeta: 50.0,
            a: [-2.0; 3],
            k: [1.0; 3],
            p: [0.3, 1800.0, 2000.0],
            a_v: 1.0,
            m0: 0.15,
            m_max: None,
            sigma_min: [0.2; 3],
            sigma_max: [1.2; 3],
            sigma_hat0: [1.0; 3],
            command_limits: false,
            predict_measurement: false,
            filtered_regressor: false,
            fdi: FdiRule::default(),
            governor: false,
        }
    }
}
