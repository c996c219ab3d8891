//! Benchmark runs as durable jobs: `POST /v1/benchmarks` stores a run of the benchmark
//! suite (`ftc::benchmark`, the report `ftc benchmark` writes) and queues it; one run at a
//! time flies on the service's `workers` threads, its progress counted per flight. Runs
//! are listed, followed and cancelled as campaigns are ([`crate::campaigns`]): their
//! summary is a `CampaignSummary`, published as it changes.
//!
//! The runs live in their own SQLite file beside the campaigns' ([`store`]), with the
//! campaigns' statuses and progress ([`crate::campaigns::model`]). A finished report is
//! stored whole; a run the service stopped in (queued or running) is queued again when it
//! starts, and flies from its first flight: reruns repeat bit for bit, so its report is
//! the one the first run would have written.

pub mod model;
pub mod store;

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use tokio::sync::watch;

use ftc::benchmark::{self, Report, Suite};

use crate::campaigns::model::{CampaignStatus, CampaignSummary, Progress};
use crate::config::Config;
use crate::error::ApiError;
use crate::sync::lock;
use model::{BenchmarkDetail, BenchmarkList, BenchmarkRequest};
use store::BenchmarkStore;

/// The benchmark runs of the service; cheap to clone. Every method but [`Self::stop`] and
/// [`Self::join`] blocks on the store: call them through [`Self::call`].
#[derive(Debug, Clone)]
pub struct Benchmarks {
    shared: Arc<Runs>,
    queue: mpsc::Sender<String>,
    worker: Arc<Mutex<Option<JoinHandle<()>>>>,
}

/// A run that is queued or running.
#[derive(Debug)]
struct LiveRun {
    /// Checked before each flight starts.
    cancel: AtomicBool,
    /// The summary as it changes; the last value sent has a final status.
    progress: watch::Sender<CampaignSummary>,
}

#[derive(Debug)]
struct Runs {
    store: BenchmarkStore,
    suite: Suite,
    /// The queued and running runs by id. Held while a run changes status, in the store
    /// and in its summary, so that a cancel and the worker agree on how it ends.
    live: Mutex<HashMap<String, Arc<LiveRun>>>,
    stopping: AtomicBool,
    /// Most runs the store keeps.
    max: usize,
    threads: usize,
}

impl Benchmarks {
    /// Opens the store in `config.data_dir`, starts the worker and queues the runs the
    /// store holds as queued or running.
    pub fn open(config: &Config) -> std::io::Result<Self> {
        let store = BenchmarkStore::open(&config.data_dir)?;
        let active = store.active().map_err(std::io::Error::other)?;
        let shared = Arc::new(Runs {
            store,
            suite: Suite::published(),
            live: Mutex::default(),
            stopping: AtomicBool::new(false),
            max: config.max_campaigns,
            threads: config.workers.max(1),
        });
        let (queue, jobs) = mpsc::channel::<String>();
        for id in active {
            let summary = shared.store.get(&id).map_err(std::io::Error::other)?.summary;
            let summary = CampaignSummary {
                status: CampaignStatus::Queued,
                progress: Progress { done: 0, ..summary.progress },
                ..summary
            };
            shared.publish(summary);
            queue.send(id).expect("the receiver is here");
        }
        let worker = {
            let shared = shared.clone();
            std::thread::Builder::new().name("ftc-benchmarks".to_owned()).spawn(move || {
                while let Ok(id) = jobs.recv() {
                    if shared.stopping.load(Ordering::SeqCst) {
                        break;
                    }
                    shared.run(&id);
                }
            })?
        };
        Ok(Self { shared, queue, worker: Arc::new(Mutex::new(Some(worker))) })
    }

    /// Runs `operation` on a blocking thread, off the async runtime.
    pub async fn call<T: Send + 'static>(
        &self,
        operation: impl FnOnce(&Self) -> Result<T, ApiError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let benchmarks = self.clone();
        tokio::task::spawn_blocking(move || operation(&benchmarks))
            .await
            .map_err(|e| ApiError::Internal(format!("benchmark operation failed: {e}")))?
    }

    /// Checks `request` against the suite, stores the run and queues it.
    pub fn create(&self, request: BenchmarkRequest) -> Result<CampaignSummary, ApiError> {
        let suite = &self.shared.suite;
        let cases = request.cases(suite)?;
        let total = benchmark::count_flights(suite, &cases, &request.designs, request.reduced)
            .map_err(|e| ApiError::Internal(format!("the published suite: {e}")))?;
        let id = uuid::Uuid::new_v4().simple().to_string();
        self.shared.store.insert(&id, &request, total, self.shared.max)?;
        let summary = CampaignSummary {
            id: id.clone(),
            status: CampaignStatus::Queued,
            progress: Progress { done: 0, total },
            message: None,
        };
        self.shared.publish(summary.clone());
        self.queue.send(id).map_err(|_| ApiError::Internal("the benchmark worker has stopped".to_owned()))?;
        Ok(summary)
    }

    /// Run `id`: its request, status, progress and, once completed, its report.
    pub fn detail(&self, id: &str) -> Result<BenchmarkDetail, ApiError> {
        let mut detail = self.shared.store.get(id)?;
        if let Some(live) = self.shared.running(id) {
            detail.summary = live.progress.borrow().clone();
        }
        Ok(detail)
    }

    /// The stored runs `offset..offset + limit`, oldest first.
    pub fn list(&self, offset: usize, limit: usize) -> Result<BenchmarkList, ApiError> {
        let (mut benchmarks, total) = self.shared.store.list(offset, limit)?;
        for summary in &mut benchmarks {
            if let Some(live) = self.shared.running(&summary.id) {
                *summary = live.progress.borrow().clone();
            }
        }
        Ok(BenchmarkList { total, offset, limit, benchmarks })
    }

    /// The summary of run `id` as it changes; its last value has a final status.
    pub fn watch(&self, id: &str) -> Result<watch::Receiver<CampaignSummary>, ApiError> {
        if let Some(live) = self.shared.running(id) {
            return Ok(live.progress.subscribe());
        }
        Ok(watch::channel(self.shared.store.get(id)?.summary).1)
    }

    /// Cancels run `id` when it is queued or running (`Some`: its summary; the flights in
    /// flight finish, no new one starts, the status becomes `cancelled`), or removes a
    /// stopped one (`None`), as campaigns are cancelled.
    pub fn cancel(&self, id: &str) -> Result<Option<CampaignSummary>, ApiError> {
        let mut live = lock(&self.shared.live);
        let Some(run) = live.get(id).cloned() else {
            drop(live);
            self.shared.store.delete(id)?;
            return Ok(None);
        };
        run.cancel.store(true, Ordering::SeqCst);
        let summary = run.progress.borrow().clone();
        if summary.status == CampaignStatus::Queued {
            // Not started: it ends now, and the worker skips it.
            self.shared.end(&mut live, &summary, CampaignStatus::Cancelled, None)?;
        }
        Ok(Some(summary))
    }

    /// Starts the shutdown: the run in flight stops before its next flight and stays
    /// queued for the next start. Does not block.
    pub fn stop(&self) {
        self.shared.stopping.store(true, Ordering::SeqCst);
        // Wakes the worker when it waits for a run.
        self.queue.send(String::new()).ok();
    }

    /// Waits until the worker has stopped (after [`Self::stop`]).
    pub async fn join(&self) {
        let Some(worker) = lock(&self.worker).take() else {
            return;
        };
        if tokio::task::spawn_blocking(move || worker.join()).await.map_or(true, |joined| joined.is_err()) {
            tracing::error!("the benchmark worker panicked");
        }
    }
}

impl Runs {
    /// Publishes the summary of a queued run.
    fn publish(&self, summary: CampaignSummary) {
        let run = LiveRun { cancel: AtomicBool::new(false), progress: watch::Sender::new(summary.clone()) };
        lock(&self.live).insert(summary.id, Arc::new(run));
    }

    /// The live run `id`, if it is queued or running.
    fn running(&self, id: &str) -> Option<Arc<LiveRun>> {
        lock(&self.live).get(id).cloned()
    }

    /// Ends the live run of `summary` with `status` (and `message`): stores it with the
    /// flights flown, publishes it, and forgets the run. `live` is the locked map.
    fn end(
        &self,
        live: &mut HashMap<String, Arc<LiveRun>>,
        summary: &CampaignSummary,
        status: CampaignStatus,
        message: Option<String>,
    ) -> Result<(), ApiError> {
        let stored = self.store.set_status(&summary.id, status, message.as_deref(), summary.progress.done);
        if let Some(run) = live.remove(&summary.id) {
            run.progress.send_modify(|s| {
                s.status = status;
                s.message = message;
            });
        }
        stored
    }

    /// Marks run `id` running; none when it is not live (cancelled while queued).
    fn start(&self, id: &str) -> Result<Option<Arc<LiveRun>>, ApiError> {
        let live = lock(&self.live);
        let Some(run) = live.get(id).cloned() else {
            return Ok(None);
        };
        self.store.set_status(id, CampaignStatus::Running, None, 0)?;
        run.progress.send_modify(|s| s.status = CampaignStatus::Running);
        Ok(Some(run))
    }

    /// Flies run `id` and stores its report, unless it is cancelled or the service stops first.
    fn run(&self, id: &str) {
        let run = match self.store.get(id).and_then(|detail| Ok((detail.request, self.start(id)?))) {
            Ok((request, Some(run))) => (request, run),
            Ok((_, None)) => return, // cancelled while queued, or the wake-up of `stop`
            Err(e) => return tracing::error!(%id, error = %e, "benchmark run not readable"),
        };
        let (request, run) = run;
        let outcome = request.cases(&self.suite).map_err(|e| e.to_string()).and_then(|cases| {
            let on_flight = || run.progress.send_modify(|s| s.progress.done += 1);
            let stopped = || self.stopping.load(Ordering::SeqCst) || run.cancel.load(Ordering::SeqCst);
            Report::fly(
                &self.suite,
                &cases,
                &request.designs,
                request.reduced,
                Some(self.threads),
                &on_flight,
                &stopped,
            )
            .map_err(|e| e.to_string())
        });
        let mut live = lock(&self.live);
        let summary = run.progress.borrow().clone();
        let stored = match outcome {
            Ok(Some(report)) => self.store.complete(id, &report).and_then(|()| {
                let done = Progress { done: summary.progress.total, ..summary.progress };
                run.progress.send_modify(|s| s.progress = done);
                self.end(&mut live, &CampaignSummary { progress: done, ..summary }, CampaignStatus::Completed, None)
            }),
            Ok(None) if run.cancel.load(Ordering::SeqCst) => {
                self.end(&mut live, &summary, CampaignStatus::Cancelled, None)
            }
            // Stopped: still `running` in the store, queued again at the next start.
            Ok(None) => Ok(()),
            Err(message) => self.end(&mut live, &summary, CampaignStatus::Failed, Some(message)),
        };
        if let Err(e) = stored {
            tracing::error!(%id, error = %e, "storing the benchmark run");
        }
    }
}
