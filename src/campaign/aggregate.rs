//! What a campaign says as a whole: success rate, statistics of each metric, worst cases.

use serde::{Deserialize, Serialize};

use super::run::{CaseOutcome, CaseStatus};
use crate::metrics::PerState;

/// Mean, 95th percentile and worst (largest) value of a metric over completed cases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Statistic {
    pub mean: f64,
    pub p95: f64,
    pub worst: f64,
}

impl Statistic {
    fn of(mut values: Vec<f64>) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        values.sort_by(f64::total_cmp);
        let rank = ((0.95 * values.len() as f64).ceil() as usize).clamp(1, values.len());
        Some(Self { mean: values.iter().sum::<f64>() / values.len() as f64, p95: values[rank - 1], worst: values[values.len() - 1] })
    }
}

/// Statistics of one metric per state channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PerStateStatistic {
    #[serde(rename = "V")]
    pub v: Statistic,
    pub gamma: Statistic,
    pub chi: Statistic,
}

impl PerStateStatistic {
    fn of(cases: &[&CaseOutcome], metric: impl Fn(&crate::metrics::Metrics) -> PerState) -> Option<Self> {
        let values = |channel: fn(&PerState) -> f64| {
            Statistic::of(cases.iter().filter_map(|c| c.metrics.as_ref()).map(|m| channel(&metric(m))).collect())
        };
        Some(Self { v: values(|p| p.v)?, gamma: values(|p| p.gamma)?, chi: values(|p| p.chi)? })
    }
}

/// The campaign's aggregates over its finished cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Aggregates {
    pub finished: usize,
    pub completed: usize,
    pub diverged: usize,
    pub invalid: usize,
    pub successes: usize,
    /// `successes / finished` (0 when nothing finished).
    pub success_rate: f64,
    /// Over completed cases; null until one completes.
    pub rms_error: Option<PerStateStatistic>,
    pub max_abs_error: Option<PerStateStatistic>,
    pub iae: Option<PerStateStatistic>,
    /// Up to ten case indices, worst first: failures (invalid, diverged, missed
    /// criterion), then by RMS heading error.
    pub worst_cases: Vec<usize>,
}

impl Aggregates {
    pub fn of(cases: &[CaseOutcome]) -> Self {
        let count = |status| cases.iter().filter(|c| c.status == status).count();
        let completed: Vec<&CaseOutcome> = cases.iter().filter(|c| c.status == CaseStatus::Completed).collect();
        let successes = cases.iter().filter(|c| c.success).count();
        let mut ranked: Vec<&CaseOutcome> = cases.iter().collect();
        let rms_chi = |c: &CaseOutcome| c.metrics.as_ref().map_or(f64::INFINITY, |m| m.rms_error.chi);
        ranked.sort_by(|a, b| a.success.cmp(&b.success).then(rms_chi(b).total_cmp(&rms_chi(a))).then(a.index.cmp(&b.index)));
        Self {
            finished: cases.len(),
            completed: completed.len(),
            diverged: count(CaseStatus::Diverged),
            invalid: count(CaseStatus::Invalid),
            successes,
            success_rate: if cases.is_empty() { 0.0 } else { successes as f64 / cases.len() as f64 },
            rms_error: PerStateStatistic::of(&completed, |m| m.rms_error),
            max_abs_error: PerStateStatistic::of(&completed, |m| m.max_abs_error),
            iae: PerStateStatistic::of(&completed, |m| m.iae),
            worst_cases: ranked.iter().take(10).map(|c| c.index).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_and_mean() {
        let s = Statistic::of((1..=100).map(f64::from).collect()).unwrap();
        assert_eq!(s.mean, 50.5);
        assert_eq!(s.p95, 95.0);
        assert_eq!(s.worst, 100.0);
        assert_eq!(Statistic::of(vec![3.0]).unwrap().p95, 3.0);
        assert!(Statistic::of(vec![]).is_none());
    }
}
