//! The per-case table of a campaign, one typed column per field: what the CSV and the
//! Arrow listings of the cases both render.

use serde_json::Value;

use super::aggregate::{channel_name, metric_channels};
use super::run::{CaseOutcome, CaseStatus};
use crate::channels::Actuator;

/// One column of the case table, one entry per case.
#[derive(Debug, Clone, PartialEq)]
pub enum Column<'a> {
    /// An index per case (the case's index).
    Index(Vec<u64>),
    /// A fixed name per case (its status).
    Text(Vec<&'static str>),
    /// A yes or no per case (its success).
    Flag(Vec<bool>),
    /// A number per case; `None` where the case has none (an invalid case's metrics).
    Number(Vec<Option<f64>>),
    /// The value a varied parameter took (a number, a string, ...).
    Value(Vec<Option<&'a Value>>),
}

/// The columns: index, status, success, every varied parameter (by path), the tracking
/// metrics (`rms_error_V`, ...), sigma^ at the end and the divergence time.
pub fn case_table(cases: &[CaseOutcome]) -> Vec<(String, Column<'_>)> {
    let mut table = vec![
        ("index".to_owned(), Column::Index(cases.iter().map(|c| c.index as u64).collect())),
        ("status".to_owned(), Column::Text(cases.iter().map(|c| status(c.status)).collect())),
        ("success".to_owned(), Column::Flag(cases.iter().map(|c| c.success).collect())),
    ];
    let parameters: Vec<&String> = cases.first().map(|c| c.parameters.keys().collect()).unwrap_or_default();
    for p in parameters {
        table.push((p.clone(), Column::Value(cases.iter().map(|c| c.parameters.get(p)).collect())));
    }
    let metric = |name: String, value: &dyn Fn(&crate::metrics::Metrics) -> f64| {
        (name, Column::Number(cases.iter().map(|c| c.metrics.as_ref().map(value)).collect()))
    };
    for (kind, state) in metric_channels() {
        table.push(metric(channel_name((kind, state)), &|m| kind.of(m)[state]));
    }
    for a in Actuator::ALL {
        table.push(metric(format!("sigma_hat_final_{}", a.name()), &|m| m.sigma_hat_final[a]));
    }
    table.push(("diverged_at".to_owned(), Column::Number(cases.iter().map(|c| c.diverged_at).collect())));
    table
}

fn status(s: CaseStatus) -> &'static str {
    match s {
        CaseStatus::Completed => "completed",
        CaseStatus::Diverged => "diverged",
        CaseStatus::Invalid => "invalid",
        CaseStatus::Failed => "failed",
    }
}

impl Column<'_> {
    /// Entry `i` as CSV text (empty where there is none).
    pub fn csv(&self, i: usize) -> String {
        match self {
            Column::Index(v) => v[i].to_string(),
            Column::Text(v) => v[i].to_owned(),
            Column::Flag(v) => v[i].to_string(),
            Column::Number(v) => v[i].map_or(String::new(), |x| x.to_string()),
            Column::Value(v) => v[i].map_or(String::new(), Value::to_string),
        }
    }
}
