//! `/v1/benchmarks`: runs of the benchmark suite as durable jobs. Create, list, read
//! (progress, then the report `ftc benchmark` writes), follow (server-sent events), and
//! cancel or remove, as campaigns.

use std::convert::Infallible;

use axum::extract::{FromRequest, Path, Request, State};
use axum::response::sse::{Event, Sse};
use axum::response::Response;
use axum::Json;
use futures_util::stream::Stream;

use ftc::ValidationError;

use super::jobs::{self, ProgressEvent};
use crate::benchmarks::model::{BenchmarkDetail, BenchmarkList, BenchmarkRequest, BenchmarkSummary};
use crate::error::{ApiError, Problem};
use crate::extract;
use crate::openapi::{BodyProblems, NotFoundProblem, PagingProblem, StoreProblem, UnauthorizedProblem};
use crate::params::{Paging, Params};
use crate::state::AppState;

/// A benchmark request from a JSON body; deserializing names the field on error.
pub struct BenchmarkJson(pub BenchmarkRequest);

impl FromRequest<AppState> for BenchmarkJson {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &AppState) -> Result<Self, Self::Rejection> {
        let value = extract::json_body(req, state).await?;
        serde_path_to_error::deserialize(value).map(Self).map_err(|e| {
            ApiError::InvalidBenchmark(ValidationError::new(&ftc::error::pointer(e.path()), e.into_inner().to_string()))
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
        StoreProblem,
        (status = 202, description = "Stored and queued", body = BenchmarkSummary,
            headers(("Location" = String, description = "The run: `/v1/benchmarks/{id}`"))),
        BodyProblems,
        (status = 422, description = "The request is invalid (`invalid-benchmark`, `field` names it) or the store is full (`limit`)", body = Problem, content_type = "application/problem+json"),
        UnauthorizedProblem,
    )
)]
pub async fn create(
    State(state): State<AppState>,
    BenchmarkJson(request): BenchmarkJson,
) -> Result<Response, ApiError> {
    state.benchmarks.call(move |b| b.create(request)).await.map(|summary| jobs::accepted("benchmarks", summary))
}

/// A run: its request, status, progress (flights flown) and, once completed, its report.
#[utoipa::path(
    get,
    path = "/benchmarks/{id}",
    operation_id = "getBenchmark",
    tag = "benchmarks",
    params(("id" = String, Path, description = "Benchmark run id")),
    responses(
        StoreProblem,
        (status = 200, description = "The run", body = BenchmarkDetail),
        NotFoundProblem,
    )
)]
pub async fn get(State(state): State<AppState>, Path(id): Path<String>) -> Result<Json<BenchmarkDetail>, ApiError> {
    state.benchmarks.call(move |b| b.detail(&id)).await.map(Json)
}

/// The stored benchmark runs, oldest first, one page at a time.
#[utoipa::path(
    get,
    path = "/benchmarks",
    operation_id = "listBenchmarks",
    tag = "benchmarks",
    params(Paging),
    responses(
        StoreProblem,
        (status = 200, description = "One page of the stored runs", body = BenchmarkList),
        PagingProblem,
    )
)]
pub async fn list(
    State(state): State<AppState>,
    Params(paging): Params<Paging>,
) -> Result<Json<BenchmarkList>, ApiError> {
    let (offset, limit) = paging.resolve()?;
    state.benchmarks.call(move |b| b.list(offset, limit)).await.map(Json)
}

/// The progress of a run as server-sent events: `progress` events carrying the summary
/// (`id`, `status`, `progress` in flights) after each flight, then one `end` event with
/// the final status, and the stream closes. A stopped run answers its `end` event at once.
#[utoipa::path(
    get,
    path = "/benchmarks/{id}/events",
    operation_id = "getBenchmarkEvents",
    tag = "benchmarks",
    params(("id" = String, Path, description = "Benchmark run id")),
    responses(
        StoreProblem,
        (status = 200, description = "`event: progress` / `event: end` with a BenchmarkSummary as `data`", content_type = "text/event-stream", body = ProgressEvent),
        NotFoundProblem,
    )
)]
pub async fn events(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    let updates = state.benchmarks.call(move |b| b.watch(&id)).await?;
    Ok(jobs::sse(updates))
}

/// Cancels a queued or running run (202: no new flight starts, the flights in flight
/// finish, the status becomes `cancelled` with the flights flown), or removes a stopped
/// run and its report (204).
#[utoipa::path(
    delete,
    path = "/benchmarks/{id}",
    operation_id = "cancelBenchmark",
    security(("bearer" = [])),
    tag = "benchmarks",
    params(("id" = String, Path, description = "Benchmark run id")),
    responses(
        StoreProblem,
        (status = 202, description = "Cancelling; the summary at the time of the request", body = BenchmarkSummary),
        (status = 204, description = "The stopped run and its report are removed"),
        NotFoundProblem,
        UnauthorizedProblem,
    )
)]
pub async fn cancel(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    state.benchmarks.call(move |b| b.cancel(&id)).await.map(jobs::cancelled)
}
