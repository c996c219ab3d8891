//! Per-case rows of a campaign as CSV.

use std::io::{self, Write};

use super::run::CaseOutcome;
use super::table::case_table;

/// One header line, then one row per case, the columns of [`case_table`].
pub fn write_csv(cases: &[CaseOutcome], mut out: impl Write) -> io::Result<()> {
    let table = case_table(cases);
    writeln!(out, "{}", table.iter().map(|(h, _)| format!("\"{h}\"")).collect::<Vec<_>>().join(","))?;
    for i in 0..cases.len() {
        writeln!(out, "{}", table.iter().map(|(_, column)| column.csv(i)).collect::<Vec<_>>().join(","))?;
    }
    Ok(())
}
