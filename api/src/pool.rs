//! Runs the CPU-bound simulations off the async runtime, behind a concurrency limit.
//!
//! At most `workers` computations run at once on tokio's blocking threads; up to
//! `queue` more wait for a worker. A request beyond that is turned away at once
//! with 503 and `Retry-After` instead of queueing without bound. A computation
//! keeps its worker until it finishes, so the limit always matches the CPU actually
//! in use; a simulation finishes early when its client has gone (it checks at every
//! output sample, [`crate::encode::UntilGone`]).

use std::sync::Arc;
use std::time::Duration;

use tokio::sync::Semaphore;

use crate::error::ApiError;

/// The worker pool; cheap to clone.
#[derive(Debug, Clone)]
pub struct Pool {
    /// Admission: one permit per running or waiting computation.
    admitted: Arc<Semaphore>,
    /// One permit per running computation.
    running: Arc<Semaphore>,
    workers: usize,
    queue: usize,
    timeout: Duration,
}

/// What a turned-away client is told to wait (`Retry-After`, s).
pub const RETRY_AFTER_SECONDS: u64 = 1;

impl Pool {
    /// A pool of `workers` (at least one), `queue` waiting places and a per-computation timeout.
    pub fn new(workers: usize, queue: usize, timeout: Duration) -> Self {
        let workers = workers.max(1);
        Self {
            admitted: Arc::new(Semaphore::new(workers + queue)),
            running: Arc::new(Semaphore::new(workers)),
            workers,
            queue,
            timeout,
        }
    }

    /// Number of computations that may run at once.
    pub fn workers(&self) -> usize {
        self.workers
    }

    /// Number of computations that may wait for a worker.
    pub fn queue(&self) -> usize {
        self.queue
    }

    /// Computations running or waiting now.
    pub fn in_flight(&self) -> usize {
        self.workers + self.queue - self.admitted.available_permits()
    }

    /// Runs `job` on a blocking thread once a worker is free, or fails fast when the queue is full.
    pub async fn run<T, F>(&self, job: F) -> Result<T, ApiError>
    where
        T: Send + 'static,
        F: FnOnce() -> T + Send + 'static,
    {
        let admitted = self
            .admitted
            .clone()
            .try_acquire_owned()
            .map_err(|_| ApiError::Overloaded { retry_after: RETRY_AFTER_SECONDS })?;
        let work = async {
            let running = self.running.clone().acquire_owned().await.expect("the pool's semaphore is never closed");
            tokio::task::spawn_blocking(move || {
                let _permits = (admitted, running);
                job()
            })
            .await
            .map_err(|e| ApiError::Internal(format!("simulation worker failed: {e}")))
        };
        tokio::time::timeout(self.timeout, work)
            .await
            .map_err(|_| ApiError::Timeout { seconds: self.timeout.as_secs_f64() })?
    }
}
