//! A campaign figure: one tracking metric against one varied parameter, successes
//! and failures apart.

use std::str::FromStr;

use super::chart::{Page, Panel, Stroke, Style};
use super::style::DEG;
use super::FigureError;
use crate::campaign::CaseOutcome;
use crate::metrics::{Metrics, PerState};
use plotters::style::RGBColor;

/// A case that met the campaign's success criterion.
pub const SUCCESS: Style = Style { label: "success", color: RGBColor(44, 160, 44), stroke: Stroke::Markers(4) };
/// A case that diverged or missed the criterion.
pub const FAILURE: Style = Style { label: "failure", color: RGBColor(214, 39, 40), stroke: Stroke::Markers(4) };

/// Which metric a campaign figure shows: `rms_error`, `max_abs_error` or `iae` of
/// channel `V`, `gamma` or `chi`, written `rms_error.chi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseMetric {
    kind: usize,
    channel: usize,
}

const KINDS: [&str; 3] = ["rms_error", "max_abs_error", "iae"];
const CHANNELS: [(&str, &str, f64); 3] = [("V", "m/s", 1.0), ("gamma", "deg", DEG), ("chi", "deg", DEG)];

impl Default for CaseMetric {
    /// RMS heading error, the paper's most telling channel.
    fn default() -> Self {
        Self { kind: 0, channel: 2 }
    }
}

impl FromStr for CaseMetric {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let unknown = || {
            let all: Vec<String> =
                KINDS.iter().flat_map(|k| CHANNELS.iter().map(move |(c, ..)| format!("{k}.{c}"))).collect();
            format!("unknown metric `{s}`; known: {}", all.join(", "))
        };
        let (kind, channel) = s.split_once('.').ok_or_else(unknown)?;
        Ok(Self {
            kind: KINDS.iter().position(|k| *k == kind).ok_or_else(unknown)?,
            channel: CHANNELS.iter().position(|(c, ..)| *c == channel).ok_or_else(unknown)?,
        })
    }
}

impl CaseMetric {
    /// The metric's value in display units (deg for angles).
    fn of(&self, m: &Metrics) -> f64 {
        let per: &PerState = [&m.rms_error, &m.max_abs_error, &m.iae][self.kind];
        let (_, _, scale) = CHANNELS[self.channel];
        [per.v, per.gamma, per.chi][self.channel] * scale
    }

    fn axis(&self) -> String {
        let (channel, unit, _) = CHANNELS[self.channel];
        let unit = if self.kind == 2 { format!("{unit}·s") } else { unit.to_owned() };
        format!("{} e_{channel} ({unit})", ["RMS", "max |e|", "IAE"][self.kind])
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
