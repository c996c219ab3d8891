//! `POST /v1/plots`: one SVG figure of a posted scenario.

use axum::extract::State;
use axum::response::Response;
use serde::Deserialize;
use utoipa::IntoParams;

use ftc::figures::Figure;

use crate::budget;
use crate::encode;
use crate::error::ApiError;
use crate::extract::{ResultFormat, ScenarioJson};
use crate::openapi::{ScenarioDocument, ScenarioProblems};
use crate::params::Params;
use crate::state::AppState;

/// Which figure to draw.
#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct PlotParams {
    /// `tracking` (V, gamma, chi and their reference model outputs), `estimates` (sigma^
    /// against the true sigma), `controls` (T, n, mu with their limits) or `comparison`
    /// (FTC and baseline on the tracking panels).
    #[param(inline)]
    pub figure: Figure,
}

/// Runs one scenario and draws a figure of it in the paper's layout, as SVG.
///
/// The same validation, compute budget and workers as `POST /v1/simulations`; the
/// comparison runs the scenario with both controllers and costs two runs of the budget.
#[utoipa::path(
    post,
    path = "/plots",
    operation_id = "plotScenario",
    tag = "figures",
    params(PlotParams),
    request_body(content = ScenarioDocument, content_type = "application/json"),
    responses(
        (status = 200, description = "The figure", content_type = "image/svg+xml", body = String),
        ScenarioProblems,
    )
)]
pub async fn plot(
    State(state): State<AppState>,
    Params(params): Params<PlotParams>,
    ScenarioJson(scenario): ScenarioJson,
) -> Result<Response, ApiError> {
    let figure = params.figure;
    let runs = if figure == Figure::Comparison { 2 } else { 1 };
    budget::check(&scenario, runs, state.config.max_work)?;
    // The runs' results are in memory while the figure is drawn: the response memory holds them.
    let reservation = state.pool.reserve(runs as usize * encode::memory(&scenario, ResultFormat::Json))?;
    let document =
        state.pool.run(move || figure.render(&scenario)).await?.map_err(|e| ApiError::Figure(e.to_string()))?;
    Ok(encode::holding(encode::svg(document), reservation))
}
