//! The benchmark report as people read it: a Markdown table per design and a
//! self-contained HTML page (the tables, the cases and the scorecard figure as inline SVG,
//! no network).

use std::fmt::Write as _;

use super::report::{DesignReport, Report};
use super::scorecard::{CaseScore, EventTimes, FdiScore};
use super::suite::Suite;
use crate::figures::style::DEG;
use crate::figures::{self, FigureError};
use crate::metrics::PerActuator;

fn number(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or("–".to_owned(), |v| format!("{:.*}", digits, v * scale))
}

/// The headline columns: header, and the cell of a case score.
type Column = (&'static str, fn(&CaseScore) -> String);

const COLUMNS: [Column; 12] = [
    ("success", |c| format!("{:.0} % of {}", 100.0 * c.success_rate, c.flights)),
    ("RMS e_V (m/s)", |c| number(c.rms_error.map(|e| e.v), 1.0, 3)),
    ("RMS e_γ (deg)", |c| number(c.rms_error.map(|e| e.gamma), DEG, 4)),
    ("RMS e_χ (deg)", |c| number(c.rms_error.map(|e| e.chi), DEG, 4)),
    ("peak e_χ (deg)", |c| number(c.max_abs_error.map(|e| e.chi), DEG, 3)),
    ("σ^ converged, worst (s)", |c| c.loe_convergence.as_ref().map_or("–".to_owned(), events)),
    ("final |σ^-σ|", |c| number(c.loe_final_error.as_ref().map(|e| e.t.max(e.n).max(e.mu)), 1.0, 3)),
    ("recovered, worst (s)", |c| {
        format!("{}/{}, {}", c.recovery.settled, c.recovery.events, number(c.recovery.worst, 1.0, 2))
    }),
    ("at a limit", |c| number(c.saturation.as_ref().map(|s| s.t.max(s.n).max(s.mu)), 100.0, 1) + " %"),
    ("smallest σ flown", |c| number(c.min_effectiveness.as_ref().map(|s| s.t.min(s.n).min(s.mu)), 1.0, 2)),
    ("faults flagged, worst (s)", |c| fdi_cell(c, |f| events(&f.detection))),
    ("isolated, wrong, false flags", |c| {
        fdi_cell(c, |f| {
            let detected = f.detection.t.settled + f.detection.n.settled + f.detection.mu.settled;
            format!("{}/{detected}, {}, {}", f.isolated, f.wrong_actuator, f.false_alarms)
        })
    }),
];

/// A cell of the fault flags' score: "–" without a completed flight, "not reported"
/// when the controller has no `fault_*` outputs.
fn fdi_cell(c: &CaseScore, cell: impl Fn(&FdiScore) -> String) -> String {
    match &c.fdi {
        Some(f) => cell(f),
        None if c.completed == 0 => "–".to_owned(),
        None => "not reported".to_owned(),
    }
}

/// Events of the three actuators: settled of all, and the worst time to settle.
fn events(e: &PerActuator<EventTimes>) -> String {
    let [t, n, mu] = [&e.t, &e.n, &e.mu];
    let settled = t.settled + n.settled + mu.settled;
    let events = t.events + n.events + mu.events;
    let worst = [t.worst, n.worst, mu.worst].into_iter().flatten().reduce(f64::max);
    format!("{settled}/{events}, {}", number(worst, 1.0, 2))
}

impl Report {
    /// The rows of one design's table: each case in suite order.
    fn rows(&self, design: &DesignReport) -> Vec<(String, Vec<String>)> {
        self.case_names
            .iter()
            .filter_map(|name| {
                design.cases.get(name).map(|c| (name.clone(), COLUMNS.iter().map(|(_, f)| f(c)).collect()))
            })
            .collect()
    }

    fn heading(&self) -> String {
        format!(
            "suite {}{}, commit {}, {} cores",
            self.suite,
            if self.reduced { " (reduced)" } else { "" },
            self.commit,
            self.cores
        )
    }

    /// The headline tables as Markdown, one per design.
    pub fn markdown(&self) -> String {
        let mut md = format!("# Benchmark scorecard\n\n{}\n", self.heading());
        for (name, design) in &self.designs {
            let _ = writeln!(
                md,
                "\n## {name}\n\n{} of {} flights successful ({:.1} %), {} of {} cases passed.\n",
                design.successes,
                design.flights,
                100.0 * design.success_rate,
                design.cases_passed,
                design.cases.len()
            );
            md.push_str("| case | ");
            md.push_str(&COLUMNS.map(|(h, _)| h).join(" | "));
            md.push_str(" |\n|---|");
            md.push_str(&"---|".repeat(COLUMNS.len()));
            md.push('\n');
            for (case, cells) in self.rows(design) {
                let _ = writeln!(md, "| {case} | {} |", cells.join(" | "));
            }
        }
        md
    }

    /// A self-contained HTML page: the tables and the scorecard figure (inline SVG).
    pub fn html(&self, suite: &Suite) -> Result<String, FigureError> {
        let svg = figures::benchmark(self)?;
        let mut html = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Benchmark scorecard</title>\n\
             <style>body{{font-family:sans-serif;margin:2em;max-width:1100px}}table{{border-collapse:collapse;margin:1em 0}}\
             th,td{{border:1px solid #ccc;padding:.25em .5em;text-align:right}}th:first-child,td:first-child{{text-align:left}}\
             caption{{text-align:left;font-weight:bold}}</style>\n</head>\n<body>\n<h1>Benchmark scorecard</h1>\n<p>{}</p>\n",
            escape(&self.heading())
        );
        let _ = writeln!(html, "<p>{}</p>", escape(&suite.description));
        for (name, design) in &self.designs {
            let _ = writeln!(
                html,
                "<table>\n<caption>{} — {:.1} % of {} flights, {} of {} cases passed</caption>\n<tr><th>case</th>{}</tr>",
                escape(name),
                100.0 * design.success_rate,
                design.flights,
                design.cases_passed,
                design.cases.len(),
                COLUMNS.iter().map(|(h, _)| format!("<th>{}</th>", escape(h))).collect::<String>()
            );
            for (case, cells) in self.rows(design) {
                let _ = writeln!(
                    html,
                    "<tr><td>{}</td>{}</tr>",
                    escape(&case),
                    cells.iter().map(|c| format!("<td>{}</td>", escape(c))).collect::<String>()
                );
            }
            html.push_str("</table>\n");
        }
        html.push_str("<h2>Cases</h2>\n<ol>\n");
        for case in suite.cases.iter().filter(|c| self.case_names.contains(&c.name)) {
            let _ = writeln!(html, "<li><b>{}</b>: {}</li>", escape(&case.name), escape(&case.description));
        }
        html.push_str("</ol>\n");
        html.push_str(svg.trim_start_matches(|c| c != '<'));
        html.push_str("\n</body>\n</html>\n");
        Ok(html)
    }
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
