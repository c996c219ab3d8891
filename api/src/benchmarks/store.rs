//! The benchmark runs' store interface: each run's request, status, flights flown when it
//! stopped and finished report. [`super::sqlite::SqliteBenchmarks`] is the embedded
//! default. Every method blocks: async code calls them through `spawn_blocking`.

use ftc::benchmark::Report;

use super::model::{BenchmarkDetail, BenchmarkRequest};
use crate::jobs::model::Summary;
use crate::jobs::registry::JobStore;
use crate::jobs::store::StoreError;

/// Benchmark runs and their reports.
pub trait BenchmarkStore: JobStore {
    /// Stores a new queued run of `total` flights, unless `max` runs are stored already.
    fn insert(&self, id: &str, request: &BenchmarkRequest, total: usize, max: usize) -> Result<(), StoreError>;

    /// Stores the report of run `id` (its status is stored when it ends).
    fn complete(&self, id: &str, report: &Report) -> Result<(), StoreError>;

    /// Run `id` as stored (the progress of a run in flight is that of its last stop).
    fn get(&self, id: &str) -> Result<BenchmarkDetail, StoreError>;

    /// The runs `offset..offset + limit`, oldest first, and how many are stored.
    fn list(&self, offset: usize, limit: usize) -> Result<(Vec<Summary>, usize), StoreError>;

    /// Removes run `id` (a stopped one: the caller checks).
    fn delete(&self, id: &str) -> Result<(), StoreError>;

    /// The ids of the runs queued or running, oldest first.
    fn active(&self) -> Result<Vec<String>, StoreError>;
}
