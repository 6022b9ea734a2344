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
    /// (`Authorization: Bearer TOKEN`; at least 16 visible ASCII
    /// characters, e.g. `openssl rand -hex 16`); default: `APPRAISE_TOKEN`
    /// from the environment, where `ps` does not show it. Empty is an
    /// error. Reading stays open.
    #[arg(long, value_name = "TOKEN")]
    token: Option<String>,
    /// Serve an address other machines can reach (not loopback) without a
    /// token: anyone who can reach it may create, feed and delete agents.
    #[arg(long)]
    no_token_on_network: bool,
    /// Most connections open at once; one more is answered 503 (at most
    /// what the process may open: `ulimit -n`, less a reserve).
    #[arg(long, value_name = "N")]
    max_connections: Option<usize>,
    /// Most event streams (`/live`, `/events`) open at once, within
    /// --max-connections; default: a quarter of it.
    #[arg(long, value_name = "N")]
    max_streams: Option<usize>,
    /// Most connections open at once from one client address (every
    /// process of one machine shares its address); default: 64, or
    /// --max-connections if lower.
    #[arg(long, value_name = "N")]
    max_per_client: Option<usize>,
    /// Let pages from this web origin call the API (CORS).
    #[arg(long, value_name = "ORIGIN")]
    allow_origin: Option<String>,
    #[command(flatten)]
    names: super::live::NameArgs,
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
    // A many-agent stream names its agents by `agent`, checked as `run
    // --agents` checks its key: a channel of that name cannot be both.
    if let Err(e) = crate::agents::AgentKey::new(&model, crate::serve::agents::AGENT_KEY) {
        eprintln!("error: {e}: `appraise serve` names a stream's agents by `agent`");
        return Status::Failure;
    }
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
    let Some(limits) = limits(args) else {
        return Status::Usage;
    };
    let token = match token(args.token.as_deref(), std::env::var_os("APPRAISE_TOKEN")) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return Status::Usage;
        }
    };
    if token.is_none() && !crate::serve::is_loopback(&addr) && !args.no_token_on_network {
        eprintln!(
            "error: {addr} is reachable from other machines: give a token (--token, or APPRAISE_TOKEN), or --no-token-on-network to let anyone who reaches it change agents"
        );
        return Status::Usage;
    }
    let Ok(hosts) = args.names.hosts() else {
        return Status::Usage;
    };
    let access = crate::serve::Access { allow, token, hosts };
    let guarded = access.token.is_some();
    let server = match Server::start_with(addr, registry, access, args.threads, limits) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot serve on {addr}: {e}");
            return Status::Usage;
        }
    };
    live::announce("HTTP API and dashboard", &server, guarded);
    if guarded {
        eprintln!("changing agents needs the token (`Authorization: Bearer TOKEN`); reading does not");
    } else {
        eprintln!("no token: any client that reaches the server may create, feed and delete agents (see --token)");
    }
    eprintln!(
        "create an agent with `curl -X POST http://{}/api/agents` (see README, \"HTTP API\"); Ctrl-C stops",
        server.addr()
    );
    let stop = super::stop_on_signal();
    server.wait_until(|| stop.load(Ordering::Relaxed));
    eprintln!("stopped by a signal");
    Status::Ok
}

/// The token in force: `--token`, else `APPRAISE_TOKEN`, else none. One
/// given empty is an error (an unset variable in `--token "$T"` must not
/// turn the check off), and so is one that a header cannot carry as
/// typed: fewer than [`MIN_TOKEN`] bytes, or any outside visible ASCII.
fn token(flag: Option<&str>, env: Option<std::ffi::OsString>) -> Result<Option<String>, String> {
    let (token, from) = match (flag, env) {
        (Some(t), _) => (t.to_string(), "--token"),
        (None, Some(t)) => (
            t.into_string().map_err(|_| "APPRAISE_TOKEN is not UTF-8".to_string())?,
            "APPRAISE_TOKEN",
        ),
        (None, None) => return Ok(None),
    };
    if token.is_empty() {
        return Err(format!(
            "{from} is empty: give a token (e.g. `openssl rand -hex 16`), or leave {from} out to serve without one"
        ));
    }
    if token.len() < MIN_TOKEN || !token.bytes().all(|b| b.is_ascii_graphic()) {
        return Err(format!(
            "{from}: a token is at least {MIN_TOKEN} characters, visible ASCII without spaces (e.g. `openssl rand -hex 16`)"
        ));
    }
    Ok(Some(token))
}

/// The shortest token accepted, in bytes (16 hex digits are 64 bits).
const MIN_TOKEN: usize = 16;

/// The connection limits of the flags, checked against what the process
/// may open (the error said when not).
fn limits(args: &Args) -> Option<crate::serve::Limits> {
    use crate::serve::limits::MAX_CONNECTIONS;
    let room = descriptor_room();
    let max_connections = match (args.max_connections, room) {
        (Some(n), _) if !(1..=65_536).contains(&n) => {
            eprintln!("error: --max-connections must be between 1 and 65536, not {n}");
            return None;
        }
        (Some(n), Some(room)) if n > room.free => {
            eprintln!(
                "error: --max-connections {n} is more than this process may open: its file limit (`ulimit -n`) is {}, so at most {} (or raise `ulimit -n`)",
                room.limit, room.free
            );
            return None;
        }
        (Some(n), _) => n,
        (None, Some(room)) if MAX_CONNECTIONS > room.free => {
            eprintln!(
                "warning: at most {} connections at once, not {MAX_CONNECTIONS}: the process's file limit (`ulimit -n`) is {}",
                room.free, room.limit
            );
            room.free.max(1)
        }
        (None, _) => MAX_CONNECTIONS,
    };
    let mut limits = crate::serve::Limits::with_connections(max_connections);
    if let Some(n) = args.max_streams {
        if !(1..=max_connections).contains(&n) {
            eprintln!("error: --max-streams must be between 1 and --max-connections ({max_connections}), not {n}");
            return None;
        }
        limits.max_streams = n;
    }
    let per_client = args
        .max_per_client
        .unwrap_or(crate::serve::limits::MAX_PER_CLIENT.min(max_connections));
    if !(1..=max_connections).contains(&per_client) {
        eprintln!(
            "error: --max-per-client must be between 1 and --max-connections ({max_connections}), not {per_client}"
        );
        return None;
    }
    limits.max_per_client = per_client;
    Some(limits)
}

#[cfg(test)]
mod tests {
    use super::token;

    #[test]
    fn an_empty_or_unsendable_token_is_an_error() {
        let env = |t: &str| Some(std::ffi::OsString::from(t));
        let good = "0123456789abcdef";
        assert_eq!(token(None, None), Ok(None));
        assert_eq!(token(Some(good), None), Ok(Some(good.to_string())));
        assert_eq!(token(None, env(good)), Ok(Some(good.to_string())));
        // An empty flag does not fall back to the environment, nor to none.
        assert!(token(Some(""), env(good)).unwrap_err().contains("--token is empty"));
        assert!(token(None, env("")).unwrap_err().contains("APPRAISE_TOKEN is empty"));
        for bad in [
            "0123456789abcde",
            "éééééééééééééééé",
            "0123456789 abcdef",
            "0123456789abcdef\t",
        ] {
            assert!(token(Some(bad), None).is_err(), "{bad:?}");
        }
    }
}

/// What the process may still open, as connections.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Room {
    /// The soft limit on open files (`ulimit -n`).
    limit: usize,
    /// How many connections fit: the limit, less the files open now and a
    /// reserve (answers over a cap, the runtime's own).
    free: usize,
}

/// The process's [`Room`] for connections, where the system says (Linux:
/// `/proc/self/limits` and `/proc/self/fd`); `None` elsewhere.
pub(super) fn descriptor_room() -> Option<Room> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let limit = soft_open_files(&limits)?;
    let open = std::fs::read_dir("/proc/self/fd").ok()?.count();
    Some(Room {
        limit,
        free: limit.saturating_sub(open + crate::serve::limits::RESERVED_FILES),
    })
}

/// The soft "Max open files" of a `/proc/PID/limits` text (`unlimited` as
/// the largest number).
fn soft_open_files(limits: &str) -> Option<usize> {
    let line = limits.lines().find(|l| l.starts_with("Max open files"))?;
    let soft = line.trim_start_matches("Max open files").split_whitespace().next()?;
    if soft == "unlimited" {
        return Some(usize::MAX);
    }
    soft.parse().ok()
}

#[cfg(test)]
mod room_tests {
    use super::soft_open_files;

    #[test]
    fn the_soft_file_limit_is_read_from_proc() {
        let text = "Limit                     Soft Limit           Hard Limit           Units\nMax cpu time              unlimited            unlimited            seconds\nMax open files            256                  524288               files\n";
        assert_eq!(soft_open_files(text), Some(256));
        assert_eq!(
            soft_open_files("Max open files unlimited unlimited files"),
            Some(usize::MAX)
        );
        assert_eq!(soft_open_files("Max processes 10 10"), None);
    }
}
