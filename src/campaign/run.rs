//! Running the cases of a campaign in parallel, each with the single-run engine.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::plan::CampaignPlan;
use crate::channels::Actuator;
use crate::engine::simulate;
use crate::metrics::Metrics;
use crate::result::{column, Status};

/// How a case ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "lowercase")]
pub enum CaseStatus {
    /// The run reached its end.
    Completed,
    /// The run diverged; `diverged_at` and `message` say when and why.
    Diverged,
    /// The variation made the scenario invalid; `message` says why.
    Invalid,
    /// The case could not be run (a worker fleet gave up on it); `message` says why.
    Failed,
}

/// The result of one case: metrics, no trajectories.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct CaseOutcome {
    /// The case's position in the campaign (from 0).
    pub index: usize,
    /// How it ended.
    pub status: CaseStatus,
    /// Completed and within the campaign's success criterion.
    pub success: bool,
    /// The value each varied path took, by path.
    #[cfg_attr(feature = "openapi", schema(value_type = Object))]
    pub parameters: BTreeMap<String, Value>,
    /// The run's metrics (none when it did not run).
    pub metrics: Option<Metrics>,
    /// Time at which the run stopped, when it diverged (s).
    pub diverged_at: Option<f64>,
    /// Why it diverged, or why it did not run.
    pub message: Option<String>,
}

impl CaseOutcome {
    /// Case `index` of the plan as one that did not run: `status` (invalid or failed) and why.
    pub fn unrun(plan: &CampaignPlan, index: usize, status: CaseStatus, message: String) -> Self {
        let parameters = plan.case(index).parameters.into_iter().collect();
        Self { index, status, success: false, parameters, metrics: None, diverged_at: None, message: Some(message) }
    }
}

/// Runs case `index` of the plan.
pub fn run_case(plan: &CampaignPlan, index: usize) -> CaseOutcome {
    let case = plan.case(index);
    let mut scenario = match case.scenario {
        Ok(s) => s,
        Err(e) => return CaseOutcome::unrun(plan, index, CaseStatus::Invalid, e.to_string()),
    };
    let parameters = case.parameters.into_iter().collect();
    // Cases keep metrics only: record the first and last samples.
    scenario.output_interval = scenario.duration;
    let result = simulate(&scenario);
    let last = |index: usize| result.signals.column(index).last().copied().unwrap_or(f64::NAN);
    let final_sigma_error = Actuator::ALL
        .iter()
        .map(|a| (last(column::SIGMA_HAT + a.index()) - last(column::SIGMA + a.index())).abs())
        .fold(0.0, f64::max);
    let status = match result.status {
        Status::Completed => CaseStatus::Completed,
        Status::Diverged => CaseStatus::Diverged,
    };
    CaseOutcome {
        index,
        status,
        success: status == CaseStatus::Completed && plan.success.holds(&result.metrics, final_sigma_error),
        parameters,
        metrics: Some(result.metrics),
        diverged_at: result.diverged_at,
        message: result.message,
    }
}

/// Runs the cases `indices` on `threads` worker threads (all cores when `None`),
/// calling `on_case` as each one finishes (in any order). A case starts only while
/// `cancel` is unset; cases already running finish. Returns the finished cases by index.
pub fn run(
    plan: &CampaignPlan,
    indices: &[usize],
    threads: Option<usize>,
    cancel: &AtomicBool,
    on_case: impl Fn(&CaseOutcome) + Sync,
) -> Vec<CaseOutcome> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .thread_name(|i| format!("ftc-campaign-{i}"))
        .build()
        .expect("a thread pool");
    let mut outcomes: Vec<CaseOutcome> = pool.install(|| {
        indices
            .par_iter()
            .with_max_len(1)
            .filter_map(|&i| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                let outcome = run_case(plan, i);
                on_case(&outcome);
                Some(outcome)
            })
            .collect()
    });
    outcomes.sort_by_key(|o| o.index);
    outcomes
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    fn plan(json: &str) -> CampaignPlan {
        CampaignPlan::new(&serde_json::from_str(json).unwrap()).unwrap()
    }

    #[test]
    fn cases_run_and_judge_success() {
        let p = plan(
            r#"{"scenario": {"duration": 25, "output_interval": 0.01},
                "variations": [{"path": "/controller", "values": ["ftc", "baseline"]}, {"path": "/gains/zeta", "values": [50, -1]}],
                "success": {"max_rms_error": {"chi": 0.002}}}"#,
        );
        let seen = AtomicUsize::new(0);
        let out = run(&p, &[0, 1, 2, 3], Some(2), &AtomicBool::new(false), |_| {
            seen.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(seen.load(Ordering::Relaxed), 4);
        assert_eq!(out.iter().map(|o| o.index).collect::<Vec<_>>(), [0, 1, 2, 3]);
        assert!(out[0].success && out[0].status == CaseStatus::Completed, "{:?}", out[0]);
        assert_eq!(out[1].status, CaseStatus::Invalid);
        assert!(out[1].message.as_deref().unwrap().contains("/gains/zeta"));
        assert_eq!(out[2].status, CaseStatus::Completed);
        assert!(!out[2].success, "the baseline misses RMS e_chi < 0.002 rad");
        assert_eq!(out[2].parameters["/controller"], "baseline");
    }

    #[test]
    fn cancel_stops_new_cases() {
        let p = plan(
            r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "uniform": [40, 60]}], "samples": 50}"#,
        );
        let cancel = AtomicBool::new(false);
        let indices: Vec<usize> = (0..50).collect();
        let out = run(&p, &indices, Some(1), &cancel, |o| {
            if o.index >= 2 {
                cancel.store(true, Ordering::Relaxed);
            }
        });
        assert!(out.len() < 50 && !out.is_empty(), "{} cases ran", out.len());
    }
}
