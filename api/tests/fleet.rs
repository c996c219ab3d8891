//! Campaigns on a worker fleet: a real `nats-server -js` on a loopback port, `ftc-api worker`
//! processes, and the service with `--nats`. The same cases as the local executor, and every
//! failure the fleet must survive: a killed worker, a restarted or killed service, a restarted or
//! unreachable NATS server, cancel, batches that keep failing (with the workers' reason),
//! wrong credentials.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::fleet::{exits_within, ftc_api, listening, Nats, Service, Worker};
use common::{campaign, create, status_is, wait_for, Config, Server};
use serde_json::Value;

/// 200 cases of 10 s: two weights (the second drives dF/du singular, so most of its cases
/// diverge), a gain that makes half of them invalid, and a drawn fault onset.
const MIXED: &str = r#"{"scenario": {"duration": 10},
    "variations": [{"path": "/plant/W", "values": [14515.0, 142392.15]},
                   {"path": "/gains/zeta", "values": [50, -1]},
                   {"path": ["/faults/n/points/1/0", "/faults/n/points/2/0"], "uniform": [2, 8]}],
    "samples": 50, "seed": 11, "success": {"max_rms_error": {"chi": 0.002}}}"#;

/// `n` cases of `duration` s.
fn many(n: usize, duration: u32) -> String {
    format!(
        r#"{{"scenario": {{"duration": {duration}}}, "variations": [{{"path": "/gains/zeta", "uniform": [40, 60]}}], "samples": {n}, "seed": 5}}"#
    )
}

/// The settings of a service on the fleet of `nats`, storing in `dir`.
fn on_fleet(nats: &Nats, dir: &Path) -> Config {
    Config { nats: Some(nats.url()), data_dir: dir.to_owned(), nats_ack_wait: 2.0, nats_batch: 8, ..Config::default() }
}

/// Rows per case index of campaign `id` in the store of `dir`: (rows, distinct indices).
fn rows(dir: &Path, id: &str) -> (u64, u64) {
    let db = rusqlite::Connection::open(dir.join("campaigns.sqlite")).unwrap();
    let (n, distinct): (i64, i64) = db
        .query_row("SELECT COUNT(*), COUNT(DISTINCT idx) FROM cases WHERE campaign = ?1", [id], |row| {
            Ok((row.get(0)?, row.get(1)?))
        })
        .unwrap();
    (n as u64, distinct as u64)
}

fn done(body: &Value) -> u64 {
    body["progress"]["done"].as_u64().unwrap()
}

/// Every case of campaign `id` (all pages).
async fn all_cases(server: &Server, id: &str) -> Vec<Value> {
    let mut cases = Vec::new();
    loop {
        let page: Value =
            server.get(&format!("/v1/campaigns/{id}?offset={}&limit=1000", cases.len())).await.json().await.unwrap();
        let page = page["cases"].as_array().unwrap().clone();
        if page.is_empty() {
            return cases;
        }
        cases.extend(page);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_fleet_gives_the_cases_and_aggregates_of_the_local_executor_bit_for_bit() {
    let local = Server::default().await;
    let id = create(&local, MIXED).await;
    let expected = wait_for(&local, &id, status_is("completed")).await;
    local.shutdown().await;

    let nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(on_fleet(&nats, dir.path())).await;
    let health: Value = server.get("/v1/health").await.json().await.unwrap();
    assert_eq!(
        (&health["status"], &health["campaigns"]),
        (&Value::from("ok"), &serde_json::json!({"executor": "nats", "connected": true}))
    );
    let _workers = [Worker::start(&nats.url(), 1), Worker::start(&nats.url(), 1)];
    let id = create(&server, MIXED).await;
    let served = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(served["progress"], serde_json::json!({"done": 200, "total": 200}));
    let aggregates = &served["aggregates"];
    assert!(
        aggregates["invalid"] == 100
            && aggregates["diverged"].as_u64() > Some(10)
            && aggregates["completed"].as_u64() > Some(10),
        "{aggregates}"
    );
    // JSON numbers are the shortest text that reads back as the same double: equal text, equal bits.
    assert_eq!(served["cases"], expected["cases"]);
    assert_eq!(served["aggregates"], expected["aggregates"]);
    assert_eq!(rows(dir.path(), &id), (200, 200));
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_worker_killed_mid_campaign_loses_no_case_and_duplicates_none() {
    let nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(on_fleet(&nats, dir.path())).await;
    let (doomed, survivor) = (Worker::start(&nats.url(), 1), Worker::start(&nats.url(), 1));
    let spec = many(300, 30);
    let id = create(&server, &spec).await;
    wait_for(&server, &id, |body| done(body) >= 40).await;
    doomed.kill();
    let killed_at = done(&campaign(&server, &id).await);
    assert!(killed_at < 300, "the campaign finished before the kill");
    let completed = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(done(&completed), 300);
    assert_eq!(rows(dir.path(), &id), (300, 300), "every case once");
    assert_eq!(completed["aggregates"]["finished"], 300);
    let indices: Vec<u64> = all_cases(&server, &id).await.iter().map(|c| c["index"].as_u64().unwrap()).collect();
    assert_eq!(indices, (0..300).collect::<Vec<_>>());
    drop(survivor);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_restarted_service_resumes_ingesting_what_the_fleet_ran_meanwhile() {
    let nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(on_fleet(&nats, dir.path())).await;
    let _workers = [Worker::start(&nats.url(), 1), Worker::start(&nats.url(), 1)];
    let id = create(&server, &many(400, 30)).await;
    wait_for(&server, &id, |body| done(body) >= 30).await;
    server.shutdown().await;
    let (stored, _) = rows(dir.path(), &id);
    assert!(stored < 400, "the service stopped mid-campaign ({stored} cases stored)");

    // The workers go on meanwhile: their results wait in the results stream. The service
    // comes back once 60 of them are there, with most of the campaign still to run.
    let js = async_nats::jetstream::new(async_nats::connect(nats.url()).await.unwrap());
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let waiting = js.get_stream("FTC_RESULTS").await.unwrap().info().await.unwrap().state.messages;
        if waiting >= 60 {
            break;
        }
        assert!(Instant::now() < deadline, "the fleet ran {waiting} cases in 30 s without the service");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }

    let server = Server::start(on_fleet(&nats, dir.path())).await;
    let adopted = campaign(&server, &id).await;
    assert_eq!(adopted["status"], "running", "the fleet carries on; nothing is interrupted");
    assert!(done(&adopted) >= stored);
    let completed = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(done(&completed), 400);
    assert_eq!(rows(dir.path(), &id), (400, 400), "no case lost or stored twice");
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_service_killed_mid_campaign_loses_no_case_and_duplicates_none() {
    let nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let service = Service::start(&nats.url(), dir.path());
    let _workers = [Worker::start(&nats.url(), 1), Worker::start(&nats.url(), 1)];
    let id = create(&service.server, &many(400, 30)).await;
    wait_for(&service.server, &id, |body| done(body) >= 30).await;
    service.kill(); // results it had pulled but not committed are delivered again
    let (stored, _) = rows(dir.path(), &id);
    assert!(stored < 400, "killed mid-campaign ({stored} cases stored)");

    let service = Service::start(&nats.url(), dir.path());
    let adopted = campaign(&service.server, &id).await;
    assert_eq!(adopted["status"], "running", "nothing is interrupted");
    let completed = wait_for(&service.server, &id, status_is("completed")).await;
    assert_eq!((done(&completed), &completed["aggregates"]["finished"]), (400, &Value::from(400)));
    assert_eq!(rows(dir.path(), &id), (400, 400), "no case lost or stored twice");
    let indices: Vec<u64> =
        all_cases(&service.server, &id).await.iter().map(|c| c["index"].as_u64().unwrap()).collect();
    assert_eq!(indices, (0..400).collect::<Vec<_>>());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_nats_server_restarted_mid_campaign_degrades_health_and_the_campaign_completes() {
    let mut nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(on_fleet(&nats, dir.path())).await;
    let _worker = Worker::start(&nats.url(), 2);
    let id = create(&server, &many(300, 20)).await;
    wait_for(&server, &id, |body| done(body) >= 30).await;
    nats.kill();

    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let health: Value = server.get("/v1/health").await.json().await.unwrap();
        if health["status"] == "degraded" {
            assert_eq!(health["campaigns"]["connected"], false);
            break;
        }
        assert!(Instant::now() < deadline, "health never said degraded: {health}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let single = server.post("/v1/simulations", r#"{"duration": 2, "output_interval": 1}"#).await;
    assert_eq!(single.status(), reqwest::StatusCode::OK, "single runs need no fleet");
    let waiting = campaign(&server, &id).await;
    assert_eq!(waiting["status"], "running");
    let second = create(&server, &many(20, 5)).await; // accepted while the server is away; waits

    nats.restart();
    let completed = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(done(&completed), 300);
    assert_eq!(rows(dir.path(), &id), (300, 300));
    assert_eq!(done(&wait_for(&server, &second, status_is("completed")).await), 20);
    let health: Value = server.get("/v1/health").await.json().await.unwrap();
    assert_eq!(health["status"], "ok");
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_stops_two_busy_workers_within_a_second() {
    let nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(on_fleet(&nats, dir.path())).await;
    let _workers = [Worker::start(&nats.url(), 1), Worker::start(&nats.url(), 1)];
    let id = create(&server, &many(3000, 20)).await;
    wait_for(&server, &id, |body| done(body) >= 20).await;
    let asked = Instant::now();
    let response = server.client.delete(server.url(&format!("/v1/campaigns/{id}"))).send().await.unwrap();
    assert_eq!(response.status(), reqwest::StatusCode::ACCEPTED);
    let cancelled = wait_for(&server, &id, status_is("cancelled")).await;
    assert!(asked.elapsed() < Duration::from_secs(1), "cancelled after {:?}", asked.elapsed());
    let kept = done(&cancelled);
    assert!((20..3000).contains(&kept), "{kept} cases");

    // The pending batches are purged and the workers drop the cancelled campaign.
    let client = async_nats::connect(nats.url()).await.unwrap();
    let js = async_nats::jetstream::new(client);
    let deadline = Instant::now() + Duration::from_secs(5);
    loop {
        let mut work = js.get_stream("FTC_WORK").await.unwrap();
        let pending = work.info().await.unwrap().state.messages;
        if pending == 0 {
            break;
        }
        assert!(Instant::now() < deadline, "{pending} batches still queued");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert_eq!(done(&campaign(&server, &id).await), kept, "no case is ingested after the cancel");
    assert_eq!(rows(dir.path(), &id).0, kept);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_batch_that_keeps_failing_marks_its_cases_failed() {
    use async_nats::jetstream::{consumer::PullConsumer, AckKind};
    use futures_util::StreamExt;

    let nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let config = Config { nats_max_deliver: 2, nats_batch: 16, ..on_fleet(&nats, dir.path()) };
    let server = Server::start(config).await;
    let id = create(&server, &many(32, 5)).await;

    // A worker that fails every batch it takes: it takes batch A twice and gives up on it
    // (max_deliver 2); batch B it puts back for later once.
    let client = async_nats::connect(nats.url()).await.unwrap();
    let js = async_nats::jetstream::new(client);
    let consumer: PullConsumer = js.get_stream("FTC_WORK").await.unwrap().get_consumer("workers").await.unwrap();
    let mut first = None;
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline {
        let mut batch = consumer.fetch().max_messages(1).expires(Duration::from_secs(1)).messages().await.unwrap();
        let Some(Ok(message)) = batch.next().await else { continue };
        let seq = message.info().unwrap().stream_sequence;
        let delivered = message.info().unwrap().delivered;
        if *first.get_or_insert(seq) == seq {
            message.ack_with(AckKind::Nak(None)).await.unwrap();
            if delivered == 2 {
                break;
            }
        } else {
            message.ack_with(AckKind::Nak(Some(Duration::from_secs(2)))).await.unwrap();
        }
    }
    // The server gives up on batch A when a worker next pulls; the worker runs batch B.
    let _worker = Worker::start(&nats.url(), 2);
    let completed = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(
        (done(&completed), &completed["aggregates"]["failed"], &completed["aggregates"]["completed"]),
        (32, &Value::from(16), &Value::from(16))
    );
    assert_eq!(rows(dir.path(), &id), (32, 32));
    let failed: Vec<&Value> =
        completed["cases"].as_array().unwrap().iter().filter(|c| c["status"] == "failed").collect();
    assert_eq!(failed.len(), 16);
    for case in failed {
        assert!(case["message"].as_str().unwrap().contains("delivered 2 times"), "{case}");
        assert!(case["parameters"]["/gains/zeta"].is_number(), "a failed case still names its parameters");
        assert_eq!((&case["success"], &case["metrics"]), (&Value::from(false), &Value::Null));
    }
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_batch_no_worker_can_run_is_failed_with_the_workers_reason() {
    let nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let config = Config { nats_max_deliver: 2, nats_batch: 16, ..on_fleet(&nats, dir.path()) };
    let server = Server::start(config).await;
    let id = create(&server, &many(16, 5)).await;

    // Once the campaign is dispatched (its document stored, its one batch queued), its
    // document is spoilt: a worker cannot decode it, reports why and has the batch
    // delivered again, twice.
    let js = async_nats::jetstream::new(async_nats::connect(nats.url()).await.unwrap());
    let deadline = Instant::now() + Duration::from_secs(10);
    while js.get_stream("FTC_WORK").await.unwrap().info().await.unwrap().state.messages < 1 {
        assert!(Instant::now() < deadline, "the batch was never queued");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    js.get_key_value("ftc-campaigns")
        .await
        .unwrap()
        .put(&id, bytes::Bytes::from_static(b"not a campaign"))
        .await
        .unwrap();
    let _worker = Worker::start(&nats.url(), 1);

    let completed = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(
        (&completed["aggregates"]["failed"], &completed["aggregates"]["completed"]),
        (&Value::from(16), &Value::from(0))
    );
    for case in completed["cases"].as_array().unwrap() {
        let message = case["message"].as_str().unwrap();
        assert!(
            message.contains("delivered 2 times") && message.contains("decoding the campaign document"),
            "{message}"
        );
    }
    server.shutdown().await;
}

#[test]
fn an_unreachable_server_or_wrong_credentials_end_the_service_and_the_worker_at_once() {
    let closed = format!(
        "nats://127.0.0.1:{}",
        std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
    );
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().to_str().unwrap();
    let service = |url: &str| {
        let mut command = ftc_api();
        command.args(["--addr", "127.0.0.1:0", "--data-dir", data, "--nats", url]);
        command
    };
    let (status, stdout, stderr) = exits_within(service(&closed), Duration::from_secs(15));
    assert!(
        !status.success() && stderr.contains("cannot connect to NATS at") && stderr.contains(&closed),
        "{status}: {stderr}"
    );
    assert!(!stdout.contains("listening on"), "announced a service without its fleet: {stdout}");
    let mut worker = ftc_api();
    worker.args(["worker", "--nats", &closed]);
    let (status, _, stderr) = exits_within(worker, Duration::from_secs(15));
    assert!(!status.success() && stderr.contains("cannot connect to NATS"), "{status}: {stderr}");

    let nats = Nats::start_with(&["--user", "ftc", "--pass", "right"]);
    let mut wrong = service(&nats.url());
    wrong.env("FTC_NATS_USER", "ftc").env("FTC_NATS_PASSWORD", "wrong");
    let (status, _, stderr) = exits_within(wrong, Duration::from_secs(15));
    assert!(!status.success() && stderr.to_lowercase().contains("authorization"), "{status}: {stderr}");
    assert!(!stderr.contains("wrong"), "the password is not printed: {stderr}");
    let mut anonymous = ftc_api();
    anonymous.args(["worker", "--nats", &nats.url()]);
    let (status, _, stderr) = exits_within(anonymous, Duration::from_secs(15));
    assert!(!status.success() && stderr.to_lowercase().contains("authorization"), "{status}: {stderr}");
    std::thread::sleep(Duration::from_millis(300));
    let refused = nats.log().matches("authentication error").count();
    assert_eq!(refused, 2, "one refused connection per process, no retries:\n{}", nats.log());

    let (status, _, stderr) = exits_within(service("nats://ftc:right@127.0.0.1:4222"), Duration::from_secs(15));
    assert!(!status.success() && stderr.contains("never on the command line"), "{stderr}");

    // The right password, from a file (as a mounted secret): the service comes up.
    let secret = dir.path().join("password");
    std::fs::write(&secret, "right\n").unwrap();
    let mut right = service(&nats.url());
    right
        .env("FTC_NATS_USER", "ftc")
        .env("FTC_NATS_PASSWORD_FILE", &secret)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null());
    let mut child = right.spawn().unwrap();
    let base = listening(&mut child);
    child.kill().ok();
    child.wait().ok();
    assert!(base.starts_with("http://127.0.0.1:"), "{base:?}");
}

/// Ready means ready: a server that accepts the connection and never answers, and a server
/// without JetStream, both end the service with the reason before it binds or says it listens.
#[test]
fn a_silent_server_or_one_without_jetstream_ends_the_service_before_it_says_it_listens() {
    let silent = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("nats://{}", silent.local_addr().unwrap());
    let held = std::thread::spawn(move || silent.accept().map(|(socket, _)| socket));
    let dir = tempfile::tempdir().unwrap();
    let service = |url: &str| {
        let mut command = ftc_api();
        command.args(["--addr", "127.0.0.1:0", "--data-dir", dir.path().to_str().unwrap(), "--nats", url]);
        command
    };
    let (status, stdout, stderr) = exits_within(service(&url), Duration::from_secs(20));
    assert!(!status.success() && stderr.contains("cannot connect to NATS at") && stderr.contains(&url), "{stderr}");
    assert!(!stdout.contains("listening on"), "announced a service on a silent server: {stdout}");
    assert!(held.join().unwrap().is_ok(), "the service did reach the silent server");

    let bare = Nats::start_with(&["--jetstream=false"]);
    let (status, stdout, stderr) = exits_within(service(&bare.url()), Duration::from_secs(20));
    assert!(!status.success() && stderr.contains("JetStream"), "{status}: {stderr}");
    assert!(!stdout.contains("listening on"), "announced a service without JetStream: {stdout}");
}

#[test]
fn with_the_nats_server_gone_sigterm_stops_the_worker_and_the_service_within_the_ack_wait() {
    let mut nats = Nats::start();
    let dir = tempfile::tempdir().unwrap();
    let service = Service::start(&nats.url(), dir.path()); // ack wait 2 s
    let worker = Worker::start(&nats.url(), 2);
    let runtime = tokio::runtime::Runtime::new().unwrap();
    runtime.block_on(async {
        let id = create(&service.server, &many(400, 20)).await;
        wait_for(&service.server, &id, |body| done(body) >= 16).await;
    });
    nats.kill();
    std::thread::sleep(Duration::from_millis(500));
    // The ack wait, and a second for the process to start its shutdown and exit.
    let limit = Duration::from_secs(3);
    let (status, took) = worker.terminate(Duration::from_secs(30));
    assert!(status.success() && took < limit, "the worker ended {status} {took:?} after SIGTERM");
    let (status, took) = service.terminate(Duration::from_secs(30));
    assert!(status.success() && took < limit, "the service ended {status} {took:?} after SIGTERM");
}
