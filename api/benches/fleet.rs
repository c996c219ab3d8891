//! The worker fleet against the local executor (`cargo bench -p ftc-api --bench fleet`):
//! a real `nats-server -js` on a loopback port, `ftc-api worker` processes, the service in
//! this process. Prints, for the issue's targets:
//!
//! 1. throughput of one campaign of paper-sized cases (60 s at 1 ms) through the local
//!    executor with 2 threads and through 2 workers x 1 thread, and their ratio;
//! 2. the per-case queue overhead (publish, deliver, ack, ingest) at batch sizes 1, 16 and
//!    256: a campaign of near-empty cases through 1 worker x 1 thread, minus their compute;
//! 3. the service's ingest rate (results stored per second) with the results published
//!    straight into the results stream, the bound of a fleet's throughput.
//!
//! `FTC_BENCH_CASES` sets the cases of part 1 (default 400: long enough that the spread between runs stays below the queue's cost). Not a criterion benchmark:
//! each figure is one timed campaign.

use std::path::Path;
use std::time::{Duration, Instant};

use serde_json::Value;

use ftc::campaign::{run_case, CampaignPlan, CampaignSpec};

#[path = "../tests/common/mod.rs"]
mod common;
use common::fleet::{Nats, Worker};
use common::{Config, Server};

/// Posts `spec` and waits until the campaign completes; its id and the wall time.
async fn run(client: &reqwest::Client, base: &str, spec: &str) -> (String, Duration) {
    let started = Instant::now();
    let id = common::post_campaign(client, base, spec).await;
    (id.clone(), completion(client, base, &id, started).await)
}

async fn completion(client: &reqwest::Client, base: &str, id: &str, started: Instant) -> Duration {
    loop {
        let body: Value =
            client.get(format!("{base}/v1/campaigns/{id}?limit=1")).send().await.unwrap().json().await.unwrap();
        if body["status"] == "completed" {
            return started.elapsed();
        }
        assert!(started.elapsed() < Duration::from_secs(600), "the campaign did not complete: {}", body["progress"]);
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

fn campaign(cases: usize, duration: f64) -> String {
    format!(
        r#"{{"scenario": {{"duration": {duration}}}, "variations": [{{"path": "/gains/zeta", "uniform": [40, 60]}}], "samples": {cases}, "seed": 3}}"#
    )
}

fn fleet_config(url: &str, dir: &Path, batch: u64) -> Config {
    Config { nats: Some(url.to_owned()), data_dir: dir.to_owned(), nats_batch: batch, ..Config::default() }
}

#[tokio::main]
async fn main() {
    let cases: usize = std::env::var("FTC_BENCH_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(400);
    let client = reqwest::Client::new();
    let paper = campaign(cases, 60.0);

    // 1. Throughput: local executor with 2 threads, fleet of 2 workers x 1 thread.
    let dir = tempfile::tempdir().unwrap();
    let server = Server::start(Config { data_dir: dir.path().join("local"), workers: 2, ..Config::default() }).await;
    let (_, local) = run(&client, &server.base, &paper).await;
    server.shutdown().await;
    let nats = Nats::start();
    let server = Server::start(fleet_config(&nats.url(), &dir.path().join("fleet"), 1)).await;
    let workers = [Worker::start(&nats.url(), 1), Worker::start(&nats.url(), 1)];
    let (_, fleet) = run(&client, &server.base, &paper).await;
    drop(workers);
    server.shutdown().await;
    let rate = |d: Duration| cases as f64 / d.as_secs_f64();
    println!("throughput, {cases} paper-sized cases (60 s at 1 ms):");
    println!("  local executor, 2 threads:      {:7.1} cases/s ({:.2} s)", rate(local), local.as_secs_f64());
    println!("  fleet, 2 workers x 1 thread:    {:7.1} cases/s ({:.2} s), batch 1", rate(fleet), fleet.as_secs_f64());
    println!("  fleet / local:                  {:7.3}", local.as_secs_f64() / fleet.as_secs_f64());

    // 2. Per-case queue overhead: near-empty cases (one 1 ms step) through 1 worker x 1 thread.
    let tiny: CampaignSpec = serde_json::from_str(&campaign(1, 0.001)).unwrap();
    let plan = CampaignPlan::new(&tiny).unwrap();
    let reps = 2000;
    let started = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(run_case(&plan, 0));
    }
    let compute = started.elapsed().as_secs_f64() / reps as f64;
    println!(
        "per-case queue overhead, 1 worker x 1 thread (compute of a near-empty case: {:.1} us, subtracted):",
        compute * 1e6
    );
    for (batch, n) in [(1u64, 1000usize), (16, 4000), (256, 8000)] {
        let dir = tempfile::tempdir().unwrap();
        let nats = Nats::start();
        let server = Server::start(fleet_config(&nats.url(), dir.path(), batch)).await;
        let one = Worker::start(&nats.url(), 1);
        let (_, took) = run(&client, &server.base, &campaign(n, 0.001)).await;
        drop(one);
        server.shutdown().await;
        let per_case = took.as_secs_f64() / n as f64 - compute;
        println!("  batch {batch:3}: {:8.1} us/case ({n} cases in {:.2} s)", per_case * 1e6, took.as_secs_f64());
    }

    // 3. The service's ingest rate: results published straight into the results stream.
    let n = 20_000;
    let dir = tempfile::tempdir().unwrap();
    let nats = Nats::start();
    let url = nats.url();
    let server = Server::start(fleet_config(&url, dir.path(), 256)).await;
    let base = server.base.clone();
    let spec = campaign(n, 0.001);
    let id = common::post_campaign(&client, &base, &spec).await;
    let plan =
        CampaignPlan::within(&serde_json::from_str(&spec).unwrap(), ftc_api::campaigns::fleet::UNLIMITED).unwrap();
    let rows: Vec<bytes::Bytes> = (0..n).map(|i| ftc_api::campaigns::fleet::to_cbor(&run_case(&plan, i))).collect();
    let js = async_nats::jetstream::new(async_nats::connect(&url).await.unwrap());
    let subject = ftc_api::campaigns::fleet::result_subject(&id);
    let started = Instant::now();
    // In chunks: the client holds a bounded number of unacknowledged publishes.
    for chunk in rows.chunks(1000) {
        let mut acks = Vec::with_capacity(chunk.len());
        for row in chunk {
            acks.push(js.publish(subject.clone(), row.clone()).await.unwrap());
        }
        for ack in acks {
            ack.await.unwrap();
        }
    }
    let published = started.elapsed();
    let took = completion(&client, &base, &id, started).await;
    server.shutdown().await;
    let ingest = n as f64 / took.as_secs_f64();
    println!(
        "ingest of {n} results by one service (published in {:.2} s): {:.0} cases/s ({:.1} us/case)",
        published.as_secs_f64(),
        ingest,
        1e6 / ingest
    );
    let per_worker = rate(fleet) / 2.0;
    for w in [100.0, 1000.0] {
        println!(
            "  {w:5} workers x {per_worker:.1} paper cases/s = {:8.0} cases/s offered; the service ingests {:.0}: {}",
            w * per_worker,
            ingest,
            if w * per_worker > ingest { "ingest-bound" } else { "compute-bound" }
        );
    }
}
