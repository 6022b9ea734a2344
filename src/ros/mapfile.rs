//! The mapping file as written (`ros/map.toml`): serde structs with spans,
//! unknown keys refused. `map` checks it against the profile.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::tables::Spanned;

/// Spanned text.
pub type Text = Spanned<String>;
/// Value name -> symbol.
pub type Symbols = BTreeMap<Spanned<String>, Text>;

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    /// `[persons]`.
    pub persons: Persons,
    /// `[faces]`.
    pub faces: Faces,
    /// `[bodies]`.
    pub bodies: Bodies,
    /// `[engagement]`.
    pub engagement: Engagement,
    /// `[tf]`.
    pub tf: Tf,
    /// `[intents]`.
    pub intents: Intents,
    /// `[output]`.
    pub output: Output,
    /// `[qos]`: per-topic QoS of the subscriptions, by the topic as
    /// written above (`{id}` included).
    #[serde(default)]
    pub qos: BTreeMap<Spanned<String>, QosEntry>,
}

/// One topic's QoS; what is not given keeps the topic's default.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QosEntry {
    /// Reliable or best effort.
    #[serde(default)]
    pub reliability: Option<Reliability>,
    /// Volatile, transient-local, or both.
    #[serde(default)]
    pub durability: Option<Durability>,
    /// Keep-last depth.
    #[serde(default)]
    pub depth: Option<Spanned<u16>>,
}

/// A reader's reliability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reliability {
    /// Matches reliable writers only; no sample lost.
    Reliable,
    /// Matches reliable and best-effort writers.
    BestEffort,
}

/// A reader's durability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Durability {
    /// Matches every writer; gets what is published from then on.
    Volatile,
    /// Matches transient-local (latched) writers only, and gets what they
    /// published before.
    TransientLocal,
    /// Both: a transient-local reader for the history of latched writers,
    /// and a best-effort volatile one for every other writer.
    Any,
}

/// `[persons]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Persons {
    /// The tracked persons' topic.
    pub tracked: Text,
    /// Bool channel: someone is tracked.
    pub present: Text,
    /// Id channel: the partner.
    pub partner: Text,
    /// Who the partner is.
    pub policy: Spanned<Policy>,
    /// Per-person topic naming the person's face (REP-155, latched).
    #[serde(default)]
    pub face_id: Option<Text>,
    /// Per-person topic naming the person's body (REP-155, latched).
    #[serde(default)]
    pub body_id: Option<Text>,
    /// Engagement levels (`DISENGAGED`, ...) whose persons are never the
    /// partner (default: `["DISENGAGED"]`).
    #[serde(default)]
    pub not_partner: Option<Vec<Text>>,
    /// Seconds after which a tracked list (persons, faces, bodies) not
    /// repeated counts as empty (default 2).
    #[serde(default)]
    pub forget_after: Option<Spanned<f64>>,
}

/// Who the partner is among the tracked persons.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Policy {
    /// The engaged one, else the nearest, else the first tracked.
    EngagedThenNearest,
    /// The nearest, else the first tracked.
    Nearest,
    /// The first tracked.
    First,
}

/// `[faces]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Faces {
    /// Tracked faces' topic.
    pub tracked: Text,
    /// Bool channel: a face is tracked.
    pub present: Text,
    /// Per-face expression topic, `{id}` for the face id.
    pub expression: Text,
    /// Symbol channel of the expression.
    pub channel: Text,
    /// Expression -> symbol.
    pub symbols: Symbols,
}

/// `[bodies]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bodies {
    /// Tracked bodies' topic.
    pub tracked: Text,
    /// Bool channel: a body is tracked.
    pub present: Text,
    /// Per-body gesture topic.
    pub gesture: Text,
    /// Symbol channel of the gesture.
    pub gesture_channel: Text,
    /// Per-body posture topic.
    pub posture: Text,
    /// Symbol channel of the posture.
    pub posture_channel: Text,
    /// Gesture constant -> symbol.
    pub gestures: Symbols,
    /// Posture constant -> symbol.
    pub postures: Symbols,
}

/// `[engagement]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Engagement {
    /// Per-person engagement topic.
    pub topic: Text,
    /// Symbol channel.
    pub channel: Text,
    /// Level constant -> symbol.
    pub levels: Symbols,
}

/// `[tf]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tf {
    /// TF topics.
    pub topics: Vec<Text>,
    /// The robot's frame.
    pub base_frame: Text,
    /// A person's frame, `{id}` for the person id.
    pub person_frame: Text,
    /// A face's frame, `{id}` for the face id (where a person has no frame).
    #[serde(default)]
    pub face_frame: Option<Text>,
    /// A body's frame, `{id}` for the body id (where neither has one).
    #[serde(default)]
    pub body_frame: Option<Text>,
    /// Number channel of the distance in metres.
    pub channel: Text,
    /// Seconds: a transform older than this by its stamp (against the
    /// node's clock) is no distance; static ones never age (default 1).
    #[serde(default)]
    pub max_age: Option<Spanned<f64>>,
}

/// `[intents]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intents {
    /// The intents' topic.
    pub topic: Text,
    /// Symbol channel.
    pub channel: Text,
    /// Intent -> symbol.
    pub symbols: Symbols,
}

/// `[output]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// hri_msgs/Expression topic.
    pub expression: Text,
    /// BML documents (std_msgs/String).
    pub actions: Text,
    /// Trace lines (std_msgs/String).
    pub trace: Text,
    /// The partner's person id (std_msgs/String, latched; empty: nobody).
    #[serde(default)]
    pub partner: Option<Text>,
    /// Seconds a published expression holds before another may replace it
    /// (default 1).
    #[serde(default)]
    pub hold: Option<Spanned<f64>>,
    /// Below this intensity (the emotion's radius, 0 to 1) the published
    /// expression is `neutral` (default 0.25).
    #[serde(default)]
    pub neutral_below: Option<Spanned<f64>>,
    /// Emotion word -> Expression constant.
    pub expressions: Symbols,
}
