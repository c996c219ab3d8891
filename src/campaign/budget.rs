//! The compute a campaign asks for, bounded before it runs: the integration steps of its
//! costliest case, over every value its variations can give the fields the steps depend on.

use serde_json::Value;

use super::{CampaignSpec, Distribution};
use crate::{rk4, Mode, Scenario, ValidationError};

/// The scenario fields [`steps`] depends on.
const STEP_FIELDS: [&str; 6] = ["/duration", "/step", "/comm_step", "/mode", "/solver", "/output_interval"];

/// Integration steps of one run of `scenario`: its grid's steps, times the RK4 sub-steps of
/// a communication step in sampled mode.
pub fn steps(scenario: &Scenario) -> u64 {
    let (grid, _) = scenario.grid();
    let substeps = match scenario.mode {
        Mode::Continuous => 1,
        Mode::Sampled => rk4::substeps(scenario.comm_step, scenario.step).0,
    };
    (grid as u64).saturating_mul(substeps as u64)
}

/// The most [`steps`] one case of `spec` integrates, and the indices of the variations that
/// set the fields it depends on: the base scenario with every combination of the values
/// those variations give (each grid value, both bounds of a uniform draw). A combination
/// that makes the scenario invalid is skipped (its cases run as `invalid`). A normal draw
/// of such a field has no bound: an error naming the variation.
pub fn costliest_case(spec: &CampaignSpec) -> Result<(u64, Vec<usize>), ValidationError> {
    let base = Scenario::complete(spec.scenario.clone())?;
    let mut choices: Vec<(usize, Vec<Value>)> = Vec::new();
    for (i, variation) in spec.variations.iter().enumerate() {
        if !variation.path.as_slice().iter().any(|p| STEP_FIELDS.contains(&p.as_str())) {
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
            let steps = steps(&scenario);
            if steps > worst.0 {
                worst = (steps, choices.iter().map(|(i, _)| *i).collect());
            }
        }
    }
    Ok(worst)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(json: &str) -> CampaignSpec {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn a_run_takes_its_grid_steps_times_the_substeps() {
        assert_eq!(steps(&Scenario::preset("paper").unwrap()), 60_000);
        let bounded = Scenario::preset("paper-sampled-bounded").unwrap();
        assert_eq!(steps(&bounded), 6_000 * 10, "10 ms communication steps of ten 1 ms sub-steps");
    }

    #[test]
    fn the_costliest_case_takes_the_varied_steps_and_bounds() {
        let plain =
            spec(r#"{"scenario": {"duration": 10}, "variations": [{"path": "/gains/zeta", "values": [30, 50]}]}"#);
        assert_eq!(costliest_case(&plain).unwrap(), (10_000, vec![]), "no variation of the steps' fields");
        let finer = spec(
            r#"{"scenario": {"duration": 10}, "variations": [{"path": ["/step", "/comm_step"], "values": [0.001, 0.0001]}, {"path": "/duration", "uniform": [5, 20]}]}"#,
        );
        assert_eq!(costliest_case(&finer).unwrap(), (200_000, vec![0, 1]), "the finest step over the longest draw");
        let normal = spec(r#"{"variations": [{"path": "/duration", "normal": {"mean": 5, "sd": 1}}], "samples": 2}"#);
        assert_eq!(costliest_case(&normal).unwrap_err().field, "/variations/0/normal");
    }
}
