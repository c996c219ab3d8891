//! The embedded store of the benchmark runs: one SQLite file (`benchmarks.sqlite` in the
//! data directory), the request and the report as CBOR (every double comes back bit for
//! bit), opened as the campaigns' store is ([`crate::jobs::sqlite::open`]).

use std::path::Path;
use std::sync::{Mutex, MutexGuard};

use rusqlite::{params, Connection, OptionalExtension};

use ftc::benchmark::Report;

use super::model::{BenchmarkDetail, BenchmarkRequest, BenchmarkSummary};
use super::store::BenchmarkStore;
use crate::jobs::model::{Progress, Status, Summary};
use crate::jobs::registry::JobStore;
use crate::jobs::sqlite::{count, decode, decode_optional, encode, is_damage};
use crate::jobs::store::{int, Kind, StoreError};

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
pub struct SqliteBenchmarks {
    db: Mutex<Connection>,
}

/// The status named `name` in the row of run `id`.
fn status(id: &str, name: &str) -> Result<Status, StoreError> {
    Status::from_name(name).ok_or_else(|| damaged(id, format!("status `{name}`")))
}

fn damaged(id: &str, reason: impl std::fmt::Display) -> StoreError {
    StoreError::Damaged { kind: Kind::Benchmark, id: id.to_owned(), reason: reason.to_string() }
}

impl SqliteBenchmarks {
    /// Opens (or creates) the store in `dir`, created when missing.
    pub fn open(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let path = dir.join(FILE);
        let db = crate::jobs::sqlite::open(&path, |db| {
            db.execute_batch(SCHEMA)?;
            if db.prepare("SELECT done FROM benchmarks LIMIT 0").is_err() {
                db.execute_batch(ADD_DONE)?;
            }
            Ok(())
        })
        .map_err(|e| std::io::Error::other(format!("opening {}: {e}", path.display())))?;
        Ok(Self { db: Mutex::new(db) })
    }

    fn db(&self) -> MutexGuard<'_, Connection> {
        crate::sync::lock(&self.db)
    }

    /// Runs the update `sql` of run `id` (`?1`), or answers that there is none.
    fn update(&self, id: &str, sql: &str, values: impl rusqlite::Params) -> Result<(), StoreError> {
        match self.db().execute(sql, values)? {
            0 => Err(StoreError::not_found(Kind::Benchmark, id)),
            _ => Ok(()),
        }
    }
}

impl JobStore for SqliteBenchmarks {
    fn set_status(&self, summary: &Summary) -> Result<(), StoreError> {
        let Summary { id, status, message, progress } = summary;
        let sql = "UPDATE benchmarks SET status = ?2, message = ?3, done = ?4 WHERE id = ?1";
        self.update(id, sql, params![id, status.name(), message, int(progress.done)])
    }
}

impl BenchmarkStore for SqliteBenchmarks {
    fn insert(&self, id: &str, request: &BenchmarkRequest, total: usize, max: usize) -> Result<(), StoreError> {
        let request = encode(request)?;
        let mut db = self.db();
        let tx = db.transaction()?;
        if tx.query_row("SELECT COUNT(*) FROM benchmarks", [], |r| count(r, 0))? >= max {
            return Err(StoreError::Full { kind: Kind::Benchmark, max });
        }
        tx.execute(
            "INSERT INTO benchmarks (id, request, total, status) VALUES (?1, ?2, ?3, ?4)",
            params![id, request, int(total), Status::Queued.name()],
        )?;
        Ok(tx.commit()?)
    }

    fn complete(&self, id: &str, report: &Report) -> Result<(), StoreError> {
        self.update(id, "UPDATE benchmarks SET report = ?2 WHERE id = ?1", params![id, encode(report)?])
    }

    fn get(&self, id: &str) -> Result<BenchmarkDetail, StoreError> {
        let row = self
            .db()
            .query_row(
                "SELECT request, total, status, message, report, done FROM benchmarks WHERE id = ?1",
                params![id],
                |r| {
                    let decoded = decode::<BenchmarkRequest>(r, 0)
                        .and_then(|request| Ok((request, decode_optional::<Report>(r, 4)?)));
                    let progress = Progress { done: count(r, 5)?, total: count(r, 1)? };
                    Ok((decoded, progress, r.get::<_, String>(2)?, r.get::<_, Option<String>>(3)?))
                },
            )
            .optional()?;
        let Some((decoded, progress, name, message)) = row else {
            return Err(StoreError::not_found(Kind::Benchmark, id));
        };
        let (request, report) = decoded.map_err(|e| if is_damage(&e) { damaged(id, e) } else { e.into() })?;
        let summary = Summary { id: id.to_owned(), status: status(id, &name)?, progress, message };
        Ok(BenchmarkDetail { summary: BenchmarkSummary(summary), request, report })
    }

    fn list(&self, offset: usize, limit: usize) -> Result<(Vec<Summary>, usize), StoreError> {
        let db = self.db();
        let total = db.query_row("SELECT COUNT(*) FROM benchmarks", [], |r| count(r, 0))?;
        let mut query =
            db.prepare("SELECT id, total, status, message, done FROM benchmarks ORDER BY seq LIMIT ?1 OFFSET ?2")?;
        let rows = query.query_map(params![int(limit), int(offset)], |r| {
            let progress = Progress { done: count(r, 4)?, total: count(r, 1)? };
            Ok((r.get::<_, String>(0)?, r.get::<_, String>(2)?, r.get::<_, Option<String>>(3)?, progress))
        })?;
        let mut runs = Vec::new();
        for row in rows {
            let (id, name, message, progress) = row?;
            runs.push(Summary { status: status(&id, &name)?, id, progress, message });
        }
        Ok((runs, total))
    }

    fn delete(&self, id: &str) -> Result<(), StoreError> {
        self.update(id, "DELETE FROM benchmarks WHERE id = ?1", [id])
    }

    fn active(&self) -> Result<Vec<String>, StoreError> {
        let db = self.db();
        let mut query = db.prepare("SELECT id FROM benchmarks WHERE status IN (?1, ?2) ORDER BY seq")?;
        let ids = query.query_map(params![Status::Queued.name(), Status::Running.name()], |r| r.get(0))?;
        Ok(ids.collect::<Result<_, _>>()?)
    }
}
