//! The scorecard: the metrics of one flight, and of a case over its flights.
//!
//! A flight is scored against the benchmark's reference models (eq. 5, SPEC section 5,
//! `a_V` = 1) driven by the mission's reference sampled at the communication points and
//! held, integrated with RK4 sub-steps of the case's `step`, as the controller FMU's
//! own reference models are; so every controller, ours or not, is scored against the
//! same `x_m`. The per-flight metrics are those of [`crate::metrics`] on the
//! communication grid; a case aggregates its completed flights.

use std::convert::Infallible;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::flight::Flight;
use crate::campaign::Success;
use crate::gains::Gains;
use crate::metrics::{Metrics, MetricsAccumulator, PerActuator, PerState};
use crate::reference::ReferenceModel;
use crate::rk4;
use crate::scenario::Scenario;
use crate::uav::Uav;

/// The score of one flight.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightScore {
    /// The flight reached the end of the case.
    pub completed: bool,
    /// Completed and within the case's success criterion.
    pub success: bool,
    /// Over `e = x - x_m` on the communication grid, up to where the flight stopped.
    pub metrics: Metrics,
    /// The smallest true LOE factor of each actuator the flight flew.
    pub min_sigma: Vector3<f64>,
    /// `|sigma^ - sigma|` at the last point, when the controller estimates sigma.
    pub sigma_error_final: Option<Vector3<f64>>,
}

/// Scores `flight` of the case scenario `s` (its reference, initial state, command
/// limits and `step`) against the case's `success` criterion.
pub fn score_flight(s: &Scenario, flight: &Flight, success: &Success) -> FlightScore {
    let model = ReferenceModel::new(Gains::default().a_v);
    let x0 = Vector3::new(s.initial.v, s.initial.gamma, s.initial.chi);
    let mut reference = ReferenceModel::initial(&x0);
    let uav = Uav::new(s.plant);
    let mut acc = MetricsAccumulator::default();
    let ones = Vector3::repeat(1.0);
    let mut min_sigma = Vector3::repeat(f64::INFINITY);
    let n = flight.time.len();
    for k in 0..n {
        let t = flight.time[k];
        let sigma_hat = flight.sigma_hat.as_ref().map_or(ones, |s| s[k]);
        acc.push(t, &(flight.x[k] - ReferenceModel::output(&reference)), &flight.sigma[k], &sigma_hat);
        acc.push_limits(t, uav.at_limit(&flight.u[k]));
        min_sigma = min_sigma.inf(&flight.sigma[k]);
        if k + 1 < n {
            let r = Vector3::new(s.reference.v.at(t), s.reference.gamma.at(t), s.reference.chi.at(t));
            let (steps, hs) = rk4::substeps(flight.time[k + 1] - t, s.step);
            for i in 0..steps {
                let rates = |_: f64, y: &_| Ok::<_, Infallible>(model.rates(y, &r));
                let Ok(next) = rk4::step(rates, t + i as f64 * hs, &reference, hs);
                reference = next;
            }
        }
    }
    let metrics = acc.finish();
    let completed = flight.diverged_at.is_none() && flight.time.last() == Some(&s.duration);
    let sigma_error_final = match (&flight.sigma_hat, n) {
        (Some(hat), 1..) => Some((hat[n - 1] - flight.sigma[n - 1]).abs()),
        _ => None,
    };
    // A controller without estimates cannot meet an estimation bound.
    let final_error = sigma_error_final.map_or(f64::INFINITY, |e| e.max());
    FlightScore {
        completed,
        success: completed && success.holds(&metrics, final_error),
        metrics,
        min_sigma,
        sigma_error_final,
    }
}

/// How a kind of event (a fault onset) settled over a case's completed flights: how
/// many there were, how many settled, and the mean and largest time they took.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct EventTimes {
    pub events: usize,
    pub settled: usize,
    /// Mean time to settle over the events that settled (s); null when none did.
    pub mean: Option<f64>,
    /// Largest time to settle over the events that settled (s); null when none did.
    pub worst: Option<f64>,
}

impl EventTimes {
    fn of(times: impl IntoIterator<Item = Option<f64>>) -> Self {
        let (mut events, mut settled, mut sum, mut worst) = (0, 0, 0.0, None::<f64>);
        for time in times {
            events += 1;
            if let Some(t) = time {
                settled += 1;
                sum += t;
                worst = Some(worst.map_or(t, |w| w.max(t)));
            }
        }
        Self { events, settled, mean: (settled > 0).then(|| sum / settled as f64), worst }
    }
}

/// The score of a case: its flights aggregated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct CaseScore {
    /// Flights that completed within the case's criterion, over all flights.
    pub success_rate: f64,
    pub flights: usize,
    pub successes: usize,
    pub completed: usize,
    /// Mean over the completed flights of the RMS of `e = x - x_m` (SI, rad).
    pub rms_error: Option<PerState>,
    /// Largest `|e|` over the completed flights (SI, rad).
    pub max_abs_error: Option<PerState>,
    /// Per actuator, time from a change of the true sigma until `|sigma^ - sigma|` stayed
    /// below 0.02 (eq. 9 converging); null when the controller reports no estimates.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<PerActuator<EventTimes>>))]
    pub loe_convergence: Option<PerActuator<EventTimes>>,
    /// Largest `|sigma^ - sigma|` at the end over the completed flights.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<PerActuator<f64>>))]
    pub loe_final_error: Option<PerActuator<f64>>,
    /// Time from each fault onset until `|e|` stayed within the recovery band
    /// (1 m/s, 0.05 deg, 0.1 deg), over the completed flights.
    pub recovery: EventTimes,
    /// Mean fraction of the flight each command sat at a limit, over the completed flights.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<PerActuator<f64>>))]
    pub saturation: Option<PerActuator<f64>>,
    /// The smallest true LOE factor of each actuator among the successful flights.
    #[cfg_attr(feature = "openapi", schema(value_type = Option<PerActuator<f64>>))]
    pub min_effectiveness: Option<PerActuator<f64>>,
}

fn per_actuator(v: Vector3<f64>) -> PerActuator<f64> {
    PerActuator { t: v[0], n: v[1], mu: v[2] }
}

fn per_state(v: Vector3<f64>) -> PerState {
    v.into()
}

impl CaseScore {
    /// Aggregates the scores of a case's flights (in case index order).
    pub fn of(flights: &[FlightScore]) -> Self {
        let completed: Vec<&FlightScore> = flights.iter().filter(|f| f.completed).collect();
        let n = completed.len();
        let vector = |p: &PerState| Vector3::new(p.v, p.gamma, p.chi);
        let mean = |values: &mut dyn Iterator<Item = Vector3<f64>>| -> Option<Vector3<f64>> {
            (n > 0).then(|| values.fold(Vector3::zeros(), |s, v| s + v) / n as f64)
        };
        let worst = |values: &mut dyn Iterator<Item = Vector3<f64>>| values.reduce(|a, b| a.sup(&b));
        let estimates = completed.iter().all(|f| f.sigma_error_final.is_some());
        let convergence = |pick: fn(&Metrics) -> &Vec<crate::metrics::Convergence>| {
            EventTimes::of(completed.iter().flat_map(|f| pick(&f.metrics).iter().map(|c| c.time_to_converge)))
        };
        let successes = flights.iter().filter(|f| f.success).count();
        Self {
            success_rate: if flights.is_empty() { 0.0 } else { successes as f64 / flights.len() as f64 },
            flights: flights.len(),
            successes,
            completed: n,
            rms_error: mean(&mut completed.iter().map(|f| vector(&f.metrics.rms_error))).map(per_state),
            max_abs_error: worst(&mut completed.iter().map(|f| vector(&f.metrics.max_abs_error))).map(per_state),
            loe_convergence: (estimates && n > 0).then(|| PerActuator {
                t: convergence(|m| &m.sigma_convergence.t),
                n: convergence(|m| &m.sigma_convergence.n),
                mu: convergence(|m| &m.sigma_convergence.mu),
            }),
            loe_final_error: if estimates {
                worst(&mut completed.iter().filter_map(|f| f.sigma_error_final)).map(per_actuator)
            } else {
                None
            },
            recovery: EventTimes::of(
                completed.iter().flat_map(|f| f.metrics.recovery.iter().map(|r| r.time_to_recover)),
            ),
            saturation: mean(&mut completed.iter().map(|f| {
                let s = &f.metrics.saturation;
                Vector3::new(s.t, s.n, s.mu)
            }))
            .map(per_actuator),
            min_effectiveness: flights
                .iter()
                .filter(|f| f.success)
                .map(|f| f.min_sigma)
                .reduce(|a, b| a.inf(&b))
                .map(per_actuator),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn event_times_count_the_unsettled() {
        let e = EventTimes::of([Some(2.0), None, Some(4.0)]);
        assert_eq!((e.events, e.settled, e.mean, e.worst), (3, 2, Some(3.0), Some(4.0)));
        let none = EventTimes::of([None]);
        assert_eq!((none.settled, none.mean, none.worst), (0, None, None));
    }
}
