//! A campaign store that is checked: damaged files refused before the service listens,
//! a 0-byte file taken as a new store, a damaged campaign reported and deletable.

mod common;

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::fleet::{ftc_api, listening};
use common::{kind, problem, Config, Server};
use ftc::campaign::CampaignSpec;
use ftc_api::campaigns::sqlite::{SqliteStore, FILE};
use ftc_api::campaigns::store::CampaignStore;
use reqwest::StatusCode;
use serde_json::Value;

/// A store of `n` campaigns of 200 cases each in `dir` (about 2 KB a document), closed.
fn store_with_campaigns(dir: &Path, n: usize) {
    let values: Vec<f64> = (0..200).map(|i| 30.0 + f64::from(i) * 0.137).collect();
    let spec: CampaignSpec = serde_json::from_value(serde_json::json!({
        "scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "values": values}]
    }))
    .unwrap();
    let store = SqliteStore::open(dir).unwrap();
    for i in 0..n {
        store.insert(&format!("c{i:04}"), &spec, 200, n).unwrap();
    }
}

/// Starts `ftc-api` on `dir`; returns its exit status (it must end within 20 s), its
/// standard output and its standard error.
fn start_and_end(dir: &Path) -> (std::process::ExitStatus, String, String) {
    let mut child = ftc_api()
        .args(["--addr", "127.0.0.1:0", "--data-dir", dir.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting ftc-api");
    let deadline = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            child.kill().ok();
            child.wait().ok();
            panic!("ftc-api served a damaged store");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let (mut stdout, mut stderr) = (String::new(), String::new());
    child.stdout.take().unwrap().read_to_string(&mut stdout).unwrap();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    (status, stdout, stderr)
}

#[test]
fn a_damaged_store_is_refused_before_the_service_says_it_listens() {
    // 64 KB of garbage in the middle of the file, then a file cut in half.
    let garbage = tempfile::tempdir().unwrap();
    store_with_campaigns(garbage.path(), 400);
    let file = garbage.path().join(FILE);
    let length = std::fs::metadata(&file).unwrap().len();
    assert!(length > 256 * 1024, "a store of {length} bytes");
    let mut handle = std::fs::OpenOptions::new().write(true).open(&file).unwrap();
    handle.seek(SeekFrom::Start(length / 2)).unwrap();
    handle.write_all(&[0xAB; 64 * 1024]).unwrap();
    drop(handle);
    let truncated = tempfile::tempdir().unwrap();
    store_with_campaigns(truncated.path(), 400);
    let file = truncated.path().join(FILE);
    let length = std::fs::metadata(&file).unwrap().len();
    std::fs::OpenOptions::new().write(true).open(&file).unwrap().set_len(length / 2).unwrap();

    for dir in [garbage.path(), truncated.path()] {
        let (status, stdout, stderr) = start_and_end(dir);
        assert_eq!(status.code(), Some(1), "{stderr}");
        assert!(!stdout.contains("listening on"), "announced a service on a damaged store: {stdout}");
        let named = dir.join(FILE).display().to_string();
        assert!(stderr.contains(&named) && stderr.contains("is damaged"), "{stderr}");
        assert!(stderr.contains("move the file aside") && stderr.contains(".recover"), "the way out: {stderr}");
    }
}

#[test]
fn a_zero_byte_file_is_a_new_store_said_in_the_log() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(FILE), b"").unwrap();
    let mut child = ftc_api()
        .args(["--addr", "127.0.0.1:0", "--data-dir", dir.path().to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting ftc-api");
    let base = listening(&mut child);
    child.kill().ok();
    child.wait().ok();
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    assert!(base.starts_with("http://127.0.0.1:"), "{base}");
    assert!(stderr.contains("the campaign store is an empty file; starting a new store"), "{stderr}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_damaged_campaign_is_reported_and_can_be_deleted() {
    let dir = tempfile::tempdir().unwrap();
    store_with_campaigns(dir.path(), 2);
    {
        let db = rusqlite::Connection::open(dir.path().join(FILE)).unwrap();
        db.execute("UPDATE campaigns SET spec = X'FFFF00', status = 'completed' WHERE id = 'c0001'", []).unwrap();
        db.execute("UPDATE campaigns SET status = 'completed' WHERE id = 'c0000'", []).unwrap();
    }
    let server = Server::start(Config { data_dir: dir.path().to_owned(), ..Config::default() }).await;
    for accept in ["application/json", "text/csv"] {
        let response = server.client.get(server.url("/v1/campaigns/c0001")).header("accept", accept).send().await;
        let body = problem(response.unwrap(), StatusCode::INTERNAL_SERVER_ERROR, &kind("damaged-campaign")).await;
        let detail = body["detail"].as_str().unwrap();
        assert!(detail.contains("`c0001` is damaged") && detail.contains("DELETE /v1/campaigns/c0001"), "{body}");
    }
    let health: Value = server.get("/v1/health").await.json().await.unwrap();
    assert_eq!((&health["status"], &health["store"]["status"]), (&"degraded".into(), &"damaged".into()), "{health}");
    assert_eq!(health["store"]["damaged"], serde_json::json!(["c0001"]));
    let list: Value = server.get("/v1/campaigns").await.json().await.unwrap();
    assert_eq!(list["total"], 2, "the damaged campaign is listed: {list}");
    assert_eq!(server.get("/v1/campaigns/c0000").await.status(), StatusCode::OK, "the others are intact");
    let deleted = server.client.delete(server.url("/v1/campaigns/c0001")).send().await.unwrap();
    assert_eq!(deleted.status(), StatusCode::NO_CONTENT);
    problem(server.get("/v1/campaigns/c0001").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
    let health: Value = server.get("/v1/health").await.json().await.unwrap();
    assert_eq!((&health["status"], &health["store"]["status"]), (&"ok".into(), &"ok".into()), "{health}");
}
