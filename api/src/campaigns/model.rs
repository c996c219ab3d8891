//! What the campaign endpoints answer: a campaign's summary, its page of cases (statuses
//! and progress: [`crate::jobs::model`]).

use serde::Serialize;
use utoipa::ToSchema;

use ftc::campaign::{Aggregates, CampaignSpec, CaseOutcome};

crate::jobs::model::named_summary!(
    /// A campaign without its cases: what `POST`, the list and the events answer.
    CampaignSummary,
    "A campaign without its cases: what `POST`, the list and the events answer (`progress` counts its cases)."
);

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
