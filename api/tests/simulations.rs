//! The paper's results through HTTP: `/v1/simulations` (JSON and CSV) and `/v1/comparisons`.

mod common;

use common::{Config, Server};
use ftc::result::SIGNALS;
use ftc::{SimResult, Status};
use reqwest::StatusCode;
use serde_json::Value;

async fn simulate(server: &Server, body: &str) -> SimResult {
    let response = server.post("/v1/simulations", body).await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()["content-type"], "application/json");
    // Deserializing into f64 columns also proves there is no NaN (it would be null).
    serde_json::from_slice(&response.bytes().await.unwrap()).expect("a Result document")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_paper_preset_meets_the_core_thresholds() {
    let server = Server::default().await;
    let result = simulate(&server, "{}").await;
    assert_eq!(result.status, Status::Completed);
    assert_eq!(result.diverged_at, None);
    assert_eq!(result.time.len(), 60_001, "one sample per 1 ms step, both ends included");
    assert_eq!(result.time.last(), Some(&60.0));
    for (name, ..) in SIGNALS {
        assert_eq!(result.signals.get(name).unwrap().len(), 60_001, "signal {name}");
    }
    let rms = &result.metrics.rms_error;
    assert!(rms.v < 0.002, "RMS e_V {} m/s", rms.v);
    assert!(rms.gamma.to_degrees() < 0.001, "RMS e_gamma {} deg", rms.gamma.to_degrees());
    assert!(rms.chi.to_degrees() < 0.006, "RMS e_chi {} deg", rms.chi.to_degrees());
    let s = &result.metrics.sigma_hat_final;
    assert!((s.t - 1.0).abs() < 0.02 && (s.n - 0.6).abs() < 0.02 && (s.mu - 0.8).abs() < 0.02, "sigma_hat_final {s:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_baseline_loses_track() {
    let server = Server::default().await;
    let result = simulate(&server, r#"{"controller": "baseline", "output_interval": 0.1}"#).await;
    assert_eq!(result.status, Status::Completed);
    assert_eq!(result.time.len(), 601, "output_interval 0.1 s gives 601 samples");
    let rms = &result.metrics.rms_error;
    assert!(rms.v > 10.0, "RMS e_V {} m/s", rms.v);
    assert!(rms.chi.to_degrees() > 2.0, "RMS e_chi {} deg", rms.chi.to_degrees());
    assert_eq!(result.metrics.sigma_hat_final.n, 1.0, "the baseline estimates nothing");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn csv_has_one_header_line_and_one_row_per_sample() {
    let server = Server::default().await;
    let response =
        server.post_with("/v1/simulations", r#"{"output_interval": 0.01}"#, "application/json", Some("text/csv")).await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()["content-type"], "text/csv; charset=utf-8");
    let text = response.text().await.unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let header: Vec<String> =
        std::iter::once("time").chain(SIGNALS.iter().map(|(n, ..)| *n)).map(|n| format!("\"{n}\"")).collect();
    assert_eq!(lines[0], header.join(","));
    assert_eq!(lines.len(), 1 + 6_001, "header plus one row per 10 ms sample");
    for line in &lines[1..] {
        let row: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(row.len(), SIGNALS.len() + 1);
        assert!(row.iter().all(|v| v.is_finite()));
    }
    let last: Vec<f64> = lines[6_001].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(last[0], 60.0);
    assert_eq!(last[1 + 6], 300.0, "r_V is 300 m/s");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn comparisons_show_the_ftc_far_better_than_the_baseline() {
    let server = Server::default().await;
    let response = server.post("/v1/comparisons", r#"{"output_interval": 0.1}"#).await;
    assert_eq!(response.status(), StatusCode::OK);
    let body: Value = response.json().await.unwrap();
    let ftc: SimResult = serde_json::from_value(body["ftc"].clone()).unwrap();
    let baseline: SimResult = serde_json::from_value(body["baseline"].clone()).unwrap();
    assert_eq!((ftc.status, baseline.status), (Status::Completed, Status::Completed));
    let (f, b) = (&ftc.metrics.rms_error, &baseline.metrics.rms_error);
    assert!(f.v < 0.002 && b.v > 10.0, "RMS e_V ftc {} baseline {}", f.v, b.v);
    assert!(f.chi.to_degrees() < 0.006 && b.chi.to_degrees() > 2.0, "RMS e_chi ftc {} baseline {}", f.chi, b.chi);
    let ratios = &body["ratios"]["rms_error"];
    assert_eq!(ratios["V"].as_f64().unwrap(), b.v / f.v);
    assert_eq!(ratios["chi"].as_f64().unwrap(), b.chi / f.chi);
    assert!(ratios["V"].as_f64().unwrap() > 1000.0, "{ratios}");
    assert!(ratios["gamma"].as_f64().unwrap() > 100.0, "{ratios}");
    assert!(ratios["chi"].as_f64().unwrap() > 100.0, "{ratios}");
    let max = &body["ratios"]["max_abs_error"];
    assert_eq!(max["V"].as_f64().unwrap(), baseline.metrics.max_abs_error.v / ftc.metrics.max_abs_error.v);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_diverged_run_is_a_result_without_nan() {
    let server = Server::default().await;
    // W read as a force (`docs/model.md` section 1): the paper's gains drive dF/du singular.
    let result = simulate(&server, r#"{"plant": {"W": 142392.15}, "output_interval": 0.1}"#).await;
    assert_eq!(result.status, Status::Diverged);
    let at = result.diverged_at.expect("diverged_at");
    assert!(at > 0.0 && at < 60.0, "diverged at {at}");
    assert!(result.message.is_some_and(|m| !m.is_empty()));
    assert!(result.time.iter().all(|t| *t <= at));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn presets_list_and_round_trip() {
    let server = Server::default().await;
    let list: Value = server.get("/v1/presets").await.json().await.unwrap();
    let names: Vec<&str> = list.as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names, ftc::preset::names());
    assert!(names.contains(&"robust"), "the robust design is listed from the core presets: {names:?}");

    let response = server.get("/v1/presets/nominal").await;
    assert_eq!(response.status(), StatusCode::OK);
    let mut nominal: Value = response.json().await.unwrap();
    assert_eq!(
        serde_json::from_value::<ftc::Scenario>(nominal.clone()).unwrap(),
        ftc::Scenario::preset("nominal").unwrap()
    );
    nominal["duration"] = 1.0.into();
    let result = simulate(&server, &nominal.to_string()).await;
    assert_eq!(result.status, Status::Completed);
    assert_eq!(result.time.len(), 1_001);
    assert_eq!(
        result.signals.get("sigma_T").unwrap().iter().copied().fold(f64::NAN, f64::min),
        1.0,
        "nominal: no fault"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_names_the_version_and_every_response_has_a_request_id() {
    let server = Server::default().await;
    let response = server.get("/v1/health").await;
    assert_eq!(response.status(), StatusCode::OK);
    assert!(!response.headers()["x-request-id"].is_empty());
    let health: Value = response.json().await.unwrap();
    assert_eq!(health["status"], "ok");
    assert_eq!(health["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(health["workers"], Config::default().workers);
    assert_eq!(health["in_flight"], 0);

    let response = server.client.get(server.url("/v1/health")).header("x-request-id", "abc-123").send().await.unwrap();
    assert_eq!(response.headers()["x-request-id"], "abc-123", "a client's request id is kept");
}
