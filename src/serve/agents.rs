//! The agents a server shows: the one agent `run --serve` replays, or the
//! many that `appraise serve` hosts on one shared profile, created, fed,
//! read and deleted by HTTP clients.
//!
//! Each hosted agent is its own [`Session`] behind its own lock, so a
//! request for one agent never touches another's state, and a bad frame
//! stops only the request that carried it. Nothing here knows HTTP: every
//! operation returns JSON or an [`ApiError`] with its status code.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, PoisonError, RwLock, TryLockError};

use tokio::sync::watch;

use super::publish::{Publisher, Subscriptions};
use super::{json, request};
use crate::config::{Rate, SessionConfig};
use crate::crowd;
use crate::host::{self, Clock};
use crate::input::{FrameError, route};
use crate::model::Model;
use crate::output::xml::Dialect;
use crate::replay::Session;
use crate::serve::board::Board;

/// Longest agent id.
pub const MAX_ID_LEN: usize = 64;

/// The key naming a line's agent in a many-agent stream.
pub const AGENT_KEY: &str = "agent";

/// The key ending an agent in a many-agent stream (unless it is a channel).
const END_KEY: &str = "end";

/// An error for a client: an HTTP status and a JSON body.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ApiError {
    /// The status code.
    pub status: u16,
    /// `{"error": ...}`, with the line and field of a bad frame.
    pub body: String,
}

impl ApiError {
    /// An error with only a message.
    pub fn new(status: u16, message: &str) -> ApiError {
        ApiError {
            status,
            body: json::error(message, None, None, None),
        }
    }
}

/// One agent hosted by `appraise serve`.
struct Hosted {
    session: Session,
    publisher: Publisher,
}

/// What the server keeps of an agent.
struct Entry {
    subs: Subscriptions,
    hosted: Option<Arc<Mutex<Hosted>>>,
}

/// How `appraise serve` makes agents.
struct Host {
    model: Arc<Model>,
    dialect: Dialect,
    rate: Rate,
    limit: usize,
    /// The base of the seeds of agents created without one.
    seed: u64,
}

/// The agents of one server.
pub struct Registry {
    entries: RwLock<BTreeMap<String, Entry>>,
    profile: watch::Receiver<Arc<str>>,
    host: Option<Host>,
    created: Mutex<u64>,
    /// Agents whose last board is held back by the rate limit.
    waiting: Mutex<Vec<Arc<Mutex<Hosted>>>>,
    /// "Now" for that rate limit, and for the publishers of hosted agents.
    clock: Arc<dyn Clock>,
}

impl Registry {
    /// This registry seeding an agent created without a seed from `base`
    /// and its id ([`crowd::agent_seed`]), as `run --agents` does, so that
    /// an agent behaves alike in either.
    pub fn seeded(mut self, base: u64) -> Registry {
        if let Some(host) = self.host.as_mut() {
            host.seed = base;
        }
        self
    }

    /// The single agent that `run --serve` (or `ros --serve`) drives.
    pub fn single(id: &str, subs: Subscriptions, profile: watch::Receiver<Arc<str>>) -> Registry {
        let mut entries = BTreeMap::new();
        entries.insert(id.to_string(), Entry { subs, hosted: None });
        Registry {
            entries: RwLock::new(entries),
            profile,
            host: None,
            created: Mutex::new(0),
            waiting: Mutex::default(),
            clock: host::wall(),
        }
    }

    /// Agents created by clients on `model`, at most `limit` at once.
    pub fn hosting(model: &Arc<Model>, origin: &str, dialect: Dialect, rate: Rate, limit: usize) -> Registry {
        let shipped = crate::expression::Expressions::shipped();
        let (_, profile) = watch::channel(Arc::from(json::profile(model, origin, 1, &shipped)));
        Registry {
            entries: RwLock::new(BTreeMap::new()),
            profile,
            host: Some(Host {
                model: Arc::clone(model),
                dialect,
                rate,
                limit,
                seed: 0,
            }),
            created: Mutex::new(0),
            waiting: Mutex::default(),
            clock: host::wall(),
        }
    }

    /// This registry on a clock of the caller's (a test's manual one).
    pub fn on_clock(mut self, clock: Arc<dyn Clock>) -> Registry {
        self.clock = clock;
        self
    }

    /// Whether clients may create, feed and delete agents.
    pub fn hosts(&self) -> bool {
        self.host.is_some()
    }

    /// The profile's shape, as JSON.
    pub fn profile(&self) -> Arc<str> {
        Arc::clone(&self.profile.borrow())
    }

    /// `{agents: [id…], limit}`.
    pub fn list(&self) -> String {
        let entries = self.entries.read().unwrap_or_else(PoisonError::into_inner);
        let limit = self.host.as_ref().map_or(entries.len(), |h| h.limit);
        json::agents(entries.keys().map(String::as_str), limit)
    }

    /// Create an agent from a `POST /api/agents` body; its id as JSON.
    pub fn create(&self, body: &str) -> Result<String, ApiError> {
        let Some(host) = &self.host else {
            return Err(not_hosting());
        };
        let wanted = request::new_agent(body).map_err(|e| ApiError::new(400, &format!("bad agent request: {e}")))?;
        if let Some(id) = &wanted.id {
            check_id(id)?;
        }
        let mut entries = self.entries.write().unwrap_or_else(PoisonError::into_inner);
        if let Some(id) = wanted.id.as_ref().filter(|id| entries.contains_key(*id)) {
            return Err(ApiError::new(409, &format!("agent `{id}` exists already")));
        }
        if entries.len() >= host.limit {
            return Err(full(host.limit));
        }
        let id = match wanted.id {
            Some(id) => id,
            None => {
                let mut n = self.created.lock().unwrap_or_else(PoisonError::into_inner);
                loop {
                    *n += 1;
                    let id = format!("agent-{n}");
                    if !entries.contains_key(&id) {
                        break id;
                    }
                }
            }
        };
        host.add(&mut entries, &id, wanted.seed, &self.clock);
        Ok(json::agents(std::iter::once(id.as_str()), host.limit))
    }

    /// Feed a many-agent stream (`POST /api/frames`): each line names its
    /// agent by `agent`, as `run --agents` reads it; an agent not hosted yet
    /// is created on its first line (with `--seed` and its id), and
    /// `{"agent": ID, "end": true}` deletes it. A bad line stops there, as
    /// for one agent's frames; the reply lists every action in line order.
    pub fn feed_stream(&self, body: &str) -> Result<String, ApiError> {
        let Some(host) = &self.host else {
            return Err(not_hosting());
        };
        let (mut ticks, mut actions, mut touched) = (0u64, Vec::new(), Vec::new());
        let fed = self.stream_lines(host, body, &mut ticks, &mut actions, &mut touched);
        // Every agent fed shows its board, whether or not a line was bad.
        for hosted in touched {
            self.settle(hosted);
        }
        fed.map(|()| json::fed_stream(ticks, &actions))
    }

    fn stream_lines(
        &self,
        host: &Host,
        body: &str,
        ticks: &mut u64,
        actions: &mut Vec<String>,
        touched: &mut Vec<Arc<Mutex<Hosted>>>,
    ) -> Result<(), ApiError> {
        let end_key = host.model.channel_by_name(END_KEY).is_none().then_some(END_KEY);
        for (i, line) in body.lines().enumerate() {
            let number = i as u64 + 1;
            if line.trim().is_empty() {
                continue;
            }
            let bad = |message: &str, field: Option<&str>| bad_line(number, None, message, field, *ticks);
            let to = route::route(line, AGENT_KEY, end_key).map_err(|e| bad(&e.to_string(), Some(AGENT_KEY)))?;
            check_id(&to.agent).map_err(|_| bad(&bad_id(&to.agent), Some(AGENT_KEY)))?;
            let id = to.agent.as_ref();
            let known = (!to.end).then(|| self.hosted(id)).flatten();
            let hosted = match known {
                Some(h) => h,
                None => {
                    let mut entries = self.entries.write().unwrap_or_else(PoisonError::into_inner);
                    if to.end {
                        entries.remove(id);
                        continue;
                    }
                    match entries.get(id).and_then(|e| e.hosted.clone()) {
                        // Created meanwhile, by another request.
                        Some(h) => h,
                        None if entries.len() >= host.limit => {
                            return Err(ApiError {
                                status: 429,
                                ..bad(&full_message(host.limit), None)
                            });
                        }
                        None => host.add(&mut entries, id, None, &self.clock),
                    }
                }
            };
            let fed = hosted
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .feed_line(line, ticks, actions);
            if !touched.iter().any(|t| Arc::ptr_eq(t, &hosted)) {
                touched.push(hosted);
            }
            fed.map_err(|e| bad_line(number, e.column, &e.to_string(), e.field.as_deref(), *ticks))?;
        }
        Ok(())
    }

    /// A hosted agent, if there is one by this id.
    fn hosted(&self, id: &str) -> Option<Arc<Mutex<Hosted>>> {
        let entries = self.entries.read().unwrap_or_else(PoisonError::into_inner);
        entries.get(id).and_then(|e| e.hosted.clone())
    }

    /// Delete an agent; its streams end.
    pub fn delete(&self, id: &str) -> Result<(), ApiError> {
        if !self.hosts() {
            return Err(not_hosting());
        }
        let mut entries = self.entries.write().unwrap_or_else(PoisonError::into_inner);
        entries.remove(id).map(|_| ()).ok_or_else(|| no_agent(id))
    }

    /// An agent's board, as JSON: as it is now, or, while the agent is
    /// busy ticking a body of frames, the newest one it sent out (at most
    /// about 30 ms old). A read never waits for an agent: it runs on the
    /// server's IO threads, where waiting would stall every other request.
    pub fn board(&self, id: &str) -> Result<Arc<str>, ApiError> {
        let entries = self.entries.read().unwrap_or_else(PoisonError::into_inner);
        let entry = entries.get(id).ok_or_else(|| no_agent(id))?;
        Ok(match entry.hosted.as_ref().map(|h| h.try_lock()) {
            Some(Ok(hosted)) => Arc::from(json::board(&hosted.publisher.board)),
            Some(Err(TryLockError::Poisoned(p))) => Arc::from(json::board(&p.into_inner().publisher.board)),
            Some(Err(TryLockError::WouldBlock)) | None => Arc::clone(&entry.subs.board.borrow()),
        })
    }

    /// An agent's subscriptions.
    pub fn subscribe(&self, id: &str) -> Result<Subscriptions, ApiError> {
        let entries = self.entries.read().unwrap_or_else(PoisonError::into_inner);
        entries.get(id).map(|e| e.subs.clone()).ok_or_else(|| no_agent(id))
    }

    /// Feed frames (one JSON object per line) to an agent, one tick each,
    /// in order. A bad line stops there: the lines before it were applied,
    /// and the error says which line, which field and how many applied.
    pub fn feed(&self, id: &str, body: &str) -> Result<String, ApiError> {
        let hosted = {
            let entries = self.entries.read().unwrap_or_else(PoisonError::into_inner);
            let entry = entries.get(id).ok_or_else(|| no_agent(id))?;
            entry.hosted.clone().ok_or_else(not_hosting)?
        };
        let mut guard = hosted.lock().unwrap_or_else(PoisonError::into_inner);
        let (mut ticks, mut actions) = (0u64, Vec::new());
        for (i, line) in body.lines().enumerate() {
            let number = i as u64 + 1;
            if let Err(e) = guard.feed_line(line, &mut ticks, &mut actions) {
                return Err(bad_line(number, e.column, &e.to_string(), e.field.as_deref(), ticks));
            }
        }
        let reply = json::fed(&guard.publisher.board, ticks, &actions);
        drop(guard);
        self.settle(hosted);
        Ok(reply)
    }

    /// After a request fed an agent: its board goes out now if it is due,
    /// else it waits for [`Registry::flush_due`].
    fn settle(&self, hosted: Arc<Mutex<Hosted>>) {
        let mut guard = hosted.lock().unwrap_or_else(PoisonError::into_inner);
        guard.publisher.flush_if_due(self.clock.now());
        if guard.publisher.due().is_some() {
            drop(guard);
            self.waiting.lock().unwrap_or_else(PoisonError::into_inner).push(hosted);
        }
    }

    /// Send out the boards held back by the rate limit, once due (the
    /// server calls this every 50 ms, so an agent's last frames are shown
    /// even when no more come). Only agents fed since are looked at.
    pub fn flush_due(&self) {
        let now = self.clock.now();
        let waiting = std::mem::take(&mut *self.waiting.lock().unwrap_or_else(PoisonError::into_inner));
        let mut still = Vec::new();
        for hosted in waiting {
            // An agent busy with a request sends its own board.
            let done = match hosted.try_lock() {
                Ok(mut h) => {
                    h.publisher.flush_if_due(now);
                    h.publisher.due().is_none()
                }
                Err(_) => true,
            };
            if !done {
                still.push(hosted);
            }
        }
        if !still.is_empty() {
            self.waiting
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .extend(still);
        }
    }
}

/// Ids are short and plain names, so they fit in a path and a log line;
/// never a path segment of its own (`.`, `..`, a leading dot).
fn check_id(id: &str) -> Result<(), ApiError> {
    let plain = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
    if id.is_empty() || id.len() > MAX_ID_LEN || !id.chars().all(plain) || id.starts_with('.') {
        return Err(ApiError::new(400, &bad_id(id)));
    }
    Ok(())
}

/// A bad line of a request: 400, saying which line (and column), which
/// field, and how many ticks ran before it.
fn bad_line(number: u64, column: Option<usize>, message: &str, field: Option<&str>, ticks: u64) -> ApiError {
    let at = match column {
        Some(c) => format!("line {number}, column {c}"),
        None => format!("line {number}"),
    };
    ApiError {
        status: 400,
        body: json::error(&format!("{at}: {message}"), Some(number), field, Some(ticks)),
    }
}

impl Hosted {
    /// One line of frames: a tick, its action (if any) added to `actions`;
    /// a bad line is the error, with the board sent out as it stands.
    fn feed_line(&mut self, line: &str, ticks: &mut u64, actions: &mut Vec<String>) -> Result<(), FrameError> {
        let Hosted { session, publisher } = self;
        match session.feed(line) {
            Ok(Some(ticked)) => {
                publisher.observe(ticked);
                *ticks += 1;
                if let (Some(_), Some(sent)) = (&publisher.board.last_action, publisher.board.actions.back()) {
                    actions.push(sent.xml.clone());
                }
                Ok(())
            }
            Ok(None) => Ok(()),
            Err(e) => {
                publisher.flush();
                Err(e)
            }
        }
    }
}

fn bad_id(id: &str) -> String {
    format!("bad agent id {id:?}: 1 to {MAX_ID_LEN} letters, digits, `-`, `_` or `.`, not starting with `.`")
}

fn full_message(limit: usize) -> String {
    format!("there are already {limit} agents, the most this server hosts (--max-agents): delete one first")
}

fn full(limit: usize) -> ApiError {
    ApiError::new(429, &full_message(limit))
}

impl Host {
    /// Host a new agent: its seed given or mixed from `--seed` and its id,
    /// its actions naming it, its session passing over the keys of a
    /// many-agent stream.
    fn add(
        &self,
        entries: &mut BTreeMap<String, Entry>,
        id: &str,
        seed: Option<u64>,
        clock: &Arc<dyn Clock>,
    ) -> Arc<Mutex<Hosted>> {
        let seed = seed.unwrap_or_else(|| crowd::agent_seed(self.seed, id));
        let session = Session::new(&self.model, SessionConfig::seeded(seed).with_rate(self.rate))
            .skipping(&[AGENT_KEY.to_string(), END_KEY.to_string()]);
        // Explained, so that the dashboard says each tick in sentences.
        let session = session.explaining();
        let (mut publisher, subs) = Publisher::with_clock(Board::new(id, &self.model), self.dialect, Arc::clone(clock));
        publisher.name_actions(id);
        publisher.explaining();
        let hosted = Arc::new(Mutex::new(Hosted { session, publisher }));
        let entry = Entry {
            subs,
            hosted: Some(Arc::clone(&hosted)),
        };
        entries.insert(id.to_string(), entry);
        hosted
    }
}

fn no_agent(id: &str) -> ApiError {
    ApiError::new(404, &format!("no agent `{id}` (GET /api/agents lists them)"))
}

fn not_hosting() -> ApiError {
    ApiError::new(
        405,
        "this server shows the agent of one run; `appraise serve` hosts agents that clients create and feed",
    )
}

#[cfg(test)]
mod tests {
    use std::sync::mpsc;
    use std::time::Duration;

    use super::*;
    use crate::profile::{self, ProfileSource};

    /// A read of an agent that is busy (its lock held, as a long body of
    /// frames holds it) answers at once with the board last sent.
    #[test]
    fn reading_a_busy_agent_does_not_wait_for_it() {
        let model = profile::load(ProfileSource::embedded())
            .model
            .expect("the default profile");
        let registry = Arc::new(Registry::hosting(
            &model,
            "test",
            Dialect::Bml,
            crate::config::Rate::default(),
            4,
        ));
        registry.create(r#"{"id": "busy"}"#).expect("created");
        registry.feed("busy", r#"{"t": 0.0}"#).expect("fed");
        let fresh = registry.board("busy").expect("a board");
        let hosted = registry.hosted("busy").expect("hosted");
        let (held, release) = (mpsc::channel::<()>(), mpsc::channel::<()>());
        let holder = std::thread::spawn(move || {
            let _guard = hosted.lock().unwrap_or_else(PoisonError::into_inner);
            let _ = held.0.send(());
            let _ = release.1.recv_timeout(Duration::from_secs(10));
        });
        held.1.recv_timeout(Duration::from_secs(10)).expect("the lock is held");
        let (answer, answered) = mpsc::channel();
        let reader = Arc::clone(&registry);
        std::thread::spawn(move || {
            let _ = answer.send(reader.board("busy").map(|b| b.to_string()));
        });
        let got = answered.recv_timeout(Duration::from_secs(5));
        let _ = release.0.send(());
        let _ = holder.join();
        let got = got.expect("the read waited for the busy agent").expect("a board");
        assert!(got.contains(r#""agent":"busy""#), "{got}");
        assert!(!fresh.is_empty());
    }
}
