//! Tracking and estimation metrics, accumulated at every integration (or communication) step.
//!
//! Every integral is time-weighted (trapezoidal between consecutive samples), so the
//! figures hold for variable steps: RMS is `sqrt(int e^2 dt / T)`, not a mean over samples.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// `|sigma^ - sigma|` below which an LOE estimate counts as converged.
pub const CONVERGENCE_TOLERANCE: f64 = 0.02;

/// One value per state channel (SI units, rad for angles).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PerState {
    #[serde(rename = "V")]
    pub v: f64,
    pub gamma: f64,
    pub chi: f64,
}

impl From<Vector3<f64>> for PerState {
    fn from(v: Vector3<f64>) -> Self {
        Self { v: v[0], gamma: v[1], chi: v[2] }
    }
}

/// One value per actuator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PerActuator<T> {
    #[serde(rename = "T")]
    pub t: T,
    pub n: T,
    pub mu: T,
}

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
    pub rms_error: PerState,
    pub max_abs_error: PerState,
    /// Integral of |e| over time (trapezoidal).
    pub iae: PerState,
    pub sigma_hat_final: PerActuator<f64>,
    /// Convergence of sigma^ after each change of the true sigma (tolerance 0.02).
    #[cfg_attr(feature = "openapi", schema(value_type = PerActuator<Vec<Convergence>>))]
    pub sigma_convergence: PerActuator<Vec<Convergence>>,
}

#[derive(Debug, Clone, Default)]
struct ConvergenceTracker {
    last: Option<(f64, f64)>,
    changing: bool,
    open: Option<(f64, Option<f64>)>,
    done: Vec<Convergence>,
}

impl ConvergenceTracker {
    fn push(&mut self, t: f64, sigma: f64, sigma_hat: f64) {
        if let Some((last_t, last_sigma)) = self.last {
            let changed = (sigma - last_sigma).abs() > 1e-12;
            if changed && !self.changing {
                self.close();
                self.open = Some((last_t, None));
            }
            self.changing = changed;
        }
        if let Some((_, good_since)) = &mut self.open {
            if (sigma_hat - sigma).abs() < CONVERGENCE_TOLERANCE {
                good_since.get_or_insert(t);
            } else {
                *good_since = None;
            }
        }
        self.last = Some((t, sigma));
    }

    fn close(&mut self) {
        if let Some((fault_at, converged_at)) = self.open.take() {
            self.done.push(Convergence { fault_at, converged_at, time_to_converge: converged_at.map(|c| c - fault_at) });
        }
    }

    fn finish(mut self) -> Vec<Convergence> {
        self.close();
        self.done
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
}

impl MetricsAccumulator {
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
    }

    pub fn finish(self) -> Metrics {
        let span = match (self.start, self.last) {
            (Some(start), Some((end, _))) => end - start,
            _ => 0.0,
        };
        // A run of a single sample has no duration: its RMS is that sample's |e|.
        let rms = if span > 0.0 { (self.ise / span).map(f64::sqrt) } else { self.last.map_or(Vector3::zeros(), |(_, abs)| abs) };
        let [t, n, mu] = self.trackers.map(ConvergenceTracker::finish);
        Metrics {
            rms_error: rms.into(),
            max_abs_error: self.max_abs.into(),
            iae: self.iae.into(),
            sigma_hat_final: PerActuator { t: self.sigma_hat[0], n: self.sigma_hat[1], mu: self.sigma_hat[2] },
            sigma_convergence: PerActuator { t, n, mu },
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
}
