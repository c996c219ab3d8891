//! Response bodies streamed as they are encoded: straight from the result into the chunks
//! sent, so the transport of the first bytes overlaps the encoding of the rest.

use std::io::{self, Write};

use axum::body::Body;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use bytes::Bytes;
use futures_util::stream::{self, StreamExt};
use serde::Serialize;
use tokio::sync::mpsc::{unbounded_channel, UnboundedSender};

use ftc::SimResult;

use crate::error::ApiError;
use crate::extract::ResultFormat;
use crate::pool::Pool;

/// Media type of JSON bodies.
pub const JSON: &str = "application/json";
/// Media type of CSV results.
pub const CSV: &str = "text/csv; charset=utf-8";

/// Bytes per streamed chunk.
const CHUNK: usize = 1024 * 1024;

type Chunk = Result<Bytes, ApiError>;

/// An [`io::Write`] that hands what is written to the response body in chunks of [`CHUNK`] bytes.
pub struct ChunkWriter {
    buffer: Vec<u8>,
    chunks: UnboundedSender<Chunk>,
}

impl ChunkWriter {
    fn new(chunks: UnboundedSender<Chunk>) -> Self {
        Self { buffer: Vec::with_capacity(CHUNK), chunks }
    }

    fn send(&mut self) -> io::Result<()> {
        let chunk = std::mem::replace(&mut self.buffer, Vec::with_capacity(CHUNK));
        self.chunks.send(Ok(chunk.into())).map_err(|_| io::Error::new(io::ErrorKind::BrokenPipe, "the client has gone"))
    }
}

impl Write for ChunkWriter {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        self.buffer.extend_from_slice(bytes);
        if self.buffer.len() >= CHUNK {
            self.send()?;
        }
        Ok(bytes.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.buffer.is_empty() { Ok(()) } else { self.send() }
    }
}

/// Writes `value` as JSON (serialized directly, no intermediate `Value`).
pub fn write_json(value: &impl Serialize, out: &mut impl Write) -> io::Result<()> {
    serde_json::to_writer(&mut *out, value).map_err(io::Error::other)
}

/// Writes a result in `format`.
pub fn write_result(result: &SimResult, format: ResultFormat, out: &mut impl Write) -> io::Result<()> {
    match format {
        ResultFormat::Json => write_json(result, out),
        ResultFormat::Csv => result.write_csv(out),
    }
}

impl ResultFormat {
    pub fn content_type(self) -> &'static str {
        match self {
            Self::Json => JSON,
            Self::Csv => CSV,
        }
    }
}

/// Runs `job` on the pool and answers with what it writes, streamed.
///
/// Pool errors that come before the first bytes (overload, timeout, a panic) become the
/// problem response; after the first bytes the status is sent, so a later failure aborts the body.
pub async fn streamed<F>(pool: &Pool, content_type: &'static str, job: F) -> Result<Response, ApiError>
where
    F: FnOnce(&mut ChunkWriter) -> io::Result<()> + Send + 'static,
{
    let (chunks, mut received) = unbounded_channel::<Chunk>();
    let failures = chunks.clone();
    let pool = pool.clone();
    tokio::spawn(async move {
        let run = pool.run(move || {
            let mut out = ChunkWriter::new(chunks);
            job(&mut out).and_then(|()| out.flush())
        });
        match run.await {
            Ok(Ok(())) => {}
            Ok(Err(e)) => tracing::debug!(error = %e, "response body abandoned"),
            Err(e) => {
                failures.send(Err(e)).ok();
            }
        }
    });
    let first = received.recv().await.ok_or_else(|| ApiError::Internal("the worker ended without output".to_owned()))??;
    let rest = stream::poll_fn(move |cx| received.poll_recv(cx));
    let body = Body::from_stream(stream::once(async { Ok(first) }).chain(rest));
    Ok(([(header::CONTENT_TYPE, content_type)], body).into_response())
}
