//! The campaign store: one SQLite file with the campaigns and their finished cases by index.
//!
//! Documents and cases are stored as CBOR, so every double (a drawn parameter, a metric)
//! comes back bit for bit: a resumed campaign draws and aggregates exactly as the first run.
//!
//! Every method blocks (file I/O); async code calls them through `spawn_blocking`, the runner
//! from its own threads. One connection behind a mutex serves both; WAL journaling with
//! `synchronous = NORMAL` makes a finished case durable once its insert returns, whatever
//! happens to the process afterwards.

use std::collections::HashSet;
use std::path::Path;
use std::sync::{Mutex, MutexGuard};

use rusqlite::{params, Connection, OptionalExtension};

use ftc::campaign::{CampaignSpec, CaseOutcome};

use super::model::{CampaignStatus, CampaignSummary, Progress};
use crate::error::ApiError;

/// Name of the database file in the data directory.
pub const FILE: &str = "campaigns.sqlite";

const SCHEMA: &str = "
    CREATE TABLE IF NOT EXISTS campaigns (
        seq     INTEGER PRIMARY KEY AUTOINCREMENT,
        id      TEXT NOT NULL UNIQUE,
        spec    BLOB NOT NULL,
        total   INTEGER NOT NULL,
        status  TEXT NOT NULL,
        message TEXT
    );
    CREATE TABLE IF NOT EXISTS cases (
        campaign TEXT NOT NULL REFERENCES campaigns(id) ON DELETE CASCADE,
        idx      INTEGER NOT NULL,
        outcome  BLOB NOT NULL,
        PRIMARY KEY (campaign, idx)
    ) WITHOUT ROWID;
";

/// A stored campaign.
#[derive(Debug, Clone)]
pub struct Record {
    pub spec: CampaignSpec,
    pub summary: CampaignSummary,
}

/// The store; share it behind an `Arc`.
#[derive(Debug)]
pub struct Store {
    db: Mutex<Connection>,
}

impl From<rusqlite::Error> for ApiError {
    fn from(e: rusqlite::Error) -> Self {
        ApiError::Internal(format!("campaign store: {e}"))
    }
}

/// SQLite integers are `i64`; counts and indices are `usize`.
fn int(n: usize) -> i64 {
    i64::try_from(n).unwrap_or(i64::MAX)
}

fn count(row: &rusqlite::Row<'_>, column: usize) -> rusqlite::Result<usize> {
    Ok(usize::try_from(row.get::<_, i64>(column)?).unwrap_or(0))
}

/// `value` as CBOR.
fn encode(value: &impl serde::Serialize) -> rusqlite::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    ciborium::into_writer(value, &mut bytes).map_err(|e| rusqlite::Error::ToSqlConversionFailure(Box::new(e)))?;
    Ok(bytes)
}

/// The value of the CBOR in `column`.
fn decode<T: serde::de::DeserializeOwned>(row: &rusqlite::Row<'_>, column: usize) -> rusqlite::Result<T> {
    let bytes: Vec<u8> = row.get(column)?;
    ciborium::from_reader(bytes.as_slice()).map_err(|e| rusqlite::Error::FromSqlConversionFailure(column, rusqlite::types::Type::Blob, Box::new(e)))
}

impl Store {
    /// Opens (or creates) the store in `dir`, and marks the campaigns that were queued or
    /// running when the last server stopped as interrupted.
    pub fn open(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let db = Connection::open(dir.join(FILE)).and_then(|db| {
            db.busy_timeout(std::time::Duration::from_secs(5))?;
            db.pragma_update(None, "journal_mode", "WAL")?;
            db.pragma_update(None, "synchronous", "NORMAL")?;
            db.pragma_update(None, "foreign_keys", "ON")?;
            db.execute_batch(SCHEMA)?;
            db.execute("UPDATE campaigns SET status = 'interrupted' WHERE status IN ('queued', 'running')", [])?;
            Ok(db)
        });
        let db = db.map_err(|e| std::io::Error::other(format!("opening the campaign store in {}: {e}", dir.display())))?;
        Ok(Self { db: Mutex::new(db) })
    }

    fn db(&self) -> MutexGuard<'_, Connection> {
        self.db.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Stores a new queued campaign of `total` cases, unless `max` campaigns are stored already.
    pub fn insert(&self, id: &str, spec: &CampaignSpec, total: usize, max: usize) -> Result<(), ApiError> {
        let spec = encode(spec)?;
        let mut db = self.db();
        let tx = db.transaction()?;
        let stored = tx.query_row("SELECT COUNT(*) FROM campaigns", [], |row| count(row, 0))?;
        if stored >= max {
            return Err(ApiError::Limit {
                field: None,
                detail: format!("the service stores at most {max} campaigns; delete finished ones (DELETE /v1/campaigns/{{id}}) to make room"),
                limit: max as u64,
            });
        }
        tx.execute("INSERT INTO campaigns (id, spec, total, status) VALUES (?1, ?2, ?3, 'queued')", params![id, spec, int(total)])?;
        tx.commit()?;
        Ok(())
    }

    /// Sets the status (and the message, cleared when `None`) of campaign `id`.
    pub fn set_status(&self, id: &str, status: CampaignStatus, message: Option<&str>) -> rusqlite::Result<()> {
        self.db().execute("UPDATE campaigns SET status = ?2, message = ?3 WHERE id = ?1", params![id, status.name(), message])?;
        Ok(())
    }

    /// Stores a finished case of campaign `id`.
    pub fn add_case(&self, id: &str, case: &CaseOutcome) -> rusqlite::Result<()> {
        let outcome = encode(case)?;
        self.db().execute("INSERT OR REPLACE INTO cases (campaign, idx, outcome) VALUES (?1, ?2, ?3)", params![id, int(case.index), outcome])?;
        Ok(())
    }

    const RECORD: &str = "SELECT id, spec, total, status, message, (SELECT COUNT(*) FROM cases WHERE campaign = id) FROM campaigns";

    fn record(row: &rusqlite::Row<'_>) -> rusqlite::Result<Record> {
        let status: String = row.get(3)?;
        let summary = CampaignSummary {
            id: row.get(0)?,
            status: CampaignStatus::from_name(&status).unwrap_or(CampaignStatus::Failed),
            progress: Progress { done: count(row, 5)?, total: count(row, 2)? },
            message: row.get(4)?,
        };
        Ok(Record { spec: decode(row, 1)?, summary })
    }

    /// Campaign `id`, if stored.
    pub fn get(&self, id: &str) -> rusqlite::Result<Option<Record>> {
        self.db().query_row(&format!("{} WHERE id = ?1", Self::RECORD), [id], Self::record).optional()
    }

    /// Up to `limit` campaigns from position `offset`, oldest first, and how many are stored.
    pub fn list(&self, offset: usize, limit: usize) -> rusqlite::Result<(Vec<Record>, usize)> {
        let db = self.db();
        let total = db.query_row("SELECT COUNT(*) FROM campaigns", [], |row| count(row, 0))?;
        let mut query = db.prepare(&format!("{} ORDER BY seq LIMIT ?1 OFFSET ?2", Self::RECORD))?;
        let records = query.query_map(params![int(limit), int(offset)], Self::record)?.collect::<Result<_, _>>()?;
        Ok((records, total))
    }

    /// The finished cases of campaign `id`, by index.
    pub fn cases(&self, id: &str) -> rusqlite::Result<Vec<CaseOutcome>> {
        let db = self.db();
        let mut query = db.prepare("SELECT outcome FROM cases WHERE campaign = ?1 ORDER BY idx")?;
        let rows = query.query_map([id], |row| decode(row, 0))?;
        rows.collect()
    }

    /// The indices of the finished cases of campaign `id`.
    pub fn finished(&self, id: &str) -> rusqlite::Result<HashSet<usize>> {
        let db = self.db();
        let mut query = db.prepare("SELECT idx FROM cases WHERE campaign = ?1")?;
        let rows = query.query_map([id], |row| count(row, 0))?;
        rows.collect()
    }

    /// Removes campaign `id` and its cases.
    pub fn delete(&self, id: &str) -> rusqlite::Result<()> {
        self.db().execute("DELETE FROM campaigns WHERE id = ?1", [id])?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reopened_store_keeps_cases_and_interrupts_what_ran() {
        let dir = tempfile::tempdir().unwrap();
        let spec: CampaignSpec = serde_json::from_str(r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "uniform": [40, 60]}], "samples": 3, "seed": 3}"#).unwrap();
        let plan = ftc::campaign::CampaignPlan::new(&spec).unwrap();
        let case = ftc::campaign::run_case(&plan, 1);
        {
            let store = Store::open(dir.path()).unwrap();
            store.insert("a", &spec, 3, 2).unwrap();
            store.insert("b", &spec, 3, 2).unwrap();
            assert!(matches!(store.insert("c", &spec, 3, 2), Err(ApiError::Limit { limit: 2, .. })));
            store.set_status("a", CampaignStatus::Running, None).unwrap();
            store.set_status("b", CampaignStatus::Completed, None).unwrap();
            store.add_case("a", &case).unwrap();
        }
        let store = Store::open(dir.path()).unwrap();
        let a = store.get("a").unwrap().unwrap();
        assert_eq!(a.summary.status, CampaignStatus::Interrupted);
        assert_eq!(a.summary.progress, Progress { done: 1, total: 3 });
        assert_eq!(a.spec, spec);
        assert_eq!(store.cases("a").unwrap(), [case], "bit for bit");
        assert_eq!(store.finished("a").unwrap(), HashSet::from([1]));
        assert_eq!(store.get("b").unwrap().unwrap().summary.status, CampaignStatus::Completed);
        let (page, total) = store.list(1, 10).unwrap();
        assert_eq!((page.len(), page[0].summary.id.as_str(), total), (1, "b", 2));
        store.delete("a").unwrap();
        assert!(store.get("a").unwrap().is_none());
        assert!(store.cases("a").unwrap().is_empty(), "the cases go with their campaign");
    }
}
