//! `/v1/campaigns`: fault campaigns as durable jobs. Create, list, read (JSON or CSV),
//! follow (server-sent events), cancel or remove, resume, and plot.

use std::convert::Infallible;

use axum::extract::{FromRequest, Path, Request, State};
use axum::http::header;
use axum::response::sse::{Event, Sse};
use axum::response::{IntoResponse, Response};
use axum::Json;
use futures_util::stream::Stream;
use serde::Deserialize;
use utoipa::IntoParams;

use ftc::campaign::{self, plant_of, CampaignSpec};
use ftc::channels::with_channels;
use ftc::figures::{self, CaseMetric};
use ftc::ValidationError;

use super::jobs::{self, ProgressEvent};
use crate::campaigns::model::{CampaignDetail, CampaignList, CampaignSummary};
use crate::encode;
use crate::error::{ApiError, Problem};
use crate::extract::{self, ResultFormat};
use crate::openapi::{ArrowStream, BodyProblems, NotFoundProblem, PagingProblem, StoreProblem, UnauthorizedProblem};
use crate::params::{Paging, Params};
use crate::state::AppState;

/// A campaign document from a JSON body. Deserializing names the field on error; the
/// checks are those of `CampaignPlan::new`, made when the campaign is created.
pub struct CampaignJson(pub CampaignSpec);

impl FromRequest<AppState> for CampaignJson {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &AppState) -> Result<Self, Self::Rejection> {
        let value = extract::json_body(req, state).await?;
        // The channels of the plant the scenario flies name the `success` bounds.
        let plant = plant_of(value.get("scenario").unwrap_or(&serde_json::Value::Null));
        with_channels(plant, || serde_path_to_error::deserialize(value)).map(Self).map_err(|e| {
            ApiError::InvalidCampaign(ValidationError::new(&ftc::error::pointer(e.path()), e.into_inner().to_string()))
        })
    }
}

/// Stores a campaign and queues it; its cases run on the service's workers, one campaign after another (with `--nats`, on the worker fleet).
///
/// The document is checked as a whole before anything runs (422 `invalid-campaign` names
/// the field); a case that a variation makes invalid is an `invalid` case, not an error.
/// The service's limits (cases per campaign, state-steps per case, stored campaigns) answer 422 `limit`.
#[utoipa::path(
    post,
    path = "/campaigns",
    operation_id = "createCampaign",
    security(("bearer" = [])),
    tag = "campaigns",
    request_body(content = CampaignSpec, content_type = "application/json"),
    responses(
        StoreProblem,
        (status = 202, description = "Stored and queued", body = CampaignSummary,
            headers(("Location" = String, description = "The campaign: `/v1/campaigns/{id}`"))),
        BodyProblems,
        (status = 422, description = "The campaign is invalid (`invalid-campaign`, `field` names it) or exceeds a limit of the service (`limit`)", body = Problem, content_type = "application/problem+json"),
        UnauthorizedProblem,
    )
)]
pub async fn create(State(state): State<AppState>, CampaignJson(spec): CampaignJson) -> Result<Response, ApiError> {
    state.campaigns.call(move |c| c.create(spec)).await.map(|summary| jobs::accepted("campaigns", summary))
}

/// The stored campaigns, oldest first, one page at a time.
#[utoipa::path(
    get,
    path = "/campaigns",
    operation_id = "listCampaigns",
    tag = "campaigns",
    params(Paging),
    responses(
        StoreProblem,
        (status = 200, description = "One page of the stored campaigns", body = CampaignList),
        PagingProblem,
    )
)]
pub async fn list(
    State(state): State<AppState>,
    Params(paging): Params<Paging>,
) -> Result<Json<CampaignList>, ApiError> {
    let (offset, limit) = paging.resolve()?;
    state.campaigns.call(move |c| c.list(offset, limit)).await.map(Json)
}

/// A campaign: status, progress, aggregates over every finished case and one page of the
/// finished cases (`offset`, `limit`); with `Accept: text/csv` every finished case as CSV,
/// with `Accept: application/vnd.apache.arrow.stream` as one Arrow record batch (the CSV's columns, typed).
#[utoipa::path(
    get,
    path = "/campaigns/{id}",
    operation_id = "getCampaign",
    tag = "campaigns",
    params(("id" = String, Path, description = "Campaign id"), Paging),
    responses(
        StoreProblem,
        (status = 200, description = "The campaign", content(
            (CampaignDetail = "application/json"),
            (String = "text/csv", example = "\"index\",\"status\",\"success\",...\n0,completed,true,...\n"),
            (ArrowStream = "application/vnd.apache.arrow.stream"),
        )),
        (status = 406, description = "Neither JSON, CSV nor Arrow is acceptable to the client", body = Problem, content_type = "application/problem+json"),
        PagingProblem,
        NotFoundProblem,
    )
)]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<String>,
    format: ResultFormat,
    Params(paging): Params<Paging>,
) -> Result<Response, ApiError> {
    let (offset, limit) = paging.resolve()?;
    match format {
        ResultFormat::Json => {
            state
                .campaigns
                .call(move |c| {
                    let detail = c.detail(&id, offset, limit)?;
                    Ok(with_channels(plant_of(&detail.spec.scenario), || Json(detail).into_response()))
                })
                .await
        }
        ResultFormat::Csv => {
            let csv = state
                .campaigns
                .call(move |c| {
                    let (record, cases) = c.cases(&id)?;
                    let mut out = Vec::new();
                    with_channels(plant_of(&record.spec.scenario), || campaign::write_csv(&cases, &mut out))
                        .map_err(|e| ApiError::Internal(format!("writing CSV: {e}")))?;
                    Ok(out)
                })
                .await?;
            Ok(([(header::CONTENT_TYPE, encode::CSV)], csv).into_response())
        }
        ResultFormat::Arrow => {
            let body = state
                .campaigns
                .call(move |c| {
                    let (record, cases) = c.cases(&id)?;
                    with_channels(plant_of(&record.spec.scenario), || encode::arrow::cases(&cases))
                        .map_err(|e| ApiError::Internal(format!("writing Arrow: {e}")))
                })
                .await?;
            Ok(([(header::CONTENT_TYPE, ftc::arrow::MEDIA_TYPE)], body).into_response())
        }
    }
}

/// The progress of a campaign as server-sent events: `progress` events carrying the
/// summary (`id`, `status`, `progress`) as it changes, then one `end` event with the final
/// status, and the stream closes. A stopped campaign answers its `end` event at once.
#[utoipa::path(
    get,
    path = "/campaigns/{id}/events",
    operation_id = "getCampaignEvents",
    tag = "campaigns",
    params(("id" = String, Path, description = "Campaign id")),
    responses(
        StoreProblem,
        (status = 200, description = "`event: progress` / `event: end` with a CampaignSummary as `data`", content_type = "text/event-stream", body = ProgressEvent),
        NotFoundProblem,
    )
)]
pub async fn events(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    let updates = state.campaigns.call(move |c| c.watch(&id)).await?;
    Ok(jobs::sse(updates))
}

/// Cancels a queued or running campaign (202: no new case starts, the cases running
/// finish, the finished ones are kept; the status becomes `cancelled`), or removes a
/// stopped campaign and its cases (204).
#[utoipa::path(
    delete,
    path = "/campaigns/{id}",
    operation_id = "cancelCampaign",
    security(("bearer" = [])),
    tag = "campaigns",
    params(("id" = String, Path, description = "Campaign id")),
    responses(
        StoreProblem,
        (status = 202, description = "Cancelling; the summary at the time of the request", body = CampaignSummary),
        (status = 204, description = "The stopped campaign and its cases are removed"),
        NotFoundProblem,
        UnauthorizedProblem,
    )
)]
pub async fn cancel(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    state.campaigns.call(move |c| c.cancel(&id)).await.map(jobs::cancelled)
}

/// Queues a stopped campaign (`interrupted`, `cancelled` or `failed`) again; only its
/// missing cases run, the finished ones are kept.
#[utoipa::path(
    post,
    path = "/campaigns/{id}/resume",
    operation_id = "resumeCampaign",
    security(("bearer" = [])),
    tag = "campaigns",
    params(("id" = String, Path, description = "Campaign id")),
    responses(
        StoreProblem,
        (status = 202, description = "Queued again", body = CampaignSummary,
            headers(("Location" = String, description = "The campaign: `/v1/campaigns/{id}`"))),
        (status = 409, description = "The campaign is queued or running, or every case has finished", body = Problem, content_type = "application/problem+json"),
        NotFoundProblem,
        UnauthorizedProblem,
    )
)]
pub async fn resume(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    state.campaigns.call(move |c| c.resume(&id)).await.map(|summary| jobs::accepted("campaigns", summary))
}

/// What the campaign figure shows.
#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct CampaignPlotParams {
    /// The varied parameter on the x axis: a variation's (first) path; default the first variation's.
    #[param(example = "/gains/zeta")]
    pub parameter: Option<String>,
    /// The metric on the y axis: `rms_error`, `max_abs_error` or `iae`, a dot, and `V`, `gamma` or `chi`; default `rms_error.chi`.
    #[param(example = "rms_error.chi")]
    pub metric: Option<String>,
}

/// The campaign figure: a metric of the finished cases against a varied parameter, successes and failures apart (SVG).
#[utoipa::path(
    get,
    path = "/campaigns/{id}/plot",
    operation_id = "plotCampaign",
    tag = "figures",
    params(("id" = String, Path, description = "Campaign id"), CampaignPlotParams),
    responses(
        StoreProblem,
        (status = 200, description = "The figure", content_type = "image/svg+xml", body = String),
        (status = 422, description = "Unknown metric, no parameter to plot against, or no finished case with a numeric value of it", body = Problem, content_type = "application/problem+json"),
        NotFoundProblem,
    )
)]
pub async fn plot(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Params(params): Params<CampaignPlotParams>,
) -> Result<Response, ApiError> {
    let document = state
        .campaigns
        .call(move |c| {
            let (record, cases) = c.cases(&id)?;
            // The metric and the figure's labels are named after the campaign's plant.
            with_channels(plant_of(&record.spec.scenario), || {
                let metric = params
                    .metric
                    .as_deref()
                    .map_or(Ok(CaseMetric::default()), str::parse)
                    .map_err(ApiError::InvalidParameter)?;
                let parameter = params
                    .parameter
                    .or_else(|| record.spec.variations.first().map(|v| v.path.name().to_owned()))
                    .ok_or_else(|| {
                        ApiError::InvalidParameter(
                            "the campaign varies nothing; there is no parameter to plot against".to_owned(),
                        )
                    })?;
                figures::campaign(&cases, &parameter, metric).map_err(|e| ApiError::Figure(e.to_string()))
            })
        })
        .await?;
    Ok(encode::svg(document))
}
