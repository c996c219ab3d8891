//! A campaign figure: one tracking metric against one varied parameter, successes
//! and failures apart.

use std::str::FromStr;

use super::chart::{Page, Panel, Stroke, Style};
use super::style::DEG;
use super::FigureError;
use crate::campaign::CaseOutcome;
use crate::channels::State;
use crate::metrics::{Metrics, TrackingMetric};
use plotters::style::RGBColor;

/// A case that met the campaign's success criterion.
pub const SUCCESS: Style = Style { label: "success", color: RGBColor(44, 160, 44), stroke: Stroke::Markers(4) };
/// A case that diverged or missed the criterion.
pub const FAILURE: Style = Style { label: "failure", color: RGBColor(214, 39, 40), stroke: Stroke::Markers(4) };

/// Which metric a campaign figure shows: `rms_error`, `max_abs_error` or `iae` of
/// channel `V`, `gamma` or `chi`, written `rms_error.chi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseMetric {
    kind: TrackingMetric,
    channel: State,
}

impl Default for CaseMetric {
    /// RMS heading error, the paper's most telling channel.
    fn default() -> Self {
        Self { kind: TrackingMetric::Rms, channel: State::Chi }
    }
}

impl FromStr for CaseMetric {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let unknown = || {
            let all: Vec<String> = TrackingMetric::ALL
                .iter()
                .flat_map(|k| State::ALL.map(|c| format!("{}.{}", k.name(), c.name())))
                .collect();
            format!("unknown metric `{s}`; known: {}", all.join(", "))
        };
        let (kind, channel) = s.split_once('.').ok_or_else(unknown)?;
        Ok(Self {
            kind: TrackingMetric::ALL.into_iter().find(|k| k.name() == kind).ok_or_else(unknown)?,
            channel: State::named(channel).ok_or_else(unknown)?,
        })
    }
}

impl CaseMetric {
    /// The metric's value in display units (deg for angles).
    fn of(&self, m: &Metrics) -> f64 {
        self.kind.of(m)[self.channel] * self.scale().0
    }

    /// The display unit of the channel (deg for angles) and the factor from SI to it.
    fn scale(&self) -> (f64, &'static str) {
        match self.channel {
            State::V => (1.0, "m/s"),
            State::Gamma | State::Chi => (DEG, "deg"),
        }
    }

    fn axis(&self) -> String {
        let unit = self.scale().1;
        let (label, unit) = match self.kind {
            TrackingMetric::Rms => ("RMS", unit.to_owned()),
            TrackingMetric::MaxAbs => ("max |e|", unit.to_owned()),
            TrackingMetric::Iae => ("IAE", format!("{unit}·s")),
        };
        format!("{label} e_{} ({unit})", self.channel.name())
    }
}

/// The cases' `metric` against the numeric value of the varied parameter `parameter`
/// (a variation's path); invalid cases and non-numeric values are left out and counted
/// in the title.
pub fn campaign(cases: &[CaseOutcome], parameter: &str, metric: CaseMetric) -> Result<String, FigureError> {
    let mut success = Vec::new();
    let mut failure = Vec::new();
    for case in cases {
        let (Some(x), Some(m)) = (case.parameters.get(parameter).and_then(|v| v.as_f64()), &case.metrics) else {
            continue;
        };
        let point = (x, metric.of(m));
        if case.success {
            success.push(point)
        } else {
            failure.push(point)
        }
    }
    let shown = success.len() + failure.len();
    if shown == 0 {
        return Err(FigureError::new(format!("no finished case has a numeric value of `{parameter}`")));
    }
    let (lo, hi) = success
        .iter()
        .chain(&failure)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)));
    let margin = 0.05 * (hi - lo).max(1e-9 * hi.abs()).max(1e-12);
    let mut title = format!("Campaign: {} of {shown} cases succeed", success.len());
    if shown < cases.len() {
        title.push_str(&format!(" ({} not shown)", cases.len() - shown));
    }
    let panel = Panel::new(metric.axis(), 0.0).with(SUCCESS, success).with(FAILURE, failure);
    Page { title, x_label: parameter.to_owned(), x_range: lo - margin..hi + margin, panels: vec![panel] }.to_svg()
}
