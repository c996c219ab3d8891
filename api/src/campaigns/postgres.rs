//! The campaign store on PostgreSQL ([`crate::jobs::postgres`]): the tables of the
//! SQLite store (`campaigns`, `cases` keyed by (campaign, index) with their aggregate
//! columns), so that every replica of the service reads and writes the same campaigns.
//! Ingest is idempotent by the primary key; the tally grows in the transaction that
//! stores the cases, under the campaign row's lock (`FOR UPDATE`), whichever replica ingests.

use std::collections::{BTreeSet, HashSet};
use std::sync::{Arc, Mutex, MutexGuard};

use sqlx::Row;

use ftc::campaign::{
    badness, channel_name, channels, metric_channels, Aggregates, CampaignSpec, CaseOutcome, CaseStatus, Tally,
    CHANNELS, WORST_CASES,
};

use super::store::{CampaignStore, Record};
use crate::jobs::model::{Progress, Status, Summary};
use crate::jobs::postgres::Database;
use crate::jobs::registry::JobStore;
use crate::jobs::replicas::Replicas;
use crate::jobs::store::{count, int, Kind, StoreError};

/// The metric channel columns, quoted (`"rms_error_V"`, ...), in the order of [`channels`].
fn channel_columns() -> Vec<String> {
    metric_channels().into_iter().map(|c| format!("\"{}\"", channel_name(c))).collect()
}

/// The campaign store on a [`Database`].
#[derive(Debug)]
pub struct PgCampaigns {
    db: Arc<Database>,
    /// The replicas that share it (the campaigns' leases and followers).
    replicas: Arc<Replicas>,
    /// The campaigns found damaged by this replica (see [`CampaignStore::damaged`]).
    damaged: Mutex<BTreeSet<String>>,
}

/// `value` as CBOR.
fn encode(value: &impl serde::Serialize) -> Result<Vec<u8>, StoreError> {
    crate::cbor::encode(value).map_err(StoreError::backend)
}

impl PgCampaigns {
    pub fn new(db: Arc<Database>) -> Self {
        Self { replicas: Replicas::new(db.clone(), Kind::Campaign), db, damaged: Mutex::default() }
    }

    fn damaged_ids(&self) -> MutexGuard<'_, BTreeSet<String>> {
        crate::sync::lock(&self.damaged)
    }

    /// The CBOR value `bytes` of campaign `id`, or that the campaign is damaged.
    fn decode<T: serde::de::DeserializeOwned>(&self, id: &str, bytes: &[u8]) -> Result<T, StoreError> {
        crate::cbor::decode(bytes).map_err(|e| {
            self.damaged_ids().insert(id.to_owned());
            StoreError::Damaged { kind: Kind::Campaign, id: id.to_owned(), reason: e.to_string() }
        })
    }

    /// The tally in `bytes` (none before the first case).
    fn tally(&self, id: &str, bytes: Option<Vec<u8>>) -> Result<Tally, StoreError> {
        bytes.map_or(Ok(Tally::default()), |b| self.decode(id, &b))
    }

    const RECORD: &str = "SELECT id, spec, total, status, message, tally, dispatched FROM campaigns";

    fn record(&self, row: &sqlx::postgres::PgRow) -> Result<Record, StoreError> {
        let id: String = row.try_get(0)?;
        let status: String = row.try_get(3)?;
        let tally = self.tally(&id, row.try_get(5)?)?;
        let spec = self.decode(&id, &row.try_get::<Vec<u8>, _>(1)?)?;
        let summary = Summary {
            status: Status::from_name(&status).unwrap_or(Status::Failed),
            progress: Progress { done: tally.finished, total: count(row.try_get(2)?) },
            message: row.try_get(4)?,
            id,
        };
        Ok(Record { spec, summary, dispatched: row.try_get(6)? })
    }
}

/// Stores `case` of campaign `id` with its aggregate columns unless its index is stored; true when it was new.
async fn insert_case(tx: &mut sqlx::PgConnection, sql: &str, id: &str, case: &CaseOutcome) -> Result<bool, StoreError> {
    let metrics = case.metrics.as_ref().filter(|_| case.status == CaseStatus::Completed).map(channels);
    // NaN is stored as NULL, as SQLite does: it is no order statistic.
    let values: [Option<f64>; CHANNELS] = std::array::from_fn(|c| metrics.map(|m| m[c]).filter(|v| !v.is_nan()));
    let (success, bad) = badness(case);
    let mut query = sqlx::query(sql).bind(id).bind(int(case.index)).bind(encode(case)?).bind(success).bind(bad);
    for value in values {
        query = query.bind(value);
    }
    Ok(query.execute(tx).await?.rows_affected() == 1)
}

impl JobStore for PgCampaigns {
    /// The progress is the count of the stored cases.
    fn set_status(&self, summary: &Summary) -> Result<(), StoreError> {
        self.replicas.set_status(summary, false)
    }

    fn replicas(&self) -> Option<&Arc<Replicas>> {
        Some(&self.replicas)
    }

    fn ping(&self) -> Result<(), StoreError> {
        self.db.ping()
    }
}

impl CampaignStore for PgCampaigns {
    fn insert(&self, id: &str, spec: &CampaignSpec, total: usize, max: usize) -> Result<(), StoreError> {
        let spec = encode(spec)?;
        // Held by this replica from the start, where it leases its jobs: no other takes it while it is queued here.
        let insert = sqlx::query(
            "INSERT INTO campaigns (id, spec, total, status, owner, lease_until) \
             VALUES ($1, $2, $3, 'queued', $4, CASE WHEN $4::TEXT IS NULL THEN NULL ELSE now() + make_interval(secs => $5) END)",
        )
        .bind(id)
        .bind(spec)
        .bind(int(total))
        .bind(self.replicas.owner())
        .bind(self.replicas.lease().as_secs_f64());
        self.db.insert(Kind::Campaign, "campaigns", max, insert)
    }

    fn set_dispatched(&self, id: &str, dispatched: bool) -> Result<(), StoreError> {
        self.db.update(
            Kind::Campaign,
            id,
            sqlx::query("UPDATE campaigns SET dispatched = $2 WHERE id = $1").bind(id).bind(dispatched),
        )
    }

    fn add_cases(&self, id: &str, cases: &[CaseOutcome]) -> Result<usize, StoreError> {
        let columns = channel_columns();
        let sql = format!(
            "INSERT INTO cases (campaign, idx, outcome, success, badness, {}) VALUES ($1, $2, $3, $4, $5, {}) \
             ON CONFLICT (campaign, idx) DO NOTHING",
            columns.join(", "),
            (6..6 + CHANNELS).map(|i| format!("${i}")).collect::<Vec<_>>().join(", ")
        );
        self.db.block_on(async {
            let mut tx = self.db.pool().begin().await?;
            let tally: Option<Option<Vec<u8>>> =
                sqlx::query_scalar("SELECT tally FROM campaigns WHERE id = $1 FOR UPDATE")
                    .bind(id)
                    .fetch_optional(&mut *tx)
                    .await?;
            let mut tally = self.tally(id, tally.ok_or_else(|| StoreError::not_found(Kind::Campaign, id))?)?;
            let mut added = 0;
            for case in cases {
                if insert_case(&mut tx, &sql, id, case).await? {
                    tally.add(case);
                    added += 1;
                }
            }
            if added > 0 {
                sqlx::query("UPDATE campaigns SET tally = $2, done = $3 WHERE id = $1")
                    .bind(id)
                    .bind(encode(&tally)?)
                    .bind(int(tally.finished))
                    .execute(&mut *tx)
                    .await?;
            }
            tx.commit().await?;
            Ok::<_, StoreError>(added)
        })
    }

    fn get(&self, id: &str) -> Result<Record, StoreError> {
        let sql = format!("{} WHERE id = $1", Self::RECORD);
        let row = self.db.block_on(sqlx::query(&sql).bind(id).fetch_optional(self.db.pool()))?;
        self.record(&row.ok_or_else(|| StoreError::not_found(Kind::Campaign, id))?)
    }

    fn list(&self, offset: usize, limit: usize) -> Result<(Vec<Summary>, usize), StoreError> {
        let (rows, total) = self.db.page("campaigns", "id, total, status, message, tally", offset, limit)?;
        let mut summaries = Vec::with_capacity(rows.len());
        for row in rows {
            let id: String = row.try_get(0)?;
            let status: String = row.try_get(2)?;
            // A tally that does not decode leaves the campaign listed, as failed with no progress.
            let tally: Option<Tally> =
                row.try_get::<Option<Vec<u8>>, _>(4)?.map_or(Some(Tally::default()), |b| crate::cbor::decode(&b).ok());
            let (done, readable) = tally.map_or((0, false), |t| (t.finished, true));
            let status = Status::from_name(&status).filter(|_| readable).unwrap_or(Status::Failed);
            let message = if readable { row.try_get(3)? } else { Some("damaged in the store; delete it".to_owned()) };
            summaries.push(Summary { id, status, progress: Progress { done, total: count(row.try_get(1)?) }, message });
        }
        Ok((summaries, total))
    }

    fn active(&self) -> Result<Vec<Record>, StoreError> {
        let sql = format!("{} WHERE status IN ('queued', 'running') ORDER BY seq", Self::RECORD);
        let rows = self.db.block_on(sqlx::query(&sql).fetch_all(self.db.pool()))?;
        rows.iter().map(|row| self.record(row)).collect()
    }

    fn cases(&self, id: &str, offset: usize, limit: usize) -> Result<Vec<CaseOutcome>, StoreError> {
        let outcomes: Vec<Vec<u8>> = self.db.block_on(
            sqlx::query_scalar("SELECT outcome FROM cases WHERE campaign = $1 ORDER BY idx LIMIT $2 OFFSET $3")
                .bind(id)
                .bind(int(limit))
                .bind(int(offset))
                .fetch_all(self.db.pool()),
        )?;
        outcomes.iter().map(|bytes| self.decode(id, bytes)).collect()
    }

    fn aggregates(&self, id: &str) -> Result<Aggregates, StoreError> {
        let columns = channel_columns();
        self.db.block_on(async {
            let pool = self.db.pool();
            let tally: Option<Option<Vec<u8>>> =
                sqlx::query_scalar("SELECT tally FROM campaigns WHERE id = $1").bind(id).fetch_optional(pool).await?;
            let tally = self.tally(id, tally.ok_or_else(|| StoreError::not_found(Kind::Campaign, id))?)?;
            // NULLS LAST: the order of SQLite's `badness DESC`.
            let worst: Vec<i64> = sqlx::query_scalar(
                "SELECT idx FROM cases WHERE campaign = $1 ORDER BY success, badness DESC NULLS LAST, idx LIMIT $2",
            )
            .bind(id)
            .bind(int(WORST_CASES))
            .fetch_all(pool)
            .await?;
            // The order statistics the tally asks for, fetched first (the tally's callback is not async).
            let mut wanted = Vec::new();
            tally.aggregates(
                |channel, rank| {
                    wanted.push((channel, rank));
                    Some(0.0) // any value: the tally asks for the next rank then
                },
                Vec::new(),
            );
            let mut ranked = std::collections::HashMap::new();
            for (channel, rank) in wanted {
                let m = &columns[channel];
                let sql = format!(
                    "SELECT {m} FROM cases WHERE campaign = $1 AND {m} IS NOT NULL ORDER BY {m} LIMIT 1 OFFSET $2"
                );
                let value: Option<f64> =
                    sqlx::query_scalar(&sql).bind(id).bind(int(rank - 1)).fetch_optional(pool).await?;
                ranked.insert((channel, rank), value);
            }
            Ok::<_, StoreError>(tally.aggregates(
                |channel, rank| ranked.get(&(channel, rank)).copied().flatten(),
                worst.into_iter().map(count).collect(),
            ))
        })
    }

    fn finished(&self, id: &str) -> Result<HashSet<usize>, StoreError> {
        let indices: Vec<i64> = self.db.block_on(
            sqlx::query_scalar("SELECT idx FROM cases WHERE campaign = $1").bind(id).fetch_all(self.db.pool()),
        )?;
        Ok(indices.into_iter().map(count).collect())
    }

    fn delete(&self, id: &str) -> Result<(), StoreError> {
        self.db.update(Kind::Campaign, id, sqlx::query("DELETE FROM campaigns WHERE id = $1").bind(id))?;
        self.damaged_ids().remove(id);
        Ok(())
    }

    fn damaged(&self) -> Vec<String> {
        self.damaged_ids().iter().cloned().collect()
    }
}
