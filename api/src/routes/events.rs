//! The progress of a durable job (a campaign or a benchmark run) as server-sent events:
//! what `GET /campaigns/{id}/events` and `GET /benchmarks/{id}/events` answer.

use std::convert::Infallible;

use axum::response::sse::{Event, KeepAlive, Sse};
use futures_util::stream::{self, Stream};
use tokio::sync::watch;
use utoipa::openapi::schema::{ObjectBuilder, Schema, Type};
use utoipa::openapi::RefOr;
use utoipa::{PartialSchema, ToSchema};

use crate::campaigns::model::CampaignSummary;

/// The names of the events, non-final first.
const EVENTS: [&str; 2] = ["progress", "end"];

/// The event of a summary: `progress` while queued or running, `end` with the final status.
fn event(summary: &CampaignSummary) -> Event {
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
            .description(Some("The job's summary (`CampaignSummary`) as JSON"));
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
fn progress_events(updates: watch::Receiver<CampaignSummary>) -> impl Stream<Item = Result<Event, Infallible>> {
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
pub fn sse(updates: watch::Receiver<CampaignSummary>) -> Sse<impl Stream<Item = Result<Event, Infallible>>> {
    Sse::new(progress_events(updates)).keep_alive(KeepAlive::default())
}
