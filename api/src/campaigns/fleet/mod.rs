//! The worker fleet on NATS JetStream: the names the service and the workers share, the
//! connection with its credentials, and the wire format.
//!
//! - the campaign documents: KV bucket [`DOCUMENTS`], key = campaign id, value = the
//!   campaign document as CBOR (written once per campaign, deleted when it stops);
//! - the work: stream [`WORK`] (work-queue retention, file storage), one message per batch of
//!   case indices on `ftc.work.<campaign>`, pulled by the durable consumer [`WORKERS`];
//! - the results: stream [`RESULTS`], one message per finished case on
//!   `ftc.results.<campaign>` (the case's row as CBOR), pulled by the service's durable
//!   consumer [`INGEST`] and stored idempotently by (campaign, index);
//! - cancel: `ftc.cancel.<campaign>` (plain NATS, to every worker);
//! - a batch a worker could not run: `ftc.failures.<campaign>` (plain NATS, a [`Failure`]
//!   with the worker's reason, before it has the batch delivered again);
//! - a batch delivered `max_deliver` times without an ack: the server's advisory
//!   [`max_deliveries_advisory`], on which the service marks the batch's cases `failed`
//!   with the last reason a worker reported for it.

mod fleet_executor;
mod worker;

use std::time::Duration;

use async_nats::jetstream::{self, consumer, kv, stream};
use serde::{Deserialize, Serialize};

pub use fleet_executor::FleetExecutor;
pub use worker::{run_worker, WorkerArgs};

/// The KV bucket of the campaign documents.
pub const DOCUMENTS: &str = "ftc-campaigns";
/// The work-queue stream of batches of case indices.
pub const WORK: &str = "FTC_WORK";
/// The durable consumer of [`WORK`] that every worker pulls from.
pub const WORKERS: &str = "workers";
/// The stream of finished cases.
pub const RESULTS: &str = "FTC_RESULTS";
/// The service's durable consumer of [`RESULTS`].
pub const INGEST: &str = "ingest";

/// Subject of the batches of campaign `id`.
pub fn work_subject(id: &str) -> String {
    format!("ftc.work.{id}")
}

/// Subject of the finished cases of campaign `id`.
pub fn result_subject(id: &str) -> String {
    format!("ftc.results.{id}")
}

/// Subject on which the workers hear that campaign `id` is cancelled.
pub fn cancel_subject(id: &str) -> String {
    format!("ftc.cancel.{id}")
}

/// Subject on which the workers report a batch of campaign `id` they could not run.
pub fn failure_subject(id: &str) -> String {
    format!("ftc.failures.{id}")
}

/// The campaign id of a `ftc.<kind>.<id>` subject.
pub fn campaign_of(subject: &str) -> Option<&str> {
    subject.splitn(3, '.').nth(2).filter(|id| !id.is_empty())
}

/// The advisory the server sends when a batch reached the consumer's `max_deliver`.
pub fn max_deliveries_advisory() -> String {
    format!("$JS.EVENT.ADVISORY.CONSUMER.MAX_DELIVERIES.{WORK}.{WORKERS}")
}

/// The plan limits of a fleet's campaign: the service checked its own limits already.
pub const UNLIMITED: ftc::campaign::PlanLimits =
    ftc::campaign::PlanLimits { cases: usize::MAX, total_steps: f64::INFINITY };

/// A worker's report of a batch it could not run (a case panicked, the campaign document
/// could not be read, a result could not be stored).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// The batch's sequence number in [`WORK`].
    pub stream_seq: u64,
    pub why: String,
}

/// One message of [`WORK`]: the case indices of a batch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Batch {
    pub indices: Vec<usize>,
}

/// `value` as CBOR.
pub fn to_cbor(value: &impl Serialize) -> bytes::Bytes {
    crate::cbor::encode(value).expect("CBOR encodes into memory").into()
}

/// The value of the CBOR `bytes`.
pub fn from_cbor<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    crate::cbor::decode(bytes).map_err(|e| e.to_string())
}

/// How the fleet redelivers: the consumer [`WORKERS`]'s settings (set by the service).
#[derive(Debug, Clone, Copy)]
pub struct Delivery {
    /// Time a worker has to acknowledge a batch (or send a progress ack) before it is redelivered.
    pub ack_wait: Duration,
    /// Deliveries of a batch before its cases are marked `failed`.
    pub max_deliver: i64,
}

/// Credentials for the NATS server, from the environment (never from the command line):
/// `FTC_NATS_TOKEN` or `FTC_NATS_USER` with `FTC_NATS_PASSWORD`; each value may instead
/// come from a file named by the same variable with `_FILE` appended (a mounted secret).
#[derive(Clone, Default)]
pub enum Credentials {
    #[default]
    None,
    Token(String),
    UserPassword(String, String),
}

impl std::fmt::Debug for Credentials {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::None => "no credentials",
            Self::Token(_) => "token (hidden)",
            Self::UserPassword(..) => "user and password (hidden)",
        })
    }
}

/// The value of variable `name`, or of the file that `name_FILE` names (trailing newline trimmed).
fn secret(name: &str, env: &impl Fn(&str) -> Option<String>) -> Result<Option<String>, String> {
    if let Some(value) = env(name) {
        return Ok(Some(value));
    }
    let Some(path) = env(&format!("{name}_FILE")) else { return Ok(None) };
    let text = std::fs::read_to_string(&path).map_err(|e| format!("reading {name}_FILE ({path}): {e}"))?;
    Ok(Some(text.trim_end_matches(['\n', '\r']).to_owned()))
}

impl Credentials {
    /// The credentials the environment gives.
    pub fn from_env() -> Result<Self, String> {
        Self::from_lookup(|name| std::env::var(name).ok().filter(|v| !v.is_empty()))
    }

    fn from_lookup(env: impl Fn(&str) -> Option<String>) -> Result<Self, String> {
        let token = secret("FTC_NATS_TOKEN", &env)?;
        let user = secret("FTC_NATS_USER", &env)?;
        let password = secret("FTC_NATS_PASSWORD", &env)?;
        match (token, user, password) {
            (Some(_), Some(_), _) => Err("set either FTC_NATS_TOKEN or FTC_NATS_USER, not both".to_owned()),
            (Some(token), None, None) => Ok(Self::Token(token)),
            (None, Some(user), Some(password)) => Ok(Self::UserPassword(user, password)),
            (None, Some(_), None) => {
                Err("FTC_NATS_USER needs FTC_NATS_PASSWORD (or FTC_NATS_PASSWORD_FILE)".to_owned())
            }
            (_, None, Some(_)) => Err("FTC_NATS_PASSWORD needs FTC_NATS_USER".to_owned()),
            (None, None, None) => Ok(Self::None),
        }
    }
}

/// A connection to the fleet's NATS server.
#[derive(Debug, Clone)]
pub struct Connection {
    pub client: async_nats::Client,
    pub jetstream: jetstream::Context,
    /// Where the server is (without credentials), for the messages.
    pub url: String,
}

/// Connects to the NATS server at `url` as `name`, with the credentials of the environment.
/// Fails at once (no retry) when the server is unreachable or refuses the credentials;
/// once connected, the client reconnects on its own.
pub async fn connect(url: &str, name: &str) -> std::io::Result<Connection> {
    let fail = |detail: String| std::io::Error::other(format!("cannot connect to NATS at {url}: {detail}"));
    if url.split("://").last().is_some_and(|rest| rest.split('/').next().is_some_and(|host| host.contains('@'))) {
        return Err(std::io::Error::other(
            "the NATS URL holds credentials; pass them in FTC_NATS_USER/FTC_NATS_PASSWORD or FTC_NATS_TOKEN (or their _FILE forms), never on the command line",
        ));
    }
    let mut options = async_nats::ConnectOptions::new()
        .name(name)
        .connection_timeout(Duration::from_secs(5))
        .max_reconnects(None)
        .event_callback(|event| async move { tracing::info!(%event, "NATS connection") });
    options = match Credentials::from_env().map_err(fail)? {
        Credentials::None => options,
        Credentials::Token(token) => options.token(token),
        Credentials::UserPassword(user, password) => options.user_and_password(user, password),
    };
    let client = options.connect(url).await.map_err(|e| fail(e.to_string()))?;
    let jetstream = jetstream::new(client.clone());
    Ok(Connection { client, jetstream, url: url.to_owned() })
}

/// The stream `name` with `subjects`, work-queue retention and file storage.
fn work_queue(name: &str, subjects: &str) -> stream::Config {
    stream::Config {
        name: name.to_owned(),
        subjects: vec![subjects.to_owned()],
        retention: stream::RetentionPolicy::WorkQueue,
        storage: stream::StorageType::File,
        duplicate_window: Duration::from_secs(120),
        ..Default::default()
    }
}

/// What the service creates on the server (idempotently): the documents bucket, the two
/// streams and their consumers.
#[derive(Debug, Clone)]
pub struct Fleet {
    pub connection: Connection,
    pub documents: kv::Store,
    pub work: stream::Stream,
    pub ingest: consumer::PullConsumer,
}

fn setup_error(what: &str, e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(format!(
        "setting up {what} on the NATS server: {e} (the fleet needs JetStream: start nats-server with -js)"
    ))
}

impl Connection {
    /// The documents bucket, created when missing.
    pub async fn documents(&self, create: bool) -> std::io::Result<kv::Store> {
        if create {
            // The bucket's stream as `create_key_value` makes it; made here because that call
            // reads account fields that nats-server 2.9 does not send.
            let bucket = stream::Config {
                name: format!("KV_{DOCUMENTS}"),
                subjects: vec![format!("$KV.{DOCUMENTS}.>")],
                max_messages_per_subject: 1,
                storage: stream::StorageType::File,
                allow_rollup: true,
                deny_delete: true,
                allow_direct: true,
                discard: stream::DiscardPolicy::New,
                num_replicas: 1,
                ..Default::default()
            };
            self.jetstream.get_or_create_stream(bucket).await.map_err(|e| setup_error(DOCUMENTS, e))?;
        }
        self.jetstream.get_key_value(DOCUMENTS).await.map_err(|e| setup_error(DOCUMENTS, e))
    }

    /// Creates (or checks) everything the fleet needs, with the redelivery settings `delivery`.
    pub async fn set_up(self, delivery: Delivery) -> std::io::Result<Fleet> {
        let documents = self.documents(true).await?;
        let work = self
            .jetstream
            .get_or_create_stream(work_queue(WORK, "ftc.work.*"))
            .await
            .map_err(|e| setup_error(WORK, e))?;
        let workers = consumer::pull::Config {
            durable_name: Some(WORKERS.to_owned()),
            ack_policy: consumer::AckPolicy::Explicit,
            ack_wait: delivery.ack_wait,
            max_deliver: delivery.max_deliver,
            max_ack_pending: 10_000,
            ..Default::default()
        };
        match work.get_consumer::<consumer::pull::Config>(WORKERS).await {
            Ok(existing)
                if existing.cached_info().config.ack_wait == delivery.ack_wait
                    && existing.cached_info().config.max_deliver == delivery.max_deliver => {}
            Ok(_) => {
                // Other redelivery settings: the batches stay in the stream for the new consumer.
                work.delete_consumer(WORKERS).await.map_err(|e| setup_error(WORKERS, e))?;
                work.create_consumer(workers).await.map_err(|e| setup_error(WORKERS, e))?;
            }
            Err(_) => {
                work.create_consumer(workers).await.map_err(|e| setup_error(WORKERS, e))?;
            }
        }
        let results = self
            .jetstream
            .get_or_create_stream(work_queue(RESULTS, "ftc.results.*"))
            .await
            .map_err(|e| setup_error(RESULTS, e))?;
        let ingest = consumer::pull::Config {
            durable_name: Some(INGEST.to_owned()),
            ack_policy: consumer::AckPolicy::Explicit,
            // Results a stopped service had pulled but not stored come back after this.
            ack_wait: Duration::from_secs(10),
            max_ack_pending: 100_000,
            ..Default::default()
        };
        let ingest = results.get_or_create_consumer(INGEST, ingest).await.map_err(|e| setup_error(INGEST, e))?;
        Ok(Fleet { connection: self, documents, work, ingest })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn credentials_come_from_variables_or_files() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("password");
        std::fs::write(&file, "s3cret\n").unwrap();
        let path = file.to_str().unwrap().to_owned();
        let env = |pairs: &[(&str, &str)]| {
            let pairs: Vec<(String, String)> = pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
            Credentials::from_lookup(move |name| pairs.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone()))
        };
        assert!(matches!(env(&[]), Ok(Credentials::None)));
        assert!(matches!(env(&[("FTC_NATS_TOKEN", "t")]), Ok(Credentials::Token(t)) if t == "t"));
        let from_file = env(&[("FTC_NATS_USER", "ftc"), ("FTC_NATS_PASSWORD_FILE", &path)]);
        assert!(matches!(from_file, Ok(Credentials::UserPassword(u, p)) if u == "ftc" && p == "s3cret"));
        assert!(env(&[("FTC_NATS_USER", "ftc")]).unwrap_err().contains("FTC_NATS_PASSWORD"));
        assert!(env(&[("FTC_NATS_TOKEN", "t"), ("FTC_NATS_USER", "u")]).is_err());
        assert!(env(&[("FTC_NATS_TOKEN_FILE", "/nonexistent/token")]).unwrap_err().contains("FTC_NATS_TOKEN_FILE"));
        assert_eq!(format!("{:?}", env(&[("FTC_NATS_TOKEN", "t")]).unwrap()), "token (hidden)");
    }

    #[test]
    fn subjects_name_the_campaign() {
        assert_eq!(campaign_of(&work_subject("abc")), Some("abc"));
        assert_eq!(campaign_of(&result_subject("abc")), Some("abc"));
        assert_eq!(campaign_of("ftc.work."), None);
        let batch = Batch { indices: vec![3, 4, 5] };
        assert_eq!(from_cbor::<Batch>(&to_cbor(&batch)).unwrap(), batch);
    }
}
