//! The compute budget of one request: integration steps times state size.

use ftc::controller::CONTROLLER_STATES;
use ftc::{rk4, Mode, Scenario};

use crate::error::ApiError;

/// Scalar states integrated per RK4 step: the plant's three plus the controller's.
pub const STATES: u64 = 3 + CONTROLLER_STATES as u64;

/// State-steps the run of `scenario` integrates (RK4 steps, sub-steps included, times [`STATES`]).
pub fn work(scenario: &Scenario) -> u64 {
    let (steps, _) = scenario.grid();
    let substeps = match scenario.mode {
        Mode::Continuous => 1,
        Mode::Sampled => rk4::substeps(scenario.comm_step, scenario.step).0,
    };
    (steps as u64).saturating_mul(substeps as u64).saturating_mul(STATES)
}

/// Checks that `runs` of `scenario` fit in `limit` state-steps.
pub fn check(scenario: &Scenario, runs: u64, limit: u64) -> Result<(), ApiError> {
    let work = work(scenario).saturating_mul(runs);
    if work > limit {
        return Err(ApiError::BudgetExceeded { work, limit });
    }
    Ok(())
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
}
