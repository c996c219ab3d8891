//! The one error of the job stores and its vocabulary (the kinds of job, the stores'
//! integers); what every job store does is [`super::registry::JobStore`]. The HTTP layer
//! maps [`StoreError`] to its problems (`routes/jobs.rs`).

/// The kind of a stored job, as its errors name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Campaign,
    Benchmark,
}

impl Kind {
    /// What one job is called.
    pub fn noun(self) -> &'static str {
        match self {
            Self::Campaign => "campaign",
            Self::Benchmark => "benchmark run",
        }
    }

    /// What several are called.
    pub fn plural(self) -> &'static str {
        match self {
            Self::Campaign => "campaigns",
            Self::Benchmark => "benchmark runs",
        }
    }

    /// The collection of its routes, `/v1/{collection}/{id}`.
    pub fn collection(self) -> &'static str {
        match self {
            Self::Campaign => "campaigns",
            Self::Benchmark => "benchmarks",
        }
    }
}

/// What a store operation can fail with.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// No job of this kind has this id.
    #[error("no {} `{id}`", kind.noun())]
    NotFound { kind: Kind, id: String },
    /// The store holds `max` jobs of this kind already.
    #[error(
        "the service stores at most {max} {}; delete finished ones (DELETE /v1/{}/{{id}}) to make room",
        kind.plural(),
        kind.collection()
    )]
    Full { kind: Kind, max: usize },
    /// The stored document or a result of job `id` cannot be read back; the job can still be deleted.
    #[error("{} `{id}` is damaged in the store ({reason}); DELETE /v1/{}/{id} removes it", kind.noun(), kind.collection())]
    Damaged { kind: Kind, id: String, reason: String },
    /// The storage itself failed (disk, corrupt file, a refused query, ...).
    #[error("job store: {0}")]
    Backend(String),
    /// The database cannot be reached (connection refused or lost, no connection free in
    /// time, the server shutting down): worth retrying once it is back.
    #[error("the job store is unreachable: {0}")]
    Unavailable(String),
}

impl StoreError {
    pub fn not_found(kind: Kind, id: &str) -> Self {
        Self::NotFound { kind, id: id.to_owned() }
    }

    pub fn backend(e: impl std::fmt::Display) -> Self {
        Self::Backend(e.to_string())
    }

    /// Whether the store could not be reached (rather than refusing the operation).
    pub fn is_unavailable(&self) -> bool {
        matches!(self, Self::Unavailable(_))
    }
}

/// A count or an index as the stores' integers (`i64`).
pub fn int(n: usize) -> i64 {
    i64::try_from(n).unwrap_or(i64::MAX)
}

/// A stored count or index (never negative) as a `usize`.
pub fn count(n: i64) -> usize {
    usize::try_from(n).unwrap_or(0)
}
