//! Clients that send a request and never read the answer, over raw sockets, and the
//! resident memory of the process they are measured in (the tests and the `hostile` bench).

#![allow(dead_code)] // the bench uses a part of this module

use std::net::SocketAddr;

use tokio::io::AsyncWriteExt;
use tokio::net::{TcpSocket, TcpStream};

/// What the hostile clients ask for: path and `Accept`, each a full-resolution paper run
/// (60,001 samples: about 21 MB of JSON, 25 MB of CSV, 12 MB of Arrow, 42 MB for a comparison).
pub const KINDS: [(&str, &str); 4] = [
    ("/v1/simulations", "application/json"),
    ("/v1/simulations", "text/csv"),
    ("/v1/simulations", "application/vnd.apache.arrow.stream"),
    ("/v1/comparisons", "application/json"),
];

/// Resident memory of this process (the service runs in it), MB.
pub fn rss_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status");
    kb / 1024.0
}

/// Connects from loopback address `127.0.0.<from>` and sends `POST path` with `{}`, reading nothing.
pub async fn send_and_never_read(server: SocketAddr, from: u8, path: &str, accept: &str) -> TcpStream {
    let socket = TcpSocket::new_v4().unwrap();
    socket.bind(SocketAddr::from(([127, 0, 0, from], 0))).unwrap();
    let mut stream = socket.connect(server).await.unwrap();
    let request = format!(
        "POST {path} HTTP/1.1\r\nhost: ftc\r\ncontent-type: application/json\r\naccept: {accept}\r\ncontent-length: 2\r\n\r\n{{}}"
    );
    stream.write_all(request.as_bytes()).await.unwrap();
    stream
}
