//! `appraise explain`: why the robot feels what it feels at a moment.
//!
//! An explanation is read from trace lines that carry `why` (`run --why`),
//! recorded by the engine as it ticked ([`crate::engine::why`]); nothing
//! here re-runs a decision. From frames, the command first runs the engine
//! explaining and reads its own trace lines, so both inputs go through the
//! same reading. [`Explainer`] follows the lines (when each winner, emotion
//! and motive state began) and keeps the moments asked for; [`Explanation`]
//! is one moment as data, and [`text`] says it in sentences.

mod build;
pub mod live;
pub mod mood;
pub mod text;

use crate::model::Model;
use crate::output::trace::{Read, read_line};

pub use build::{ActionCause, ArousalCause, Cause, Explanation, MoodNow, MotiveNow, ValenceCause, Winner};

/// When the current winner, emotion and each motive's state began.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Since {
    /// The winner (or none) and since when.
    pub winner: Option<(Option<String>, f64)>,
    /// The emotion and since when.
    pub emotion: Option<(String, f64)>,
    /// Per motive: its state (`idle`, `engaged`) and since when.
    pub motives: Vec<(String, String, f64)>,
    /// The mood's side since when, and how that time was spent.
    pub mood: Option<mood::MoodSince>,
}

/// What a tick shows that [`Since`] follows: read from a trace line, or
/// from a live tick (the dashboard), the same way.
pub struct Moment<'a, M> {
    /// The tick's time.
    pub t: f64,
    /// The winning motive.
    pub winner: Option<&'a str>,
    /// The emotion word.
    pub emotion: &'a str,
    /// The zone.
    pub zone: &'a str,
    /// The mood's valence, with a mood.
    pub mood: Option<f64>,
    /// Each motive's name and state (`idle`, `engaged`).
    pub motives: M,
}

impl Since {
    fn follow(&mut self, line: &Read<'_>, mood_threshold: f64) {
        self.follow_moment(
            Moment {
                t: line.t,
                winner: line.winner.as_deref(),
                emotion: &line.emotion,
                zone: &line.zone,
                mood: line.mood.as_ref().map(|m| m.valence),
                motives: line.motives.0.iter().map(|(n, m)| (n.as_str(), m.state.as_str())),
            },
            mood_threshold,
        );
    }

    /// Follow one moment; allocates only when something begins (a new
    /// winner, emotion, state or mood side), not from tick to tick.
    pub fn follow_moment<'a>(&mut self, m: Moment<'a, impl Iterator<Item = (&'a str, &'a str)>>, mood_threshold: f64) {
        mood::MoodSince::follow(&mut self.mood, &m, mood_threshold);
        if self.winner.as_ref().is_none_or(|(w, _)| w.as_deref() != m.winner) {
            self.winner = Some((m.winner.map(str::to_string), m.t));
        }
        if self.emotion.as_ref().is_none_or(|(e, _)| e != m.emotion) {
            self.emotion = Some((m.emotion.to_string(), m.t));
        }
        for (name, state) in m.motives {
            match self.motives.iter_mut().find(|(n, _, _)| n == name) {
                Some((_, was, since)) if was != state => {
                    *was = state.to_string();
                    *since = m.t;
                }
                Some(_) => {}
                None => self.motives.push((name.to_string(), state.to_string(), m.t)),
            }
        }
    }
}

/// A moment kept: its trace line's text and what had begun when.
#[derive(Debug, Clone)]
struct Kept {
    line: String,
    since: Since,
}

/// Follows trace lines and keeps the last one at or before each moment.
#[derive(Debug)]
pub struct Explainer {
    at: f64,
    since_t: Option<f64>,
    following: Since,
    kept_at: Option<Kept>,
    kept_since: Option<Kept>,
    lines: u64,
    first_t: Option<f64>,
    /// The mood's threshold (its sides), from the profile.
    mood_threshold: f64,
}

/// Why an explanation could not be given.
#[derive(Debug, Clone, PartialEq)]
pub enum ExplainError {
    /// A line is not a trace line (1-based line number, the parser's words).
    NotTrace(u64, String),
    /// A trace line without `why`.
    NoWhy(u64),
    /// No tick at or before the moment (the moment, the first tick's time).
    Before(f64, Option<f64>),
    /// The trace names a motive the profile does not have.
    Mismatch(String),
    /// The trace was written with another profile (its fingerprint differs).
    OtherProfile,
}

impl std::fmt::Display for ExplainError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ExplainError::NotTrace(n, e) => write!(f, "line {n} is not a trace line: {e}"),
            ExplainError::NoWhy(n) => write!(
                f,
                "line {n} has no `why`: write the trace with `appraise run FRAMES --trace FILE --why`, or give the frames"
            ),
            ExplainError::Before(t, None) => write!(f, "no tick at or before {t} s: the input has no ticks"),
            ExplainError::Before(t, Some(first)) => {
                write!(f, "no tick at or before {t} s: the first is at {first} s")
            }
            ExplainError::OtherProfile => write!(
                f,
                "the trace was written with another profile (or an edited one): give the profile it was written with (--profile), or explain the frames"
            ),
            ExplainError::Mismatch(m) => write!(
                f,
                "the trace names motive `{m}`, which this profile does not have: give the profile it was written with (--profile)"
            ),
        }
    }
}

/// What `explain` found: the moment asked for and, with `--since`, the
/// earlier one and what changed between them.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Report {
    /// The moment `--at`.
    pub at: Explanation,
    /// The moment `--since`, if asked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub since: Option<Explanation>,
    /// What changed from `since` to `at`, in sentences.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub changes: Vec<String>,
}

impl Explainer {
    /// Explain the moment `at`, and what changed since `since`.
    pub fn new(at: f64, since: Option<f64>) -> Self {
        Explainer {
            at,
            since_t: since,
            following: Since::default(),
            kept_at: None,
            kept_since: None,
            lines: 0,
            first_t: None,
            mood_threshold: 0.1,
        }
    }

    /// The mood's sides as the profile sets them (its `threshold`).
    pub fn for_model(mut self, model: &Model) -> Self {
        if let Some(m) = &model.mood() {
            self.mood_threshold = m.threshold;
        }
        self
    }

    /// Follow one trace line. `Ok(false)`: it is past the moment, and so
    /// will every later line be.
    pub fn push(&mut self, text: &str) -> Result<bool, ExplainError> {
        self.lines += 1;
        let line = read_line(text).map_err(|e| ExplainError::NotTrace(self.lines, e.to_string()))?;
        if line.why.is_none() {
            return Err(ExplainError::NoWhy(self.lines));
        }
        self.first_t.get_or_insert(line.t);
        if line.t > self.at {
            return Ok(false);
        }
        self.following.follow(&line, self.mood_threshold);
        let keep = || Kept {
            line: text.to_string(),
            since: self.following.clone(),
        };
        if self.since_t.is_some_and(|s| line.t <= s) {
            self.kept_since = Some(keep());
        }
        self.kept_at = Some(keep());
        Ok(true)
    }

    /// The report, once the lines are in.
    pub fn finish(self, model: &Model) -> Result<Report, ExplainError> {
        let explain = |kept: &Kept| -> Result<Explanation, ExplainError> {
            let line = read_line(&kept.line).map_err(|e| ExplainError::NotTrace(0, e.to_string()))?;
            explained(model, &line, &kept.since)
        };
        let Some(at) = self.kept_at.as_ref() else {
            return Err(ExplainError::Before(self.at, self.first_t));
        };
        let at = explain(at)?;
        let since = match (self.since_t, self.kept_since.as_ref()) {
            (Some(t), None) => return Err(ExplainError::Before(t, self.first_t)),
            (_, Some(k)) => Some(explain(k)?),
            (None, None) => None,
        };
        let changes = since.as_ref().map(|s| text::changes(s, &at)).unwrap_or_default();
        Ok(Report { at, since, changes })
    }
}

/// The explanation of a trace line, in sentences too.
fn explained(model: &Model, line: &Read<'_>, since: &Since) -> Result<Explanation, ExplainError> {
    let mut explanation = build::explanation(model, line, since)?;
    explanation.sentences = text::sentences(&explanation);
    Ok(explanation)
}
