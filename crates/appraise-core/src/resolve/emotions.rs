//! The emotion tables: the emotion space, arousal and valence, and (through
//! `channels`) the percept channels.
//!
//! Each part resolves on its own: a broken `[space]` does not stop the
//! channels, which the motives need to be checked.

use super::names::{Names, is_ident};
use super::numbers::non_negative;
use super::{Cx, Needed, Parsed, duplicate, single};
use super::{arousal, channels};
use crate::diag::{Code, Diagnostic};
use crate::model::space::{RUSSELL_28, RUSSELL_VOCABULARY, UNDECLARED_VOCABULARY};
use crate::model::{Arousal, Channel, EmotionSpace, Valence};
use crate::source::{FileId, Span};
use crate::tables::{self, Broken, EmotionsFile, Spanned};

/// Largest number of emotion words (ids and lookup tables are bytes).
pub(super) const MAX_EMOTIONS: usize = 250;

/// What the emotion tables resolve to; a part that did not resolve is
/// `None`, and the rest is still there.
pub(super) struct Tables {
    /// Channels by id.
    pub channels: Vec<Channel>,
    /// Channel names -> ids.
    pub channel_names: Names,
    /// Zone names -> ids.
    pub zone_names: Names,
    /// Whether the zones were read (else unknown zones are not reported).
    pub zones_known: bool,
    /// The emotion space (its words, for checking the behaviours).
    pub space: Option<EmotionSpace>,
    /// Whether the space may be run (its radius is right).
    pub space_valid: bool,
    /// Emotion names with their declaration spans (neutral excluded).
    pub emotion_spans: Vec<(String, Span)>,
    /// Every emotion name written, valid or not: references to them are not
    /// reported as unknown.
    pub emotions_written: Vec<String>,
    /// The arousal model.
    pub arousal: Option<Arousal>,
    /// The valence model.
    pub valence: Option<Valence>,
    /// What of `emotions/` could not be read.
    pub broken: Broken,
}

/// Resolve every emotions file together.
pub(super) fn resolve(cx: &mut Cx<'_>, parsed: &Parsed<EmotionsFile>) -> Tables {
    let (channels, channel_names) = channels::resolve(cx, parsed);
    let broken = without_channels(cx, parsed, channels.is_empty());
    let (space, space_valid, emotion_spans, emotions_written) = space(cx, parsed);
    let arousal = single(
        cx,
        parsed,
        "emotions",
        "arousal",
        |f| f.arousal.as_ref(),
        Needed::Required("add an `[arousal]` table to a file of `emotions/`; see README.md"),
    );
    let valence = single(
        cx,
        parsed,
        "emotions",
        "valence",
        |f| f.valence.as_ref(),
        Needed::Required("add `[valence]` with `weight = 0.1` to a file of `emotions/`"),
    );
    let valence = valence.map(|(file, v)| Valence {
        weight: non_negative(cx, file, &v.get_ref().weight, "valence weight"),
    });
    let (arousal, zone_names, zones_known) = match arousal {
        Some((file, a)) => arousal::model(cx, file, a.get_ref(), &channels, &channel_names, &broken),
        None => (None, Names::default(), false),
    };
    Tables {
        channels,
        channel_names,
        zone_names,
        zones_known,
        space,
        space_valid,
        emotion_spans,
        emotions_written,
        arousal,
        valence,
        broken,
    }
}

/// What of `emotions/` is lost, counting the channels as lost when none
/// is declared at all (a missing `percepts.toml`): that is said once, and
/// the conditions that name channels are not each reported unknown.
fn without_channels(cx: &mut Cx<'_>, parsed: &Parsed<EmotionsFile>, none: bool) -> Broken {
    let mut broken = parsed.broken.clone();
    if none && !broken.section("channels") {
        cx.report(
            Diagnostic::new(Code::MissingProperty, "no percept channels: no `[channels]` table in `emotions/`")
                .help("the channels are what frames carry and conditions read: `emotions/percepts.toml` declares them (`[channels.human_present]`, `type = \"bool\"`); `appraise init DIR` writes a profile with one to start from"),
        );
        broken.push(vec!["channels".to_string()]);
    }
    broken
}

/// Emotion space, whether it may run (its radius is right), the valid
/// words' spans, and every word written.
type Space = (Option<EmotionSpace>, bool, Vec<(String, Span)>, Vec<String>);

fn space(cx: &mut Cx<'_>, parsed: &Parsed<EmotionsFile>) -> Space {
    let table = single(
        cx,
        parsed,
        "emotions",
        "space",
        |f| f.space.as_ref(),
        Needed::Required("add `[space]` with `neutral_radius = 0.1` to a file of `emotions/`"),
    );
    let radius = table.map(|(file, t)| neutral_radius(cx, file, &t.get_ref().neutral_radius));
    let mut names = Names::default();
    let mut words = Vec::new();
    let mut spans = Vec::new();
    let mut written = Vec::new();
    let mut angles: Vec<(f64, Span)> = Vec::new();
    for (file, f) in &parsed.files {
        // In the order written, so that "first defined" is the first one.
        let mut entries: Vec<_> = f.emotions.iter().flatten().collect();
        entries.sort_by_key(|(name, _)| name.span().start);
        for (name, angle) in entries {
            let span = tables::span_of(*file, name);
            let a = *angle.get_ref();
            let angle_span = tables::span_of(*file, angle);
            written.push(name.get_ref().clone());
            if !is_ident(name.get_ref()) || name.get_ref() == "neutral" {
                cx.report(
                    Diagnostic::new(
                        Code::InvalidName,
                        format!("`{}` cannot be an emotion id", name.get_ref()),
                    )
                    .at(span)
                    .help("emotion ids are snake_case identifiers (`at_ease`); `neutral` is built in"),
                );
                continue;
            }
            if !(0.0..360.0).contains(&a) {
                cx.report(
                    Diagnostic::new(Code::Angle, format!("angle {a} of `{}` is outside [0, 360)", name.get_ref()))
                        .at(angle_span)
                        .label("not in [0, 360)")
                        .help("angles are degrees counter-clockwise from positive valence; use a value from 0 up to, not including, 360"),
                );
                continue;
            }
            if let Some((_, first)) = angles.iter().find(|(x, _)| *x == a) {
                let d = duplicate("emotion angle", &a.to_string(), angle_span, *first);
                cx.report(d);
                continue;
            }
            if names.define(cx, "emotion", name.get_ref(), span).is_some() {
                angles.push((a, angle_span));
                words.push((name.get_ref().clone(), a));
                spans.push((name.get_ref().clone(), span));
            }
        }
    }
    if words.len() > MAX_EMOTIONS {
        cx.report(
            Diagnostic::new(Code::Limit, format!("more than {MAX_EMOTIONS} emotions"))
                .help("the emotion space holds at most 250 words"),
        );
        return (None, false, spans, written);
    }
    if written.len() < 2 && !parsed.broken.section("emotions") {
        let mut d = Diagnostic::new(Code::MissingProperty, "the emotion space needs at least two emotions")
            .help("list emotion words and their angles under `[emotions]` in `emotions/`");
        if let Some(s) = spans.first() {
            d = d.at(s.1).label("the only emotion");
        }
        cx.report(d);
        return (None, false, spans, written);
    }
    if words.len() < 2 {
        return (None, false, spans, written);
    }
    // Only a space whose every word was read can be judged against Russell's.
    let all_read = written.len() == words.len() && !parsed.broken.section("emotions");
    let vocabulary = table.and_then(|(file, t)| vocabulary(cx, file, t, &words, all_read));
    // The space is built even when its radius is wrong, so that behaviours
    // are still checked against its words; `space_valid` keeps it from
    // being run.
    let valid = radius.is_some_and(|r| r.is_some());
    let mut space = EmotionSpace::new(words, radius.flatten().unwrap_or(0.0));
    if let Some(v) = vocabulary {
        space.vocabulary = v;
    }
    (Some(space), valid, spans, written)
}

/// The EmotionML vocabulary of the words: the one `[space]` declares;
/// Russell's when the words are his 28; else an undeclared one, with a
/// warning (EmotionML consumers check categories against the vocabulary).
fn vocabulary(
    cx: &mut Cx<'_>,
    file: FileId,
    t: &Spanned<tables::SpaceTable>,
    words: &[(String, f64)],
    all_read: bool,
) -> Option<String> {
    if let Some(v) = &t.get_ref().vocabulary {
        let uri = v.get_ref();
        if uri.is_empty() || uri.chars().any(|c| c.is_whitespace() || c.is_control()) {
            cx.report(
                Diagnostic::new(Code::InvalidName, format!("`{uri}` is not a vocabulary URI"))
                    .at(tables::span_of(file, v))
                    .help(
                        "give the URI of an EmotionML vocabulary document, e.g. `urn:my-lab:vocabulary:robot-emotions`",
                    ),
            );
            return None;
        }
        return Some(uri.clone());
    }
    // Russell's vocabulary holds all 28 words; a profile using some of them
    // still speaks it.
    let russell = words.iter().all(|(w, _)| RUSSELL_28.contains(&w.as_str()));
    if russell {
        return Some(RUSSELL_VOCABULARY.to_string());
    }
    if !all_read {
        return None;
    }
    let others: Vec<&str> = words
        .iter()
        .map(|(w, _)| w.as_str())
        .filter(|w| !RUSSELL_28.contains(w))
        .take(3)
        .collect();
    cx.report(
        Diagnostic::new(
            Code::Vocabulary,
            format!(
                "the emotion words are not Russell's 28 (`{}`{}), and `[space]` declares no `vocabulary`",
                others.join("`, `"),
                if others.len() == 3 { ", ..." } else { "" }
            ),
        )
        .at(tables::span_of(file, t))
        .label("no `vocabulary` here")
        .help("add `vocabulary = \"URI\"` naming the EmotionML vocabulary your words come from; until then actions name `urn:appraise:vocabulary:undeclared`"),
    );
    Some(UNDECLARED_VOCABULARY.to_string())
}

/// The neutral radius: the (V, A) point lies in the square [-1, 1]^2, so a
/// radius of sqrt(2) or more would keep it neutral for ever.
fn neutral_radius(cx: &mut Cx<'_>, file: FileId, v: &Spanned<f64>) -> Option<f64> {
    let r = non_negative(cx, file, v, "neutral radius");
    if r < std::f64::consts::SQRT_2 {
        return Some(r);
    }
    cx.report(
        Diagnostic::new(
            Code::OutOfRange,
            format!("a neutral radius of {r} covers every point the robot can reach"),
        )
        .at(tables::span_of(file, v))
        .label("the state would always be `neutral`")
        .help("valence and arousal stay in [-1, 1], so the point is never farther than 1.41 from the centre; the paper uses 0.1"),
    );
    None
}

