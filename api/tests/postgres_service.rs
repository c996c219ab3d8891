//! The service on PostgreSQL (`--store postgres://...`) against the real server: a campaign
//! answers what it answers on SQLite (the JSON but its id, the CSV byte for byte), and a
//! restarted service finds it again.

mod common;

use reqwest::StatusCode;
use serde_json::Value;

use common::postgres::Cluster;
use common::{campaign, campaign_csv, create, status_is, wait_for, Config, Server};
use ftc_api::config::Secret;

/// 12 quick cases: a drawn fault onset, two controllers, a gain that makes some invalid.
const SMALL: &str = r#"{"scenario": {"duration": 10, "output_interval": 0.01},
    "variations": [{"path": ["/faults/n/points/1/0", "/faults/n/points/2/0"], "uniform": [2, 8]},
                   {"path": "/controller", "values": ["ftc", "baseline"]},
                   {"path": "/gains/zeta", "values": [30, 50, -1]}],
    "samples": 2, "seed": 7, "success": {"max_rms_error": {"chi": 0.002}}}"#;

/// The completed campaign of `SMALL` on `server`: its detail without the id, and its CSV.
async fn run(server: &Server) -> (String, Value, String) {
    let id = create(server, SMALL).await;
    let mut detail = wait_for(server, &id, status_is("completed")).await;
    detail.as_object_mut().unwrap().remove("id");
    let response = campaign_csv(server, &id).await;
    assert_eq!(response.status(), StatusCode::OK);
    (id, detail, response.text().await.unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_campaign_on_postgres_answers_as_on_sqlite_and_outlives_a_restart() {
    let Some(cluster) = Cluster::start() else { return };
    let url = cluster.database("service");
    let on_postgres = || Config { store: Some(Secret(url.clone())), ..Config::default() };

    let sqlite = Server::default().await;
    let (_, expected, expected_csv) = run(&sqlite).await;
    let server = Server::start(on_postgres()).await;
    let (id, detail, csv) = run(&server).await;
    assert_eq!(detail, expected, "the same JSON as on SQLite");
    assert_eq!(csv, expected_csv, "the same CSV as on SQLite");
    server.shutdown().await;

    let server = Server::start(on_postgres()).await;
    let mut again = campaign(&server, &id).await;
    again.as_object_mut().unwrap().remove("id");
    assert_eq!(again, expected, "the restarted service reads it back");
    let list: Value = server.get("/v1/campaigns").await.json().await.unwrap();
    assert_eq!((&list["total"], &list["campaigns"][0]["id"]), (&Value::from(1), &Value::from(id)));
}
