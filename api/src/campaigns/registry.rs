//! The live campaigns and their store ([`crate::jobs::registry`] for campaigns): a
//! [`LiveCampaign`] per queued or running campaign, whose finished cases land through
//! [`Registry::record_cases`].

use std::sync::Arc;

use ftc::campaign::{CampaignPlan, CaseOutcome};

use super::store::CampaignStore;
use crate::jobs::registry;
use crate::jobs::store::StoreError;

/// A campaign that is queued or running, with its plan.
pub type LiveCampaign = registry::LiveJob<Arc<CampaignPlan>>;

/// The campaign store and the live campaigns, shared by the handlers and the executor.
pub type Registry = registry::Registry<dyn CampaignStore, Arc<CampaignPlan>>;

impl Registry {
    /// Stores the finished `cases` of campaign `id` (those not stored yet) and publishes the
    /// progress, unless the campaign has ended; returns the finished cases stored in all.
    pub fn record_cases(&self, id: &str, live: &LiveCampaign, cases: &[CaseOutcome]) -> Result<usize, StoreError> {
        self.record(live, || self.store.add_cases(id, cases))
    }
}
