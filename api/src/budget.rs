//! The compute budget of one request: integration steps times state size.

use serde_json::Value;

use ftc::campaign::{CampaignSpec, Distribution};
use ftc::controller::CONTROLLER_STATES;
use ftc::{rk4, Mode, Scenario, ValidationError};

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

/// The scenario fields [`work`] depends on.
const WORK_FIELDS: [&str; 6] = ["/duration", "/step", "/comm_step", "/mode", "/solver", "/output_interval"];

/// The most state-steps one case of `spec` integrates: its base scenario with every
/// combination of the values its variations give the fields of [`WORK_FIELDS`] (each grid
/// value, both bounds of a uniform draw), and the variations that set that case's fields.
/// A combination that makes the scenario invalid is skipped (its cases run as `invalid`).
/// A normal draw of such a field has no bound: an error naming the variation.
pub fn worst_case(spec: &CampaignSpec) -> Result<(u64, Vec<usize>), ValidationError> {
    let base = Scenario::complete(spec.scenario.clone())?;
    let mut choices: Vec<(usize, Vec<Value>)> = Vec::new();
    for (i, variation) in spec.variations.iter().enumerate() {
        if !variation.path.as_slice().iter().any(|p| WORK_FIELDS.contains(&p.as_str())) {
            continue;
        }
        let field = format!("/variations/{i}");
        let values =
            match variation.distribution(&field)? {
                Distribution::Grid(values) => values,
                Distribution::Uniform(lo, hi) => vec![Value::from(lo), Value::from(hi)],
                Distribution::Normal(_) => return Err(ValidationError::new(
                    &format!("{field}/normal"),
                    "a normal draw of a field the compute budget depends on has no bound; use `uniform` or `values`",
                )),
            };
        choices.push((i, values));
    }
    let mut worst = (0, Vec::new());
    let combinations = choices.iter().map(|(_, values)| values.len()).product::<usize>();
    for mut k in 0..combinations {
        let mut document = Value::Object(base.clone());
        for (i, values) in &choices {
            let value = &values[k % values.len()];
            k /= values.len();
            for path in spec.variations[*i].path.as_slice() {
                if let Some(slot) = document.pointer_mut(path) {
                    *slot = value.clone();
                }
            }
        }
        let Value::Object(document) = document else { unreachable!("the base is an object") };
        if let Ok(scenario) = Scenario::from_complete(document) {
            let work = work(&scenario);
            if work > worst.0 {
                worst = (work, choices.iter().map(|(i, _)| *i).collect());
            }
        }
    }
    Ok(worst)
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
        let spec = |json: &str| serde_json::from_str::<CampaignSpec>(json).unwrap();
        let plain =
            spec(r#"{"scenario": {"duration": 10}, "variations": [{"path": "/gains/zeta", "values": [30, 50]}]}"#);
        assert_eq!(worst_case(&plain).unwrap(), (10_000 * 17, vec![]), "no variation of the budget's fields");
        let finer = spec(
            r#"{"scenario": {"duration": 10}, "variations": [{"path": ["/step", "/comm_step"], "values": [0.001, 0.0001]}, {"path": "/duration", "uniform": [5, 20]}]}"#,
        );
        assert_eq!(worst_case(&finer).unwrap(), (200_000 * 17, vec![0, 1]), "the finest step over the longest draw");
        let normal = spec(r#"{"variations": [{"path": "/duration", "normal": {"mean": 5, "sd": 1}}], "samples": 2}"#);
        assert_eq!(worst_case(&normal).unwrap_err().field, "/variations/0/normal");
    }
}
