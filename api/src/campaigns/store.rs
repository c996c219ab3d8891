//! The campaign store interface: campaigns, their finished cases by index and their
//! aggregates, kept up to date as cases land. [`super::sqlite::SqliteStore`] is the
//! embedded default; the errors are the job stores' ([`StoreError`]), the HTTP layer maps them.
//!
//! Every method blocks (file or network I/O): async code calls them through `spawn_blocking`.

use std::collections::HashSet;

use ftc::campaign::{Aggregates, CampaignSpec, CaseOutcome};

use crate::jobs::model::Summary;
use crate::jobs::registry::JobStore;
use crate::jobs::store::StoreError;

/// A stored campaign.
#[derive(Debug, Clone)]
pub struct Record {
    pub spec: CampaignSpec,
    /// Its status and progress (`done`: the finished cases stored).
    pub summary: Summary,
    /// Whether every missing case was handed to the executor (a fleet's work queue holds
    /// them); a service that restarts re-sends the cases of a campaign that was not.
    pub dispatched: bool,
}

/// Campaigns and their cases.
pub trait CampaignStore: JobStore {
    /// Stores a new queued campaign of `total` cases, unless `max` campaigns are stored already.
    fn insert(&self, id: &str, spec: &CampaignSpec, total: usize, max: usize) -> Result<(), StoreError>;

    /// Records whether the missing cases of campaign `id` are all handed to the executor.
    fn set_dispatched(&self, id: &str, dispatched: bool) -> Result<(), StoreError>;

    /// Stores the finished `cases` of campaign `id` whose index is not stored yet, updating
    /// the aggregates, all or nothing; returns how many were new. A case delivered twice is
    /// stored once: ingest is idempotent by (campaign, index).
    fn add_cases(&self, id: &str, cases: &[CaseOutcome]) -> Result<usize, StoreError>;

    /// Campaign `id`.
    fn get(&self, id: &str) -> Result<Record, StoreError>;

    /// The summaries of up to `limit` campaigns from position `offset`, oldest first, and how
    /// many are stored (a damaged campaign is listed too).
    fn list(&self, offset: usize, limit: usize) -> Result<(Vec<Summary>, usize), StoreError>;

    /// The campaigns that are queued or running.
    fn active(&self) -> Result<Vec<Record>, StoreError>;

    /// The finished cases of campaign `id` at positions `offset..offset + limit` by index.
    fn cases(&self, id: &str, offset: usize, limit: usize) -> Result<Vec<CaseOutcome>, StoreError>;

    /// The aggregates of campaign `id` over its finished cases (as `Aggregates::of` them).
    fn aggregates(&self, id: &str) -> Result<Aggregates, StoreError>;

    /// The indices of the finished cases of campaign `id`.
    fn finished(&self, id: &str) -> Result<HashSet<usize>, StoreError>;

    /// Removes campaign `id` and its cases (damaged or not).
    fn delete(&self, id: &str) -> Result<(), StoreError>;

    /// The campaigns found damaged since the store was opened (and not deleted).
    fn damaged(&self) -> Vec<String>;
}
