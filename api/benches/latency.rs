//! Latency of the paper preset in-process and through HTTP (`cargo bench -p ftc-api --bench latency`).
//!
//! For the paper at full resolution (`paper`: 60,001 samples, about 21 MB of JSON) and with
//! `output_interval` 10 ms (`paper_10ms`: 6,001 samples):
//! - `in_process/<case>/simulate`: [`ftc::simulate`] alone, the compute;
//! - `in_process/<case>/simulate_json`: the compute plus encoding the JSON body (into
//!   `io::sink`, as the service encodes straight into the chunks it sends);
//! - `in_process/<case>/simulate_arrow`: the run streamed into an Arrow IPC stream;
//! - `http/<case>/json`, `http/paper/csv`, `http/paper/arrow`: `POST /v1/simulations` to the
//!   real server on a loopback port, the whole body read by the client;
//! - `http/paper/arrow_first_byte`: until the first chunk of the Arrow stream arrives.

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use ftc::Scenario;
use ftc_api::encode::write_result;
use ftc_api::extract::ResultFormat;
use ftc_api::Config;

/// The cases: name and scenario document.
const CASES: [(&str, &str); 2] = [("paper", "{}"), ("paper_10ms", r#"{"output_interval": 0.01}"#)];

fn group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut group = c.benchmark_group(name);
    group.sample_size(20).measurement_time(Duration::from_secs(10));
    group
}

fn in_process(c: &mut Criterion) {
    let mut group = group(c, "in_process");
    for (case, doc) in CASES {
        let scenario = Scenario::from_json_str(doc).unwrap();
        group.bench_function(format!("{case}/simulate"), |b| b.iter(|| ftc::simulate(black_box(&scenario))));
        group.bench_function(format!("{case}/simulate_json"), |b| {
            b.iter(|| {
                write_result(&ftc::simulate(black_box(&scenario)), ResultFormat::Json, &mut std::io::sink()).unwrap()
            })
        });
        group.bench_function(format!("{case}/simulate_arrow"), |b| {
            b.iter(|| {
                let mut sink = ftc::arrow::ArrowSink::new(std::io::sink()).unwrap();
                let summary = ftc::engine::run(black_box(&scenario), &mut sink).unwrap();
                sink.finish(&summary).unwrap();
            })
        });
    }
    group.finish();
}

fn http(c: &mut Criterion) {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let base = runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let base = format!("http://{}", listener.local_addr().unwrap());
        tokio::spawn(ftc_api::serve(listener, Config::default(), std::future::pending()));
        base
    });
    let client = reqwest::Client::new();
    let mut group = group(c, "http");
    let runs =
        CASES.iter().map(|&(case, doc)| (case, doc, "json")).chain([("paper", "{}", "csv"), ("paper", "{}", "arrow")]);
    for (case, doc, format) in runs {
        let accept = match format {
            "csv" => "text/csv",
            "arrow" => ftc::arrow::MEDIA_TYPE,
            _ => "application/json",
        };
        group.bench_function(format!("{case}/{format}"), |b| {
            b.to_async(&runtime).iter(|| async {
                let response = client
                    .post(format!("{base}/v1/simulations"))
                    .header("content-type", "application/json")
                    .header("accept", accept)
                    .body(doc)
                    .send()
                    .await
                    .unwrap();
                assert!(response.status().is_success());
                response.bytes().await.unwrap().len()
            })
        });
    }
    // Time to the first byte of the Arrow stream (the schema; the run then stops: the client has gone).
    group.bench_function("paper/arrow_first_byte", |b| {
        b.to_async(&runtime).iter(|| async {
            let mut response = client
                .post(format!("{base}/v1/simulations"))
                .header("content-type", "application/json")
                .header("accept", ftc::arrow::MEDIA_TYPE)
                .body("{}")
                .send()
                .await
                .unwrap();
            response.chunk().await.unwrap().map(|c| c.len())
        })
    });
    group.finish();
}

criterion_group!(benches, in_process, http);
criterion_main!(benches);
