//! Resolving a scenario file against a model: channels, symbols, motives
//! and emotions by name, with positioned diagnostics; the timeline becomes
//! frames.

use std::path::{Path, PathBuf};

use super::expect::{ActionCheck, Check, Expect};
use super::table::{ActionTable, ExpectTable, OneOrMany, ScenarioFile, SegmentTable};
use crate::diag::{Code, Diagnostic, suggest};
use crate::engine::{Frame, Slot};
use crate::input::frames::fnv1a;
use crate::model::{ChannelKind, EmotionId, Model, MotiveId};
use crate::source::{FileId, SourceFile, SourceMap, Span};
use crate::tables::{self, Spanned};

/// Largest number of frames a timeline may generate (almost three hours at
/// 10 Hz; longer sessions belong in a recording).
pub const MAX_FRAMES: usize = 100_000;

/// Largest recording a scenario may replay, in bytes.
pub const MAX_RECORDING_BYTES: u64 = 64 << 20;

/// A resolved scenario, ready to run.
#[derive(Debug)]
pub struct Scenario {
    /// Name (the file stem).
    pub name: String,
    /// What the scenario shows.
    pub description: Option<String>,
    /// The file.
    pub path: PathBuf,
    /// Its id in the source map, for diagnostics.
    pub file: FileId,
    /// What to feed the engine.
    pub input: Input,
    /// Behaviour seed.
    pub seed: u64,
    /// Frame rate for recordings without `t`.
    pub rate: f64,
    /// What must hold.
    pub expects: Vec<Expect>,
}

/// The frames of a scenario.
#[derive(Debug)]
pub enum Input {
    /// Generated from segments.
    Timeline(Vec<Frame>),
    /// JSON Lines of a recording.
    Recording(String),
}

/// Read and resolve a scenario file. Diagnostics point into `sources`,
/// where the file is added.
pub fn load(path: &Path, model: &Model, sources: &mut SourceMap) -> Result<Scenario, Vec<Diagnostic>> {
    let text = match crate::source::read_text(path) {
        Ok(t) => t,
        Err(e) => {
            return Err(vec![Diagnostic::new(
                Code::Io,
                format!("cannot read scenario `{}`: {e}", path.display()),
            )]);
        }
    };
    load_text(path, text, model, sources)
}

/// Resolve a scenario given as text; `path` names it and anchors a
/// `recording`.
pub fn load_text(
    path: &Path,
    text: String,
    model: &Model,
    sources: &mut SourceMap,
) -> Result<Scenario, Vec<Diagnostic>> {
    let file = sources.add(SourceFile::new(path.display().to_string(), text));
    let text = sources.get(file).map_or("", |f| f.text.as_str());
    let (parsed, diags, _) = tables::read::<ScenarioFile>(file, text);
    let mut cx = Cx { file, model, diags };
    let Some(parsed) = parsed else {
        return Err(cx.diags);
    };
    let rate = parsed.rate.as_ref().map_or(10.0, |r| cx.positive(r, "rate"));
    let seed = parsed.seed.as_ref().map_or(0, |s| {
        u64::try_from(*s.get_ref()).unwrap_or_else(|_| {
            cx.diags
                .push(Diagnostic::new(Code::Scenario, "the seed must be a non-negative integer").at(cx.span(s)));
            0
        })
    });
    let input = match (&parsed.recording, parsed.segment.is_empty()) {
        (Some(rec), true) => cx.recording(path, rec),
        (Some(rec), false) => {
            cx.diags.push(
                Diagnostic::new(
                    Code::Scenario,
                    "a scenario has either a `recording` or segments, not both",
                )
                .at(cx.span(rec)),
            );
            None
        }
        (None, _) => Some(Input::Timeline(cx.timeline(&parsed.segment, rate))),
    };
    let expects: Vec<Expect> = parsed.expect.iter().filter_map(|e| cx.expect(e)).collect();
    if !cx.diags.is_empty() {
        crate::diag::sort(&mut cx.diags);
        return Err(cx.diags);
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(Scenario {
        name,
        description: parsed.description.clone(),
        path: path.to_path_buf(),
        file,
        input: input.unwrap_or(Input::Timeline(Vec::new())),
        seed,
        rate,
        expects,
    })
}

struct Cx<'m> {
    file: FileId,
    model: &'m Model,
    diags: Vec<Diagnostic>,
}

/// What a segment sets a channel to.
#[derive(Clone)]
enum Spec {
    Absent,
    Const(Slot),
    Ramp(f64, f64),
    Cycle(Vec<Slot>),
}

impl Cx<'_> {
    fn span<T>(&self, v: &Spanned<T>) -> Span {
        tables::span_of(self.file, v)
    }

    fn positive(&mut self, v: &Spanned<f64>, what: &str) -> f64 {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 && x <= 10_000.0 {
            return x;
        }
        self.diags.push(
            Diagnostic::new(
                Code::Scenario,
                format!("{what} {x} is not a positive number (at most 10000)"),
            )
            .at(self.span(v)),
        );
        10.0
    }

    fn recording(&mut self, scenario: &Path, rec: &Spanned<String>) -> Option<Input> {
        let path = scenario.parent().unwrap_or(Path::new(".")).join(rec.get_ref());
        if let Ok(m) = std::fs::metadata(&path) {
            if m.len() > MAX_RECORDING_BYTES {
                self.diags.push(
                    Diagnostic::new(
                        Code::Limit,
                        format!(
                            "recording `{}` is larger than {MAX_RECORDING_BYTES} bytes",
                            path.display()
                        ),
                    )
                    .at(self.span(rec))
                    .help("replay long sessions with `appraise run`, which streams them"),
                );
                return None;
            }
        }
        match std::fs::read_to_string(&path) {
            Ok(text) => Some(Input::Recording(text)),
            Err(e) => {
                self.diags.push(
                    Diagnostic::new(
                        Code::Scenario,
                        format!("cannot read recording `{}`: {e}", path.display()),
                    )
                    .at(self.span(rec))
                    .help("the path is relative to the scenario file"),
                );
                None
            }
        }
    }

    fn timeline(&mut self, segments: &[Spanned<SegmentTable>], rate: f64) -> Vec<Frame> {
        let mut specs = vec![Spec::Absent; self.model.channels.len()];
        let mut frames = Vec::new();
        let mut t0 = 0.0;
        for seg in segments {
            let s = seg.get_ref();
            let duration = *s.duration.get_ref();
            if !(duration.is_finite() && duration >= 0.0) {
                self.diags.push(
                    Diagnostic::new(
                        Code::Scenario,
                        format!("duration {duration} is not a number of seconds >= 0"),
                    )
                    .at(self.span(&s.duration)),
                );
                continue;
            }
            let rate = s.rate.as_ref().map_or(rate, |r| self.positive(r, "rate"));
            if s.clear {
                specs.iter_mut().for_each(|x| *x = Spec::Absent);
            }
            for name in &s.unset {
                if let Some(c) = self.channel(name) {
                    if let Some(x) = specs.get_mut(c) {
                        *x = Spec::Absent;
                    }
                }
            }
            for (name, value) in s.set.iter().flatten() {
                if let Some(c) = self.channel(name) {
                    if let Some(spec) = self.value(c, value) {
                        if let Some(x) = specs.get_mut(c) {
                            *x = spec;
                        }
                    }
                }
            }
            for (name, values) in s.cycle.iter().flatten() {
                let Some(c) = self.channel(name) else {
                    continue;
                };
                let span = self.span(values);
                let slots: Option<Vec<Slot>> = values
                    .get_ref()
                    .iter()
                    .map(
                        |v| match self.value(c, &Spanned::new(span.start as usize..span.end as usize, v.clone())) {
                            Some(Spec::Const(slot)) => Some(slot),
                            _ => None,
                        },
                    )
                    .collect();
                match slots {
                    Some(list) if !list.is_empty() => {
                        if let Some(x) = specs.get_mut(c) {
                            *x = Spec::Cycle(list);
                        }
                    }
                    Some(_) => self
                        .diags
                        .push(Diagnostic::new(Code::Scenario, "a `cycle` needs at least one value").at(span)),
                    None => {}
                }
            }
            // Compared as floats: a huge duration must not wrap a count.
            let want = (duration * rate).round();
            if want > MAX_FRAMES.saturating_sub(frames.len()) as f64 {
                self.diags.push(
                    Diagnostic::new(Code::Limit, format!("the timeline has more than {MAX_FRAMES} frames"))
                        .at(self.span(&s.duration)),
                );
                return frames;
            }
            let n = want as usize;
            for i in 0..n {
                let f = i as f64 / n as f64;
                let slots = specs
                    .iter()
                    .map(|spec| match spec {
                        Spec::Absent => Slot::Absent,
                        Spec::Const(v) => *v,
                        Spec::Ramp(a, b) => Slot::Number(a + (b - a) * f),
                        Spec::Cycle(list) => list.get(frames.len() % list.len().max(1)).copied().unwrap_or_default(),
                    })
                    .collect();
                frames.push(Frame {
                    t: t0 + i as f64 / rate,
                    slots,
                });
            }
            for spec in &mut specs {
                if let Spec::Ramp(_, b) = spec {
                    *spec = Spec::Const(Slot::Number(*b));
                }
            }
            t0 += duration;
        }
        frames
    }

    fn channel(&mut self, name: &Spanned<String>) -> Option<usize> {
        let found = self.model.channel_by_name(name.get_ref()).map(|c| c.index());
        if found.is_none() {
            self.diags.push(
                Diagnostic::new(Code::UnknownName, format!("unknown channel `{}`", name.get_ref()))
                    .at(self.span(name))
                    .label("not a channel of the profile")
                    .maybe_help(suggest::did_you_mean(
                        name.get_ref(),
                        self.model.channels.iter().map(|c| c.name.as_str()),
                    )),
            );
        }
        found
    }

    fn value(&mut self, c: usize, v: &Spanned<toml::Value>) -> Option<Spec> {
        let ch = self.model.channels.get(c)?;
        let span = self.span(v);
        let number = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
        let spec = match (&ch.kind, v.get_ref()) {
            (ChannelKind::Bool, toml::Value::Boolean(b)) => Some(Spec::Const(Slot::Bool(*b))),
            (ChannelKind::Number { min, max, .. }, value) => {
                let (a, b) = match value {
                    toml::Value::Array(xs) if xs.len() == 2 => {
                        (xs.first().and_then(number), xs.get(1).and_then(number))
                    }
                    other => (number(other), number(other)),
                };
                match (a, b) {
                    (Some(a), Some(b)) if [a, b].iter().all(|x| x.is_finite() && x >= min && x <= max) => {
                        Some(if matches!(value, toml::Value::Array(_)) {
                            Spec::Ramp(a, b)
                        } else {
                            Spec::Const(Slot::Number(a))
                        })
                    }
                    (Some(_), Some(_)) => {
                        self.diags.push(
                            Diagnostic::new(Code::OutOfRange, format!("`{}` is outside [{min}, {max}]", ch.name))
                                .at(span),
                        );
                        return None;
                    }
                    _ => None,
                }
            }
            (ChannelKind::Symbol(values), toml::Value::String(s)) => match values.iter().position(|x| x == s) {
                Some(i) => Some(Spec::Const(Slot::Symbol(i as u8))),
                None => {
                    self.diags.push(
                        Diagnostic::new(
                            Code::UnknownName,
                            format!("unknown symbol `{s}` for channel `{}`", ch.name),
                        )
                        .at(span)
                        .maybe_help(
                            suggest::did_you_mean(s, values.iter().map(String::as_str))
                                .or_else(|| Some(format!("`{}` takes {}", ch.name, values.join(", ")))),
                        ),
                    );
                    return None;
                }
            },
            (ChannelKind::Id, toml::Value::String(s)) => Some(Spec::Const(Slot::Id(fnv1a(s.as_bytes())))),
            _ => None,
        };
        if spec.is_none() {
            let want = match ch.kind {
                ChannelKind::Bool => "true or false",
                ChannelKind::Number { .. } => "a number or `[from, to]`",
                ChannelKind::Symbol(_) => "one of its symbols as a string",
                ChannelKind::Id => "an id string",
            };
            self.diags.push(
                Diagnostic::new(Code::TypeMismatch, format!("channel `{}` takes {want}", ch.name))
                    .at(span)
                    .label("wrong type"),
            );
        }
        spec
    }

    fn motive(&mut self, name: &Spanned<String>) -> Option<Option<MotiveId>> {
        if name.get_ref() == "none" {
            return Some(None);
        }
        let found = self.model.motive_by_name(name.get_ref());
        if found.is_none() {
            self.diags.push(
                Diagnostic::new(Code::UnknownName, format!("unknown motive `{}`", name.get_ref()))
                    .at(self.span(name))
                    .maybe_help(suggest::did_you_mean(
                        name.get_ref(),
                        self.model.motives.iter().map(|m| m.name.as_str()),
                    )),
            );
            return None;
        }
        Some(found)
    }

    fn emotion(&mut self, name: &str, span: Span) -> Option<EmotionId> {
        let found = self.model.space.id(name);
        if found.is_none() {
            self.diags.push(
                Diagnostic::new(Code::UnknownName, format!("unknown emotion `{name}`"))
                    .at(span)
                    .maybe_help(suggest::did_you_mean(name, self.model.space.names())),
            );
        }
        found
    }

    fn expect(&mut self, e: &Spanned<ExpectTable>) -> Option<Expect> {
        let span = self.span(e);
        let t = e.get_ref();
        let window = match (&t.at, &t.from, &t.to) {
            (Some(at), None, None) => (*at.get_ref(), None),
            (None, Some(a), Some(b)) if a.get_ref() <= b.get_ref() => (*a.get_ref(), Some(*b.get_ref())),
            _ => {
                self.diags.push(
                    Diagnostic::new(
                        Code::Scenario,
                        "an expectation needs `at`, or `from` and `to` with from <= to",
                    )
                    .at(span)
                    .help("e.g. `at = 3.0` or `from = 2.0` and `to = 5.0` (seconds)"),
                );
                return None;
            }
        };
        let mut checks = Vec::new();
        if let Some(w) = &t.winner {
            checks.push(Check::Winner(self.motive(w)?));
        }
        if let Some(em) = &t.emotion {
            let s = self.span(em);
            let names: Vec<&str> = match em.get_ref() {
                OneOrMany::One(n) => vec![n.as_str()],
                OneOrMany::Many(ns) => ns.iter().map(String::as_str).collect(),
            };
            let ids: Option<Vec<EmotionId>> = names.iter().map(|n| self.emotion(n, s)).collect();
            checks.push(Check::Emotion(ids?));
        }
        if let Some(m) = &t.motive {
            let id = self.motive(m)?.or_else(|| {
                self.diags
                    .push(Diagnostic::new(Code::Scenario, "`motive` needs a motive name").at(self.span(m)));
                None
            })?;
            let engaged = match t.state.as_ref().map(|s| (s.get_ref().as_str(), s)) {
                None => None,
                Some(("engaged", _)) => Some(true),
                Some(("idle", _)) => Some(false),
                Some((_, s)) => {
                    self.diags
                        .push(Diagnostic::new(Code::Scenario, "`state` is `idle` or `engaged`").at(self.span(s)));
                    return None;
                }
            };
            let satisfaction = match &t.satisfaction {
                Some(r) => match r.get_ref().as_slice() {
                    [lo, hi] if lo <= hi => Some((*lo, *hi)),
                    _ => {
                        self.diags.push(
                            Diagnostic::new(Code::Scenario, "`satisfaction` is a range `[lo, hi]`").at(self.span(r)),
                        );
                        return None;
                    }
                },
                None => None,
            };
            checks.push(Check::Motive {
                id,
                engaged,
                active: t.active,
                satisfaction,
            });
        } else if t.state.is_some() || t.active.is_some() || t.satisfaction.is_some() {
            self.diags
                .push(Diagnostic::new(Code::Scenario, "`state`, `active` and `satisfaction` need a `motive`").at(span));
            return None;
        }
        if let Some(a) = &t.action {
            checks.push(Check::Action(self.action(a.get_ref())?));
        }
        if checks.is_empty() {
            self.diags.push(
                Diagnostic::new(Code::Scenario, "an expectation that checks nothing")
                    .at(span)
                    .help("give `winner`, `emotion`, `motive` (with `state`, `active` or `satisfaction`) or `action`"),
            );
            return None;
        }
        Some(Expect {
            span,
            from: window.0,
            to: window.1,
            checks,
        })
    }

    fn action(&mut self, a: &ActionTable) -> Option<ActionCheck> {
        let emotion = match &a.emotion {
            Some(e) => Some(self.emotion(e.get_ref(), self.span(e))?),
            None => None,
        };
        let motive = match &a.motive {
            Some(m) => Some(self.motive(m)?),
            None => None,
        };
        let gesture = match &a.gesture {
            Some(g) => match self
                .model
                .behaviours
                .gestures
                .iter()
                .position(|x| x.name == *g.get_ref())
            {
                Some(i) => Some(i),
                None => {
                    self.diags.push(
                        Diagnostic::new(Code::UnknownName, format!("unknown gesture `{}`", g.get_ref()))
                            .at(self.span(g))
                            .maybe_help(suggest::did_you_mean(
                                g.get_ref(),
                                self.model.behaviours.gestures.iter().map(|x| x.name.as_str()),
                            )),
                    );
                    return None;
                }
            },
            None => None,
        };
        Some(ActionCheck {
            emotion,
            motive,
            speech: a.speech.clone(),
            gesture,
        })
    }
}
