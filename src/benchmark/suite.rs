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

/// The suite of version `ftc-benchmark/1`, as published in `benchmarks/suite-v1.json`.
pub const SUITE_V1: &str = include_str!("../../benchmarks/suite-v1.json");

/// A benchmark suite: its version and its cases, in the order of the reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    /// The version every report names, e.g. `ftc-benchmark/1`.
    pub suite: String,
    pub description: String,
    pub cases: Vec<SuiteCase>,
}

/// One named case: a campaign and the size of its reduced version.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteCase {
    pub name: String,
    pub description: String,
    /// How many of the campaign's cases (the first) the reduced suite flies.
    pub reduced: usize,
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
    /// The published suite ([`SUITE_V1`]).
    pub fn v1() -> Self {
        Self::from_json(SUITE_V1).expect("benchmarks/suite-v1.json is a valid suite")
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
            // The flights model the loss of effectiveness only: a fault of another kind
            // would be flown without it, so it is refused rather than ignored.
            for key in ["actuator_faults", "sensor_faults"] {
                let varied = case.campaign.variations.iter().position(|v| {
                    v.path.as_slice().iter().any(|p| p == &format!("/{key}") || p.starts_with(&format!("/{key}/")))
                });
                let field = match (case.campaign.scenario.get(key), varied) {
                    (Some(_), _) => format!("{field}/campaign/scenario/{key}"),
                    (None, Some(v)) => format!("{field}/campaign/variations/{v}/path"),
                    (None, None) => continue,
                };
                return Err(ValidationError::new(
                    &field,
                    format!("the benchmark's flights do not model `{key}` (suite {}); a case may vary the loss of effectiveness, noise, steps and gains", suite.suite),
                ));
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
        let suite = Suite::v1();
        assert_eq!(suite.suite, "ftc-benchmark/1");
        let names: Vec<&str> = suite.cases.iter().map(|c| c.name.as_str()).collect();
        for name in
            ["nominal", "paper", "abrupt-T", "abrupt-combined", "drift", "early", "severe", "noise", "sampled-10ms"]
        {
            assert!(names.contains(&name), "{name} in {names:?}");
        }
        let severe = suite.cases.iter().find(|c| c.name == "severe").unwrap();
        let plan = suite.plan(severe, BenchDesign::Robust).unwrap();
        assert_eq!(plan.len(), 10);
        assert_eq!(severe.indices(&plan, true), 0..1);
        let s = plan.case(3).scenario.unwrap();
        assert!(s.plant.saturate && s.gains.m_max == Some(0.3));
        let level = s.faults.n.at(59.0);
        assert!((0.2..0.5).contains(&level), "{level}");
    }

    #[test]
    fn bad_suites_name_the_field() {
        let mut doc: Value = serde_json::from_str(SUITE_V1).unwrap();
        doc["cases"][1]["campaign"]["scenario"]["preset"] = "robust".into();
        let err = Suite::from_json(&doc.to_string()).unwrap_err();
        assert_eq!(err.field, "/cases/1/campaign/scenario/preset");
        let mut doc: Value = serde_json::from_str(SUITE_V1).unwrap();
        doc["cases"][2]["campaign"]["scenario"]["mode"] = "continuous".into();
        assert_eq!(Suite::from_json(&doc.to_string()).unwrap_err().field, "/cases/2/campaign/scenario/mode");
        let mut doc: Value = serde_json::from_str(SUITE_V1).unwrap();
        doc["cases"][3]["campaign"]["scenario"]["comm_step"] = (-1.0).into();
        assert_eq!(Suite::from_json(&doc.to_string()).unwrap_err().field, "/cases/3/campaign/scenario/comm_step");
        let mut doc: Value = serde_json::from_str(SUITE_V1).unwrap();
        doc["cases"][4]["campaign"]["scenario"]["actuator_faults"] = serde_json::json!({"n": {"stuck_at": [20, 2]}});
        assert_eq!(Suite::from_json(&doc.to_string()).unwrap_err().field, "/cases/4/campaign/scenario/actuator_faults");
        let mut doc: Value = serde_json::from_str(SUITE_V1).unwrap();
        doc["cases"][0]["campaign"]["variations"] =
            serde_json::json!([{"path": "/sensor_faults/chi/bias", "values": [[0, 0.01]]}]);
        let err = Suite::from_json(&doc.to_string()).unwrap_err();
        assert_eq!(err.field, "/cases/0/campaign/variations/0/path");
        assert!(err.message.contains("do not model `sensor_faults`"), "{}", err.message);
        assert!(Suite::v1().select(&["nope".into()]).unwrap_err().contains("unknown case `nope`"));
    }
}
