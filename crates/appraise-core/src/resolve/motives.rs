//! Motive properties: one of each, the right ones, in range.

use super::Cx;
use super::conditions::{Compiler, Scope};
use super::emotions::Tables;
use super::hierarchy::Order;
use super::names::Names;
use crate::diag::{Code, Diagnostic, suggest};
use crate::model::{Change, ChannelId, ChannelKind, Cond, Motive, MotiveKind, Program};
use crate::source::Span;
use crate::syntax::ast::{Expr, MotiveDecl, Property, Value};

pub(super) use crate::vocab::PROPERTY_KEYS as KEYS;

/// Resolve every motive in priority order; returns the motives, the shared
/// condition program and the number of hold timers, if all of them resolved
/// and the hierarchy placed them. Motives outside the order are checked too,
/// on a scratch program, so that their problems are reported at once.
pub(super) fn resolve(cx: &mut Cx<'_>, tables: &Tables, order: &Order<'_>) -> Option<(Vec<Motive>, Program, usize)> {
    let mut program = Program::default();
    let mut compiler = Compiler {
        ops: Vec::new(),
        holds: 0,
    };
    let mut out = Vec::new();
    let mut ok = order.placed;
    for (i, decl) in order.motives.iter().enumerate() {
        let group = order.group_of.get(i).copied().flatten();
        let first_hold = compiler.holds as u16;
        match motive(cx, tables, order, decl, &mut compiler, &mut program) {
            Some(mut m) => {
                m.group = group;
                m.holds = first_hold..compiler.holds as u16;
                m.tabled = m.tabulate(&program);
                out.push(m);
            }
            None => ok = false,
        }
    }
    let (mut scratch, mut scratch_program) = (
        Compiler {
            ops: Vec::new(),
            holds: 0,
        },
        Program::default(),
    );
    for decl in &order.unplaced {
        let _ = motive(cx, tables, order, decl, &mut scratch, &mut scratch_program);
        ok = false;
    }
    ok.then_some((out, program, compiler.holds))
}

/// A motive's properties by key, duplicates reported.
struct Props<'a> {
    by_key: Vec<(&'a str, &'a Property)>,
    /// Keys that unknown properties look like misspellings of: their
    /// absence is a consequence, already reported.
    meant: Vec<&'static str>,
}

impl<'a> Props<'a> {
    fn get(&self, key: &str) -> Option<&'a Property> {
        self.by_key.iter().find(|(k, _)| *k == key).map(|(_, p)| *p)
    }
    fn number(&self, key: &str) -> Option<(f64, Span)> {
        self.get(key).and_then(|p| match &p.value {
            Value::Number(n, s) | Value::Rate(n, s) | Value::Set(n, s) => Some((*n, *s)),
            _ => None,
        })
    }
    fn condition(&self, key: &str) -> Option<&'a Expr> {
        self.get(key).and_then(|p| match &p.value {
            Value::Condition(e) => Some(e),
            _ => None,
        })
    }
}

fn props<'a>(cx: &mut Cx<'_>, decl: &'a MotiveDecl) -> Props<'a> {
    let mut seen = Names::default();
    let mut by_key = Vec::new();
    let mut meant = Vec::new();
    for p in &decl.properties {
        let key = p.key.name.as_str();
        if matches!(p.value, Value::Unknown) || !KEYS.contains(&key) {
            meant.extend(suggest::closest(key, KEYS));
            cx.report(
                Diagnostic::new(
                    Code::UnknownProperty,
                    format!("unknown property `{key}` in motive `{}`", decl.name.name),
                )
                .at(p.key.span)
                .label("not a motive property")
                .did_you_mean(p.key.span, key, KEYS)
                .or_help(format!("motive properties are {}", KEYS.join(", "))),
            );
            continue;
        }
        if seen.define(cx, "property", key, p.key.span).is_some() {
            by_key.push((key, p));
        }
    }
    Props { by_key, meant }
}

fn motive(
    cx: &mut Cx<'_>,
    tables: &Tables,
    order: &Order<'_>,
    decl: &MotiveDecl,
    compiler: &mut Compiler,
    program: &mut Program,
) -> Option<Motive> {
    let props = props(cx, decl);
    let name = &decl.name.name;
    // A body with a syntax error lost properties: do not report them missing.
    let body_broken = order.broken.entry("motive", name);
    let mut ok = !body_broken;
    let kind = match props.get("type").map(|p| &p.value) {
        Some(Value::Type(t)) if t.name == "event" => MotiveKind::Event,
        Some(Value::Type(t)) if t.name == "time" => MotiveKind::Time,
        Some(Value::Type(t)) => {
            cx.report(
                Diagnostic::new(Code::UnknownName, format!("unknown motive type `{}`", t.name))
                    .at(t.span)
                    .did_you_mean(t.span, &t.name, ["event", "time"])
                    .or_help("the types are `event` and `time`"),
            );
            ok = false;
            MotiveKind::Event
        }
        _ => MotiveKind::Event,
    };
    let mut cond = |cx: &mut Cx<'_>, key: &str, required: bool, own_state: bool| -> Option<Option<Cond>> {
        let scope = Scope {
            tables,
            order,
            own_state,
        };
        match props.condition(key) {
            Some(e) => compiler.condition(cx, &scope, e).map(|ops| Some(program.push(&ops))),
            None if required && (body_broken || props.meant.contains(&key)) => None,
            None if required => {
                cx.report(
                    Diagnostic::new(
                        Code::MissingProperty,
                        format!("motive `{name}` has no `{key}` condition"),
                    )
                    .at(decl.name.span)
                    .help(format!("add a line `{key} CONDITION` to the motive")),
                );
                None
            }
            None => Some(None),
        }
    };
    let triggering = cond(cx, "triggering", true, false);
    let satisfying = cond(cx, "satisfying", true, false);
    let dissatisfying = cond(cx, "dissatisfying", false, false);
    let release = cond(cx, "release", false, true);
    let initial = in_unit(cx, &props, "initial", 0.0);
    let max = in_unit(cx, &props, "max", f64::INFINITY);
    let min = in_unit(cx, &props, "min", f64::NEG_INFINITY);
    if let (Some((lo, lo_span)), Some((hi, _))) = (props.number("min"), props.number("max")) {
        if lo >= hi {
            cx.report(
                Diagnostic::new(
                    Code::ThresholdOrder,
                    format!("motive `{name}` has min {lo} >= max {hi}"),
                )
                .at(lo_span)
                .label("not below `max`")
                .help("the motive is active only while min < S < max, so min must be below max"),
            );
            ok = false;
        }
    }
    let on_satisfy = change(cx, &props, kind, "pos_step", "pos_rate", "on_satisfy", 1.0);
    let on_dissatisfy = change(cx, &props, kind, "neg_step", "neg_rate", "on_dissatisfy", -1.0);
    let once_per = match props.get("once").map(|p| &p.value) {
        Some(Value::OncePer(id)) => once_channel(cx, tables, id),
        _ => Some(None),
    };
    if !ok {
        return None;
    }
    Some(Motive {
        name: name.clone(),
        kind,
        triggering: triggering??,
        satisfying: satisfying??,
        dissatisfying: dissatisfying?,
        release: release?,
        initial: initial?,
        max: max?,
        min: min?,
        on_satisfy: on_satisfy?,
        on_dissatisfy: on_dissatisfy?,
        once_per: once_per?,
        group: None,
        holds: 0..0,
        tabled: None,
    })
}

/// A threshold or initial value: in [-1, 1], or the default.
fn in_unit(cx: &mut Cx<'_>, props: &Props<'_>, key: &str, default: f64) -> Option<f64> {
    let Some((x, span)) = props.number(key) else {
        return Some(default);
    };
    if (-1.0..=1.0).contains(&x) {
        return Some(x);
    }
    cx.report(
        Diagnostic::new(Code::OutOfRange, format!("`{key}` {x} is outside [-1, 1]"))
            .at(span)
            .label("not in [-1, 1]")
            .help("satisfaction and its thresholds live in [-1, 1]"),
    );
    None
}

/// The change applied when satisfying (`sign` 1) or dissatisfying (-1):
/// exactly one of a step, a rate or a `set`.
fn change(
    cx: &mut Cx<'_>,
    props: &Props<'_>,
    kind: MotiveKind,
    step: &str,
    rate: &str,
    set: &str,
    sign: f64,
) -> Option<Change> {
    let given: Vec<(&str, f64, Span)> = [step, rate, set]
        .iter()
        .filter_map(|k| props.number(k).map(|(x, s)| (*k, x, s)))
        .collect();
    if let [(a, _, _), (b, _, span), ..] = given.as_slice() {
        cx.report(
            Diagnostic::new(Code::Conflict, format!("`{b}` conflicts with `{a}`"))
                .at(*span)
                .help(format!("give one of `{step}`, `{rate}` or `{set} set X`")),
        );
        return None;
    }
    let Some(&(key, x, span)) = given.first() else {
        return Some(Change::Step(0.0));
    };
    if kind == MotiveKind::Time && key == step {
        cx.report(
            Diagnostic::new(Code::Conflict, format!("a `time` motive cannot use `{step}`"))
                .at(span)
                .help(format!(
                    "time motives change with elapsed time: write `{rate} {x}/s` (per second, not per tick)"
                )),
        );
        return None;
    }
    if key == set {
        if !(-1.0..=1.0).contains(&x) {
            cx.report(
                Diagnostic::new(Code::OutOfRange, format!("`{set} set {x}` is outside [-1, 1]"))
                    .at(span)
                    .label("not in [-1, 1]"),
            );
            return None;
        }
        return Some(Change::Set(x));
    }
    if x * sign < 0.0 {
        let d = Diagnostic::new(Code::StepSign, format!("`{key}` {x} moves S the other way"))
            .at(span)
            .label(if sign > 0.0 { "negative" } else { "positive" })
            .help({
                let per = if key == rate { "/s" } else { "" };
                if sign > 0.0 {
                    format!(
                        "`{key}` raises S while the satisfying event holds; write `{key} {}{per}`",
                        x.abs()
                    )
                } else {
                    format!(
                        "`{key}` lowers S; write a negative number, `{key} -{}{per}`, as in Table I",
                        x.abs()
                    )
                }
            });
        cx.report(d);
    }
    if x.abs() > 2.0 {
        cx.report(
            Diagnostic::new(
                Code::OutOfRange,
                format!("`{key}` {x} is larger than the whole range of S"),
            )
            .at(span)
            .label("|step| > 2"),
        );
        return None;
    }
    Some(if key == rate { Change::Rate(x) } else { Change::Step(x) })
}

fn once_channel(cx: &mut Cx<'_>, tables: &Tables, id: &crate::syntax::ast::Ident) -> Option<Option<ChannelId>> {
    match tables.channel_names.get(&id.name) {
        Some(i) if tables.channels.get(i).is_some_and(|c| c.kind == ChannelKind::Id) => Some(Some(ChannelId(i as u16))),
        Some(_) => {
            cx.report(
                Diagnostic::new(
                    Code::TypeMismatch,
                    format!("`once per` needs an id channel, and `{}` is not one", id.name),
                )
                .at(id.span)
                .help("declare the partner channel with `type = \"id\"`"),
            );
            None
        }
        None => {
            if !tables.broken.entry("channels", &id.name) {
                cx.report(
                    Diagnostic::new(Code::UnknownName, format!("unknown channel `{}`", id.name))
                        .at(id.span)
                        .label("not a declared channel")
                        .did_you_mean(id.span, &id.name, tables.channel_names.iter()),
                );
            }
            None
        }
    }
}
