//! The service under clients that never read (`cargo bench -p ftc-api --bench hostile`).
//!
//! 100 clients of each kind (JSON, CSV and Arrow full-resolution paper runs, full-resolution
//! comparisons), each from its own loopback address, send their request and never read.
//! Meanwhile a well-behaved client asks `/v1/health` and a small simulation (1 s, 10 samples)
//! every 100 ms. Printed: the latency of both (median and worst), the peak RSS of the process
//! (the service runs in it), and when the last hostile connection was closed. Targets: both
//! answered within 100 ms, RSS under 300 MB, every connection closed within the timeouts.

use std::time::{Duration, Instant};

use ftc_api::Config;
use tokio::io::AsyncReadExt;

#[path = "../tests/common/hostile.rs"]
mod clients;
use clients::{rss_mb, send_and_never_read, KINDS};

fn summary(name: &str, mut ms: Vec<f64>) {
    ms.sort_by(f64::total_cmp);
    println!("{name}: {} requests, median {:.1} ms, worst {:.1} ms", ms.len(), ms[ms.len() / 2], ms[ms.len() - 1]);
}

fn main() {
    let runtime = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    runtime.block_on(async {
        let write_timeout = 10.0;
        let config = Config { client_limit: 0, ..Config::default() };
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let server = listener.local_addr().unwrap();
        tokio::spawn(ftc_api::serve(listener, config.clone(), std::future::pending()));
        let client = reqwest::Client::new();
        let base = format!("http://{server}");
        while client.get(format!("{base}/v1/health")).send().await.is_err() {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        let before = rss_mb();
        let started = Instant::now();
        let mut sockets = Vec::new();
        for i in 0..400 {
            let (path, accept) = KINDS[i % KINDS.len()];
            sockets.push(send_and_never_read(server, 2 + (i / KINDS.len()) as u8, path, accept).await);
        }
        let (mut health, mut small, mut peak) = (Vec::new(), Vec::new(), rss_mb());
        while started.elapsed() < Duration::from_secs_f64(write_timeout - 1.0) {
            let t = Instant::now();
            let answer = client.get(format!("{base}/v1/health")).send().await.unwrap();
            answer.bytes().await.unwrap();
            health.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            let answer = client
                .post(format!("{base}/v1/simulations"))
                .header("content-type", "application/json")
                .body(r#"{"duration": 1, "output_interval": 0.1}"#)
                .send()
                .await
                .unwrap();
            assert!(answer.status().is_success());
            answer.bytes().await.unwrap();
            small.push(t.elapsed().as_secs_f64() * 1e3);
            peak = peak.max(rss_mb());
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        summary("GET /v1/health", health);
        summary("small POST /v1/simulations", small);
        println!("RSS: {before:.0} MB before, peak {peak:.0} MB with 400 clients that do not read");
        tokio::time::sleep(Duration::from_secs_f64(write_timeout + 0.5).saturating_sub(started.elapsed())).await;
        let mut last = Duration::ZERO;
        for mut socket in sockets {
            let mut sink = Vec::new();
            socket.read_to_end(&mut sink).await.ok();
            last = last.max(started.elapsed());
        }
        println!(
            "every hostile connection closed {:.1} s after the requests (write timeout {write_timeout} s, idle timeout {} s)",
            last.as_secs_f64(),
            config.idle_timeout
        );
    });
}
