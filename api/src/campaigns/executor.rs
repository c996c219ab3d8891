//! The executor interface: what runs the cases of a campaign.
//! `LocalExecutor` (`local_executor.rs`) runs them on the service's own rayon pool;
//! [`super::fleet::FleetExecutor`] hands them to a worker fleet over NATS JetStream. Either
//! one records each finished case through [`Registry::record_cases`] and ends the campaign
//! with [`Registry::end`].

use std::sync::Arc;

use serde::Serialize;
use utoipa::ToSchema;

use super::registry::LiveCampaign;
#[cfg(doc)]
use super::registry::Registry;
use super::store::Record;

/// Run the cases `indices` of campaign `id`.
#[derive(Debug)]
pub struct Job {
    pub id: String,
    pub indices: Vec<usize>,
    pub live: Arc<LiveCampaign>,
}

/// Whether the executor can run campaigns right now.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ExecutorHealth {
    /// `local` (the service's own threads) or `nats` (a worker fleet).
    #[schema(example = "local")]
    pub executor: &'static str,
    /// False while the fleet's server is unreachable: campaigns wait, single runs still work.
    pub connected: bool,
}

/// What runs the cases of the campaigns.
pub trait Executor: Send + Sync + std::fmt::Debug {
    /// Starts (or queues) `job`; hands it back when the executor is stopping.
    fn submit(&self, job: Job) -> Result<(), Job>;

    /// Stops the cases of the cancelled campaign `id` (its cancel flag is set and it was
    /// claimed already) and ends it as `cancelled` when they have stopped.
    fn cancel(&self, id: &str, live: Arc<LiveCampaign>);

    /// Takes over the campaigns the store holds as queued or running; called once, when the
    /// service starts, before any [`Self::submit`].
    fn adopt(&self, records: Vec<Record>);

    /// Starts the shutdown; does not block.
    fn stop(&self);

    /// Waits (blocking) until the executor has stopped after [`Self::stop`].
    fn join(&self);

    fn health(&self) -> ExecutorHealth;

    /// Whether it takes new campaigns (not once it stops).
    fn accepting(&self) -> bool;
}
