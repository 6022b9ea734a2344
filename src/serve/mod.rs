//! Serving: the live dashboard of `run --serve` and `ros --serve`, and the
//! many-agent HTTP API of `appraise serve` (feature `serve`, on by default).
//!
//! axum on a tokio runtime of its own threads: the engine keeps its thread
//! (the replay loop, or the blocking pool for `appraise serve`'s requests)
//! and hands updates over through channels that never block it
//! ([`publish`]). The listener is bound before the runtime starts, so a
//! busy port is a plain error at start-up. Connections are accepted by a
//! loop of our own on hyper ([`limits`]), not `axum::serve`, so that a
//! server left running bounds them: how long a request's head and body
//! may take (and a kept-alive connection may idle), how long a write may
//! stall, and how many are open at once, per client and as event streams.

pub mod agents;
pub mod board;
pub mod gate;
pub mod json;
pub mod limits;
pub mod publish;
mod request;
mod reserve;
pub mod routes;

use std::io;
use std::net::{SocketAddr, TcpListener};
use std::sync::Arc;
use std::time::Duration;

use axum::http::HeaderValue;
use tokio::sync::oneshot;

pub use agents::Registry;
pub use gate::Access;
pub use limits::Limits;
pub use publish::{Publisher, Subscriptions};

/// How often `appraise serve` sends out boards whose agent got no more
/// frames since its last one was sent.
const FLUSH_EVERY: Duration = Duration::from_millis(50);

/// A web origin allowed to call the API from its pages (CORS).
#[derive(Debug, Clone)]
pub struct Origin(HeaderValue);

impl Origin {
    /// `http://host[:port]` or `https://…`, checked.
    pub fn parse(text: &str) -> Result<Origin, String> {
        let scheme = text.starts_with("http://") || text.starts_with("https://");
        match HeaderValue::from_str(text) {
            Ok(v) if scheme && !text.ends_with('/') => Ok(Origin(v)),
            _ => Err(format!(
                "`{text}` is not a web origin (http://host:port or https://host, no path)"
            )),
        }
    }
}

/// A running server; dropping it stops it.
pub struct Server {
    addr: SocketAddr,
    runtime: Option<tokio::runtime::Runtime>,
    stop: Option<oneshot::Sender<()>>,
}

impl Server {
    /// Bind `addr` and serve `registry` on `threads` threads of their own,
    /// within the default [`Limits`].
    pub fn start(
        addr: SocketAddr,
        registry: Arc<Registry>,
        allow_origin: Option<Origin>,
        threads: usize,
    ) -> io::Result<Server> {
        Server::start_with(addr, registry, Access::open(allow_origin), threads, Limits::default())
    }

    /// [`Server::start`] with who may change state and the limits given.
    pub fn start_with(
        addr: SocketAddr,
        registry: Arc<Registry>,
        access: Access,
        threads: usize,
        limits: Limits,
    ) -> io::Result<Server> {
        let listener = TcpListener::bind(addr)?;
        listener.set_nonblocking(true)?;
        let addr = listener.local_addr()?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(threads.max(1))
            .thread_name("appraise-http")
            .enable_io()
            .enable_time()
            .build()?;
        let (stop, stopped) = oneshot::channel::<()>();
        let token = access.token.as_deref().map(Arc::from);
        let app = routes::router_with(Arc::clone(&registry), access, Some(addr))
            .layer(axum::Extension(gate::Bounds::new(&limits)));
        let listener = {
            let _entered = runtime.enter();
            tokio::net::TcpListener::from_std(listener)?
        };
        if registry.hosts() {
            let registry = Arc::clone(&registry);
            runtime.spawn(async move {
                let mut every = tokio::time::interval(FLUSH_EVERY);
                loop {
                    every.tick().await;
                    registry.flush_due();
                }
            });
        }
        runtime.spawn(limits::serve(listener, app, limits, token, stopped));
        Ok(Server {
            addr,
            runtime: Some(runtime),
            stop: Some(stop),
        })
    }

    /// The address bound (the port, when 0 was asked).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Block the calling thread until `done` says so, checking every 50 ms.
    pub fn wait_until(&self, mut done: impl FnMut() -> bool) {
        while !done() {
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        // Open event streams never end by themselves: give connections a
        // moment, then stop the runtime.
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(Duration::from_millis(200));
        }
    }
}

/// Whether an address is only reachable from this machine.
pub fn is_loopback(addr: &SocketAddr) -> bool {
    addr.ip().is_loopback()
}
