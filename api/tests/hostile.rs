//! Clients that do not read, and clients that want the whole pool, against the real server.

mod common;

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use common::hostile::{rss_mb, send_and_never_read, KINDS};
use common::{kind, problem, Config, Server};
use ftc_api::config::Secret;
use reqwest::StatusCode;
use serde_json::Value;
use tokio::io::AsyncReadExt;

fn address(server: &Server) -> SocketAddr {
    server.base.strip_prefix("http://").unwrap().parse().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn clients_that_do_not_read_hold_bounded_memory_and_are_closed_at_the_write_timeout() {
    let write_timeout = 6.0;
    let idle_timeout = 9.0;
    let server = Server::start(Config { write_timeout, idle_timeout, client_limit: 0, ..Config::default() }).await;
    let before = rss_mb();
    let started = Instant::now();
    let mut sockets = Vec::new();
    // 100 clients of each kind, from 100 addresses (no per-client limit in the way).
    for i in 0..400 {
        let (path, accept) = KINDS[i % KINDS.len()];
        sockets.push(send_and_never_read(address(&server), 2 + (i / KINDS.len()) as u8, path, accept).await);
    }
    // While they hold on: the service answers, its memory stays bounded, and once their
    // runs have computed they wait without a worker (paused, not buffered), so a small
    // simulation is served.
    let mut peak = rss_mb();
    let (mut paused, mut served) = (false, 0);
    while started.elapsed() < Duration::from_secs_f64(write_timeout - 0.5) {
        peak = peak.max(rss_mb());
        let health: Value = server.get("/v1/health").await.json().await.unwrap();
        assert_eq!(health["status"], "ok");
        paused |= health["in_flight"] == 0;
        if paused {
            let small = server.post("/v1/simulations", r#"{"duration": 1, "output_interval": 0.1}"#).await;
            assert_eq!(small.status(), StatusCode::OK, "a small simulation is answered meanwhile");
            served += 1;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(served >= 5, "{served} small simulations served while the runs were paused");
    assert!(paused, "the runs of the clients that do not read wait without a worker");
    assert!(peak - before < 250.0, "400 clients that do not read grow the memory by {:.0} MB", peak - before);
    assert!(peak < 300.0, "peak RSS {peak:.0} MB");
    // Every answered connection is closed at the write timeout (its memory given back), the
    // body cut short; the turned-away ones (503, read in full) at the idle timeout.
    let deadline = started + Duration::from_secs_f64(idle_timeout + 3.0);
    loop {
        let health: Value = server.get("/v1/health").await.json().await.unwrap();
        if health["response_memory"] == 0 {
            break;
        }
        assert!(Instant::now() < deadline, "responses still held {:?} after the requests: {health}", started.elapsed());
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let (mut cut, mut turned_away) = (0, 0);
    for mut socket in sockets {
        let mut received = Vec::new();
        let read = tokio::time::timeout_at(deadline.into(), socket.read_to_end(&mut received)).await;
        assert!(read.is_ok(), "a connection is still open {:?} after the requests", started.elapsed());
        let head = String::from_utf8_lossy(&received[..received.len().min(12)]).into_owned();
        match head.as_str() {
            "HTTP/1.1 200" => {
                assert!(!received.ends_with(b"\r\n0\r\n\r\n"), "a body sent in full to a client that did not read");
                cut += 1;
            }
            "HTTP/1.1 503" => turned_away += 1,
            other => panic!("unexpected answer {other:?}"),
        }
    }
    assert!(cut >= 4, "{cut} answered and cut, {turned_away} turned away");
    assert_eq!(cut + turned_away, 400);
    // Everything reserved is free again: a full-resolution comparison fits.
    let comparison = server.post("/v1/comparisons", "{}").await;
    assert_eq!(comparison.status(), StatusCode::OK);
    comparison.bytes().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_figure_holds_response_memory_for_the_results_it_draws() {
    let server = Server::start(Config { response_memory: 24 << 20, write_timeout: 3.0, ..Config::default() }).await;
    // A full-resolution run (60,003 samples of 29 values and the chunks: 17 MB) holds its
    // share of the 24 MiB while its client does not read.
    let unread = send_and_never_read(address(&server), 2, "/v1/simulations", "application/json").await;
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

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_client_cannot_take_the_pool() {
    let server = Server::start(Config { workers: 2, queue: 8, client_limit: 3, ..Config::default() }).await;
    let mut greedy = Vec::new();
    for _ in 0..3 {
        greedy.push(send_and_never_read(address(&server), 2, "/v1/simulations", "application/json").await);
    }
    // Each of the three holds its place until its last byte, which never goes.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let fourth = send_and_never_read(address(&server), 2, "/v1/simulations", "application/json").await;
    let mut answer = vec![0; 4096];
    let mut fourth = fourth;
    let n = tokio::time::timeout(Duration::from_secs(10), fourth.read(&mut answer)).await.unwrap().unwrap();
    let answer = String::from_utf8_lossy(&answer[..n]);
    assert!(answer.starts_with("HTTP/1.1 429"), "{answer}");
    assert!(answer.contains("retry-after: 1") && answer.contains(&kind("too-many-requests")), "{answer}");
    // Another client (127.0.0.1) is served.
    assert_eq!(server.post("/v1/simulations", r#"{"duration": 1}"#).await.status(), StatusCode::OK);
    drop(greedy);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_api_token_compute_the_computations_need_the_token() {
    let token = Secret("t0ken".to_owned());
    let server = Server::start(Config { api_token: Some(token), api_token_compute: true, ..Config::default() }).await;
    for path in ["/v1/simulations", "/v1/comparisons", "/v1/plots?figure=tracking"] {
        problem(server.post(path, r#"{"duration": 1}"#).await, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
        let with = server
            .client
            .post(server.url(path))
            .header("content-type", "application/json")
            .header("authorization", "bearer t0ken")
            .body(r#"{"duration": 1}"#)
            .send()
            .await
            .unwrap();
        assert_eq!(with.status(), StatusCode::OK, "{path} with the token (lowercase scheme)");
    }
    assert_eq!(server.get("/v1/presets").await.status(), StatusCode::OK, "reads stay open");
}
