//! Runs the CPU-bound simulations off the async runtime, behind a concurrency limit.
//!
//! At most `workers` computations run at once on tokio's blocking threads; up to
//! `queue` more wait for a worker. A request beyond that is turned away at once
//! with 503 and `Retry-After` instead of queueing without bound. A computation
//! keeps its worker while it computes, so the limit always matches the CPU actually
//! in use; a simulation finishes early when its client has gone (it checks at every
//! output sample, [`crate::encode::UntilGone`]). A computation that waits for its
//! client to read ([`Slot::pause`]) gives its worker and its queue place back meanwhile.
//!
//! A response also holds a share of the response memory ([`Pool::reserve`]) from its
//! admission to its last byte, so clients that do not read cannot grow the service's memory.

use std::sync::Arc;
use std::time::Duration;

use tokio::runtime::Handle;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::error::ApiError;

/// The worker pool; cheap to clone.
#[derive(Debug, Clone)]
pub struct Pool {
    /// Admission: one permit per running or waiting computation.
    admitted: Arc<Semaphore>,
    /// One permit per running computation.
    running: Arc<Semaphore>,
    /// The response memory, one permit per KiB.
    memory: Arc<Semaphore>,
    workers: usize,
    queue: usize,
    memory_kib: usize,
    timeout: Duration,
}

/// The share of the response memory (one part in `HEADROOM`) kept for small responses.
pub const HEADROOM: usize = 16;

/// What a turned-away client is told to wait (`Retry-After`, s).
pub const RETRY_AFTER_SECONDS: u64 = 1;

/// A computation's hold on the pool: its queue place and its worker.
#[derive(Debug)]
pub struct Slot {
    admitted: Option<OwnedSemaphorePermit>,
    running: Option<OwnedSemaphorePermit>,
    workers: Arc<Semaphore>,
    runtime: Handle,
}

impl Slot {
    /// Gives the worker and the queue place back while the computation waits for
    /// something other than the CPU (a client that does not read its response).
    pub fn pause(&mut self) {
        self.admitted = None;
        self.running = None;
    }

    /// Takes a worker again after [`Self::pause`], waiting for one. Call it on the blocking thread of the job.
    pub fn resume(&mut self) {
        if self.running.is_none() {
            self.running = self.runtime.block_on(self.workers.clone().acquire_owned()).ok();
        }
    }
}

/// A share of the response memory, given back when dropped.
#[derive(Debug)]
pub struct Reservation {
    _permit: OwnedSemaphorePermit,
}

impl Pool {
    /// A pool of `workers` (at least one), `queue` waiting places, a per-computation
    /// timeout and `memory` bytes for the responses in flight.
    pub fn new(workers: usize, queue: usize, timeout: Duration, memory: usize) -> Self {
        let workers = workers.max(1);
        let memory_kib = (memory / 1024).clamp(1, Semaphore::MAX_PERMITS);
        Self {
            admitted: Arc::new(Semaphore::new(workers + queue)),
            running: Arc::new(Semaphore::new(workers)),
            memory: Arc::new(Semaphore::new(memory_kib)),
            workers,
            queue,
            memory_kib,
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

    /// Computations running or waiting now (not those paused for their client).
    pub fn in_flight(&self) -> usize {
        self.workers + self.queue - self.admitted.available_permits()
    }

    /// Bytes of response memory reserved now.
    pub fn reserved(&self) -> usize {
        (self.memory_kib - self.memory.available_permits()) * 1024
    }

    /// Reserves `bytes` of the response memory (a response larger than all of it
    /// reserves all of it), or fails fast with 503 when that much is not free. A large
    /// response (over [`HEADROOM`] of the memory) leaves that much free for the small ones,
    /// so clients of large results that do not read cannot turn the small requests away.
    pub fn reserve(&self, bytes: usize) -> Result<Reservation, ApiError> {
        let kib = bytes.div_ceil(1024).clamp(1, self.memory_kib);
        let headroom = self.memory_kib / HEADROOM;
        let overloaded = ApiError::Overloaded { retry_after: RETRY_AFTER_SECONDS };
        if kib > headroom && self.memory.available_permits() < kib.saturating_add(headroom).min(self.memory_kib) {
            return Err(overloaded);
        }
        let kib = u32::try_from(kib).unwrap_or(u32::MAX);
        self.memory
            .clone()
            .try_acquire_many_owned(kib)
            .map(|permit| Reservation { _permit: permit })
            .map_err(|_| overloaded)
    }

    /// Runs `job` on a blocking thread once a worker is free, or fails fast when the queue is full.
    pub async fn run<T, F>(&self, job: F) -> Result<T, ApiError>
    where
        T: Send + 'static,
        F: FnOnce() -> T + Send + 'static,
    {
        self.run_in_slot(move |_| job()).await
    }

    /// [`Self::run`] for a job that may give its worker back while it waits ([`Slot::pause`]).
    pub async fn run_in_slot<T, F>(&self, job: F) -> Result<T, ApiError>
    where
        T: Send + 'static,
        F: FnOnce(&mut Slot) -> T + Send + 'static,
    {
        let admitted = self
            .admitted
            .clone()
            .try_acquire_owned()
            .map_err(|_| ApiError::Overloaded { retry_after: RETRY_AFTER_SECONDS })?;
        let work = async {
            let running = self.running.clone().acquire_owned().await.expect("the pool's semaphore is never closed");
            let mut slot = Slot {
                admitted: Some(admitted),
                running: Some(running),
                workers: self.running.clone(),
                runtime: Handle::current(),
            };
            tokio::task::spawn_blocking(move || job(&mut slot))
                .await
                .map_err(|e| ApiError::Internal(format!("simulation worker failed: {e}")))
        };
        tokio::time::timeout(self.timeout, work)
            .await
            .map_err(|_| ApiError::Timeout { seconds: self.timeout.as_secs_f64() })?
    }
}
