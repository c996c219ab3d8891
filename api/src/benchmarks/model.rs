//! What the benchmark endpoints take and answer.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use ftc::benchmark::{BenchDesign, Report, Suite, SuiteCase};
use ftc::ValidationError;

use crate::error::ApiError;

/// A run of the benchmark suite (`benchmarks/suite-v2.json`): what `ftc benchmark
/// [--design ...] [--reduced] [--case ...]` flies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BenchmarkRequest {
    /// The designs to fly, each once (default every one, in report order).
    #[serde(default = "every_design")]
    #[schema(default = json!(["baseline", "paper", "robust"]))]
    pub designs: Vec<BenchDesign>,
    /// The reduced suite: the first flights of each case only.
    #[serde(default)]
    pub reduced: bool,
    /// The suite's cases to fly, by name (default every case, in suite order).
    #[serde(default)]
    pub cases: Vec<String>,
}

fn every_design() -> Vec<BenchDesign> {
    BenchDesign::ALL.to_vec()
}

impl BenchmarkRequest {
    /// The cases of `suite` the request names, in suite order; a 422 naming the field
    /// when a case or design is unknown, given twice, or no design is given.
    pub fn cases<'a>(&self, suite: &'a Suite) -> Result<Vec<&'a SuiteCase>, ApiError> {
        let invalid =
            |field: String, message: String| ApiError::InvalidBenchmark(ValidationError::new(&field, message));
        if self.designs.is_empty() {
            return Err(invalid("/designs".to_owned(), "name at least one design".to_owned()));
        }
        if let Some(i) = (1..self.designs.len()).find(|&i| self.designs[..i].contains(&self.designs[i])) {
            return Err(invalid(format!("/designs/{i}"), format!("`{}` twice", self.designs[i])));
        }
        for (i, name) in self.cases.iter().enumerate() {
            if self.cases[..i].contains(name) {
                return Err(invalid(format!("/cases/{i}"), format!("`{name}` twice")));
            }
            suite.select(std::slice::from_ref(name)).map_err(|e| invalid(format!("/cases/{i}"), e))?;
        }
        suite.select(&self.cases).map_err(|e| invalid("/cases".to_owned(), e))
    }
}

crate::jobs::model::named_summary!(
    /// A benchmark run without its report: what `POST`, the list and the events answer.
    BenchmarkSummary,
    "A benchmark run without its report: what `POST`, the list and the events answer (`progress` counts its flights)."
);

/// A run with its request and, once completed, its report.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct BenchmarkDetail {
    #[serde(flatten)]
    pub summary: BenchmarkSummary,
    pub request: BenchmarkRequest,
    /// The report `ftc benchmark` writes as `report.json` (null until the run completed).
    #[schema(required = true)]
    pub report: Option<Report>,
}

/// One page of the stored benchmark runs, oldest first.
#[derive(Debug, Serialize, ToSchema)]
pub struct BenchmarkList {
    /// Runs stored in all.
    pub total: usize,
    pub offset: usize,
    pub limit: usize,
    pub benchmarks: Vec<BenchmarkSummary>,
}
