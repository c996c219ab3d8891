//! The compute budget of one request: integration steps times state size. The budget
//! says, in the user's terms, what exceeds it ([`Exceeded`]); the error layer only
//! renders that as a problem.

use ftc::campaign::{self, CampaignPlan};
use ftc::controller::CONTROLLER_STATES;
use ftc::Scenario;

/// Scalar states integrated per RK4 step: the plant's three plus the controller's.
pub const STATES: u64 = 3 + CONTROLLER_STATES as u64;

/// State-steps the run of `scenario` integrates (RK4 steps, sub-steps included, times [`STATES`]).
pub fn work(scenario: &Scenario) -> u64 {
    campaign::steps(scenario).saturating_mul(STATES)
}

/// What needs more state-steps than its limit allows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Exceeded {
    /// The field to change: `/duration` of a request, the variation or duration of a campaign.
    pub field: String,
    /// The state-steps needed.
    pub work: u64,
    /// The state-steps allowed.
    pub limit: u64,
    /// Who needs them: "the run", "each case", "its variations give a case that".
    who: &'static str,
    /// What the limit is counted over: "request", "run".
    per: &'static str,
}

impl std::error::Error for Exceeded {}

impl std::fmt::Display for Exceeded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Self { work, limit, who, per, .. } = self;
        write!(
            f,
            "{who} needs {work} state-steps (integration steps x {STATES} states), more than the limit of {limit} per {per}; shorten duration or enlarge step"
        )
    }
}

/// Checks that `runs` of `scenario` fit in `limit` state-steps.
pub fn check(scenario: &Scenario, runs: u64, limit: u64) -> Result<(), Exceeded> {
    let work = work(scenario).saturating_mul(runs);
    if work > limit {
        return Err(Exceeded { field: "/duration".to_owned(), work, limit, who: "the run", per: "request" });
    }
    Ok(())
}

/// Checks that the costliest case of `plan` ([`CampaignPlan::costliest_case`]) fits in
/// `limit` state-steps; the error names the first variation that makes it costlier than
/// the base, else the duration.
pub fn check_cases(plan: &CampaignPlan, limit: u64) -> Result<(), Exceeded> {
    let (steps, varied) = plan.costliest_case();
    let work = steps.saturating_mul(STATES);
    if work <= limit {
        return Ok(());
    }
    let (field, who) = match varied.first() {
        Some(i) => (format!("/variations/{i}"), "its variations give a case that"),
        None => ("/scenario/duration".to_owned(), "each case"),
    };
    Err(Exceeded { field, work, limit, who, per: "run" })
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
        let exceeded = check(&paper, 2, 60_000 * 17).unwrap_err();
        assert_eq!((exceeded.field.as_str(), exceeded.work, exceeded.limit), ("/duration", 2_040_000, 1_020_000));
        assert_eq!(
            exceeded.to_string(),
            "the run needs 2040000 state-steps (integration steps x 17 states), more than the limit of 1020000 per request; shorten duration or enlarge step"
        );
    }

    #[test]
    fn the_costliest_case_of_a_campaign_takes_the_varied_steps_and_bounds() {
        let spec = |json: &str| CampaignPlan::new(&serde_json::from_str(json).unwrap());
        let plain =
            spec(r#"{"scenario": {"duration": 10}, "variations": [{"path": "/gains/zeta", "values": [30, 50]}]}"#);
        let plain = check_cases(&plain.unwrap(), 10_000 * 17 - 1).unwrap_err();
        assert_eq!(
            (plain.field.as_str(), plain.work),
            ("/scenario/duration", 10_000 * 17),
            "no variation of the budget's fields"
        );
        assert!(plain.to_string().starts_with("each case needs 170000 state-steps"), "{plain}");
        let finer = spec(
            r#"{"scenario": {"duration": 10}, "variations": [{"path": ["/step", "/comm_step"], "values": [0.001, 0.0001]}, {"path": "/duration", "uniform": [5, 20]}], "samples": 1}"#,
        )
        .unwrap();
        assert!(check_cases(&finer, 200_000 * 17).is_ok(), "the finest step over the longest draw fits exactly");
        let finer = check_cases(&finer, 200_000 * 17 - 1).unwrap_err();
        assert_eq!((finer.field.as_str(), finer.work), ("/variations/0", 200_000 * 17));
        assert!(finer.to_string().ends_with("per run; shorten duration or enlarge step"), "{finer}");
        let normal = spec(r#"{"variations": [{"path": "/duration", "normal": {"mean": 5, "sd": 1}}], "samples": 2}"#);
        assert_eq!(normal.unwrap_err().field, "/variations/0/normal", "refused when the plan is made");
    }
}
