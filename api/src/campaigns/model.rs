//! What the campaign endpoints answer: status, progress, a campaign's summary, its page of cases.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use ftc::campaign::{Aggregates, CampaignSpec, CaseOutcome};

/// Where a campaign is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum CampaignStatus {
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

impl CampaignStatus {
    const ALL: [Self; 6] =
        [Self::Queued, Self::Running, Self::Completed, Self::Cancelled, Self::Failed, Self::Interrupted];

    /// Whether the campaign has stopped (nothing runs or waits for it).
    pub fn is_final(self) -> bool {
        !matches!(self, Self::Queued | Self::Running)
    }

    /// The name in JSON and in the store.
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

/// A campaign without its cases, or a benchmark run without its report: what `POST`, the
/// lists and the events answer (`progress` counts a campaign's cases, a run's flights).
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct CampaignSummary {
    #[schema(example = "6f1c2b0e4d0a4b7e9b1f3a2c5d6e7f80")]
    pub id: String,
    pub status: CampaignStatus,
    pub progress: Progress,
    /// Why the campaign failed, where it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

/// A campaign with its document, its aggregates over every finished case and one page of those cases.
#[derive(Debug, Serialize, ToSchema)]
pub struct CampaignDetail {
    #[serde(flatten)]
    pub summary: CampaignSummary,
    /// The campaign document as posted.
    pub spec: CampaignSpec,
    /// Over every finished case, not only this page.
    pub aggregates: Aggregates,
    /// Position of the first case of this page among the finished cases (ordered by index).
    pub offset: usize,
    /// Most cases this page may hold.
    pub limit: usize,
    /// The finished cases of this page, by index.
    pub cases: Vec<CaseOutcome>,
}

/// One page of the stored campaigns, oldest first.
#[derive(Debug, Serialize, ToSchema)]
pub struct CampaignList {
    /// Campaigns stored in all.
    pub total: usize,
    pub offset: usize,
    pub limit: usize,
    pub campaigns: Vec<CampaignSummary>,
}
