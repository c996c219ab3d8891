//! SVG figures of simulation results in the paper's layout (plotters, SVG backend).
//!
//! - [`tracking`]: V, gamma, chi against their reference model outputs (Fig. 2 layout);
//! - [`estimates`]: the LOE estimates sigma^ against the true sigma;
//! - [`controls`]: the commanded T, n, mu with their limits;
//! - [`comparison`]: FTC and baseline overlaid on the tracking panels;
//! - [`campaign`]: a campaign's metric against a varied parameter, successes and failures apart;
//! - [`benchmark`]: a benchmark report's success rate, heading error and recovery per case and design.
//!
//! Each renders a [`chart::Page`] of [`chart::WIDTH`] x [`chart::HEIGHT`] px; lines are
//! decimated to at most [`chart::MAX_POINTS`] points.
//! [`Figure::render`] runs a scenario and draws one figure of it.

mod benchmark;
mod campaign;
pub mod chart;
mod comparison;
mod controls;
mod estimates;
pub mod style;
mod tracking;

use std::fmt;
use std::str::FromStr;

use plotters::drawing::DrawingAreaErrorKind;
use serde::{Deserialize, Serialize};

pub use benchmark::benchmark;
pub use campaign::{campaign, CaseMetric};
pub use comparison::comparison;
pub use controls::controls;
pub use estimates::estimates;
pub use tracking::tracking;

use crate::{ControllerKind, Scenario};

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("drawing the figure: {0}")]
pub struct FigureError(String);

impl FigureError {
    /// A figure that could not be drawn, for `message`.
    pub fn new(message: impl Into<String>) -> Self {
        Self(message.into())
    }
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for FigureError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Self(e.to_string())
    }
}

/// The figures of one scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "lowercase")]
pub enum Figure {
    /// [`tracking`] of the scenario's controller.
    Tracking,
    /// [`estimates`] of the scenario's controller.
    Estimates,
    /// [`controls`] of the scenario's controller.
    Controls,
    /// [`comparison`] of the scenario run with FTC and with the baseline.
    Comparison,
}

impl Figure {
    /// Every figure, in the order of the docs.
    pub const ALL: [Figure; 4] = [Figure::Tracking, Figure::Estimates, Figure::Controls, Figure::Comparison];

    /// The figure's name (`tracking`, ...), as in JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Figure::Tracking => "tracking",
            Figure::Estimates => "estimates",
            Figure::Controls => "controls",
            Figure::Comparison => "comparison",
        }
    }

    /// Runs `scenario` (for the comparison with each controller, whatever the
    /// scenario's) and draws this figure of it as an SVG document.
    pub fn render(self, scenario: &Scenario) -> Result<String, FigureError> {
        let with = |controller| crate::simulate(&Scenario { controller, ..scenario.clone() });
        match self {
            Figure::Tracking => tracking(&crate::simulate(scenario), scenario),
            Figure::Estimates => estimates(&crate::simulate(scenario), scenario),
            Figure::Controls => controls(&crate::simulate(scenario), scenario),
            Figure::Comparison => comparison(&with(ControllerKind::Ftc), &with(ControllerKind::Baseline), scenario),
        }
    }
}

impl fmt::Display for Figure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Figure {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Figure::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Figure::ALL.iter().map(|f| f.name()).collect();
            format!("unknown figure `{s}`; known: {}", names.join(", "))
        })
    }
}
