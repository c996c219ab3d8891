//! The live jobs and their store ([`JobStore`], what every job store does): what the
//! handlers and the runners share. A job is live
//! from its creation (or its adoption when the service starts) until it ends; while live,
//! its progress is recorded through [`Registry::record`], and it ends once, through
//! [`Registry::end`].

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use tokio::sync::watch;

use super::model::{Status, Summary};
use super::replicas::Replicas;
use super::store::StoreError;

/// What every job store does: keep the status of a job as it changes.
pub trait JobStore: Send + Sync + std::fmt::Debug {
    /// Stores the status and message of job `summary.id` (a store that does not count the
    /// job's progress from its results stores `summary.progress.done` too).
    fn set_status(&self, summary: &Summary) -> Result<(), StoreError>;

    /// The replicas that share this store, where several processes can ([`Replicas`], on
    /// PostgreSQL); `None`: this process alone uses it (SQLite).
    fn replicas(&self) -> Option<&Arc<Replicas>> {
        None
    }

    /// Whether the store answers now.
    fn ping(&self) -> Result<(), StoreError> {
        Ok(())
    }
}

/// A job that is queued or running: what it runs from (`plan`), its cancel flag and its
/// published summary.
#[derive(Debug)]
pub struct LiveJob<P> {
    /// What the runner needs to run it (a campaign's plan, a benchmark run's request).
    pub plan: P,
    /// Checked before each case starts.
    pub cancel: AtomicBool,
    /// Set by whoever takes the job out of the queue: the runner to run it, or a cancel.
    claimed: AtomicBool,
    /// The summary as it changes; the last value sent has a final status.
    pub progress: watch::Sender<Summary>,
    /// Held while results land and while the job ends, so that no result lands after its end.
    gate: Mutex<()>,
}

impl<P> LiveJob<P> {
    pub fn new(plan: P, summary: Summary) -> Self {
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

    /// Takes the job out of the queue; true for the one caller that did.
    pub fn claim(&self) -> bool {
        !self.claimed.swap(true, Ordering::SeqCst)
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }

    /// The summary now.
    pub fn summary(&self) -> Summary {
        self.progress.borrow().clone()
    }
}

/// The store and the live jobs of one kind, shared by the handlers and the runner.
#[derive(Debug)]
pub struct Registry<S: ?Sized, P> {
    pub store: Arc<S>,
    /// The queued and running jobs by id.
    live: Mutex<HashMap<String, Arc<LiveJob<P>>>>,
}

impl<S: JobStore + ?Sized, P> Registry<S, P> {
    pub fn new(store: Arc<S>) -> Self {
        Self { store, live: Mutex::new(HashMap::new()) }
    }

    /// The queued and running jobs.
    pub fn live(&self) -> MutexGuard<'_, HashMap<String, Arc<LiveJob<P>>>> {
        crate::sync::lock(&self.live)
    }

    /// The live job `id`, if it is queued or running.
    pub fn running(&self, id: &str) -> Option<Arc<LiveJob<P>>> {
        self.live().get(id).cloned()
    }

    /// The summary of job `stored` (as the store holds it) with the progress this replica
    /// counts while it runs the job. A final stored status wins: the job ends in the store
    /// a moment before its live summary does, and other replicas read the store.
    pub fn current(&self, stored: Summary) -> Summary {
        match self.running(&stored.id) {
            Some(live) if !stored.status.is_final() => live.summary(),
            _ => stored,
        }
    }

    /// Stores what `add` finishes of the live job `live` and adds its count to the published
    /// progress, unless the job has ended (then `add` is not called); returns the finished
    /// results in all.
    pub fn record(
        &self,
        live: &LiveJob<P>,
        add: impl FnOnce() -> Result<usize, StoreError>,
    ) -> Result<usize, StoreError> {
        let _gate = live.gate();
        if live.progress.borrow().status.is_final() {
            return Ok(live.progress.borrow().progress.done);
        }
        let added = add()?;
        live.progress.send_modify(|s| s.progress.done += added);
        Ok(live.progress.borrow().progress.done)
    }

    /// Records the final `status` of job `id` in the store and in its summary, and forgets it.
    /// A job ends once: a second call does nothing.
    pub fn end(&self, id: &str, live: &Arc<LiveJob<P>>, status: Status, message: Option<String>) {
        let gate = live.gate();
        if live.progress.borrow().status.is_final() {
            return;
        }
        let summary = Summary { status, message, ..live.summary() };
        if let Err(e) = self.store.set_status(&summary) {
            tracing::error!(job = id, error = %e, "storing the final status");
        }
        live.progress.send_replace(summary);
        drop(gate);
        let mut map = self.live();
        if map.get(id).is_some_and(|l| Arc::ptr_eq(l, live)) {
            map.remove(id);
        }
        tracing::info!(job = id, status = status.name(), "job stopped");
    }

    /// Gives job `id` up here without ending it, where the store has replicas: its hold is
    /// released (as far as the database answers) and it is forgotten here, so that another
    /// replica, or this one later, takes it over and runs what is missing. False (nothing
    /// done) on a store of this process alone.
    pub fn hand_over(&self, id: &str, live: &Arc<LiveJob<P>>) -> bool {
        let Some(replicas) = self.store.replicas() else {
            return false;
        };
        if let Err(e) = replicas.release(id) {
            tracing::warn!(job = id, error = %e, "releasing the job (its lease runs out instead)");
        }
        let mut map = self.live();
        if map.get(id).is_some_and(|l| Arc::ptr_eq(l, live)) {
            map.remove(id);
        }
        tracing::info!(job = id, "job handed over to the replicas");
        true
    }

    /// Stops the live job `id` here without storing anything more of it, because another
    /// replica holds it now: its cancel flag is set (its runner stops before the next case
    /// or flight) and it is forgotten here.
    pub fn lose(&self, id: &str) {
        if let Some(live) = self.running(id) {
            tracing::warn!(job = id, "another replica holds the job now: stopping it here");
            live.cancel.store(true, Ordering::SeqCst);
            self.hand_over(id, &live);
        }
    }

    /// Marks job `id` running in the store and in its summary; false when it has ended (cancelled) already.
    pub fn mark_running(&self, live: &LiveJob<P>) -> Result<bool, StoreError> {
        let _gate = live.gate();
        if live.progress.borrow().status.is_final() {
            return Ok(false);
        }
        let summary = Summary { status: Status::Running, ..live.summary() };
        self.store.set_status(&summary)?;
        live.progress.send_replace(summary);
        Ok(true)
    }
}
