//! `--serve` of `run` and `ros`: the live dashboard beside a run, and the
//! address rules shared with `appraise serve`.

#[cfg(feature = "serve")]
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
#[cfg(feature = "serve")]
use std::sync::atomic::Ordering;

use super::Status;
use crate::model::Model;
use crate::output::xml::Dialect;

#[cfg(feature = "serve")]
use crate::serve::{self, Publisher, Registry, Server};

/// The address `--serve` binds when given no value.
pub(super) const DEFAULT_ADDR: &str = "127.0.0.1:7878";

/// `--serve [ADDR]` and `--allow-origin`.
#[derive(Debug, clap::Args)]
pub(super) struct ServeArgs {
    /// Serve a live dashboard of the run in a web browser, on ADDR
    /// (default 127.0.0.1:7878; a bare port means 127.0.0.1); the address
    /// is printed on stderr. After the input ends it stays up until Ctrl-C.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = DEFAULT_ADDR)]
    pub serve: Option<String>,
    /// Let pages from this web origin call the API (CORS), e.g.
    /// `http://localhost:3000`. None by default.
    #[arg(long, value_name = "ORIGIN")]
    pub allow_origin: Option<String>,
    #[command(flatten)]
    pub names: NameArgs,
}

/// `--allow-host`: the names a server may be called by.
#[derive(Debug, clap::Args)]
pub(super) struct NameArgs {
    /// A host name the server may be called by (in `Host`), besides IP
    /// addresses and `localhost`; repeatable. Others are refused (403),
    /// so that a page cannot rename the server (DNS rebinding).
    #[arg(long, value_name = "NAME")]
    pub allow_host: Vec<String>,
}

#[cfg(feature = "serve")]
impl NameArgs {
    /// The names, lower case, or the error said for one that is not a
    /// host name.
    pub(super) fn hosts(&self) -> Result<Vec<String>, Status> {
        self.allow_host
            .iter()
            .map(|name| {
                let plain = !name.is_empty()
                    && name.len() <= 253
                    && name
                        .bytes()
                        .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'.');
                if plain {
                    Ok(name.trim_end_matches('.').to_ascii_lowercase())
                } else {
                    eprintln!(
                        "error: --allow-host `{name}` is not a host name (letters, digits, `-` and `.`; no port)"
                    );
                    Err(Status::Usage)
                }
            })
            .collect()
    }
}

/// A bind address from the command line: `HOST:PORT`, or a bare port on
/// loopback. Names are looked up (`localhost:7878`).
#[cfg(feature = "serve")]
pub(super) fn parse_addr(text: &str) -> Result<SocketAddr, String> {
    let text = text.trim();
    if let Ok(port) = text.trim_start_matches(':').parse::<u16>() {
        return Ok(SocketAddr::from(([127, 0, 0, 1], port)));
    }
    text.to_socket_addrs()
        .map_err(|e| format!("`{text}` is not an address to serve on (HOST:PORT or a port): {e}"))?
        .next()
        .ok_or_else(|| format!("`{text}` names no address"))
}

/// Say where the server is, and warn if other machines can reach it.
#[cfg(feature = "serve")]
pub(super) fn announce(what: &str, server: &Server, guarded: bool) {
    let addr = server.addr();
    let shown = if addr.ip().is_unspecified() {
        format!("http://127.0.0.1:{} (and every interface)", addr.port())
    } else {
        format!("http://{addr}")
    };
    eprintln!("{what} at {shown}");
    if !serve::is_loopback(&addr) {
        if guarded {
            eprintln!(
                "warning: {addr} is reachable from other machines: anyone who can reach it can read the agents' state (changing them needs the token)"
            );
        } else {
            eprintln!(
                "warning: {addr} is reachable from other machines, and the server has no authentication: anyone who can reach it can read the agents' state{}",
                if what.contains("API") {
                    " and feed them (see --token)"
                } else {
                    ""
                }
            );
        }
    }
}

/// The `--allow-origin` origin, checked.
#[cfg(feature = "serve")]
pub(super) fn origin(text: Option<&str>) -> Result<Option<serve::Origin>, Status> {
    text.map(serve::Origin::parse).transpose().map_err(|e| {
        eprintln!("error: --allow-origin {e}");
        Status::Usage
    })
}

/// The dashboard of a run: its server, and the publisher the run feeds.
pub(super) struct Dashboard {
    #[cfg(feature = "serve")]
    server: Server,
    #[cfg(feature = "serve")]
    publisher: Option<Publisher>,
}

impl Dashboard {
    /// Start serving if `--serve` was given; the agent is called `agent`.
    #[cfg(feature = "serve")]
    pub(super) fn start(
        args: &ServeArgs,
        model: &Arc<Model>,
        origin_label: &str,
        dialect: Dialect,
        agent: &str,
        expressions: crate::expression::Expressions,
    ) -> Result<Option<Dashboard>, Status> {
        let Some(addr) = args.serve.as_deref() else {
            if args.allow_origin.is_some() {
                eprintln!("warning: --allow-origin has no effect without --serve");
            }
            return Ok(None);
        };
        let addr = parse_addr(addr).map_err(|e| {
            eprintln!("error: --serve {e}");
            Status::Usage
        })?;
        let access = serve::Access {
            allow: origin(args.allow_origin.as_deref())?,
            token: None,
            hosts: args.names.hosts()?,
        };
        let board = crate::serve::board::Board::new(agent, model);
        let (mut publisher, subs) = Publisher::new(board, dialect);
        // The dashboard says each tick in sentences; the host's session explains.
        publisher.explaining();
        let profile = publisher.profile_channel(model, origin_label, expressions);
        let registry = Arc::new(Registry::single(agent, subs, profile));
        let server = Server::start_with(addr, registry, access, 1, serve::Limits::default()).map_err(|e| {
            eprintln!("error: cannot serve on {addr}: {e}");
            Status::Usage
        })?;
        announce("dashboard", &server, false);
        Ok(Some(Dashboard {
            server,
            publisher: Some(publisher),
        }))
    }

    /// Without the `serve` feature, `--serve` is refused.
    #[cfg(not(feature = "serve"))]
    pub(super) fn start(
        args: &ServeArgs,
        _model: &Arc<Model>,
        _origin_label: &str,
        _dialect: Dialect,
        _agent: &str,
        _expressions: crate::expression::Expressions,
    ) -> Result<Option<Dashboard>, Status> {
        if args.serve.is_some() {
            eprintln!("error: this appraise was built without the `serve` feature: no --serve");
            return Err(Status::Usage);
        }
        Ok(None)
    }

    /// The publisher for the run to feed (once).
    #[cfg(feature = "serve")]
    pub(super) fn publisher(&mut self) -> Option<Publisher> {
        self.publisher.take()
    }

    /// The input ended: keep the page up until a signal.
    #[cfg(feature = "serve")]
    pub(super) fn linger(self, stop: &Arc<AtomicBool>) {
        if stop.load(Ordering::Relaxed) {
            return;
        }
        eprintln!(
            "the input ended; the dashboard stays up at http://{} until Ctrl-C",
            self.server.addr()
        );
        self.server.wait_until(|| stop.load(Ordering::Relaxed));
    }

    /// Without the `serve` feature there is never a dashboard to keep.
    #[cfg(not(feature = "serve"))]
    pub(super) fn linger(self, _stop: &Arc<AtomicBool>) {}
}
