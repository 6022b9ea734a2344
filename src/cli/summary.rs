//! The end-of-run summary printed on stderr by `run`.
//!
//! Counters are kept by index (no name lookups per tick) and rebound by
//! name when the profile is reloaded under `--watch`.

use std::fmt::Write as _;

use crate::engine::Tick;
use crate::model::Model;
use crate::report::json::RunSummary;

const UNSEEN: usize = usize::MAX;

/// Counts gathered while replaying.
pub(super) struct Summary {
    /// Frames run.
    pub ticks: u64,
    /// Actions sent.
    pub actions: u64,
    /// Frames rejected.
    pub skipped: u64,
    /// Profile reloads.
    pub reloads: u64,
    /// Whether `--strict` stopped the run at a bad frame.
    pub stopped: bool,
    first_t: Option<f64>,
    last_t: f64,
    /// (motive name, seconds as the winner); the first entry is "no winner".
    winners: Vec<(String, f64)>,
    /// Motive id -> entry of `winners`.
    winner_slot: Vec<usize>,
    /// (emotion name, ticks), in order of first visit.
    emotions: Vec<(String, u64)>,
    /// Emotion id -> entry of `emotions`, or UNSEEN.
    emotion_slot: Vec<usize>,
    /// Entry of `winners` that held before this tick.
    last_winner: usize,
}

impl Summary {
    /// An empty summary for a model.
    pub(super) fn new(model: &Model) -> Self {
        let mut s = Summary {
            ticks: 0,
            actions: 0,
            skipped: 0,
            reloads: 0,
            stopped: false,
            first_t: None,
            last_t: 0.0,
            winners: vec![("(none)".to_string(), 0.0)],
            winner_slot: Vec::new(),
            emotions: Vec::new(),
            emotion_slot: Vec::new(),
            last_winner: 0,
        };
        s.rebind(model);
        s
    }

    /// Point the counters at a (reloaded) model's ids, matching by name.
    pub(super) fn rebind(&mut self, model: &Model) {
        self.winner_slot = model
            .motives()
            .iter()
            .map(|m| match self.winners.iter().position(|(n, _)| *n == m.name) {
                Some(i) => i,
                None => {
                    self.winners.push((m.name.clone(), 0.0));
                    self.winners.len() - 1
                }
            })
            .collect();
        self.emotion_slot = model
            .space()
            .names()
            .map(|n| self.emotions.iter().position(|(e, _)| e == n).unwrap_or(UNSEEN))
            .collect();
        self.last_winner = 0;
    }

    /// Count one tick. Each frame's dt goes to the winner that held before it.
    pub(super) fn add(&mut self, model: &Model, t: &Tick) {
        self.ticks += 1;
        self.actions += u64::from(t.action.is_some());
        self.first_t.get_or_insert(t.t);
        self.last_t = t.t;
        if let Some((_, secs)) = self.winners.get_mut(self.last_winner) {
            *secs += t.dt;
        }
        self.last_winner = t
            .winner
            .and_then(|w| self.winner_slot.get(w.index()).copied())
            .unwrap_or(0);
        let e = t.emotion.emotion.index();
        match self.emotion_slot.get(e).copied() {
            Some(UNSEEN) => {
                self.emotions
                    .push((model.space().name(t.emotion.emotion).to_string(), 1));
                if let Some(slot) = self.emotion_slot.get_mut(e) {
                    *slot = self.emotions.len() - 1;
                }
            }
            Some(i) => {
                if let Some((_, n)) = self.emotions.get_mut(i) {
                    *n += 1;
                }
            }
            None => {}
        }
    }

    /// Seconds from the first tick to the last.
    fn seconds(&self) -> f64 {
        self.last_t - self.first_t.unwrap_or(self.last_t)
    }

    /// The summary as the JSON report's data.
    pub(super) fn report(&self) -> RunSummary<'_> {
        // Sums of the frames' dt carry float noise (0.8999999999999999):
        // the summary says milliseconds.
        let ms = |s: f64| (s * 1000.0).round() / 1000.0;
        RunSummary {
            ticks: self.ticks,
            actions: self.actions,
            seconds: ms(self.seconds()),
            bad_frames: self.skipped,
            reloads: self.reloads,
            winners: self
                .winners
                .iter()
                .enumerate()
                .map(|(i, (n, s))| ((i > 0).then_some(n.as_str()), ms(*s)))
                .collect(),
            emotions: self.emotions.iter().map(|(e, n)| (e.as_str(), *n)).collect(),
        }
    }

    /// A few lines of text.
    pub(super) fn render(&self) -> String {
        let span = self.seconds();
        let mut out = format!("{} tick{} over {span:.2} s", self.ticks, plural(self.ticks));
        if self.actions > 0 {
            let _ = write!(out, ", {} action{}", self.actions, plural(self.actions));
        }
        if self.stopped {
            out.push_str(", stopped at a bad frame");
        } else if self.skipped > 0 {
            let _ = write!(out, ", {} bad frame{} skipped", self.skipped, plural(self.skipped));
        }
        if self.reloads > 0 {
            let _ = write!(out, ", {} profile reload{}", self.reloads, plural(self.reloads));
        }
        out.push('\n');
        let winners: Vec<String> = self
            .winners
            .iter()
            .filter(|(_, s)| *s > 0.0)
            .map(|(n, s)| format!("{n} {s:.1}s"))
            .collect();
        if !winners.is_empty() {
            let _ = writeln!(out, "winning motives: {}", winners.join(", "));
        }
        let visited: Vec<String> = self.emotions.iter().map(|(e, n)| format!("{e} ({n})")).collect();
        if !visited.is_empty() {
            let _ = writeln!(out, "emotions visited: {}", visited.join(", "));
        }
        out
    }
}

fn plural(n: u64) -> &'static str {
    if n == 1 { "" } else { "s" }
}
