//! What a campaign says as a whole: success rate, statistics of each metric, worst cases.
//!
//! [`Tally`] keeps the part of the aggregates that folds case by case (counts and
//! compensated sums), so that a store can keep it up to date as cases land; the order
//! statistics (95th percentile, worst, the worst cases) come from the sorted values, which
//! a store answers from its indexes. [`Aggregates::of`] builds both from a list of cases,
//! so the two ways give the same numbers.

use serde::{Deserialize, Serialize};

use super::run::{CaseOutcome, CaseStatus};
use crate::channels::{PerState, State};
use crate::metrics::{Metrics, TrackingMetric};

/// Mean, 95th percentile and worst (largest) value of a metric over completed cases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Statistic {
    /// The mean.
    pub mean: f64,
    /// The 95th percentile (nearest rank).
    pub p95: f64,
    /// The largest value.
    pub worst: f64,
}

/// Position (from 1) of the 95th percentile among `n` sorted values (nearest rank).
pub fn p95_rank(n: usize) -> usize {
    ((0.95 * n as f64).ceil() as usize).clamp(1, n.max(1))
}

/// Metric channels a campaign aggregates: RMS, max |e| and IAE, each of V, gamma, chi.
pub const CHANNELS: usize = 9;

/// The [`CHANNELS`] metric channels: each tracking metric of each state, in the order
/// rms (V, gamma, chi), max |e|, IAE.
pub fn metric_channels() -> [(TrackingMetric, State); CHANNELS] {
    std::array::from_fn(|i| (TrackingMetric::ALL[i / State::ALL.len()], State::ALL[i % State::ALL.len()]))
}

/// The position of a metric channel in [`metric_channels`].
pub fn channel_index(metric: TrackingMetric, state: State) -> usize {
    metric as usize * State::ALL.len() + state.index()
}

/// The name of a metric channel, `rms_error_V`: a column of the campaign's case table.
pub fn channel_name((metric, state): (TrackingMetric, State)) -> String {
    format!("{}_{}", metric.name(), state.name())
}

/// The [`CHANNELS`] values of `metrics`, in the order of [`metric_channels`].
pub fn channels(metrics: &Metrics) -> [f64; CHANNELS] {
    metric_channels().map(|(metric, state)| metric.of(metrics)[state])
}

/// How bad a case is, for the worst cases: failures first (`success` false), then by RMS
/// heading error, largest first (infinite without metrics or when it is not a number).
pub fn badness(case: &CaseOutcome) -> (bool, f64) {
    let rms_chi = case.metrics.as_ref().map_or(f64::INFINITY, |m| m.rms_error.chi);
    (case.success, if rms_chi.is_nan() { f64::INFINITY } else { rms_chi })
}

/// A sum with Neumaier's compensation: the rounding errors are carried apart, so the
/// result hardly depends on the order the terms come in (cases land in any order).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CompensatedSum {
    sum: f64,
    compensation: f64,
}

impl CompensatedSum {
    /// Adds `x`.
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.compensation += if self.sum.abs() >= x.abs() { (self.sum - t) + x } else { (x - t) + self.sum };
        self.sum = t;
    }

    /// The sum so far.
    pub fn value(&self) -> f64 {
        self.sum + self.compensation
    }
}

/// The aggregates that fold case by case: counts and the metric sums of completed cases.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Tally {
    /// Cases finished, whatever their status.
    pub finished: usize,
    /// Cases that reached their end.
    pub completed: usize,
    /// Cases that diverged.
    pub diverged: usize,
    /// Cases whose variation made the scenario invalid.
    pub invalid: usize,
    /// Cases that could not be run.
    pub failed: usize,
    /// Cases completed within the success criterion.
    pub successes: usize,
    /// The sum of each metric channel over the completed cases, in [`metric_channels`] order.
    pub sums: [CompensatedSum; CHANNELS],
}

impl Tally {
    /// Counts one more finished case.
    pub fn add(&mut self, case: &CaseOutcome) {
        self.finished += 1;
        self.successes += usize::from(case.success);
        match case.status {
            CaseStatus::Completed => {
                self.completed += 1;
                if let Some(metrics) = &case.metrics {
                    for (sum, value) in self.sums.iter_mut().zip(channels(metrics)) {
                        sum.add(value);
                    }
                }
            }
            CaseStatus::Diverged => self.diverged += 1,
            CaseStatus::Invalid => self.invalid += 1,
            CaseStatus::Failed => self.failed += 1,
        }
    }

    /// The aggregates, given the value at (1-based) `rank` among the sorted values of a
    /// channel over the completed cases (`None` when there is none), and the worst cases.
    pub fn aggregates(
        &self,
        mut ranked: impl FnMut(usize, usize) -> Option<f64>,
        worst_cases: Vec<usize>,
    ) -> Aggregates {
        let n = self.completed;
        let mut statistic = |channel: usize| -> Option<Statistic> {
            if n == 0 {
                return None;
            }
            let (p95, worst) = (ranked(channel, p95_rank(n))?, ranked(channel, n)?);
            Some(Statistic { mean: self.sums[channel].value() / n as f64, p95, worst })
        };
        let mut per_state = |metric| PerState::from_fn(|state| statistic(channel_index(metric, state))).transpose();
        Aggregates {
            finished: self.finished,
            completed: self.completed,
            diverged: self.diverged,
            invalid: self.invalid,
            failed: self.failed,
            successes: self.successes,
            success_rate: if self.finished == 0 { 0.0 } else { self.successes as f64 / self.finished as f64 },
            rms_error: per_state(TrackingMetric::Rms),
            max_abs_error: per_state(TrackingMetric::MaxAbs),
            iae: per_state(TrackingMetric::Iae),
            worst_cases,
        }
    }
}

/// The campaign's aggregates over its finished cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Aggregates {
    /// Cases finished, whatever their status.
    pub finished: usize,
    /// Cases that reached their end.
    pub completed: usize,
    /// Cases that diverged.
    pub diverged: usize,
    /// Cases whose variation made the scenario invalid; `message` says why.
    pub invalid: usize,
    /// Cases that could not be run (a fleet gave up on their batch); `message` says why.
    pub failed: usize,
    /// Cases completed within the campaign's success criterion.
    pub successes: usize,
    /// `successes / finished` (0 when nothing finished).
    pub success_rate: f64,
    /// Over completed cases; null until one completes.
    pub rms_error: Option<PerState<Statistic>>,
    /// `max |e|`, over completed cases; null until one completes.
    pub max_abs_error: Option<PerState<Statistic>>,
    /// The integral of `|e|`, over completed cases; null until one completes.
    pub iae: Option<PerState<Statistic>>,
    /// Up to ten case indices, worst first: failures (invalid, diverged, failed, missed
    /// criterion), then by RMS heading error.
    pub worst_cases: Vec<usize>,
}

/// Most case indices [`Aggregates::worst_cases`] names.
pub const WORST_CASES: usize = 10;

impl Aggregates {
    /// The aggregates of `cases` (in any order).
    pub fn of(cases: &[CaseOutcome]) -> Self {
        let mut tally = Tally::default();
        cases.iter().for_each(|c| tally.add(c));
        let mut sorted: Vec<Vec<f64>> = vec![Vec::new(); CHANNELS];
        for metrics in cases.iter().filter(|c| c.status == CaseStatus::Completed).filter_map(|c| c.metrics.as_ref()) {
            for (values, value) in sorted.iter_mut().zip(channels(metrics)) {
                values.push(value);
            }
        }
        sorted.iter_mut().for_each(|values| values.sort_by(f64::total_cmp));
        let mut ranked: Vec<&CaseOutcome> = cases.iter().collect();
        ranked.sort_by(|a, b| {
            let ((sa, ra), (sb, rb)) = (badness(a), badness(b));
            sa.cmp(&sb).then(rb.total_cmp(&ra)).then(a.index.cmp(&b.index))
        });
        let worst = ranked.iter().take(WORST_CASES).map(|c| c.index).collect();
        tally.aggregates(|channel, rank| sorted[channel].get(rank - 1).copied(), worst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_rank() {
        assert_eq!(p95_rank(100), 95);
        assert_eq!(p95_rank(1), 1);
        assert_eq!(p95_rank(20), 19);
        assert_eq!(p95_rank(21), 20);
    }

    #[test]
    fn compensated_sums_do_not_depend_on_the_order() {
        let values: Vec<f64> = (1..=1000).map(|i| 1.0 / f64::from(i) + 1e-3 * f64::from(i % 7)).collect();
        let sum = |values: &mut dyn Iterator<Item = &f64>| {
            let mut s = CompensatedSum::default();
            values.for_each(|&v| s.add(v));
            s.value()
        };
        let forward = sum(&mut values.iter());
        assert_eq!(forward, sum(&mut values.iter().rev()));
        let mut s = CompensatedSum::default();
        [1e16, 1.0, -1e16].iter().for_each(|&v| s.add(v));
        assert_eq!(s.value(), 1.0, "a naive sum gives 0");
    }
}
