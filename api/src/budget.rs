//! The compute budget of one request: integration steps times state size.

use ftc::campaign::{self, CampaignPlan};
use ftc::controller::CONTROLLER_STATES;
use ftc::Scenario;

use crate::error::ApiError;

/// Scalar states integrated per RK4 step: the plant's three plus the controller's.
pub const STATES: u64 = 3 + CONTROLLER_STATES as u64;

/// State-steps the run of `scenario` integrates (RK4 steps, sub-steps included, times [`STATES`]).
pub fn work(scenario: &Scenario) -> u64 {
    campaign::steps(scenario).saturating_mul(STATES)
}

/// Checks that `runs` of `scenario` fit in `limit` state-steps.
pub fn check(scenario: &Scenario, runs: u64, limit: u64) -> Result<(), ApiError> {
    let work = work(scenario).saturating_mul(runs);
    if work > limit {
        return Err(ApiError::BudgetExceeded { work, limit });
    }
    Ok(())
}

/// The most state-steps one case of `plan` integrates, and the variations that set it
/// ([`CampaignPlan::costliest_case`]).
pub fn worst_case(plan: &CampaignPlan) -> (u64, &[usize]) {
    let (steps, varied) = plan.costliest_case();
    (steps.saturating_mul(STATES), varied)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_costs_one_ode_step_per_millisecond() {
        let paper = Scenario::preset("paper").unwrap();
        assert_eq!(work(&paper), 60_000 * 17);
        let bounded = Scenario::preset("paper-sampled-bounded").unwrap();
        assert_eq!(work(&bounded), 6_000 * 10 * 17, "10 ms communication steps of ten 1 ms sub-steps");
        assert!(check(&paper, 2, 2 * 60_000 * 17).is_ok());
        assert!(matches!(
            check(&paper, 2, 60_000 * 17),
            Err(ApiError::BudgetExceeded { work: 2_040_000, limit: 1_020_000 })
        ));
    }

    #[test]
    fn the_worst_case_of_a_campaign_takes_the_varied_steps_and_bounds() {
        let spec = |json: &str| CampaignPlan::new(&serde_json::from_str(json).unwrap());
        let plain =
            spec(r#"{"scenario": {"duration": 10}, "variations": [{"path": "/gains/zeta", "values": [30, 50]}]}"#);
        assert_eq!(worst_case(&plain.unwrap()), (10_000 * 17, &[][..]), "no variation of the budget's fields");
        let finer = spec(
            r#"{"scenario": {"duration": 10}, "variations": [{"path": ["/step", "/comm_step"], "values": [0.001, 0.0001]}, {"path": "/duration", "uniform": [5, 20]}], "samples": 1}"#,
        );
        assert_eq!(worst_case(&finer.unwrap()), (200_000 * 17, &[0, 1][..]), "the finest step over the longest draw");
        let normal = spec(r#"{"variations": [{"path": "/duration", "normal": {"mean": 5, "sd": 1}}], "samples": 2}"#);
        assert_eq!(normal.unwrap_err().field, "/variations/0/normal", "refused when the plan is made");
    }
}
