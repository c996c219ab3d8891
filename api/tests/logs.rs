//! What the log says, as an operator reads it: a 500 keeps its cause in the log under the
//! request id and out of the answer; a 503 (the service protecting itself) is a warning,
//! not an error.

mod common;

use std::io::Read;
use std::process::{Child, Stdio};
use std::time::Duration;

use common::fleet::{serve, terminate};
use common::{kind, problem, Server};
use ftc_api::campaigns::sqlite::FILE;
use reqwest::StatusCode;
use serde_json::Value;

/// `ftc-api --log-format json` on a store in `dir` with `args`, and a client of it.
fn start(dir: &std::path::Path, args: &[&str]) -> (Child, Server) {
    let fixed = ["--log-format", "json", "--addr", "127.0.0.1:0", "--data-dir", dir.to_str().unwrap()];
    let (child, base) = serve(&[&fixed[..], args].concat(), Stdio::piped());
    (child, Server::at(base))
}

/// Stops `child` with SIGTERM and returns its log lines.
fn log(mut child: Child) -> Vec<Value> {
    let (status, _) = terminate(&mut child, Duration::from_secs(20));
    assert!(status.success(), "{status}");
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    stderr.lines().map(|line| serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"))).collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_internal_error_is_logged_with_the_request_id_and_not_echoed() {
    let dir = tempfile::tempdir().unwrap();
    let (child, server) = start(dir.path(), &[]);
    rusqlite::Connection::open(dir.path().join(FILE)).unwrap().execute("DROP TABLE campaigns", []).unwrap();
    let response = server.get("/v1/campaigns").await;
    let id = response.headers()["x-request-id"].to_str().unwrap().to_owned();
    let body = problem(response, StatusCode::INTERNAL_SERVER_ERROR, &kind("internal")).await;
    let detail = body["detail"].as_str().unwrap();
    assert!(detail.contains("x-request-id"), "the answer says where the cause is: {body}");
    for internal in ["campaigns", "table", "sqlite", "SQL"] {
        assert!(!body.to_string().contains(internal), "`{internal}` echoed to the client: {body}");
    }
    let lines = log(child);
    let cause = lines
        .iter()
        .find(|l| l["level"] == "ERROR" && l["fields"]["message"] == "internal error")
        .unwrap_or_else(|| panic!("no internal error logged: {lines:?}"));
    let logged = cause["fields"]["cause"].as_str().unwrap_or_default();
    assert!(logged.contains("no such table: campaigns"), "the cause is in the log: {cause}");
    assert_eq!(cause["span"]["request_id"], id.as_str(), "logged under the answer's request id: {cause}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_overloaded_answer_is_logged_as_a_warning_not_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let (child, server) = start(dir.path(), &["--workers", "1", "--queue", "0", "--client-limit", "16"]);
    // Each run takes the one worker for a few hundred milliseconds: of six at once, one runs.
    let long = r#"{"duration": 1176, "output_interval": 10}"#;
    let answers = futures_util::future::join_all((0..6).map(|_| server.post("/v1/simulations", long))).await;
    let statuses: Vec<StatusCode> = answers.iter().map(|r| r.status()).collect();
    let refused = statuses.iter().filter(|s| **s == StatusCode::SERVICE_UNAVAILABLE).count();
    assert!(refused >= 1 && statuses.contains(&StatusCode::OK), "{statuses:?}");
    let lines = log(child);
    let errors: Vec<&Value> = lines.iter().filter(|l| l["level"] == "ERROR").collect();
    assert!(errors.is_empty(), "a 503 is not an error: {errors:?}");
    let warnings: Vec<&Value> =
        lines.iter().filter(|l| l["level"] == "WARN" && l.to_string().contains("503")).collect();
    assert_eq!(warnings.len(), refused, "one warning per 503: {lines:?}");
    assert!(warnings.iter().all(|w| w["span"]["request_id"].as_str().is_some_and(|id| id.len() == 36)), "{warnings:?}");
}
