//! Arrow IPC answers: `/v1/simulations` streamed while the run computes, campaign case
//! listings, and a cancelled request stopping its run.

mod common;

use std::time::{Duration, Instant};

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use arrow_ipc::reader::StreamReader;
use common::{Config, Server};
use ftc::result::SIGNALS;
use ftc::Scenario;
use reqwest::StatusCode;

const ARROW: &str = "application/vnd.apache.arrow.stream";

/// 1,000,000 RK4 steps (about a second here), 100,001 samples.
const LONG: &str = r#"{"duration": 100, "step": 0.0001, "output_interval": 0.001}"#;

fn read(bytes: &[u8]) -> (arrow_schema::SchemaRef, Vec<RecordBatch>) {
    let reader = StreamReader::try_new(bytes, None).expect("an Arrow stream");
    let schema = reader.schema();
    (schema, reader.map(|b| b.expect("a batch")).collect())
}

fn column(batches: &[RecordBatch], name: &str) -> Vec<u64> {
    batches
        .iter()
        .flat_map(|b| {
            b.column_by_name(name)
                .unwrap()
                .as_primitive::<Float64Type>()
                .values()
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn full_resolution_result_as_arrow_equals_the_core_bit_for_bit() {
    let server = Server::default().await;
    let doc = r#"{"solver": "dopri5"}"#;
    let response = server.post_with("/v1/simulations", doc, "application/json", Some(ARROW)).await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()["content-type"], ARROW);
    let bytes = response.bytes().await.unwrap();
    let expected = ftc::simulate(&Scenario::from_json_str(doc).unwrap());
    assert_eq!(expected.time.len(), 60_001);
    // 8 bytes per value: the framing of 8 batches adds well under 5 %.
    let values = 8 * 60_001 * (SIGNALS.len() + 1);
    assert!(bytes.len() >= values && (bytes.len() as f64) < 1.05 * values as f64, "{} bytes for {values}", bytes.len());
    let (schema, batches) = read(&bytes);
    assert_eq!(batches.len(), 60_001usize.div_ceil(ftc::arrow::BATCH_ROWS));
    assert_eq!(schema.field_with_name("chi").unwrap().metadata()["unit"], "rad");
    assert_eq!(column(&batches, "time"), expected.time.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    for (name, ..) in SIGNALS {
        let want: Vec<u64> = expected.signals.get(name).unwrap().iter().map(|v| v.to_bits()).collect();
        assert!(column(&batches, name) == want, "{name}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_first_batch_arrives_before_the_run_ends() {
    let server = Server::default().await;
    let doc = LONG;
    let started = Instant::now();
    let response = server.post_with("/v1/simulations", doc, "application/json", Some(ARROW)).await;
    assert_eq!(response.status(), StatusCode::OK);
    let headers_at = started.elapsed();
    let mut response = response;
    let first = response.chunk().await.unwrap().unwrap();
    assert_eq!(first[..4], [0xff; 4], "an IPC message first: the schema");
    let mut received = first.len();
    let mut first_batch_at = None;
    while let Some(chunk) = response.chunk().await.unwrap() {
        received += chunk.len();
        if first_batch_at.is_none() && received > 8 * ftc::arrow::BATCH_ROWS * (SIGNALS.len() + 1) {
            first_batch_at = Some(started.elapsed());
        }
    }
    let total = started.elapsed();
    let first_batch_at = first_batch_at.expect("at least one full batch");
    assert!(first_batch_at < total / 4, "first batch after {first_batch_at:?} of {total:?}");
    assert!(headers_at < total / 4, "headers after {headers_at:?} of {total:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancelled_request_stops_its_run() {
    let server = Server::start(Config { workers: 1, ..Config::default() }).await;
    for accept in [ARROW, "application/json"] {
        let request = server
            .client
            .post(server.url("/v1/simulations"))
            .header("content-type", "application/json")
            .header("accept", accept)
            .body(LONG);
        let client = tokio::spawn(async move {
            // Arrow: read the schema, then hang up mid-stream; JSON: wait for an answer that starts only at the end.
            let mut response = request.send().await.unwrap();
            response.chunk().await.unwrap();
            std::future::pending::<()>().await;
        });
        server.wait_in_flight(1).await;
        tokio::time::sleep(Duration::from_millis(100)).await;
        client.abort();
        let gone = Instant::now();
        server.wait_in_flight(0).await;
        assert!(
            gone.elapsed() < Duration::from_millis(500),
            "{accept}: the run kept its worker {:?} after the client left",
            gone.elapsed()
        );
        // The single worker answers the next request at once.
        let quick = server.post("/v1/simulations", r#"{"duration": 1, "output_interval": 0.1}"#).await;
        assert_eq!(quick.status(), StatusCode::OK);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn campaign_cases_as_arrow() {
    let server = Server::default().await;
    let spec = r#"{"scenario": {"duration": 2, "solver": "dopri5"},
        "variations": [{"path": "/gains/zeta", "values": [30, 50, -1]}, {"path": "/controller", "values": ["ftc", "baseline"]}]}"#;
    let response = server.post("/v1/campaigns", spec).await;
    assert_eq!(response.status(), StatusCode::ACCEPTED);
    let id = response.json::<serde_json::Value>().await.unwrap()["id"].as_str().unwrap().to_owned();
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let body: serde_json::Value = server.get(&format!("/v1/campaigns/{id}")).await.json().await.unwrap();
        if body["status"] == "completed" {
            break;
        }
        assert!(Instant::now() < deadline, "{body}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let response =
        server.client.get(server.url(&format!("/v1/campaigns/{id}"))).header("accept", ARROW).send().await.unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()["content-type"], ARROW);
    let (schema, batches) = read(&response.bytes().await.unwrap());
    let csv = server
        .client
        .get(server.url(&format!("/v1/campaigns/{id}")))
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    let header: Vec<String> = csv.lines().next().unwrap().split(',').map(|h| h.trim_matches('"').to_owned()).collect();
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(names, header, "the CSV's columns");
    let batch = &batches[0];
    assert_eq!(batch.num_rows(), 6);
    assert_eq!(
        batch.column_by_name("index").unwrap().as_primitive::<UInt64Type>().values().to_vec(),
        [0, 1, 2, 3, 4, 5]
    );
    assert_eq!(batch.column_by_name("/controller").unwrap().as_string::<i32>().value(1), "baseline");
    let zeta = batch.column_by_name("/gains/zeta").unwrap().as_primitive::<Float64Type>();
    assert_eq!(zeta.value(4), -1.0);
    let rms = batch.column_by_name("rms_error_chi").unwrap().as_primitive::<Float64Type>();
    assert_eq!(rms.null_count(), 2, "the invalid cases (zeta = -1) have no metrics");
    assert!(rms.value(0) > 0.0 && rms.value(0) < 1e-3);
    let status = batch.column_by_name("status").unwrap().as_string::<i32>();
    assert_eq!(status.value(4), "invalid");
}
