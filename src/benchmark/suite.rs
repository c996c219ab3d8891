//! The suite document and the designs of this project it scores.
//!
//! A suite is a version string and a list of named cases. Each case is a campaign
//! ([`CampaignSpec`]) whose scenario names no preset and no controller: the design under
//! test supplies those ([`BenchDesign::overlay`]), the case everything else (faults,
//! disturbance, noise, communication step). `reduced` is how many of the case's
//! campaign cases the reduced suite flies: the first ones, which depend on their index
//! only ([`CampaignPlan::case`]).

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::campaign::{CampaignPlan, CampaignSpec};
use crate::error::ValidationError;
use crate::scenario::Mode;

/// The published suite, version `ftc-benchmark/2` (`benchmarks/suite-v2.json`): the cases
/// of version 1 (`benchmarks/suite-v1.json`) unchanged, then the actuator stuck, actuator
/// bias and sensor bias cases.
pub const SUITE: &str = include_str!("../../benchmarks/suite-v2.json");

/// A benchmark suite: its version and its cases, in the order of the reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    /// The version every report names, e.g. `ftc-benchmark/2`.
    pub suite: String,
    /// What the suite measures, in words.
    pub description: String,
    /// The cases, in the order of the reports.
    pub cases: Vec<SuiteCase>,
}

/// One named case: a campaign and the size of its reduced version.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteCase {
    /// The case's name, as the reports key it.
    pub name: String,
    /// What the case flies, in words.
    pub description: String,
    /// How many of the campaign's cases (the first) the reduced suite flies.
    pub reduced: usize,
    /// The campaign the case flies.
    pub campaign: CampaignSpec,
}

/// A design of this project, as the core flies it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "lowercase")]
pub enum BenchDesign {
    /// The paper's design (preset `paper`, controller `ftc`).
    Paper,
    /// The robust design (preset `robust`).
    Robust,
    /// The baseline without FTC (Section 4.1; preset `paper`, controller `baseline`).
    Baseline,
}

impl BenchDesign {
    /// Every design, in the order of the reports.
    pub const ALL: [BenchDesign; 3] = [BenchDesign::Baseline, BenchDesign::Paper, BenchDesign::Robust];

    /// The design's name in the reports (`paper`, `robust`, `baseline`).
    pub fn name(self) -> &'static str {
        match self {
            BenchDesign::Paper => "paper",
            BenchDesign::Robust => "robust",
            BenchDesign::Baseline => "baseline",
        }
    }

    /// What the design sets in a case's scenario: `preset` and `controller`.
    pub fn overlay(self) -> [(&'static str, &'static str); 2] {
        match self {
            BenchDesign::Paper => [("preset", "paper"), ("controller", "ftc")],
            BenchDesign::Robust => [("preset", "robust"), ("controller", "ftc")],
            BenchDesign::Baseline => [("preset", "paper"), ("controller", "baseline")],
        }
    }
}

impl fmt::Display for BenchDesign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BenchDesign {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|d| d.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|d| d.name()).collect();
            format!("unknown design `{s}`; known: {}", names.join(", "))
        })
    }
}

impl Suite {
    /// The published suite ([`SUITE`]).
    pub fn published() -> Self {
        Self::from_json(SUITE).expect("benchmarks/suite-v2.json is a valid suite")
    }

    /// Parses and checks a suite document: unique case names, scenarios without preset
    /// or controller, every case a valid sampled-mode campaign under every design.
    pub fn from_json(text: &str) -> Result<Self, ValidationError> {
        let suite: Suite = serde_json::from_str(text).map_err(|e| ValidationError::new("", e.to_string()))?;
        for (i, case) in suite.cases.iter().enumerate() {
            let field = format!("/cases/{i}");
            if suite.cases[..i].iter().any(|c| c.name == case.name) {
                return Err(ValidationError::new(&format!("{field}/name"), format!("`{}` twice", case.name)));
            }
            if case.reduced == 0 {
                return Err(ValidationError::new(&format!("{field}/reduced"), "must be at least 1"));
            }
            for key in ["preset", "controller"] {
                if case.campaign.scenario.get(key).is_some() {
                    return Err(ValidationError::new(
                        &format!("{field}/campaign/scenario/{key}"),
                        "the design under test sets this",
                    ));
                }
            }
            for design in BenchDesign::ALL {
                let plan = suite.plan(case, design).map_err(|e| {
                    ValidationError::new(&format!("{field}/campaign{}", e.field), format!("{design}: {}", e.message))
                })?;
                if plan.base_scenario().mode != Mode::Sampled {
                    return Err(ValidationError::new(
                        &format!("{field}/campaign/scenario/mode"),
                        "a benchmark case flies the sampled (co-simulation) loop",
                    ));
                }
            }
        }
        Ok(suite)
    }

    /// The campaign of `case` flown by `design`.
    pub fn plan(&self, case: &SuiteCase, design: BenchDesign) -> Result<CampaignPlan, ValidationError> {
        let mut spec = case.campaign.clone();
        let Value::Object(scenario) = &mut spec.scenario else {
            return Err(ValidationError::new("/scenario", "must be a JSON object"));
        };
        for (key, value) in design.overlay() {
            scenario.insert(key.to_owned(), Value::from(value));
        }
        CampaignPlan::new(&spec)
    }

    /// The cases named `names` in suite order (every case when empty), or the unknown name.
    pub fn select(&self, names: &[String]) -> Result<Vec<&SuiteCase>, String> {
        if let Some(unknown) = names.iter().find(|n| !self.cases.iter().any(|c| &c.name == *n)) {
            let known: Vec<&str> = self.cases.iter().map(|c| c.name.as_str()).collect();
            return Err(format!("unknown case `{unknown}`; known: {}", known.join(", ")));
        }
        Ok(self.cases.iter().filter(|c| names.is_empty() || names.contains(&c.name)).collect())
    }
}

impl SuiteCase {
    /// The campaign case indices flown: all of the plan's, or the first `reduced`.
    pub fn indices(&self, plan: &CampaignPlan, reduced: bool) -> Range<usize> {
        0..if reduced { self.reduced.min(plan.len()) } else { plan.len() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_published_suite_is_valid_and_public() {
        let suite = Suite::published();
        assert_eq!(suite.suite, "ftc-benchmark/2");
        let names: Vec<&str> = suite.cases.iter().map(|c| c.name.as_str()).collect();
        for name in [
            "nominal",
            "paper",
            "abrupt-T",
            "abrupt-combined",
            "drift",
            "early",
            "severe",
            "noise",
            "sampled-10ms",
            "stuck-T",
            "stuck-n",
            "stuck-mu",
            "actuator-bias",
            "sensor-bias",
        ] {
            assert!(names.contains(&name), "{name} in {names:?}");
        }
        let severe = suite.cases.iter().find(|c| c.name == "severe").unwrap();
        let plan = suite.plan(severe, BenchDesign::Robust).unwrap();
        assert_eq!(plan.len(), 10);
        assert_eq!(severe.indices(&plan, true), 0..1);
        let s = plan.case(3).scenario.unwrap();
        assert!(s.plant.saturates() && s.gains.m_max == Some(0.3));
        let level = s.faults.n.at(59.0);
        assert!((0.2..0.5).contains(&level), "{level}");
        // Version 2 keeps version 1's cases as they were, and adds the other fault kinds.
        let v1 = Suite::from_json(include_str!("../../benchmarks/suite-v1.json")).unwrap();
        assert_eq!(v1.suite, "ftc-benchmark/1");
        assert_eq!(suite.cases[..v1.cases.len()], v1.cases[..]);
        assert_eq!(suite.cases.len(), v1.cases.len() + 5);
        let stuck = suite.cases.iter().find(|c| c.name == "stuck-mu").unwrap();
        let plan = suite.plan(stuck, BenchDesign::Paper).unwrap();
        let times: Vec<f64> =
            (0..plan.len()).map(|i| plan.case(i).scenario.unwrap().actuator_faults.mu.stuck_at.unwrap()).collect();
        assert!(times.len() == 10 && times.iter().all(|t| (5.0..40.0).contains(t)), "{times:?}");
        let bias = suite.cases.iter().find(|c| c.name == "sensor-bias").unwrap();
        let s = suite.plan(bias, BenchDesign::Robust).unwrap().case(0).scenario.unwrap();
        let chi = s.sensor_faults.chi.bias.as_ref().unwrap();
        let drift = chi.at(40.0);
        assert!(chi.at(10.0) == 0.0 && drift != 0.0 && drift.abs() <= 0.017453, "{drift}");
        assert!((chi.at(30.0) - drift / 2.0).abs() < 1e-15, "a drift from 20 s to 40 s");
    }

    #[test]
    fn bad_suites_name_the_field() {
        let mut doc: Value = serde_json::from_str(SUITE).unwrap();
        doc["cases"][1]["campaign"]["scenario"]["preset"] = "robust".into();
        let err = Suite::from_json(&doc.to_string()).unwrap_err();
        assert_eq!(err.field, "/cases/1/campaign/scenario/preset");
        let mut doc: Value = serde_json::from_str(SUITE).unwrap();
        doc["cases"][2]["campaign"]["scenario"]["mode"] = "continuous".into();
        assert_eq!(Suite::from_json(&doc.to_string()).unwrap_err().field, "/cases/2/campaign/scenario/mode");
        let mut doc: Value = serde_json::from_str(SUITE).unwrap();
        doc["cases"][3]["campaign"]["scenario"]["comm_step"] = (-1.0).into();
        assert_eq!(Suite::from_json(&doc.to_string()).unwrap_err().field, "/cases/3/campaign/scenario/comm_step");
        let mut doc: Value = serde_json::from_str(SUITE).unwrap();
        doc["cases"][12]["campaign"]["scenario"]["actuator_faults"] = serde_json::json!({"T": {"stuck_at": -1}});
        let err = Suite::from_json(&doc.to_string()).unwrap_err();
        assert_eq!(err.field, "/cases/12/campaign/scenario/actuator_faults/T/stuck_at", "{}", err.message);
        assert!(Suite::published().select(&["nope".into()]).unwrap_err().contains("unknown case `nope`"));
    }
}
