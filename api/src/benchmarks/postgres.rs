//! The benchmark runs' store on PostgreSQL ([`crate::jobs::postgres`]): the table of the
//! SQLite store, shared by every replica.

use std::sync::Arc;

use sqlx::Row;

use ftc::benchmark::Report;

use super::model::{BenchmarkDetail, BenchmarkRequest, BenchmarkSummary};
use super::store::BenchmarkStore;
use crate::jobs::model::{Progress, Status, Summary};
use crate::jobs::postgres::Database;
use crate::jobs::registry::JobStore;
use crate::jobs::replicas::Replicas;
use crate::jobs::store::{count, int, Kind, StoreError};

/// The benchmark store on a [`Database`].
#[derive(Debug)]
pub struct PgBenchmarks {
    db: Arc<Database>,
    /// The replicas that share it (the runs' leases and followers).
    replicas: Arc<Replicas>,
}

fn damaged(id: &str, reason: impl std::fmt::Display) -> StoreError {
    StoreError::Damaged { kind: Kind::Benchmark, id: id.to_owned(), reason: reason.to_string() }
}

/// The status named `name` in the row of run `id`.
fn status(id: &str, name: &str) -> Result<Status, StoreError> {
    Status::from_name(name).ok_or_else(|| damaged(id, format!("status `{name}`")))
}

impl PgBenchmarks {
    pub fn new(db: Arc<Database>) -> Self {
        Self { replicas: Replicas::new(db.clone(), Kind::Benchmark), db }
    }
}

impl JobStore for PgBenchmarks {
    fn set_status(&self, summary: &Summary) -> Result<(), StoreError> {
        self.replicas.set_status(summary, true)
    }

    fn replicas(&self) -> Option<&Arc<Replicas>> {
        Some(&self.replicas)
    }

    fn ping(&self) -> Result<(), StoreError> {
        self.db.ping()
    }
}

impl BenchmarkStore for PgBenchmarks {
    fn insert(&self, id: &str, request: &BenchmarkRequest, total: usize, max: usize) -> Result<(), StoreError> {
        let request = crate::cbor::encode(request).map_err(StoreError::backend)?;
        // Held by this replica from the start, where it leases its jobs: no other takes it while it is queued here.
        let insert = sqlx::query(
            "INSERT INTO benchmarks (id, request, total, status, owner, lease_until) \
             VALUES ($1, $2, $3, $4, $5, CASE WHEN $5::TEXT IS NULL THEN NULL ELSE now() + make_interval(secs => $6) END)",
        )
        .bind(id)
        .bind(request)
        .bind(int(total))
        .bind(Status::Queued.name())
        .bind(self.replicas.owner())
        .bind(self.replicas.lease().as_secs_f64());
        self.db.insert(Kind::Benchmark, "benchmarks", max, insert)
    }

    fn complete(&self, id: &str, report: &Report) -> Result<(), StoreError> {
        let report = crate::cbor::encode(report).map_err(StoreError::backend)?;
        self.db.update(
            Kind::Benchmark,
            id,
            sqlx::query("UPDATE benchmarks SET report = $2 WHERE id = $1").bind(id).bind(report),
        )
    }

    fn get(&self, id: &str) -> Result<BenchmarkDetail, StoreError> {
        let row = self.db.block_on(
            sqlx::query("SELECT request, total, status, message, report, done FROM benchmarks WHERE id = $1")
                .bind(id)
                .fetch_optional(self.db.pool()),
        )?;
        let row = row.ok_or_else(|| StoreError::not_found(Kind::Benchmark, id))?;
        let request = crate::cbor::decode(&row.try_get::<Vec<u8>, _>(0)?).map_err(|e| damaged(id, e))?;
        let report = row
            .try_get::<Option<Vec<u8>>, _>(4)?
            .map(|bytes| crate::cbor::decode(&bytes))
            .transpose()
            .map_err(|e| damaged(id, e))?;
        let progress = Progress { done: count(row.try_get(5)?), total: count(row.try_get(1)?) };
        let summary = Summary {
            id: id.to_owned(),
            status: status(id, &row.try_get::<String, _>(2)?)?,
            progress,
            message: row.try_get(3)?,
        };
        Ok(BenchmarkDetail { summary: BenchmarkSummary(summary), request, report })
    }

    fn list(&self, offset: usize, limit: usize) -> Result<(Vec<Summary>, usize), StoreError> {
        let (rows, total) = self.db.page("benchmarks", "id, total, status, message, done", offset, limit)?;
        let mut runs = Vec::with_capacity(rows.len());
        for row in rows {
            let id: String = row.try_get(0)?;
            let progress = Progress { done: count(row.try_get(4)?), total: count(row.try_get(1)?) };
            let status = status(&id, &row.try_get::<String, _>(2)?)?;
            runs.push(Summary { id, status, progress, message: row.try_get(3)? });
        }
        Ok((runs, total))
    }

    fn delete(&self, id: &str) -> Result<(), StoreError> {
        self.db.update(Kind::Benchmark, id, sqlx::query("DELETE FROM benchmarks WHERE id = $1").bind(id))
    }

    fn active(&self) -> Result<Vec<String>, StoreError> {
        Ok(self.db.block_on(
            sqlx::query_scalar("SELECT id FROM benchmarks WHERE status IN ($1, $2) ORDER BY seq")
                .bind(Status::Queued.name())
                .bind(Status::Running.name())
                .fetch_all(self.db.pool()),
        )?)
    }
}
