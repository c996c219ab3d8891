//! Response bodies streamed as they are encoded: straight from the result into the chunks
//! sent, so the transport of the first bytes overlaps the encoding of the rest.
//!
//! Backpressure: at most `CHANNEL` chunks wait between the encoder and the socket. When
//! the client does not read, the encoder (and the run feeding it) waits for it with its
//! worker given back ([`Slot::pause`]); the connection's write timeout
//! ([`crate::connection`]) then closes the connection, which ends the run. Each response
//! holds its estimated memory of the service's response memory ([`Pool::reserve`]) until
//! its last byte is sent or the connection closes.

use std::io::{self, Write};

use axum::body::Body;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use bytes::Bytes;
use futures_util::stream::{self, StreamExt};
use serde::Serialize;
use tokio::sync::mpsc::error::TrySendError;
use tokio::sync::mpsc::{channel, Sender};

use ftc::result::{Cancelled, Recording, SampleSink, SIGNALS};
use ftc::{Scenario, SimResult};

use crate::error::ApiError;
use crate::extract::ResultFormat;
use crate::pool::{Pool, Reservation, Slot};

/// Media type of JSON bodies.
pub const JSON: &str = "application/json";
/// Media type of CSV results.
pub const CSV: &str = "text/csv; charset=utf-8";

pub mod arrow;

/// Bytes per streamed chunk.
const CHUNK: usize = 1024 * 1024;

/// Chunks that may wait for the socket: the run pauses, not buffers, beyond that.
const CHANNEL: usize = 1;

/// Bytes a response holds besides its result: the chunk being filled, those waiting and
/// the one the connection is writing.
pub const CHUNK_MEMORY: usize = (CHANNEL + 2) * CHUNK;

/// Bytes the result of `scenario` holds in memory as JSON or CSV (every sample of every
/// signal), or as Arrow (one batch), plus the chunks: what a response reserves.
pub fn memory(scenario: &Scenario, format: ResultFormat) -> usize {
    let samples = match format {
        ResultFormat::Arrow => scenario.sample_capacity().min(ftc::arrow::BATCH_ROWS),
        ResultFormat::Json | ResultFormat::Csv => scenario.sample_capacity(),
    };
    samples.saturating_mul((SIGNALS.len() + 1) * size_of::<f64>()).saturating_add(CHUNK_MEMORY)
}

type Chunk = Result<Bytes, ApiError>;

/// An [`io::Write`] that hands what is written to the response body in chunks of `CHUNK` bytes.
pub struct ChunkWriter<'a> {
    buffer: Vec<u8>,
    chunks: Sender<Chunk>,
    slot: &'a mut Slot,
}

impl<'a> ChunkWriter<'a> {
    fn new(chunks: Sender<Chunk>, slot: &'a mut Slot) -> Self {
        Self { buffer: Vec::with_capacity(CHUNK), chunks, slot }
    }

    /// A handle that tells whether the client has gone (the response body was dropped).
    pub fn client(&self) -> Client {
        Client(self.chunks.clone())
    }

    /// Hands the buffer to the body; while the client does not take it, waits with the worker given back.
    fn send(&mut self) -> io::Result<()> {
        let chunk = std::mem::replace(&mut self.buffer, Vec::with_capacity(CHUNK));
        let gone = |_| io::Error::new(io::ErrorKind::BrokenPipe, "the client has gone");
        match self.chunks.try_send(Ok(chunk.into())) {
            Ok(()) => Ok(()),
            Err(TrySendError::Closed(_)) => Err(gone(())),
            Err(TrySendError::Full(chunk)) => {
                self.slot.pause();
                self.chunks.blocking_send(chunk).map_err(|_| gone(()))?;
                self.slot.resume();
                Ok(())
            }
        }
    }
}

impl Write for ChunkWriter<'_> {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        self.buffer.extend_from_slice(bytes);
        if self.buffer.len() >= CHUNK {
            self.send()?;
        }
        Ok(bytes.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.buffer.is_empty() {
            Ok(())
        } else {
            self.send()
        }
    }
}

/// Whether the client of a streamed response is still there.
pub struct Client(Sender<Chunk>);

impl Client {
    pub fn gone(&self) -> bool {
        self.0.is_closed()
    }
}

/// A [`SampleSink`] that stops the run as soon as the client has gone, so a cancelled
/// request frees its worker at the next sample instead of computing for no one.
pub struct UntilGone<'a, S> {
    pub sink: S,
    pub client: &'a Client,
}

impl<S: SampleSink> SampleSink for UntilGone<'_, S> {
    fn sample(&mut self, t: f64, values: &[f64; SIGNALS.len()]) -> Result<(), Cancelled> {
        if self.client.gone() {
            return Err(Cancelled);
        }
        self.sink.sample(t, values)
    }
}

fn client_gone(Cancelled: Cancelled) -> io::Error {
    io::Error::new(io::ErrorKind::BrokenPipe, "the client has gone")
}

/// Runs `scenario` and writes its result in `format`: Arrow batch by batch while it
/// runs, JSON and CSV once it has ended. Either way the run stops when the client goes.
pub fn simulate(scenario: &Scenario, format: ResultFormat, out: &mut ChunkWriter) -> io::Result<()> {
    let client = out.client();
    match format {
        ResultFormat::Arrow => arrow::stream_run(scenario, &client, out),
        ResultFormat::Json | ResultFormat::Csv => {
            let mut recording = Recording::with_capacity(scenario.sample_capacity());
            let summary = ftc::engine::run(scenario, &mut UntilGone { sink: &mut recording, client: &client })
                .map_err(client_gone)?;
            write_result(&summary.with_samples(recording, scenario.plant.channels()), format, out)
        }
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
        ResultFormat::Arrow => ftc::arrow::write_result(result, out).map(drop).map_err(io::Error::other),
    }
}

impl ResultFormat {
    pub fn content_type(self) -> &'static str {
        match self {
            Self::Json => JSON,
            Self::Csv => CSV,
            Self::Arrow => ftc::arrow::MEDIA_TYPE,
        }
    }
}

/// Runs `job` on the pool and answers with what it writes, streamed; the response holds
/// `memory` bytes of the response memory until its last byte (503 when they are not free).
///
/// Pool errors that come before the first bytes (overload, timeout, a panic) become the
/// problem response; after the first bytes the status is sent, so a later failure aborts the body.
pub async fn streamed<F>(pool: &Pool, content_type: &'static str, memory: usize, job: F) -> Result<Response, ApiError>
where
    F: FnOnce(&mut ChunkWriter) -> io::Result<()> + Send + 'static,
{
    let reservation = pool.reserve(memory)?;
    let (chunks, mut received) = channel::<Chunk>(CHANNEL);
    let failures = chunks.clone();
    let pool = pool.clone();
    tokio::spawn(async move {
        let run = pool.run_in_slot(move |slot| {
            let mut out = ChunkWriter::new(chunks, slot);
            job(&mut out).and_then(|()| out.flush())
        });
        match run.await {
            Ok(Ok(())) => {}
            Ok(Err(e)) => tracing::debug!(error = %e, "response body abandoned"),
            Err(e) => {
                failures.send(Err(e)).await.ok();
            }
        }
    });
    let first =
        received.recv().await.ok_or_else(|| ApiError::Internal("the worker ended without output".to_owned()))??;
    let rest = stream::poll_fn(move |cx| {
        let _held_until_the_last_byte = &reservation;
        received.poll_recv(cx)
    });
    let body = Body::from_stream(stream::once(async { Ok(first) }).chain(rest));
    Ok(([(header::CONTENT_TYPE, content_type)], body).into_response())
}

/// Media type of the figures.
pub const SVG: &str = "image/svg+xml";

/// An SVG document as a response.
pub fn svg(document: String) -> Response {
    ([(header::CONTENT_TYPE, SVG)], document).into_response()
}

/// `response` with its body holding `reservation` until the last byte has been sent (or the
/// connection has closed).
pub fn holding(response: Response, reservation: Reservation) -> Response {
    response.map(|body| {
        let released_at_the_end = stream::poll_fn(move |_| {
            let _held_until_the_last_byte = &reservation;
            std::task::Poll::Ready(None)
        });
        Body::from_stream(body.into_data_stream().chain(released_at_the_end))
    })
}
