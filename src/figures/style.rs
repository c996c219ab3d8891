//! What the figures of a run share: the styles of their series (one per role, so a
//! role looks the same in every figure), the three state channels with their display
//! units, and the pieces read from a result (signals, fault onsets, divergence, title).

use std::ops::Range;

use plotters::style::RGBColor;

use super::chart::{decimate, Marker, Page, Panel, Stroke, Style};
use super::FigureError;
use crate::channels::State;
use crate::metrics::Convergence;
use crate::{ControllerKind, Scenario, SimResult};

/// The measured plant state (and, in the comparison, the FTC run).
pub const STATE: Style = Style { label: "plant state", color: RGBColor(31, 119, 180), stroke: Stroke::Solid(3) };
/// The FTC run in the comparison figure.
pub const FTC: Style = Style { label: "FTC", ..STATE };
/// The baseline run in the comparison figure.
pub const BASELINE: Style =
    Style { label: "baseline (no FTC)", color: RGBColor(255, 127, 14), stroke: Stroke::Solid(2) };
/// The reference model output x_m.
pub const MODEL: Style = Style { label: "reference model", color: RGBColor(0, 0, 0), stroke: Stroke::Solid(1) };
/// The reference input r.
pub const INPUT: Style =
    Style { label: "reference input r", color: RGBColor(140, 140, 140), stroke: Stroke::Dashed(1) };
/// The true LOE factor sigma.
pub const TRUE_SIGMA: Style = Style { label: "true σ", color: RGBColor(0, 0, 0), stroke: Stroke::Solid(3) };
/// The estimate sigma^ of the auxiliary system.
pub const ESTIMATE: Style = Style { label: "estimate σ^", color: RGBColor(44, 160, 44), stroke: Stroke::Solid(2) };
/// The projection bounds sigma_min, sigma_max of the estimate.
pub const BOUND: Style =
    Style { label: "projection bounds", color: RGBColor(140, 140, 140), stroke: Stroke::Dashed(1) };
/// The governed reference command r_gov ([`crate::governor`]), shown when the governor is on.
pub const GOVERNED: Style =
    Style { label: "governed reference r_gov", color: RGBColor(227, 119, 194), stroke: Stroke::Dashed(2) };
/// Where an actuator's fault flag is up ([`crate::fdi`], signals `fault_*`).
pub const FLAG: Style = Style { label: "fault flag up", color: RGBColor(255, 127, 14), stroke: Stroke::Fill(25) };
/// A commanded actuator input.
pub const COMMAND: Style = Style { label: "command", ..STATE };
/// An actuator limit (T_max, ±n_max).
pub const LIMIT: Style = Style { label: "limit", color: RGBColor(214, 39, 40), stroke: Stroke::Dashed(2) };
/// A change of a true LOE factor.
pub const FAULT: Style = Style { label: "fault onset", color: RGBColor(148, 103, 189), stroke: Stroke::Dashed(2) };
/// The time at which a run diverged.
pub const DIVERGED: Style = Style { label: "diverged", color: RGBColor(200, 0, 120), stroke: Stroke::Dashed(2) };

/// The description of the time axis.
pub const TIME_LABEL: &str = "time t (s)";

/// One tracked state and how it is displayed.
pub struct Channel {
    /// The state.
    pub state: State,
    /// Axis description with the display unit.
    pub axis: &'static str,
    /// Factor from the signal's SI unit to the display unit.
    pub scale: f64,
    /// Smallest y span in display units.
    pub min_span: f64,
}

/// V (m/s), gamma and chi (deg), in the paper's order.
pub const CHANNELS: [Channel; 3] = [
    Channel { state: State::V, axis: "V (m/s)", scale: 1.0, min_span: 2.0 },
    Channel { state: State::Gamma, axis: "γ (deg)", scale: DEG, min_span: 1.0 },
    Channel { state: State::Chi, axis: "χ (deg)", scale: DEG, min_span: 1.0 },
];

/// One panel per channel of [`CHANNELS`], each with the `lines`: `(style, run, group)`,
/// `group` the first column of a per-state quantity ([`crate::result::column::X`],
/// `X_M`, `R` ...), drawn in that order in the channel's display unit.
pub fn channel_panels(lines: &[(Style, &SimResult, usize)]) -> Vec<Panel> {
    CHANNELS
        .iter()
        .map(|c| {
            lines.iter().fold(Panel::new(c.axis, c.min_span), |panel, (style, run, group)| {
                panel.with(*style, signal(run, group + c.state.index(), c.scale))
            })
        })
        .collect()
}

/// Radians to degrees.
pub const DEG: f64 = 180.0 / std::f64::consts::PI;

/// The time axis of a scenario's figures: its whole duration, also when a run stopped early.
pub fn time_range(scenario: &Scenario) -> Range<f64> {
    0.0..scenario.duration
}

/// The signal in `column` of `result` (an index of [`crate::result::SIGNALS`], see
/// [`crate::result::column`]) over time, scaled, decimated for drawing.
pub fn signal(result: &SimResult, column: usize, scale: f64) -> Vec<(f64, f64)> {
    decimate(&result.time, result.signals.column(column), scale)
}

/// The spans of time over which the 0/1 signal in `column` of `result` is up: from the
/// first sample at 1 to the first back at 0 (or the last sample), at full resolution.
pub fn up_spans(result: &SimResult, column: usize) -> Vec<(f64, f64)> {
    let flag = result.signals.column(column);
    let mut spans = Vec::new();
    let mut since = None;
    for (t, up) in result.time.iter().zip(flag).map(|(t, f)| (*t, *f > 0.5)) {
        match (since, up) {
            (None, true) => since = Some(t),
            (Some(from), false) => {
                spans.push((from, t));
                since = None;
            }
            _ => {}
        }
    }
    spans.extend(since.zip(result.time.last().copied()));
    spans
}

/// Vertical markers of a run: one per fault onset (the times its true LOE factors
/// change after being constant, named by actuator) and one where it diverged.
pub fn run_markers(result: &SimResult) -> Vec<Marker> {
    let mut onsets: Vec<(f64, Vec<String>)> = Vec::new();
    let c = &result.metrics.sigma_convergence;
    for (actuator, events) in c.iter() {
        let name = format!("σ{}", actuator.symbol());
        for Convergence { fault_at, .. } in events {
            match onsets.iter_mut().find(|(t, _)| (t - fault_at).abs() < 1e-9) {
                Some((_, names)) => names.push(name.clone()),
                None => onsets.push((*fault_at, vec![name.clone()])),
            }
        }
    }
    onsets.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut markers: Vec<Marker> =
        onsets.into_iter().map(|(x, names)| Marker { x, note: names.join(" "), style: FAULT }).collect();
    markers.extend(result.diverged_at.map(|x| Marker { x, note: "diverged".into(), style: DIVERGED }));
    markers
}

/// The page of a scenario's runs: the panels over the scenario's time, each with the
/// runs' markers (see [`run_markers`]); the title names what is shown, the
/// controllers, the preset and the time at which any run diverged.
pub fn run_page(
    what: &str,
    scenario: &Scenario,
    runs: &[(ControllerKind, &SimResult)],
    panels: Vec<Panel>,
) -> Result<String, FigureError> {
    let mut markers: Vec<Marker> = Vec::new();
    for marker in runs.iter().flat_map(|(_, result)| run_markers(result)) {
        if !markers.contains(&marker) {
            markers.push(marker);
        }
    }
    let panels = panels.into_iter().map(|p| p.with_markers(markers.clone())).collect();
    let controllers: Vec<&str> = runs.iter().map(|(kind, _)| controller_name(*kind)).collect();
    let mut title = format!("{what}: {}, preset {}", controllers.join(" vs "), scenario.preset);
    for (kind, result) in runs {
        if let Some(t) = result.diverged_at {
            let who = if runs.len() > 1 { format!("{} ", controller_name(*kind)) } else { String::new() };
            title.push_str(&format!(" — {who}diverged at t = {t:.3} s"));
        }
    }
    Page { title, x_label: TIME_LABEL.into(), x_range: time_range(scenario), panels }.to_svg()
}

fn controller_name(kind: ControllerKind) -> &'static str {
    match kind {
        ControllerKind::Ftc => "FTC",
        ControllerKind::Baseline => "baseline",
    }
}
