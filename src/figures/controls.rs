//! Controls: the commanded actuator inputs with their limits.

use super::chart::Panel;
use super::style::{run_page, signal, time_range, COMMAND, DEG, LIMIT};
use super::FigureError;
use crate::channels::Actuator;
use crate::result::column;
use crate::{Scenario, SimResult};

/// Three stacked panels: thrust T (kN) with T_max, load factor n with ±n_max, bank
/// angle mu (deg); fault onsets and divergence marked.
/// Another plant: one panel per actuator in its display unit.
pub fn controls(result: &SimResult, scenario: &Scenario) -> Result<String, FigureError> {
    let x_range = time_range(scenario);
    let panels = match scenario.plant.uav() {
        Some(plant) => vec![
            Panel::new("T (kN)", 1.0)
                .with_level(LIMIT, plant.t_max * 1e-3, &x_range)
                .with(COMMAND, signal(result, column::U + Actuator::T.index(), 1e-3)),
            Panel::new("n (-)", 0.5)
                .with_level(LIMIT, plant.n_max, &x_range)
                .with_level(LIMIT, -plant.n_max, &x_range)
                .with(COMMAND, signal(result, column::U + Actuator::N.index(), 1.0)),
            Panel::new("μ (deg)", 1.0).with(COMMAND, signal(result, column::U + Actuator::Mu.index(), DEG)),
        ],
        None => scenario
            .plant
            .channels()
            .actuators
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let (unit, scale) = c.display();
                Panel::new(format!("{} ({unit})", c.symbol), 1.0).with(COMMAND, signal(result, column::U + i, scale))
            })
            .collect(),
    };
    run_page("Controls", scenario, &[(scenario.controller, result)], panels)
}
