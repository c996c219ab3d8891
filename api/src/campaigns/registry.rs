//! The live campaigns and their store: what the handlers and either executor share. A
//! campaign is live from its creation until it ends; while live, its finished cases are
//! recorded through [`Registry::record_cases`], and it ends once, through [`Registry::end`].

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use tokio::sync::watch;

use ftc::campaign::{CampaignPlan, CaseOutcome};

use super::model::{CampaignStatus, CampaignSummary};
use super::store::{CampaignStore, StoreError};

/// A campaign that is queued or running: its plan, cancel flag and published summary.
#[derive(Debug)]
pub struct LiveCampaign {
    pub plan: Arc<CampaignPlan>,
    /// Checked before each case starts.
    pub cancel: AtomicBool,
    /// Set by whoever takes the campaign out of the queue: the executor to run it, or a cancel.
    claimed: AtomicBool,
    /// The summary as it changes; the last value sent has a final status.
    pub progress: watch::Sender<CampaignSummary>,
    /// Held while cases land and while the campaign ends, so that no case lands after its end.
    gate: Mutex<()>,
}

impl LiveCampaign {
    pub fn new(plan: Arc<CampaignPlan>, summary: CampaignSummary) -> Self {
        Self {
            plan,
            cancel: AtomicBool::new(false),
            claimed: AtomicBool::new(false),
            progress: watch::Sender::new(summary),
            gate: Mutex::new(()),
        }
    }

    fn gate(&self) -> MutexGuard<'_, ()> {
        crate::sync::lock(&self.gate)
    }

    /// Takes the campaign out of the queue; true for the one caller that did.
    pub fn claim(&self) -> bool {
        !self.claimed.swap(true, Ordering::SeqCst)
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }
}

/// The store and the live campaigns, shared by the handlers and the executor.
#[derive(Debug)]
pub struct Registry {
    pub store: Arc<dyn CampaignStore>,
    /// The queued and running campaigns by id.
    live: Mutex<HashMap<String, Arc<LiveCampaign>>>,
}

impl Registry {
    pub fn new(store: Arc<dyn CampaignStore>) -> Self {
        Self { store, live: Mutex::new(HashMap::new()) }
    }

    /// The queued and running campaigns.
    pub fn live(&self) -> MutexGuard<'_, HashMap<String, Arc<LiveCampaign>>> {
        crate::sync::lock(&self.live)
    }

    /// The live campaign `id`, if it is queued or running.
    pub fn running(&self, id: &str) -> Option<Arc<LiveCampaign>> {
        self.live().get(id).cloned()
    }

    /// Stores the finished `cases` of campaign `id` (those not stored yet) and publishes the
    /// progress, unless the campaign has ended; returns the finished cases stored in all.
    pub fn record_cases(&self, id: &str, live: &LiveCampaign, cases: &[CaseOutcome]) -> Result<usize, StoreError> {
        let _gate = live.gate();
        if live.progress.borrow().status.is_final() {
            return Ok(live.progress.borrow().progress.done);
        }
        let added = self.store.add_cases(id, cases)?;
        live.progress.send_modify(|s| s.progress.done += added);
        Ok(live.progress.borrow().progress.done)
    }

    /// Records the final `status` of campaign `id` in the store and in its summary, and forgets it.
    /// A campaign ends once: a second call does nothing.
    pub fn end(&self, id: &str, live: &Arc<LiveCampaign>, status: CampaignStatus, message: Option<String>) {
        let gate = live.gate();
        if live.progress.borrow().status.is_final() {
            return;
        }
        if let Err(e) = self.store.set_status(id, status, message.as_deref()) {
            tracing::error!(campaign = id, error = %e, "storing the final status");
        }
        live.progress.send_modify(|s| {
            s.status = status;
            s.message = message;
        });
        drop(gate);
        let mut map = self.live();
        if map.get(id).is_some_and(|l| Arc::ptr_eq(l, live)) {
            map.remove(id);
        }
        tracing::info!(campaign = id, status = status.name(), "campaign stopped");
    }

    /// Marks campaign `id` running in the store and in its summary; false when it has ended (cancelled) already.
    pub fn mark_running(&self, id: &str, live: &LiveCampaign) -> Result<bool, StoreError> {
        let _gate = live.gate();
        if live.progress.borrow().status.is_final() {
            return Ok(false);
        }
        self.store.set_status(id, CampaignStatus::Running, None)?;
        live.progress.send_modify(|s| s.status = CampaignStatus::Running);
        Ok(true)
    }
}
