//! `POST /v1/benchmarks`: runs of the benchmark suite as durable jobs, with real numbers.
//! A run's report is the one `ftc benchmark` writes (`Report::fly`, which the command
//! calls, flown here in process): the same JSON, `commit` included (both the `git
//! describe` of this working tree) and `cores` (this machine's); a rerun repeats bit for bit.

mod common;

use std::time::{Duration, Instant};

use reqwest::StatusCode;
use serde_json::{json, Value};

use common::{kind, problem, Config, Server};
use ftc::benchmark::{BenchDesign, Report, Suite};

/// The report `ftc benchmark` writes for `designs` on `cases` (every case when empty).
fn core(designs: &[BenchDesign], cases: &[&str], reduced: bool) -> Value {
    let suite = Suite::v1();
    let names: Vec<String> = cases.iter().map(|c| c.to_string()).collect();
    let cases = suite.select(&names).unwrap();
    let report = Report::fly(&suite, &cases, designs, reduced, Some(2), &|| (), &|| false).unwrap().unwrap();
    // Through JSON text, as the service's answer is read: the same digits parse alike.
    serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap()
}

/// POSTs a run, checks the 202, its Location and summary, and returns its id.
async fn create(server: &Server, request: Value, flights: u64) -> String {
    let response = server.post("/v1/benchmarks", &request.to_string()).await;
    assert_eq!(response.status(), StatusCode::ACCEPTED);
    let location = response.headers()["location"].to_str().unwrap().to_owned();
    let body: Value = response.json().await.unwrap();
    let id = body["id"].as_str().unwrap().to_owned();
    assert_eq!(location, format!("/v1/benchmarks/{id}"));
    assert_eq!(body["status"], "queued");
    assert_eq!(body["progress"], json!({"done": 0, "total": flights}));
    id
}

async fn run(server: &Server, id: &str) -> Value {
    let response = server.get(&format!("/v1/benchmarks/{id}")).await;
    assert_eq!(response.status(), StatusCode::OK);
    response.json().await.unwrap()
}

/// Polls run `id` every 20 ms until it completed (at most 120 s); returns every progress seen.
async fn completed(server: &Server, id: &str) -> (Value, Vec<u64>) {
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut seen = Vec::new();
    loop {
        let body = run(server, id).await;
        seen.push(body["progress"]["done"].as_u64().unwrap());
        match body["status"].as_str().unwrap() {
            "completed" => return (body, seen),
            "queued" | "running" => assert!(body["report"].is_null(), "{body}"),
            other => panic!("run {id} {other}: {body}"),
        }
        assert!(Instant::now() < deadline, "run {id} never completed: {}", body["progress"]);
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn a_run_reports_what_ftc_benchmark_reports() {
    let server = Server::default().await;
    // The reduced suite, every design: 12 cases x 3 designs.
    let id = create(&server, json!({"reduced": true}), 36).await;
    let (body, seen) = completed(&server, &id).await;
    assert_eq!(body["progress"], json!({"done": 36, "total": 36}));
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "progress only grows: {seen:?}");
    assert_eq!(body["request"], json!({"designs": ["baseline", "paper", "robust"], "reduced": true, "cases": []}));
    let report = &body["report"];
    assert_eq!(*report, core(&BenchDesign::ALL, &[], true));
    assert_eq!(report["suite"], "ftc-benchmark/1");
    // Real numbers: the robust design passes 11 of the 12 reduced cases and flags the paper's faults.
    let robust = &report["designs"]["robust"];
    assert_eq!((robust["flights"].as_u64(), robust["successes"].as_u64()), (Some(12), Some(11)), "{robust}");
    let paper = &robust["cases"]["paper"];
    assert_eq!(paper["success_rate"], 1.0);
    assert_eq!(paper["fdi"]["isolated"], 3, "{}", paper["fdi"]);
    assert_eq!(report["designs"]["baseline"]["cases"]["paper"]["success_rate"], 0.0);
}

#[tokio::test(flavor = "multi_thread")]
async fn runs_carry_on_across_a_restart() {
    let dir = tempfile::tempdir().unwrap();
    let config = || Config { data_dir: dir.path().to_owned(), ..Config::default() };
    let server = Server::start(config()).await;
    let robust = json!({"designs": ["robust"], "reduced": true});
    let first = create(&server, robust.clone(), 12).await;
    let abrupt = json!({"designs": ["paper", "robust"], "cases": ["abrupt-mu", "abrupt-T"]});
    let second = create(&server, abrupt, 40).await;
    // The first run flies a dozen 60 s flights: the second is still waiting for it.
    assert_eq!(run(&server, &second).await["status"], "queued");
    server.shutdown().await;

    let server = Server::start(config()).await;
    let (one, _) = completed(&server, &first).await;
    let (two, _) = completed(&server, &second).await;
    assert_eq!(one["report"], core(&[BenchDesign::Robust], &[], true));
    let expected = core(&[BenchDesign::Paper, BenchDesign::Robust], &["abrupt-T", "abrupt-mu"], false);
    assert_eq!(two["report"], expected);
    assert_eq!(two["report"]["case_names"], json!(["abrupt-T", "abrupt-mu"]), "suite order");
    assert_eq!(two["report"]["designs"]["robust"]["cases"]["abrupt-T"]["success_rate"], 1.0);
    server.shutdown().await;

    // A completed run is read back from the store, report and all.
    let server = Server::start(config()).await;
    assert_eq!(run(&server, &second).await, two);
}

#[tokio::test(flavor = "multi_thread")]
async fn bad_requests_name_the_field() {
    let server = Server::start(Config { max_campaigns: 1, ..Config::default() }).await;
    for (request, field) in [
        (json!({"designs": ["robust", "nope"]}), "/designs/1"),
        (json!({"designs": []}), "/designs"),
        (json!({"designs": ["paper", "paper"]}), "/designs/1"),
        (json!({"cases": ["paper", "nope"]}), "/cases/1"),
        (json!({"cases": ["noise", "noise"]}), "/cases/1"),
        (json!({"reduced": 3}), "/reduced"),
    ] {
        let body = problem(
            server.post("/v1/benchmarks", &request.to_string()).await,
            StatusCode::UNPROCESSABLE_ENTITY,
            &kind("invalid-benchmark"),
        )
        .await;
        assert_eq!(body["field"], field, "{request}: {body}");
    }
    let unknown = problem(
        server.post("/v1/benchmarks", r#"{"cases": ["nope"]}"#).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-benchmark"),
    )
    .await;
    assert!(unknown["detail"].as_str().unwrap().contains("unknown case `nope`"), "{unknown}");
    problem(server.post("/v1/benchmarks", "{").await, StatusCode::BAD_REQUEST, &kind("malformed-json")).await;
    problem(server.get("/v1/benchmarks/nope").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    // Admission as for campaigns: the store keeps `max_campaigns` runs.
    create(&server, json!({"designs": ["robust"], "reduced": true, "cases": ["nominal"]}), 1).await;
    let full =
        problem(server.post("/v1/benchmarks", "{}").await, StatusCode::UNPROCESSABLE_ENTITY, &kind("limit")).await;
    assert_eq!(full["limit"], 1, "{full}");
}
