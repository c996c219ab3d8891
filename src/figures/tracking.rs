//! Tracking (the paper's Fig. 2 layout): V, gamma, chi with their reference model
//! outputs and reference inputs, fault onsets marked.

use super::style::{channel_panels, run_page, GOVERNED, INPUT, MODEL, STATE};
use super::FigureError;
use crate::result::column;
use crate::{Scenario, SimResult};

/// Three stacked panels V (m/s), gamma and chi (deg): the plant state, the reference
/// model output and the mission's reference input (dashed), with the reference
/// governor on (`gains.governor`) also the governed input `r_gov` the reference model
/// follows (dashed); the fault onsets and, for a run that diverged, its time, as
/// vertical lines.
pub fn tracking(result: &SimResult, scenario: &Scenario) -> Result<String, FigureError> {
    let mut lines = vec![(INPUT, result, column::R)];
    if scenario.gains.governor {
        lines.push((GOVERNED, result, column::R_GOV));
    }
    lines.extend([(STATE, result, column::X), (MODEL, result, column::X_M)]);
    let panels = channel_panels(&lines);
    run_page("Tracking", scenario, &[(scenario.controller, result)], panels)
}
