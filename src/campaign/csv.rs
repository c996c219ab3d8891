//! Per-case rows of a campaign as CSV.

use std::io::{self, Write};

use super::run::{CaseOutcome, CaseStatus};

/// One header line, then one row per case: index, status, success, every varied
/// parameter (by path), the tracking metrics, sigma^ at the end and the divergence time.
pub fn write_csv(cases: &[CaseOutcome], mut out: impl Write) -> io::Result<()> {
    let parameters: Vec<&String> = cases.first().map(|c| c.parameters.keys().collect()).unwrap_or_default();
    let metrics = ["rms_error", "max_abs_error", "iae"];
    let mut header: Vec<String> = ["index", "status", "success"].iter().map(|s| s.to_string()).collect();
    header.extend(parameters.iter().map(|p| p.to_string()));
    for m in metrics {
        header.extend(["V", "gamma", "chi"].iter().map(|c| format!("{m}_{c}")));
    }
    header.extend(["sigma_hat_final_T", "sigma_hat_final_n", "sigma_hat_final_mu", "diverged_at"].map(String::from));
    writeln!(out, "{}", header.iter().map(|h| format!("\"{h}\"")).collect::<Vec<_>>().join(","))?;
    for c in cases {
        let status = match c.status {
            CaseStatus::Completed => "completed",
            CaseStatus::Diverged => "diverged",
            CaseStatus::Invalid => "invalid",
            CaseStatus::Failed => "failed",
        };
        let mut row = vec![c.index.to_string(), status.to_owned(), c.success.to_string()];
        row.extend(parameters.iter().map(|p| c.parameters.get(*p).map_or(String::new(), |v| v.to_string())));
        match &c.metrics {
            Some(m) => {
                for per in [m.rms_error, m.max_abs_error, m.iae] {
                    row.extend([per.v, per.gamma, per.chi].map(|v| v.to_string()));
                }
                let s = &m.sigma_hat_final;
                row.extend([s.t, s.n, s.mu].map(|v| v.to_string()));
            }
            None => row.extend(std::iter::repeat_n(String::new(), 12)),
        }
        row.push(c.diverged_at.map_or(String::new(), |t| t.to_string()));
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}
