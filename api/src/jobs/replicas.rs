//! Replicas: several `ftc-api` processes on one PostgreSQL database, any of which answers
//! any request (docs/service.md, Replicas). What one kind of job (campaigns, benchmark
//! runs) needs for that, on the columns of migration 3:
//!
//! - **leases**: the replica that queues or runs a job holds it (`owner`, `lease_until`) and
//!   renews the hold every quarter lease ([`Replicas::renew`]); a status that ends the job
//!   gives the hold up, and only the holder changes a held job's status ([`Replicas::set_status`]);
//! - **takeover**: a queued or running job nobody holds (its owner stopped) or whose lease
//!   ran out (its owner died) is taken by the first replica that asks
//!   ([`Replicas::take_orphan`], `FOR UPDATE SKIP LOCKED`), which runs its missing work;
//! - **cancels** through another replica: the request is stored ([`Replicas::request_cancel`])
//!   and the holder sees it at its next renewal;
//! - **followers**: the events of a job another replica runs come from the database's
//!   announcements (LISTEN/NOTIFY on `ftc_<table>`, sent by a trigger on every change of
//!   status or progress), with a read of every followed job each second in case an
//!   announcement was lost with a connection ([`Replicas::follow`]).
//!
//! [`keep`] starts the thread that renews, hands the cancels over and takes the orphans.
//! LISTEN/NOTIFY rather than NATS: the database is what every replica shares already,
//! with or without a fleet, and an announcement leaves with the commit it announces.

use std::collections::{HashMap, HashSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex, Once, Weak};
use std::thread::JoinHandle;
use std::time::Duration;

use sqlx::postgres::{PgListener, PgPool};
use sqlx::Row;
use tokio::sync::watch;

use super::model::{Progress, Status, Summary};
use super::postgres::{table, Database};
use super::store::{count, int, Kind, StoreError};
use crate::sync::lock;

/// How often the followed jobs are read again, whatever was announced.
const RESYNC: Duration = Duration::from_secs(1);

/// The statuses of a job that some replica holds or should hold.
const ACTIVE: &str = "status IN ('queued', 'running')";

/// A job this replica holds, as its renewal finds it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Held {
    pub id: String,
    /// Another replica asked for it to be cancelled.
    pub cancel_requested: bool,
}

/// The replicas' view of the jobs of one kind on a [`Database`].
#[derive(Debug)]
pub struct Replicas {
    db: Arc<Database>,
    kind: Kind,
    /// The summaries of the jobs followed here that another replica runs.
    followers: Mutex<HashMap<String, watch::Sender<Summary>>>,
    /// Starts the listener for the first follower.
    listening: Once,
    /// Whether this replica holds the jobs it queues ([`Self::lease_jobs`]).
    leasing: AtomicBool,
}

impl Replicas {
    pub fn new(db: Arc<Database>, kind: Kind) -> Arc<Self> {
        Arc::new(Self {
            db,
            kind,
            followers: Mutex::default(),
            listening: Once::new(),
            leasing: AtomicBool::new(false),
        })
    }

    /// Makes this replica hold the jobs it stores from now on, and fences the status of a
    /// held job: for jobs that this process runs (a fleet's campaigns are run by the fleet
    /// and followed by every replica, held by none).
    pub fn lease_jobs(&self) {
        self.leasing.store(true, Ordering::SeqCst);
    }

    /// Who holds a job this replica stores now: itself when it leases its jobs, else nobody.
    pub fn owner(&self) -> Option<&str> {
        self.leasing.load(Ordering::SeqCst).then(|| self.me())
    }

    fn table(&self) -> &'static str {
        table(self.kind)
    }

    /// This replica's name in the jobs it holds.
    pub fn me(&self) -> &str {
        self.db.replica()
    }

    /// How long a hold lasts unless renewed.
    pub fn lease(&self) -> Duration {
        self.db.lease()
    }

    fn lease_seconds(&self) -> f64 {
        self.lease().as_secs_f64()
    }

    /// The SQL that sets a new hold of this replica (`$1`: its name, `$2`: the lease in seconds).
    const HOLD: &'static str = "owner = $1, lease_until = now() + make_interval(secs => $2)";

    /// Holds job `id` (to queue it again) unless another replica holds it; false then.
    pub fn hold(&self, id: &str) -> Result<bool, StoreError> {
        let sql = format!(
            "UPDATE {} SET {}, cancel_requested = FALSE WHERE id = $3 \
             AND (owner IS NULL OR owner = $1 OR lease_until < now())",
            self.table(),
            Self::HOLD
        );
        let query = sqlx::query(&sql).bind(self.me()).bind(self.lease_seconds()).bind(id);
        match self.db.block_on(query.execute(self.db.pool()))?.rows_affected() {
            0 => self.exists(id).map(|_| false),
            _ => Ok(true),
        }
    }

    /// Renews the hold on the jobs this replica has `live` (queued or running here), and
    /// gives up the hold on the others it holds whose lease is half gone (their run stopped
    /// here: another replica, or this one, takes them over). Returns the renewed jobs.
    pub fn renew(&self, live: &[String]) -> Result<Vec<Held>, StoreError> {
        let t = self.table();
        let renew = format!(
            "UPDATE {t} SET lease_until = now() + make_interval(secs => $2) \
             WHERE owner = $1 AND {ACTIVE} AND id = ANY($3) RETURNING id, cancel_requested"
        );
        let release = format!(
            "UPDATE {t} SET owner = NULL, lease_until = NULL WHERE owner = $1 AND {ACTIVE} \
             AND NOT (id = ANY($3)) AND lease_until < now() + make_interval(secs => $2 / 2)"
        );
        let rows = self.db.block_on(async {
            let pool = self.db.pool();
            let rows =
                sqlx::query(&renew).bind(self.me()).bind(self.lease_seconds()).bind(live).fetch_all(pool).await?;
            sqlx::query(&release).bind(self.me()).bind(self.lease_seconds()).bind(live).execute(pool).await?;
            Ok::<_, StoreError>(rows)
        })?;
        rows.iter().map(|row| Ok(Held { id: row.try_get(0)?, cancel_requested: row.try_get(1)? })).collect()
    }

    /// Takes the oldest queued or running job that nobody holds or whose lease ran out;
    /// the replicas that ask at once take different jobs.
    pub fn take_orphan(&self) -> Result<Option<Held>, StoreError> {
        let t = self.table();
        let sql = format!(
            "UPDATE {t} SET {} WHERE id = (SELECT id FROM {t} WHERE {ACTIVE} \
             AND (owner IS NULL OR lease_until < now()) ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED) \
             RETURNING id, cancel_requested",
            Self::HOLD
        );
        let row = self
            .db
            .block_on(sqlx::query(&sql).bind(self.me()).bind(self.lease_seconds()).fetch_optional(self.db.pool()))?;
        row.map(|row| Ok(Held { id: row.try_get(0)?, cancel_requested: row.try_get(1)? })).transpose()
    }

    /// Gives up this replica's hold on job `id`.
    pub fn release(&self, id: &str) -> Result<(), StoreError> {
        let sql = format!("UPDATE {} SET owner = NULL, lease_until = NULL WHERE id = $1 AND owner = $2", self.table());
        self.db.block_on(sqlx::query(&sql).bind(id).bind(self.me()).execute(self.db.pool()))?;
        Ok(())
    }

    /// Asks the holder of job `id` to cancel it; false when the job is not queued or running.
    pub fn request_cancel(&self, id: &str) -> Result<bool, StoreError> {
        let sql = format!("UPDATE {} SET cancel_requested = TRUE WHERE id = $1 AND {ACTIVE}", self.table());
        Ok(self.db.block_on(sqlx::query(&sql).bind(id).execute(self.db.pool()))?.rows_affected() == 1)
    }

    /// Stores the status and message of job `summary.id` (and its progress, `store_done`),
    /// if nobody or this replica holds it; a status that ends the job gives the hold up.
    pub fn set_status(&self, summary: &Summary, store_done: bool) -> Result<(), StoreError> {
        let Summary { id, status, message, progress } = summary;
        let sql = format!(
            "UPDATE {} SET status = $2, message = $3, owner = CASE WHEN $4 THEN NULL ELSE owner END, \
             lease_until = CASE WHEN $4 THEN NULL ELSE lease_until END, \
             cancel_requested = cancel_requested AND NOT $4, done = COALESCE($6, done) \
             WHERE id = $1 AND (owner IS NULL OR owner = $5 OR NOT $7)",
            self.table()
        );
        let leasing = self.leasing.load(Ordering::SeqCst);
        let query = sqlx::query(&sql)
            .bind(id)
            .bind(status.name())
            .bind(message)
            .bind(status.is_final())
            .bind(self.me())
            .bind(store_done.then(|| int(progress.done)))
            .bind(leasing);
        match self.db.block_on(query.execute(self.db.pool()))?.rows_affected() {
            0 => self.exists(id).and_then(|_| {
                Err(StoreError::Backend(format!("{} `{id}` is held by another replica now", self.kind.noun())))
            }),
            _ => Ok(()),
        }
    }

    /// Ok when job `id` is stored.
    fn exists(&self, id: &str) -> Result<(), StoreError> {
        let sql = format!("SELECT 1 FROM {} WHERE id = $1", self.table());
        let found = self.db.block_on(sqlx::query(&sql).bind(id).fetch_optional(self.db.pool()))?;
        found.map(drop).ok_or_else(|| StoreError::not_found(self.kind, id))
    }

    /// The summary of job `summary.id`, which another replica runs, as it changes; its last
    /// value has a final status (or the sender goes when the job is deleted).
    pub fn follow(self: &Arc<Self>, summary: Summary) -> watch::Receiver<Summary> {
        self.listening.call_once(|| {
            let channel = format!("ftc_{}", self.table());
            self.db.spawn(listen(Arc::downgrade(self), self.db.pool().clone(), channel));
        });
        let mut followers = lock(&self.followers);
        followers.entry(summary.id.clone()).or_insert_with(|| watch::Sender::new(summary)).subscribe()
    }

    /// Reads the followed jobs again (`only`: that one, if it is followed) and publishes
    /// what changed; forgets the jobs that ended, were deleted or lost their last follower.
    async fn refresh(&self, pool: &PgPool, only: Option<&str>) {
        let ids: Vec<String> = {
            let mut followers = lock(&self.followers);
            followers.retain(|_, sender| sender.receiver_count() > 0);
            match only {
                Some(id) if followers.contains_key(id) => vec![id.to_owned()],
                Some(_) => Vec::new(),
                None => followers.keys().cloned().collect(),
            }
        };
        if ids.is_empty() {
            return;
        }
        let sql = format!("SELECT id, status, total, done, message FROM {} WHERE id = ANY($1)", self.table());
        let rows = match sqlx::query(&sql).bind(&ids).fetch_all(pool).await {
            Ok(rows) => rows,
            Err(e) => return tracing::debug!(error = %e, "reading the followed jobs"),
        };
        let summaries: Vec<Summary> = rows.iter().filter_map(|row| summary(row).ok()).collect();
        let mut followers = lock(&self.followers);
        let found: HashSet<&str> = summaries.iter().map(|s| s.id.as_str()).collect();
        for id in ids.iter().filter(|id| !found.contains(id.as_str())) {
            followers.remove(id);
        }
        for summary in summaries {
            let Some(sender) = followers.get(&summary.id) else { continue };
            let ended = summary.status.is_final();
            let id = summary.id.clone();
            sender.send_if_modified(|now| std::mem::replace(now, summary.clone()) != summary);
            if ended {
                followers.remove(&id);
            }
        }
    }
}

/// The summary in a row of `id, status, total, done, message`.
fn summary(row: &sqlx::postgres::PgRow) -> Result<Summary, sqlx::Error> {
    let status: String = row.try_get(1)?;
    Ok(Summary {
        id: row.try_get(0)?,
        status: Status::from_name(&status).unwrap_or(Status::Failed),
        progress: Progress { done: count(row.try_get(3)?), total: count(row.try_get(2)?) },
        message: row.try_get(4)?,
    })
}

/// Listens to the announcements on `channel` for the followers of `replicas` until it is
/// gone, reconnecting when the connection drops.
async fn listen(replicas: Weak<Replicas>, pool: PgPool, channel: String) {
    let mut resync = tokio::time::interval(RESYNC);
    while replicas.strong_count() > 0 {
        let mut listener = match PgListener::connect_with(&pool).await {
            Ok(listener) => listener,
            Err(e) => {
                tracing::warn!(error = %e, channel, "listening for the other replicas' announcements");
                tokio::time::sleep(RESYNC).await;
                continue;
            }
        };
        if let Err(e) = listener.listen(&channel).await {
            tracing::warn!(error = %e, channel, "listening for the other replicas' announcements");
            tokio::time::sleep(RESYNC).await;
            continue;
        }
        loop {
            // `Ok(None)`: the connection was lost and is opened again: read everything again.
            let next = tokio::select! {
                next = listener.try_recv() => next.map(|n| n.map(|n| n.payload().to_owned())),
                _ = resync.tick() => Ok(None),
            };
            let Some(replicas) = replicas.upgrade() else { return };
            match next {
                Ok(only) => replicas.refresh(&pool, only.as_deref()).await,
                Err(e) => {
                    tracing::warn!(error = %e, channel, "the announcements' connection failed");
                    break;
                }
            }
        }
    }
}

/// What [`keep`] does with the jobs of one kind on this replica.
pub trait Replicated: Send + Sync + 'static {
    /// The replicas of their store.
    fn replicas(&self) -> &Replicas;
    /// The jobs queued or running here.
    fn live(&self) -> Vec<String>;
    /// Whether this replica takes jobs over (not while it stops).
    fn accepting(&self) -> bool;
    /// Cancels job `id`, live here, which another replica was asked to cancel.
    fn cancel_here(&self, id: &str);
    /// Stops job `id`, live here, without storing anything more of it: another replica holds it now.
    fn lost(&self, id: &str);
    /// Queues job `held.id`, now held here (ended as cancelled if a cancel was asked for).
    fn take_over(&self, held: Held);
}

/// The thread of [`keep`]; stop it with [`Keeper::stop`], then [`Keeper::join`].
#[derive(Debug)]
pub struct Keeper {
    stop: Mutex<Option<mpsc::Sender<()>>>,
    thread: Mutex<Option<JoinHandle<()>>>,
}

/// Starts a thread that, every quarter lease, renews this replica's holds on `jobs`,
/// cancels those another replica asked to cancel, stops those it lost, and takes over the
/// orphans (at once too, for the jobs of a replica that stopped or died before this one started).
pub fn keep(jobs: Arc<dyn Replicated>, name: &str) -> std::io::Result<Keeper> {
    let (stop, stopped) = mpsc::channel::<()>();
    let tick = jobs.replicas().lease() / 4;
    let thread = std::thread::Builder::new().name(format!("ftc-{name}-leases")).spawn(move || {
        while let Err(mpsc::RecvTimeoutError::Timeout) = stopped.recv_timeout(tick) {
            round(jobs.as_ref());
        }
    })?;
    Ok(Keeper { stop: Mutex::new(Some(stop)), thread: Mutex::new(Some(thread)) })
}

/// One round of [`keep`].
fn round(jobs: &dyn Replicated) {
    let replicas = jobs.replicas();
    let live = jobs.live();
    match replicas.renew(&live) {
        Ok(held) => {
            let held: HashMap<String, bool> = held.into_iter().map(|h| (h.id, h.cancel_requested)).collect();
            for id in &live {
                match held.get(id) {
                    Some(true) => jobs.cancel_here(id),
                    Some(false) => {}
                    None => jobs.lost(id),
                }
            }
        }
        Err(e) => return tracing::warn!(error = %e, "renewing this replica's leases"),
    }
    while jobs.accepting() {
        match replicas.take_orphan() {
            Ok(Some(held)) => {
                tracing::info!(job = held.id, replica = replicas.me(), "taking over a job no live replica holds");
                jobs.take_over(held);
            }
            Ok(None) => break,
            Err(e) => {
                tracing::warn!(error = %e, "looking for jobs to take over");
                break;
            }
        }
    }
}

impl Keeper {
    /// Asks the thread to stop; does not block.
    pub fn stop(&self) {
        lock(&self.stop).take();
    }

    /// Waits until the thread has stopped (after [`Self::stop`]).
    pub fn join(&self) {
        if lock(&self.thread).take().is_some_and(|t| t.join().is_err()) {
            tracing::error!("the lease keeper panicked");
        }
    }
}
