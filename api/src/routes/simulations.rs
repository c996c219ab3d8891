//! `POST /v1/simulations`.

use axum::extract::State;
use axum::response::Response;

use ftc::SimResult;

use crate::budget;
use crate::encode;
use crate::error::{ApiError, Problem};
use crate::extract::{ResultFormat, ScenarioJson};
use crate::openapi::{ArrowStream, ScenarioDocument, ScenarioProblems};
use crate::state::AppState;

/// Runs one scenario and returns its result: JSON by default, CSV for `Accept: text/csv`,
/// an Arrow IPC stream for `Accept: application/vnd.apache.arrow.stream`.
///
/// Results hold one sample per `output_interval` (default: every step, 60,001 samples for
/// the paper); enlarge `output_interval` to get less. Metrics always use every step.
///
/// Arrow: `time` and every signal as Float64 columns, batches of 8192 samples sent while
/// the run computes; units in the schema (field metadata `unit`, schema metadata
/// `units`); `status`, `metrics`, `solver_stats` (and `diverged_at`, `message`) in the
/// custom metadata of the last batch. A client that disconnects stops the run.
#[utoipa::path(
    post,
    path = "/simulations",
    operation_id = "runSimulation",
    tag = "simulations",
    request_body(content = ScenarioDocument, content_type = "application/json"),
    responses(
        (status = 200, description = "The run, completed or diverged (see `status`)", content(
            (SimResult = "application/json"),
            (String = "text/csv", example = "\"time\",\"V\",...\n0,300,...\n"),
            (ArrowStream = "application/vnd.apache.arrow.stream"),
        )),
        (status = 406, description = "Neither JSON, CSV nor Arrow is acceptable to the client", body = Problem, content_type = "application/problem+json"),
        ScenarioProblems,
    )
)]
pub async fn simulate(
    State(state): State<AppState>,
    format: ResultFormat,
    ScenarioJson(scenario): ScenarioJson,
) -> Result<Response, ApiError> {
    budget::check(&scenario, 1, state.config.max_work)?;
    let memory = encode::memory(&scenario, format);
    encode::streamed(&state.pool, format.content_type(), memory, move |out| encode::simulate(&scenario, format, out))
        .await
}
