//! `/v1/benchmarks`: runs of the benchmark suite as durable jobs. Create, and read
//! (progress, then the report `ftc benchmark` writes).

use axum::extract::{FromRequest, Path, Request, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;

use ftc::ValidationError;

use crate::benchmarks::model::{BenchmarkDetail, BenchmarkRequest, BenchmarkSummary};
use crate::error::{ApiError, Problem};
use crate::extract;
use crate::openapi::{NotFoundProblem, UnauthorizedProblem};
use crate::state::AppState;

/// A benchmark request from a JSON body; deserializing names the field on error.
pub struct BenchmarkJson(pub BenchmarkRequest);

impl FromRequest<AppState> for BenchmarkJson {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &AppState) -> Result<Self, Self::Rejection> {
        let value = extract::json_body(req, state).await?;
        serde_path_to_error::deserialize(value).map(Self).map_err(|e| {
            ApiError::InvalidBenchmark(ValidationError::new(
                &ftc::document::pointer(e.path()),
                e.into_inner().to_string(),
            ))
        })
    }
}

/// Stores a run of the benchmark suite and queues it; runs fly one at a time on the
/// service's workers. `GET /v1/benchmarks/{id}` follows its progress (flights flown) and
/// holds its report once completed: the `report.json` of `ftc benchmark` with the same
/// designs, cases and `reduced`.
///
/// An unknown design or case, or one given twice, answers 422 `invalid-benchmark` naming
/// the field; the stored runs are limited like the campaigns (422 `limit`).
#[utoipa::path(
    post,
    path = "/benchmarks",
    operation_id = "createBenchmark",
    security(("bearer" = [])),
    tag = "benchmarks",
    request_body(content = BenchmarkRequest, content_type = "application/json"),
    responses(
        (status = 202, description = "Stored and queued", body = BenchmarkSummary,
            headers(("Location" = String, description = "The run: `/v1/benchmarks/{id}`"))),
        (status = 400, description = "The body is not JSON; `field` is where the parser stopped", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "The body exceeds the size limit", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "The body is not sent as `application/json`", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "The request is invalid (`invalid-benchmark`, `field` names it) or the store is full (`limit`)", body = Problem, content_type = "application/problem+json"),
        UnauthorizedProblem,
    )
)]
pub async fn create(
    State(state): State<AppState>,
    BenchmarkJson(request): BenchmarkJson,
) -> Result<Response, ApiError> {
    let summary = state.benchmarks.call(move |b| b.create(request)).await?;
    let location = format!("/v1/benchmarks/{}", summary.id);
    Ok((StatusCode::ACCEPTED, [(header::LOCATION, location)], Json(summary)).into_response())
}

/// A run: its request, status, progress (flights flown) and, once completed, its report.
#[utoipa::path(
    get,
    path = "/benchmarks/{id}",
    operation_id = "getBenchmark",
    tag = "benchmarks",
    params(("id" = String, Path, description = "Benchmark run id")),
    responses(
        (status = 200, description = "The run", body = BenchmarkDetail),
        NotFoundProblem,
    )
)]
pub async fn get(State(state): State<AppState>, Path(id): Path<String>) -> Result<Json<BenchmarkDetail>, ApiError> {
    state.benchmarks.call(move |b| b.detail(&id)).await.map(Json)
}
