//! The connection loop: every connection served by hyper's HTTP/1 with
//! a timeout on reading each request's head (a client that trickles its
//! headers, or a kept-alive connection left idle, is closed when it runs
//! out) and a cap on the connections open at once (one more is answered
//! `503` and closed). The router is axum's; only the accepting is ours.

use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use futures_util::future::{Either, select};
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpListener;
use tokio::sync::{Semaphore, oneshot};

/// How long a request's head may take to arrive, and how long a
/// kept-alive connection may wait for its next request.
pub const HEADER_TIMEOUT: Duration = Duration::from_secs(10);

/// Connections open at once, by default.
pub const MAX_CONNECTIONS: usize = 512;

/// What a server bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// See [`HEADER_TIMEOUT`].
    pub header_timeout: Duration,
    /// Connections open at once; one more gets `503`.
    pub max_connections: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            header_timeout: HEADER_TIMEOUT,
            max_connections: MAX_CONNECTIONS,
        }
    }
}

/// The answer to a connection over the cap.
const BUSY: &[u8] = b"HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/json\r\nconnection: close\r\nretry-after: 1\r\ncontent-length: 58\r\n\r\n{\"error\":\"too many connections are open: try again later\"}";

/// Answer a connection over the cap: the 503, then a clean close. What
/// the client sent is read and dropped for a moment first, so that the
/// close is not a reset that could cost the client the answer.
async fn busy(mut stream: tokio::net::TcpStream) {
    if stream.write_all(BUSY).await.is_err() {
        return;
    }
    let _ = stream.shutdown().await;
    let mut sink = [0u8; 1024];
    let drain = async { while matches!(stream.read(&mut sink).await, Ok(n) if n > 0) {} };
    let _ = tokio::time::timeout(Duration::from_secs(1), drain).await;
}

/// Accept connections on `listener` and serve each with `app` until
/// `stop` fires (or the listener fails).
pub async fn serve(listener: TcpListener, app: Router, limits: Limits, mut stop: oneshot::Receiver<()>) {
    let open = Arc::new(Semaphore::new(limits.max_connections.max(1)));
    loop {
        let accepted = match select(std::pin::pin!(listener.accept()), &mut stop).await {
            Either::Left((a, _)) => a,
            Either::Right(_) => return,
        };
        let stream = match accepted {
            Ok((stream, _)) => stream,
            // A failed accept (out of descriptors, a connection reset
            // before it was taken) is that connection's, not the server's.
            Err(_) => {
                tokio::time::sleep(Duration::from_millis(10)).await;
                continue;
            }
        };
        let Ok(permit) = Arc::clone(&open).try_acquire_owned() else {
            tokio::spawn(busy(stream));
            continue;
        };
        let _ = stream.set_nodelay(true);
        let service = TowerToHyperService::new(app.clone());
        tokio::spawn(async move {
            let mut http = hyper::server::conn::http1::Builder::new();
            http.timer(TokioTimer::new()).header_read_timeout(limits.header_timeout);
            // A connection that ends badly (reset, timed out) ends alone.
            let _ = http.serve_connection(TokioIo::new(stream), service).await;
            drop(permit);
        });
    }
}
