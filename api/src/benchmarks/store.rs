//! The benchmark runs' store: one SQLite file (`benchmarks.sqlite` in the data
//! directory) with each run's request, status, progress and finished report, the request
//! and the report as CBOR (every double comes back bit for bit). WAL journaling with
//! `synchronous = NORMAL`, as the campaigns' store.

use std::path::Path;
use std::sync::Mutex;

use rusqlite::{params, Connection, OptionalExtension};

use ftc::benchmark::Report;

use super::model::{BenchmarkDetail, BenchmarkRequest, BenchmarkSummary};
use crate::campaigns::model::{CampaignStatus, Progress};
use crate::error::ApiError;
use crate::sync::lock;

/// Name of the database file in the data directory.
pub const FILE: &str = "benchmarks.sqlite";

const SCHEMA: &str = "
    CREATE TABLE IF NOT EXISTS benchmarks (
        seq     INTEGER PRIMARY KEY AUTOINCREMENT,
        id      TEXT NOT NULL UNIQUE,
        request BLOB NOT NULL,
        total   INTEGER NOT NULL,
        status  TEXT NOT NULL,
        message TEXT,
        report  BLOB
    );
";

/// The store; one connection behind a mutex.
#[derive(Debug)]
pub struct BenchmarkStore {
    db: Mutex<Connection>,
}

fn backend(e: impl std::fmt::Display) -> ApiError {
    ApiError::Internal(format!("benchmark store: {e}"))
}

fn damaged(id: &str, e: impl std::fmt::Display) -> ApiError {
    ApiError::Damaged(format!("benchmark run `{id}` is damaged in the store ({e})"))
}

fn not_found(id: &str) -> ApiError {
    ApiError::NotFound(format!("no benchmark run `{id}`"))
}

impl BenchmarkStore {
    /// Opens (or creates) the store in `dir`, created when missing.
    pub fn open(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let path = dir.join(FILE);
        let db = Connection::open(&path)
            .and_then(|db| {
                db.pragma_update(None, "journal_mode", "WAL")?;
                db.pragma_update(None, "synchronous", "NORMAL")?;
                db.execute_batch(SCHEMA)?;
                Ok(db)
            })
            .map_err(|e| std::io::Error::other(format!("opening {}: {e}", path.display())))?;
        Ok(Self { db: Mutex::new(db) })
    }

    /// Stores a new queued run of `total` flights, unless `max` runs are stored already.
    pub fn insert(&self, id: &str, request: &BenchmarkRequest, total: usize, max: usize) -> Result<(), ApiError> {
        let request = crate::cbor::encode(request).map_err(backend)?;
        let mut db = lock(&self.db);
        let tx = db.transaction().map_err(backend)?;
        let stored: i64 = tx.query_row("SELECT COUNT(*) FROM benchmarks", [], |r| r.get(0)).map_err(backend)?;
        if stored >= i64::try_from(max).unwrap_or(i64::MAX) {
            let detail = format!("the service stores at most {max} benchmark runs");
            return Err(ApiError::Limit { field: None, detail, limit: max as u64 });
        }
        tx.execute(
            "INSERT INTO benchmarks (id, request, total, status) VALUES (?1, ?2, ?3, ?4)",
            params![id, request, i64::try_from(total).unwrap_or(i64::MAX), CampaignStatus::Queued.name()],
        )
        .map_err(backend)?;
        tx.commit().map_err(backend)
    }

    /// Sets the status (and the message, cleared when `None`) of run `id`.
    pub fn set_status(&self, id: &str, status: CampaignStatus, message: Option<&str>) -> Result<(), ApiError> {
        let sql = "UPDATE benchmarks SET status = ?2, message = ?3 WHERE id = ?1";
        match lock(&self.db).execute(sql, params![id, status.name(), message]).map_err(backend)? {
            0 => Err(not_found(id)),
            _ => Ok(()),
        }
    }

    /// Stores the report of run `id` and marks it completed.
    pub fn complete(&self, id: &str, report: &Report) -> Result<(), ApiError> {
        let report = crate::cbor::encode(report).map_err(backend)?;
        let sql = "UPDATE benchmarks SET status = ?2, message = NULL, report = ?3 WHERE id = ?1";
        match lock(&self.db).execute(sql, params![id, CampaignStatus::Completed.name(), report]).map_err(backend)? {
            0 => Err(not_found(id)),
            _ => Ok(()),
        }
    }

    /// Run `id` as stored (a completed run's progress is complete, any other's 0).
    pub fn get(&self, id: &str) -> Result<BenchmarkDetail, ApiError> {
        let row = lock(&self.db)
            .query_row(
                "SELECT request, total, status, message, report FROM benchmarks WHERE id = ?1",
                params![id],
                |r| {
                    Ok((
                        r.get::<_, Vec<u8>>(0)?,
                        r.get::<_, i64>(1)?,
                        r.get::<_, String>(2)?,
                        r.get::<_, Option<String>>(3)?,
                        r.get::<_, Option<Vec<u8>>>(4)?,
                    ))
                },
            )
            .optional()
            .map_err(backend)?;
        let Some((request, total, status, message, report)) = row else {
            return Err(not_found(id));
        };
        let request: BenchmarkRequest = crate::cbor::decode(&request).map_err(|e| damaged(id, e))?;
        let status = CampaignStatus::from_name(&status).ok_or_else(|| damaged(id, format!("status `{status}`")))?;
        let report: Option<Report> =
            report.map(|bytes| crate::cbor::decode(&bytes)).transpose().map_err(|e| damaged(id, e))?;
        let total = usize::try_from(total).unwrap_or(0);
        let done = if report.is_some() { total } else { 0 };
        let summary = BenchmarkSummary { id: id.to_owned(), status, progress: Progress { done, total }, message };
        Ok(BenchmarkDetail { summary, request, report })
    }

    /// The ids of the runs queued or running, oldest first.
    pub fn active(&self) -> Result<Vec<String>, ApiError> {
        let db = lock(&self.db);
        let mut query =
            db.prepare("SELECT id FROM benchmarks WHERE status IN (?1, ?2) ORDER BY seq").map_err(backend)?;
        let ids = query
            .query_map(params![CampaignStatus::Queued.name(), CampaignStatus::Running.name()], |r| r.get(0))
            .map_err(backend)?;
        ids.collect::<Result<_, _>>().map_err(backend)
    }
}
