//! What a live dashboard shows of one agent: the last tick and the percepts
//! it saw, a short history of (V, A, S), the last actions sent and the last
//! profile reloads.
//!
//! A [`Board`] is fed by whoever ticks the agent (the replay loop, the ROS
//! node, an HTTP request) and costs a copy per tick: the tick report and the
//! percepts are copied into buffers sized once, a history sample goes into a
//! bounded ring. JSON is written only when the board is shown
//! ([`crate::serve::json::board`]), at most a few dozen times a second
//! however fast frames come. An action (a few a minute) is kept with its
//! names and XML as sent, since a reload may change the model after it.

use std::collections::VecDeque;
use std::sync::Arc;

use crate::engine::{Slot, Tick};
use crate::model::Model;
use crate::replay::Ticked;

/// Seconds of history a board keeps.
pub const HISTORY_SECONDS: f64 = 30.0;
/// Least time between two history samples (a 1 kHz stream keeps 10 a second).
pub const SAMPLE_EVERY: f64 = 0.1;
/// Actions a board keeps.
pub const ACTIONS_KEPT: usize = 8;
/// Reloads a board keeps.
pub const RELOADS_KEPT: usize = 4;

/// Most history samples: the window at the sampling rate, and a little room.
const HISTORY_CAP: usize = (HISTORY_SECONDS / SAMPLE_EVERY) as usize + 2;

/// One point of the history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Engine time.
    pub t: f64,
    /// Valence.
    pub valence: f64,
    /// Arousal.
    pub arousal: f64,
    /// The winner's S, if a motive won.
    pub winner_s: Option<f64>,
}

/// An action as it was sent.
#[derive(Debug, Clone, PartialEq)]
pub struct Sent {
    /// `a{seq}`.
    pub id: String,
    /// Engine time.
    pub t: f64,
    /// The emotion acted on.
    pub emotion: String,
    /// The winning motive acted on.
    pub motive: Option<String>,
    /// Speech text.
    pub speech: Option<String>,
    /// Gesture name.
    pub gesture: Option<String>,
    /// Face name.
    pub face: Option<String>,
    /// The XML document, as written.
    pub xml: String,
}

/// A profile reload under `--watch`.
#[derive(Debug, Clone, PartialEq)]
pub struct Reload {
    /// Reloads seen so far, this one included.
    pub number: u64,
    /// Engine time of the last tick before it.
    pub t: f64,
    /// Whether the edited profile was swapped in.
    pub ok: bool,
    /// The diagnostics, rendered as `check` prints them (empty if none).
    pub diagnostics: String,
}

/// The dashboard state of one agent.
#[derive(Debug)]
pub struct Board {
    /// The agent's name.
    pub agent: String,
    /// The model the last tick ran on.
    pub model: Arc<Model>,
    /// Bumped when the model is swapped, so a page knows to fetch it again.
    pub profile_version: u64,
    /// Whether a tick has been observed since the board (or model) was new.
    pub ticked: bool,
    /// The last tick.
    pub last: Tick,
    /// The percepts it saw.
    pub percepts: Vec<Slot>,
    /// Whether its frame resynchronised the clock.
    pub resync: bool,
    /// The id of its action, if it sent one.
    pub last_action: Option<String>,
    /// Ticks observed.
    pub ticks: u64,
    /// (t, V, A, S) of the last [`HISTORY_SECONDS`], oldest first.
    pub history: VecDeque<Sample>,
    /// The last [`ACTIONS_KEPT`] actions, oldest first.
    pub actions: VecDeque<Sent>,
    /// The last [`RELOADS_KEPT`] reloads, oldest first.
    pub reloads: VecDeque<Reload>,
    /// The last tick in `appraise explain`'s sentences (an explaining
    /// session's board; empty otherwise), made when the board is sent.
    pub explain: Vec<String>,
    reloads_seen: u64,
}

impl Board {
    /// An empty board for an agent on `model`.
    pub fn new(agent: &str, model: &Arc<Model>) -> Board {
        Board {
            agent: agent.to_string(),
            model: Arc::clone(model),
            profile_version: 1,
            ticked: false,
            last: Tick::new(model),
            percepts: vec![Slot::Absent; model.channels().len()],
            resync: false,
            last_action: None,
            ticks: 0,
            history: VecDeque::with_capacity(HISTORY_CAP),
            actions: VecDeque::with_capacity(ACTIONS_KEPT),
            reloads: VecDeque::with_capacity(RELOADS_KEPT),
            explain: Vec::new(),
            reloads_seen: 0,
        }
    }

    /// Take in a tick. Copies into the board's buffers; allocates only for
    /// an action (a few a minute): `xml` writes its document as it was sent.
    pub fn observe(&mut self, done: Ticked<'_>, xml: impl FnOnce() -> String) {
        self.last.clone_from(done.tick);
        self.percepts.clear();
        self.percepts.extend_from_slice(done.percepts);
        self.resync = done.resync;
        self.ticked = true;
        self.ticks += 1;
        let tick = done.tick;
        // A new clock starts a new history: two timelines do not mix.
        if done.resync || self.history.back().is_some_and(|s| tick.t < s.t) {
            self.history.clear();
        }
        let due = self.history.back().is_none_or(|s| tick.t - s.t >= SAMPLE_EVERY - 1e-9);
        if due {
            while self.history.front().is_some_and(|s| tick.t - s.t > HISTORY_SECONDS)
                || self.history.len() >= HISTORY_CAP
            {
                self.history.pop_front();
            }
            let winner_s = tick
                .winner
                .and_then(|w| tick.motives.get(w.index()))
                .and_then(|m| m.satisfaction);
            self.history.push_back(Sample {
                t: tick.t,
                valence: tick.valence,
                arousal: tick.arousal,
                winner_s,
            });
        }
        self.last_action = None;
        if let Some(action) = &tick.action {
            let model = done.model;
            let candidate = model.behaviours().candidates.get(action.candidate as usize);
            let id = action.id();
            self.last_action = Some(id.clone());
            if self.actions.len() >= ACTIONS_KEPT {
                self.actions.pop_front();
            }
            self.actions.push_back(Sent {
                id,
                t: tick.t,
                emotion: model.space().name(action.emotion).to_string(),
                motive: action
                    .motive
                    .and_then(|m| model.motives().get(m.index()))
                    .map(|m| m.name.clone()),
                speech: candidate.and_then(|c| c.speech.clone()),
                gesture: candidate
                    .and_then(|c| c.gesture)
                    .and_then(|g| model.behaviours().gestures.get(g.index()))
                    .map(|g| g.name.clone()),
                face: candidate
                    .and_then(|c| c.face)
                    .and_then(|(f, _)| model.behaviours().faces.get(f.index()))
                    .map(|f| f.name.clone()),
                xml: xml(),
            });
        }
    }

    /// A reload was tried: `Some(model)` if it was swapped in, with the
    /// diagnostics (warnings, or the errors that kept it out).
    pub fn reloaded(&mut self, model: Option<&Arc<Model>>, diagnostics: String) {
        self.reloads_seen += 1;
        if self.reloads.len() >= RELOADS_KEPT {
            self.reloads.pop_front();
        }
        self.reloads.push_back(Reload {
            number: self.reloads_seen,
            t: self.last.t,
            ok: model.is_some(),
            diagnostics,
        });
        if let Some(model) = model {
            self.model = Arc::clone(model);
            self.profile_version += 1;
            self.last = Tick::new(model);
            self.percepts = vec![Slot::Absent; model.channels().len()];
            self.ticked = false;
            self.last_action = None;
        }
    }
}
