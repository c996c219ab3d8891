//! Durable jobs: what campaigns ([`crate::campaigns`]) and benchmark runs
//! ([`crate::benchmarks`]) share. A job is stored when it is posted, queued, run, followed
//! through its published [`model::Summary`] and ended once with a final [`model::Status`].
//!
//! - [`model`]: statuses, progress and summaries (and the contract's names for them);
//! - [`store`]: the one store error;
//! - [`sqlite`]: what the embedded stores share (opening a file, CBOR columns, counts);
//! - [`postgres`]: what the PostgreSQL stores share (the pool, the versioned schema);
//! - [`replicas`]: several services on one PostgreSQL database (leases, takeover,
//!   cancels and followers across replicas);
//! - [`registry`]: the interface both stores share, the live jobs (queued or running) and how they end.

pub mod model;
pub mod postgres;
pub mod registry;
pub mod replicas;
pub mod sqlite;
pub mod store;
