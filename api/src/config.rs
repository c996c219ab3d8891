//! Settings of the service: the command-line options of `ftc-api`, each with an environment variable.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

/// How the service listens and protects itself.
#[derive(Debug, Clone, clap::Args)]
pub struct Config {
    /// Address to listen on (port 0 picks a free port).
    #[arg(long, env = "FTC_ADDR", default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Simulations that run at once (default: the number of cores).
    #[arg(long, env = "FTC_WORKERS", default_value_t = default_workers())]
    pub workers: usize,
    /// Simulations that may wait for a worker; beyond that requests get 503 with Retry-After.
    #[arg(long, env = "FTC_QUEUE", default_value_t = 8)]
    pub queue: usize,
    /// Per-request time limit for the computation (s), waiting in the queue included.
    #[arg(long, env = "FTC_TIMEOUT", default_value_t = 60.0, value_parser = positive_seconds)]
    pub timeout: f64,
    /// Time a response may wait for its client to read before the connection is closed
    /// and the run behind it stopped (s).
    #[arg(long, env = "FTC_WRITE_TIMEOUT", default_value_t = 10.0, value_parser = positive_seconds)]
    pub write_timeout: f64,
    /// Time a connection may stay open with nothing read or written (s); at least the
    /// per-request time limit plus a few seconds.
    #[arg(long, env = "FTC_IDLE_TIMEOUT", default_value_t = 75.0, value_parser = positive_seconds)]
    pub idle_timeout: f64,
    /// Memory the responses in flight may hold together (bytes): each reserves its result's
    /// size from admission to its last byte; beyond that requests get 503 with Retry-After.
    #[arg(long, env = "FTC_RESPONSE_MEMORY", default_value_t = 192 << 20)]
    pub response_memory: usize,
    /// Computations (simulations, comparisons, plots) one client may have in flight at once,
    /// a client being its token, else its address; beyond that requests get 429. 0: no limit.
    #[arg(long, env = "FTC_CLIENT_LIMIT", default_value_t = 4)]
    pub client_limit: usize,
    /// Largest accepted request body (bytes).
    #[arg(long, env = "FTC_BODY_LIMIT", default_value_t = 1 << 20)]
    pub body_limit: usize,
    /// Compute budget per request: integration steps x state size (17), summed over the runs of the request.
    #[arg(long, env = "FTC_MAX_WORK", default_value_t = 20_000_000)]
    pub max_work: u64,
    /// Folder with the packaged FMUs (`cargo run --release -p ftc-fmu` writes them to target/fmu).
    #[arg(long, env = "FTC_FMU_DIR", default_value = "target/fmu")]
    pub fmu_dir: PathBuf,
    /// Folder of the job stores (`campaigns.sqlite`, `benchmarks.sqlite`), created when missing.
    #[arg(long, env = "FTC_DATA_DIR", default_value = "ftc-data")]
    pub data_dir: PathBuf,
    /// Keep the durable jobs in this PostgreSQL database (`postgres://user:password@host:port/database`)
    /// instead of the SQLite files of `--data-dir`. Prefer the variable to the option.
    #[arg(long, env = "FTC_STORE", hide_env_values = true)]
    pub store: Option<Secret>,
    /// With `--store`: how long a replica's hold on the campaigns and benchmark runs it runs
    /// lasts unless renewed (s; renewed every quarter of it). A replica that dies leaves them
    /// to another within about this time (docs/service.md, Replicas).
    #[arg(long, env = "FTC_LEASE", default_value_t = 10.0, value_parser = positive_seconds)]
    pub lease: f64,
    /// Most cases one campaign may have (more: 422 `limit`); default 10,000, with `--nats` 1,000,000.
    #[arg(long, env = "FTC_MAX_CAMPAIGN_CASES")]
    pub max_campaign_cases: Option<usize>,
    /// Most campaigns the store keeps (more: 422 `limit`; delete finished ones to make room).
    #[arg(long, env = "FTC_MAX_CAMPAIGNS", default_value_t = 100)]
    pub max_campaigns: usize,
    /// Run campaigns on a worker fleet through this NATS JetStream server (`nats://host:4222`;
    /// credentials from FTC_NATS_USER/FTC_NATS_PASSWORD or FTC_NATS_TOKEN, or their _FILE forms).
    #[arg(long, env = "FTC_NATS")]
    pub nats: Option<String>,
    /// Cases per batch of the fleet's work queue.
    #[arg(long, env = "FTC_NATS_BATCH", default_value_t = 16, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub nats_batch: u64,
    /// Time a worker has to acknowledge a batch, or send a progress ack, before the batch is delivered again (s).
    #[arg(long, env = "FTC_NATS_ACK_WAIT", default_value_t = 30.0, value_parser = positive_seconds)]
    pub nats_ack_wait: f64,
    /// Deliveries of a batch before its cases are marked `failed`.
    #[arg(long, env = "FTC_NATS_MAX_DELIVER", default_value_t = 5, value_parser = clap::value_parser!(i64).range(1..=1000))]
    pub nats_max_deliver: i64,
    /// Bearer token that the mutating campaign requests (create, cancel, resume) must send as
    /// `Authorization: Bearer TOKEN`; none by default. Prefer the variable to the option.
    #[arg(long, env = "FTC_API_TOKEN", hide_env_values = true)]
    pub api_token: Option<Secret>,
    /// With an API token, require it on every `/v1` request but `GET /v1/health`, reads included.
    #[arg(long, env = "FTC_API_TOKEN_READS")]
    pub api_token_reads: bool,
    /// With an API token, require it on the computations too (simulations, comparisons, plots).
    #[arg(long, env = "FTC_API_TOKEN_COMPUTE")]
    pub api_token_compute: bool,
}

/// A secret setting: kept out of `Debug` output (and so out of the logs).
#[derive(Clone, PartialEq, Eq)]
pub struct Secret(pub String);

impl std::fmt::Debug for Secret {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("(hidden)")
    }
}

impl std::str::FromStr for Secret {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        if text.is_empty() {
            return Err("the token is empty".to_owned());
        }
        Ok(Self(text.to_owned()))
    }
}

fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s.is_finite() && s < 1e9 => Ok(s),
        _ => Err(format!("`{text}` is not a number of seconds > 0")),
    }
}

fn default_workers() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

impl Config {
    /// The per-request time limit.
    pub fn timeout(&self) -> Duration {
        Duration::from_secs_f64(self.timeout)
    }

    /// How long a response may wait for its client to read.
    pub fn write_timeout(&self) -> Duration {
        Duration::from_secs_f64(self.write_timeout)
    }

    /// How long a connection may stay open with nothing moving.
    pub fn idle_timeout(&self) -> Duration {
        Duration::from_secs_f64(self.idle_timeout)
    }

    /// How long a replica's hold on its jobs lasts.
    pub fn lease(&self) -> Duration {
        Duration::from_secs_f64(self.lease)
    }

    /// How the fleet redelivers batches.
    pub fn delivery(&self) -> crate::campaigns::fleet::Delivery {
        crate::campaigns::fleet::Delivery {
            ack_wait: Duration::from_secs_f64(self.nats_ack_wait),
            max_deliver: self.nats_max_deliver,
        }
    }
}

impl Default for Config {
    /// The defaults of the command line, listening on a free loopback port.
    fn default() -> Self {
        use clap::Parser;
        #[derive(Parser)]
        struct Defaults {
            #[command(flatten)]
            config: Config,
        }
        let mut config = Defaults::parse_from(["ftc-api"]).config;
        config.addr = SocketAddr::from(([127, 0, 0, 1], 0));
        config
    }
}
