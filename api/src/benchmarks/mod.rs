//! Benchmark runs as durable jobs: `POST /v1/benchmarks` stores a run of the benchmark
//! suite (`ftc::benchmark`, the report `ftc benchmark` writes) and queues it; one run at a
//! time flies on the service's `workers` threads, its progress counted per flight.
//!
//! The runs live in their own SQLite file beside the campaigns' ([`store`]), with the
//! campaigns' statuses and progress ([`crate::campaigns::model`]). A finished report is
//! stored whole; a run the service stopped in (queued or running) is queued again when it
//! starts, and flies from its first flight: reruns repeat bit for bit, so its report is
//! the one the first run would have written.

pub mod model;
pub mod store;

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use ftc::benchmark::{self, Report, Suite};

use crate::campaigns::model::{CampaignStatus, Progress};
use crate::config::Config;
use crate::error::ApiError;
use crate::sync::lock;
use model::{BenchmarkDetail, BenchmarkRequest, BenchmarkSummary};
use store::BenchmarkStore;

/// The benchmark runs of the service; cheap to clone. Every method but [`Self::stop`] and
/// [`Self::join`] blocks on the store: call them through [`Self::call`].
#[derive(Debug, Clone)]
pub struct Benchmarks {
    shared: Arc<Runs>,
    queue: mpsc::Sender<String>,
    worker: Arc<Mutex<Option<JoinHandle<()>>>>,
}

#[derive(Debug)]
struct Runs {
    store: BenchmarkStore,
    suite: Suite,
    /// Flights flown of the run in flight, by id.
    live: Mutex<HashMap<String, Arc<AtomicUsize>>>,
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
            suite: Suite::v1(),
            live: Mutex::default(),
            stopping: AtomicBool::new(false),
            max: config.max_campaigns,
            threads: config.workers.max(1),
        });
        let (queue, jobs) = mpsc::channel::<String>();
        for id in active {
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
    pub fn create(&self, request: BenchmarkRequest) -> Result<BenchmarkSummary, ApiError> {
        let suite = &self.shared.suite;
        let cases = request.cases(suite)?;
        let total = benchmark::count_flights(suite, &cases, &request.designs, request.reduced)
            .map_err(|e| ApiError::Internal(format!("the published suite: {e}")))?;
        let id = uuid::Uuid::new_v4().simple().to_string();
        self.shared.store.insert(&id, &request, total, self.shared.max)?;
        self.queue.send(id.clone()).map_err(|_| ApiError::Internal("the benchmark worker has stopped".to_owned()))?;
        Ok(BenchmarkSummary {
            id,
            status: CampaignStatus::Queued,
            progress: Progress { done: 0, total },
            message: None,
        })
    }

    /// Run `id`: its request, status, progress and, once completed, its report.
    pub fn detail(&self, id: &str) -> Result<BenchmarkDetail, ApiError> {
        let mut detail = self.shared.store.get(id)?;
        if let Some(done) = lock(&self.shared.live).get(id) {
            detail.summary.progress.done = done.load(Ordering::SeqCst);
        }
        Ok(detail)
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
    /// Flies run `id` and stores its report, unless the service stops first.
    fn run(&self, id: &str) {
        let request = match self.store.get(id) {
            Ok(detail) => detail.request,
            Err(e) => return tracing::error!(%id, error = %e, "benchmark run not readable"),
        };
        let done = Arc::new(AtomicUsize::new(0));
        lock(&self.live).insert(id.to_owned(), done.clone());
        let outcome =
            self.store.set_status(id, CampaignStatus::Running, None).map_err(|e| e.to_string()).and_then(|()| {
                let cases = request.cases(&self.suite).map_err(|e| e.to_string())?;
                let on_flight = || {
                    done.fetch_add(1, Ordering::SeqCst);
                };
                let stopped = || self.stopping.load(Ordering::SeqCst);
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
        let stored = match outcome {
            Ok(Some(report)) => self.store.complete(id, &report),
            Ok(None) => Ok(()), // stopped: still `running` in the store, queued again at the next start
            Err(message) => self.store.set_status(id, CampaignStatus::Failed, Some(&message)),
        };
        if let Err(e) = stored {
            tracing::error!(%id, error = %e, "storing the benchmark run");
        }
        lock(&self.live).remove(id);
    }
}
