//! Tracking (the paper's Fig. 2 layout): V, gamma, chi with their reference model
//! outputs and reference inputs, fault onsets marked.

use super::style::{channel_panels, run_page, INPUT, MODEL, STATE};
use super::FigureError;
use crate::result::column;
use crate::{Scenario, SimResult};

/// Three stacked panels V (m/s), gamma and chi (deg): the plant state, the reference
/// model output and the reference input (dashed); the fault onsets and, for a run
/// that diverged, its time, as vertical lines.
pub fn tracking(result: &SimResult, scenario: &Scenario) -> Result<String, FigureError> {
    let panels =
        channel_panels(&[(INPUT, result, column::R), (STATE, result, column::X), (MODEL, result, column::X_M)]);
    run_page("Tracking", scenario, &[(scenario.controller, result)], panels)
}
