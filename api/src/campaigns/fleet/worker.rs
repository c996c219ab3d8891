//! `ftc-api worker`: a process of the fleet. It pulls batches of case indices from the
//! work queue, runs each case with the engine of a single run (`ftc::campaign::run_case`)
//! on its own threads, publishes each finished case to the results stream, and
//! acknowledges the batch once every result is stored by the server (sending progress
//! acks while a long batch runs). A cancelled campaign's cases stop before the next case.

use std::collections::HashMap;
use std::future::Future;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use async_nats::jetstream::consumer::PullConsumer;
use async_nats::jetstream::context::PublishAckFuture;
use async_nats::jetstream::{kv, AckKind, Message};
use futures_util::StreamExt;

use ftc::campaign::{run_case, CampaignPlan, CampaignSpec};

use super::{
    campaign_of, cancel_subject, connect, failure_subject, from_cbor, result_subject, to_cbor, Batch, Connection,
    Failure, UNLIMITED, WORK, WORKERS,
};
use crate::campaigns::local_executor::panic_message;
use crate::sync::lock;

/// The settings of `ftc-api worker`.
#[derive(Debug, Clone, clap::Args)]
pub struct WorkerArgs {
    /// The fleet's NATS server (credentials from FTC_NATS_USER/FTC_NATS_PASSWORD or FTC_NATS_TOKEN, or their _FILE forms).
    #[arg(long, env = "FTC_NATS")]
    pub nats: String,
    /// Batches (and so cases) run at once (default: the number of cores).
    #[arg(long, env = "FTC_WORKER_THREADS")]
    pub threads: Option<usize>,
}

/// Pause between two tries while the server (or the service's set-up) is not there.
const RETRY: Duration = Duration::from_millis(500);
/// How long a pull request waits for a batch.
const PULL: Duration = Duration::from_secs(1);

/// What the worker's batch loops share.
struct Worker {
    connection: Connection,
    documents: kv::Store,
    consumer: PullConsumer,
    /// Ack wait of the consumer: a running batch sends a progress ack three times per period.
    ack_wait: Duration,
    /// The plans of the campaigns seen, by id.
    plans: Mutex<HashMap<String, Arc<CampaignPlan>>>,
    /// The cancel flag of each campaign with a batch running, by id.
    cancels: Mutex<HashMap<String, Arc<AtomicBool>>>,
}

/// How a batch ended.
enum Outcome {
    /// Every case ran and its result is published (settling waits until the server stored it).
    Done,
    /// The campaign was cancelled or removed: nothing more to do for it.
    Dropped,
    /// A case panicked, or a result could not be published: the batch is delivered again.
    Failed(String),
}

/// Connects to `args.nats` and runs batches until `shutdown` completes; then finishes the
/// batches running and returns. Fails at once when the server is unreachable or refuses
/// the credentials.
pub async fn run_worker(args: WorkerArgs, shutdown: impl Future<Output = ()> + Send) -> std::io::Result<()> {
    let threads = args.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let mut shutdown = std::pin::pin!(shutdown);
    let connection = connect(&args.nats, "ftc-api worker").await?;
    let (documents, consumer) = tokio::select! {
        found = wait_for_the_service(&connection) => found?,
        () = &mut shutdown => {
            tracing::info!("stopped before the service's work queue was there");
            return Ok(());
        }
    };
    let ack_wait = consumer.cached_info().config.ack_wait;
    let worker = Arc::new(Worker {
        connection,
        documents,
        consumer,
        ack_wait,
        plans: Mutex::default(),
        cancels: Mutex::default(),
    });
    tracing::info!(nats = worker.connection.url, threads, ack_wait = ?ack_wait, "worker pulling batches");
    println!("worker ready");
    let stopping = Arc::new(AtomicBool::new(false));
    let cancels = tokio::spawn(worker.clone().hear_cancels());
    let loops: Vec<_> = (0..threads).map(|_| tokio::spawn(worker.clone().pull(stopping.clone()))).collect();
    shutdown.await;
    tracing::info!("stopping after the batches running");
    stopping.store(true, Ordering::SeqCst);
    // Within one ack wait whatever the server does (it may be gone): a batch not
    // acknowledged by then is delivered again by the server, to another worker.
    let aborts: Vec<_> = loops.iter().map(tokio::task::JoinHandle::abort_handle).collect();
    if tokio::time::timeout(ack_wait, futures_util::future::join_all(loops)).await.is_err() {
        tracing::warn!(
            ?ack_wait,
            "the batches running did not end within the ack wait; the server delivers them again"
        );
        aborts.iter().for_each(tokio::task::AbortHandle::abort);
    }
    cancels.abort();
    if tokio::time::timeout(RETRY, worker.connection.client.flush()).await.is_err() {
        tracing::warn!("the NATS server did not take the last messages; their batches are delivered again");
    }
    Ok(())
}

/// The documents bucket and the work consumer, once the service has created them.
async fn wait_for_the_service(connection: &Connection) -> std::io::Result<(kv::Store, PullConsumer)> {
    let mut warned = false;
    loop {
        let found = async {
            let documents = connection.documents(false).await?;
            let work = connection.jetstream.get_stream(WORK).await.map_err(std::io::Error::other)?;
            let consumer: PullConsumer = work.get_consumer(WORKERS).await.map_err(std::io::Error::other)?;
            Ok::<_, std::io::Error>((documents, consumer))
        };
        match found.await {
            Ok(found) => return Ok(found),
            Err(e) if !warned => {
                tracing::warn!(error = %e, "the work queue is not there yet; waiting for `ftc-api --nats` to create it");
                warned = true;
            }
            Err(_) => {}
        }
        tokio::time::sleep(RETRY).await;
    }
}

impl Worker {
    /// Raises the cancel flag of each campaign the service cancels.
    async fn hear_cancels(self: Arc<Self>) {
        let Ok(mut cancels) = self.connection.client.subscribe(cancel_subject("*")).await else {
            tracing::error!("cannot subscribe to the cancels");
            return;
        };
        while let Some(message) = cancels.next().await {
            let Some(id) = campaign_of(&message.subject) else { continue };
            tracing::info!(campaign = id, "campaign cancelled");
            lock(&self.plans).remove(id);
            if let Some(flag) = lock(&self.cancels).remove(id) {
                flag.store(true, Ordering::SeqCst);
            }
        }
    }

    /// One batch loop: pull a batch, run it, acknowledge it, until `stopping`. A batch is
    /// settled (its results confirmed stored, then the batch acknowledged) while the loop
    /// pulls and runs the next one, so that the round trips to the server do not hold the
    /// core idle between two batches; at most one batch per loop is settling.
    async fn pull(self: Arc<Self>, stopping: Arc<AtomicBool>) {
        let mut settling: Option<tokio::task::JoinHandle<()>> = None;
        while !stopping.load(Ordering::SeqCst) {
            // Bounded: while the server is away a pull request gets no answer at all.
            let next = tokio::time::timeout(PULL + RETRY, async {
                let mut batch = self.consumer.fetch().max_messages(1).expires(PULL).messages().await?;
                batch.next().await.transpose()
            });
            match next.await {
                Ok(Ok(Some(message))) => {
                    let ran = self.handle(message).await;
                    if let Some(previous) = settling.take() {
                        let _ = previous.await;
                    }
                    settling = Some(tokio::spawn(ran.settle()));
                }
                Ok(Ok(None)) => tokio::time::sleep(Duration::from_millis(100)).await, // the queue is empty
                Ok(Err(e)) => {
                    tracing::debug!(error = %e, "pulling a batch");
                    tokio::time::sleep(RETRY).await;
                }
                Err(_) => tracing::debug!("no answer to a pull request"),
            }
        }
        if let Some(last) = settling {
            let _ = last.await;
        }
    }

    /// The plan of campaign `id`: cached, or from its document; `None` once the campaign is gone.
    async fn plan(&self, id: &str) -> Result<Option<Arc<CampaignPlan>>, String> {
        if let Some(plan) = lock(&self.plans).get(id) {
            return Ok(Some(plan.clone()));
        }
        let Some(document) = self.documents.get(id).await.map_err(|e| format!("reading the campaign document: {e}"))?
        else {
            return Ok(None);
        };
        let spec: CampaignSpec = from_cbor(&document).map_err(|e| format!("decoding the campaign document: {e}"))?;
        let plan = Arc::new(
            CampaignPlan::within(&spec, UNLIMITED).map_err(|e| format!("the campaign document is invalid: {e}"))?,
        );
        lock(&self.plans).insert(id.to_owned(), plan.clone());
        Ok(Some(plan))
    }

    /// Runs the batch of `message`, publishing each case's result as it finishes.
    async fn handle(self: &Arc<Self>, message: Message) -> FinishedBatch {
        let Some(id) = campaign_of(&message.subject).map(str::to_owned) else {
            return FinishedBatch {
                message,
                id: String::new(),
                outcome: Outcome::Dropped,
                stored: Vec::new(),
                client: self.connection.client.clone(),
            };
        };
        let (outcome, stored) = tokio::select! {
            ran = self.run_batch(&id, &message) => ran,
            () = self.progress_acks(&message) => unreachable!("progress acks never end"),
        };
        FinishedBatch { message, id, outcome, stored, client: self.connection.client.clone() }
    }

    /// Tells the server, three times per ack wait, that the batch is still running.
    async fn progress_acks(&self, message: &Message) {
        let period = (self.ack_wait / 3).max(Duration::from_millis(100));
        loop {
            tokio::time::sleep(period).await;
            message.ack_with(AckKind::Progress).await.ok();
        }
    }

    /// Runs the cases of the batch in `message` and publishes their results; how it ended,
    /// and the server's confirmations still to come.
    async fn run_batch(self: &Arc<Self>, id: &str, message: &Message) -> (Outcome, Vec<PublishAckFuture>) {
        let plan = match self.plan(id).await {
            Ok(Some(plan)) => plan,
            Ok(None) => return (Outcome::Dropped, Vec::new()),
            Err(why) => return (Outcome::Failed(why), Vec::new()),
        };
        let batch: Batch = match from_cbor(&message.payload) {
            Ok(batch) => batch,
            Err(e) => return (Outcome::Failed(format!("decoding a batch: {e}")), Vec::new()),
        };
        let cancel = lock(&self.cancels).entry(id.to_owned()).or_default().clone();
        let (results, mut finished) = tokio::sync::mpsc::unbounded_channel();
        let cases = {
            let (plan, cancel) = (plan.clone(), cancel.clone());
            tokio::task::spawn_blocking(move || {
                for index in batch.indices.into_iter().filter(|&i| i < plan.len()) {
                    if cancel.load(Ordering::SeqCst) {
                        return Ok(false);
                    }
                    let case = catch_unwind(AssertUnwindSafe(|| run_case(&plan, index)))
                        .map_err(|p| format!("case {index}: {}", panic_message(p.as_ref())))?;
                    if results.send(case).is_err() {
                        return Ok(false);
                    }
                }
                Ok(true)
            })
        };
        let subject = result_subject(id);
        let mut stored = Vec::new();
        while let Some(case) = finished.recv().await {
            match self.connection.jetstream.publish(subject.clone(), to_cbor(&case)).await {
                Ok(ack) => stored.push(ack),
                Err(e) => return (Outcome::Failed(format!("publishing case {}: {e}", case.index)), stored),
            }
        }
        let outcome = match cases.await.unwrap_or_else(|e| Err(e.to_string())) {
            Ok(true) => Outcome::Done,
            Ok(false) => Outcome::Dropped,
            Err(why) => Outcome::Failed(why),
        };
        (outcome, stored)
    }
}

/// A batch that ran: how it ended and the server's confirmations of its published results.
struct FinishedBatch {
    message: Message,
    id: String,
    outcome: Outcome,
    stored: Vec<PublishAckFuture>,
    /// For the report of a failed batch.
    client: async_nats::Client,
}

impl FinishedBatch {
    /// Acknowledges the batch once the server confirms every result stored (a result it
    /// did not store sends the batch round again), terminates a dropped one, and has a
    /// failed one delivered again after reporting why to the service.
    async fn settle(self) {
        let FinishedBatch { message, id, mut outcome, stored, client } = self;
        for ack in stored {
            if let Err(e) = ack.await {
                if matches!(outcome, Outcome::Done) {
                    outcome = Outcome::Failed(format!("storing a result on the server: {e}"));
                }
            }
        }
        let acked = match outcome {
            Outcome::Done => message.double_ack().await,
            Outcome::Dropped => message.ack_with(AckKind::Term).await,
            Outcome::Failed(why) => {
                let (delivered, stream_seq) =
                    message.info().map_or((0, None), |i| (i.delivered, Some(i.stream_sequence)));
                tracing::error!(campaign = id, delivered, "{why}; the batch will be delivered again");
                if let Some(stream_seq) = stream_seq {
                    client.publish(failure_subject(&id), to_cbor(&Failure { stream_seq, why })).await.ok();
                }
                message.ack_with(AckKind::Nak(Some(Duration::from_secs(1)))).await
            }
        };
        if let Err(e) = acked {
            tracing::warn!(campaign = id, error = %e, "acknowledging a batch (it may run again; its cases are stored once)");
        }
    }
}
