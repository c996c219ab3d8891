//! The executor interface: what runs the cases of a campaign. [`super::runner::LocalExecutor`]
//! runs them on the service's own rayon pool; [`super::fleet::FleetExecutor`] hands them to
//! a worker fleet over NATS JetStream. Either one reports each finished case through
//! [`Shared::land`] and ends the campaign with [`Shared::finish`].

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use serde::Serialize;
use tokio::sync::watch;
use utoipa::ToSchema;

use ftc::campaign::{CampaignPlan, CaseOutcome};

use super::model::{CampaignStatus, CampaignSummary};
use super::store::{CampaignStore, Record, StoreError};

/// A campaign that is queued or running: its plan, cancel flag and published summary.
#[derive(Debug)]
pub struct Live {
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

impl Live {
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

/// Run the cases `indices` of campaign `id`.
#[derive(Debug)]
pub struct Job {
    pub id: String,
    pub indices: Vec<usize>,
    pub live: Arc<Live>,
}

/// The store and the live campaigns, shared by the handlers and the executor.
#[derive(Debug)]
pub struct Shared {
    pub store: Arc<dyn CampaignStore>,
    /// The queued and running campaigns by id.
    live: Mutex<HashMap<String, Arc<Live>>>,
}

impl Shared {
    pub fn new(store: Arc<dyn CampaignStore>) -> Self {
        Self { store, live: Mutex::new(HashMap::new()) }
    }

    /// The queued and running campaigns.
    pub fn live(&self) -> MutexGuard<'_, HashMap<String, Arc<Live>>> {
        crate::sync::lock(&self.live)
    }

    /// The live campaign `id`, if it is queued or running.
    pub fn running(&self, id: &str) -> Option<Arc<Live>> {
        self.live().get(id).cloned()
    }

    /// Stores the finished `cases` of campaign `id` (those not stored yet) and publishes the
    /// progress, unless the campaign has ended; returns the finished cases stored in all.
    pub fn land(&self, id: &str, live: &Live, cases: &[CaseOutcome]) -> Result<usize, StoreError> {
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
    pub fn finish(&self, id: &str, live: &Arc<Live>, status: CampaignStatus, message: Option<String>) {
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
    pub fn start(&self, id: &str, live: &Live) -> Result<bool, StoreError> {
        let _gate = live.gate();
        if live.progress.borrow().status.is_final() {
            return Ok(false);
        }
        self.store.set_status(id, CampaignStatus::Running, None)?;
        live.progress.send_modify(|s| s.status = CampaignStatus::Running);
        Ok(true)
    }
}

/// Whether the executor can run campaigns right now.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ExecutorHealth {
    /// `local` (the service's own threads) or `nats` (a worker fleet).
    #[schema(example = "local")]
    pub executor: &'static str,
    /// False while the fleet's server is unreachable: campaigns wait, single runs still work.
    pub connected: bool,
}

/// What runs the cases of the campaigns.
pub trait Executor: Send + Sync + std::fmt::Debug {
    /// Starts (or queues) `job`; hands it back when the executor is stopping.
    fn submit(&self, job: Job) -> Result<(), Job>;

    /// Stops the cases of the cancelled campaign `id` (its cancel flag is set and it was
    /// claimed already) and ends it as `cancelled` when they have stopped.
    fn cancel(&self, id: &str, live: Arc<Live>);

    /// Takes over the campaigns the store holds as queued or running; called once, when the
    /// service starts, before any [`Self::submit`].
    fn adopt(&self, records: Vec<Record>);

    /// Starts the shutdown; does not block.
    fn stop(&self);

    /// Waits (blocking) until the executor has stopped after [`Self::stop`].
    fn join(&self);

    fn health(&self) -> ExecutorHealth;
}
