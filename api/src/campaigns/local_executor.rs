//! The local executor: one thread that runs the queued campaigns one after the other, the
//! cases of each on a rayon pool of the service's workers (`ftc::campaign::run`), storing
//! every finished case as it finishes.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;

use ftc::campaign;

use super::executor::{Executor, ExecutorHealth, Job};
use super::registry::{LiveCampaign, Registry};
use super::store::Record;
use crate::jobs::model::{Status, Summary};
use crate::sync::lock;

/// What the runner thread is asked to do.
enum Message {
    Run(Job),
    /// Leave the loop. Sent once `stopping` is set, so the campaigns queued before it are
    /// taken as interrupted and no campaign is queued after it.
    Stop,
}

/// The executor of the service's own threads.
#[derive(Debug)]
pub struct LocalExecutor {
    registry: Arc<Registry>,
    /// Set when the service shuts down: what runs stops, what waits is interrupted.
    stopping: Arc<AtomicBool>,
    /// The runner's queue; locked while queueing and while stopping, so nothing is queued after the stop.
    jobs: Mutex<mpsc::Sender<Message>>,
    thread: Mutex<Option<JoinHandle<()>>>,
}

impl LocalExecutor {
    /// Starts the runner thread, with `threads` rayon threads per campaign.
    pub fn spawn(registry: Arc<Registry>, threads: usize) -> std::io::Result<Self> {
        let (jobs, queue) = mpsc::channel();
        let stopping = Arc::new(AtomicBool::new(false));
        let runner = Runner { registry: registry.clone(), stopping: stopping.clone(), threads: threads.max(1) };
        let thread = std::thread::Builder::new().name("ftc-campaigns".to_owned()).spawn(move || {
            for message in queue {
                match message {
                    Message::Run(job) => runner.execute(&job),
                    Message::Stop => break,
                }
            }
        })?;
        Ok(Self { registry, stopping, jobs: Mutex::new(jobs), thread: Mutex::new(Some(thread)) })
    }
}

impl Executor for LocalExecutor {
    fn submit(&self, job: Job) -> Result<(), Job> {
        let jobs = lock(&self.jobs);
        if self.stopping.load(Ordering::SeqCst) {
            return Err(job);
        }
        jobs.send(Message::Run(job)).map_err(|e| match e.0 {
            Message::Run(job) => job,
            Message::Stop => unreachable!("only jobs are sent here"),
        })
    }

    /// The runner sees the flag before the next case and ends the campaign.
    fn cancel(&self, _id: &str, _live: Arc<LiveCampaign>) {}

    /// Nothing survives the process: what was queued or running is interrupted.
    fn adopt(&self, records: Vec<Record>) {
        for record in records {
            if let Err(e) = self.registry.store.set_status(&Summary {
                status: Status::Interrupted,
                message: None,
                ..record.summary.clone()
            }) {
                tracing::error!(campaign = record.summary.id, error = %e, "marking the campaign interrupted");
            }
        }
    }

    /// The running campaign stops after its cases in flight, the queued ones are interrupted.
    fn stop(&self) {
        let jobs = lock(&self.jobs);
        self.stopping.store(true, Ordering::SeqCst);
        for live in self.registry.live().values() {
            live.cancel.store(true, Ordering::SeqCst);
        }
        jobs.send(Message::Stop).ok();
    }

    fn join(&self) {
        let thread = lock(&self.thread).take();
        if thread.is_some_and(|t| t.join().is_err()) {
            tracing::error!("the campaign runner panicked");
        }
    }

    fn health(&self) -> ExecutorHealth {
        ExecutorHealth { executor: "local", connected: true }
    }

    fn accepting(&self) -> bool {
        !self.stopping.load(Ordering::SeqCst)
    }
}

/// The runner thread's part.
struct Runner {
    registry: Arc<Registry>,
    stopping: Arc<AtomicBool>,
    threads: usize,
}

impl Runner {
    fn execute(&self, Job { id, indices, live }: &Job) {
        let registry = &self.registry;
        if !live.claim() {
            return; // cancelled while queued
        }
        if self.stopping.load(Ordering::SeqCst) {
            return self.interrupt(id, live);
        }
        match registry.mark_running(live) {
            Ok(true) => {}
            Ok(false) => return,
            Err(e) if e.is_unavailable() && registry.hand_over(id, live) => return,
            Err(e) => return registry.end(id, live, Status::Failed, Some(e.to_string())),
        }
        let failure: Mutex<Option<String>> = Mutex::new(None);
        // The database went away (on a store that replicas share): the campaign is handed over.
        let unreachable = AtomicBool::new(false);
        let run = catch_unwind(AssertUnwindSafe(|| {
            campaign::run(&live.plan, indices, Some(self.threads), &live.cancel, |case| {
                if let Err(e) = registry.record_cases(id, live, std::slice::from_ref(case)) {
                    unreachable.fetch_or(e.is_unavailable(), Ordering::SeqCst);
                    lock(&failure).get_or_insert_with(|| format!("storing case {}: {e}", case.index));
                    live.cancel.store(true, Ordering::SeqCst);
                }
            })
        }));
        let failure = match run {
            Err(panic) => Some(panic_message(panic.as_ref())),
            Ok(_) => lock(&failure).take(),
        };
        if unreachable.load(Ordering::SeqCst) && registry.hand_over(id, live) {
            return;
        }
        let progress = live.progress.borrow().progress;
        let status = match failure {
            Some(_) => Status::Failed,
            None if progress.done == progress.total => Status::Completed,
            None if self.stopping.load(Ordering::SeqCst) => return self.interrupt(id, live),
            None => Status::Cancelled,
        };
        registry.end(id, live, status, failure);
    }

    /// Ends campaign `id`, stopped by the shutdown: handed over to the other replicas where
    /// the store has them, else `interrupted`.
    fn interrupt(&self, id: &str, live: &Arc<LiveCampaign>) {
        if !self.registry.hand_over(id, live) {
            self.registry.end(id, live, Status::Interrupted, None);
        }
    }
}

/// The message of a caught panic.
pub fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    let text = panic.downcast_ref::<&str>().copied().or_else(|| panic.downcast_ref::<String>().map(String::as_str));
    format!("a case panicked: {}", text.unwrap_or("(no message)"))
}
