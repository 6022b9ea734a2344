//! The emotion tables: the emotion space, arousal and valence, and (through
//! `channels`) the percept channels.
//!
//! Each part resolves on its own: a broken `[space]` does not stop the
//! channels, which the motives need to be checked.

use super::channels;
use super::names::{Names, is_ident};
use super::{Cx, Needed, Parsed, duplicate, single};
use crate::diag::{Code, Diagnostic};
use crate::model::space::{RUSSELL_28, RUSSELL_VOCABULARY, UNDECLARED_VOCABULARY};
use crate::model::{Arousal, Channel, ChannelId, ChannelKind, EmotionSpace, IntensityForm, Valence, Zone};
use crate::source::{FileId, Span};
use crate::syntax::ast::Unit;
use crate::tables::{self, ArousalKind, ArousalTable, Broken, EmotionsFile, Spanned};

/// Largest number of emotion words (ids and lookup tables are bytes).
pub const MAX_EMOTIONS: usize = 250;

/// What the emotion tables resolve to; a part that did not resolve is
/// `None`, and the rest is still there.
pub struct Tables {
    /// Channels by id.
    pub channels: Vec<Channel>,
    /// Channel names -> ids.
    pub channel_names: Names,
    /// Zone names -> ids.
    pub zone_names: Names,
    /// Whether the zones were read (else unknown zones are not reported).
    pub zones_known: bool,
    /// The emotion space.
    pub space: Option<EmotionSpace>,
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
pub fn resolve(cx: &mut Cx<'_>, parsed: &Parsed<EmotionsFile>) -> Tables {
    let (channels, channel_names) = channels::resolve(cx, parsed);
    let (space, emotion_spans, emotions_written) = space(cx, parsed);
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
        Some((file, a)) => arousal_model(cx, file, a.get_ref(), &channels, &channel_names, &parsed.broken),
        None => (None, Names::default(), false),
    };
    Tables {
        channels,
        channel_names,
        zone_names,
        zones_known,
        space,
        emotion_spans,
        emotions_written,
        arousal,
        valence,
        broken: parsed.broken.clone(),
    }
}

/// Emotion space, the valid words' spans, and every word written.
type Space = (Option<EmotionSpace>, Vec<(String, Span)>, Vec<String>);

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
        return (None, spans, written);
    }
    if written.len() < 2 && !parsed.broken.section("emotions") {
        let mut d = Diagnostic::new(Code::MissingProperty, "the emotion space needs at least two emotions")
            .help("list emotion words and their angles under `[emotions]` in `emotions/`");
        if let Some(s) = spans.first() {
            d = d.at(s.1).label("the only emotion");
        }
        cx.report(d);
        return (None, spans, written);
    }
    if words.len() < 2 {
        return (None, spans, written);
    }
    // Only a space whose every word was read can be judged against Russell's.
    let all_read = written.len() == words.len() && !parsed.broken.section("emotions");
    let vocabulary = table.and_then(|(file, t)| vocabulary(cx, file, t, &words, all_read));
    let space = radius.flatten().map(|r| {
        let mut space = EmotionSpace::new(words, r);
        if let Some(v) = vocabulary {
            space.vocabulary = v;
        }
        space
    });
    (space, spans, written)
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
    let russell = words.len() == RUSSELL_28.len() && words.iter().all(|(w, _)| RUSSELL_28.contains(&w.as_str()));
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

/// The arousal model (if it resolved), the zone names, and whether the
/// zones were read.
fn arousal_model(
    cx: &mut Cx<'_>,
    file: FileId,
    a: &ArousalTable,
    channels: &[Channel],
    names: &Names,
    broken: &Broken,
) -> (Option<Arousal>, Names, bool) {
    let step = non_negative(cx, file, &a.step, "arousal step");
    let weight = non_negative(cx, file, &a.weight, "arousal weight");
    let epsilon = a
        .epsilon
        .as_ref()
        .map_or(1e-9, |e| non_negative(cx, file, e, "arousal epsilon"));
    let known = Known {
        channels,
        names,
        broken,
    };
    let distance = typed_channel(
        cx,
        file,
        &a.distance,
        &known,
        |k| {
            matches!(
                k,
                ChannelKind::Number {
                    unit: None | Some(Unit::Metre),
                    ..
                }
            )
        },
        "a number channel in metres",
    );
    let Some((zones, zone_names)) = zones(cx, file, a) else {
        return (None, Names::default(), false);
    };
    let form = match (a.model, &a.weighted) {
        (ArousalKind::Zones, _) => Some(IntensityForm::Zones),
        (ArousalKind::Weighted, Some(w)) => {
            let w = w.get_ref();
            let face = typed_channel(cx, file, &w.face, &known, |k| *k == ChannelKind::Bool, "a bool channel");
            let rf = fraction(cx, file, &w.rf, "weight `rf`");
            let pr = fraction(cx, file, &w.pr, "weight `pr`");
            let sm = fraction(cx, file, &w.sm, "weight `sm`");
            face.map(|face| IntensityForm::Weighted { face, rf, pr, sm })
        }
        (ArousalKind::Weighted, None) => {
            cx.report(
                Diagnostic::new(
                    Code::MissingProperty,
                    "arousal model `weighted` needs an `[arousal.weighted]` table",
                )
                .at(tables::span_of(file, &a.step))
                .help("give `face`, `rf`, `pr` and `sm` in `[arousal.weighted]`"),
            );
            None
        }
    };
    let stimuli = channels
        .iter()
        .enumerate()
        .filter(|(_, c)| c.intensity.is_some())
        .map(|(i, _)| ChannelId(i as u16))
        .collect();
    let arousal = match (form, distance) {
        (Some(form), Some(distance)) => Some(Arousal {
            form,
            combine: match a.combine {
                tables::Combine::Max => crate::model::Combine::Max,
                tables::Combine::Sum => crate::model::Combine::Sum,
                tables::Combine::Mean => crate::model::Combine::Mean,
            },
            step,
            weight,
            epsilon,
            distance,
            zones,
            stimuli,
        }),
        _ => None,
    };
    (arousal, zone_names, true)
}

fn zones(cx: &mut Cx<'_>, file: FileId, a: &ArousalTable) -> Option<(Vec<Zone>, Names)> {
    let mut names = Names::default();
    let mut out: Vec<Zone> = Vec::new();
    let count = a.zones.len();
    if count == 0 || count > 16 {
        cx.report(
            Diagnostic::new(
                Code::Zones,
                format!("the arousal model needs between 1 and 16 zones, not {count}"),
            )
            .at(tables::span_of(file, &a.step))
            .help("declare `[[arousal.zones]]` tables, nearest first"),
        );
        return None;
    }
    for (i, z) in a.zones.iter().enumerate() {
        let zt = z.get_ref();
        let span = tables::span_of(file, &zt.name);
        let last = i + 1 == count;
        let below = match (&zt.below, last) {
            (Some(b), false) => {
                let prev = out.last().map_or(0.0, |z| z.below);
                if *b.get_ref() <= prev {
                    cx.report(
                        Diagnostic::new(
                            Code::Zones,
                            format!(
                                "zone `{}` ends at {} m, not beyond the zone before it ({prev} m)",
                                zt.name.get_ref(),
                                b.get_ref()
                            ),
                        )
                        .at(tables::span_of(file, b))
                        .help("zones go nearest first, each `below` larger than the last"),
                    );
                }
                *b.get_ref()
            }
            (None, true) => f64::INFINITY,
            (Some(b), true) => {
                cx.report(
                    Diagnostic::new(Code::Zones, format!("the last zone `{}` has an upper bound", zt.name.get_ref()))
                        .at(tables::span_of(file, b))
                        .help("the last zone reaches to infinity (and holds people whose distance is unknown): remove `below`"),
                );
                f64::INFINITY
            }
            (None, false) => {
                cx.report(
                    Diagnostic::new(
                        Code::Zones,
                        format!("zone `{}` has no upper bound `below`", zt.name.get_ref()),
                    )
                    .at(span)
                    .help("only the last zone may omit `below`"),
                );
                f64::INFINITY
            }
        };
        if !is_ident(zt.name.get_ref()) {
            cx.report(
                Diagnostic::new(
                    Code::InvalidName,
                    format!("`{}` cannot be a zone name", zt.name.get_ref()),
                )
                .at(span)
                .help("zone names are identifiers (letters, digits, `_`), used in conditions as `zone == NAME`"),
            );
        }
        names.define(cx, "zone", zt.name.get_ref(), span);
        out.push(Zone {
            name: zt.name.get_ref().clone(),
            below,
            stimulus_weight: fraction(cx, file, &zt.stimulus_weight, "stimulus weight"),
            zone_weight: fraction(cx, file, &zt.zone_weight, "zone weight"),
            zone_intensity: fraction(cx, file, &zt.zone_intensity, "zone intensity"),
        });
    }
    Some((out, names))
}

/// The channels as far as they resolved, for tables that name one.
struct Known<'a> {
    channels: &'a [Channel],
    names: &'a Names,
    broken: &'a Broken,
}

fn typed_channel(
    cx: &mut Cx<'_>,
    file: FileId,
    name: &Spanned<String>,
    known: &Known<'_>,
    ok: impl Fn(&ChannelKind) -> bool,
    wanted: &str,
) -> Option<ChannelId> {
    let Known {
        channels,
        names,
        broken,
    } = *known;
    let span = tables::span_of(file, name);
    match names.get(name.get_ref()) {
        Some(i) => {
            let kind = channels.get(i).map(|c| &c.kind);
            if kind.is_some_and(ok) {
                Some(ChannelId(i as u16))
            } else {
                cx.report(
                    Diagnostic::new(
                        Code::TypeMismatch,
                        format!("channel `{}` is not {wanted}", name.get_ref()),
                    )
                    .at(span)
                    .label(format!("is {}", kind.map_or("?", ChannelKind::type_name)))
                    .help(format!("name {wanted} declared in `emotions/percepts.toml`")),
                );
                None
            }
        }
        None if broken.entry("channels", name.get_ref()) => None,
        None => {
            cx.report(
                Diagnostic::new(Code::UnknownName, format!("unknown channel `{}`", name.get_ref()))
                    .at(span)
                    .label("not a declared channel")
                    .did_you_mean(span, name.get_ref(), names.iter()),
            );
            None
        }
    }
}

/// A value that must be in [0, 1]; reported and clamped otherwise.
fn fraction(cx: &mut Cx<'_>, file: FileId, v: &Spanned<f64>, what: &str) -> f64 {
    let x = *v.get_ref();
    if !(0.0..=1.0).contains(&x) {
        cx.report(
            Diagnostic::new(Code::Intensity, format!("{what} {x} is outside [0, 1]"))
                .at(tables::span_of(file, v))
                .label("not in [0, 1]")
                .help("weights and intensities are fractions between 0 and 1"),
        );
    }
    x.clamp(0.0, 1.0)
}

/// A value that must be finite and >= 0; reported and replaced by 0 otherwise.
fn non_negative(cx: &mut Cx<'_>, file: FileId, v: &Spanned<f64>, what: &str) -> f64 {
    let x = *v.get_ref();
    if x.is_finite() && x >= 0.0 {
        return x;
    }
    cx.report(
        Diagnostic::new(Code::OutOfRange, format!("{what} {x} is negative or not finite"))
            .at(tables::span_of(file, v))
            .label("must be >= 0"),
    );
    0.0
}
