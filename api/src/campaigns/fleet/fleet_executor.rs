//! The service's side of the fleet: it publishes a campaign's document and its case
//! indices in batches, ingests the finished cases into the store (idempotently by
//! campaign and index), ends a campaign when its last case lands, turns batches the
//! server gave up on (max deliveries) into `failed` cases, and cancels.

use std::future::{Future, IntoFuture};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use async_nats::connection::State;
use async_nats::jetstream::message::PublishMessage;
use futures_util::StreamExt;
use serde::Deserialize;
use tokio::sync::watch;
use tokio::task::JoinHandle;

use ftc::campaign::{CaseOutcome, CaseStatus};

use super::{
    campaign_of, cancel_subject, failure_subject, from_cbor, max_deliveries_advisory, to_cbor, work_subject, Batch,
    Failure, Fleet, UNLIMITED,
};
use crate::campaigns::executor::{Executor, ExecutorHealth, Job};
use crate::campaigns::registry::{LiveCampaign, Registry};
use crate::campaigns::store::Record;
use crate::jobs::model::Status;
use crate::jobs::store::StoreError;
use crate::sync::lock;

/// Pause between two tries of an operation on the server while it is unreachable.
const RETRY: Duration = Duration::from_millis(500);
/// Finished cases ingested in one store transaction at most.
const INGEST_CHUNK: usize = 1024;
/// Failure reasons kept for batches still being delivered again (the oldest go first).
const MAX_REASONS: usize = 10_000;

/// The executor of a worker fleet.
#[derive(Debug)]
pub struct FleetExecutor {
    inner: Arc<Coordinator>,
    tasks: Mutex<Vec<JoinHandle<()>>>,
}

#[derive(Debug)]
struct Coordinator {
    registry: Arc<Registry>,
    fleet: Fleet,
    /// Cases per batch of the work queue.
    batch: usize,
    runtime: tokio::runtime::Handle,
    /// True once the service stops.
    stop: watch::Sender<bool>,
}

impl FleetExecutor {
    /// The executor on `fleet`; it starts ingesting in [`Executor::adopt`]. Call within the runtime.
    pub fn new(registry: Arc<Registry>, fleet: Fleet, batch: usize) -> Self {
        let inner = Arc::new(Coordinator {
            registry,
            fleet,
            batch: batch.max(1),
            runtime: tokio::runtime::Handle::current(),
            stop: watch::Sender::new(false),
        });
        Self { inner, tasks: Mutex::new(Vec::new()) }
    }

    fn spawn(&self, task: impl Future<Output = ()> + Send + 'static) {
        let handle = self.inner.runtime.spawn(task);
        let mut tasks = lock(&self.tasks);
        tasks.retain(|t| !t.is_finished());
        tasks.push(handle);
    }
}

impl Executor for FleetExecutor {
    fn submit(&self, job: Job) -> Result<(), Job> {
        if *self.inner.stop.borrow() {
            return Err(job);
        }
        job.live.claim();
        self.spawn(self.inner.clone().dispatch(job, false));
        Ok(())
    }

    /// Ends the campaign at once (results still arriving are dropped), then tells the
    /// workers, purges its pending batches and removes its document.
    fn cancel(&self, id: &str, live: Arc<LiveCampaign>) {
        self.inner.registry.end(id, &live, Status::Cancelled, None);
        self.spawn(self.inner.clone().withdraw(id.to_owned()));
    }

    /// The fleet runs on while the service is away: take its campaigns back as live, send
    /// the cases of a campaign whose batches were not all published, then start ingesting
    /// (only then: the results of a campaign that is not live are dropped). On a store that
    /// replicas share, every replica ingests every campaign's results and follows the
    /// store for what the others store and end (`Coordinator::follow_the_store`).
    fn adopt(&self, records: Vec<Record>) {
        for record in records {
            let (id, dispatched) = (record.summary.id.clone(), record.dispatched);
            let live = match self.inner.registry.adopt(record, UNLIMITED) {
                Ok(live) => live,
                Err(failed) => {
                    let _ = self.inner.registry.store.set_status(&failed);
                    continue;
                }
            };
            let (done, total) = {
                let p = live.progress.borrow().progress;
                (p.done, p.total)
            };
            if done == total {
                self.inner.complete(&id, &live);
            } else if !dispatched {
                tracing::info!(campaign = id, "publishing the cases of a campaign that was not fully dispatched");
                let finished = self.inner.registry.store.finished(&id).unwrap_or_default();
                let indices = (0..total).filter(|i| !finished.contains(i)).collect();
                self.spawn(self.inner.clone().dispatch(Job { id, indices, live }, true));
            }
        }
        if self.inner.registry.store.replicas().is_some() {
            self.spawn(self.inner.clone().follow_the_store());
        }
        self.spawn(self.inner.clone().ingest());
        self.spawn(self.inner.clone().watch_failures());
    }

    /// Stops ingesting; the campaigns stay running on the fleet for the next start.
    fn stop(&self) {
        self.inner.stop.send_replace(true);
    }

    fn join(&self) {
        let tasks = std::mem::take(&mut *lock(&self.tasks));
        let client = self.inner.fleet.connection.client.clone();
        // Within one ack wait whatever the server does: what is not ingested by then stays on
        // the server (the results stream keeps it) for the next start.
        let limit = self.inner.fleet.ingest.cached_info().config.ack_wait;
        self.inner.runtime.block_on(async {
            let deadline = tokio::time::Instant::now() + limit;
            let aborts: Vec<_> = tasks.iter().map(JoinHandle::abort_handle).collect();
            if tokio::time::timeout_at(deadline, futures_util::future::join_all(tasks)).await.is_err() {
                tracing::warn!(?limit, "the fleet's tasks did not end within the ack wait; stopping them");
                aborts.iter().for_each(tokio::task::AbortHandle::abort);
            }
            // Close the connection: no pull request of this service may take results any more.
            let closing = deadline.max(tokio::time::Instant::now() + Duration::from_millis(200));
            if tokio::time::timeout_at(closing, client.drain()).await.is_err() {
                tracing::warn!("closing the NATS connection timed out");
            }
        });
    }

    fn accepting(&self) -> bool {
        !*self.inner.stop.borrow()
    }

    fn health(&self) -> ExecutorHealth {
        ExecutorHealth {
            executor: "nats",
            connected: self.inner.fleet.connection.client.connection_state() == State::Connected,
        }
    }
}

/// The server's word that a batch reached `max_deliver`.
#[derive(Debug, Deserialize)]
struct MaxDeliveries {
    stream_seq: u64,
    deliveries: u64,
}

impl Coordinator {
    fn stopped(&self) -> bool {
        *self.stop.borrow()
    }

    /// Runs `operation` until it succeeds, every [`RETRY`] while the server is unreachable;
    /// `None` when `give_up` holds first.
    async fn retry<T, E: std::fmt::Display, F: Future<Output = Result<T, E>>>(
        &self,
        what: &str,
        give_up: impl Fn() -> bool,
        operation: impl Fn() -> F,
    ) -> Option<T> {
        let mut warned = false;
        loop {
            match operation().await {
                Ok(value) => return Some(value),
                Err(e) if !warned => {
                    tracing::warn!(error = %e, "{what}; retrying while the NATS server is unreachable");
                    warned = true;
                }
                Err(_) => {}
            }
            if give_up() || self.stopped() {
                return None;
            }
            tokio::time::sleep(RETRY).await;
        }
    }

    /// Runs a store operation off the runtime.
    async fn blocking<T: Send + 'static>(
        self: &Arc<Self>,
        operation: impl FnOnce(&Registry) -> Result<T, StoreError> + Send + 'static,
    ) -> Result<T, StoreError> {
        let inner = self.clone();
        tokio::task::spawn_blocking(move || operation(&inner.registry))
            .await
            .unwrap_or_else(|e| Err(StoreError::Backend(e.to_string())))
    }

    /// Marks the campaign running, publishes its document and its `indices` in batches
    /// (after purging its old batches when `purge` is set), then records it dispatched.
    async fn dispatch(self: Arc<Self>, Job { id, indices, live }: Job, purge: bool) {
        let started = {
            let (id, live) = (id.clone(), live.clone());
            self.blocking(move |registry| {
                if !registry.mark_running(&live)? {
                    return Ok(None);
                }
                registry.store.set_dispatched(&id, false)?;
                Ok(Some(registry.store.get(&id)?.spec))
            })
            .await
        };
        let spec = match started {
            Ok(Some(spec)) => to_cbor(&spec),
            Ok(None) => return, // cancelled before it started
            Err(e) => {
                let message = Some(e.to_string());
                let ended = self.blocking(move |registry| {
                    registry.end(&id, &live, Status::Failed, message);
                    Ok(())
                });
                return ended.await.unwrap_or_default();
            }
        };
        let cancelled = || live.is_cancelled();
        let documents = &self.fleet.documents;
        if self.retry("storing the campaign document", cancelled, || documents.put(&id, spec.clone())).await.is_none() {
            return;
        }
        let subject = work_subject(&id);
        if purge
            && self
                .retry("purging old batches", cancelled, || self.fleet.work.purge().filter(&subject).into_future())
                .await
                .is_none()
        {
            return;
        }
        let js = &self.fleet.connection.jetstream;
        let dispatch = uuid::Uuid::new_v4().simple().to_string();
        for chunk in indices.chunks(self.batch) {
            // The message id lets the server drop a batch that a retry publishes twice.
            let message = || {
                PublishMessage::build()
                    .payload(to_cbor(&Batch { indices: chunk.to_vec() }))
                    .message_id(format!("{dispatch}.{}", chunk[0]))
            };
            let publish =
                || async { js.send_publish(subject.clone(), message()).await?.await.map_err(async_nats::Error::from) };
            if self.retry("publishing a batch", cancelled, publish).await.is_none() {
                return;
            }
        }
        let marked = {
            let id = id.clone();
            self.blocking(move |registry| registry.store.set_dispatched(&id, true)).await
        };
        if let Err(e) = marked {
            tracing::error!(campaign = id, error = %e, "recording the campaign dispatched");
        }
        tracing::info!(campaign = id, cases = indices.len(), batch = self.batch, "campaign dispatched to the fleet");
    }

    /// Tells the workers that campaign `id` is cancelled, purges its batches, removes its document.
    async fn withdraw(self: Arc<Self>, id: String) {
        let client = &self.fleet.connection.client;
        let never = || false;
        self.retry("announcing the cancel", never, || client.publish(cancel_subject(&id), bytes::Bytes::new())).await;
        let subject = work_subject(&id);
        self.retry("purging the batches of a cancelled campaign", never, || {
            self.fleet.work.purge().filter(&subject).into_future()
        })
        .await;
        self.retry("removing the document of a stopped campaign", never, || self.fleet.documents.delete(&id)).await;
    }

    /// Ends campaign `id`, whose every case is stored, and removes its document. Writes the
    /// store: call it off the runtime.
    fn complete(self: &Arc<Self>, id: &str, live: &Arc<LiveCampaign>) {
        self.registry.end(id, live, Status::Completed, None);
        let documents = self.fleet.documents.clone();
        let id = id.to_owned();
        self.runtime.spawn(async move {
            if let Err(e) = documents.delete(&id).await {
                tracing::warn!(campaign = id, error = %e, "removing the document of a completed campaign");
            }
        });
    }

    /// Stores `cases` of the live campaign `id` and completes it when they were its last
    /// (both on the blocking pool: the store is written).
    async fn record_cases(
        self: &Arc<Self>,
        id: String,
        live: Arc<LiveCampaign>,
        cases: Vec<CaseOutcome>,
    ) -> Result<(), StoreError> {
        let coordinator = self.clone();
        self.blocking(move |registry| {
            let mut done = registry.record_cases(&id, &live, &cases)?;
            if registry.store.replicas().is_some() {
                // The other replicas store cases of it too: the count is the store's.
                done = done.max(registry.store.get(&id)?.summary.progress.done);
                live.progress.send_if_modified(|s| std::mem::replace(&mut s.progress.done, done) != done);
            }
            if done == live.progress.borrow().progress.total
                && registry.running(&id).is_some_and(|l| Arc::ptr_eq(&l, &live))
            {
                coordinator.complete(&id, &live);
            }
            Ok(())
        })
        .await
    }

    /// The live campaign `id`, or, on a store that replicas share, the stored one as live
    /// here when it is queued or running (another replica created or took it).
    async fn live_or_stored(self: &Arc<Self>, id: &str) -> Option<Arc<LiveCampaign>> {
        if let Some(live) = self.registry.running(id) {
            return Some(live);
        }
        self.registry.store.replicas()?;
        let id = id.to_owned();
        let adopted = self.blocking(move |registry| {
            let record = registry.store.get(&id)?;
            if record.summary.status.is_final() {
                return Ok(None);
            }
            tracing::info!(campaign = id, "ingesting the results of a campaign another replica created");
            Ok(registry.adopt(record, UNLIMITED).ok())
        });
        adopted.await.ok().flatten()
    }

    /// With replicas: every second, the live campaigns here take the progress the others
    /// stored, and those another replica ended are forgotten here with their final summary.
    async fn follow_the_store(self: Arc<Self>) {
        let mut stop = self.stop.subscribe();
        let mut every = tokio::time::interval(Duration::from_secs(1));
        loop {
            tokio::select! {
                _ = stop.changed() => return,
                _ = every.tick() => {}
            }
            let followed = self.blocking(|registry| {
                let live: Vec<_> = registry.live().iter().map(|(id, l)| (id.clone(), l.clone())).collect();
                for (id, live) in live {
                    let stored = registry.store.get(&id)?.summary;
                    if stored.status.is_final() {
                        registry.settle(&live, stored);
                    } else {
                        let done = stored.progress.done;
                        live.progress.send_if_modified(|s| {
                            done > s.progress.done && std::mem::replace(&mut s.progress.done, done) != done
                        });
                    }
                }
                Ok(())
            });
            if let Err(e) = followed.await {
                tracing::debug!(error = %e, "following the store");
            }
        }
    }

    /// Pulls the finished cases, stores those of live campaigns in chunks, then acknowledges
    /// them: a case is acknowledged only once stored, so none is lost, and one delivered
    /// twice is stored once.
    async fn ingest(self: Arc<Self>) {
        let mut stop = self.stop.subscribe();
        while !self.stopped() {
            let stream = self
                .fleet
                .ingest
                .stream()
                .max_messages_per_batch(INGEST_CHUNK)
                .heartbeat(Duration::from_secs(2))
                .expires(Duration::from_secs(10));
            let messages = match stream.messages().await {
                Ok(messages) => messages,
                Err(e) => {
                    tracing::warn!(error = %e, "pulling results; retrying");
                    tokio::time::sleep(RETRY).await;
                    continue;
                }
            };
            let mut chunks = messages.ready_chunks(INGEST_CHUNK);
            loop {
                let chunk = tokio::select! {
                    _ = stop.changed() => return,
                    chunk = chunks.next() => chunk,
                };
                let Some(chunk) = chunk else { break };
                let (messages, errors): (Vec<_>, Vec<_>) = chunk.into_iter().partition(Result::is_ok);
                let messages: Vec<_> = messages.into_iter().flatten().collect();
                self.ingest_chunk(&messages).await;
                if let Some(Err(e)) = errors.into_iter().next() {
                    tracing::warn!(error = %e, "pulling results; pulling again");
                    break;
                }
            }
        }
    }

    async fn ingest_chunk(self: &Arc<Self>, messages: &[async_nats::jetstream::Message]) {
        let mut by_campaign: std::collections::BTreeMap<&str, Vec<CaseOutcome>> = Default::default();
        for message in messages {
            let Some(id) = campaign_of(&message.subject) else { continue };
            match from_cbor::<CaseOutcome>(&message.payload) {
                Ok(case) => by_campaign.entry(id).or_default().push(case),
                Err(e) => tracing::warn!(campaign = id, error = %e, "dropping an undecodable result"),
            }
        }
        for (id, cases) in by_campaign {
            // Results of a campaign that is not live (cancelled, removed) are dropped.
            let Some(live) = self.live_or_stored(id).await else { continue };
            let total = live.progress.borrow().progress.total;
            let cases: Vec<CaseOutcome> = cases.into_iter().filter(|c| c.index < total).collect();
            if let Err(e) = self.record_cases(id.to_owned(), live, cases).await {
                // Not acknowledged: the server redelivers them after the ack wait.
                tracing::error!(campaign = id, error = %e, "storing results");
                return;
            }
        }
        for message in messages {
            if let Err(e) = message.ack().await {
                tracing::warn!(error = %e, "acknowledging a result (it will be delivered again and stored once)");
            }
        }
    }

    /// Marks the cases of every batch that reached the consumer's `max_deliver` `failed`
    /// with the reason its last worker reported, and removes the batch from the work queue.
    async fn watch_failures(self: Arc<Self>) {
        let client = &self.fleet.connection.client;
        let Some(mut advisories) = self
            .retry(
                "subscribing to the max-deliveries advisories",
                || false,
                || client.subscribe(max_deliveries_advisory()),
            )
            .await
        else {
            return;
        };
        let Some(mut reports) = self
            .retry("subscribing to the workers' failure reports", || false, || client.subscribe(failure_subject("*")))
            .await
        else {
            return;
        };
        // The last reason reported for each batch still being delivered again, by sequence.
        let mut reasons = std::collections::BTreeMap::<u64, String>::new();
        let mut stop = self.stop.subscribe();
        loop {
            // Reports first: a worker reports before it has the batch delivered again, so
            // the report of a batch's last delivery is in hand before the server's advisory.
            tokio::select! {
                biased;
                _ = stop.changed() => return,
                Some(report) = reports.next() => match from_cbor::<Failure>(&report.payload) {
                    Ok(Failure { stream_seq, why }) => {
                        reasons.insert(stream_seq, why);
                        while reasons.len() > MAX_REASONS {
                            reasons.pop_first();
                        }
                    }
                    Err(e) => tracing::warn!(error = %e, "undecodable failure report"),
                },
                advisory = advisories.next() => {
                    let Some(advisory) = advisory else { return };
                    match serde_json::from_slice::<MaxDeliveries>(&advisory.payload) {
                        Ok(advisory) => {
                            let reason = reasons.remove(&advisory.stream_seq);
                            self.fail_batch(advisory, reason).await
                        }
                        Err(e) => tracing::warn!(error = %e, "undecodable max-deliveries advisory"),
                    }
                }
            }
        }
    }

    /// Marks the cases of the batch at `stream_seq` `failed`, with the last `reason` a
    /// worker reported for it (none when its workers crashed or ran out of time).
    async fn fail_batch(
        self: &Arc<Self>,
        MaxDeliveries { stream_seq, deliveries }: MaxDeliveries,
        reason: Option<String>,
    ) {
        let work = &self.fleet.work;
        let Some(message) = self.retry("reading a failed batch", || false, || work.get_raw_message(stream_seq)).await
        else {
            return;
        };
        let batch = from_cbor::<Batch>(&message.payload);
        if let (Some(id), Ok(batch)) = (campaign_of(&message.subject), batch) {
            if let Some(live) = self.registry.running(id) {
                let why = match reason {
                    Some(reason) => format!("its batch was delivered {deliveries} times without being acknowledged; the last worker to run it reported: {reason}"),
                    None => format!("its batch was delivered {deliveries} times without being acknowledged (a worker crashed or ran out of time on it)"),
                };
                tracing::warn!(campaign = id, cases = ?batch.indices, "{why}; marking the cases failed");
                let total = live.plan.len();
                let failed = batch
                    .indices
                    .iter()
                    .filter(|&&i| i < total)
                    .map(|&i| CaseOutcome::unrun(&live.plan, i, CaseStatus::Failed, why.clone()))
                    .collect();
                if let Err(e) = self.record_cases(id.to_owned(), live, failed).await {
                    tracing::error!(campaign = id, error = %e, "storing failed cases");
                }
            }
        }
        self.retry("removing a failed batch", || false, || work.delete_message(stream_seq)).await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_advisory_names_the_batch() {
        let advisory: MaxDeliveries = serde_json::from_str(
            r#"{"type":"io.nats.jetstream.advisory.v1.max_deliver","id":"x","timestamp":"2026-01-01T00:00:00Z","stream":"FTC_WORK","consumer":"workers","stream_seq":42,"deliveries":3}"#,
        )
        .unwrap();
        assert_eq!((advisory.stream_seq, advisory.deliveries), (42, 3));
    }
}
