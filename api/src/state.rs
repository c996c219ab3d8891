//! What every handler shares: the settings, the worker pool and the campaigns.

use std::sync::Arc;

use crate::benchmarks::sqlite::SqliteBenchmarks;
use crate::benchmarks::Benchmarks;
use crate::campaigns::fleet::Fleet;
use crate::campaigns::sqlite::SqliteStore;
use crate::campaigns::Campaigns;
use crate::clients::Clients;
use crate::config::Config;
use crate::pool::Pool;

/// Shared state of the router; cheap to clone.
#[derive(Debug, Clone)]
pub struct AppState {
    pub config: Arc<Config>,
    pub pool: Pool,
    pub campaigns: Campaigns,
    pub benchmarks: Benchmarks,
    /// The computations in flight per client.
    pub clients: Clients,
}

impl AppState {
    /// The state of a service with `config`; opens the job stores (SQLite files in
    /// `config.data_dir`), starts the campaigns' executor (the worker fleet behind `fleet`
    /// when given) and the benchmark worker.
    pub fn new(config: Config, fleet: Option<Fleet>) -> std::io::Result<Self> {
        let pool = Pool::new(config.workers, config.queue, config.timeout(), config.response_memory);
        let campaigns = Campaigns::open(&config, Arc::new(SqliteStore::open(&config.data_dir)?), fleet)?;
        let benchmarks = Benchmarks::open(&config, Arc::new(SqliteBenchmarks::open(&config.data_dir)?))?;
        Ok(Self { config: Arc::new(config), pool, campaigns, benchmarks, clients: Clients::default() })
    }
}
