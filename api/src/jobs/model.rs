//! What every durable job answers: its status, progress and summary. The contract names a
//! summary after its job (`CampaignSummary`, `BenchmarkSummary`: [`summary_schema`]); the
//! status keeps the contract name it has always had, `CampaignStatus`.

use serde::{Deserialize, Serialize};
use utoipa::openapi::{RefOr, Schema};
use utoipa::{PartialSchema, ToSchema};

/// Where a job is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
#[schema(as = CampaignStatus)]
pub enum Status {
    /// Waiting for the campaign (or benchmark run) before it to finish.
    Queued,
    /// Its cases are running.
    Running,
    /// Every case finished.
    Completed,
    /// Cancelled by `DELETE`; the cases finished until then are kept.
    Cancelled,
    /// The runner failed (see `message`); the cases finished until then are kept.
    Failed,
    /// The service stopped while the campaign was queued or running; `POST .../resume` runs the missing cases (a benchmark run is queued again instead).
    Interrupted,
}

impl Status {
    const ALL: [Self; 6] =
        [Self::Queued, Self::Running, Self::Completed, Self::Cancelled, Self::Failed, Self::Interrupted];

    /// Whether the job has stopped (nothing runs or waits for it).
    pub fn is_final(self) -> bool {
        !matches!(self, Self::Queued | Self::Running)
    }

    /// The name in JSON and in the stores.
    pub fn name(self) -> &'static str {
        match self {
            Self::Queued => "queued",
            Self::Running => "running",
            Self::Completed => "completed",
            Self::Cancelled => "cancelled",
            Self::Failed => "failed",
            Self::Interrupted => "interrupted",
        }
    }

    /// The status of `name` (see [`Self::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// Finished cases (of a benchmark run: flights) out of all.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
pub struct Progress {
    pub done: usize,
    pub total: usize,
}

/// A job without its results: what `POST`, the lists and the events answer.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Summary {
    #[schema(example = "6f1c2b0e4d0a4b7e9b1f3a2c5d6e7f80")]
    pub id: String,
    pub status: Status,
    pub progress: Progress,
    /// Why the job failed, where it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

impl Summary {
    /// A new job `id` of `total` cases, queued.
    pub fn queued(id: String, total: usize) -> Self {
        Self { id, status: Status::Queued, progress: Progress { done: 0, total }, message: None }
    }
}

/// The schema of a [`Summary`] under a job's own name, described as `description`.
pub fn summary_schema(description: &str) -> RefOr<Schema> {
    let mut schema = Summary::schema();
    if let RefOr::T(Schema::Object(object)) = &mut schema {
        object.description = Some(description.to_owned());
    }
    schema
}

/// Declares `$name`, a [`Summary`] as the contract names it for one kind of job: the same
/// JSON, its own schema (`$description`).
macro_rules! named_summary {
    ($(#[$doc:meta])* $name:ident, $description:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, PartialEq, serde::Serialize)]
        #[serde(transparent)]
        pub struct $name(pub $crate::jobs::model::Summary);

        impl utoipa::PartialSchema for $name {
            fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::Schema> {
                $crate::jobs::model::summary_schema($description)
            }
        }

        impl utoipa::ToSchema for $name {
            fn schemas(schemas: &mut Vec<(String, utoipa::openapi::RefOr<utoipa::openapi::Schema>)>) {
                <$crate::jobs::model::Summary as utoipa::ToSchema>::schemas(schemas);
            }
        }
    };
}
pub(crate) use named_summary;
