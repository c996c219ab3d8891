//! Work on Rust threads while the calling Python thread waits with the interpreter
//! released, reports progress, and turns Ctrl-C into a stop flag.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the waiting thread looks at the work and at the interpreter's signals.
const POLL: Duration = Duration::from_millis(20);

/// What the work reads and counts while it runs.
#[derive(Default)]
pub struct Progress {
    /// Units of work done (cases, flights).
    pub done: AtomicUsize,
    /// Set on Ctrl-C: no new unit should start.
    pub stop: AtomicBool,
}

impl Progress {
    pub fn tick(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }

    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// Runs `work` on a thread of its own; meanwhile calls `report(done, total)` as units
/// finish (and once at the end) and, on Ctrl-C (`check_signals`), sets `progress.stop`.
pub fn wait<T: Send>(
    py: Python<'_>,
    progress: &Progress,
    total: usize,
    report: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let mut reported = None;
    std::thread::scope(|scope| {
        let worker = scope.spawn(work);
        loop {
            let finished = py.detach(|| {
                std::thread::sleep(POLL);
                worker.is_finished()
            });
            if !progress.stopped() && py.check_signals().is_err() {
                // The interrupt is answered by the work stopping early.
                progress.stop.store(true, Ordering::Relaxed);
            }
            let done = progress.done.load(Ordering::Relaxed);
            if let Some(report) = report.filter(|_| reported != Some(done) || finished) {
                report.call1((done, total))?;
                reported = Some(done);
            }
            if finished {
                return Ok(worker.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)));
            }
        }
    })
}
