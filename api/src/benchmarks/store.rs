//! The benchmark runs' store: one SQLite file (`benchmarks.sqlite` in the data
//! directory) with each run's request, status, flights flown when it stopped and finished
//! report, the request
//! and the report as CBOR (every double comes back bit for bit). WAL journaling with
//! `synchronous = NORMAL`, as the campaigns' store.

use std::path::Path;
use std::sync::Mutex;

use rusqlite::{params, Connection, OptionalExtension};

use ftc::benchmark::Report;

use super::model::{BenchmarkDetail, BenchmarkRequest};
use crate::campaigns::model::{CampaignStatus, CampaignSummary, Progress};
use crate::campaigns::sqlite::{count, int};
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
        report  BLOB,
        done    INTEGER NOT NULL DEFAULT 0
    );
";

/// A store of the first schema has no `done` column (its runs stopped with 0 flights flown).
const ADD_DONE: &str = "ALTER TABLE benchmarks ADD COLUMN done INTEGER NOT NULL DEFAULT 0";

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
                if db.prepare("SELECT done FROM benchmarks LIMIT 0").is_err() {
                    db.execute_batch(ADD_DONE)?;
                }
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
            params![id, request, int(total), CampaignStatus::Queued.name()],
        )
        .map_err(backend)?;
        tx.commit().map_err(backend)
    }

    /// Sets the status, the message (cleared when `None`) and the flights flown of run `id`.
    pub fn set_status(
        &self,
        id: &str,
        status: CampaignStatus,
        message: Option<&str>,
        done: usize,
    ) -> Result<(), ApiError> {
        let sql = "UPDATE benchmarks SET status = ?2, message = ?3, done = ?4 WHERE id = ?1";
        match lock(&self.db).execute(sql, params![id, status.name(), message, int(done)]).map_err(backend)? {
            0 => Err(not_found(id)),
            _ => Ok(()),
        }
    }

    /// Stores the report of run `id` and marks it completed.
    pub fn complete(&self, id: &str, report: &Report) -> Result<(), ApiError> {
        let report = crate::cbor::encode(report).map_err(backend)?;
        let sql = "UPDATE benchmarks SET status = ?2, message = NULL, report = ?3, done = total WHERE id = ?1";
        match lock(&self.db).execute(sql, params![id, CampaignStatus::Completed.name(), report]).map_err(backend)? {
            0 => Err(not_found(id)),
            _ => Ok(()),
        }
    }

    /// Run `id` as stored (the progress of a run in flight is that of its last stop).
    pub fn get(&self, id: &str) -> Result<BenchmarkDetail, ApiError> {
        let row = lock(&self.db)
            .query_row(
                "SELECT request, total, status, message, report, done FROM benchmarks WHERE id = ?1",
                params![id],
                |r| {
                    Ok((
                        r.get::<_, Vec<u8>>(0)?,
                        count(r, 1)?,
                        r.get::<_, String>(2)?,
                        r.get::<_, Option<String>>(3)?,
                        r.get::<_, Option<Vec<u8>>>(4)?,
                        count(r, 5)?,
                    ))
                },
            )
            .optional()
            .map_err(backend)?;
        let Some((request, total, status, message, report, done)) = row else {
            return Err(not_found(id));
        };
        let request: BenchmarkRequest = crate::cbor::decode(&request).map_err(|e| damaged(id, e))?;
        let status = CampaignStatus::from_name(&status).ok_or_else(|| damaged(id, format!("status `{status}`")))?;
        let report: Option<Report> =
            report.map(|bytes| crate::cbor::decode(&bytes)).transpose().map_err(|e| damaged(id, e))?;
        let progress = Progress { done, total };
        let summary = CampaignSummary { id: id.to_owned(), status, progress, message };
        Ok(BenchmarkDetail { summary, request, report })
    }

    /// The runs `offset..offset + limit`, oldest first, and how many are stored.
    pub fn list(&self, offset: usize, limit: usize) -> Result<(Vec<CampaignSummary>, usize), ApiError> {
        let db = lock(&self.db);
        let total = db.query_row("SELECT COUNT(*) FROM benchmarks", [], |r| count(r, 0)).map_err(backend)?;
        let mut query = db
            .prepare("SELECT id, total, status, message, done FROM benchmarks ORDER BY seq LIMIT ?1 OFFSET ?2")
            .map_err(backend)?;
        let rows = query
            .query_map(params![int(limit), int(offset)], |r| {
                let id: String = r.get(0)?;
                let status: String = r.get(2)?;
                let progress = Progress { done: count(r, 4)?, total: count(r, 1)? };
                Ok((id, status, r.get::<_, Option<String>>(3)?, progress))
            })
            .map_err(backend)?;
        let mut runs = Vec::new();
        for row in rows {
            let (id, status, message, progress) = row.map_err(backend)?;
            let status =
                CampaignStatus::from_name(&status).ok_or_else(|| damaged(&id, format!("status `{status}`")))?;
            runs.push(CampaignSummary { id, status, progress, message });
        }
        Ok((runs, total))
    }

    /// Removes run `id` (a stopped one: the caller checks).
    pub fn delete(&self, id: &str) -> Result<(), ApiError> {
        match lock(&self.db).execute("DELETE FROM benchmarks WHERE id = ?1", [id]).map_err(backend)? {
            0 => Err(not_found(id)),
            _ => Ok(()),
        }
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
