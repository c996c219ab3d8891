//! `POST /v1/comparisons`: the paper's claim in one call.

use axum::extract::State;
use axum::response::Response;
use serde::Serialize;
use utoipa::ToSchema;

use ftc::metrics::PerState;
use ftc::{ControllerKind, Scenario, SimResult};

use crate::budget;
use crate::encode;
use crate::error::ApiError;
use crate::extract::{ResultFormat, ScenarioJson};
use crate::openapi::{ScenarioDocument, ScenarioProblems};
use crate::state::AppState;

/// One scenario flown by both controllers.
#[derive(Debug, Serialize, ToSchema)]
pub struct Comparison {
    /// The run with the fault-tolerant controller.
    pub ftc: SimResult,
    /// The run with the baseline controller (no fault information).
    pub baseline: SimResult,
    /// How many times larger the baseline's errors are than the FTC's.
    pub ratios: Ratios,
}

/// Baseline error divided by FTC error, per metric.
#[derive(Debug, Serialize, ToSchema)]
pub struct Ratios {
    /// `baseline / ftc` per state; null where the FTC error is zero.
    pub rms_error: PerState<Option<f64>>,
    /// `baseline / ftc` per state; null where the FTC error is zero.
    pub max_abs_error: PerState<Option<f64>>,
}

/// `baseline / ftc` per state; null where the FTC error is zero.
fn ratios(baseline: PerState<f64>, ftc: PerState<f64>) -> PerState<Option<f64>> {
    baseline.zip(ftc).map(|(b, f)| Some(b / f).filter(|r| r.is_finite()))
}

impl Comparison {
    /// Runs `scenario` with each controller, one after the other.
    fn run(scenario: &Scenario) -> Self {
        let with = |controller| ftc::simulate(&Scenario { controller, ..scenario.clone() });
        let (ftc, baseline) = (with(ControllerKind::Ftc), with(ControllerKind::Baseline));
        let (f, b) = (&ftc.metrics, &baseline.metrics);
        let ratios = Ratios {
            rms_error: ratios(b.rms_error, f.rms_error),
            max_abs_error: ratios(b.max_abs_error, f.max_abs_error),
        };
        Self { ftc, baseline, ratios }
    }
}

/// Runs one scenario with the FTC and with the baseline controller and compares their errors.
///
/// The scenario's `controller` is ignored; the request costs two runs of the compute budget.
#[utoipa::path(
    post,
    path = "/comparisons",
    operation_id = "runComparison",
    tag = "simulations",
    request_body(content = ScenarioDocument, content_type = "application/json"),
    responses((status = 200, description = "Both runs and the ratios of their errors", body = Comparison), ScenarioProblems)
)]
pub async fn compare(
    State(state): State<AppState>,
    ScenarioJson(scenario): ScenarioJson,
) -> Result<Response, ApiError> {
    budget::check(&scenario, 2, state.config.max_work)?;
    let memory = 2 * encode::memory(&scenario, ResultFormat::Json);
    encode::streamed(&state.pool, encode::JSON, memory, move |out| encode::write_json(&Comparison::run(&scenario), out))
        .await
}
