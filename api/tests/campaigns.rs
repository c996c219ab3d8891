//! `/v1/campaigns` against the real server: the job lifecycle, paging, CSV, events, cancel,
//! restart survival with the SQLite store, limits, and the campaign figure.

mod common;

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use common::{
    campaign, campaign_csv, create, events, kind, problem, progress_done, status_is, svg_texts, wait_for, Config,
    Server,
};
use reqwest::StatusCode;
use serde_json::Value;

use ftc::campaign::{self, Aggregates, CampaignPlan, CampaignSpec};

/// 12 quick cases (10 s each): the onset of the sigma_n fault drawn, two controllers, and a
/// gain that makes a third of the cases invalid.
const SMALL: &str = r#"{"scenario": {"duration": 10, "output_interval": 0.01},
    "variations": [{"path": ["/faults/n/points/1/0", "/faults/n/points/2/0"], "uniform": [2, 8]},
                   {"path": "/controller", "values": ["ftc", "baseline"]},
                   {"path": "/gains/zeta", "values": [30, 50, -1]}],
    "samples": 2, "seed": 7, "success": {"max_rms_error": {"chi": 0.002}}}"#;

/// `n` cases of 10 s.
fn many(n: usize) -> String {
    format!(
        r#"{{"scenario": {{"duration": 10}}, "variations": [{{"path": "/gains/zeta", "uniform": [40, 60]}}], "samples": {n}, "seed": 1}}"#
    )
}

/// Every case of `spec`, run in-process with the core.
fn in_process(spec: &str) -> Vec<ftc::campaign::CaseOutcome> {
    let plan = CampaignPlan::new(&serde_json::from_str::<CampaignSpec>(spec).unwrap()).unwrap();
    campaign::run(&plan, &(0..plan.len()).collect::<Vec<_>>(), Some(2), &AtomicBool::new(false), |_| {})
}

/// `served` equals `expected` up to the last bits of a double that a JSON round trip may change.
fn assert_close(served: &Value, expected: &Value, at: &str) {
    match (served, expected) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!((a - b).abs() <= 1e-12 * a.abs().max(b.abs()), "{at}: {a} != {b}");
        }
        (Value::Object(a), Value::Object(b)) => {
            assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "{at}");
            for (key, value) in a {
                assert_close(value, &b[key], &format!("{at}/{key}"));
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            assert_eq!(a.len(), b.len(), "{at}");
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                assert_close(x, y, &format!("{at}/{i}"));
            }
        }
        _ => assert_eq!(served, expected, "{at}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_completes_with_the_cases_and_aggregates_of_the_core() {
    let server = Server::start(Config::default()).await;
    let id = create(&server, SMALL).await;
    let body = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(body["progress"], serde_json::json!({"done": 12, "total": 12}));

    let expected = in_process(SMALL);
    let aggregates = Aggregates::of(&expected);
    assert_eq!((aggregates.finished, aggregates.invalid), (12, 4));
    assert_close(&body["aggregates"], &serde_json::to_value(&aggregates).unwrap(), "/aggregates");
    assert_eq!(body["aggregates"]["success_rate"], aggregates.success_rate);
    assert_eq!(body["aggregates"]["successes"], aggregates.successes);
    assert_close(&body["cases"], &serde_json::to_value(&expected).unwrap(), "/cases");
    assert_eq!(body["spec"], serde_json::to_value(serde_json::from_str::<CampaignSpec>(SMALL).unwrap()).unwrap());

    // Paging: the page holds cases 5..9, the aggregates stay those of all cases.
    let page: Value = server.get(&format!("/v1/campaigns/{id}?offset=5&limit=4")).await.json().await.unwrap();
    let indices: Vec<u64> = page["cases"].as_array().unwrap().iter().map(|c| c["index"].as_u64().unwrap()).collect();
    assert_eq!(indices, [5, 6, 7, 8]);
    assert_eq!((page["offset"].as_u64(), page["limit"].as_u64()), (Some(5), Some(4)));
    assert_eq!(page["aggregates"], body["aggregates"]);
    let default_page: Value = server.get(&format!("/v1/campaigns/{id}")).await.json().await.unwrap();
    assert_eq!((default_page["limit"].as_u64(), default_page["cases"].as_array().unwrap().len()), (Some(100), 12));
    for query in ["limit=0", "limit=1001", "offset=-1", "limit=many"] {
        problem(
            server.get(&format!("/v1/campaigns/{id}?{query}")).await,
            StatusCode::UNPROCESSABLE_ENTITY,
            &kind("invalid-parameter"),
        )
        .await;
    }

    // CSV: a header and one row per case, as the core writes them.
    let response = campaign_csv(&server, &id).await;
    assert_eq!(response.headers()["content-type"], "text/csv; charset=utf-8");
    let csv = response.text().await.unwrap();
    let mut core_csv = Vec::new();
    campaign::write_csv(&expected, &mut core_csv).unwrap();
    let core_csv = String::from_utf8(core_csv).unwrap();
    assert_eq!(csv.lines().count(), 13);
    assert_eq!(csv.lines().next(), core_csv.lines().next());
    let first_columns = |text: &str| {
        text.lines().skip(1).map(|l| l.split(',').take(3).collect::<Vec<_>>().join(",")).collect::<Vec<_>>()
    };
    assert_eq!(first_columns(&csv), first_columns(&core_csv));
    assert!(csv.lines().nth(1).unwrap().starts_with("0,"), "{csv}");

    // The list, the campaign figure, and what a completed campaign refuses.
    let list: Value = server.get("/v1/campaigns").await.json().await.unwrap();
    assert_eq!((list["total"].as_u64(), list["campaigns"][0]["id"].as_str()), (Some(1), Some(id.as_str())));
    let plot = server.get(&format!("/v1/campaigns/{id}/plot?metric=rms_error.chi")).await;
    assert_eq!((plot.status(), plot.headers()["content-type"].to_str().unwrap()), (StatusCode::OK, "image/svg+xml"));
    let texts = svg_texts(&plot.text().await.unwrap());
    assert_eq!(texts[0], format!("Campaign: {} of 8 cases succeed (4 not shown)", aggregates.successes));
    assert!(texts.iter().any(|t| t == "/faults/n/points/1/0"), "the first variation on the x axis: {texts:?}");
    let other = svg_texts(
        &server.get(&format!("/v1/campaigns/{id}/plot?parameter=/gains/zeta&metric=iae.V")).await.text().await.unwrap(),
    );
    assert!(other.iter().any(|t| t == "/gains/zeta") && other.iter().any(|t| t.starts_with("IAE e_V")), "{other:?}");
    problem(
        server.get(&format!("/v1/campaigns/{id}/plot?metric=rms.chi")).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-parameter"),
    )
    .await;
    problem(
        server.get(&format!("/v1/campaigns/{id}/plot?parameter=/controller")).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("figure"),
    )
    .await;
    problem(server.post(&format!("/v1/campaigns/{id}/resume"), "").await, StatusCode::CONFLICT, &kind("conflict"))
        .await;

    // DELETE of a stopped campaign removes it.
    let deleted = server.client.delete(server.url(&format!("/v1/campaigns/{id}"))).send().await.unwrap();
    assert_eq!(deleted.status(), StatusCode::NO_CONTENT);
    problem(server.get(&format!("/v1/campaigns/{id}")).await, StatusCode::NOT_FOUND, &kind("not-found")).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn events_deliver_the_progress_and_end_with_the_final_status() {
    let server = Server::start(Config::default()).await;
    let id = create(&server, &many(60)).await;
    let seen = events(&server, &format!("/v1/campaigns/{id}/events")).await;
    let (last, rest) = seen.split_last().unwrap();
    assert_eq!(last.0, "end");
    assert_eq!((last.1["id"].as_str(), &last.1["status"]), (Some(id.as_str()), &Value::from("completed")));
    assert_eq!(last.1["progress"], serde_json::json!({"done": 60, "total": 60}));
    assert!(!rest.is_empty(), "progress before the end");
    let done = progress_done(&seen);
    assert!(done.windows(2).all(|w| w[0] <= w[1]) && *done.last().unwrap() <= 60, "progress only grows: {done:?}");
    // A stopped campaign answers its end at once.
    assert_eq!(events(&server, &format!("/v1/campaigns/{id}/events")).await, [("end".to_owned(), last.1.clone())]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_stops_a_large_campaign_within_a_second_and_keeps_its_cases() {
    let server = Server::start(Config::default()).await;
    let id = create(&server, &many(2000)).await;
    wait_for(&server, &id, |body| body["progress"]["done"].as_u64() >= Some(5)).await;
    let asked = Instant::now();
    let response = server.client.delete(server.url(&format!("/v1/campaigns/{id}"))).send().await.unwrap();
    assert_eq!(response.status(), StatusCode::ACCEPTED);
    let cancelled = wait_for(&server, &id, status_is("cancelled")).await;
    assert!(asked.elapsed() < Duration::from_secs(1), "cancelled after {:?}", asked.elapsed());
    let done = cancelled["progress"]["done"].as_u64().unwrap();
    assert!((5..2000).contains(&done), "{done} cases finished");
    assert_eq!(cancelled["cases"].as_array().unwrap().len() as u64, done.min(1000), "the finished cases are kept");
    assert_eq!(cancelled["aggregates"]["finished"], done);
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert_eq!(campaign(&server, &id).await["progress"]["done"], done, "no case starts after the cancel");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_restart_keeps_the_finished_cases_and_resume_runs_the_missing_ones() {
    let dir = tempfile::tempdir().unwrap();
    let config = || Config { data_dir: dir.path().to_owned(), ..Config::default() };
    let spec = many(400);
    let server = Server::start(config()).await;
    let id = create(&server, &spec).await;
    wait_for(&server, &id, |body| body["progress"]["done"].as_u64() >= Some(10)).await;
    server.shutdown().await;
    assert!(dir.path().join("campaigns.sqlite").is_file());

    let server = Server::start(config()).await;
    let interrupted = campaign(&server, &id).await;
    assert_eq!(interrupted["status"], "interrupted");
    let done = interrupted["progress"]["done"].as_u64().unwrap();
    assert!((10..400).contains(&done), "{done} cases finished before the shutdown");
    assert_eq!(interrupted["cases"].as_array().unwrap().len() as u64, done);
    let list: Value = server.get("/v1/campaigns").await.json().await.unwrap();
    assert_eq!(list["campaigns"][0]["status"], "interrupted");

    let response = server.post(&format!("/v1/campaigns/{id}/resume"), "").await;
    assert_eq!(response.status(), StatusCode::ACCEPTED);
    assert_eq!(response.headers()["location"].to_str().unwrap(), format!("/v1/campaigns/{id}"));
    let resumed: Value = response.json().await.unwrap();
    assert_eq!((&resumed["status"], resumed["progress"]["done"].as_u64()), (&Value::from("queued"), Some(done)));
    let completed = wait_for(&server, &id, status_is("completed")).await;
    let cases = completed["cases"].as_array().unwrap();
    assert_eq!(cases.iter().map(|c| c["index"].as_u64().unwrap()).collect::<Vec<_>>(), (0..400).collect::<Vec<_>>());
    for before in interrupted["cases"].as_array().unwrap() {
        let index = before["index"].as_u64().unwrap() as usize;
        assert_eq!(&cases[index], before, "case {index}, finished before the shutdown, is kept as it was");
    }
    let plan = CampaignPlan::new(&serde_json::from_str(&spec).unwrap()).unwrap();
    for case in cases {
        let index = case["index"].as_u64().unwrap() as usize;
        assert_close(&case["parameters"]["/gains/zeta"], &plan.case(index).parameters[0].1, &format!("case {index}"));
        assert_eq!(case["status"], "completed");
    }
    assert_eq!(completed["aggregates"]["finished"], 400);
}

/// POSTs `body` and checks the 422 problem of type `slug`.
async fn rejected(server: &Server, body: &str, slug: &str) -> Value {
    problem(server.post("/v1/campaigns", body).await, StatusCode::UNPROCESSABLE_ENTITY, &kind(slug)).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn invalid_campaigns_and_limits_answer_422_naming_the_field() {
    let server =
        Server::start(Config { max_campaign_cases: Some(4), max_campaigns: 1, max_work: 100_000, ..Config::default() })
            .await;
    let body =
        rejected(&server, r#"{"variations": [{"path": "/gains/nope", "values": [1]}]}"#, "invalid-campaign").await;
    assert_eq!(body["field"], "/variations/0/path");
    assert_eq!(rejected(&server, r#"{"samples": "many"}"#, "invalid-campaign").await["field"], "/samples");
    assert_eq!(rejected(&server, r#"{"scenario": {"step": -1}}"#, "invalid-campaign").await["field"], "/scenario/step");
    let grid = r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "values": [1, 2, 3, 4, 5]}]}"#;
    let too_many = rejected(&server, grid, "limit").await;
    assert_eq!((too_many["field"].as_str(), too_many["limit"].as_u64()), (Some("/variations"), Some(4)));
    let drawn =
        r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "uniform": [1, 2]}], "samples": 5}"#;
    assert_eq!(rejected(&server, drawn, "limit").await["field"], "/samples");
    let long = rejected(&server, r#"{"scenario": {"duration": 10}}"#, "limit").await;
    assert_eq!((long["field"].as_str(), long["limit"].as_u64()), (Some("/scenario/duration"), Some(100_000)));
    // The budget holds for every case, not only the base: a grid value, a bound of a draw.
    let finer = r#"{"scenario": {"duration": 1}, "variations": [{"path": ["/step", "/comm_step"], "values": [0.001, 0.0001]}]}"#;
    let finer = rejected(&server, finer, "limit").await;
    assert_eq!((finer["field"].as_str(), finer["limit"].as_u64()), (Some("/variations/0"), Some(100_000)), "{finer}");
    assert!(finer["detail"].as_str().unwrap().contains("170000 state-steps"), "{finer}");
    let longer =
        r#"{"scenario": {"duration": 1}, "variations": [{"path": "/duration", "uniform": [1, 10]}], "samples": 2}"#;
    assert_eq!(rejected(&server, longer, "limit").await["field"], "/variations/0");
    let unbounded = r#"{"scenario": {"duration": 1}, "variations": [{"path": "/duration", "normal": {"mean": 1, "sd": 0.1}}], "samples": 2}"#;
    assert_eq!(rejected(&server, unbounded, "invalid-campaign").await["field"], "/variations/0/normal");
    // A variation of the preset would change nothing: the preset is applied before it.
    let preset = r#"{"scenario": {}, "variations": [{"path": "/preset", "values": ["robust", "../x"]}], "seed": 1}"#;
    let preset = rejected(&server, preset, "invalid-campaign").await;
    assert_eq!(preset["field"], "/variations/0/path", "{preset}");
    assert!(preset["detail"].as_str().unwrap().contains("`/preset` is applied before the variations"), "{preset}");
    problem(server.post("/v1/campaigns", "{\"scenario\": ").await, StatusCode::BAD_REQUEST, &kind("malformed-json"))
        .await;

    let short = r#"{"scenario": {"duration": 1}}"#;
    let id = create(&server, short).await;
    let full = rejected(&server, short, "limit").await;
    assert_eq!((full["limit"].as_u64(), full.get("field")), (Some(1), None), "{full}");
    wait_for(&server, &id, status_is("completed")).await;

    for path in ["/v1/campaigns/nope", "/v1/campaigns/nope/events", "/v1/campaigns/nope/plot"] {
        problem(server.get(path).await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    }
    problem(server.post("/v1/campaigns/nope/resume", "").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
}
