//! The scorecard: the metrics of one flight, and of a case over its flights.
//!
//! A flight is scored against the benchmark's reference models (eq. 5, `docs/model.md` section 5,
//! `a_V` = 1) driven by the mission's reference sampled at the communication points and
//! held, integrated with RK4 sub-steps of the case's `step`, as the controller FMU's
//! own reference models are; so every controller, ours or not, is scored against the
//! same `x_m`. The per-flight metrics are those of [`crate::metrics`] on the
//! communication grid; a case aggregates its completed flights.
//!
//! The fault flags (`fault_T fault_n fault_mu`, [`crate::fdi`]) are scored against the
//! true LOE factors with one threshold for every controller, [`FAULT_THRESHOLD`]: an
//! actuator is faulty while `1 - sigma >= 0.2`, whatever rule the controller flags by.

use std::convert::Infallible;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::flight::Flight;
use crate::campaign::Success;
use crate::channels::Actuator;
use crate::gains::Gains;
use crate::metrics::{Detection, Metrics, MetricsAccumulator, PerActuator, PerState};
use crate::plant::Plant;
use crate::plants;
use crate::reference::ReferenceModel;
use crate::rk4;
use crate::scenario::Scenario;

/// The true loss of effectiveness `1 - sigma` at or above which (to 1e-12) the benchmark
/// counts an actuator as faulty when it scores fault flags: the default rule's threshold
/// ([`crate::fdi::FdiRule`]), fixed so that every controller is scored against the same truth.
pub const FAULT_THRESHOLD: f64 = 0.2;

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
    /// Whether the controller reported fault flags (then scored in `metrics.fdi`).
    pub flags: bool,
}

/// Per command of a flight, which channels sit at a limit of the scenario's plant.
struct AtLimit<'a>(&'a [Vector3<f64>]);

impl plants::Flight for AtLimit<'_> {
    type Output = Vec<[bool; 3]>;
    fn fly<P: Plant>(self, plant: P) -> Self::Output {
        self.0.iter().map(|u| plant.at_limit(u)).collect()
    }
}

/// Scores `flight` of the case scenario `s` (its reference, initial state, command
/// limits and `step`) against the case's `success` criterion.
pub fn score_flight(s: &Scenario, flight: &Flight, success: &Success) -> FlightScore {
    let model = ReferenceModel::new(Gains::default().a_v);
    let x0 = Vector3::from(s.initial);
    let mut reference = ReferenceModel::initial(&x0);
    let at_limit = s.plant.fly(AtLimit(&flight.u));
    // To rounding, so that the paper's sigma_mu = 0.8 is the loss of 0.2 it is meant to be
    // (1 - 0.8 is 0.19999999999999996, which `ftc simulate`'s metrics count as healthy).
    let mut acc = MetricsAccumulator::new(FAULT_THRESHOLD - 1e-12);
    let ones = Vector3::repeat(1.0);
    let mut min_sigma = Vector3::repeat(f64::INFINITY);
    let n = flight.time.len();
    for k in 0..n {
        let t = flight.time[k];
        let sigma_hat = flight.sigma_hat.as_ref().map_or(ones, |s| s[k]);
        acc.push(t, &(flight.x[k] - ReferenceModel::output(&reference)), &flight.sigma[k], &sigma_hat);
        acc.push_limits(t, at_limit[k]);
        if let Some(flags) = &flight.flags {
            acc.push_flags(t, &flight.sigma[k], flags[k]);
        }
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
        flags: flight.flags.is_some(),
    }
}

/// How a kind of event (a fault onset) settled over a case's completed flights: how
/// many there were, how many settled, and the mean and largest time they took.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct EventTimes {
    /// Events over the completed flights.
    pub events: usize,
    /// Of `events`, those that settled.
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
    /// Flights of the case.
    pub flights: usize,
    /// Flights that completed within the case's criterion.
    pub successes: usize,
    /// Flights that reached the end without diverging.
    pub completed: usize,
    /// Mean over the completed flights of the RMS of `e = x - x_m` (SI, rad).
    pub rms_error: Option<PerState<f64>>,
    /// Largest `|e|` over the completed flights (SI, rad).
    pub max_abs_error: Option<PerState<f64>>,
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
    /// The fault flags over the completed flights; null when the controller has no
    /// `fault_*` outputs ("not reported") or no flight completed.
    pub fdi: Option<FdiScore>,
}

/// How a controller's fault flags did over a case's completed flights, against the true
/// faults (`1 - sigma >= FAULT_THRESHOLD`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FdiScore {
    /// Per actuator, per fault onset: the time until that actuator's flag was up
    /// (`settled` counts the onsets detected).
    #[cfg_attr(feature = "openapi", schema(value_type = PerActuator<EventTimes>))]
    pub detection: PerActuator<EventTimes>,
    /// Detections with no healthy actuator flagged at that time, of all detections.
    pub isolated: usize,
    /// Flags raised on a healthy actuator while another was faulty (a wrong isolation).
    pub wrong_actuator: usize,
    /// Flags raised on a healthy actuator while none was faulty.
    pub false_alarms: usize,
    /// Mean over the flights of the time flags were up on healthy actuators (s).
    pub false_alarm_time: f64,
}

impl FdiScore {
    fn of(flights: &[&FlightScore]) -> Option<Self> {
        if flights.is_empty() || !flights.iter().all(|f| f.flags) {
            return None;
        }
        let detections = || flights.iter().flat_map(|f| f.metrics.fdi.detections.iter());
        let of = |actuator: &str| {
            EventTimes::of(detections().filter(|d| d.actuator == actuator).map(|d: &Detection| d.detection_time))
        };
        let alarms = || flights.iter().map(|f| f.metrics.fdi.false_alarms);
        let wrong_actuator = alarms().map(|a| a.wrong_actuator as usize).sum::<usize>();
        Some(Self {
            detection: PerActuator::from_fn(|a| of(a.name())),
            isolated: detections().filter(|d| d.isolated).count(),
            wrong_actuator,
            false_alarms: alarms().map(|a| a.count as usize).sum::<usize>() - wrong_actuator,
            false_alarm_time: alarms().map(|a| a.time).sum::<f64>() / flights.len() as f64,
        })
    }
}

impl CaseScore {
    /// Aggregates the scores of a case's flights (in case index order).
    pub fn of(flights: &[FlightScore]) -> Self {
        let completed: Vec<&FlightScore> = flights.iter().filter(|f| f.completed).collect();
        let n = completed.len();
        let vector = |p: &PerState<f64>| Vector3::from(*p);
        let mean = |values: &mut dyn Iterator<Item = Vector3<f64>>| -> Option<Vector3<f64>> {
            (n > 0).then(|| values.fold(Vector3::zeros(), |s, v| s + v) / n as f64)
        };
        let worst = |values: &mut dyn Iterator<Item = Vector3<f64>>| values.reduce(|a, b| a.sup(&b));
        let estimates = completed.iter().all(|f| f.sigma_error_final.is_some());
        let convergence = |a: Actuator| {
            EventTimes::of(
                completed.iter().flat_map(|f| f.metrics.sigma_convergence[a].iter().map(|c| c.time_to_converge)),
            )
        };
        let successes = flights.iter().filter(|f| f.success).count();
        Self {
            success_rate: if flights.is_empty() { 0.0 } else { successes as f64 / flights.len() as f64 },
            flights: flights.len(),
            successes,
            completed: n,
            rms_error: mean(&mut completed.iter().map(|f| vector(&f.metrics.rms_error))).map(PerState::from),
            max_abs_error: worst(&mut completed.iter().map(|f| vector(&f.metrics.max_abs_error))).map(PerState::from),
            loe_convergence: (estimates && n > 0).then(|| PerActuator::from_fn(convergence)),
            loe_final_error: if estimates {
                worst(&mut completed.iter().filter_map(|f| f.sigma_error_final)).map(PerActuator::from)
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
            .map(PerActuator::from),
            min_effectiveness: flights
                .iter()
                .filter(|f| f.success)
                .map(|f| f.min_sigma)
                .reduce(|a, b| a.inf(&b))
                .map(PerActuator::from),
            fdi: FdiScore::of(&completed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fdi::FdiRule;

    #[test]
    fn event_times_count_the_unsettled() {
        let e = EventTimes::of([Some(2.0), None, Some(4.0)]);
        assert_eq!((e.events, e.settled, e.mean, e.worst), (3, 2, Some(3.0), Some(4.0)));
        let none = EventTimes::of([None]);
        assert_eq!((none.settled, none.mean, none.worst), (0, None, None));
    }

    #[test]
    fn the_fault_threshold_is_the_default_rule_s() {
        assert_eq!(FAULT_THRESHOLD, FdiRule::default().threshold);
    }

    /// A flight of `flags(t)` on `sigma(t)`, on a 0.1 s grid over [0, 10] s.
    fn flagged(sigma: fn(f64) -> Vector3<f64>, flags: fn(f64) -> [bool; 3]) -> FlightScore {
        let time: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        let x = vec![Vector3::new(300.0, 0.0, 0.0); time.len()];
        let flight = Flight {
            u: vec![Vector3::new(5000.0, 1.0, 0.0); time.len()],
            sigma: time.iter().map(|&t| sigma(t)).collect(),
            flags: Some(time.iter().map(|&t| flags(t)).collect()),
            sigma_hat: None,
            diverged_at: None,
            x,
            time,
        };
        let s = Scenario::from_json_str(r#"{"duration": 10}"#).unwrap();
        score_flight(&s, &flight, &Success::default())
    }

    #[test]
    fn a_loss_of_the_threshold_is_a_fault() {
        // sigma_mu = 0.8 from 1 s, flagged from 2 s: one detection, no false alarm.
        let score = flagged(
            |t| Vector3::new(1.0, 1.0, if t < 1.0 - 1e-9 { 1.0 } else { 0.8 }),
            |t| [false, false, t >= 2.0 - 1e-9],
        );
        let fdi = &score.metrics.fdi;
        assert_eq!((fdi.detections.len(), fdi.false_alarms.count), (1, 0), "{fdi:?}");
    }

    #[test]
    fn flags_score_detection_isolation_and_false_alarms() {
        // n loses half its effectiveness after 2 s and is flagged from 2.5 s; T is flagged
        // over [6, 7) while n is faulty (a wrong isolation); mu's 10 % loss is no fault.
        let faulty = flagged(
            |t| Vector3::new(1.0, if t <= 2.0 + 1e-9 { 1.0 } else { 0.5 }, 0.9),
            |t| [(6.0..7.0 - 1e-9).contains(&t), t >= 2.5 - 1e-9, false],
        );
        // A healthy flight with mu flagged over [1, 3): a false alarm.
        let healthy = flagged(|_| Vector3::repeat(1.0), |t| [false, false, (1.0..3.0 - 1e-9).contains(&t)]);
        let score = CaseScore::of(&[faulty.clone(), healthy.clone()]).fdi.unwrap();
        assert_eq!((score.detection.n.events, score.detection.n.settled), (1, 1));
        assert!((score.detection.n.worst.unwrap() - 0.5).abs() < 1e-9, "{:?}", score.detection.n);
        assert_eq!((score.detection.t.events, score.detection.mu.events), (0, 0));
        assert_eq!((score.isolated, score.wrong_actuator, score.false_alarms), (1, 1, 1));
        assert!((score.false_alarm_time - 1.5).abs() < 1e-9, "(1 + 2) / 2 s: {}", score.false_alarm_time);
        let unreported = FlightScore { flags: false, ..healthy };
        assert_eq!(CaseScore::of(&[faulty, unreported]).fdi, None, "one flight without flags: not reported");
    }
}
