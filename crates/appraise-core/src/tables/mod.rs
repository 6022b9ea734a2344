//! The TOML tables of a profile, as written, with spans.
//!
//! `emotions/*.toml` and `behaviours/*.toml` are read into these structs by
//! serde; every value a check may complain about keeps its byte range through
//! [`Spanned`]. Unknown fields are rejected so a misspelt key cannot be
//! silently ignored. Any section may live in any file of its folder; the
//! model merges them and reports duplicates.

use std::collections::BTreeMap;

use serde::Deserialize;
pub use toml::Spanned;

use crate::source::{FileId, Span};

mod lenient;

pub use lenient::{Broken, read};

/// A map whose keys keep their spans.
pub type SpannedMap<T> = BTreeMap<Spanned<String>, Spanned<T>>;

/// One file of `emotions/`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmotionsFile {
    /// Shape of the emotion space.
    pub space: Option<Spanned<SpaceTable>>,
    /// Emotion word -> angle in degrees.
    pub emotions: Option<SpannedMap<f64>>,
    /// The arousal model (Algorithm 1 or the weighted form).
    pub arousal: Option<Spanned<ArousalTable>>,
    /// The valence model (Algorithm 2).
    pub valence: Option<Spanned<ValenceTable>>,
    /// Percept channels by name.
    pub channels: Option<SpannedMap<ChannelTable>>,
    /// The mood: a slow (V, A) point the emotion pulls (`emotions/mood.toml`).
    pub mood: Option<Spanned<MoodTable>>,
    /// The Big Five personality, which sets the mood's baseline.
    pub personality: Option<Spanned<PersonalityTable>>,
}

/// `[mood]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoodTable {
    /// How fast the emotion pulls the mood (`"30s"`: the time constant at
    /// radius 1).
    pub pull: Spanned<String>,
    /// Half-life of the decay toward the baseline (`"2min"`).
    pub half_life: Spanned<String>,
    /// Largest move of the mood point in one tick; default 0.02.
    pub max_step: Option<Spanned<f64>>,
    /// The mood is negative below -threshold and positive above it (for
    /// behaviours' `mood`); default 0.1.
    pub threshold: Option<Spanned<f64>>,
    /// Share of the mood's valence added to the valence target; default 0.
    pub valence_bias: Option<Spanned<f64>>,
    /// How the mood's valence speeds arousal's decay (a good mood calms
    /// sooner, a bad one keeps the robot on edge); default 0.
    pub decay_bias: Option<Spanned<f64>>,
    /// The baseline when there is no `[personality]`; default (0, 0).
    pub baseline: Option<Spanned<BaselineTable>>,
}

/// `baseline = { valence = 0.1, arousal = 0.0 }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselineTable {
    /// Valence in [-1, 1].
    pub valence: Spanned<f64>,
    /// Arousal in [-1, 1].
    pub arousal: Spanned<f64>,
}

/// `[personality]`: the Big Five, each in [-1, 1].
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonalityTable {
    /// Openness to experience.
    pub openness: Spanned<f64>,
    /// Conscientiousness.
    pub conscientiousness: Spanned<f64>,
    /// Extraversion.
    pub extraversion: Spanned<f64>,
    /// Agreeableness.
    pub agreeableness: Spanned<f64>,
    /// Neuroticism (emotional stability is its opposite).
    pub neuroticism: Spanned<f64>,
}

/// `[space]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpaceTable {
    /// Radius below which the state is `neutral`.
    pub neutral_radius: Spanned<f64>,
    /// URI of the vocabulary the emotion words belong to (EmotionML's
    /// `category-set`); optional for Russell's 28 words.
    pub vocabulary: Option<Spanned<String>>,
}

/// `[arousal]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArousalTable {
    /// Which formula gives the overall intensity.
    #[serde(default)]
    pub model: ArousalKind,
    /// How several percepts of one frame combine.
    #[serde(default)]
    pub combine: Combine,
    /// Decay per tick (Algorithm 1's step); or give `rate`.
    pub step: Option<Spanned<f64>>,
    /// Decay per second, multiplied by each frame's dt; or give `step`.
    pub rate: Option<Spanned<f64>>,
    /// When arousal decays: `"unchanged"` (as Algorithm 1 is printed: the
    /// overall intensity did not change) or `"zero"` (nothing is perceived).
    pub decay_when: Option<Spanned<DecayWhen>>,
    /// Gain on the intensity when it changed.
    pub weight: Spanned<f64>,
    /// Largest change still counted as "no change"; default 1e-9.
    pub epsilon: Option<Spanned<f64>>,
    /// The number channel with the person's distance in metres.
    pub distance: Spanned<String>,
    /// Hall's zones, nearest first.
    pub zones: Vec<Spanned<ZoneTable>>,
    /// Weights of the weighted form.
    pub weighted: Option<Spanned<WeightedTable>>,
}

/// Which formula gives arousal's overall intensity.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ArousalKind {
    /// Algorithm 1: stimulus weighted by proxemic zone.
    #[default]
    Zones,
    /// rf * face + pr * proximity + sm * stimulus.
    Weighted,
}

/// How the intensities of several percepts combine.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// The strongest percept.
    #[default]
    Max,
    /// The sum, clamped to 1.
    Sum,
    /// The mean of the percepts present.
    Mean,
}

/// When arousal decays.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum DecayWhen {
    /// The overall intensity is unchanged (Algorithm 1 as printed).
    #[default]
    Unchanged,
    /// The overall intensity is zero.
    Zero,
}

/// `[[arousal.zones]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZoneTable {
    /// Zone name, usable in conditions (`zone == intimate`).
    pub name: Spanned<String>,
    /// Exclusive upper bound in metres; absent for the last zone.
    pub below: Option<Spanned<f64>>,
    /// Share of the stimulus intensity.
    pub stimulus_weight: Spanned<f64>,
    /// Share of the zone intensity.
    pub zone_weight: Spanned<f64>,
    /// The zone's own intensity.
    pub zone_intensity: Spanned<f64>,
}

/// `[arousal.weighted]`: A = rf * RF + pr * PR + sm * SM.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightedTable {
    /// The bool channel for a recognised face (RF).
    pub face: Spanned<String>,
    /// Weight of RF.
    pub rf: Spanned<f64>,
    /// Weight of the proximity PR (the zone intensity).
    pub pr: Spanned<f64>,
    /// Weight of the stimulus SM.
    pub sm: Spanned<f64>,
}

/// `[valence]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValenceTable {
    /// Largest change per tick.
    pub weight: Spanned<f64>,
}

/// `[channels.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelTable {
    /// The value type.
    #[serde(rename = "type")]
    pub kind: Spanned<ChannelType>,
    /// Unit of a number channel (`m` or `s`).
    pub unit: Option<Spanned<String>>,
    /// Smallest valid value of a number channel.
    pub min: Option<Spanned<f64>>,
    /// Largest valid value of a number channel.
    pub max: Option<Spanned<f64>>,
    /// The symbols of a symbol channel.
    pub values: Option<Vec<Spanned<String>>>,
    /// Symbol -> intensity; makes the channel a stimulus for arousal.
    pub intensity: Option<SpannedMap<f64>>,
    /// How long a value stays perceived without an update (`"0.5s"`,
    /// `"500ms"`), when percepts are sampled and held.
    pub hold: Option<Spanned<String>>,
}

/// Channel value types.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ChannelType {
    /// true / false; absent = false.
    Bool,
    /// A finite number, maybe with a unit.
    Number,
    /// One of a declared set of symbols, or null.
    Symbol,
    /// An opaque identifier string (a partner id).
    Id,
}

/// One file of `behaviours/`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehavioursFile {
    /// Who the actions are for.
    pub character: Option<Spanned<CharacterTable>>,
    /// When actions may be sent.
    pub timing: Option<Spanned<TimingTable>>,
    /// Gesture vocabulary.
    pub gestures: Option<SpannedMap<GestureTable>>,
    /// Facial expression vocabulary.
    pub faces: Option<SpannedMap<FaceTable>>,
    /// Emotion (and motive) -> candidates.
    pub behaviour: Option<Vec<Spanned<BehaviourTable>>>,
}

/// `[character]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CharacterTable {
    /// BML `characterId`.
    pub id: Spanned<String>,
}

/// `[timing]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimingTable {
    /// Ticks a new (emotion, motive) pair must hold before an action.
    pub min_dwell: Option<Spanned<i64>>,
    /// Seconds between two actions at least.
    pub cooldown: Option<Spanned<f64>>,
}

/// `[gestures.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GestureTable {
    /// The realizer's lexeme.
    pub lexeme: Spanned<String>,
    /// BML mode (`LEFT_HAND`, `RIGHT_HAND`, `BOTH_HANDS`).
    pub mode: Option<Spanned<String>>,
}

/// `[faces.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaceTable {
    /// The realizer's faceLexeme.
    pub lexeme: Spanned<String>,
}

/// `[[behaviour]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehaviourTable {
    /// Emotion id, or `neutral`.
    pub emotion: Spanned<String>,
    /// Only while this motive wins.
    pub motive: Option<Spanned<String>>,
    /// Only in this mood: `"negative"` or `"positive"` (a profile with
    /// `[mood]`).
    pub mood: Option<Spanned<String>>,
    /// What the robot may do.
    pub candidates: Vec<Spanned<CandidateTable>>,
}

/// One candidate behaviour.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CandidateTable {
    /// A gesture of the vocabulary.
    pub gesture: Option<Spanned<String>>,
    /// A face of the vocabulary.
    pub face: Option<Spanned<String>>,
    /// How strongly to show the face, in [0, 1]; default 1.
    pub amount: Option<Spanned<f64>>,
    /// What to say.
    pub speech: Option<Spanned<String>>,
}

/// Span of a spanned value in `file`.
pub fn span_of<T>(file: FileId, v: &Spanned<T>) -> Span {
    let r = v.span();
    Span::new(file, r.start, r.end)
}
