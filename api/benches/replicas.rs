//! Replicas on PostgreSQL against one service on SQLite (`cargo bench -p ftc-api --bench
//! replicas`), on a PostgreSQL cluster of the bench's own (as the tests start one). Prints:
//!
//! 1. the store's ingest rate (cases stored per second), SQLite and PostgreSQL, one case per
//!    transaction (as the local executor stores them) and 16 per transaction (a fleet's batch);
//! 2. requests per second of a store read (`GET /v1/campaigns/{id}`, its aggregates and ten
//!    cases) by 8 concurrent clients against one replica and spread over two;
//! 3. the time a campaign whose replica is killed (`kill -9`) takes to move on, with the
//!    default lease (10 s) and a lease of 2 s.
//!
//! Not a criterion benchmark: each figure is one timed run.

use std::process::{Child, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::Value;

use ftc::campaign::{run_case, CampaignPlan, CampaignSpec, CaseOutcome};
use ftc_api::campaigns::postgres::PgCampaigns;
use ftc_api::campaigns::sqlite::SqliteStore;
use ftc_api::campaigns::store::CampaignStore;
use ftc_api::jobs::postgres::Database;

#[path = "../tests/common/mod.rs"]
mod common;
use common::fleet::serve;
use common::postgres::Cluster;

/// Cases stored per second by `store`, `batch` per transaction, for a campaign of `cases`.
fn ingest(store: &dyn CampaignStore, spec: &CampaignSpec, cases: &[CaseOutcome], batch: usize) -> f64 {
    let id = format!("ingest-{batch}");
    store.insert(&id, spec, cases.len(), 1_000).unwrap();
    let started = Instant::now();
    for chunk in cases.chunks(batch) {
        store.add_cases(&id, chunk).unwrap();
    }
    cases.len() as f64 / started.elapsed().as_secs_f64()
}

/// `ftc-api --store url` with `extra` options, and its base URL.
fn replica(url: &str, extra: &[&str]) -> (Child, String) {
    let args = ["--addr", "127.0.0.1:0", "--store", url, "--client-limit", "0"];
    serve(&[&args[..], extra].concat(), Stdio::inherit())
}

async fn done(client: &reqwest::Client, base: &str, id: &str) -> (u64, String) {
    let body: Value =
        client.get(format!("{base}/v1/campaigns/{id}?limit=1")).send().await.unwrap().json().await.unwrap();
    (body["progress"]["done"].as_u64().unwrap(), body["status"].as_str().unwrap().to_owned())
}

/// Requests per second of `GET /v1/campaigns/{id}` by `clients` clients for `time`,
/// spread round-robin over `bases`.
async fn reads(bases: &[String], id: &str, clients: usize, time: Duration) -> f64 {
    let client = reqwest::Client::new();
    let until = Instant::now() + time;
    let tasks: Vec<_> = (0..clients)
        .map(|c| {
            let (client, base, id) = (client.clone(), bases[c % bases.len()].clone(), id.to_owned());
            tokio::spawn(async move {
                let mut n = 0u64;
                while Instant::now() < until {
                    let response = client.get(format!("{base}/v1/campaigns/{id}?limit=10")).send().await.unwrap();
                    assert!(response.status().is_success());
                    response.bytes().await.unwrap();
                    n += 1;
                }
                n
            })
        })
        .collect();
    let mut total = 0;
    for task in tasks {
        total += task.await.unwrap();
    }
    total as f64 / time.as_secs_f64()
}

/// Seconds from the `kill -9` of the replica running a campaign until another has stored
/// ten more of its cases, with `lease`.
async fn takeover(cluster: &Cluster, db: &str, lease: &str) -> f64 {
    let url = cluster.database(db);
    let client = reqwest::Client::new();
    let options = ["--lease", lease, "--workers", "1"];
    let (mut owner, a) = replica(&url, &options);
    let (mut other, b) = replica(&url, &options);
    let spec = r#"{"scenario": {"duration": 60, "output_interval": 0.1},
        "variations": [{"path": "/gains/zeta", "uniform": [40, 60]}], "samples": 2000, "seed": 3}"#;
    let id = common::post_campaign(&client, &a, spec).await;
    while done(&client, &b, &id).await.0 < 10 {
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    owner.kill().unwrap();
    owner.wait().unwrap();
    let killed = Instant::now();
    let at_kill = done(&client, &b, &id).await.0;
    while done(&client, &b, &id).await.0 < at_kill + 10 {
        assert!(killed.elapsed() < Duration::from_secs(120), "never taken over");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let moved = killed.elapsed().as_secs_f64();
    other.kill().ok();
    moved
}

fn main() {
    let cluster = Cluster::start().expect("PostgreSQL's server (apt-get install postgresql)");
    // The stores block: their part runs before the client's runtime.
    ingests(&cluster);
    let runtime = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    runtime.block_on(services(&cluster));
}

/// Part 1.
fn ingests(cluster: &Cluster) {
    // 1. Ingest: the outcomes of one quick case, one per index.
    let spec: CampaignSpec = serde_json::from_str(
        r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "uniform": [40, 60]}], "samples": 4000, "seed": 3}"#,
    )
    .unwrap();
    let plan = CampaignPlan::new(&spec).unwrap();
    let one = run_case(&plan, 0);
    let cases: Vec<CaseOutcome> = (0..plan.len()).map(|index| CaseOutcome { index, ..one.clone() }).collect();
    let dir = tempfile::tempdir().unwrap();
    let sqlite = SqliteStore::open(dir.path()).unwrap();
    let postgres = PgCampaigns::new(Arc::new(Database::connect(&cluster.database("ingest")).unwrap()));
    for batch in [1, 16] {
        let (s, p) = (ingest(&sqlite, &spec, &cases, batch), ingest(&postgres, &spec, &cases, batch));
        println!(
            "ingest of {} cases, {batch} per transaction: SQLite {s:.0} cases/s, PostgreSQL {p:.0} cases/s",
            cases.len()
        );
    }
}

/// Parts 2 and 3.
async fn services(cluster: &Cluster) {
    // 2. Reads through one replica and through two.
    let url = cluster.database("reads");
    let (mut first, a) = replica(&url, &[]);
    let (mut second, b) = replica(&url, &[]);
    let client = reqwest::Client::new();
    let small = r#"{"scenario": {"duration": 5}, "variations": [{"path": "/gains/zeta", "uniform": [40, 60]}], "samples": 200, "seed": 3}"#;
    let id = common::post_campaign(&client, &a, small).await;
    while done(&client, &a, &id).await.1 != "completed" {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let time = Duration::from_secs(5);
    let one = reads(std::slice::from_ref(&a), &id, 8, time).await;
    let two = reads(&[a.clone(), b.clone()], &id, 8, time).await;
    println!("GET /v1/campaigns/{{id}} by 8 clients: one replica {one:.0} requests/s, two replicas {two:.0} requests/s ({:.2}x)", two / one);
    first.kill().ok();
    second.kill().ok();

    // 3. Takeover after kill -9.
    for (db, lease) in [("lease10", "10"), ("lease2", "2")] {
        println!(
            "kill -9 of the owner, lease {lease} s: taken over and 10 more cases stored after {:.1} s",
            takeover(cluster, db, lease).await
        );
    }
}
