//! What the PostgreSQL job stores share: the pool of connections, its own small runtime,
//! and the versioned schema ([`MIGRATIONS`]), applied when a service starts.
//!
//! The stores' interfaces block (the SQLite stores do file I/O); the client is sqlx's
//! async pool, driven by a runtime that belongs to the store, so that a call blocks its
//! caller (a blocking thread, a runner thread) and never the service's runtime.
//!
//! A database whose schema is newer than this binary (a replica of a newer version ran
//! its migrations) is refused when the service starts, naming both versions.

use std::future::Future;
use std::str::FromStr;
use std::time::Duration;

use sqlx::postgres::{PgConnectOptions, PgPool, PgPoolOptions, PgRow};

use super::store::{count, Kind, StoreError};

/// The schema's versions, oldest first: (version, what it adds, SQL). Never edit one that
/// was released; add the next.
pub const MIGRATIONS: [(i64, &str, &str); 3] = [
    (1, "campaigns and their cases", include_str!("migrations/1_campaigns.sql")),
    (2, "benchmark runs", include_str!("migrations/2_benchmarks.sql")),
    (3, "replicas: leases, cancel requests, announcements", include_str!("migrations/3_replicas.sql")),
];

/// The key of the advisory lock under which the schema is migrated and the job counts are
/// checked (one replica at a time).
pub const LOCK: i64 = 0x6674_635f_6a6f_6273; // "ftc_jobs"

/// Connections each replica keeps at most.
const CONNECTIONS: u32 = 8;

/// How long a call waits for a connection (then the store answers that it is unreachable).
const ACQUIRE: Duration = Duration::from_secs(5);

/// How long [`Database::ping`] waits for an answer.
const PING: Duration = Duration::from_secs(2);

/// The lease of a replica on its jobs when none is set ([`Database::with_lease`]).
pub const LEASE: Duration = Duration::from_secs(10);

/// The table of the jobs of `kind`.
pub fn table(kind: Kind) -> &'static str {
    match kind {
        Kind::Campaign => "campaigns",
        Kind::Benchmark => "benchmarks",
    }
}

/// A query with its arguments bound.
pub type Query<'q> = sqlx::query::Query<'q, sqlx::Postgres, sqlx::postgres::PgArguments>;

/// A PostgreSQL database holding the durable jobs; share it behind an `Arc`.
#[derive(Debug)]
pub struct Database {
    pool: PgPool,
    /// Where it is, for messages (no password).
    name: String,
    /// This replica's name in the jobs it holds (`owner`): host, process and a random part.
    replica: String,
    /// How long this replica's hold on a job lasts unless renewed.
    lease: Duration,
    /// Drives the pool; `None` only while dropping.
    runtime: Option<tokio::runtime::Runtime>,
}

impl Database {
    /// Connects to `url` (`postgres://user:password@host:port/database`), applies the
    /// migrations this binary knows and refuses a schema newer than them.
    pub fn connect(url: &str) -> std::io::Result<Self> {
        let options = PgConnectOptions::from_str(url)
            .map_err(|e| std::io::Error::other(format!("--store: not a PostgreSQL URL ({e})")))?;
        let name = format!(
            "postgres://{}@{}:{}/{}",
            options.get_username(),
            options.get_host(),
            options.get_port(),
            options.get_database().unwrap_or(options.get_username())
        );
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .thread_name("ftc-store")
            .enable_all()
            .build()?;
        let pool = runtime
            .block_on(PgPoolOptions::new().max_connections(CONNECTIONS).acquire_timeout(ACQUIRE).connect_with(options))
            .map_err(|e| std::io::Error::other(format!("connecting to the job store {name}: {e}")))?;
        let replica = format!("{}-{}-{}", host(), std::process::id(), &uuid::Uuid::new_v4().simple().to_string()[..8]);
        let database = Self { pool, name, replica, lease: LEASE, runtime: Some(runtime) };
        database.migrate().map_err(std::io::Error::other)?;
        Ok(database)
    }

    /// The same database with leases of `lease` (see [`super::replicas`]).
    pub fn with_lease(mut self, lease: Duration) -> Self {
        self.lease = lease;
        self
    }

    /// This replica's name in the jobs it holds.
    pub fn replica(&self) -> &str {
        &self.replica
    }

    /// How long this replica's hold on a job lasts unless renewed.
    pub fn lease(&self) -> Duration {
        self.lease
    }

    /// Runs `task` on the store's runtime, in the background.
    pub fn spawn(&self, task: impl Future<Output = ()> + Send + 'static) {
        self.runtime.as_ref().expect("the runtime lives as long as the store").spawn(task);
    }

    /// The pool, for the queries of [`Self::block_on`].
    pub fn pool(&self) -> &PgPool {
        &self.pool
    }

    /// Runs `future` (queries on [`Self::pool`]) to its end, blocking the caller: a
    /// blocking or runner thread, never an async task.
    pub fn block_on<F: Future>(&self, future: F) -> F::Output {
        self.runtime.as_ref().expect("the runtime lives as long as the store").block_on(future)
    }

    /// Runs `query`, the update of job `id` of `kind`, or answers that there is none.
    pub fn update(&self, kind: Kind, id: &str, query: Query<'_>) -> Result<(), StoreError> {
        match self.block_on(query.execute(&self.pool))?.rows_affected() {
            0 => Err(StoreError::not_found(kind, id)),
            _ => Ok(()),
        }
    }

    /// Runs `insert`, a new job of `kind` in `table`, unless the table holds `max` jobs; the
    /// count and the insert under [`LOCK`], so that `max` holds across replicas.
    pub fn insert(&self, kind: Kind, table: &str, max: usize, insert: Query<'_>) -> Result<(), StoreError> {
        let counting = format!("SELECT COUNT(*) FROM {table}");
        self.block_on(async {
            let mut tx = self.pool.begin().await?;
            sqlx::query("SELECT pg_advisory_xact_lock($1)").bind(LOCK).execute(&mut *tx).await?;
            let stored: i64 = sqlx::query_scalar(&counting).fetch_one(&mut *tx).await?;
            if count(stored) >= max {
                return Err(StoreError::Full { kind, max });
            }
            insert.execute(&mut *tx).await?;
            Ok::<_, StoreError>(tx.commit().await?)
        })
    }

    /// The `columns` of the rows `offset..offset + limit` of `table`, oldest first, and how many it holds.
    pub fn page(
        &self,
        table: &str,
        columns: &str,
        offset: usize,
        limit: usize,
    ) -> Result<(Vec<PgRow>, usize), StoreError> {
        let counting = format!("SELECT COUNT(*) FROM {table}");
        let paging = format!("SELECT {columns} FROM {table} ORDER BY seq LIMIT $1 OFFSET $2");
        self.block_on(async {
            let total: i64 = sqlx::query_scalar(&counting).fetch_one(&self.pool).await?;
            let rows = sqlx::query(&paging)
                .bind(super::store::int(limit))
                .bind(super::store::int(offset))
                .fetch_all(&self.pool)
                .await?;
            Ok::<_, StoreError>((rows, count(total)))
        })
    }

    /// The schema version of the database.
    pub fn version(&self) -> Result<i64, StoreError> {
        Ok(self.block_on(version(&self.pool))?)
    }

    /// Whether the database answers now (within a few seconds).
    pub fn ping(&self) -> Result<(), StoreError> {
        match self.block_on(tokio::time::timeout(PING, sqlx::query("SELECT 1").execute(&self.pool))) {
            Ok(answer) => Ok(answer.map(drop)?),
            Err(_) => Err(StoreError::Unavailable(format!("{} did not answer within {PING:?}", self.name))),
        }
    }

    /// Applies the migrations the database lacks, in one transaction, under [`LOCK`].
    fn migrate(&self) -> Result<(), String> {
        let name = &self.name;
        let known = MIGRATIONS.last().map_or(0, |m| m.0);
        self.block_on(async {
            let mut tx = self.pool.begin().await?;
            sqlx::query("SELECT pg_advisory_xact_lock($1)").bind(LOCK).execute(&mut *tx).await?;
            sqlx::query(
                "CREATE TABLE IF NOT EXISTS ftc_schema (version BIGINT PRIMARY KEY, description TEXT NOT NULL, \
                 applied TIMESTAMPTZ NOT NULL DEFAULT now())",
            )
            .execute(&mut *tx)
            .await?;
            let current = version(&mut *tx).await?;
            if current > known {
                return Ok(Err(format!(
                    "the job store {name} has schema version {current}, newer than this ftc-api knows \
                     (version {known}): a newer ftc-api migrated it; run that version, or point --store at another database"
                )));
            }
            for (version, description, sql) in MIGRATIONS.into_iter().filter(|m| m.0 > current) {
                sqlx::raw_sql(sql).execute(&mut *tx).await?;
                sqlx::query("INSERT INTO ftc_schema (version, description) VALUES ($1, $2)")
                    .bind(version)
                    .bind(description)
                    .execute(&mut *tx)
                    .await?;
                tracing::info!(store = %name, version, description, "migrated the job store");
            }
            tx.commit().await?;
            Ok::<_, sqlx::Error>(Ok(()))
        })
        .map_err(|e: sqlx::Error| format!("migrating the job store {name}: {e}"))?
    }
}

/// The highest version in `ftc_schema` (0: none).
async fn version<'c>(db: impl sqlx::PgExecutor<'c>) -> Result<i64, sqlx::Error> {
    sqlx::query_scalar("SELECT COALESCE(MAX(version), 0) FROM ftc_schema").fetch_one(db).await
}

impl From<sqlx::Error> for StoreError {
    /// The errors of a connection (refused, lost, none free in time, the server shutting
    /// down: SQLSTATE classes 08 and 57) are [`StoreError::Unavailable`].
    fn from(e: sqlx::Error) -> Self {
        let unreachable = match &e {
            sqlx::Error::Io(_)
            | sqlx::Error::Tls(_)
            | sqlx::Error::PoolTimedOut
            | sqlx::Error::PoolClosed
            | sqlx::Error::WorkerCrashed => true,
            sqlx::Error::Database(db) => db.code().is_some_and(|code| code.starts_with("08") || code.starts_with("57")),
            _ => false,
        };
        if unreachable {
            Self::Unavailable(e.to_string())
        } else {
            Self::backend(e)
        }
    }
}

/// The name of this machine, for the replica's name (`HOSTNAME`, else `/etc/hostname`).
fn host() -> String {
    std::env::var("HOSTNAME")
        .ok()
        .or_else(|| std::fs::read_to_string("/etc/hostname").ok())
        .map(|h| h.trim().to_owned())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "host".to_owned())
}

impl Drop for Database {
    /// The runtime may be dropped on the service's runtime: shut it down without blocking.
    fn drop(&mut self) {
        if let Some(runtime) = self.runtime.take() {
            runtime.shutdown_background();
        }
    }
}
