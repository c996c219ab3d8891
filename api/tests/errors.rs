//! Every error answers `application/problem+json` with the right status, naming the field.

mod common;

use common::{kind, problem, Config, Server};
use reqwest::StatusCode;

/// POSTs `body` to both scenario endpoints and checks the problem each answers.
async fn rejects(server: &Server, body: &str, status: StatusCode, slug: &str, field: &str) {
    for path in ["/v1/simulations", "/v1/comparisons"] {
        let body = problem(server.post(path, body).await, status, &kind(slug)).await;
        assert_eq!(body["field"], field, "{path}: {body}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_json_is_a_400_naming_where_it_broke() {
    let server = Server::default().await;
    rejects(&server, r#"{"gains": {"P": [0.3, 1800"#, StatusCode::BAD_REQUEST, "malformed-json", "/gains/P").await;
    rejects(&server, "{} trailing", StatusCode::BAD_REQUEST, "malformed-json", "").await;
    let body =
        problem(server.post("/v1/simulations", "").await, StatusCode::BAD_REQUEST, &kind("malformed-json")).await;
    assert!(body["detail"].as_str().unwrap().contains("EOF"), "{body}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unknown_fields_are_422_naming_the_field() {
    let server = Server::default().await;
    rejects(&server, r#"{"warp": 9}"#, StatusCode::UNPROCESSABLE_ENTITY, "invalid-scenario", "/warp").await;
    rejects(&server, r#"{"gains": {"Q": 1}}"#, StatusCode::UNPROCESSABLE_ENTITY, "invalid-scenario", "/gains/Q").await;
    rejects(
        &server,
        r#"{"faults": {"T": {"ramp": 1}}}"#,
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-scenario",
        "/faults/T",
    )
    .await;
    let body = problem(
        server.post("/v1/simulations", r#"{"warp": 9}"#).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-scenario"),
    )
    .await;
    assert!(body["detail"].as_str().unwrap().contains("expected one of"), "{body}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn out_of_range_and_mistyped_values_are_422_naming_the_field() {
    let server = Server::default().await;
    for (body, field) in [
        (r#"{"step": -0.001}"#, "/step"),
        (r#"{"gains": {"P": [0.3, "a", 1]}}"#, "/gains/P/1"),
        (r#"{"gains": {"sigma_min": [0.0, 0.2, 0.2]}}"#, "/gains/sigma_min/0"),
        (r#"{"initial": {"gamma": 2}}"#, "/initial/gamma"),
        (r#"{"preset": "moon"}"#, "/preset"),
        (r#"{"controller": "pid"}"#, "/controller"),
        (r#"{"duration": 1e7}"#, "/duration"),
        ("[1]", ""),
    ] {
        rejects(&server, body, StatusCode::UNPROCESSABLE_ENTITY, "invalid-scenario", field).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn non_finite_numbers_are_422_naming_the_field() {
    let server = Server::default().await;
    rejects(
        &server,
        r#"{"initial": {"V": 1e999}}"#,
        StatusCode::UNPROCESSABLE_ENTITY,
        "non-finite-number",
        "/initial/V",
    )
    .await;
    rejects(
        &server,
        r#"{"gains": {"P": [0.3, -1e400, 1]}}"#,
        StatusCode::UNPROCESSABLE_ENTITY,
        "non-finite-number",
        "/gains/P/1",
    )
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_compute_budget_is_a_422_that_names_the_limit() {
    let server = Server::start(Config { max_work: 2_000_000, ..Config::default() }).await;
    // 200 s at 1 ms: 200,000 steps x 17 states.
    let body = problem(
        server.post("/v1/simulations", r#"{"duration": 200, "output_interval": 0.1}"#).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("compute-budget"),
    )
    .await;
    assert_eq!(body["limit"], 2_000_000);
    assert_eq!(body["field"], "/duration");
    assert!(body["detail"].as_str().unwrap().contains("3400000 state-steps"), "{body}");
    // A comparison is two runs: the paper (2 x 1,020,000) no longer fits, one run does.
    let body =
        problem(server.post("/v1/comparisons", "{}").await, StatusCode::UNPROCESSABLE_ENTITY, &kind("compute-budget"))
            .await;
    assert!(body["detail"].as_str().unwrap().contains("2040000 state-steps"), "{body}");
    assert_eq!(server.post("/v1/simulations", r#"{"output_interval": 1}"#).await.status(), StatusCode::OK);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bodies_over_the_limit_are_413() {
    let server = Server::start(Config { body_limit: 1024, ..Config::default() }).await;
    let big = format!(r#"{{"faults": {{"T": {{"points": [{}[0, 1]]}}}}}}"#, "[0, 1], ".repeat(200));
    assert!(big.len() > 1024);
    let body =
        problem(server.post("/v1/simulations", &big).await, StatusCode::PAYLOAD_TOO_LARGE, &kind("body-too-large"))
            .await;
    assert_eq!(body["limit"], 1024);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn media_types_are_checked() {
    let server = Server::default().await;
    problem(
        server.post_with("/v1/simulations", "{}", "text/plain", None).await,
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
        &kind("unsupported-media-type"),
    )
    .await;
    let response = server.client.post(server.url("/v1/simulations")).body("{}").send().await.unwrap();
    problem(response, StatusCode::UNSUPPORTED_MEDIA_TYPE, &kind("unsupported-media-type")).await;
    problem(
        server.post_with("/v1/simulations", "{}", "application/json", Some("image/png")).await,
        StatusCode::NOT_ACCEPTABLE,
        &kind("not-acceptable"),
    )
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unknown_things_are_404_and_wrong_methods_405() {
    let server = Server::default().await;
    let body = problem(server.get("/v1/presets/moon").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    assert!(body["detail"].as_str().unwrap().contains("paper-sampled"), "lists the presets: {body}");
    problem(server.get("/v2/anything").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    let response = server.get("/v1/simulations").await;
    assert_eq!(response.headers()["allow"], "POST");
    problem(response, StatusCode::METHOD_NOT_ALLOWED, "about:blank").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn fmus_are_served_when_built_and_explained_when_not() {
    let dir = std::env::temp_dir().join(format!("ftc-api-fmus-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("UavPlant.fmu"), b"PK\x03\x04 a stand-in archive").unwrap();
    let server = Server::start(Config { fmu_dir: dir.clone(), ..Config::default() }).await;

    let response = server.get("/v1/fmus/UavPlant").await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()["content-type"], "application/octet-stream");
    assert_eq!(response.headers()["content-disposition"], "attachment; filename=\"UavPlant.fmu\"");
    assert_eq!(&response.bytes().await.unwrap()[..], b"PK\x03\x04 a stand-in archive");

    let body = problem(server.get("/v1/fmus/FtcController").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    assert!(body["detail"].as_str().unwrap().contains("cargo run --release -p ftc-fmu"), "{body}");
    let body = problem(server.get("/v1/fmus/ClosedLoop").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    assert!(body["detail"].as_str().unwrap().contains("ClosedLoop.ssp is not available"), "{body}");
    let body = problem(server.get("/v1/fmus/Other").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    assert!(body["detail"].as_str().unwrap().contains("FtcController, UavPlant, ClosedLoop"), "{body}");

    // FMI 3.0 on request, from target/fmu/fmi3.
    std::fs::create_dir_all(dir.join("fmi3")).unwrap();
    std::fs::write(dir.join("fmi3").join("UavPlant.fmu"), b"PK\x03\x04 the FMI 3.0 stand-in").unwrap();
    let response = server.get("/v1/fmus/UavPlant?fmi_version=3").await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()["content-disposition"], "attachment; filename=\"UavPlant.fmu\"");
    assert_eq!(&response.bytes().await.unwrap()[..], b"PK\x03\x04 the FMI 3.0 stand-in");
    assert_eq!(
        &server.get("/v1/fmus/UavPlant?fmi_version=2").await.bytes().await.unwrap()[..],
        b"PK\x03\x04 a stand-in archive"
    );
    let body =
        problem(server.get("/v1/fmus/FtcController?fmi_version=3").await, StatusCode::NOT_FOUND, &kind("not-found"))
            .await;
    assert!(body["detail"].as_str().unwrap().contains("FMI 3.0"), "{body}");
    let body = problem(
        server.get("/v1/fmus/UavPlant?fmi_version=4").await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-parameter"),
    )
    .await;
    assert!(body["detail"].as_str().unwrap().contains("fmi_version"), "{body}");

    std::fs::write(dir.join("ClosedLoop.ssp"), b"PK\x03\x04 a stand-in SSP").unwrap();
    let response = server.get("/v1/fmus/ClosedLoop").await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()["content-type"], "application/x-ssp-package");
    assert_eq!(response.headers()["content-disposition"], "attachment; filename=\"ClosedLoop.ssp\"");
    assert_eq!(&response.bytes().await.unwrap()[..], b"PK\x03\x04 a stand-in SSP");
    std::fs::remove_dir_all(dir).unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn errors_speak_the_clients_terms_and_repeat_little_of_the_input() {
    let server = Server::default().await;
    let rust_names = ["usize", "u64", "struct", "Failed to deserialize"];
    let terms = |body: &serde_json::Value| {
        let detail = body["detail"].as_str().unwrap().to_owned();
        assert!(!rust_names.iter().any(|name| detail.contains(name)), "Rust terms in {body}");
        detail
    };
    let campaign = |doc: &'static str| server.post("/v1/campaigns", doc);
    let body =
        problem(campaign(r#"{"samples": 1e30}"#).await, StatusCode::UNPROCESSABLE_ENTITY, &kind("invalid-campaign"))
            .await;
    assert!(terms(&body).contains("a whole number >= 0") && body["field"] == "/samples", "{body}");
    let body =
        problem(campaign(r#"{"seed": -1}"#).await, StatusCode::UNPROCESSABLE_ENTITY, &kind("invalid-campaign")).await;
    assert!(terms(&body).contains("a whole number >= 0") && body["field"] == "/seed", "{body}");
    let body = problem(
        server.post("/v1/simulations", r#"{"gains": "strong"}"#).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-scenario"),
    )
    .await;
    assert!(terms(&body).contains("expected an object"), "{body}");
    let body = problem(
        server.get("/v1/campaigns?offset=-1").await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-parameter"),
    )
    .await;
    assert!(terms(&body).contains("offset"), "{body}");
    // A tiny number is repeated in exponent form, not as 300 digits.
    let body = problem(
        server.post("/v1/simulations", r#"{"solver": "dopri5", "rtol": 1e-300}"#).await,
        StatusCode::UNPROCESSABLE_ENTITY,
        &kind("invalid-scenario"),
    )
    .await;
    assert!(terms(&body).ends_with("got 1e-300"), "{body}");
    // A 5 KB name is repeated cut short.
    let long = "N".repeat(5_000);
    let body = problem(server.get(&format!("/v1/fmus/{long}")).await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    assert!(body["detail"].as_str().unwrap().len() < 300, "{body}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn long_targets_and_large_headers_are_problems_too() {
    let server = Server::default().await;
    let target = format!("/v1/presets?{}", "x".repeat(9000));
    let body = problem(server.get(&target).await, StatusCode::URI_TOO_LONG, "about:blank").await;
    assert_eq!(body["limit"], 8192, "{body}");
    let large = server.client.get(server.url("/v1/presets")).header("x-padding", "p".repeat(20_000)).send().await;
    let body = problem(large.unwrap(), StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE, "about:blank").await;
    assert_eq!(body["limit"], 16384, "{body}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_body_announced_over_the_limit_is_refused_before_it_is_sent() {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let server = Server::default().await;
    let mut stream = tokio::net::TcpStream::connect(server.base.strip_prefix("http://").unwrap()).await.unwrap();
    let head = "POST /v1/simulations HTTP/1.1\r\nhost: ftc\r\ncontent-type: application/json\r\ncontent-length: 100000000\r\n\r\n";
    stream.write_all(head.as_bytes()).await.unwrap();
    let mut answer = vec![0; 4096];
    // No byte of the body is sent: the answer must come anyway, and soon (the request timeout is 65 s).
    let n = tokio::time::timeout(std::time::Duration::from_secs(5), stream.read(&mut answer))
        .await
        .expect("an answer before the body")
        .unwrap();
    let answer = String::from_utf8_lossy(&answer[..n]);
    assert!(answer.starts_with("HTTP/1.1 413"), "{answer}");
    assert!(answer.contains("application/problem+json") && answer.contains(&kind("body-too-large")), "{answer}");
}
