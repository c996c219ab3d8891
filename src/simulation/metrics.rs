//! Tracking and estimation metrics, accumulated at every integration (or communication) step.
//!
//! Every integral is time-weighted (trapezoidal between consecutive samples), so the
//! figures hold for variable steps: RMS is `sqrt(int e^2 dt / T)`, not a mean over samples.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::channels::Actuator;
pub use crate::channels::{PerActuator, PerState};

/// `|sigma^ - sigma|` below which an LOE estimate counts as converged.
pub const CONVERGENCE_TOLERANCE: f64 = 0.02;

/// How long sigma^ took to settle after a change of the true sigma.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Convergence {
    /// Last time the true LOE factor held its old value (s).
    pub fault_at: f64,
    /// First time after which |sigma^ - sigma| stayed below the tolerance until the next change (s); null if never.
    pub converged_at: Option<f64>,
    /// `converged_at - fault_at` (s).
    pub time_to_converge: Option<f64>,
}

/// The metrics of a run, over e = x - x_m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Metrics {
    /// `sqrt(int e^2 dt / T)` over the run (trapezoidal).
    pub rms_error: PerState<f64>,
    /// `max |e|` over the run, per state.
    pub max_abs_error: PerState<f64>,
    /// Integral of |e| over time (trapezoidal).
    pub iae: PerState<f64>,
    /// The estimate `sigma^` at the end of the run (eq. 9), per actuator.
    pub sigma_hat_final: PerActuator<f64>,
    /// Convergence of sigma^ after each change of the true sigma (tolerance 0.02).
    #[cfg_attr(feature = "openapi", schema(value_type = PerActuator<Vec<Convergence>>))]
    pub sigma_convergence: PerActuator<Vec<Convergence>>,
    /// Per actuator, the fraction of the run its command sat at (or beyond) a limit:
    /// T at 0 or T_max, |n| at n_max, |mu| at mu_max.
    #[cfg_attr(feature = "openapi", schema(value_type = PerActuator<f64>))]
    pub saturation: PerActuator<f64>,
    /// Recovery of the tracking after each fault onset (any sigma starting to change):
    /// when |e| was back within the band (1 m/s in V, 0.05 deg in gamma, 0.1 deg in chi)
    /// on every channel for good.
    pub recovery: Vec<Recovery>,
    /// Fault detection and isolation (the rule of `gains.fdi`): each fault onset, whether and when
    /// its flag was raised, and the flags raised on healthy actuators.
    #[serde(default)]
    pub fdi: Fdi,
    /// With `gains.governor`: how far the flight departs from the mission, `x` against the
    /// reference models' response to the mission's commands (the tracking metrics above
    /// are against the governed reference).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mission_error: Option<MissionError>,
}

/// The three tracking metrics of [`Metrics`] over e = x - x_m, each one value per state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TrackingMetric {
    /// `rms_error`: `sqrt(int e^2 dt / T)`.
    Rms,
    /// `max_abs_error`: max |e|.
    MaxAbs,
    /// `iae`: int |e| dt.
    Iae,
}

impl TrackingMetric {
    /// Every tracking metric, in the order of [`Metrics`]' fields.
    pub const ALL: [Self; 3] = [Self::Rms, Self::MaxAbs, Self::Iae];

    /// The field of [`Metrics`] (and prefix of the campaign CSV's columns).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Rms => "rms_error",
            Self::MaxAbs => "max_abs_error",
            Self::Iae => "iae",
        }
    }

    /// The metric of `metrics`, per state.
    pub fn of(self, metrics: &Metrics) -> PerState<f64> {
        match self {
            Self::Rms => metrics.rms_error,
            Self::MaxAbs => metrics.max_abs_error,
            Self::Iae => metrics.iae,
        }
    }
}

/// The price of the governed reference: RMS over the run of `x - x_m` with `x_m` the
/// reference models' response to the mission's commands, and what is still missing at the end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct MissionError {
    /// RMS of `V - V_m` (m/s).
    #[serde(rename = "V")]
    pub v: f64,
    /// RMS of `gamma - gamma_m` (rad).
    pub gamma: f64,
    /// RMS of `chi - chi_m` (rad).
    pub chi: f64,
    /// `x_m - x` at the end of the run: the final deficit (heading deficit in `chi`).
    #[serde(rename = "final")]
    pub at_end: PerState<f64>,
}

/// The time-weighted RMS of an error signal (trapezoidal), and its last value.
#[derive(Debug, Clone, Copy, Default)]
pub struct RmsAccumulator {
    start: Option<f64>,
    ise: Vector3<f64>,
    last: Option<(f64, Vector3<f64>)>,
}

impl RmsAccumulator {
    /// The error at time `t` (s), in time order.
    pub fn push(&mut self, t: f64, error: &Vector3<f64>) {
        self.start.get_or_insert(t);
        if let Some((last_t, last)) = self.last {
            self.ise += (last.component_mul(&last) + error.component_mul(error)) * (0.5 * (t - last_t));
        }
        self.last = Some((t, *error));
    }

    /// The price of the mission's reference `x - x_m` pushed at every step.
    pub fn mission_error(&self) -> MissionError {
        let (start, (end, last)) = (self.start.unwrap_or(0.0), self.last.unwrap_or((0.0, Vector3::zeros())));
        let rms = if end > start { (self.ise / (end - start)).map(f64::sqrt) } else { last.abs() };
        MissionError { v: rms[0], gamma: rms[1], chi: rms[2], at_end: (-last).into() }
    }
}

/// The score of the fault flags against the true LOE factors: an actuator counts as
/// faulty while its true loss of effectiveness `1 - sigma` is at or above the rule's
/// threshold.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Fdi {
    /// Flags raised on an actuator while it was healthy.
    pub false_alarms: FalseAlarms,
    /// One entry per fault onset (an actuator turning faulty), in time order.
    pub detections: Vec<Detection>,
}

/// Flags raised on healthy actuators: how many, and how long they stayed up in total
/// (until they were lowered, or their actuator turned faulty).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FalseAlarms {
    /// Flags raised.
    pub count: u32,
    /// Total time (s).
    pub time: f64,
    /// Of `count`, the flags raised while another actuator was faulty (a wrong isolation
    /// rather than an alarm on a healthy aircraft).
    #[serde(default)]
    pub wrong_actuator: u32,
}

/// The detection of one fault onset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Detection {
    /// `"T"`, `"n"` or `"mu"`.
    pub actuator: String,
    /// Last time the actuator was healthy before it turned faulty (s).
    pub fault_at: f64,
    /// First time its flag was up while it was faulty (s); null if never.
    #[cfg_attr(feature = "openapi", schema(required = true))]
    pub detected_at: Option<f64>,
    /// `detected_at - fault_at` (s).
    #[cfg_attr(feature = "openapi", schema(required = true))]
    pub detection_time: Option<f64>,
    /// Detected, with no healthy actuator's flag up at that time.
    pub isolated: bool,
}

/// Scores the flags at every step, holding each step's flags until the next.
#[derive(Debug, Clone, Default)]
struct FdiTracker {
    threshold: f64,
    /// Time, faulty actuators and flags of the last push.
    last: Option<(f64, [bool; 3], [bool; 3])>,
    /// Per actuator: the index of its open detection while faulty.
    open: [Option<usize>; 3],
    /// Per actuator: a false alarm is up.
    alarm: [bool; 3],
    fdi: Fdi,
}

impl FdiTracker {
    fn push(&mut self, t: f64, sigma: &Vector3<f64>, flags: [bool; 3]) {
        let th = self.threshold;
        let faulty = [1.0 - sigma[0] >= th, 1.0 - sigma[1] >= th, 1.0 - sigma[2] >= th];
        let (last_t, was_faulty, was_raised) = self.last.unwrap_or((t, [false; 3], [false; 3]));
        for i in 0..3 {
            if self.alarm[i] {
                self.fdi.false_alarms.time += t - last_t;
            }
            if faulty[i] && !was_faulty[i] {
                self.open[i] = Some(self.fdi.detections.len());
                let actuator = Actuator::ALL[i].name().to_owned();
                let fault_at = if self.last.is_some() { last_t } else { t };
                self.fdi.detections.push(Detection {
                    actuator,
                    fault_at,
                    detected_at: None,
                    detection_time: None,
                    isolated: false,
                });
            } else if !faulty[i] {
                self.open[i] = None;
            }
            if faulty[i] || !flags[i] {
                self.alarm[i] = false;
            } else if !was_raised[i] {
                self.alarm[i] = true;
                self.fdi.false_alarms.count += 1;
                if faulty.contains(&true) {
                    self.fdi.false_alarms.wrong_actuator += 1;
                }
            }
        }
        for (i, &flag) in flags.iter().enumerate() {
            if let Some(d) = self.open[i].map(|k| &mut self.fdi.detections[k]) {
                if flag && d.detected_at.is_none() {
                    d.detected_at = Some(t);
                    d.detection_time = Some(t - d.fault_at);
                    d.isolated = (0..3).all(|j| faulty[j] || !flags[j]);
                }
            }
        }
        self.last = Some((t, faulty, flags));
    }
}

/// The band |e| must return to for a run to count as recovered after a fault:
/// 1 m/s in V, 0.05 deg in gamma, 0.1 deg in chi.
pub const RECOVERY_BAND: [f64; 3] = [1.0, 0.05 * std::f64::consts::PI / 180.0, 0.1 * std::f64::consts::PI / 180.0];

/// How long the tracking took to return to the recovery band (|e| within 1 m/s, 0.05 deg
/// and 0.1 deg on the three tracked states: `RECOVERY_BAND`) after a fault onset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Recovery {
    /// Last time every true LOE factor held its old value (s).
    pub fault_at: f64,
    /// First time after which |e| stayed within the band on every channel until the next
    /// onset or the end (s); null if it never did.
    pub recovered_at: Option<f64>,
    /// `recovered_at - fault_at` (s).
    pub time_to_recover: Option<f64>,
}

/// Fraction of time each command sat at a limit, holding each sample's flags until the next.
#[derive(Debug, Clone, Default)]
struct SaturationAccumulator {
    last: Option<(f64, [bool; 3])>,
    start: Option<f64>,
    at_limit: Vector3<f64>,
}

impl SaturationAccumulator {
    fn push(&mut self, t: f64, at_limit: [bool; 3]) {
        if let Some((last_t, last)) = self.last {
            let dt = t - last_t;
            for (i, sat) in last.iter().enumerate() {
                if *sat {
                    self.at_limit[i] += dt;
                }
            }
        }
        self.start.get_or_insert(t);
        self.last = Some((t, at_limit));
    }

    fn finish(&self) -> PerActuator<f64> {
        let span = match (self.start, self.last) {
            (Some(start), Some((end, _))) if end > start => end - start,
            _ => return PerActuator::default(),
        };
        (self.at_limit / span).into()
    }
}

/// Fault onsets (any sigma starting to change) and the return of |e| to the band after each.
#[derive(Debug, Clone, Default)]
struct RecoveryTracker {
    last_sigma: Option<Vector3<f64>>,
    windows: OnsetWindows,
}

impl RecoveryTracker {
    fn push(&mut self, t: f64, error: &Vector3<f64>, sigma: &Vector3<f64>) {
        let changed = self.last_sigma.is_some_and(|last| (sigma - last).abs().max() > 1e-12);
        self.windows.push(t, changed, (0..3).all(|i| error[i].abs() <= RECOVERY_BAND[i]));
        self.last_sigma = Some(*sigma);
    }

    fn finish(self) -> Vec<Recovery> {
        let window = |(fault_at, recovered_at): (f64, Option<f64>)| Recovery {
            fault_at,
            recovered_at,
            time_to_recover: recovered_at.map(|r| r - fault_at),
        };
        self.windows.finish().into_iter().map(window).collect()
    }
}

/// Windows that open when the true LOE factors start to change (at the last time they held
/// their old value) and record from when a condition held for good, until the next onset
/// or the end: `(onset, held since)`.
#[derive(Debug, Clone, Default)]
struct OnsetWindows {
    last_t: Option<f64>,
    changing: bool,
    open: Option<(f64, Option<f64>)>,
    done: Vec<(f64, Option<f64>)>,
}

impl OnsetWindows {
    /// `changed`: whether sigma differs from the last push; `good`: the condition now.
    fn push(&mut self, t: f64, changed: bool, good: bool) {
        if let Some(last_t) = self.last_t {
            if changed && !self.changing {
                self.close();
                self.open = Some((last_t, None));
            }
            self.changing = changed;
        }
        if let Some((_, good_since)) = &mut self.open {
            if good {
                good_since.get_or_insert(t);
            } else {
                *good_since = None;
            }
        }
        self.last_t = Some(t);
    }

    fn close(&mut self) {
        if let Some(window) = self.open.take() {
            self.done.push(window);
        }
    }

    fn finish(mut self) -> Vec<(f64, Option<f64>)> {
        self.close();
        self.done
    }
}

#[derive(Debug, Clone, Default)]
struct ConvergenceTracker {
    last_sigma: Option<f64>,
    windows: OnsetWindows,
}

impl ConvergenceTracker {
    fn push(&mut self, t: f64, sigma: f64, sigma_hat: f64) {
        let changed = self.last_sigma.is_some_and(|last| (sigma - last).abs() > 1e-12);
        self.windows.push(t, changed, (sigma_hat - sigma).abs() < CONVERGENCE_TOLERANCE);
        self.last_sigma = Some(sigma);
    }

    fn finish(self) -> Vec<Convergence> {
        let window = |(fault_at, converged_at): (f64, Option<f64>)| Convergence {
            fault_at,
            converged_at,
            time_to_converge: converged_at.map(|c| c - fault_at),
        };
        self.windows.finish().into_iter().map(window).collect()
    }
}

/// Streaming accumulator: push every step, then [`MetricsAccumulator::finish`].
#[derive(Debug, Clone, Default)]
pub struct MetricsAccumulator {
    start: Option<f64>,
    /// Integral of e^2 over time (trapezoidal).
    ise: Vector3<f64>,
    max_abs: Vector3<f64>,
    iae: Vector3<f64>,
    last: Option<(f64, Vector3<f64>)>,
    sigma_hat: Vector3<f64>,
    trackers: [ConvergenceTracker; 3],
    saturation: SaturationAccumulator,
    recovery: RecoveryTracker,
    fdi: FdiTracker,
    mission: Option<RmsAccumulator>,
}

impl MetricsAccumulator {
    /// An accumulator that scores the fault flags against `fdi_threshold`
    /// ([`crate::fdi::FdiRule::threshold`]).
    pub fn new(fdi_threshold: f64) -> Self {
        Self { fdi: FdiTracker { threshold: fdi_threshold, ..FdiTracker::default() }, ..Self::default() }
    }

    /// The tracking error `e = x - x_m`, the true LOE factors and their estimates at time
    /// `t` (s), in time order.
    pub fn push(&mut self, t: f64, error: &Vector3<f64>, sigma: &Vector3<f64>, sigma_hat: &Vector3<f64>) {
        let abs = error.abs();
        self.max_abs = self.max_abs.sup(&abs);
        self.start.get_or_insert(t);
        if let Some((last_t, last_abs)) = self.last {
            let half_dt = 0.5 * (t - last_t);
            self.iae += (last_abs + abs) * half_dt;
            self.ise += (last_abs.component_mul(&last_abs) + abs.component_mul(&abs)) * half_dt;
        }
        self.last = Some((t, abs));
        self.sigma_hat = *sigma_hat;
        for (i, tracker) in self.trackers.iter_mut().enumerate() {
            tracker.push(t, sigma[i], sigma_hat[i]);
        }
        self.recovery.push(t, error, sigma);
    }

    /// Which commands sit at a limit at time `t` (held until the next push).
    pub fn push_limits(&mut self, t: f64, at_limit: [bool; 3]) {
        self.saturation.push(t, at_limit);
    }

    /// The fault flags at time `t` beside the true LOE factors `sigma` (held until the next push).
    pub fn push_flags(&mut self, t: f64, sigma: &Vector3<f64>, flags: [bool; 3]) {
        self.fdi.push(t, sigma, flags);
    }

    /// The flight against the mission's reference response at `t` (with the governor).
    pub fn push_mission(&mut self, t: f64, error: &Vector3<f64>) {
        self.mission.get_or_insert_with(RmsAccumulator::default).push(t, error);
    }

    /// The metrics of everything pushed.
    pub fn finish(self) -> Metrics {
        let span = match (self.start, self.last) {
            (Some(start), Some((end, _))) => end - start,
            _ => 0.0,
        };
        // A run of a single sample has no duration: its RMS is that sample's |e|.
        let rms = if span > 0.0 {
            (self.ise / span).map(f64::sqrt)
        } else {
            self.last.map_or(Vector3::zeros(), |(_, abs)| abs)
        };
        Metrics {
            rms_error: rms.into(),
            max_abs_error: self.max_abs.into(),
            iae: self.iae.into(),
            sigma_hat_final: self.sigma_hat.into(),
            sigma_convergence: self.trackers.map(ConvergenceTracker::finish).into(),
            saturation: self.saturation.finish(),
            recovery: self.recovery.finish(),
            fdi: self.fdi.fdi,
            mission_error: self.mission.as_ref().map(RmsAccumulator::mission_error),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_max_iae() {
        let mut acc = MetricsAccumulator::default();
        let ones = Vector3::repeat(1.0);
        for (t, e) in [(0.0, 1.0), (1.0, -3.0), (2.0, 1.0)] {
            acc.push(t, &Vector3::new(e, 0.0, 2.0 * e), &ones, &ones);
        }
        let m = acc.finish();
        // int e^2 = (1 + 9) / 2 + (9 + 1) / 2 = 10 over 2 s.
        assert!((m.rms_error.v - 5.0f64.sqrt()).abs() < 1e-12);
        assert_eq!(m.max_abs_error.v, 3.0);
        assert_eq!(m.max_abs_error.chi, 6.0);
        assert_eq!(m.iae.v, 4.0);
        assert_eq!(m.rms_error.gamma, 0.0);
    }

    #[test]
    fn rms_is_time_weighted() {
        // e = 1 on [0, 1], e = 0 on [1, 3] (with a jump just after 1 s): sampled
        // densely on the first second, sparsely after it, the RMS is sqrt(1/3) either way.
        let mut acc = MetricsAccumulator::default();
        let ones = Vector3::repeat(1.0);
        for k in 0..=100 {
            acc.push(k as f64 * 0.01, &Vector3::repeat(1.0), &ones, &ones);
        }
        for t in [1.0 + 1e-12, 2.0, 3.0] {
            acc.push(t, &Vector3::zeros(), &ones, &ones);
        }
        let m = acc.finish();
        assert!((m.rms_error.v - (1.0f64 / 3.0).sqrt()).abs() < 1e-9, "{}", m.rms_error.v);
        let mut single = MetricsAccumulator::default();
        single.push(0.0, &Vector3::new(-2.0, 0.0, 0.0), &ones, &ones);
        assert_eq!(single.finish().rms_error.v, 2.0);
    }

    #[test]
    fn convergence_after_a_step_fault() {
        let mut acc = MetricsAccumulator::default();
        for k in 0..=100 {
            let t = k as f64 * 0.1;
            let sigma = if t <= 2.0 { 1.0 } else { 0.6 };
            // The estimate decays towards 0.6 from t = 2, with one excursion at 5 s.
            let mut hat = if t <= 2.0 { 1.0 } else { 0.6 + 0.4 * (-(t - 2.0)).exp() };
            if (t - 5.0).abs() < 1e-9 {
                hat = 0.7;
            }
            acc.push(t, &Vector3::zeros(), &Vector3::new(1.0, sigma, 1.0), &Vector3::new(1.0, hat, 1.0));
        }
        let m = acc.finish();
        assert!(m.sigma_convergence.t.is_empty());
        let events = &m.sigma_convergence.n;
        assert_eq!(events.len(), 1);
        assert!((events[0].fault_at - 2.0).abs() < 1e-9);
        assert!((events[0].converged_at.unwrap() - 5.1).abs() < 1e-9, "{events:?}");
        assert!((m.sigma_hat_final.n - (0.6 + 0.4 * (-8.0f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn saturation_fraction_is_time_weighted() {
        let mut acc = MetricsAccumulator::default();
        // T at a limit over [1, 3) of [0, 4] (uneven steps), n never, mu throughout.
        for (t, sat_t) in [(0.0, false), (1.0, true), (1.5, true), (3.0, false), (4.0, false)] {
            acc.push(t, &Vector3::zeros(), &Vector3::repeat(1.0), &Vector3::repeat(1.0));
            acc.push_limits(t, [sat_t, false, true]);
        }
        let s = acc.finish().saturation;
        assert_eq!((s.t, s.n, s.mu), (0.5, 0.0, 1.0));
    }

    #[test]
    fn flags_are_scored_against_the_true_faults() {
        let mut acc = MetricsAccumulator::new(0.05);
        for k in 0..=100 {
            let t = k as f64 * 0.1;
            // n steps to 0.5 after 2 s, flagged from 2.4 s; T healthy, falsely flagged over
            // [6, 7); mu healthy at 0.97 (a loss below the threshold), never flagged.
            let sigma = Vector3::new(1.0, if t <= 2.0 { 1.0 } else { 0.5 }, 0.97);
            let flags = [(6.0..7.0).contains(&t), t >= 2.4 - 1e-9, false];
            acc.push_flags(t, &sigma, flags);
        }
        let fdi = acc.finish().fdi;
        assert_eq!(fdi.detections.len(), 1, "{fdi:?}");
        let d = &fdi.detections[0];
        assert_eq!(d.actuator, "n");
        assert!((d.fault_at - 2.0).abs() < 1e-9 && (d.detection_time.unwrap() - 0.4).abs() < 1e-9, "{d:?}");
        assert!(d.isolated);
        assert_eq!(fdi.false_alarms.count, 1);
        assert_eq!(fdi.false_alarms.wrong_actuator, 1, "T flagged while n was faulty");
        assert!((fdi.false_alarms.time - 1.0).abs() < 1e-9, "{:?}", fdi.false_alarms);
    }

    #[test]
    fn a_healthy_flag_up_at_detection_is_no_isolation() {
        let mut acc = MetricsAccumulator::new(0.05);
        for k in 0..=20 {
            let t = k as f64 * 0.1;
            let sigma = Vector3::new(if t < 1.0 { 1.0 } else { 0.6 }, 1.0, 1.0);
            acc.push_flags(t, &sigma, [t >= 1.5, t >= 1.5, false]);
        }
        let fdi = acc.finish().fdi;
        assert_eq!(fdi.detections.len(), 1);
        assert!(!fdi.detections[0].isolated && fdi.detections[0].detected_at.is_some());
        assert_eq!((fdi.false_alarms.count, fdi.false_alarms.wrong_actuator), (1, 1));
    }

    #[test]
    fn time_to_recover_after_each_onset() {
        let mut acc = MetricsAccumulator::default();
        let band_chi = RECOVERY_BAND[2];
        for k in 0..=100 {
            let t = k as f64 * 0.1;
            // A step of sigma_T at 2 s (error out of band until 3.05 s) and of sigma_mu at 6 s
            // (the error never leaves the band).
            let sigma = Vector3::new(if t <= 2.0 { 1.0 } else { 0.5 }, 1.0, if t <= 6.0 { 1.0 } else { 0.8 });
            let chi_error = if t > 2.0 && t < 3.05 { 3.0 * band_chi } else { 0.5 * band_chi };
            acc.push(t, &Vector3::new(0.0, 0.0, chi_error), &sigma, &sigma);
        }
        let r = acc.finish().recovery;
        assert_eq!(r.len(), 2, "{r:?}");
        assert!((r[0].fault_at - 2.0).abs() < 1e-9 && (r[0].time_to_recover.unwrap() - 1.1).abs() < 1e-9, "{r:?}");
        assert!((r[1].fault_at - 6.0).abs() < 1e-9 && (r[1].time_to_recover.unwrap() - 0.1).abs() < 1e-9, "{r:?}");
    }
}
