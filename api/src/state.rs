//! What every handler shares: the settings, the worker pool and the campaigns.

use std::sync::Arc;

use crate::benchmarks::postgres::PgBenchmarks;
use crate::benchmarks::sqlite::SqliteBenchmarks;
use crate::benchmarks::store::BenchmarkStore;
use crate::benchmarks::Benchmarks;
use crate::campaigns::fleet::Fleet;
use crate::campaigns::postgres::PgCampaigns;
use crate::campaigns::sqlite::SqliteStore;
use crate::campaigns::store::CampaignStore;
use crate::campaigns::Campaigns;
use crate::clients::Clients;
use crate::config::Config;
use crate::jobs::postgres::Database;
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
    /// The state of a service with `config`; opens the job stores (the PostgreSQL
    /// database of `config.store`, else SQLite files in `config.data_dir`), starts the campaigns' executor (the worker fleet behind `fleet`
    /// when given) and the benchmark worker.
    pub fn new(config: Config, fleet: Option<Fleet>) -> std::io::Result<Self> {
        let pool = Pool::new(config.workers, config.queue, config.timeout(), config.response_memory);
        let (campaign_store, benchmark_store): (Arc<dyn CampaignStore>, Arc<dyn BenchmarkStore>) = match &config.store {
            Some(url) => {
                let db = Arc::new(Database::connect(&url.0)?.with_lease(config.lease()));
                (Arc::new(PgCampaigns::new(db.clone())), Arc::new(PgBenchmarks::new(db)))
            }
            None => {
                (Arc::new(SqliteStore::open(&config.data_dir)?), Arc::new(SqliteBenchmarks::open(&config.data_dir)?))
            }
        };
        let campaigns = Campaigns::open(&config, campaign_store, fleet)?;
        let benchmarks = Benchmarks::open(&config, benchmark_store)?;
        Ok(Self { config: Arc::new(config), pool, campaigns, benchmarks, clients: Clients::default() })
    }
}
