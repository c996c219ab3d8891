//! The benchmark figure: per case of a [`Report`], each design's success rate, RMS
//! heading error and worst recovery time, one marker per design and case.

use plotters::style::RGBColor;

use super::chart::{Page, Panel, Stroke, Style};
use super::style::DEG;
use super::FigureError;
use crate::benchmark::{BenchDesign, CaseScore, Report};

/// The markers of a design: our designs by name, anything else as the controller under test.
fn style(name: &str) -> Style {
    let (label, color) = match name.parse::<BenchDesign>() {
        Ok(BenchDesign::Baseline) => ("baseline", RGBColor(255, 127, 14)),
        Ok(BenchDesign::Paper) => ("paper", RGBColor(31, 119, 180)),
        Ok(BenchDesign::Robust) => ("robust", RGBColor(44, 160, 44)),
        Err(_) => ("controller under test", RGBColor(148, 103, 189)),
    };
    Style { label, color, stroke: Stroke::Markers(5) }
}

/// A case's score on one panel of the figure (none when the case has no such score).
type CaseMetric = fn(&CaseScore) -> Option<f64>;

/// The figure of `report`: x is the case's number in the suite (from 1).
pub fn benchmark(report: &Report) -> Result<String, FigureError> {
    let metrics: [(&str, f64, CaseMetric); 3] = [
        ("success rate (%)", 10.0, |c| Some(100.0 * c.success_rate)),
        ("RMS e_χ (deg)", 0.01, |c| c.rms_error.map(|e| e.chi * DEG)),
        ("worst recovery (s)", 1.0, |c| c.recovery.worst),
    ];
    let panels = metrics
        .iter()
        .map(|(label, span, metric)| {
            report.designs.iter().fold(Panel::new(*label, *span), |panel, (name, design)| {
                let points = (report.case_names.iter().enumerate())
                    .filter_map(|(i, case)| Some(((i + 1) as f64, metric(design.cases.get(case)?)?)))
                    .collect();
                panel.with(style(name), points)
            })
        })
        .collect();
    Page {
        title: format!("{}: {}", report.suite, report.case_names.join(", ")),
        x_label: "case (number in the suite)".into(),
        x_range: 0.5..report.case_names.len() as f64 + 0.5,
        panels,
    }
    .to_svg()
}
