//! Percept channels (`[channels.NAME]`): names, types, units, symbols and
//! their intensities.

use super::names::{Names, is_ident};
use super::{Cx, Parsed};
use crate::diag::{Code, Diagnostic};
use crate::model::{Channel, ChannelKind};
use crate::source::{FileId, Span};
use crate::syntax::ast::Unit;
use crate::tables::{self, ChannelTable, ChannelType, EmotionsFile};

/// Largest number of symbols a channel may declare (they form a 64-bit set).
pub(super) const MAX_SYMBOLS: usize = 64;
/// Largest number of channels.
pub(super) const MAX_CHANNELS: usize = 1024;

/// Resolve the channels of every emotions file, in the order they are written.
pub(super) fn resolve(cx: &mut Cx<'_>, parsed: &Parsed<EmotionsFile>) -> (Vec<Channel>, Names) {
    let mut names = Names::default();
    let mut out = Vec::new();
    for (file, f) in &parsed.files {
        for (name, table) in f.channels.iter().flatten() {
            let span = tables::span_of(*file, name);
            if !is_ident(name.get_ref()) || crate::vocab::is_reserved(name.get_ref()) {
                cx.report(
                    Diagnostic::new(Code::InvalidName, format!("`{}` cannot be a channel name", name.get_ref()))
                        .at(span)
                        .help("channel names are identifiers (letters, digits, `_`) other than `zone`, `t`, `satisfied`, `abandoned`, the operators and the property keys"),
                );
                continue;
            }
            if out.len() >= MAX_CHANNELS {
                cx.report(Diagnostic::new(Code::Limit, format!("more than {MAX_CHANNELS} channels")).at(span));
                break;
            }
            if names.define(cx, "channel", name.get_ref(), span).is_some() {
                out.push(channel(cx, *file, name.get_ref(), table.get_ref()));
            }
        }
    }
    (out, names)
}

fn channel(cx: &mut Cx<'_>, file: FileId, name: &str, t: &ChannelTable) -> Channel {
    let kind_span = tables::span_of(file, &t.kind);
    let misplaced = |cx: &mut Cx<'_>, what: &str, span: Span, kinds: &str| {
        cx.report(
            Diagnostic::new(
                Code::Channel,
                format!(
                    "`{what}` does not apply to {} channel `{name}`",
                    kind_name(*t.kind.get_ref())
                ),
            )
            .at(span)
            .help(format!("`{what}` is only for {kinds} channels")),
        );
    };
    if *t.kind.get_ref() != ChannelType::Number {
        for (key, v) in [
            ("unit", t.unit.as_ref().map(|v| tables::span_of(file, v))),
            ("min", t.min.as_ref().map(|v| tables::span_of(file, v))),
            ("max", t.max.as_ref().map(|v| tables::span_of(file, v))),
        ] {
            if let Some(span) = v {
                misplaced(cx, key, span, "number");
            }
        }
    }
    if *t.kind.get_ref() != ChannelType::Symbol {
        for (key, v) in [
            ("values", t.values.as_ref().map(|_| kind_span)),
            ("intensity", t.intensity.as_ref().map(|_| kind_span)),
        ] {
            if let Some(span) = v {
                misplaced(cx, key, span, "symbol");
            }
        }
    }
    let kind = match t.kind.get_ref() {
        ChannelType::Bool => ChannelKind::Bool,
        ChannelType::Id => ChannelKind::Id,
        ChannelType::Number => number_kind(cx, file, name, t),
        ChannelType::Symbol => ChannelKind::Symbol(symbols(cx, file, name, t, kind_span)),
    };
    let intensity = match (&kind, &t.intensity) {
        (ChannelKind::Symbol(values), Some(table)) => Some(intensities(cx, file, name, values, table, kind_span)),
        _ => None,
    };
    let hold = t.hold.as_ref().and_then(|h| hold_time(cx, file, h));
    Channel {
        name: name.to_string(),
        kind,
        intensity,
        hold,
    }
}

/// `hold = "0.5s"`: a positive duration in `s` or `ms`.
fn hold_time(cx: &mut Cx<'_>, file: FileId, h: &tables::Spanned<String>) -> Option<f64> {
    let text = h.get_ref().trim();
    let (number, scale) = match text.strip_suffix("ms") {
        Some(n) => (n, 1e-3),
        None => (text.strip_suffix('s').unwrap_or(""), 1.0),
    };
    match number.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 && x * scale <= 3600.0 => Some(x * scale),
        _ => {
            cx.report(
                Diagnostic::new(Code::UnitSyntax, format!("`hold = \"{text}\"` is not a duration"))
                    .at(tables::span_of(file, h))
                    .label("seconds or milliseconds")
                    .help("write how long a value stays perceived without an update, e.g. `hold = \"0.5s\"` or `hold = \"500ms\"` (at most an hour)"),
            );
            None
        }
    }
}

/// The type name as written in the table.
fn kind_name(t: ChannelType) -> &'static str {
    match t {
        ChannelType::Bool => "bool",
        ChannelType::Number => "number",
        ChannelType::Symbol => "symbol",
        ChannelType::Id => "id",
    }
}

fn number_kind(cx: &mut Cx<'_>, file: FileId, name: &str, t: &ChannelTable) -> ChannelKind {
    let unit = t.unit.as_ref().and_then(|u| match u.get_ref().as_str() {
        "m" => Some(Unit::Metre),
        "s" => Some(Unit::Second),
        other => {
            cx.report(
                Diagnostic::new(Code::Channel, format!("unknown unit `{other}` for channel `{name}`"))
                    .at(tables::span_of(file, u))
                    .help("units are `m` (metres) and `s` (seconds)"),
            );
            None
        }
    });
    let min = t.min.as_ref().map_or(f64::NEG_INFINITY, |v| *v.get_ref());
    let max = t.max.as_ref().map_or(f64::INFINITY, |v| *v.get_ref());
    if min >= max {
        let span = t.max.as_ref().or(t.min.as_ref()).map(|v| tables::span_of(file, v));
        let mut d = Diagnostic::new(
            Code::ThresholdOrder,
            format!("channel `{name}` has min {min} >= max {max}"),
        );
        if let Some(s) = span {
            d = d.at(s);
        }
        cx.report(d);
    }
    ChannelKind::Number { unit, min, max }
}

fn symbols(cx: &mut Cx<'_>, file: FileId, name: &str, t: &ChannelTable, kind_span: Span) -> Vec<String> {
    let Some(values) = &t.values else {
        cx.report(
            Diagnostic::new(Code::Channel, format!("symbol channel `{name}` declares no `values`"))
                .at(kind_span)
                .help("list the symbols, e.g. `values = [\"forward\", \"away\"]`"),
        );
        return Vec::new();
    };
    let mut seen = Names::default();
    let mut out = Vec::new();
    for v in values {
        let span = tables::span_of(file, v);
        if !is_ident(v.get_ref()) {
            cx.report(
                Diagnostic::new(Code::InvalidName, format!("`{}` cannot be a symbol", v.get_ref()))
                    .at(span)
                    .help("symbols are identifiers: letters, digits and `_`"),
            );
        } else if out.len() == MAX_SYMBOLS {
            cx.report(
                Diagnostic::new(
                    Code::Limit,
                    format!("channel `{name}` has more than {MAX_SYMBOLS} symbols"),
                )
                .at(span),
            );
            break;
        } else if seen.define(cx, "symbol", v.get_ref(), span).is_some() {
            out.push(v.get_ref().clone());
        }
    }
    out
}

fn intensities(
    cx: &mut Cx<'_>,
    file: FileId,
    name: &str,
    values: &[String],
    table: &tables::SpannedMap<f64>,
    kind_span: Span,
) -> Vec<f64> {
    let mut out = vec![f64::NAN; values.len()];
    for (sym, v) in table {
        let span = tables::span_of(file, sym);
        match values.iter().position(|x| x == sym.get_ref()) {
            Some(i) => {
                let x = *v.get_ref();
                if !(0.0..=1.0).contains(&x) {
                    cx.report(
                        Diagnostic::new(
                            Code::Intensity,
                            format!("intensity {x} of `{}` is outside [0, 1]", sym.get_ref()),
                        )
                        .at(tables::span_of(file, v))
                        .label("not in [0, 1]")
                        .help("intensities are fractions: 0 is no stimulus, 1 the strongest"),
                    );
                }
                if let Some(slot) = out.get_mut(i) {
                    *slot = x.clamp(0.0, 1.0);
                }
            }
            None => cx.report(
                Diagnostic::new(
                    Code::UnknownName,
                    format!("`{}` is not a symbol of channel `{name}`", sym.get_ref()),
                )
                .at(span)
                .label("not in `values`")
                .did_you_mean(span, sym.get_ref(), values.iter().map(String::as_str)),
            ),
        }
    }
    for (i, x) in out.iter_mut().enumerate() {
        if x.is_nan() {
            *x = 0.0;
            let sym = values.get(i).map_or("", String::as_str);
            cx.report(
                Diagnostic::new(
                    Code::MissingIntensity,
                    format!("symbol `{sym}` of stimulus channel `{name}` has no intensity"),
                )
                .at(kind_span)
                .help(format!(
                    "add `{sym} = 0.0` (or another value) to `[channels.{name}.intensity]`; it counts as 0"
                )),
            );
        }
    }
    out
}
