//! FTC against the baseline on the tracking panels (the paper's Fig. 2 against Section 4.2).

use super::style::{channel_panels, run_page, BASELINE, FTC, MODEL};
use super::FigureError;
use crate::result::column;
use crate::{ControllerKind, Scenario, SimResult};

/// V (m/s), gamma and chi (deg) of an FTC run and a baseline run of the same
/// scenario overlaid, with the reference model output (the same for both: it depends
/// on the reference input alone) and the fault onsets; a diverged run is marked.
pub fn comparison(ftc: &SimResult, baseline: &SimResult, scenario: &Scenario) -> Result<String, FigureError> {
    let panels = channel_panels(&[(BASELINE, baseline, column::X), (FTC, ftc, column::X), (MODEL, ftc, column::X_M)]);
    run_page("Tracking", scenario, &[(ControllerKind::Ftc, ftc), (ControllerKind::Baseline, baseline)], panels)
}
