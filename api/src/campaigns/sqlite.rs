//! The embedded campaign store: one SQLite file with the campaigns, their finished cases
//! by index and the running part of their aggregates.
//!
//! Documents and cases are stored as CBOR, so every double (a drawn parameter, a metric)
//! comes back bit for bit: a resumed campaign draws and aggregates exactly as the first run.
//! Beside each case, its metric channels and its badness are plain columns with an index
//! each, so the order statistics of the aggregates (95th percentile, worst, the worst
//! cases) are index look-ups; the counts and sums (`Tally`) live in the campaign's row and
//! grow in the transaction that stores the case. Nothing decodes the cases to answer them.
//!
//! One connection behind a mutex; WAL journaling with `synchronous = NORMAL` makes a
//! finished case durable once its insert returns, whatever happens to the process afterwards.
//!
//! Integrity: opening runs SQLite's `quick_check` and refuses a damaged file, naming it and
//! the way out (docs/campaigns.md, "A damaged store"): the service stops rather than
//! discarding durable results on its own. A 0-byte file is a new store (logged). A
//! campaign whose document or cases no longer decode is reported as damaged and can be deleted.

use std::collections::{BTreeSet, HashSet};
use std::path::Path;
use std::sync::{Mutex, MutexGuard};

use rusqlite::{params, params_from_iter, Connection, OptionalExtension};

use ftc::campaign::{
    badness, channel_name, channels, metric_channels, Aggregates, CampaignSpec, CaseOutcome, CaseStatus, Tally,
    CHANNELS, WORST_CASES,
};

use super::store::{CampaignStore, Record};
use crate::jobs::model::{Progress, Status, Summary};
use crate::jobs::registry::JobStore;
use crate::jobs::sqlite::{count, decode, decode_optional, encode, is_damage};
use crate::jobs::store::{int, Kind, StoreError};

/// Name of the database file in the data directory.
pub const FILE: &str = "campaigns.sqlite";

/// `PRAGMA user_version` of this schema; 0 is the first one (no aggregate columns), 1
/// named the metric channel columns by position (`m0..m8`).
const VERSION: i64 = 2;

const SCHEMA: &str = "
    CREATE TABLE IF NOT EXISTS campaigns (
        seq        INTEGER PRIMARY KEY AUTOINCREMENT,
        id         TEXT NOT NULL UNIQUE,
        spec       BLOB NOT NULL,
        total      INTEGER NOT NULL,
        status     TEXT NOT NULL,
        message    TEXT
    );
    CREATE TABLE IF NOT EXISTS cases (
        campaign TEXT NOT NULL REFERENCES campaigns(id) ON DELETE CASCADE,
        idx      INTEGER NOT NULL,
        outcome  BLOB NOT NULL,
        PRIMARY KEY (campaign, idx)
    ) WITHOUT ROWID;
";

/// The metric channel columns `rms_error_V`, ..., `iae_chi` (null unless the case
/// completed), in the order of [`channels`].
fn channel_columns() -> impl Iterator<Item = String> {
    metric_channels().into_iter().map(channel_name)
}

/// The index of the metric channel column `m`.
fn channel_index(m: &str) -> String {
    format!("CREATE INDEX cases_{m} ON cases (campaign, {m}) WHERE {m} IS NOT NULL;")
}

/// What schema 2 changes in schema 1: the metric channel columns named.
fn name_channels() -> String {
    channel_columns()
        .enumerate()
        .map(|(i, m)| {
            format!("ALTER TABLE cases RENAME COLUMN m{i} TO {m}; DROP INDEX cases_m{i}; {}", channel_index(&m))
        })
        .collect()
}

/// What schema 1 adds to schema 0, and its indexes (with the channel columns of schema 2).
fn upgrade() -> String {
    let mut sql = String::from(
        "ALTER TABLE campaigns ADD COLUMN tally BLOB;
         ALTER TABLE campaigns ADD COLUMN dispatched INTEGER NOT NULL DEFAULT 0;
         ALTER TABLE cases ADD COLUMN success INTEGER NOT NULL DEFAULT 0;
         ALTER TABLE cases ADD COLUMN badness REAL;",
    );
    for m in channel_columns() {
        sql += &format!("ALTER TABLE cases ADD COLUMN {m} REAL; {}", channel_index(&m));
    }
    sql + "CREATE INDEX cases_badness ON cases (campaign, success, badness DESC, idx);"
}

/// The store; share it behind an `Arc`.
#[derive(Debug)]
pub struct SqliteStore {
    db: Mutex<Connection>,
    /// The campaigns found damaged (see [`CampaignStore::damaged`]).
    damaged: Mutex<BTreeSet<String>>,
}

/// The tally in `column` (none before the first case).
fn tally(row: &rusqlite::Row<'_>, column: usize) -> rusqlite::Result<Tally> {
    Ok(decode_optional(row, column)?.unwrap_or_default())
}

/// Stores `case` of campaign `id` with its aggregate columns unless its index is stored; true when it was new.
fn insert_case(tx: &rusqlite::Transaction<'_>, id: &str, case: &CaseOutcome) -> rusqlite::Result<bool> {
    let metrics = case.metrics.as_ref().filter(|_| case.status == CaseStatus::Completed).map(channels);
    let values: [Option<f64>; CHANNELS] = std::array::from_fn(|c| metrics.map(|m| m[c]));
    let (success, bad) = badness(case);
    let sql = format!(
        "INSERT OR IGNORE INTO cases (campaign, idx, outcome, success, badness, {}) VALUES (?1, ?2, ?3, ?4, ?5, {})",
        channel_columns().collect::<Vec<_>>().join(", "),
        (6..6 + CHANNELS).map(|i| format!("?{i}")).collect::<Vec<_>>().join(", ")
    );
    let mut insert = tx.prepare_cached(&sql)?;
    let mut args: Vec<Box<dyn rusqlite::ToSql>> = vec![
        Box::new(id.to_owned()),
        Box::new(int(case.index)),
        Box::new(encode(case)?),
        Box::new(success),
        Box::new(bad),
    ];
    args.extend(values.into_iter().map(|v| Box::new(v) as Box<dyn rusqlite::ToSql>));
    Ok(insert.execute(params_from_iter(args))? == 1)
}

impl SqliteStore {
    /// Opens (or creates) the store in `dir`, upgrading a store of the first schema; fails
    /// on a damaged file, naming it and what to do.
    pub fn open(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let file = dir.join(FILE);
        if std::fs::metadata(&file).is_ok_and(|m| m.len() == 0) {
            tracing::warn!(file = %file.display(), "the campaign store is an empty file; starting a new store in it");
        }
        let damaged = |reason: String| {
            std::io::Error::other(format!(
                "the campaign store {} is damaged ({reason}); stop the service, move the file aside \
                 (with its -wal and -shm files) and start again with an empty store, or recover what it holds: \
                 sqlite3 {0} .recover | sqlite3 recovered.sqlite",
                file.display()
            ))
        };
        let db = crate::jobs::sqlite::open(&file, |db| {
            let check: Vec<String> =
                db.prepare("PRAGMA quick_check")?.query_map([], |row| row.get(0))?.collect::<Result<_, _>>()?;
            if check != ["ok"] {
                return Err(rusqlite::Error::SqliteFailure(
                    rusqlite::ffi::Error::new(rusqlite::ffi::SQLITE_CORRUPT),
                    Some(check.into_iter().take(3).collect::<Vec<_>>().join("; ")),
                ));
            }
            let version: i64 = db.pragma_query_value(None, "user_version", |row| row.get(0))?;
            if version < VERSION {
                let tx = db.transaction()?;
                if version == 0 {
                    tx.execute_batch(SCHEMA)?;
                    tx.execute_batch(&upgrade())?;
                    Self::backfill(&tx)?;
                } else {
                    tx.execute_batch(&name_channels())?;
                }
                tx.pragma_update(None, "user_version", VERSION)?;
                tx.commit()?;
            }
            Ok(())
        });
        let db = db.map_err(|e| match e.sqlite_error_code() {
            Some(rusqlite::ErrorCode::DatabaseCorrupt | rusqlite::ErrorCode::NotADatabase) => damaged(e.to_string()),
            _ => std::io::Error::other(format!("opening the campaign store {}: {e}", file.display())),
        })?;
        Ok(Self { db: Mutex::new(db), damaged: Mutex::default() })
    }

    /// Fills the aggregate columns of the cases a store of schema 0 holds, once.
    fn backfill(tx: &rusqlite::Transaction<'_>) -> rusqlite::Result<()> {
        let old: Vec<(String, CaseOutcome)> = {
            let mut query = tx.prepare("SELECT campaign, outcome FROM cases")?;
            let rows = query.query_map([], |row| Ok((row.get(0)?, decode(row, 1)?)))?;
            rows.collect::<Result<_, _>>()?
        };
        tx.execute("DELETE FROM cases", [])?;
        let mut tallies = std::collections::HashMap::<String, Tally>::new();
        for (id, case) in &old {
            insert_case(tx, id, case)?;
            tallies.entry(id.clone()).or_default().add(case);
        }
        for (id, tally) in tallies {
            tx.execute("UPDATE campaigns SET tally = ?2 WHERE id = ?1", params![id, encode(&tally)?])?;
        }
        Ok(())
    }

    fn db(&self) -> MutexGuard<'_, Connection> {
        crate::sync::lock(&self.db)
    }

    fn damaged_ids(&self) -> MutexGuard<'_, BTreeSet<String>> {
        crate::sync::lock(&self.damaged)
    }

    /// `e`, or that campaign `id` is damaged when what failed is decoding its stored values.
    fn reading(&self, id: &str, e: rusqlite::Error) -> StoreError {
        if !is_damage(&e) {
            return e.into();
        }
        self.damaged_ids().insert(id.to_owned());
        let reason = match e {
            rusqlite::Error::FromSqlConversionFailure(_, _, reason) => reason.to_string(),
            e => e.to_string(),
        };
        StoreError::Damaged { kind: Kind::Campaign, id: id.to_owned(), reason }
    }

    const RECORD: &str = "SELECT id, spec, total, status, message, tally, dispatched FROM campaigns";

    fn record(row: &rusqlite::Row<'_>) -> rusqlite::Result<Record> {
        let status: String = row.get(3)?;
        let summary = Summary {
            id: row.get(0)?,
            status: Status::from_name(&status).unwrap_or(Status::Failed),
            progress: Progress { done: tally(row, 5)?.finished, total: count(row, 2)? },
            message: row.get(4)?,
        };
        Ok(Record { spec: decode(row, 1)?, summary, dispatched: row.get(6)? })
    }

    /// Runs the update `sql` of campaign `id` (`?1`), or answers that there is none.
    fn update(&self, id: &str, sql: &str, values: impl rusqlite::Params) -> Result<(), StoreError> {
        match self.db().execute(sql, values)? {
            0 => Err(StoreError::not_found(Kind::Campaign, id)),
            _ => Ok(()),
        }
    }
}

impl JobStore for SqliteStore {
    /// The progress is the count of the stored cases.
    fn set_status(&self, summary: &Summary) -> Result<(), StoreError> {
        let Summary { id, status, message, .. } = summary;
        self.update(
            id,
            "UPDATE campaigns SET status = ?2, message = ?3 WHERE id = ?1",
            params![id, status.name(), message],
        )
    }
}

impl CampaignStore for SqliteStore {
    fn insert(&self, id: &str, spec: &CampaignSpec, total: usize, max: usize) -> Result<(), StoreError> {
        let spec = encode(spec)?;
        let mut db = self.db();
        let tx = db.transaction()?;
        let stored = tx.query_row("SELECT COUNT(*) FROM campaigns", [], |row| count(row, 0))?;
        if stored >= max {
            return Err(StoreError::Full { kind: Kind::Campaign, max });
        }
        tx.execute(
            "INSERT INTO campaigns (id, spec, total, status) VALUES (?1, ?2, ?3, 'queued')",
            params![id, spec, int(total)],
        )?;
        tx.commit()?;
        Ok(())
    }

    fn set_dispatched(&self, id: &str, dispatched: bool) -> Result<(), StoreError> {
        self.update(id, "UPDATE campaigns SET dispatched = ?2 WHERE id = ?1", params![id, dispatched])
    }

    fn add_cases(&self, id: &str, cases: &[CaseOutcome]) -> Result<usize, StoreError> {
        let mut db = self.db();
        let tx = db.transaction()?;
        let mut tally = tx
            .query_row("SELECT tally FROM campaigns WHERE id = ?1", [id], |row| tally(row, 0))
            .optional()?
            .ok_or_else(|| StoreError::not_found(Kind::Campaign, id))?;
        let mut added = 0;
        for case in cases {
            if insert_case(&tx, id, case)? {
                tally.add(case);
                added += 1;
            }
        }
        if added > 0 {
            tx.execute("UPDATE campaigns SET tally = ?2 WHERE id = ?1", params![id, encode(&tally)?])?;
        }
        tx.commit()?;
        Ok(added)
    }

    fn get(&self, id: &str) -> Result<Record, StoreError> {
        let record = self.db().query_row(&format!("{} WHERE id = ?1", Self::RECORD), [id], Self::record).optional();
        record.map_err(|e| self.reading(id, e))?.ok_or_else(|| StoreError::not_found(Kind::Campaign, id))
    }

    fn list(&self, offset: usize, limit: usize) -> Result<(Vec<Summary>, usize), StoreError> {
        let db = self.db();
        let total = db.query_row("SELECT COUNT(*) FROM campaigns", [], |row| count(row, 0))?;
        let mut query =
            db.prepare("SELECT id, total, status, message, tally FROM campaigns ORDER BY seq LIMIT ?1 OFFSET ?2")?;
        let rows = query.query_map(params![int(limit), int(offset)], |row| {
            let id: String = row.get(0)?;
            let status: String = row.get(2)?;
            // A tally that does not decode leaves the campaign listed, as failed with no progress.
            let (done, readable) = tally(row, 4).map_or((0, false), |t| (t.finished, true));
            let status = Status::from_name(&status).filter(|_| readable).unwrap_or(Status::Failed);
            let message = if readable { row.get(3)? } else { Some("damaged in the store; delete it".to_owned()) };
            Ok(Summary { id, status, progress: Progress { done, total: count(row, 1)? }, message })
        })?;
        Ok((rows.collect::<Result<_, _>>()?, total))
    }

    fn active(&self) -> Result<Vec<Record>, StoreError> {
        let db = self.db();
        let mut query = db.prepare(&format!("{} WHERE status IN ('queued', 'running') ORDER BY seq", Self::RECORD))?;
        let records = query.query_map([], Self::record)?.collect::<Result<_, _>>()?;
        Ok(records)
    }

    fn cases(&self, id: &str, offset: usize, limit: usize) -> Result<Vec<CaseOutcome>, StoreError> {
        let db = self.db();
        let mut query =
            db.prepare_cached("SELECT outcome FROM cases WHERE campaign = ?1 ORDER BY idx LIMIT ?2 OFFSET ?3")?;
        let rows = query.query_map(params![id, int(limit), int(offset)], |row| decode(row, 0))?;
        rows.collect::<Result<_, _>>().map_err(|e| self.reading(id, e))
    }

    fn aggregates(&self, id: &str) -> Result<Aggregates, StoreError> {
        let db = self.db();
        let tally = db
            .query_row("SELECT tally FROM campaigns WHERE id = ?1", [id], |row| tally(row, 0))
            .optional()
            .map_err(|e| self.reading(id, e))?
            .ok_or_else(|| StoreError::not_found(Kind::Campaign, id))?;
        let mut worst = db
            .prepare_cached("SELECT idx FROM cases WHERE campaign = ?1 ORDER BY success, badness DESC, idx LIMIT ?2")?;
        let worst_cases =
            worst.query_map(params![id, int(WORST_CASES)], |row| count(row, 0))?.collect::<Result<_, _>>()?;
        let mut failure = None;
        let columns: Vec<String> = channel_columns().collect();
        let aggregates = tally.aggregates(
            |channel, rank| {
                let m = &columns[channel];
                let sql = format!(
                    "SELECT {m} FROM cases WHERE campaign = ?1 AND {m} IS NOT NULL ORDER BY {m} LIMIT 1 OFFSET ?2"
                );
                let value = db
                    .prepare_cached(&sql)
                    .and_then(|mut q| q.query_row(params![id, int(rank - 1)], |row| row.get(0)).optional());
                value.unwrap_or_else(|e| {
                    failure = Some(e);
                    None
                })
            },
            worst_cases,
        );
        match failure {
            Some(e) => Err(e.into()),
            None => Ok(aggregates),
        }
    }

    fn finished(&self, id: &str) -> Result<HashSet<usize>, StoreError> {
        let db = self.db();
        let mut query = db.prepare("SELECT idx FROM cases WHERE campaign = ?1")?;
        let rows = query.query_map([id], |row| count(row, 0))?;
        Ok(rows.collect::<Result<_, _>>()?)
    }

    fn delete(&self, id: &str) -> Result<(), StoreError> {
        if self.db().execute("DELETE FROM campaigns WHERE id = ?1", [id])? == 0 {
            return Err(StoreError::not_found(Kind::Campaign, id));
        }
        self.damaged_ids().remove(id);
        Ok(())
    }

    fn damaged(&self) -> Vec<String> {
        self.damaged_ids().iter().cloned().collect()
    }
}

/// The SQLite store's own upgrades; what both stores do is `api/tests/job_stores.rs`.
#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> CampaignSpec {
        serde_json::from_str(
            r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "values": [50, -1, 40, 60]}]}"#,
        )
        .unwrap()
    }

    #[test]
    fn a_store_of_the_first_schema_is_upgraded_with_its_aggregates() {
        let dir = tempfile::tempdir().unwrap();
        let spec = spec();
        let plan = ftc::campaign::CampaignPlan::new(&spec).unwrap();
        let cases = ftc::campaign::run(&plan, &[0, 1, 2], Some(1), &Default::default(), |_| {});
        {
            let db = Connection::open(dir.path().join(FILE)).unwrap();
            db.execute_batch(SCHEMA).unwrap();
            db.execute(
                "INSERT INTO campaigns (id, spec, total, status) VALUES ('a', ?1, 4, 'interrupted')",
                [encode(&spec).unwrap()],
            )
            .unwrap();
            for case in &cases {
                db.execute(
                    "INSERT INTO cases (campaign, idx, outcome) VALUES ('a', ?1, ?2)",
                    params![int(case.index), encode(case).unwrap()],
                )
                .unwrap();
            }
        }
        let store = SqliteStore::open(dir.path()).unwrap();
        assert_eq!(store.get("a").unwrap().summary.progress, Progress { done: 3, total: 4 });
        assert_eq!(store.aggregates("a").unwrap(), Aggregates::of(&cases));
        assert_eq!(store.cases("a", 0, 9).unwrap(), cases);
    }

    #[test]
    fn a_store_with_the_channel_columns_by_position_gets_them_named() {
        let dir = tempfile::tempdir().unwrap();
        let spec = spec();
        let plan = ftc::campaign::CampaignPlan::new(&spec).unwrap();
        let cases = ftc::campaign::run(&plan, &[0, 1, 2, 3], Some(1), &Default::default(), |_| {});
        {
            let store = SqliteStore::open(dir.path()).unwrap();
            store.insert("a", &spec, 4, 2).unwrap();
            assert_eq!(store.add_cases("a", &cases).unwrap(), 4);
        }
        {
            // Back to schema 1: the columns m0..m8 and their indexes.
            let db = Connection::open(dir.path().join(FILE)).unwrap();
            for (i, m) in channel_columns().enumerate() {
                let index = format!("CREATE INDEX cases_m{i} ON cases (campaign, m{i}) WHERE m{i} IS NOT NULL");
                db.execute_batch(&format!(
                    "DROP INDEX cases_{m}; ALTER TABLE cases RENAME COLUMN {m} TO m{i}; {index}"
                ))
                .unwrap();
            }
            db.pragma_update(None, "user_version", 1).unwrap();
        }
        let store = SqliteStore::open(dir.path()).unwrap();
        let columns: Vec<String> = {
            let db = store.db();
            let mut query = db.prepare("SELECT name FROM pragma_table_info('cases')").unwrap();
            query.query_map([], |row| row.get(0)).unwrap().collect::<Result<_, _>>().unwrap()
        };
        assert_eq!(
            columns[5..],
            [
                "rms_error_V",
                "rms_error_gamma",
                "rms_error_chi",
                "max_abs_error_V",
                "max_abs_error_gamma",
                "max_abs_error_chi",
                "iae_V",
                "iae_gamma",
                "iae_chi"
            ]
        );
        assert_eq!(store.aggregates("a").unwrap(), Aggregates::of(&cases));
        assert_eq!(store.cases("a", 0, 9).unwrap(), cases);
    }
}
