//! A reference governor (`gains.governor`, not in the paper): it bounds what the reference
//! models (eq. 5) are asked for to what the damaged aircraft can deliver, given the
//! estimated effectiveness sigma^ (eq. 9) and the command limits.
//!
//! The mission's commands `r = [r_V, r_gamma, r_chi]` become the governed commands
//! `r_gov` that the reference models follow (`docs/reference.md`). At the reference state
//! `(V_m, gamma_m, chi_m)` the plant reports its [`Envelope`]; then, in this order:
//!
//! - airspeed: `r_V` is capped at the fastest level flight the thrust margin holds and
//!   kept at or above [`AIRSPEED_FLOOR`] of the mission's; the step `r_V - V_m` is bounded
//!   so that `V_m' = a_V (r_V - V_m)` stays within the accelerations the thrust delivers;
//! - flight path: `r_gamma` is capped at the steepest sustained climb at the governed
//!   airspeed (thrust margin over drag; negative when only a descent holds the airspeed);
//! - heading: `chi_m' = r_chi - chi_m` is bounded by the largest turn rate, so that
//!   `r_chi` becomes `chi_m + clamp(r_chi - chi_m, -chi_dot_max, chi_dot_max)`.
//!
//! Where the mission is feasible every command passes through unchanged, bit for bit.

use nalgebra::Vector3;

use crate::reference::ReferenceState;

/// Fraction of the estimated delivered limits the governor plans with: the rest is left
/// to the feedback `K e^` of eq. (21) and to the estimate's error.
pub const MARGIN: f64 = 0.9;

/// Bandwidth (1/s) with which a bounded flight-path reference brings `gamma_m'` back within
/// its bounds.
pub const GAMMA_RATE_GAIN: f64 = 3.0;

/// The governed airspeed never goes below this fraction of the mission's `r_V`: below
/// it the governor trades flight path (a descent) for airspeed.
pub const AIRSPEED_FLOOR: f64 = 0.85;

/// What the aircraft can deliver at one state with the estimated effectiveness, the
/// limits scaled by [`MARGIN`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// Smallest and largest airspeed rate `V'` at the state (m/s^2): zero and full thrust.
    pub v_dot: [f64; 2],
    /// The fastest airspeed at which full thrust holds level flight (m/s).
    pub v_level: f64,
    /// The largest turn rate `|chi'|` (rad/s): the coordinated turn `g tan(mu) / V` at the
    /// steepest bank the delivered load factor and bank angle allow.
    pub chi_dot_max: f64,
}

/// A plant that can say what it can deliver, for the governor.
pub trait Deliverable {
    /// The envelope at the state `x = [V, gamma, chi]` with effectiveness `sigma`.
    fn envelope(&self, x: &Vector3<f64>, sigma: &Vector3<f64>) -> Envelope;

    /// The smallest and largest `gamma'` at `x` (rad/s) with the load factor that a turn at
    /// `chi_dot` leaves.
    fn gamma_dot(&self, x: &Vector3<f64>, sigma: &Vector3<f64>, chi_dot: f64) -> [f64; 2];

    /// The steepest flight-path angle at which the thrust margin holds the airspeed `v`
    /// steady (rad; negative when only a descent holds it).
    fn gamma_sustained(&self, v: f64, sigma: &Vector3<f64>) -> f64;
}

/// The governed commands `r_gov` for the mission's `r` at the reference state `s`, with the
/// estimated state `x_hat`, the effectiveness `sigma_hat`, the tracking gain `K` (eq. 21)
/// and the airspeed model's bandwidth `a_V`. The law asks for `x^' = x_m' - K e^`: each
/// reference rate is kept within what the envelope delivers, and tightened by `K e^` where
/// the error asks for more than that ([`rate_bounds`]).
pub fn govern<P: Deliverable>(
    plant: &P,
    gains: &GovernorGains,
    s: &ReferenceState,
    x_hat: &Vector3<f64>,
    sigma_hat: &Vector3<f64>,
    r: &Vector3<f64>,
) -> Vector3<f64> {
    let GovernorGains { k, a_v } = *gains;
    let x_m = Vector3::new(s[0], s[1], s[3]);
    let feedback = k.component_mul(&(x_hat - x_m));
    let e = plant.envelope(&x_m, sigma_hat);
    // Airspeed: V_m' = a_V (r_V - V_m). Where the thrust cannot hold r_V the reference
    // slows down no faster than the aircraft does at full thrust (not at idle).
    let thrust_short = r[0] > e.v_level;
    let v_target = if thrust_short { e.v_level.max(AIRSPEED_FLOOR * r[0]) } else { r[0] };
    let idle = if thrust_short { e.v_dot[1].min(0.0) } else { e.v_dot[0] };
    let [lo, hi] = rate_bounds([idle, e.v_dot[1]], feedback[0]);
    let v_gov = step_within(s[0], v_target, lo / a_v, hi / a_v);
    // Heading: chi_m' = r_chi - chi_m.
    let [lo, hi] = rate_bounds([-e.chi_dot_max, e.chi_dot_max], feedback[2]);
    let chi_gov = step_within(s[3], r[2], lo, hi);
    // Flight path: gamma_m'' = 9 (r_gamma - gamma_m) - 6 gamma_m'. r_gamma is bounded so that
    // gamma_m'' <= GAMMA_RATE_GAIN (hi - gamma_m'), hi the largest gamma_m' within what the
    // load factor left by the turn delivers (likewise below).
    let sustained = plant.gamma_sustained(v_target, sigma_hat);
    let [lo, hi] = rate_bounds(plant.gamma_dot(&x_m, sigma_hat, chi_gov - s[3]), feedback[1]);
    let r_at = |rate: f64| s[1] + (6.0 * s[2] + GAMMA_RATE_GAIN * (rate - s[2])) / 9.0;
    let gamma_gov = step_within(s[1], r[1].min(sustained), r_at(lo) - s[1], r_at(hi) - s[1]);
    Vector3::new(v_gov, gamma_gov, chi_gov)
}

/// The bounds on a reference rate `x_m'` for the deliverable rates `[lo, hi]` of `x` and
/// the feedback `K e^`: the law asks for `x^' = x_m' - K e^`, so a positive `K e^` (the
/// aircraft ahead of the reference) raises the lower bound to `lo + K e^` and a negative one
/// lowers the upper bound; the bounds never widen past `[lo, hi]`, so that the reference
/// itself stays flyable, and they meet at the tighter one when `|K e^|` exceeds the span.
pub fn rate_bounds([lo, hi]: [f64; 2], feedback: f64) -> [f64; 2] {
    let lower = lo + feedback.max(0.0);
    let upper = hi + feedback.min(0.0);
    [lower.min(hi), upper.max(lo)]
}

/// The gains the governor plans with: the law's tracking gain `K` (eq. 21) and the
/// airspeed model's bandwidth `a_V`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GovernorGains {
    /// The diagonal of `K` (eq. 21).
    pub k: Vector3<f64>,
    /// The airspeed reference model's bandwidth `a_V` (1/s).
    pub a_v: f64,
}

/// `target` if the step `target - from` lies in `[lo, hi]` (the very same bits), else
/// `from` plus the step clamped to it (no panic on a NaN bound: the step is kept).
fn step_within(from: f64, target: f64, lo: f64, hi: f64) -> f64 {
    let step = target - from;
    if step > hi {
        from + hi
    } else if step < lo {
        from + lo
    } else {
        target
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uav::{Uav, UavParams};

    #[test]
    fn a_step_inside_its_bounds_keeps_its_bits() {
        let target = 0.1 + 0.2;
        assert_eq!(step_within(0.7, target, -1.0, 1.0).to_bits(), target.to_bits());
        assert_eq!(step_within(0.0, 5.0, -1.0, 2.0), 2.0);
        assert_eq!(step_within(0.0, -5.0, -1.0, 2.0), -1.0);
        assert_eq!(step_within(0.0, 5.0, f64::NAN, f64::NAN), 5.0);
    }

    #[test]
    fn feedback_only_tightens_the_rate_bounds() {
        assert_eq!(rate_bounds([-1.0, 2.0], 0.0), [-1.0, 2.0]);
        assert_eq!(rate_bounds([-1.0, 2.0], 0.5), [-0.5, 2.0]);
        assert_eq!(rate_bounds([-1.0, 2.0], -0.5), [-1.0, 1.5]);
        // |K e^| beyond the span: both bounds at the tighter end.
        assert_eq!(rate_bounds([-1.0, 2.0], 5.0), [2.0, 2.0]);
        assert_eq!(rate_bounds([-1.0, 2.0], -5.0), [-1.0, -1.0]);
    }

    #[test]
    fn envelope_of_the_healthy_and_the_damaged_aircraft() {
        let uav = Uav::new(UavParams::default());
        let x = Vector3::new(300.0, 0.0, 0.0);
        let healthy = uav.envelope(&x, &Vector3::repeat(1.0));
        // Load 0.9 * 7 = 6.3 holds the path up to tan(mu) = sqrt(6.3^2 - 1).
        assert!((healthy.chi_dot_max - 9.81 * (6.3f64 * 6.3 - 1.0).sqrt() / 300.0).abs() < 1e-12);
        // Full thrust 0.9 T_max against the parasite drag 40,975 N at 300 m/s: about 473 m/s.
        assert!((healthy.v_level - 473.0).abs() < 2.0, "{}", healthy.v_level);
        assert!(healthy.v_dot[0] < -25.0 && healthy.v_dot[1] > 40.0, "{:?}", healthy.v_dot);
        // sigma_mu = 0.25: bank 0.9 * 0.25 * 160 = 36 deg limits the turn.
        let damaged = uav.envelope(&x, &Vector3::new(0.2, 0.5, 0.25));
        assert!((damaged.chi_dot_max - 9.81 * 36f64.to_radians().tan() / 300.0).abs() < 1e-12);
        // Thrust 0.9 * 0.2 T_max holds level flight only below about 223 m/s, so holding
        // 255 m/s takes a descent.
        assert!(damaged.v_level < 225.0 && damaged.v_level > 200.0, "{}", damaged.v_level);
        assert!(uav.gamma_sustained(255.0, &Vector3::new(0.2, 0.5, 0.25)) < -0.1);
        assert!(uav.gamma_sustained(300.0, &Vector3::repeat(1.0)) > 0.5);
        // A turn at the bank limit leaves no vertical load for a descent, nor any for a climb
        // once it takes the whole load factor.
        let [lo, hi] = uav.gamma_dot(&x, &Vector3::new(1.0, 0.5, 0.25), damaged.chi_dot_max);
        assert!(lo.abs() < 1e-12 && hi > 0.0, "{lo} {hi}");
    }

    #[test]
    fn a_feasible_mission_passes_unchanged() {
        let uav = Uav::new(UavParams::default());
        let gains = GovernorGains { k: Vector3::repeat(1.0), a_v: 1.0 };
        let s = ReferenceState::new(300.0, 0.01, 0.002, 0.3);
        let r = Vector3::new(300.0, 0.02, 0.45);
        let x_hat = Vector3::new(300.01, 0.0101, 0.2999);
        assert_eq!(govern(&uav, &gains, &s, &x_hat, &Vector3::repeat(1.0), &r), r);
        // With sigma_mu = 0.25 the heading step of 0.15 rad/s is cut to the turn rate.
        let governed = govern(&uav, &gains, &s, &x_hat, &Vector3::new(1.0, 1.0, 0.25), &r);
        assert!(governed[2] < 0.3 + 0.03 && governed[2] > 0.3, "{governed}");
        assert_eq!(governed[0], 300.0);
    }
}
