//! Estimates: sigma^ of the auxiliary system against the true LOE factor, per actuator.

use super::chart::Panel;
use super::style::{run_page, signal, time_range, up_spans, BOUND, ESTIMATE, FLAG, TRUE_SIGMA};
use super::FigureError;
use crate::channels::PerActuator;
use crate::result::column;
use crate::{Scenario, SimResult};

/// Three stacked panels (thrust T, load factor n, bank angle mu): the true LOE factor,
/// its estimate sigma^ and the estimate's projection bounds, a band where the
/// actuator's fault flag is up (`fault_*`, [`crate::fdi`]); fault onsets and divergence
/// marked.
pub fn estimates(result: &SimResult, scenario: &Scenario) -> Result<String, FigureError> {
    let x_range = time_range(scenario);
    let gains = &scenario.gains;
    let axes =
        PerActuator {
            t: "σT of the thrust T (-)", n: "σn of the load factor n (-)", mu: "σμ of the bank angle μ (-)"
        };
    let panels = axes
        .iter()
        .map(|(actuator, axis)| {
            let i = actuator.index();
            Panel::new(*axis, 0.2)
                .with_bands(FLAG, up_spans(result, column::FAULT + i))
                .with_level(BOUND, gains.sigma_min[i], &x_range)
                .with_level(BOUND, gains.sigma_max[i], &x_range)
                .with(TRUE_SIGMA, signal(result, column::SIGMA + i, 1.0))
                .with(ESTIMATE, signal(result, column::SIGMA_HAT + i, 1.0))
        })
        .collect();
    run_page("LOE estimates", scenario, &[(scenario.controller, result)], panels)
}
