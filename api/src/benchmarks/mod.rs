//! Benchmark runs as durable jobs: `POST /v1/benchmarks` stores a run of the benchmark
//! suite (`ftc::benchmark`, the report `ftc benchmark` writes) and queues it; one run at a
//! time flies on the service's `workers` threads, its progress counted per flight. Runs
//! are listed, followed and cancelled as campaigns are, through the same live-job
//! registry ([`crate::jobs`]).
//!
//! The runs live in their own store ([`store::BenchmarkStore`]; SQLite by default, a file
//! beside the campaigns'). A finished report is stored whole; a run the service stopped in
//! (queued or running) is queued again when it starts, and flies from its first flight:
//! reruns repeat bit for bit, so its report is the one the first run would have written.
//! On a store that replicas share ([`crate::jobs::replicas`]) a run is held under a lease
//! by the replica that queued it, and the run of a replica that stops or dies is taken over
//! (flown again from its first flight) by another.

pub mod model;
pub mod postgres;
pub mod sqlite;
pub mod store;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use tokio::sync::watch;

use ftc::benchmark::{self, Report, Suite};

use crate::config::Config;
use crate::error::ApiError;
use crate::jobs::model::{Progress, Status, Summary};
use crate::jobs::registry::{LiveJob, Registry};
use crate::jobs::replicas::{self, Held, Keeper, Replicas, Replicated};
use crate::sync::lock;
use model::{BenchmarkDetail, BenchmarkList, BenchmarkRequest, BenchmarkSummary};
use store::BenchmarkStore;

/// A run that is queued or running, with its request.
type LiveRun = LiveJob<BenchmarkRequest>;

/// The benchmark runs of the service; cheap to clone. Every method but [`Self::stop`] and
/// [`Self::join`] blocks on the store: call them through [`Self::call`].
#[derive(Debug, Clone)]
pub struct Benchmarks {
    shared: Arc<Runs>,
    queue: mpsc::Sender<String>,
    worker: Arc<Mutex<Option<JoinHandle<()>>>>,
    /// Renews the leases and takes over orphans, on a store that replicas share.
    keeper: Option<Arc<Keeper>>,
}

#[derive(Debug)]
struct Runs {
    registry: Registry<dyn BenchmarkStore, BenchmarkRequest>,
    suite: Suite,
    stopping: AtomicBool,
    /// Most runs the store keeps.
    max: usize,
    threads: usize,
}

impl Benchmarks {
    /// Starts the worker on `store` and queues the runs it holds as queued or running (on a
    /// store that replicas share: those no live replica holds, as they are found).
    pub fn open(config: &Config, store: Arc<dyn BenchmarkStore>) -> std::io::Result<Self> {
        let replicated = store.replicas().is_some();
        if let Some(replicas) = store.replicas() {
            replicas.lease_jobs();
        }
        let active = if replicated { Vec::new() } else { store.active().map_err(std::io::Error::other)? };
        let shared = Arc::new(Runs {
            registry: Registry::new(store),
            suite: Suite::published(),
            stopping: AtomicBool::new(false),
            max: config.max_campaigns,
            threads: config.workers.max(1),
        });
        let (queue, jobs) = mpsc::channel::<String>();
        for id in active {
            let BenchmarkDetail { summary: BenchmarkSummary(summary), request, .. } =
                shared.registry.store.get(&id).map_err(std::io::Error::other)?;
            let summary =
                Summary { status: Status::Queued, progress: Progress { done: 0, ..summary.progress }, ..summary };
            shared.publish(request, summary);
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
        let mut benchmarks = Self { shared, queue, worker: Arc::new(Mutex::new(Some(worker))), keeper: None };
        if replicated {
            benchmarks.keeper = Some(Arc::new(replicas::keep(Arc::new(benchmarks.clone()), "benchmarks")?));
        }
        Ok(benchmarks)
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

    fn registry(&self) -> &Registry<dyn BenchmarkStore, BenchmarkRequest> {
        &self.shared.registry
    }

    /// Checks `request` against the suite, stores the run and queues it.
    pub fn create(&self, request: BenchmarkRequest) -> Result<Summary, ApiError> {
        let suite = &self.shared.suite;
        let cases = request.cases(suite)?;
        let total = benchmark::count_flights(suite, &cases, &request.designs, request.reduced)
            .map_err(|e| ApiError::Internal(format!("the published suite: {e}")))?;
        let id = uuid::Uuid::new_v4().simple().to_string();
        self.registry().store.insert(&id, &request, total, self.shared.max)?;
        let summary = Summary::queued(id.clone(), total);
        self.shared.publish(request, summary.clone());
        self.queue.send(id).map_err(|_| ApiError::Internal("the benchmark worker has stopped".to_owned()))?;
        Ok(summary)
    }

    /// Run `id`: its request, status, progress and, once completed, its report.
    pub fn detail(&self, id: &str) -> Result<BenchmarkDetail, ApiError> {
        let mut detail = self.registry().store.get(id)?;
        detail.summary = BenchmarkSummary(self.registry().current(detail.summary.0));
        // The report is stored just before the run ends: it shows with `completed`.
        if !detail.summary.0.status.is_final() {
            detail.report = None;
        }
        Ok(detail)
    }

    /// The stored runs `offset..offset + limit`, oldest first.
    pub fn list(&self, offset: usize, limit: usize) -> Result<BenchmarkList, ApiError> {
        let (stored, total) = self.registry().store.list(offset, limit)?;
        let benchmarks = stored.into_iter().map(|summary| BenchmarkSummary(self.registry().current(summary))).collect();
        Ok(BenchmarkList { total, offset, limit, benchmarks })
    }

    /// The summary of run `id` as it changes; its last value has a final status (one that
    /// another replica flies is followed through the store).
    pub fn watch(&self, id: &str) -> Result<watch::Receiver<Summary>, ApiError> {
        if let Some(live) = self.registry().running(id) {
            return Ok(live.progress.subscribe());
        }
        let summary = self.registry().store.get(id)?.summary.0;
        Ok(match self.registry().store.replicas() {
            Some(replicas) if !summary.status.is_final() => replicas.follow(summary),
            _ => watch::channel(summary).1,
        })
    }

    /// Cancels run `id` when it is queued or running (`Some`: its summary; the flights in
    /// flight finish, no new one starts, the status becomes `cancelled`), or removes a
    /// stopped one (`None`), as campaigns are cancelled.
    pub fn cancel(&self, id: &str) -> Result<Option<Summary>, ApiError> {
        let Some(run) = self.registry().running(id) else {
            if let Some(replicas) = self.registry().store.replicas() {
                if replicas.request_cancel(id)? {
                    return Ok(Some(self.registry().store.get(id)?.summary.0));
                }
            }
            self.registry().store.delete(id)?;
            return Ok(None);
        };
        run.cancel.store(true, Ordering::SeqCst);
        let summary = run.summary();
        if run.claim() {
            // Not started: it ends now, and the worker skips it.
            self.registry().end(id, &run, Status::Cancelled, None);
        }
        Ok(Some(summary))
    }

    /// Starts the shutdown: the run in flight stops before its next flight and stays
    /// queued for the next start. Does not block.
    pub fn stop(&self) {
        if let Some(keeper) = &self.keeper {
            keeper.stop();
        }
        self.shared.stopping.store(true, Ordering::SeqCst);
        // Wakes the worker when it waits for a run.
        self.queue.send(String::new()).ok();
    }

    /// Waits until the worker has stopped (after [`Self::stop`]).
    pub async fn join(&self) {
        let Some(worker) = lock(&self.worker).take() else {
            return;
        };
        let keeper = self.keeper.clone();
        let joined = tokio::task::spawn_blocking(move || {
            if let Some(keeper) = keeper {
                keeper.join();
            }
            worker.join()
        });
        if joined.await.map_or(true, |joined| joined.is_err()) {
            tracing::error!("the benchmark worker panicked");
        }
    }
}

/// The benchmark runs among replicas.
impl Replicated for Benchmarks {
    fn replicas(&self) -> &Replicas {
        self.registry().store.replicas().expect("kept only on a store that replicas share")
    }

    fn live(&self) -> Vec<String> {
        self.registry().live().keys().cloned().collect()
    }

    fn accepting(&self) -> bool {
        !self.shared.stopping.load(Ordering::SeqCst)
    }

    fn cancel_here(&self, id: &str) {
        tracing::info!(benchmark = id, "cancelled through another replica");
        if let Err(e) = self.cancel(id) {
            tracing::error!(benchmark = id, error = %e, "cancelling the benchmark run");
        }
    }

    fn lost(&self, id: &str) {
        self.registry().lose(id);
    }

    /// Queues the run again from its first flight (or ends it, cancelled).
    fn take_over(&self, Held { id, cancel_requested }: Held) {
        let store = &self.registry().store;
        let taken =
            store.get(&id).and_then(|BenchmarkDetail { summary: BenchmarkSummary(summary), request, .. }| {
                let status = if cancel_requested { Status::Cancelled } else { Status::Queued };
                let summary = Summary { status, progress: Progress { done: 0, ..summary.progress }, ..summary };
                store.set_status(&summary)?;
                if !cancel_requested {
                    self.shared.publish(request, summary);
                    self.queue.send(id.clone()).ok();
                }
                Ok(())
            });
        if let Err(e) = taken {
            tracing::error!(benchmark = id, error = %e, "taking the benchmark run over");
        }
    }
}

impl Runs {
    /// Publishes a queued run of `request`.
    fn publish(&self, request: BenchmarkRequest, summary: Summary) {
        let id = summary.id.clone();
        self.registry.live().insert(id, Arc::new(LiveRun::new(request, summary)));
    }

    /// Flies run `id` and stores its report, unless it is cancelled or the service stops first.
    fn run(&self, id: &str) {
        let registry = &self.registry;
        // Not live: the wake-up of `stop`; claimed already: cancelled while queued.
        let Some(run) = registry.running(id).filter(|run| run.claim()) else {
            return;
        };
        match registry.mark_running(&run) {
            Ok(true) => {}
            Ok(false) => return,
            Err(e) if e.is_unavailable() && registry.hand_over(id, &run) => return,
            Err(e) => return registry.end(id, &run, Status::Failed, Some(e.to_string())),
        }
        let request = &run.plan;
        let outcome = request.cases(&self.suite).map_err(|e| e.to_string()).and_then(|cases| {
            let on_flight = || {
                // A flight is counted, not stored: nothing can fail.
                let _ = registry.record(&run, || Ok(1));
            };
            let stopped = || self.stopping.load(Ordering::SeqCst) || run.is_cancelled();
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
        match outcome {
            Ok(Some(report)) => match registry.store.complete(id, &report) {
                Ok(()) => {
                    run.progress.send_modify(|s| s.progress.done = s.progress.total);
                    registry.end(id, &run, Status::Completed, None);
                }
                Err(e) if e.is_unavailable() && registry.hand_over(id, &run) => {}
                Err(e) => registry.end(id, &run, Status::Failed, Some(format!("storing the report: {e}"))),
            },
            Ok(None) if run.is_cancelled() => registry.end(id, &run, Status::Cancelled, None),
            // Stopped: still `running` in the store, queued again at the next start (or by
            // another replica).
            Ok(None) => {
                registry.hand_over(id, &run);
            }
            Err(message) => registry.end(id, &run, Status::Failed, Some(message)),
        }
    }
}
