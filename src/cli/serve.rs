//! `appraise serve`: many agents over HTTP on one shared profile, and the
//! dashboard to watch any of them.

use std::sync::Arc;
use std::sync::atomic::Ordering;

use super::live::{self, DEFAULT_ADDR};
use super::run::DialectArg;
use super::{ProfileArg, Status, load_model};
use crate::replay::DEFAULT_RATE_HZ;
use crate::serve::{Registry, Server};

/// Default and largest `--max-agents`.
const DEFAULT_MAX_AGENTS: usize = 10_000;
const MAX_MAX_AGENTS: usize = 1_000_000;

/// Arguments of `serve`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// Where to listen: HOST:PORT, or a port on 127.0.0.1.
    #[arg(value_name = "ADDR", default_value = DEFAULT_ADDR)]
    addr: String,
    #[command(flatten)]
    profile: ProfileArg,
    /// XML dialect of the actions.
    #[arg(long, value_enum, default_value_t = DialectArg::Bml)]
    dialect: DialectArg,
    /// Frame rate in Hz for frames that carry no `t`.
    #[arg(long, default_value_t = DEFAULT_RATE_HZ, value_name = "HZ", allow_negative_numbers = true)]
    rate: f64,
    /// Base seed: an agent created without a seed gets this one mixed with
    /// its id, as `run --agents --seed N` gives it.
    #[arg(long, default_value_t = 0, value_name = "N", allow_negative_numbers = true, value_parser = super::seed)]
    seed: u64,
    /// Most agents at once; creating one more answers 429.
    #[arg(long, default_value_t = DEFAULT_MAX_AGENTS, value_name = "N")]
    max_agents: usize,
    /// Threads serving connections (ticking runs on tokio's blocking pool).
    #[arg(long, default_value_t = 2, value_name = "N")]
    threads: usize,
    /// Creating, feeding and deleting agents needs this token
    /// (`Authorization: Bearer TOKEN`); default: `APPRAISE_TOKEN` from the
    /// environment, where `ps` does not show it. Reading stays open.
    #[arg(long, value_name = "TOKEN")]
    token: Option<String>,
    /// Most connections open at once; one more is answered 503.
    #[arg(long, default_value_t = crate::serve::limits::MAX_CONNECTIONS, value_name = "N")]
    max_connections: usize,
    /// Let pages from this web origin call the API (CORS).
    #[arg(long, value_name = "ORIGIN")]
    allow_origin: Option<String>,
}

/// Run `serve`.
pub(super) fn run(args: &Args) -> Status {
    let rate = match super::frame_rate(args.rate) {
        Ok(rate) => rate,
        Err(s) => return s,
    };
    if !(1..=MAX_MAX_AGENTS).contains(&args.max_agents) {
        eprintln!(
            "error: --max-agents must be between 1 and {MAX_MAX_AGENTS}, not {}",
            args.max_agents
        );
        return Status::Usage;
    }
    if !(1..=64).contains(&args.threads) {
        eprintln!("error: --threads must be between 1 and 64, not {}", args.threads);
        return Status::Usage;
    }
    let addr = match live::parse_addr(&args.addr) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return Status::Usage;
        }
    };
    let allow = match live::origin(args.allow_origin.as_deref()) {
        Ok(a) => a,
        Err(s) => return s,
    };
    let (loaded, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let registry = Arc::new(
        Registry::hosting(
            &model,
            &loaded.origin.to_string(),
            args.dialect.into(),
            rate,
            args.max_agents,
        )
        .seeded(args.seed),
    );
    if !(1..=65_536).contains(&args.max_connections) {
        eprintln!(
            "error: --max-connections must be between 1 and 65536, not {}",
            args.max_connections
        );
        return Status::Usage;
    }
    let token = args
        .token
        .clone()
        .or_else(|| std::env::var("APPRAISE_TOKEN").ok())
        .filter(|t| !t.is_empty());
    if token
        .as_ref()
        .is_some_and(|t| t.len() < 16 || t.chars().any(|c| c.is_whitespace() || c.is_control()))
    {
        eprintln!("error: a token is at least 16 characters, without spaces (e.g. `openssl rand -hex 16`)");
        return Status::Usage;
    }
    let access = crate::serve::Access { allow, token };
    let limits = crate::serve::Limits {
        max_connections: args.max_connections,
        ..crate::serve::Limits::default()
    };
    let guarded = access.token.is_some();
    let server = match Server::start_with(addr, registry, access, args.threads, limits) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot serve on {addr}: {e}");
            return Status::Usage;
        }
    };
    live::announce("HTTP API and dashboard", &server, guarded);
    eprintln!(
        "create an agent with `curl -X POST http://{}/api/agents` (see README, \"HTTP API\"); Ctrl-C stops",
        server.addr()
    );
    let stop = super::stop_on_signal();
    server.wait_until(|| stop.load(Ordering::Relaxed));
    eprintln!("stopped by a signal");
    Status::Ok
}
