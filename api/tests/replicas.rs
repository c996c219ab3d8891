//! Replicas of the service on one PostgreSQL database (docs/service.md, Replicas), as
//! processes against the real server: a campaign posted to one replica is listed, followed,
//! cancelled and downloaded through another; a replica killed with `kill -9` leaves its
//! campaign to another, which finishes it with every case once (the detail and the CSV
//! equal a single process's run on SQLite); the database stopped in the middle of a
//! campaign makes the replica answer 503 until it is back, and the campaign still ends
//! as it would have; with a worker fleet, every replica ingests and the campaign's cases
//! are counted once.

mod common;

use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use reqwest::StatusCode;
use serde_json::Value;

use common::fleet::{serve, Nats, Worker};
use common::postgres::Cluster;
use common::{campaign, campaign_csv, create, events, kind, problem, progress_done, wait_for, Server};

/// Lease of the replicas (s): a dead owner's campaign moves within about this.
const LEASE: &str = "2";

/// 300 cases of a minute's flight with a drawn fault onset: a few seconds on one thread.
const LONG: &str = r#"{"scenario": {"duration": 60, "output_interval": 0.1},
    "variations": [{"path": ["/faults/n/points/1/0", "/faults/n/points/2/0"], "uniform": [2, 8]},
                   {"path": "/controller", "values": ["ftc", "baseline"]}],
    "samples": 150, "seed": 11, "success": {"max_rms_error": {"chi": 0.002}}}"#;

/// An `ftc-api --store URL` process with one campaign thread (`kill -9`-able).
struct Replica {
    child: Child,
    server: Server,
}

impl Replica {
    fn start(url: &str) -> Self {
        Self::start_with(url, &[])
    }

    /// With more options (`--nats ...`).
    fn start_with(url: &str, options: &[&str]) -> Self {
        let args = ["--addr", "127.0.0.1:0", "--store", url, "--lease", LEASE, "--workers", "1"];
        let (child, base) = serve(&[&args[..], options].concat(), Stdio::inherit());
        Self { server: Server::at(base), child }
    }

    /// `kill -9`.
    fn kill(mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

impl Drop for Replica {
    fn drop(&mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

/// The detail of campaign `id` without its id, and its CSV.
async fn outcome(server: &Server, id: &str) -> (Value, String) {
    let mut detail = campaign(server, id).await;
    detail.as_object_mut().unwrap().remove("id");
    let csv = campaign_csv(server, id).await;
    assert_eq!(csv.status(), StatusCode::OK);
    (detail, csv.text().await.unwrap())
}

/// The completed campaign of `spec` in one process on SQLite.
async fn alone(spec: &str) -> (Value, String) {
    let server = Server::default().await;
    let id = create(&server, spec).await;
    until_status(&server, &id, "completed").await;
    outcome(&server, &id).await
}

/// Polls campaign `id` every 10 ms until it is `status` (at most 180 s: three
/// replicas and a reference run share the test's cores).
async fn until_status(server: &Server, id: &str, status: &str) -> Value {
    let deadline = Instant::now() + Duration::from_secs(180);
    loop {
        let body = campaign(server, id).await;
        if body["status"] == status {
            return body;
        }
        assert!(Instant::now() < deadline, "the campaign never got {status}: {}", body["progress"]);
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

fn done(detail: &Value) -> u64 {
    detail["progress"]["done"].as_u64().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_is_listed_followed_cancelled_and_downloaded_through_another_replica() {
    let Some(cluster) = Cluster::start() else { return };
    let url = cluster.database("replicas");
    let (a, b) = (Replica::start(&url), Replica::start(&url));

    // Followed through B from the start, while A runs it.
    let id = create(&a.server, LONG).await;
    let follower = Server::at(b.server.base.clone());
    let path = format!("/v1/campaigns/{id}/events");
    let followed = tokio::spawn(async move { events(&follower, &path).await });
    let list: Value = b.server.get("/v1/campaigns").await.json().await.unwrap();
    assert_eq!(list["campaigns"][0]["id"], id.as_str(), "listed through B: {list}");
    let running = wait_for(&b.server, &id, |c| c["status"] == "running" && done(c) >= 5).await;
    assert!(done(&running) < 300, "{}", running["progress"]);

    // Cancelled through B: A stops it within a quarter lease and a case or so.
    let cancelled = b.server.client.delete(b.server.url(&format!("/v1/campaigns/{id}"))).send().await.unwrap();
    assert_eq!(cancelled.status(), StatusCode::ACCEPTED);
    let stopped = until_status(&a.server, &id, "cancelled").await;
    assert!(done(&stopped) < 300, "{}", stopped["progress"]);
    let events = followed.await.unwrap();
    let (last, summary) = events.last().unwrap();
    assert_eq!((last.as_str(), &summary["status"]), ("end", &Value::from("cancelled")), "{events:?}");
    let progress = progress_done(&events);
    assert!(progress.windows(2).all(|w| w[0] <= w[1]), "progress never goes back: {progress:?}");
    assert!(progress.len() >= 2 && progress.last() > progress.first(), "progress announced through B: {progress:?}");
    assert_eq!(summary["progress"]["done"], done(&stopped), "the end event counts the stored cases");

    // The same detail and CSV through either replica; the stopped campaign deleted through B.
    assert_eq!(outcome(&a.server, &id).await, outcome(&b.server, &id).await);
    let deleted = b.server.client.delete(b.server.url(&format!("/v1/campaigns/{id}"))).send().await.unwrap();
    assert_eq!(deleted.status(), StatusCode::NO_CONTENT);
    assert_eq!(a.server.get(&format!("/v1/campaigns/{id}")).await.status(), StatusCode::NOT_FOUND);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_killed_replicas_campaign_is_finished_by_another_with_every_case_once() {
    let Some(cluster) = Cluster::start() else { return };
    let url = cluster.database("takeover");
    let expected = alone(LONG).await;
    let replicas = [Replica::start(&url), Replica::start(&url), Replica::start(&url)];
    let [owner, b, c] = replicas;

    let id = create(&owner.server, LONG).await;
    let before = done(&wait_for(&b.server, &id, |c| done(c) >= 20).await);
    owner.kill();
    let killed = Instant::now();
    // One of the two others takes it over and carries on.
    let resumed = wait_for(&c.server, &id, |c| done(c) > before + 10).await;
    let moved = killed.elapsed();
    println!("takeover: {moved:?} after kill -9 at {before} of 300 cases (lease {LEASE} s)");
    assert!(moved < Duration::from_secs(20), "{moved:?}: {}", resumed["progress"]);
    until_status(&b.server, &id, "completed").await;
    let through_b = outcome(&b.server, &id).await;
    assert_eq!(through_b, expected, "every case once: the detail and the CSV of one process");
    assert_eq!(outcome(&c.server, &id).await, expected);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_replica_answers_503_while_the_database_is_down_and_finishes_its_campaign_when_it_is_back() {
    let Some(cluster) = Cluster::start() else { return };
    let url = cluster.database("outage");
    let expected = alone(LONG).await;
    let replica = Replica::start(&url);
    let server = &replica.server;
    let ready = server.get("/v1/ready").await;
    assert_eq!(ready.status(), StatusCode::OK);
    assert_eq!(ready.json::<Value>().await.unwrap()["status"], "ready");

    let id = create(server, LONG).await;
    wait_for(server, &id, |c| done(c) >= 10).await;
    cluster.stop();
    let body =
        problem(server.get("/v1/ready").await, StatusCode::SERVICE_UNAVAILABLE, &kind("store-unavailable")).await;
    assert!(body["detail"].as_str().unwrap().contains("unreachable"), "{body}");
    let refused = server.post("/v1/campaigns", LONG).await;
    assert_eq!(refused.headers()["retry-after"], "5");
    problem(refused, StatusCode::SERVICE_UNAVAILABLE, &kind("store-unavailable")).await;
    let health: Value = server.get("/v1/health").await.json().await.unwrap();
    assert_eq!(
        (&health["status"], &health["store"]["status"]),
        (&Value::from("degraded"), &Value::from("unreachable"))
    );

    cluster.resume();
    let deadline = Instant::now() + Duration::from_secs(30);
    while server.get("/v1/ready").await.status() != StatusCode::OK {
        assert!(Instant::now() < deadline, "never ready again");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    until_status(server, &id, "completed").await;
    assert_eq!(outcome(server, &id).await, expected, "every case once across the outage");
    let health: Value = server.get("/v1/health").await.json().await.unwrap();
    assert_eq!(health["store"]["status"], "ok");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_benchmark_run_is_followed_and_cancelled_through_another_replica() {
    let Some(cluster) = Cluster::start() else { return };
    let url = cluster.database("benchmarks");
    let (a, b) = (Replica::start(&url), Replica::start(&url));
    let created = a.server.post("/v1/benchmarks", r#"{"reduced": true}"#).await;
    assert_eq!(created.status(), StatusCode::ACCEPTED);
    let id = created.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_owned();
    let follower = Server::at(b.server.base.clone());
    let path = format!("/v1/benchmarks/{id}/events");
    let followed = tokio::spawn(async move { events(&follower, &path).await });
    let run = |server: &Server, id: &str| {
        let url = server.url(&format!("/v1/benchmarks/{id}"));
        let client = server.client.clone();
        async move { client.get(url).send().await.unwrap().json::<Value>().await.unwrap() }
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while run(&b.server, &id).await["status"] != "running" {
        assert!(Instant::now() < deadline, "never running");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let cancelled = b.server.client.delete(b.server.url(&format!("/v1/benchmarks/{id}"))).send().await.unwrap();
    assert_eq!(cancelled.status(), StatusCode::ACCEPTED);
    let events = followed.await.unwrap();
    let (last, summary) = events.last().unwrap();
    assert_eq!((last.as_str(), &summary["status"]), ("end", &Value::from("cancelled")), "{events:?}");
    let stopped = run(&a.server, &id).await;
    assert_eq!((&stopped["status"], &stopped["report"]), (&Value::from("cancelled"), &Value::Null), "{stopped}");
    assert!(stopped["progress"]["done"].as_u64().unwrap() < 51, "{stopped}");
    assert_eq!(run(&b.server, &id).await, stopped, "the same run through either replica");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_a_fleet_every_replica_ingests_and_a_campaign_is_counted_once() {
    let Some(cluster) = Cluster::start() else { return };
    let url = cluster.database("fleet");
    let expected = alone(LONG).await;
    let nats = Nats::start();
    let fleet = ["--nats", &nats.url(), "--nats-ack-wait", "2", "--nats-batch", "8"];
    let (a, b) = (Replica::start_with(&url, &fleet), Replica::start_with(&url, &fleet));
    let _workers = [Worker::start(&nats.url(), 1), Worker::start(&nats.url(), 1)];

    // Posted to A, followed through B (which A's campaign reaches only through the store)
    // and through A; both end with every case.
    let id = create(&a.server, LONG).await;
    let followers = [&b, &a].map(|replica| {
        let (follower, path) = (Server::at(replica.server.base.clone()), format!("/v1/campaigns/{id}/events"));
        tokio::spawn(async move { events(&follower, &path).await })
    });
    until_status(&b.server, &id, "completed").await;
    for followed in followers {
        let events = followed.await.unwrap();
        let (last, summary) = events.last().unwrap();
        assert_eq!((last.as_str(), &summary["status"]), ("end", &Value::from("completed")), "{events:?}");
        assert_eq!(summary["progress"]["done"], 300, "{summary}");
    }
    assert_eq!(outcome(&b.server, &id).await, expected, "every case once: the detail and CSV of one process");
    assert_eq!(outcome(&a.server, &id).await, expected);

    // Posted to A, cancelled through B.
    let id = create(&a.server, LONG).await;
    wait_for(&a.server, &id, |c| done(c) >= 10).await;
    let cancelled = b.server.client.delete(b.server.url(&format!("/v1/campaigns/{id}"))).send().await.unwrap();
    assert_eq!(cancelled.status(), StatusCode::ACCEPTED);
    let stopped = until_status(&a.server, &id, "cancelled").await;
    assert!(done(&stopped) < 300, "{}", stopped["progress"]);
    tokio::time::sleep(Duration::from_secs(3)).await;
    assert_eq!(
        campaign(&a.server, &id).await,
        campaign(&b.server, &id).await,
        "cancelled on both, nothing stored after"
    );
    assert_eq!(campaign(&b.server, &id).await["status"], "cancelled");
}
