//! Overload, timeout and graceful shutdown, against the real server.

mod common;

use std::process::{Command, Stdio};

use common::fleet::{ftc_api, listening};
use common::{kind, problem, Config, Server};
use reqwest::StatusCode;
use serde_json::Value;

/// A run of about a second in release: 1,000,000 RK4 steps, little output.
const LONG: &str = r#"{"duration": 100, "step": 0.0001, "output_interval": 1}"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_answers_503_with_retry_after_instead_of_queueing() {
    let server = Server::start(Config { workers: 1, queue: 1, ..Config::default() }).await;
    let (first, second, turned_away) =
        tokio::join!(server.post("/v1/simulations", LONG), server.post("/v1/simulations", LONG), async {
            server.wait_in_flight(2).await;
            let response = server.post("/v1/simulations", r#"{"duration": 1}"#).await;
            assert_eq!(response.headers()["retry-after"], "1");
            problem(response, StatusCode::SERVICE_UNAVAILABLE, &kind("overloaded")).await
        });
    assert!(turned_away["detail"].as_str().unwrap().contains("queue is full"));
    assert_eq!(first.status(), StatusCode::OK, "the running request completes");
    assert_eq!(second.status(), StatusCode::OK, "the queued request completes");
    server.wait_in_flight(0).await;
    assert_eq!(server.post("/v1/simulations", r#"{"duration": 1}"#).await.status(), StatusCode::OK, "free again");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_past_the_timeout_answers_503() {
    let server = Server::start(Config { timeout: 0.05, ..Config::default() }).await;
    let body =
        problem(server.post("/v1/simulations", LONG).await, StatusCode::SERVICE_UNAVAILABLE, &kind("timeout")).await;
    assert!(body["detail"].as_str().unwrap().contains("within 0.05 s"), "{body}");
}

#[test]
fn sigterm_lets_the_request_in_flight_finish() {
    let data = tempfile::tempdir().expect("a temporary directory");
    let mut child = ftc_api()
        .args(["--addr", "127.0.0.1:0", "--data-dir"])
        .arg(data.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("starting ftc-api");
    let base = listening(&mut child);
    assert!(base.starts_with("http://127.0.0.1:"), "{base}");

    let runtime = tokio::runtime::Runtime::new().unwrap();
    let status = runtime.block_on(async {
        let client = reqwest::Client::new();
        let request =
            client.post(format!("{base}/v1/simulations")).header("content-type", "application/json").body(LONG).send();
        let signal = async {
            for _ in 0..3000 {
                let health: Value = client.get(format!("{base}/v1/health")).send().await.unwrap().json().await.unwrap();
                if health["in_flight"] == 1 {
                    break;
                }
                tokio::time::sleep(std::time::Duration::from_millis(10)).await;
            }
            let killed = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
            assert!(killed.success());
        };
        let (response, ()) = tokio::join!(request, signal);
        let response = response.expect("the request in flight is answered");
        let status = response.status();
        let result: ftc::SimResult = response.json().await.unwrap();
        assert_eq!(result.status, ftc::Status::Completed);
        status
    });
    assert_eq!(status, StatusCode::OK);
    let exit = child.wait().unwrap();
    assert!(exit.success(), "ftc-api exits cleanly after SIGTERM: {exit}");
}
