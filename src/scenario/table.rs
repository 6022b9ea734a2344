//! The scenario file as written.

use serde::Deserialize;

use crate::tables::{Spanned, SpannedMap};

/// A whole scenario file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ScenarioFile {
    /// What the scenario shows.
    pub description: Option<String>,
    /// Frames per second of the timeline (default 10).
    pub rate: Option<Spanned<f64>>,
    /// Seed of the behaviour choice (default 0).
    pub seed: Option<Spanned<i64>>,
    /// A JSONL recording to replay instead of a timeline, relative to the
    /// scenario file.
    pub recording: Option<Spanned<String>>,
    /// The timeline.
    #[serde(default)]
    pub segment: Vec<Spanned<SegmentTable>>,
    /// What must hold.
    #[serde(default)]
    pub expect: Vec<Spanned<ExpectTable>>,
}

/// `[[segment]]`: a stretch of time with the same percepts. Percepts carry
/// over from the previous segment unless `clear` is set.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SegmentTable {
    /// Seconds (required; checked by the resolver so that a misspelt key
    /// does not hide the rest of the segment).
    pub duration: Option<Spanned<f64>>,
    /// Frames per second in this segment.
    pub rate: Option<Spanned<f64>>,
    /// Start from nothing perceived.
    #[serde(default)]
    pub clear: bool,
    /// Channel values; a number channel may be `[from, to]`, ramped linearly.
    pub set: Option<SpannedMap<toml::Value>>,
    /// Channels no longer perceived.
    #[serde(default)]
    pub unset: Vec<Spanned<String>>,
    /// Channels whose value changes every frame, cycling through a list
    /// (perception that flickers, gestures that alternate).
    pub cycle: Option<SpannedMap<Vec<toml::Value>>>,
}

/// `[[expect]]`: checks at a time (`at`) or over the ticks of a range
/// (`from`, `to`): every tick, or a `share` of them.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ExpectTable {
    /// The first tick at or after this time.
    pub at: Option<Spanned<f64>>,
    /// Start of a range (inclusive).
    pub from: Option<Spanned<f64>>,
    /// End of a range (inclusive).
    pub to: Option<Spanned<f64>>,
    /// The share of the range's ticks at which each check must hold, in
    /// (0, 1]; default 1, every tick. A person's "the robot is happy here"
    /// means most of the time, not at every tenth of a second.
    pub share: Option<Spanned<f64>>,
    /// The winning motive, or `"none"`.
    pub winner: Option<Spanned<String>>,
    /// The emotion, or one of several.
    pub emotion: Option<Spanned<OneOrMany>>,
    /// A motive to check `state`, `active` and `satisfaction` of.
    pub motive: Option<Spanned<String>>,
    /// `"idle"` or `"engaged"`.
    pub state: Option<Spanned<String>>,
    /// Whether the motive is active.
    pub active: Option<bool>,
    /// `[lo, hi]`: the motive's S within (inclusive).
    pub satisfaction: Option<Spanned<Vec<f64>>>,
    /// An action must be emitted (at the tick, or somewhere in the range).
    pub action: Option<Spanned<ActionTable>>,
}

/// One name or several.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(super) enum OneOrMany {
    /// One.
    One(String),
    /// Several.
    Many(Vec<String>),
}

/// What an expected action must have; every field is optional.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ActionTable {
    /// Its emotion.
    pub emotion: Option<Spanned<String>>,
    /// Its winning motive (`"none"` for none).
    pub motive: Option<Spanned<String>>,
    /// Text its speech contains.
    pub speech: Option<String>,
    /// Its gesture's name.
    pub gesture: Option<Spanned<String>>,
}
