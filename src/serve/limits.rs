//! The connection loop: what a server left running bounds, so that no
//! client holds it. Every connection is served by hyper's HTTP/1 with
//!
//! - a deadline on each request's head (a client that trickles its
//!   headers, or a kept-alive connection left idle, is closed when it runs
//!   out), and one on its body ([`Limits::body_timeout`], enforced by the
//!   gate in `routes`, since it needs the request);
//! - a deadline on a stalled write (a client that never reads its answers
//!   is closed when the server could write nothing to it for
//!   [`Limits::write_timeout`]: [`Stalling`]);
//! - a cap on the connections open at once, and on those from one client
//!   address (one more is answered `503` and closed); event streams have
//!   their own cap, counted in `routes`, so that streams cannot take the
//!   slots of the API's writers;
//! - half-close honoured: a client that shuts its sending side after its
//!   request still gets the answer.
//!
//! The router is axum's; only the accepting is ours.

use std::collections::HashMap;
use std::future::Future;
use std::io;
use std::net::IpAddr;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll};
use std::time::Duration;

use axum::Router;
use futures_util::future::{Either, select};
use hyper::service::Service as _;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{Semaphore, oneshot};

use super::reserve;
use tokio::time::Sleep;

/// How long a request's head may take to arrive, and how long a
/// kept-alive connection may wait for its next request.
pub const HEADER_TIMEOUT: Duration = Duration::from_secs(10);

/// How long a request's body may take to arrive, from the end of its head
/// (a 1 MiB body needs about 50 KB/s).
pub const BODY_TIMEOUT: Duration = Duration::from_secs(20);

/// How long a write may make no progress before the connection is closed.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(10);

/// Connections open at once, by default.
pub const MAX_CONNECTIONS: usize = 512;

/// Connections open at once from one client address, by default.
pub const MAX_PER_CLIENT: usize = 64;

/// Connections over a cap that may be waiting for their `503` at once;
/// beyond that they are closed without it (a client reconnecting in a loop
/// would otherwise hold a descriptor per attempt).
const MAX_BUSY_ANSWERS: usize = 64;

/// Connections over the caps that showed the token, served at once: a
/// client with the token gets through a server that floods hold full.
const MAX_VETTED: usize = 16;

/// Connections over a cap whose first bytes are being looked at, at once
/// (for at most [`PEEK_TIMEOUT`] each).
const MAX_PEEKING: usize = 128;

/// Files a server needs besides its connections: the `503`s under way (or
/// the token being looked for), the connections that showed it, and a
/// margin (the runtime's own, a profile reloaded).
pub const RESERVED_FILES: usize = MAX_BUSY_ANSWERS + MAX_VETTED + MAX_PEEKING + 16;

/// What a server bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// See [`HEADER_TIMEOUT`].
    pub header_timeout: Duration,
    /// See [`BODY_TIMEOUT`]; a body late past it is answered `408`.
    pub body_timeout: Duration,
    /// See [`WRITE_TIMEOUT`].
    pub write_timeout: Duration,
    /// Connections open at once; one more gets `503`.
    pub max_connections: usize,
    /// Event streams (`/live`, `/events`) open at once, within
    /// `max_connections`; one more gets `503`.
    pub max_streams: usize,
    /// Connections open at once from one client address; one more gets
    /// `503`. Every process of one machine shares its address.
    pub max_per_client: usize,
}

impl Limits {
    /// The default limits with at most `max_connections` connections:
    /// a quarter of them for event streams.
    pub fn with_connections(max_connections: usize) -> Limits {
        Limits {
            header_timeout: HEADER_TIMEOUT,
            body_timeout: BODY_TIMEOUT,
            write_timeout: WRITE_TIMEOUT,
            max_connections,
            max_streams: (max_connections / 4).max(1),
            max_per_client: MAX_PER_CLIENT,
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits::with_connections(MAX_CONNECTIONS)
    }
}

/// The connections open per client address.
#[derive(Debug, Default)]
struct Clients(Mutex<HashMap<IpAddr, usize>>);

/// One connection counted against its client's address, until dropped.
pub struct ClientSlot {
    clients: Arc<Clients>,
    ip: IpAddr,
}

impl Clients {
    /// A slot for one more connection from `ip`, unless it has `max` open.
    fn take(self: &Arc<Self>, ip: IpAddr, max: usize) -> Option<ClientSlot> {
        let mut open = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let n = open.entry(ip).or_insert(0);
        if *n >= max {
            return None;
        }
        *n += 1;
        Some(ClientSlot {
            clients: Arc::clone(self),
            ip,
        })
    }
}

impl Drop for ClientSlot {
    fn drop(&mut self) {
        let mut open = self.clients.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(n) = open.get_mut(&self.ip) {
            *n = n.saturating_sub(1);
            if *n == 0 {
                open.remove(&self.ip);
            }
        }
    }
}

/// A connection's count against its client's address, as a request's
/// extension: an event stream leaves it (streams have their own cap), so
/// that a client's open dashboards do not take the connections its API
/// calls need. A connection that goes on after its stream stays uncounted.
#[derive(Clone)]
pub struct Counted(Arc<Mutex<Option<ClientSlot>>>);

impl Counted {
    /// No longer count this connection against its client.
    pub fn uncount(&self) {
        let slot = self.0.lock().unwrap_or_else(|e| e.into_inner()).take();
        drop(slot);
    }
}

/// Accept connections on `listener` and serve each with `app` until
/// `stop` fires (or the listener fails).
pub async fn serve(
    listener: TcpListener,
    app: Router,
    limits: Limits,
    token: Option<Arc<str>>,
    mut stop: oneshot::Receiver<()>,
) {
    let open = Arc::new(Semaphore::new(limits.max_connections.max(1)));
    let answering = Arc::new(Semaphore::new(MAX_BUSY_ANSWERS));
    let vetted = Arc::new(Semaphore::new(MAX_VETTED));
    let peeking = Arc::new(Semaphore::new(MAX_PEEKING));
    let clients = Arc::new(Clients::default());
    loop {
        let accepted = match select(std::pin::pin!(listener.accept()), &mut stop).await {
            Either::Left((a, _)) => a,
            Either::Right(_) => return,
        };
        let (stream, peer) = match accepted {
            Ok(a) => a,
            // A failed accept (out of descriptors, a connection reset
            // before it was taken) is that connection's, not the server's.
            Err(_) => {
                tokio::time::sleep(Duration::from_millis(10)).await;
                continue;
            }
        };
        let slot = clients.take(peer.ip().to_canonical(), limits.max_per_client.max(1));
        let permit = slot.and_then(|slot| Some((slot, Arc::clone(&open).try_acquire_owned().ok()?)));
        let Some((slot, permit)) = permit else {
            // Over a cap, a request that shows the token is served all the
            // same (from a small reserve), so that floods from the client's
            // own address cannot hold it out: its head is looked at for a
            // moment, in a pool of its own, so that a storm of connections
            // that send nothing cannot fill the answers' slots first.
            let peek = token
                .as_ref()
                .and_then(|t| Some((t, Arc::clone(&peeking).try_acquire_owned().ok()?)));
            if let Some((token, peek)) = peek {
                let pools = (Arc::clone(&vetted), Arc::clone(&answering));
                let (token, app) = (Arc::clone(token), app.clone());
                tokio::spawn(async move {
                    if let Some((stream, head, reserve)) = reserve::over_cap(stream, &token, pools, peek).await {
                        let (io, hangup) = Stalling::replaying(stream, limits.write_timeout, head);
                        connection(io, hangup, None, app, limits, reserve).await;
                    }
                });
            } else if let Some(head) = token.as_deref().and_then(|t| reserve::shown_at_once(&stream, t)) {
                // The pool full: a head already there, with the token.
                if let Ok(reserve) = Arc::clone(&vetted).try_acquire_owned() {
                    let (io, hangup) = Stalling::replaying(stream, limits.write_timeout, head);
                    tokio::spawn(connection(io, hangup, None, app.clone(), limits, reserve));
                }
            } else if let Ok(answer) = Arc::clone(&answering).try_acquire_owned() {
                tokio::spawn(async move {
                    reserve::busy(stream).await;
                    drop(answer);
                });
            }
            continue;
        };
        let _ = stream.set_nodelay(true);
        let (io, hangup) = Stalling::new(stream, limits.write_timeout);
        tokio::spawn(connection(io, hangup, Some(slot), app.clone(), limits, permit));
    }
}

/// Serve one connection with hyper; `hold` (its place under a cap) is
/// kept until it ends. A connection served from the token's reserve
/// (`slot` None) is served one request only: the next, on a kept-alive
/// connection (a proxy's), was not looked at for the token.
async fn connection<H>(io: Stalling, hangup: Hangup, slot: Option<ClientSlot>, app: Router, limits: Limits, hold: H) {
    let once = slot.is_none();
    let inner = TowerToHyperService::new(app);
    let counted = Counted(Arc::new(Mutex::new(slot)));
    let service = hyper::service::service_fn(move |mut request: hyper::Request<hyper::body::Incoming>| {
        request.extensions_mut().insert(hangup.clone());
        request.extensions_mut().insert(counted.clone());
        inner.call(request)
    });
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(limits.header_timeout)
        // A client that shuts its side after the request (`nc -N`) waits for
        // the answer: without this, hyper dropped the request at the EOF
        // while its frames were being applied.
        .half_close(true)
        .keep_alive(!once);
    // A connection that ends badly (reset, timed out) ends alone.
    let _ = http.serve_connection(TokioIo::new(io), service).await;
    drop(hold);
}

/// Whether a connection's client has closed its side: a request's
/// extension, so that an event stream, which otherwise writes only now and
/// then, ends with its client. (hyper reads nothing while it writes an
/// answer when half-close is allowed, so this looks at the socket itself.)
#[derive(Debug, Clone)]
pub struct Hangup(Arc<TcpStream>);

impl Hangup {
    /// Resolves once the client has closed its side (or the socket
    /// failed). Bytes the client sent meanwhile are left for hyper.
    pub async fn closed(self) {
        let mut one = [0u8; 1];
        loop {
            match self.0.peek(&mut one).await {
                Ok(0) | Err(_) => return,
                // A request sent after this one: looked at again later.
                Ok(_) => tokio::time::sleep(Duration::from_secs(1)).await,
            }
        }
    }
}

/// A connection's socket, whose writes fail once they have made no
/// progress for a while: a client that never reads fills its socket's
/// buffers, and then its connection is closed instead of held for good.
/// The socket is shared with the connection's [`Hangup`].
pub struct Stalling {
    io: Arc<TcpStream>,
    /// Bytes already read from the socket, to be read again first.
    replay: Vec<u8>,
    stall: Duration,
    /// Running since the first write that could not proceed.
    since: Option<Pin<Box<Sleep>>>,
}

impl Stalling {
    /// `io`, whose writes may stall for at most `stall`, and the hangup
    /// that watches it.
    pub fn new(io: TcpStream, stall: Duration) -> (Self, Hangup) {
        Stalling::replaying(io, stall, Vec::new())
    }

    /// [`Stalling::new`] whose reads give `replay` first (a request head
    /// read to look for the token).
    pub fn replaying(io: TcpStream, stall: Duration, replay: Vec<u8>) -> (Self, Hangup) {
        let io = Arc::new(io);
        let hangup = Hangup(Arc::clone(&io));
        let stalling = Stalling {
            io,
            replay,
            stall,
            since: None,
        };
        (stalling, hangup)
    }

    /// What a write that got `poll` answers: progress resets the clock,
    /// waiting runs it, and when it has run out the write fails.
    fn watch<T>(&mut self, cx: &mut Context<'_>, poll: Poll<io::Result<T>>) -> Poll<io::Result<T>> {
        if poll.is_ready() {
            self.since = None;
            return poll;
        }
        let stall = self.stall;
        let since = self.since.get_or_insert_with(|| Box::pin(tokio::time::sleep(stall)));
        match since.as_mut().poll(cx) {
            Poll::Ready(()) => Poll::Ready(Err(io::Error::new(
                io::ErrorKind::TimedOut,
                "the client took nothing written to it for too long",
            ))),
            Poll::Pending => Poll::Pending,
        }
    }

    /// Write with `write` once the socket is writable (tokio's readiness
    /// loop, over a shared socket).
    fn poll_writing(
        &mut self,
        cx: &mut Context<'_>,
        write: impl Fn(&TcpStream) -> io::Result<usize>,
    ) -> Poll<io::Result<usize>> {
        let poll = loop {
            match self.io.poll_write_ready(cx) {
                Poll::Pending => break Poll::Pending,
                Poll::Ready(Err(e)) => break Poll::Ready(Err(e)),
                Poll::Ready(Ok(())) => match write(&self.io) {
                    Err(e) if e.kind() == io::ErrorKind::WouldBlock => continue,
                    done => break Poll::Ready(done),
                },
            }
        };
        self.watch(cx, poll)
    }
}

impl AsyncRead for Stalling {
    fn poll_read(self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        if !this.replay.is_empty() {
            let n = this.replay.len().min(buf.remaining());
            buf.put_slice(this.replay.get(..n).unwrap_or_default());
            this.replay.drain(..n);
            return Poll::Ready(Ok(()));
        }
        let io = &this.io;
        loop {
            match io.poll_read_ready(cx) {
                Poll::Pending => return Poll::Pending,
                Poll::Ready(Err(e)) => return Poll::Ready(Err(e)),
                Poll::Ready(Ok(())) => match io.try_read(buf.initialize_unfilled()) {
                    Ok(n) => {
                        buf.advance(n);
                        return Poll::Ready(Ok(()));
                    }
                    Err(e) if e.kind() == io::ErrorKind::WouldBlock => continue,
                    Err(e) => return Poll::Ready(Err(e)),
                },
            }
        }
    }
}

impl AsyncWrite for Stalling {
    fn poll_write(self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        self.get_mut().poll_writing(cx, |io| io.try_write(buf))
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        self.get_mut().poll_writing(cx, |io| io.try_write_vectored(bufs))
    }

    fn is_write_vectored(&self) -> bool {
        true
    }

    /// A socket has nothing of its own to flush.
    fn poll_flush(self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<io::Result<()>> {
        Poll::Ready(Ok(()))
    }

    /// The socket closes when the connection and its hangup let go of it
    /// (a shared tokio socket cannot shut one side).
    fn poll_shutdown(self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<io::Result<()>> {
        Poll::Ready(Ok(()))
    }
}
