//! What the routes of the durable jobs (campaigns and benchmark runs) answer alike: the
//! 202 of a stored job, the answer of a cancel, and the progress as server-sent events
//! (`GET /campaigns/{id}/events`, `GET /benchmarks/{id}/events`), and the problem of a
//! job store's error.

use std::convert::Infallible;

use axum::http::{header, StatusCode};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::Json;
use futures_util::stream::{self, Stream};
use tokio::sync::watch;
use utoipa::openapi::schema::{ObjectBuilder, Schema, Type};
use utoipa::openapi::RefOr;
use utoipa::{PartialSchema, ToSchema};

use crate::error::ApiError;
use crate::jobs::model::Summary;
use crate::jobs::store::StoreError;

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::NotFound { .. } => Self::NotFound(e.to_string()),
            StoreError::Full { max, .. } => Self::Limit { field: None, detail: e.to_string(), limit: max as u64 },
            StoreError::Damaged { .. } => Self::Damaged(e.to_string()),
            StoreError::Backend(_) => Self::Internal(e.to_string()),
            StoreError::Unavailable(_) => Self::StoreUnavailable(e.to_string()),
        }
    }
}

/// 202 with the job's summary and its `Location`, `/v1/{collection}/{id}`.
pub fn accepted(collection: &str, summary: Summary) -> Response {
    let location = format!("/v1/{collection}/{}", summary.id);
    (StatusCode::ACCEPTED, [(header::LOCATION, location)], Json(summary)).into_response()
}

/// The answer of a `DELETE`: 202 with the summary of the job being cancelled, or 204 when
/// a stopped job was removed (`None`).
pub fn cancelled(outcome: Option<Summary>) -> Response {
    match outcome {
        Some(summary) => (StatusCode::ACCEPTED, Json(summary)).into_response(),
        None => StatusCode::NO_CONTENT.into_response(),
    }
}

/// The names of the events, non-final first.
const EVENTS: [&str; 2] = ["progress", "end"];

/// The event of a summary: `progress` while queued or running, `end` with the final status.
fn event(summary: &Summary) -> Event {
    let name = EVENTS[usize::from(summary.status.is_final())];
    Event::default().event(name).data(serde_json::to_string(summary).expect("a summary serializes"))
}

/// One event of a job's `events` in the OpenAPI document: the fields of a server-sent
/// event, as OpenAPI 3.2 and schemathesis describe a `text/event-stream` item.
pub struct ProgressEvent;

impl PartialSchema for ProgressEvent {
    fn schema() -> RefOr<Schema> {
        let event = ObjectBuilder::new().schema_type(Type::String).enum_values(Some(EVENTS)).description(Some(
            "`progress` while the campaign or benchmark run is queued or running, `end` with its final status (the last event)",
        ));
        let data = ObjectBuilder::new()
            .schema_type(Type::String)
            .description(Some("The job's summary (`CampaignSummary`, `BenchmarkSummary`) as JSON"));
        ObjectBuilder::new()
            .property("event", event)
            .required("event")
            .property("data", data)
            .required("data")
            .build()
            .into()
    }
}

impl ToSchema for ProgressEvent {}

/// One event now, one per change after, ending with the first final status.
fn progress_events(updates: watch::Receiver<Summary>) -> impl Stream<Item = Result<Event, Infallible>> {
    stream::unfold((Some(updates), true), |(updates, first)| async move {
        let mut updates = updates?;
        if !first {
            updates.changed().await.ok()?;
        }
        let summary = updates.borrow_and_update().clone();
        let next = (!summary.status.is_final()).then_some(updates);
        Some((Ok(event(&summary)), (next, false)))
    })
}

/// The events of a job whose summary is `updates`, with keep-alive comments.
pub fn sse(updates: watch::Receiver<Summary>) -> Sse<impl Stream<Item = Result<Event, Infallible>>> {
    Sse::new(progress_events(updates)).keep_alive(KeepAlive::default())
}
