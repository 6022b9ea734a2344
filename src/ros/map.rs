//! The mapping from REP-155 topics and message values to the profile's
//! channels and symbols, and from emotion words to hri_msgs expressions: a
//! TOML file (`ros/map.toml` is the shipped default), read like the
//! profile's tables and checked against the profile, with positioned
//! diagnostics.

use std::collections::BTreeMap;

use super::mapfile::{Durability, MapFile, Policy, Reliability, Symbols, Text};
use super::names::Names;

mod check;
use crate::diag::{Code, Diagnostic};
use crate::model::{ChannelKind, Model};
use crate::source::{SourceFile, SourceMap};
use crate::tables;
use check::Check;

/// The shipped default mapping.
pub const DEFAULT: &str = crate::expression::SHIPPED_MAP;

/// The values of the messages' constants.
pub const EXPRESSIONS: [&str; 25] = [
    "neutral",
    "angry",
    "sad",
    "happy",
    "surprised",
    "disgusted",
    "scared",
    "pleading",
    "vulnerable",
    "despaired",
    "guilty",
    "disappointed",
    "embarrassed",
    "horrified",
    "skeptical",
    "annoyed",
    "furious",
    "suspicious",
    "rejected",
    "bored",
    "tired",
    "asleep",
    "confused",
    "amazed",
    "excited",
];
/// hri_msgs/Gesture's constants.
pub const GESTURES: [(&str, u8); 7] = [
    ("OTHER", 0),
    ("HANDS_ON_FACE", 1),
    ("ARMS_CROSSED", 2),
    ("LEFT_HAND_RAISED", 3),
    ("RIGHT_HAND_RAISED", 4),
    ("BOTH_HANDS_RAISED", 5),
    ("WAVING", 6),
];
/// hri_msgs/BodyPosture's constants.
pub const POSTURES: [(&str, u8); 5] = [
    ("OTHER", 0),
    ("STANDING", 1),
    ("SITTING", 2),
    ("CROUCHING", 3),
    ("LAYING", 4),
];
/// hri_msgs/EngagementLevel's constants.
pub const LEVELS: [(&str, u8); 5] = [
    ("UNKNOWN", 0),
    ("DISENGAGED", 1),
    ("ENGAGING", 2),
    ("ENGAGED", 3),
    ("DISENGAGING", 4),
];

/// A checked mapping: topics, channel names and value tables.
#[derive(Debug, Clone, Default)]
pub struct Map {
    /// Topic of tracked persons, faces, bodies.
    pub persons_tracked: String,
    /// Channel names: present, partner.
    pub person_present: String,
    /// Id channel.
    pub partner: String,
    /// Partner policy.
    pub policy: Option<Policy>,
    /// Faces.
    pub faces_tracked: String,
    /// Bool channel.
    pub face_present: String,
    /// Topic pattern.
    pub expression_topic: String,
    /// Channel.
    pub expression_channel: String,
    /// Expression -> symbol.
    pub expression_symbols: BTreeMap<String, String>,
    /// Bodies.
    pub bodies_tracked: String,
    /// Bool channel.
    pub body_present: String,
    /// Topic pattern.
    pub gesture_topic: String,
    /// Channel.
    pub gesture_channel: String,
    /// Constant -> symbol.
    pub gesture_symbols: BTreeMap<u8, String>,
    /// Topic pattern.
    pub posture_topic: String,
    /// Channel.
    pub posture_channel: String,
    /// Constant -> symbol.
    pub posture_symbols: BTreeMap<u8, String>,
    /// Topic pattern.
    pub engagement_topic: String,
    /// Channel.
    pub engagement_channel: String,
    /// Level -> symbol.
    pub engagement_symbols: BTreeMap<u8, String>,
    /// TF topics.
    pub tf_topics: Vec<String>,
    /// Robot frame.
    pub base_frame: String,
    /// Person frame pattern.
    pub person_frame: String,
    /// A face's frame, `{id}` for the face id.
    pub face_frame: String,
    /// Per-person topic naming its face (std_msgs/String).
    pub face_id_topic: String,
    /// Per-person topic naming its body (std_msgs/String).
    pub body_id_topic: String,
    /// A body's frame, `{id}` for the body id.
    pub body_frame: String,
    /// Distance channel.
    pub distance_channel: String,
    /// Intents.
    pub intents_topic: String,
    /// Channel.
    pub intents_channel: String,
    /// Intent -> symbol.
    pub intent_symbols: BTreeMap<String, String>,
    /// Outputs.
    pub expression_out: String,
    /// Topic.
    pub actions_out: String,
    /// Topic.
    pub trace_out: String,
    /// Emotion word -> Expression constant.
    pub expressions_out: BTreeMap<String, String>,
    /// Topic of the partner's id (latched).
    pub partner_out: String,
    /// Engagement levels whose persons are never the partner.
    pub not_partner: Vec<u8>,
    /// Seconds without a tracked-list message before the list is empty.
    pub forget_after_s: f64,
    /// Seconds a transform's stamp may be old and still a distance.
    pub tf_max_age_s: f64,
    /// Seconds a published expression holds.
    pub expression_hold_s: f64,
    /// Intensity below which the published expression is `neutral`.
    pub neutral_below: f64,
    /// `[qos]`: per-topic overrides of the readers' QoS, by the topic as
    /// written (a pattern for per-id topics).
    pub qos: BTreeMap<String, QosOverride>,
}

/// One topic's QoS as the mapping overrides it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct QosOverride {
    /// Reliable or best effort.
    pub reliability: Option<Reliability>,
    /// Volatile, transient-local or both.
    pub durability: Option<Durability>,
    /// Keep-last depth.
    pub depth: Option<u16>,
}

/// Defaults of the mapping's optional settings.
pub mod defaults {
    /// `[persons] not_partner`.
    pub const NOT_PARTNER: [&str; 1] = ["DISENGAGED"];
    /// `[persons] forget_after`, seconds: a tracker repeats its lists at
    /// 10 to 30 Hz, so two seconds of silence is a tracker gone.
    pub const FORGET_AFTER_S: f64 = 2.0;
    /// `[tf] max_age`, seconds.
    pub const TF_MAX_AGE_S: f64 = 1.0;
    /// `[output] hold`, seconds: about as long as a person's expression
    /// is seen to last.
    pub const HOLD_S: f64 = 1.0;
    /// `[output] neutral_below`.
    pub const NEUTRAL_BELOW: f64 = 0.25;
    /// `[output] partner`.
    pub const PARTNER_TOPIC: &str = "~/partner";
}

impl Map {
    /// Every topic resolved in the node's namespace and remapped (`[qos]`
    /// keys with them, so that they still name their topics).
    pub fn resolved(mut self, names: &Names) -> Map {
        let r = |t: &mut String| *t = names.resolve(t);
        for t in [
            &mut self.persons_tracked,
            &mut self.faces_tracked,
            &mut self.bodies_tracked,
            &mut self.expression_topic,
            &mut self.gesture_topic,
            &mut self.posture_topic,
            &mut self.engagement_topic,
            &mut self.face_id_topic,
            &mut self.body_id_topic,
            &mut self.intents_topic,
            &mut self.expression_out,
            &mut self.actions_out,
            &mut self.trace_out,
            &mut self.partner_out,
        ] {
            r(t);
        }
        self.tf_topics.iter_mut().for_each(r);
        self.qos = std::mem::take(&mut self.qos)
            .into_iter()
            .map(|(t, q)| (names.resolve(&t), q))
            .collect();
        self
    }
}

/// Read and check a mapping against a profile. `path` names it in
/// diagnostics; the map and every problem (none: it is clean).
pub fn load(path: &str, text: &str, model: &Model, sources: &mut SourceMap) -> (Option<Map>, Vec<Diagnostic>) {
    let file = sources.add(SourceFile::new(path, text));
    let text = sources.get(file).map_or("", |f| f.text.as_str());
    let (parsed, mut diags, _) = tables::read::<MapFile>(file, text);
    let Some(f) = parsed else { return (None, diags) };
    let mut cx = Check {
        file,
        model,
        diags: &mut diags,
    };
    let symbols = |cx: &mut Check<'_>, channel: &Text, table: &Symbols, keys: &dyn Fn(&str) -> bool| {
        let mut out = BTreeMap::new();
        for (k, v) in table {
            if !keys(k.get_ref()) {
                cx.report(
                    Diagnostic::new(
                        Code::UnknownName,
                        format!("`{}` is not a value of the message", k.get_ref()),
                    )
                    .at(tables::span_of(cx.file, k)),
                );
            }
            cx.symbol(channel, v);
            out.insert(k.get_ref().clone(), v.get_ref().clone());
        }
        out
    };
    cx.channel(&f.persons.present, |k| *k == ChannelKind::Bool, "a bool");
    cx.channel(&f.persons.partner, |k| *k == ChannelKind::Id, "an id");
    cx.channel(&f.faces.present, |k| *k == ChannelKind::Bool, "a bool");
    cx.channel(&f.bodies.present, |k| *k == ChannelKind::Bool, "a bool");
    cx.channel(&f.tf.channel, |k| matches!(k, ChannelKind::Number { .. }), "a number");
    let constant = |list: &'static [(&'static str, u8)]| move |k: &str| list.iter().any(|(n, _)| *n == k);
    let by_value = |list: &[(&str, u8)], table: BTreeMap<String, String>| -> BTreeMap<u8, String> {
        table
            .into_iter()
            .filter_map(|(k, v)| list.iter().find(|(n, _)| *n == k).map(|(_, x)| (*x, v)))
            .collect()
    };
    let expression_symbols = symbols(&mut cx, &f.faces.channel, &f.faces.symbols, &|k| {
        EXPRESSIONS.contains(&k)
    });
    let gestures = symbols(
        &mut cx,
        &f.bodies.gesture_channel,
        &f.bodies.gestures,
        &constant(&GESTURES),
    );
    let postures = symbols(
        &mut cx,
        &f.bodies.posture_channel,
        &f.bodies.postures,
        &constant(&POSTURES),
    );
    let levels = symbols(&mut cx, &f.engagement.channel, &f.engagement.levels, &constant(&LEVELS));
    let intents = symbols(&mut cx, &f.intents.channel, &f.intents.symbols, &|_| true);
    let mut expressions_out = BTreeMap::new();
    for (word, e) in &f.output.expressions {
        if model.space().id(word.get_ref()).is_none() {
            let span = tables::span_of(file, word);
            cx.report(
                Diagnostic::new(Code::UnknownName, format!("unknown emotion `{}`", word.get_ref()))
                    .at(span)
                    .did_you_mean(span, word.get_ref(), model.space().names()),
            );
        }
        if !EXPRESSIONS.contains(&e.get_ref().as_str()) {
            let span = tables::span_of(file, e);
            cx.report(
                Diagnostic::new(
                    Code::UnknownName,
                    format!("`{}` is not an hri_msgs/Expression constant", e.get_ref()),
                )
                .at(span)
                .did_you_mean(span, e.get_ref(), EXPRESSIONS),
            );
        }
        expressions_out.insert(word.get_ref().clone(), e.get_ref().clone());
    }
    // REP-155's names where a mapping written before them says nothing.
    let or = |t: &Option<Text>, default: &str| {
        t.clone()
            .unwrap_or_else(|| tables::Spanned::new(0..0, default.to_string()))
    };
    let face_id = or(&f.persons.face_id, "/humans/persons/{id}/face_id");
    let body_id = or(&f.persons.body_id, "/humans/persons/{id}/body_id");
    let face_frame = or(&f.tf.face_frame, "face_{id}");
    let partner_out = or(&f.output.partner, defaults::PARTNER_TOPIC);
    let mut not_partner = Vec::new();
    match &f.persons.not_partner {
        None => not_partner.extend(defaults::NOT_PARTNER.iter().filter_map(|n| level_of(n))),
        Some(levels) => {
            for l in levels {
                match level_of(l.get_ref()) {
                    Some(v) => not_partner.push(v),
                    None => {
                        let span = tables::span_of(file, l);
                        cx.report(
                            Diagnostic::new(
                                Code::UnknownName,
                                format!("`{}` is not an hri_msgs/EngagementLevel constant", l.get_ref()),
                            )
                            .at(span)
                            .did_you_mean(
                                span,
                                l.get_ref(),
                                LEVELS.iter().map(|(n, _)| *n),
                            ),
                        );
                    }
                }
            }
        }
    }
    let forget_after_s = cx.seconds(f.persons.forget_after.as_ref(), defaults::FORGET_AFTER_S, f64::MAX);
    let tf_max_age_s = cx.seconds(f.tf.max_age.as_ref(), defaults::TF_MAX_AGE_S, f64::MAX);
    let expression_hold_s = cx.seconds(f.output.hold.as_ref(), defaults::HOLD_S, f64::MAX);
    let neutral_below = cx.seconds(f.output.neutral_below.as_ref(), defaults::NEUTRAL_BELOW, 1.0);
    let body_frame = or(&f.tf.body_frame, "body_{id}");
    // Topics: absolute ROS names; per-id ones hold `{id}`.
    for (topic, per_id) in [
        (&f.persons.tracked, false),
        (&f.faces.tracked, false),
        (&f.bodies.tracked, false),
        (&f.faces.expression, true),
        (&f.bodies.gesture, true),
        (&f.bodies.posture, true),
        (&f.engagement.topic, true),
        (&face_id, true),
        (&body_id, true),
        (&f.intents.topic, false),
        (&f.output.expression, false),
        (&f.output.actions, false),
        (&f.output.trace, false),
        (&partner_out, false),
    ]
    .into_iter()
    .chain(f.tf.topics.iter().map(|t| (t, false)))
    {
        cx.topic(topic, per_id);
    }
    // `[qos]` names topics of this mapping, as written.
    let subscribed: Vec<&String> = [
        &f.persons.tracked,
        &f.faces.tracked,
        &f.bodies.tracked,
        &f.faces.expression,
        &f.bodies.gesture,
        &f.bodies.posture,
        &f.engagement.topic,
        &face_id,
        &body_id,
        &f.intents.topic,
    ]
    .into_iter()
    .chain(&f.tf.topics)
    .map(tables::Spanned::get_ref)
    .collect();
    let mut qos = BTreeMap::new();
    for (topic, entry) in &f.qos {
        if !subscribed.contains(&topic.get_ref()) {
            let span = tables::span_of(file, topic);
            cx.report(
                Diagnostic::new(
                    Code::UnknownName,
                    format!("`{}` is not a topic this mapping subscribes to", topic.get_ref()),
                )
                .at(span)
                .did_you_mean(span, topic.get_ref(), subscribed.iter().map(|t| t.as_str())),
            );
        }
        if let Some(d) = entry.depth.as_ref().filter(|d| *d.get_ref() == 0) {
            cx.report(
                Diagnostic::new(Code::OutOfRange, "a depth of 0 keeps nothing: 1 or more").at(tables::span_of(file, d)),
            );
        }
        let o = QosOverride {
            reliability: entry.reliability,
            durability: entry.durability,
            depth: entry.depth.as_ref().map(|d| *d.get_ref()),
        };
        qos.insert(topic.get_ref().clone(), o);
    }
    let s = |t: &Text| t.get_ref().clone();
    let map = Map {
        persons_tracked: s(&f.persons.tracked),
        person_present: s(&f.persons.present),
        partner: s(&f.persons.partner),
        policy: Some(*f.persons.policy.get_ref()),
        faces_tracked: s(&f.faces.tracked),
        face_present: s(&f.faces.present),
        expression_topic: s(&f.faces.expression),
        expression_channel: s(&f.faces.channel),
        expression_symbols,
        bodies_tracked: s(&f.bodies.tracked),
        body_present: s(&f.bodies.present),
        gesture_topic: s(&f.bodies.gesture),
        gesture_channel: s(&f.bodies.gesture_channel),
        gesture_symbols: by_value(&GESTURES, gestures),
        posture_topic: s(&f.bodies.posture),
        posture_channel: s(&f.bodies.posture_channel),
        posture_symbols: by_value(&POSTURES, postures),
        engagement_topic: s(&f.engagement.topic),
        engagement_channel: s(&f.engagement.channel),
        engagement_symbols: by_value(&LEVELS, levels),
        tf_topics: f.tf.topics.iter().map(s).collect(),
        base_frame: s(&f.tf.base_frame),
        person_frame: s(&f.tf.person_frame),
        face_frame: s(&face_frame),
        body_frame: s(&body_frame),
        face_id_topic: s(&face_id),
        body_id_topic: s(&body_id),
        distance_channel: s(&f.tf.channel),
        intents_topic: s(&f.intents.topic),
        intents_channel: s(&f.intents.channel),
        intent_symbols: intents,
        expression_out: s(&f.output.expression),
        actions_out: s(&f.output.actions),
        trace_out: s(&f.output.trace),
        expressions_out,
        partner_out: s(&partner_out),
        not_partner,
        forget_after_s,
        tf_max_age_s,
        expression_hold_s,
        neutral_below,
        qos,
    };
    let clean = !diags.iter().any(Diagnostic::is_error);
    (clean.then_some(map), diags)
}

/// An engagement level's value by its constant's name.
fn level_of(name: &str) -> Option<u8> {
    LEVELS.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

#[cfg(test)]
mod tests;
