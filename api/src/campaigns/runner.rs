//! The campaign runner: one thread that runs the queued campaigns one after the other, the
//! cases of each on a rayon pool of the service's workers (`ftc::campaign::run`), writing
//! every finished case to the store as it finishes and publishing the progress.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;

use tokio::sync::watch;

use ftc::campaign::{self, CampaignPlan};

use super::model::{CampaignStatus, CampaignSummary};
use super::store::Store;

/// A campaign that is queued or running: its cancel flag and its published summary.
#[derive(Debug)]
pub struct Live {
    /// Checked by `campaign::run` before each case.
    pub cancel: AtomicBool,
    /// Set by whoever takes the campaign out of the queue: the runner to run it, or a cancel.
    claimed: AtomicBool,
    /// The summary as it changes; the last value sent has a final status.
    pub progress: watch::Sender<CampaignSummary>,
}

impl Live {
    pub fn new(summary: CampaignSummary) -> Self {
        Self { cancel: AtomicBool::new(false), claimed: AtomicBool::new(false), progress: watch::Sender::new(summary) }
    }

    /// Takes the campaign out of the queue; true for the one caller that did.
    pub fn claim(&self) -> bool {
        !self.claimed.swap(true, Ordering::SeqCst)
    }
}

/// What the runner is asked to do.
pub enum Message {
    /// Run the cases `indices` of the campaign `id` (the plan boxed: it holds the whole base scenario).
    Run { id: String, plan: Box<CampaignPlan>, indices: Vec<usize>, live: Arc<Live> },
    /// Leave the loop. Sent once `stopping` is set, so the campaigns queued before it are
    /// taken as interrupted and no campaign is queued after it.
    Stop,
}

/// What the runner shares with the handlers.
#[derive(Debug)]
pub struct Shared {
    pub store: Arc<Store>,
    /// The queued and running campaigns by id.
    live: Mutex<HashMap<String, Arc<Live>>>,
    /// Set when the service shuts down: what runs stops, what waits is interrupted.
    pub stopping: AtomicBool,
    /// Threads of the rayon pool of a campaign.
    threads: usize,
}

impl Shared {
    pub fn new(store: Store, threads: usize) -> Self {
        Self { store: Arc::new(store), live: Mutex::new(HashMap::new()), stopping: AtomicBool::new(false), threads: threads.max(1) }
    }

    /// The queued and running campaigns.
    pub fn live(&self) -> MutexGuard<'_, HashMap<String, Arc<Live>>> {
        self.live.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Records the final `status` of campaign `id` in the store and in its summary, and forgets it.
    pub fn finish(&self, id: &str, live: &Arc<Live>, status: CampaignStatus, message: Option<String>) {
        if let Err(e) = self.store.set_status(id, status, message.as_deref()) {
            tracing::error!(campaign = id, error = %e, "storing the final status");
        }
        live.progress.send_modify(|s| {
            s.status = status;
            s.message = message;
        });
        let mut map = self.live();
        if map.get(id).is_some_and(|l| Arc::ptr_eq(l, live)) {
            map.remove(id);
        }
        tracing::info!(campaign = id, status = status.name(), "campaign stopped");
    }

    fn execute(&self, id: &str, plan: &CampaignPlan, indices: &[usize], live: &Arc<Live>) {
        if !live.claim() {
            return; // cancelled while queued
        }
        if self.stopping.load(Ordering::SeqCst) {
            return self.finish(id, live, CampaignStatus::Interrupted, None);
        }
        if let Err(e) = self.store.set_status(id, CampaignStatus::Running, None) {
            return self.finish(id, live, CampaignStatus::Failed, Some(e.to_string()));
        }
        live.progress.send_modify(|s| s.status = CampaignStatus::Running);
        let failure: Mutex<Option<String>> = Mutex::new(None);
        let run = catch_unwind(AssertUnwindSafe(|| {
            campaign::run(plan, indices, Some(self.threads), &live.cancel, |case| match self.store.add_case(id, case) {
                Ok(()) => live.progress.send_modify(|s| s.progress.done += 1),
                Err(e) => {
                    failure.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert_with(|| format!("storing case {}: {e}", case.index));
                    live.cancel.store(true, Ordering::SeqCst);
                }
            })
        }));
        let failure = match run {
            Err(panic) => Some(panic_message(panic.as_ref())),
            Ok(_) => failure.into_inner().unwrap_or_else(|p| p.into_inner()),
        };
        let progress = live.progress.borrow().progress;
        let status = match failure {
            Some(_) => CampaignStatus::Failed,
            None if progress.done == progress.total => CampaignStatus::Completed,
            None if self.stopping.load(Ordering::SeqCst) => CampaignStatus::Interrupted,
            None => CampaignStatus::Cancelled,
        };
        self.finish(id, live, status, failure);
    }
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    let text = panic.downcast_ref::<&str>().copied().or_else(|| panic.downcast_ref::<String>().map(String::as_str));
    format!("a case panicked: {}", text.unwrap_or("(no message)"))
}

/// Starts the runner thread; it takes messages until [`Message::Stop`] or until every sender is gone.
pub fn spawn(shared: Arc<Shared>) -> std::io::Result<(mpsc::Sender<Message>, JoinHandle<()>)> {
    let (jobs, queue) = mpsc::channel();
    let thread = std::thread::Builder::new().name("ftc-campaigns".to_owned()).spawn(move || {
        for message in queue {
            match message {
                Message::Run { id, plan, indices, live } => shared.execute(&id, &plan, &indices, &live),
                Message::Stop => break,
            }
        }
    })?;
    Ok((jobs, thread))
}
