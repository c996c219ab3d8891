//! `POST /v1/benchmarks`: runs of the benchmark suite as durable jobs, with real numbers.
//! A run's report is the one `ftc benchmark` writes (`Report::fly`, which the command
//! calls, flown here in process): the same JSON, `commit` included (both the `git
//! describe` of this working tree) and `cores` (this machine's); a rerun repeats bit for bit.

mod common;

use std::time::{Duration, Instant};

use reqwest::StatusCode;
use serde_json::{json, Value};

use common::{events, kind, problem, progress_done, Config, Server};
use ftc::benchmark::{self, BenchDesign, Report, Suite};
use ftc_api::config::Secret;

/// The report `ftc benchmark` writes for `designs` on `cases` (every case when empty).
fn core(designs: &[BenchDesign], cases: &[&str], reduced: bool) -> Value {
    let suite = Suite::published();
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

/// Polls run `id` every 20 ms until `until` holds of it (at most 120 s).
async fn wait_for(server: &Server, id: &str, until: impl Fn(&Value) -> bool) -> Value {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let body = run(server, id).await;
        if until(&body) {
            return body;
        }
        assert!(Instant::now() < deadline, "run {id}: {}", body["status"]);
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

async fn delete(server: &Server, id: &str) -> reqwest::Response {
    server.client.delete(server.url(&format!("/v1/benchmarks/{id}"))).send().await.unwrap()
}

/// The summary of `body` (a run's detail): what the list and the events carry.
fn summary(body: &Value) -> Value {
    json!({"id": body["id"], "status": body["status"], "progress": body["progress"]})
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
    // The reduced suite, every design: 17 cases x 3 designs.
    let id = create(&server, json!({"reduced": true}), 51).await;
    let (body, seen) = completed(&server, &id).await;
    assert_eq!(body["progress"], json!({"done": 51, "total": 51}));
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "progress only grows: {seen:?}");
    assert_eq!(body["request"], json!({"designs": ["baseline", "paper", "robust"], "reduced": true, "cases": []}));
    let report = &body["report"];
    assert_eq!(*report, core(&BenchDesign::ALL, &[], true));
    assert_eq!(report["suite"], "ftc-benchmark/2");
    // Real numbers: the robust design passes 12 of the 17 reduced cases (not `severe`, the
    // stuck actuators, the sensor bias) and flags the paper's faults.
    let robust = &report["designs"]["robust"];
    assert_eq!((robust["flights"].as_u64(), robust["successes"].as_u64()), (Some(17), Some(12)), "{robust}");
    assert_eq!(robust["cases"]["actuator-bias"]["success_rate"], 1.0);
    assert_eq!(robust["cases"]["stuck-mu"]["success_rate"], 0.0);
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
    let first = create(&server, robust.clone(), 17).await;
    let abrupt = json!({"designs": ["paper", "robust"], "cases": ["abrupt-mu", "abrupt-T"]});
    let second = create(&server, abrupt, 40).await;
    // The first run flies 17 flights of 60 s: the second is still waiting for it.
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

#[tokio::test(flavor = "multi_thread")]
async fn runs_are_listed_followed_and_cancelled_as_campaigns() {
    let server = Server::default().await;
    let suite = Suite::published();
    let every = suite.select(&[]).unwrap();
    let full = benchmark::count_flights(&suite, &every, &[BenchDesign::Robust], false).unwrap() as u64;
    let long = create(&server, json!({"designs": ["robust"]}), full).await;
    let queued = create(&server, json!({"designs": ["paper"], "reduced": true}), 17).await;
    let short = create(&server, json!({"designs": ["paper"], "reduced": true, "cases": ["nominal"]}), 1).await;
    let follow = {
        let (base, path) = (server.base.clone(), format!("/v1/benchmarks/{long}/events"));
        tokio::spawn(async move { events(&Server::at(base), &path).await })
    };

    // Cancelling a queued run ends it at once, with no flight flown.
    let response = delete(&server, &queued).await;
    assert_eq!(response.status(), StatusCode::ACCEPTED);
    assert_eq!(response.json::<Value>().await.unwrap()["status"], "queued", "the summary at the time of the request");
    let body = run(&server, &queued).await;
    assert_eq!((&body["status"], &body["progress"]), (&json!("cancelled"), &json!({"done": 0, "total": 17})));
    let path = format!("/v1/benchmarks/{queued}/events");
    assert_eq!(events(&server, &path).await, [("end".to_owned(), summary(&body))]);

    // Cancelling the running one: the flights in flight finish, no new one starts.
    wait_for(&server, &long, |b| b["progress"]["done"].as_u64() >= Some(4)).await;
    let response = delete(&server, &long).await;
    assert_eq!(response.status(), StatusCode::ACCEPTED);
    assert_eq!(response.json::<Value>().await.unwrap()["status"], "running");
    let cancelled = wait_for(&server, &long, |b| b["status"] == "cancelled").await;
    let done = cancelled["progress"]["done"].as_u64().unwrap();
    assert!((4..full).contains(&done), "{done} of {full} flights flown");
    assert!(cancelled["report"].is_null(), "{cancelled}");
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert_eq!(run(&server, &long).await["progress"]["done"], done, "no flight starts after the cancel");

    // The events: progress as the flights land, then the final state, as the run reads.
    let seen = follow.await.unwrap();
    assert_eq!(*seen.last().unwrap(), ("end".to_owned(), summary(&cancelled)));
    let flown = progress_done(&seen);
    assert!(flown.windows(2).all(|w| w[0] <= w[1]), "progress only grows: {flown:?}");
    assert!(flown.iter().filter(|&&d| d > 0).count() >= 2, "progress events as flights land: {flown:?}");
    assert!(*flown.last().unwrap() <= done);

    // The next run in the queue flies, and completes with the core's report.
    let (completed, _) = completed(&server, &short).await;
    assert_eq!(completed["report"], core(&[BenchDesign::Paper], &["nominal"], true));
    let path = format!("/v1/benchmarks/{short}/events");
    assert_eq!(events(&server, &path).await, [("end".to_owned(), summary(&completed))]);

    // The list, oldest first, paged as the campaigns'.
    let list: Value = server.get("/v1/benchmarks").await.json().await.unwrap();
    let runs = [&cancelled, &run(&server, &queued).await, &completed].map(summary);
    assert_eq!(list, json!({"total": 3, "offset": 0, "limit": 100, "benchmarks": runs}));
    let page: Value = server.get("/v1/benchmarks?offset=1&limit=1").await.json().await.unwrap();
    assert_eq!(page, json!({"total": 3, "offset": 1, "limit": 1, "benchmarks": [runs[1]]}));
    let bad = problem(
        server.get("/v1/benchmarks?limit=0").await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-parameter"),
    )
    .await;
    assert!(bad["detail"].as_str().unwrap().contains("`limit`"), "{bad}");

    // A stopped run is removed by DELETE, as a stopped campaign; then it is gone.
    assert_eq!(delete(&server, &long).await.status(), StatusCode::NO_CONTENT);
    problem(server.get(&format!("/v1/benchmarks/{long}")).await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    let path = format!("/v1/benchmarks/{long}/events");
    problem(server.get(&path).await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    problem(delete(&server, &long).await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    assert_eq!(server.get("/v1/benchmarks").await.json::<Value>().await.unwrap()["total"], 2);
}

#[tokio::test(flavor = "multi_thread")]
async fn cancelling_needs_the_token_as_creating_does() {
    let server = Server::start(Config { api_token: Some(Secret("t0ken".to_owned())), ..Config::default() }).await;
    let request = json!({"designs": ["robust"], "reduced": true, "cases": ["nominal"]}).to_string();
    let unauthorized = server.post("/v1/benchmarks", &request).await;
    problem(unauthorized, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
    let created = server
        .client
        .post(server.url("/v1/benchmarks"))
        .bearer_auth("t0ken")
        .header("content-type", "application/json")
        .body(request)
        .send()
        .await
        .unwrap();
    assert_eq!(created.status(), StatusCode::ACCEPTED);
    let id = created.json::<Value>().await.unwrap()["id"].as_str().unwrap().to_owned();
    problem(delete(&server, &id).await, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
    // Reads stay open: the list and the run.
    assert_eq!(server.get("/v1/benchmarks").await.json::<Value>().await.unwrap()["benchmarks"][0]["id"], id);
    let url = server.url(&format!("/v1/benchmarks/{id}"));
    let response = server.client.delete(&url).bearer_auth("t0ken").send().await.unwrap();
    assert!([StatusCode::ACCEPTED, StatusCode::NO_CONTENT].contains(&response.status()), "{}", response.status());
}
