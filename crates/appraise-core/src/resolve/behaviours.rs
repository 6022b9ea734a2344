//! Behaviours: the vocabulary (gestures, faces), timing, and the candidates
//! for each emotion, optionally restricted to a motive.

use std::ops::Range;

use super::emotions::Tables;
use super::hierarchy::Order;
use super::mood;
use super::names::Names;
use super::{Cx, Needed, Parsed, single};
use crate::diag::{Code, Diagnostic};
use crate::model::mood::MoodClass;
use crate::model::{Behaviours, Candidate, EmotionId, EmotionSpace, Face, FaceId, Gesture, GestureId};
use crate::source::FileId;
use crate::tables::{
    self, BehaviourTable, BehavioursFile, Broken, CandidateTable, FaceTable, GestureTable, Spanned, SpannedMap,
};

/// Largest number of candidates in a profile.
pub(super) const MAX_CANDIDATES: usize = 10_000;
/// Largest number of gestures, and of faces.
pub(super) const MAX_VOCABULARY: usize = 4096;
/// Longest speech text, in characters.
pub(super) const MAX_SPEECH: usize = 2_000;
/// BML gesture modes.
const MODES: [&str; 3] = ["LEFT_HAND", "RIGHT_HAND", "BOTH_HANDS"];

/// Resolve every behaviours file together, against the emotion space and
/// the motive names as far as they resolved: every entry and every
/// candidate is checked whatever else failed.
pub(super) fn resolve(
    cx: &mut Cx<'_>,
    parsed: &Parsed<BehavioursFile>,
    t: &Tables,
    order: &Order<'_>,
    mood: &mood::Resolved,
) -> Option<Behaviours> {
    let character = single(
        cx,
        parsed,
        "behaviours",
        "character",
        |f| f.character.as_ref(),
        Needed::Required("add `[character]` with `id = \"YOUR_ROBOT\"` to a file of `behaviours/`"),
    );
    let timing = single(
        cx,
        parsed,
        "behaviours",
        "timing",
        |f| f.timing.as_ref(),
        Needed::Optional,
    );
    let (gestures, gesture_names) = vocabulary(cx, parsed, "gestures", |f| f.gestures.as_ref(), gesture);
    let (faces, face_names) = vocabulary(cx, parsed, "faces", |f| f.faces.as_ref(), face);
    let mut b = Behaviours {
        character_id: character
            .map(|(_, c)| c.get_ref().id.get_ref().clone())
            .unwrap_or_default(),
        min_dwell: 1,
        cooldown: 0.0,
        gestures,
        faces,
        ..Behaviours::default()
    };
    if let Some((file, timing)) = timing {
        timing_values(cx, file, timing.get_ref(), &mut b);
    }
    let vocab = Vocab {
        gestures: &gesture_names,
        faces: &face_names,
        broken: &parsed.broken,
    };
    let space = t.space.as_ref();
    candidates(cx, parsed, t, order, mood, &vocab, &mut b);
    if let Some(space) = space {
        if !parsed.broken.section("behaviour") {
            warn_uncovered(cx, t, space, order.motives.len(), &b);
        }
    }
    (character.is_some() && space.is_some()).then_some(b)
}

/// The gesture and face names, and what of `behaviours/` could not be read.
struct Vocab<'a> {
    gestures: &'a Names,
    faces: &'a Names,
    broken: &'a Broken,
}

fn timing_values(cx: &mut Cx<'_>, file: FileId, t: &tables::TimingTable, b: &mut Behaviours) {
    if let Some(d) = &t.min_dwell {
        match u32::try_from(*d.get_ref()) {
            Ok(n) if n >= 1 => b.min_dwell = n,
            _ => cx.report(
                Diagnostic::new(
                    Code::OutOfRange,
                    format!("`min_dwell` {} is not a positive number of ticks", d.get_ref()),
                )
                .at(tables::span_of(file, d))
                .help("1 sends an action on the first tick of a new emotion"),
            ),
        }
    }
    if let Some(c) = &t.cooldown {
        let x = *c.get_ref();
        if x.is_finite() && x >= 0.0 {
            b.cooldown = x;
        } else {
            cx.report(
                Diagnostic::new(
                    Code::OutOfRange,
                    format!("`cooldown` {x} is not a number of seconds >= 0"),
                )
                .at(tables::span_of(file, c)),
            );
        }
    }
}

/// One vocabulary table (`[gestures]` or `[faces]`) of every file, in
/// the order written: its entries made by `make`, and their names.
fn vocabulary<'p, T: 'p, V>(
    cx: &mut Cx<'_>,
    parsed: &'p Parsed<BehavioursFile>,
    what: &str,
    table: impl Fn(&'p BehavioursFile) -> Option<&'p SpannedMap<T>>,
    make: impl Fn(&mut Cx<'_>, FileId, &str, &T) -> V,
) -> (Vec<V>, Names) {
    let mut names = Names::default();
    let mut out = Vec::new();
    let singular = what.trim_end_matches('s');
    for (file, f) in &parsed.files {
        let mut entries: Vec<_> = table(f).into_iter().flatten().collect();
        entries.sort_by_key(|(name, _)| name.span().start);
        for (name, v) in entries {
            if out.len() == MAX_VOCABULARY {
                cx.report(
                    Diagnostic::new(Code::Limit, format!("more than {MAX_VOCABULARY} {what}"))
                        .at(tables::span_of(*file, name)),
                );
                break;
            }
            let made = make(cx, *file, name.get_ref(), v.get_ref());
            if names
                .define(cx, singular, name.get_ref(), tables::span_of(*file, name))
                .is_some()
            {
                out.push(made);
            }
        }
    }
    (out, names)
}

fn gesture(cx: &mut Cx<'_>, file: FileId, name: &str, g: &GestureTable) -> Gesture {
    if let Some(mode) = &g.mode {
        if !MODES.contains(&mode.get_ref().as_str()) {
            let span = tables::span_of(file, mode);
            cx.report(
                Diagnostic::new(Code::Behaviour, format!("unknown gesture mode `{}`", mode.get_ref()))
                    .at(span)
                    .did_you_mean(span, mode.get_ref(), MODES)
                    .or_help(format!("BML modes are {}", MODES.join(", "))),
            );
        }
    }
    nonempty(cx, file, &g.lexeme, "lexeme");
    Gesture {
        name: name.to_string(),
        lexeme: g.lexeme.get_ref().clone(),
        mode: g.mode.as_ref().map(|m| m.get_ref().clone()),
    }
}

fn face(cx: &mut Cx<'_>, file: FileId, name: &str, f: &FaceTable) -> Face {
    nonempty(cx, file, &f.lexeme, "lexeme");
    Face {
        name: name.to_string(),
        lexeme: f.lexeme.get_ref().clone(),
    }
}

fn nonempty(cx: &mut Cx<'_>, file: FileId, v: &Spanned<String>, what: &str) {
    let s = v.get_ref();
    if s.is_empty() || s.chars().any(|c| c.is_control() || c.is_whitespace()) {
        cx.report(
            Diagnostic::new(Code::Behaviour, format!("{what} `{s}` must be a non-empty word"))
                .at(tables::span_of(file, v))
                .help("lexemes are single words without spaces"),
        );
    }
}

fn candidates(
    cx: &mut Cx<'_>,
    parsed: &Parsed<BehavioursFile>,
    t: &Tables,
    order: &Order<'_>,
    mood: &mood::Resolved,
    vocab: &Vocab<'_>,
    b: &mut Behaviours,
) {
    let n_emotions = t.space.as_ref().map_or(0, |s| s.len());
    let n_motives = order.motives.len();
    // Group the candidates by (mood, emotion, motive) into ranges of one
    // vector; the mood is 0 for none, else 1 + its class.
    let mut groups: Vec<(usize, usize, Vec<Candidate>)> = Vec::new();
    let mut seen = Names::default();
    for (file, f) in &parsed.files {
        for entry in f.behaviour.iter().flatten() {
            let e = entry.get_ref();
            let slot = entry_slot(cx, *file, e, t, order);
            let layer = mood_layer(cx, *file, e, mood);
            // Every candidate is checked, whether or not the entry's emotion
            // and motive resolved, and even for a duplicate entry.
            let list: Vec<Option<Candidate>> = e.candidates.iter().map(|c| candidate(cx, *file, c, vocab)).collect();
            if e.candidates.is_empty() {
                cx.report(
                    Diagnostic::new(Code::Behaviour, "a behaviour with no candidates")
                        .at(tables::span_of(*file, &e.emotion))
                        .help("give at least one candidate in `candidates = [ ... ]`"),
                );
            }
            let (Some((slot, key)), Some(layer)) = (slot, layer) else {
                continue;
            };
            let key = match layer.checked_sub(1).and_then(|c| MoodClass::ALL.get(c)) {
                Some(class) => format!("{key} in a {} mood", class.as_str()),
                None => key,
            };
            let first = seen.define(cx, "behaviour for", &key, tables::span_of(*file, &e.emotion));
            if let (Some(_), Some(list)) = (first, list.into_iter().collect::<Option<Vec<_>>>()) {
                groups.push((layer, slot, list));
            }
        }
    }
    b.general = vec![0..0; n_emotions];
    b.specific = vec![0..0; n_emotions * n_motives];
    if mood.written {
        b.mood_general = [vec![0..0; n_emotions], vec![0..0; n_emotions]];
        b.mood_specific = [vec![0..0; n_emotions * n_motives], vec![0..0; n_emotions * n_motives]];
    }
    for (layer, slot, list) in groups {
        if b.candidates.len() + list.len() > MAX_CANDIDATES {
            cx.report(Diagnostic::new(
                Code::Limit,
                format!("more than {MAX_CANDIDATES} behaviour candidates"),
            ));
            return;
        }
        let start = b.candidates.len() as u32;
        b.candidates.extend(list);
        let range: Range<u32> = start..b.candidates.len() as u32;
        let (general, specific) = match layer.checked_sub(1) {
            None => (&mut b.general, &mut b.specific),
            Some(c) => match (b.mood_general.get_mut(c), b.mood_specific.get_mut(c)) {
                (Some(g), Some(s)) => (g, s),
                _ => continue,
            },
        };
        let target = if slot < n_emotions {
            general.get_mut(slot)
        } else {
            specific.get_mut(slot - n_emotions)
        };
        if let Some(r) = target {
            *r = range;
        }
    }
}

/// The mood layer of an entry: 0 for every mood, 1 + the class of its
/// `mood`; `None` (reported) for a mood that is not a class, or any mood
/// in a profile without `[mood]`.
fn mood_layer(cx: &mut Cx<'_>, file: FileId, e: &BehaviourTable, mood: &mood::Resolved) -> Option<usize> {
    let Some(m) = &e.mood else { return Some(0) };
    let span = tables::span_of(file, m);
    let Some(class) = MoodClass::from_name(m.get_ref()) else {
        cx.report(
            Diagnostic::new(Code::UnknownName, format!("unknown mood `{}`", m.get_ref()))
                .at(span)
                .label("not a mood")
                .did_you_mean(span, m.get_ref(), MoodClass::ALL.iter().map(|c| c.as_str()))
                .or_help("a behaviour's `mood` is \"negative\" or \"positive\""),
        );
        return None;
    };
    if !mood.written {
        cx.report(
            Diagnostic::new(Code::NotDefined, "a behaviour for a mood, in a profile without a mood")
                .at(span)
                .label("no `[mood]` in `emotions/`")
                .help("add `emotions/mood.toml` with a `[mood]` table (see README, *Mood and personality*), or remove `mood`"),
        );
        return None;
    }
    Some(1 + class.index())
}

/// The table slot of an entry: `emotion` for general ones,
/// `n_emotions + emotion * n_motives + motive` for specific ones; and a key
/// naming the pair. The emotion and the motive are both checked; `None` if
/// either did not resolve.
fn entry_slot(
    cx: &mut Cx<'_>,
    file: FileId,
    e: &BehaviourTable,
    t: &Tables,
    order: &Order<'_>,
) -> Option<(usize, String)> {
    let name = e.emotion.get_ref();
    let emotion = match &t.space {
        Some(space) => {
            let id = space.id(name);
            let declared = t.emotions_written.iter().any(|w| w == name) || t.broken.entry("emotions", name);
            if id.is_none() && !declared {
                let span = tables::span_of(file, &e.emotion);
                cx.report(
                    Diagnostic::new(Code::UnknownName, format!("unknown emotion `{name}`"))
                        .at(span)
                        .label("not in the emotion space")
                        .did_you_mean(span, name, space.names())
                        .or_help("emotions are declared under `[emotions]` in `emotions/`"),
                );
            }
            id
        }
        // No space to check against: the words may all be fine.
        None => None,
    };
    let motive = match &e.motive {
        None => Some(None),
        Some(m) => match order.names.get(m.get_ref()) {
            Some(i) => Some(Some(i)),
            None if !order.complete
                || order.broken.entry("motive", m.get_ref())
                || order.defined.get(m.get_ref()).is_some() =>
            {
                None
            }
            None => {
                let span = tables::span_of(file, m);
                cx.report(
                    Diagnostic::new(Code::UnknownName, format!("unknown motive `{}`", m.get_ref()))
                        .at(span)
                        .label("not a defined motive")
                        .did_you_mean(span, m.get_ref(), order.names.iter()),
                );
                None
            }
        },
    };
    let (emotion, motive) = (emotion?, motive?);
    let n_emotions = t.space.as_ref().map_or(0, |s| s.len());
    Some(match (motive, &e.motive) {
        (Some(i), Some(m)) => (
            n_emotions + emotion.index() * order.motives.len() + i,
            format!("{name} under {}", m.get_ref()),
        ),
        _ => (emotion.index(), name.clone()),
    })
}

fn candidate(cx: &mut Cx<'_>, file: FileId, c: &Spanned<CandidateTable>, vocab: &Vocab<'_>) -> Option<Candidate> {
    let span = tables::span_of(file, c);
    let c = c.get_ref();
    if c.gesture.is_none() && c.face.is_none() && c.speech.is_none() {
        cx.report(
            Diagnostic::new(Code::Behaviour, "a candidate that does nothing")
                .at(span)
                .help("give a `gesture`, a `face` or `speech`"),
        );
        return None;
    }
    let lookup = |cx: &mut Cx<'_>, v: &Spanned<String>, names: &Names, what: &str| -> Option<usize> {
        let found = names.get(v.get_ref());
        if found.is_none() && !vocab.broken.entry(&format!("{what}s"), v.get_ref()) {
            let span = tables::span_of(file, v);
            cx.report(
                Diagnostic::new(Code::UnknownName, format!("unknown {what} `{}`", v.get_ref()))
                    .at(span)
                    .label(format!("not in `[{what}s]`"))
                    .did_you_mean(span, v.get_ref(), names.iter())
                    .or_help(format!("declare it under `[{what}s]` in `behaviours/`")),
            );
        }
        found
    };
    let gesture = c.gesture.as_ref().map(|g| lookup(cx, g, vocab.gestures, "gesture"));
    let face = c.face.as_ref().map(|f| lookup(cx, f, vocab.faces, "face"));
    let amount = match &c.amount {
        Some(a) if !(0.0..=1.0).contains(a.get_ref()) => {
            cx.report(
                Diagnostic::new(Code::OutOfRange, format!("amount {} is outside [0, 1]", a.get_ref()))
                    .at(tables::span_of(file, a))
                    .label("not in [0, 1]"),
            );
            None
        }
        Some(a) if c.face.is_none() => {
            cx.report(
                Diagnostic::new(Code::Behaviour, "`amount` without a `face`")
                    .at(tables::span_of(file, a))
                    .help("`amount` is how strongly the face is shown; add a `face`"),
            );
            None
        }
        Some(a) => Some(*a.get_ref()),
        None => Some(1.0),
    };
    let speech = match &c.speech {
        Some(s) => Some(speech(cx, file, s)?),
        None => None,
    };
    Some(Candidate {
        gesture: match gesture {
            Some(g) => Some(GestureId(g? as u16)),
            None => None,
        },
        face: match face {
            Some(f) => Some((FaceId(f? as u16), amount?)),
            None => None,
        },
        speech,
    })
}

/// Speech goes into XML text on one line: control characters (line breaks
/// included) are refused here rather than mangled later.
fn speech(cx: &mut Cx<'_>, file: FileId, s: &Spanned<String>) -> Option<String> {
    let text = s.get_ref();
    if let Some(c) = text.chars().find(|c| c.is_control()) {
        cx.report(
            Diagnostic::new(
                Code::Behaviour,
                format!("speech contains the control character U+{:04X}", c as u32),
            )
            .at(tables::span_of(file, s))
            .help("speech is sent as one line of XML text: write it on one line, without tabs or control characters"),
        );
        return None;
    }
    if text.chars().count() > MAX_SPEECH {
        cx.report(
            Diagnostic::new(Code::Limit, format!("speech longer than {MAX_SPEECH} characters"))
                .at(tables::span_of(file, s)),
        );
        return None;
    }
    Some(text.clone())
}

fn warn_uncovered(cx: &mut Cx<'_>, t: &Tables, space: &EmotionSpace, n_motives: usize, b: &Behaviours) {
    for i in 0..space.len() {
        let general = b.general.get(i).is_some_and(|r| !r.is_empty());
        let specific = (0..n_motives).any(|m| b.specific.get(i * n_motives + m).is_some_and(|r| !r.is_empty()));
        if general || specific {
            continue;
        }
        let name = space.name(EmotionId(i as u16));
        let mut d = Diagnostic::new(Code::NoBehaviour, format!("emotion `{name}` has no behaviour"))
            .help(if EmotionId(i as u16) == space.neutral() {
                "add a `[[behaviour]]` with `emotion = \"neutral\"` to `behaviours/`; it is also what every emotion without behaviours falls back to".to_string()
            } else {
                format!("add a `[[behaviour]]` with `emotion = \"{name}\"` to `behaviours/`; until then the robot falls back to `neutral`")
            });
        if let Some((_, span)) = t.emotion_spans.iter().find(|(n, _)| n == name) {
            d = d.at(*span).label("no behaviour for this emotion");
        }
        cx.report(d);
    }
}
