//! The live campaigns and their store ([`crate::jobs::registry`] for campaigns): a
//! [`LiveCampaign`] per queued or running campaign, whose finished cases land through
//! [`Registry::record_cases`].

use std::sync::Arc;

use ftc::campaign::{CampaignPlan, CaseOutcome, PlanLimits};

use super::store::{CampaignStore, Record};
use crate::jobs::model::Summary;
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

    /// The stored campaign of `record` as live here, claimed (a fleet runs it, not this
    /// service's runner): the live campaign of its id if there is one already. Its plan
    /// within `limits`; the summary of the campaign failed when its document no longer plans.
    pub fn adopt(
        &self,
        Record { spec, summary, .. }: Record,
        limits: PlanLimits,
    ) -> Result<Arc<LiveCampaign>, Summary> {
        let plan = match CampaignPlan::within(&spec, limits) {
            Ok(plan) => Arc::new(plan),
            Err(e) => {
                return Err(Summary {
                    status: crate::jobs::model::Status::Failed,
                    message: Some(e.to_string()),
                    ..summary
                })
            }
        };
        let mut live = self.live();
        let id = summary.id.clone();
        Ok(live
            .entry(id)
            .or_insert_with(|| {
                let adopted = Arc::new(LiveCampaign::new(plan, summary));
                adopted.claim();
                adopted
            })
            .clone())
    }

    /// Forgets the live campaign `live` here, which another replica ended as `summary`: its
    /// followers here get that summary, and nothing is stored.
    pub fn settle(&self, live: &Arc<LiveCampaign>, summary: Summary) {
        let id = summary.id.clone();
        live.progress.send_replace(summary);
        let mut map = self.live();
        if map.get(&id).is_some_and(|l| Arc::ptr_eq(l, live)) {
            map.remove(&id);
        }
    }
}
