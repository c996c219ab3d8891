//! The connections of the service: a write timeout on each, and the peer's address for the
//! per-client limit.
//!
//! A client that stops reading leaves the service's writes pending; once a write has made
//! no progress for the write timeout, the connection fails with `TimedOut` and is closed,
//! which drops the response body and so ends the run that fed it ([`crate::encode`]).
//! A connection on which nothing moves either way for the idle timeout (a kept-alive
//! connection no request comes on) is closed the same way.

use std::future::Future;
use std::io;
use std::net::{IpAddr, SocketAddr};
use std::pin::Pin;
use std::task::{ready, Context, Poll};
use std::time::Duration;

use axum::extract::connect_info::Connected;
use axum::serve::{IncomingStream, Listener};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::time::Sleep;

/// A TCP listener whose connections time out writes that make no progress.
#[derive(Debug)]
pub struct TimedListener {
    listener: TcpListener,
    write_timeout: Duration,
    idle_timeout: Duration,
}

impl TimedListener {
    pub fn new(listener: TcpListener, write_timeout: Duration, idle_timeout: Duration) -> Self {
        Self { listener, write_timeout, idle_timeout }
    }
}

impl Listener for TimedListener {
    type Io = TimedStream;
    type Addr = SocketAddr;

    async fn accept(&mut self) -> (Self::Io, Self::Addr) {
        let (stream, addr) = Listener::accept(&mut self.listener).await;
        // The head and the first chunk of a small answer go out at once, not after the
        // client's delayed acknowledgement (about 40 ms on Linux).
        if let Err(e) = stream.set_nodelay(true) {
            tracing::debug!(error = %e, "TCP_NODELAY not set");
        }
        let idle = Box::pin(tokio::time::sleep(self.idle_timeout));
        (
            TimedStream { stream, timeout: self.write_timeout, stalled: None, idle_timeout: self.idle_timeout, idle },
            addr,
        )
    }

    fn local_addr(&self) -> io::Result<Self::Addr> {
        self.listener.local_addr()
    }
}

/// The address of the client of a request (the `ConnectInfo` of the service).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Peer(pub IpAddr);

impl Connected<IncomingStream<'_, TimedListener>> for Peer {
    fn connect_info(stream: IncomingStream<'_, TimedListener>) -> Self {
        Self(stream.remote_addr().ip())
    }
}

/// A TCP stream whose writes fail with `TimedOut` after making no progress for `timeout`.
#[derive(Debug)]
pub struct TimedStream {
    stream: TcpStream,
    timeout: Duration,
    /// Since when the pending write has waited.
    stalled: Option<Pin<Box<Sleep>>>,
    idle_timeout: Duration,
    /// Ends `idle_timeout` after the last byte moved.
    idle: Pin<Box<Sleep>>,
}

impl TimedStream {
    fn moved(&mut self) {
        let deadline = tokio::time::Instant::now() + self.idle_timeout;
        self.idle.as_mut().reset(deadline);
    }

    /// `poll` of a write, with the timer started when it is pending and reset when it progresses.
    fn timed<T>(&mut self, cx: &mut Context<'_>, poll: Poll<io::Result<T>>) -> Poll<io::Result<T>> {
        if poll.is_ready() {
            self.stalled = None;
            self.moved();
            return poll;
        }
        let timeout = self.timeout;
        let stalled = self.stalled.get_or_insert_with(|| Box::pin(tokio::time::sleep(timeout)));
        ready!(stalled.as_mut().poll(cx));
        Poll::Ready(Err(io::Error::new(
            io::ErrorKind::TimedOut,
            format!("the client read nothing for {} s", timeout.as_secs_f64()),
        )))
    }
}

impl AsyncRead for TimedStream {
    fn poll_read(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        if Pin::new(&mut self.stream).poll_read(cx, buf)?.is_ready() {
            self.moved();
            return Poll::Ready(Ok(()));
        }
        if self.stalled.is_none() {
            ready!(self.idle.as_mut().poll(cx));
            return Poll::Ready(Err(io::Error::new(
                io::ErrorKind::TimedOut,
                format!("nothing came or went for {} s", self.idle_timeout.as_secs_f64()),
            )));
        }
        Poll::Pending
    }
}

impl AsyncWrite for TimedStream {
    fn poll_write(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        let poll = Pin::new(&mut self.stream).poll_write(cx, buf);
        self.timed(cx, poll)
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let poll = Pin::new(&mut self.stream).poll_write_vectored(cx, bufs);
        self.timed(cx, poll)
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let poll = Pin::new(&mut self.stream).poll_flush(cx);
        self.timed(cx, poll)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let poll = Pin::new(&mut self.stream).poll_shutdown(cx);
        self.timed(cx, poll)
    }
}
