//! The engine side of serving: an agent's [`Board`] and the channels its
//! updates leave by. Whoever ticks the agent calls [`Publisher::observe`];
//! nothing here ever waits for a client.
//!
//! - The board goes out through a `watch` channel (one slot, the newest
//!   value replaces the last): a client that is slow to read skips to the
//!   newest board. It is serialized at most [`PUBLISH_EVERY`] apart, once
//!   for all clients, and only while the agent changes.
//! - Every tick and action goes out through a bounded `broadcast` channel
//!   as JSON, built only while someone listens; a client that falls behind
//!   by more than [`EVENTS_QUEUE`] is told how many it missed.

use crate::explain::live::Live;
use crate::expression::Expressions;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use tokio::sync::{broadcast, watch};

use super::json;
use crate::host::{self, Clock};
use crate::model::Model;
use crate::output::tick::TickWriter;
use crate::output::xml::Dialect;
use crate::replay::Ticked;
use crate::serve::board::Board;

/// Least time between two boards sent out: at most about 33 a second,
/// and a 30 Hz stream's frames (33.3 ms apart) each go out at once.
pub const PUBLISH_EVERY: Duration = Duration::from_millis(30);
/// Tick and action events a slow client may be behind before it skips.
pub const EVENTS_QUEUE: usize = 1024;

/// One streamed event: its SSE name and JSON.
#[derive(Debug, Clone)]
pub struct Event {
    /// `tick`, `action` or `reload`.
    pub kind: &'static str,
    /// The JSON.
    pub data: Arc<str>,
}

/// An agent's queue of tick and action events, made on the first
/// subscription (its [`EVENTS_QUEUE`] slots are allocated up front, and
/// most agents are never streamed).
pub type EventQueue = Arc<OnceLock<broadcast::Sender<Event>>>;

/// What HTTP handlers hold of an agent: subscriptions, nothing to lock.
#[derive(Debug, Clone)]
pub struct Subscriptions {
    /// The newest board.
    pub board: watch::Receiver<Arc<str>>,
    /// Ticks and actions.
    pub events: EventQueue,
}

impl Subscriptions {
    /// Listen to the agent's ticks and actions from now on.
    pub fn events(&self) -> broadcast::Receiver<Event> {
        self.events
            .get_or_init(|| broadcast::channel(EVENTS_QUEUE).0)
            .subscribe()
    }
}

/// An agent's board and where its updates go.
#[derive(Debug)]
pub struct Publisher {
    /// What the dashboard shows.
    pub board: Board,
    board_tx: watch::Sender<Arc<str>>,
    events: EventQueue,
    /// A change not yet sent out.
    dirty: bool,
    last_sent: Option<Instant>,
    /// What "now" is for the rate of boards sent out.
    clock: Arc<dyn Clock>,
    /// Writes the actions shown, in the publisher's dialect.
    writer: TickWriter,
    /// The profile's shape, sent again on a reload, and its origin.
    profile: Option<(watch::Sender<Arc<str>>, String, Expressions)>,
    /// The agent named in its actions (BML `characterId`), when it is one
    /// of many; else the profile's character.
    /// Explains the board's ticks, when asked to.
    explain: Option<Live>,
    character: Option<String>,
}

impl Publisher {
    /// A publisher for `board`, showing actions in `dialect`, and the
    /// subscriptions to hand to the server.
    pub fn new(board: Board, dialect: Dialect) -> (Publisher, Subscriptions) {
        Publisher::with_clock(board, dialect, host::wall())
    }

    /// [`Publisher::new`] on a clock of the caller's (a test's manual one).
    pub fn with_clock(board: Board, dialect: Dialect, clock: Arc<dyn Clock>) -> (Publisher, Subscriptions) {
        let (board_tx, board_rx) = watch::channel(Arc::from(json::board(&board)));
        let events = EventQueue::default();
        let subs = Subscriptions {
            board: board_rx,
            events: Arc::clone(&events),
        };
        let publisher = Publisher {
            board,
            board_tx,
            events,
            dirty: false,
            last_sent: None,
            clock,
            writer: TickWriter::new(Some((dialect, false)), None),
            profile: None,
            character: None,
            explain: None,
        };
        (publisher, subs)
    }

    /// Explain each tick on the board in `appraise explain`'s sentences
    /// (the session must explain: `Session::explaining`).
    pub fn explaining(&mut self) {
        self.explain = Some(Live::new(&self.board.model));
    }

    /// Name the agent in its actions (BML `characterId`, ROBIN `agent`), as
    /// `run --agents` does for each of its agents.
    pub fn name_actions(&mut self, agent: &str) {
        self.character = Some(agent.to_string());
    }

    /// The profile's shape as a channel that this publisher updates when a
    /// reload swaps the model in.
    pub fn profile_channel(
        &mut self,
        model: &Model,
        origin: &str,
        expressions: Expressions,
    ) -> watch::Receiver<Arc<str>> {
        let json = json::profile(model, origin, self.board.profile_version, &expressions);
        let (tx, rx) = watch::channel(Arc::from(json));
        self.profile = Some((tx, origin.to_string(), expressions));
        rx
    }

    /// Take in a tick: copy it into the board, stream it if anyone listens,
    /// send the board out if the last one is old enough. An action's XML
    /// is written here, in the publisher's dialect.
    pub fn observe(&mut self, done: Ticked<'_>) {
        // Only a tick with an action has a document to write.
        let doc = done.tick.action.as_ref().map(|_| {
            let mut doc = Vec::new();
            // Writing into memory cannot fail; an empty document would only
            // hide the XML, not the action.
            let _ = self
                .writer
                .write(&done, self.character.as_deref(), &mut doc, &mut Vec::new());
            String::from_utf8_lossy(doc.trim_ascii_end()).into_owned()
        });
        self.take(done, || doc.unwrap_or_default());
    }

    /// [`Publisher::observe`] for a tick whose action the caller has written
    /// already (`run` writes it to stdout): the same bytes are shown.
    pub fn observe_written(&mut self, done: Ticked<'_>, action_xml: &[u8]) {
        self.take(done, || {
            String::from_utf8_lossy(action_xml.trim_ascii_end()).into_owned()
        });
    }

    fn take(&mut self, done: Ticked<'_>, xml: impl FnOnce() -> String) {
        self.board.observe(done, xml);
        if let Some(live) = self.explain.as_mut() {
            live.follow(&done);
        }
        if self.listened() {
            let action = self.board.last_action.as_deref();
            self.stream("tick", json::tick(done, action));
            if action.is_some() {
                if let Some(sent) = self.board.actions.back() {
                    self.stream("action", json::action(sent));
                }
            }
        }
        self.dirty = true;
        self.flush_if_due(self.clock.now());
    }

    /// A reload was tried (see [`Board::reloaded`]); sent out at once.
    pub fn reloaded(&mut self, model: Option<&Arc<Model>>, diagnostics: String) {
        self.board.reloaded(model, diagnostics);
        if let (Some(m), Some(live)) = (model, self.explain.as_mut()) {
            // What began when starts afresh with the new model.
            *live = Live::new(m);
        }
        if let (Some(model), Some((tx, origin, expressions))) = (model, &self.profile) {
            tx.send_replace(Arc::from(json::profile(
                model,
                origin,
                self.board.profile_version,
                expressions,
            )));
        }
        if self.listened() {
            if let Some(r) = self.board.reloads.back() {
                self.stream("reload", json::reload(r));
            }
        }
        self.dirty = true;
        self.flush();
    }

    /// Send the board out if it changed and the last one left at least
    /// [`PUBLISH_EVERY`] before `now`.
    pub fn flush_if_due(&mut self, now: Instant) {
        if self.dirty && self.last_sent.is_none_or(|t| now.duration_since(t) >= PUBLISH_EVERY) {
            self.flush();
        }
    }

    /// Send the board out now, if it changed.
    pub fn flush(&mut self) {
        if self.dirty {
            if let Some(live) = self.explain.as_mut() {
                let b = &self.board;
                let sentences = if b.ticked {
                    live.sentences(&b.model, &b.last, b.resync)
                } else {
                    Vec::new()
                };
                self.board.explain = sentences;
            }
            self.board_tx.send_replace(Arc::from(json::board(&self.board)));
            self.dirty = false;
            self.last_sent = Some(self.clock.now());
        }
    }

    /// When a change waits to be sent out: the caller's loop should come
    /// back by then.
    pub fn due(&self) -> Option<Instant> {
        self.dirty
            .then(|| self.last_sent.map_or_else(|| self.clock.now(), |t| t + PUBLISH_EVERY))
    }

    /// Whether anyone streams this agent's events.
    fn listened(&self) -> bool {
        self.events.get().is_some_and(|tx| tx.receiver_count() > 0)
    }

    fn stream(&self, kind: &'static str, data: String) {
        // No receiver left between the count and the send is fine: the
        // event was for nobody.
        if let Some(tx) = self.events.get() {
            let _ = tx.send(Event {
                kind,
                data: Arc::from(data),
            });
        }
    }
}
