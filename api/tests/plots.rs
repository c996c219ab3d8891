//! `POST /v1/plots`: SVG figures of a posted scenario, against the real server.

mod common;

use std::time::Duration;

use common::hostile::send_and_never_read;
use common::{kind, problem, svg_texts, Config, Server};
use reqwest::StatusCode;
use serde_json::Value;

/// A quick scenario with the sigma_n fault inside its 25 s.
const SCENARIO: &str = r#"{"duration": 25, "output_interval": 0.05}"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_figure_is_an_svg_with_its_title() {
    let server = Server::start(Config::default()).await;
    for (figure, title, legend) in [
        ("tracking", "Tracking: FTC, preset paper", "reference model"),
        ("estimates", "LOE estimates: FTC, preset paper", "estimate σ^"),
        ("controls", "Controls: FTC, preset paper", "limit"),
        ("comparison", "Tracking: FTC vs baseline, preset paper", "baseline (no FTC)"),
    ] {
        let response = server.post(&format!("/v1/plots?figure={figure}"), SCENARIO).await;
        assert_eq!(response.status(), StatusCode::OK, "{figure}");
        assert_eq!(response.headers()["content-type"], "image/svg+xml", "{figure}");
        let texts = svg_texts(&response.text().await.unwrap());
        assert_eq!(texts[0], title, "{figure}");
        assert!(texts.iter().any(|t| t == legend), "{figure}: the legend `{legend}` in {texts:?}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_figure_or_scenario_is_422() {
    let server = Server::start(Config { max_work: 60_000 * 17, ..Config::default() }).await;
    let unknown = problem(
        server.post("/v1/plots?figure=pie", SCENARIO).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-parameter"),
    )
    .await;
    assert!(unknown["detail"].as_str().unwrap().contains("tracking"), "the known figures are named: {unknown}");
    problem(server.post("/v1/plots", SCENARIO).await, StatusCode::UNPROCESSABLE_ENTITY, &kind("invalid-parameter"))
        .await;
    let invalid = problem(
        server.post("/v1/plots?figure=tracking", r#"{"step": -0.001}"#).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-scenario"),
    )
    .await;
    assert_eq!(invalid["field"], "/step");
    // The paper fits the budget once; the comparison flies it twice.
    assert_eq!(server.post("/v1/plots?figure=controls", "{}").await.status(), StatusCode::OK);
    let budget = problem(
        server.post("/v1/plots?figure=comparison", "{}").await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("compute-budget"),
    )
    .await;
    assert_eq!(budget["limit"], 60_000 * 17);
    problem(
        server.post_with("/v1/plots?figure=tracking", "{}", "text/plain", None).await,
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
        &kind("unsupported-media-type"),
    )
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_figure_holds_response_memory_for_the_results_it_draws() {
    let server = Server::start(Config { response_memory: 24 << 20, write_timeout: 3.0, ..Config::default() }).await;
    // A full-resolution run (60,003 samples of 29 values and the chunks: 17 MB) holds its
    // share of the 24 MiB while its client does not read.
    let unread = send_and_never_read(
        server.base.strip_prefix("http://").unwrap().parse().unwrap(),
        2,
        "/v1/simulations",
        "application/json",
    )
    .await;
    let mut health: Value = server.get("/v1/health").await.json().await.unwrap();
    while health["response_memory"] == 0 {
        tokio::time::sleep(Duration::from_millis(20)).await;
        health = server.get("/v1/health").await.json().await.unwrap();
    }
    let figure = |interval: f64| {
        let body = format!(r#"{{"output_interval": {interval}}}"#);
        let server = &server;
        async move { server.post("/v1/plots?figure=tracking", &body).await }
    };
    let full = figure(0.001).await;
    let body = problem(full, StatusCode::SERVICE_UNAVAILABLE, &kind("overloaded")).await;
    assert!(body["detail"].as_str().unwrap().contains("retry"), "{body}");
    // Drawn from 601 samples the figure needs little, and is drawn meanwhile.
    let coarse = figure(0.1).await;
    assert_eq!(coarse.status(), StatusCode::OK);
    assert!(coarse.text().await.unwrap().starts_with("<svg"));
    // Once the unread response is closed at the write timeout, the full figure is drawn.
    drop(unread);
    tokio::time::sleep(Duration::from_secs(4)).await;
    let full = figure(0.001).await;
    assert_eq!(full.status(), StatusCode::OK);
    assert!(full.text().await.unwrap().ends_with("</svg>\n"));
    let health: Value = server.get("/v1/health").await.json().await.unwrap();
    assert_eq!(health["response_memory"], 0, "given back after the last byte: {health}");
}
