//! Resolving a scenario file against a model: channels, symbols, motives
//! and emotions by name, with positioned diagnostics; the timeline becomes
//! frames.

use std::path::{Path, PathBuf};

use super::expect::Expect;
use super::table::{ScenarioFile, SegmentTable};
use crate::diag::{Code, Diagnostic};
use crate::engine::{Frame, Slot};
use crate::input::admit::{Raw, admit};
use crate::model::{ChannelKind, Model};
use crate::source::{FileId, SourceFile, SourceMap, Span};
use crate::tables::{self, Spanned};

/// Largest number of frames a timeline may generate (almost three hours at
/// 10 Hz; longer sessions belong in a recording).
pub(super) const MAX_FRAMES: usize = 100_000;

/// Largest recording a scenario may replay, in bytes.
pub(super) const MAX_RECORDING_BYTES: u64 = 64 << 20;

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
    /// The recording's path (relative to the working directory), for a
    /// scenario that replays one.
    pub recording: Option<PathBuf>,
    /// Behaviour seed.
    pub seed: u64,
    /// Frame rate for recordings without `t`.
    pub rate: f64,
    /// What must hold.
    pub expects: Vec<Expect>,
}

impl Scenario {
    /// The session it runs in: its rate (checked when it was read) and seed.
    pub fn config(&self) -> crate::config::SessionConfig {
        crate::config::SessionConfig {
            rate: crate::config::Rate::new(self.rate).unwrap_or_default(),
            seed: self.seed,
            ..Default::default()
        }
    }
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
    let text = match crate::files::read_text(path, crate::files::MAX_FILE_BYTES as u64) {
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
        (None, true) if cx.diags.is_empty() => {
            cx.diags.push(
                Diagnostic::new(Code::Scenario, "the scenario has nothing to run: no `[[segment]]` and no `recording`")
                    .at(Span::new(file, 0, 0))
                    .help("a scenario is a timeline of `[[segment]]`s (each a `duration` and the percepts), or a `recording = \"frames.jsonl\"` to replay"),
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
        recording: parsed.recording.as_ref().map(|r| recording_path(path, r.get_ref())),
        seed,
        rate,
        expects,
    })
}

/// Where a scenario's `recording` is: relative to the scenario file.
pub fn recording_path(scenario: &Path, recording: &str) -> PathBuf {
    scenario.parent().unwrap_or(Path::new(".")).join(recording)
}

/// Where a scenario's text names its recording: the byte range of the
/// quoted value, and the value (none for a timeline, or a file that does
/// not parse).
pub fn recording_at(text: &str) -> Option<(std::ops::Range<usize>, String)> {
    let parsed: ScenarioFile = toml::from_str(text).ok()?;
    let rec = parsed.recording?;
    Some((rec.span(), rec.into_inner()))
}

/// What resolving one scenario file needs.
pub(super) struct Cx<'m> {
    pub(super) file: FileId,
    pub(super) model: &'m Model,
    pub(super) diags: Vec<Diagnostic>,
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
    pub(super) fn span<T>(&self, v: &Spanned<T>) -> Span {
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
        let path = recording_path(scenario, rec.get_ref());
        match crate::files::read_text(&path, MAX_RECORDING_BYTES) {
            Ok(text) => Some(Input::Recording(text)),
            Err(crate::files::ReadError::TooLarge(..)) => {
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
                None
            }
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
        let mut specs = vec![Spec::Absent; self.model.channels().len()];
        let mut frames = Vec::new();
        let mut t0 = 0.0;
        for seg in segments {
            let s = seg.get_ref();
            // A bad or missing duration still lets the segment's percepts be
            // checked (as a segment of no frames).
            let duration_span = s.duration.as_ref().map_or(self.span(seg), |d| self.span(d));
            let duration = match &s.duration {
                Some(d) if d.get_ref().is_finite() && *d.get_ref() >= 0.0 => *d.get_ref(),
                Some(d) => {
                    self.diags.push(
                        Diagnostic::new(
                            Code::Scenario,
                            format!("duration {} is not a number of seconds >= 0", d.get_ref()),
                        )
                        .at(duration_span),
                    );
                    0.0
                }
                None => {
                    self.diags.push(
                        Diagnostic::new(Code::Scenario, "a segment needs a `duration`")
                            .at(duration_span)
                            .help("add `duration = SECONDS` to the segment"),
                    );
                    0.0
                }
            };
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
                        .at(duration_span),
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
                    .did_you_mean(
                        self.span(name),
                        name.get_ref(),
                        self.model.channels().iter().map(|c| c.name.as_str()),
                    ),
            );
        }
        found
    }

    fn value(&mut self, c: usize, v: &Spanned<toml::Value>) -> Option<Spec> {
        let ch = self.model.channels().get(c)?;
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
                    // The check a frame's value meets (`input::admit`).
                    (Some(a), Some(b)) if [a, b].iter().all(|x| admit(&ch.kind, Raw::Number(*x)).is_ok()) => {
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
            (ChannelKind::Symbol(values), toml::Value::String(s)) => match admit(&ch.kind, Raw::Str(s)) {
                Ok(slot) => Some(Spec::Const(slot)),
                Err(_) => {
                    self.diags.push(
                        Diagnostic::new(
                            Code::UnknownName,
                            format!("unknown symbol `{s}` for channel `{}`", ch.name),
                        )
                        .at(span)
                        .did_you_mean(span, s, values.iter().map(String::as_str))
                        .or_help(format!("`{}` takes {}", ch.name, values.join(", "))),
                    );
                    return None;
                }
            },
            (ChannelKind::Id, toml::Value::String(s)) => Some(Spec::Const(Slot::id(s))),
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
}
