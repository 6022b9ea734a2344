//! Compiling condition expressions into postfix ops, with name resolution
//! and type checks.

use super::Cx;
use super::emotions::Tables;
use super::hierarchy::Order;
use crate::diag::{Code, Diagnostic};
use crate::model::cond::MAX_STACK;
use crate::model::{ChannelId, ChannelKind, HoldId, MotiveId, Op, ZoneId};
use crate::syntax::ast::{CmpOp, Expr, ExprKind, Ident, Operand, Quantity, Unit};

/// Largest number of hold timers in a profile (each is per-agent state).
pub(super) const MAX_HOLDS: usize = 1024;

/// What the compiler can see.
pub(super) struct Scope<'a> {
    /// Channels and zones.
    pub tables: &'a Tables,
    /// Motives.
    pub order: &'a Order<'a>,
    /// Whether `satisfied` / `abandoned` may be used (only in `release`).
    pub own_state: bool,
}

/// The compiler: appends ops and counts hold timers.
pub(super) struct Compiler {
    /// Ops of the condition being compiled.
    pub ops: Vec<Op>,
    /// Hold timers allocated so far (across conditions).
    pub holds: usize,
}

enum Lhs<'a> {
    Zone,
    Channel(ChannelId, &'a ChannelKind),
}

impl Compiler {
    /// Compile one condition; `None` if it had errors (already reported).
    pub(super) fn condition(&mut self, cx: &mut Cx<'_>, scope: &Scope<'_>, e: &Expr) -> Option<Vec<Op>> {
        self.ops.clear();
        let depth = self.expr(cx, scope, e)?;
        if depth > MAX_STACK {
            cx.report(
                Diagnostic::new(
                    Code::Limit,
                    format!("condition needs {depth} levels of evaluation, more than {MAX_STACK}"),
                )
                .at(e.span)
                .help("split the condition into simpler parts"),
            );
            return None;
        }
        Some(std::mem::take(&mut self.ops))
    }

    /// Compile; return the stack depth the expression needs.
    fn expr(&mut self, cx: &mut Cx<'_>, scope: &Scope<'_>, e: &Expr) -> Option<usize> {
        match &e.kind {
            ExprKind::And(items) => self.list(cx, scope, items, Op::And),
            ExprKind::Or(items) => self.list(cx, scope, items, Op::Or),
            ExprKind::Not(inner) => {
                let d = self.expr(cx, scope, inner)?;
                self.ops.push(Op::Not);
                Some(d)
            }
            ExprKind::Hold(inner, q) => {
                let d = self.expr(cx, scope, inner);
                let secs = duration(cx, q);
                let (d, secs) = (d?, secs?);
                if self.holds >= MAX_HOLDS {
                    cx.report(
                        Diagnostic::new(
                            Code::Limit,
                            format!("more than {MAX_HOLDS} hold times (`... for Ns`) in the profile"),
                        )
                        .at(q.span),
                    );
                    return None;
                }
                self.ops.push(Op::Hold(HoldId(self.holds as u16), secs));
                self.holds += 1;
                Some(d)
            }
            ExprKind::Name(id) => {
                self.ops.push(name(cx, scope, id)?);
                Some(1)
            }
            ExprKind::Compare(lhs, op, rhs) => {
                let lhs = resolve_lhs(cx, scope, lhs)?;
                compare(cx, scope, &mut self.ops, lhs, *op, rhs, e)?;
                Some(2)
            }
            ExprKind::In(lhs, set) => {
                let lhs_kind = resolve_lhs(cx, scope, lhs)?;
                membership(cx, scope, &mut self.ops, lhs, lhs_kind, set)
            }
        }
    }

    /// `a op b op c` compiles to `a b op c op`; every item is compiled even
    /// after an error so that all of them are reported.
    fn list(&mut self, cx: &mut Cx<'_>, scope: &Scope<'_>, items: &[Expr], op: Op) -> Option<usize> {
        let mut depth = Some(0);
        for (i, item) in items.iter().enumerate() {
            let d = self.expr(cx, scope, item);
            depth = match (depth, d) {
                (Some(acc), Some(d)) => Some(acc.max(d + usize::from(i > 0))),
                _ => None,
            };
            if i > 0 {
                self.ops.push(op);
            }
        }
        depth
    }
}

fn duration(cx: &mut Cx<'_>, q: &Quantity) -> Option<f64> {
    if q.bad_unit {
        return None;
    }
    if q.unit.is_none() {
        cx.report(
            Diagnostic::new(Code::UnitSyntax, format!("the hold time `{}` has no unit", q.value))
                .at(q.span)
                .label("seconds? milliseconds?")
                .help(format!(
                    "write `{}s` for seconds or `{}ms` for milliseconds",
                    q.value, q.value
                )),
        );
        return None;
    }
    match q.seconds() {
        Some(s) if s >= 0.0 => Some(s),
        Some(s) => {
            cx.report(
                Diagnostic::new(Code::OutOfRange, format!("hold time {s} s is negative"))
                    .at(q.span)
                    .label("must be >= 0"),
            );
            None
        }
        None => {
            cx.report(
                Diagnostic::new(Code::UnitMismatch, "a hold time must be a duration")
                    .at(q.span)
                    .label("metres, not seconds")
                    .help("write the time in seconds (`2s`) or milliseconds (`500ms`)"),
            );
            None
        }
    }
}

/// All names a condition could mean, for hints.
fn all_names<'a>(scope: &'a Scope<'_>) -> impl Iterator<Item = &'a str> {
    scope
        .tables
        .channel_names
        .iter()
        .chain(scope.order.names.iter())
        .chain(["zone", "satisfied", "abandoned"])
}

/// Report an unknown name, unless a broken file may have declared it: a
/// channel entry that did not parse, or (for a bare name, which may be a
/// motive) a motive file that did not.
fn unknown(cx: &mut Cx<'_>, scope: &Scope<'_>, id: &Ident, what: &str, label: &str) {
    let may_be_motive = what == "name";
    let order = scope.order;
    let lost_motive =
        !order.complete || order.broken.entry("motive", &id.name) || order.defined.get(&id.name).is_some();
    if scope.tables.broken.entry("channels", &id.name) || (may_be_motive && lost_motive) {
        return;
    }
    cx.report(
        Diagnostic::new(Code::UnknownName, format!("unknown {what} `{}`", id.name))
            .at(id.span)
            .label(label)
            .did_you_mean(id.span, &id.name, all_names(scope))
            .or_help("conditions use the channels of `emotions/percepts.toml`, `zone` and the motives"),
    );
}

/// A bare name: a bool channel, a perceived channel, a motive, or an atom.
fn name(cx: &mut Cx<'_>, scope: &Scope<'_>, id: &Ident) -> Option<Op> {
    let n = id.name.as_str();
    if n == "satisfied" || n == "abandoned" {
        if !scope.own_state {
            cx.report(
                Diagnostic::new(Code::StateAtom, format!("`{n}` can only be used in `release`"))
                    .at(id.span)
                    .help("`satisfied` and `abandoned` describe the motive's own S, which exists only while it is engaged"),
            );
            return None;
        }
        return Some(if n == "satisfied" { Op::Satisfied } else { Op::Abandoned });
    }
    if let Some(i) = scope.tables.channel_names.get(n) {
        let kind = scope.tables.channels.get(i).map(|c| &c.kind);
        let c = ChannelId(i as u16);
        return Some(if kind == Some(&ChannelKind::Bool) {
            Op::Bool(c)
        } else {
            Op::Present(c)
        });
    }
    if let Some(i) = scope.order.names.get(n) {
        return Some(Op::Active(MotiveId(i as u16)));
    }
    if n == "zone" {
        cx.report(
            Diagnostic::new(Code::TypeMismatch, "`zone` must be compared")
                .at(id.span)
                .help("write e.g. `zone == intimate` or `zone <= personal`"),
        );
        return None;
    }
    if let Some(owner) = symbol_owner(scope, n) {
        cx.report(
            Diagnostic::new(Code::TypeMismatch, format!("`{n}` is a symbol, not a condition"))
                .at(id.span)
                .help(format!("compare it with its channel: `{owner} == {n}`")),
        );
        return None;
    }
    unknown(cx, scope, id, "name", "not a channel, zone or motive");
    None
}

/// The channel (or `zone`) whose symbols include `n`.
fn symbol_owner<'a>(scope: &'a Scope<'_>, n: &str) -> Option<&'a str> {
    if scope.tables.zone_names.get(n).is_some() {
        return Some("zone");
    }
    scope
        .tables
        .channels
        .iter()
        .find(|c| matches!(&c.kind, ChannelKind::Symbol(v) if v.iter().any(|s| s == n)))
        .map(|c| c.name.as_str())
}

fn resolve_lhs<'a>(cx: &mut Cx<'_>, scope: &'a Scope<'_>, id: &Ident) -> Option<Lhs<'a>> {
    if id.name == "zone" {
        return Some(Lhs::Zone);
    }
    if let Some(i) = scope.tables.channel_names.get(&id.name) {
        let c = scope.tables.channels.get(i)?;
        return Some(Lhs::Channel(ChannelId(i as u16), &c.kind));
    }
    if scope.order.names.get(&id.name).is_some() {
        cx.report(
            Diagnostic::new(Code::TypeMismatch, format!("motive `{}` cannot be compared", id.name))
                .at(id.span)
                .help(format!(
                    "a motive name alone means \"was active last tick\": write `{}`",
                    id.name
                )),
        );
        return None;
    }
    unknown(cx, scope, id, "channel", "not a declared channel");
    None
}

fn mismatch(cx: &mut Cx<'_>, e: &Expr, message: String, help: &str) -> Option<()> {
    cx.report(
        Diagnostic::new(Code::TypeMismatch, message)
            .at(e.span)
            .label("types do not match")
            .help(help),
    );
    None
}

fn compare(
    cx: &mut Cx<'_>,
    scope: &Scope<'_>,
    ops: &mut Vec<Op>,
    lhs: Lhs<'_>,
    op: CmpOp,
    rhs: &Operand,
    e: &Expr,
) -> Option<()> {
    match (lhs, rhs) {
        (Lhs::Zone, Operand::Symbol(z)) => {
            let zone = zone_id(cx, scope, z)?;
            ops.push(Op::Zone(op, zone));
        }
        (Lhs::Zone, Operand::Quantity(_)) => {
            return mismatch(
                cx,
                e,
                "`zone` is compared with a number".into(),
                "compare with a zone name, e.g. `zone == personal`, or use the distance channel",
            );
        }
        (Lhs::Channel(c, ChannelKind::Number { unit, .. }), Operand::Quantity(q)) => {
            let name = scope.tables.channels.get(c.index()).map_or("", |ch| ch.name.as_str());
            let value = in_channel_unit(cx, name, *unit, q)?;
            ops.push(Op::Number(c, op, value));
        }
        (Lhs::Channel(_, ChannelKind::Number { .. }), Operand::Symbol(s)) => {
            return mismatch(
                cx,
                e,
                format!("a number is compared with the symbol `{}`", s.name),
                "number channels compare with numbers, e.g. `distance < 1.2m`",
            );
        }
        (Lhs::Channel(c, ChannelKind::Symbol(values)), Operand::Symbol(s)) => {
            if !matches!(op, CmpOp::Eq | CmpOp::Ne) {
                return mismatch(
                    cx,
                    e,
                    format!("symbols cannot be ordered with `{}`", op.as_str()),
                    "compare symbols with `==`, `!=` or `in {...}`",
                );
            }
            let bit = symbol_bit(cx, scope, c, values, s)?;
            ops.push(Op::InSet(c, bit));
            if op == CmpOp::Ne {
                ops.push(Op::Not);
            }
        }
        (Lhs::Channel(_, ChannelKind::Symbol(_)), Operand::Quantity(q)) => {
            return mismatch(
                cx,
                e,
                format!("a symbol channel is compared with the number `{}`", q.value),
                "symbol channels compare with their symbols, e.g. `looking == forward`",
            );
        }
        (Lhs::Channel(c, ChannelKind::Bool), Operand::Symbol(s))
            if (s.name == "true" || s.name == "false") && matches!(op, CmpOp::Eq | CmpOp::Ne) =>
        {
            ops.push(Op::Bool(c));
            if (s.name == "false") == (op == CmpOp::Eq) {
                ops.push(Op::Not);
            }
        }
        (Lhs::Channel(_, ChannelKind::Bool), _) => {
            return mismatch(
                cx,
                e,
                "a bool channel is compared with a value".into(),
                "use the channel alone (`face`) or negated (`not face`)",
            );
        }
        (Lhs::Channel(_, ChannelKind::Id), _) => {
            return mismatch(
                cx,
                e,
                "an id channel is compared with a value".into(),
                "ids can only be tested for presence (`partner`) or used in `once per`",
            );
        }
    }
    Some(())
}

/// The number of a comparison in the channel's own unit (milliseconds
/// against a channel in seconds are converted), or a unit mismatch.
fn in_channel_unit(cx: &mut Cx<'_>, channel: &str, unit: Option<Unit>, q: &Quantity) -> Option<f64> {
    match (unit, q.unit) {
        _ if q.bad_unit => return None,
        (_, None) | (None, _) => return Some(q.value),
        (Some(Unit::Second), Some(Unit::Millisecond)) => return Some(q.value / 1000.0),
        (Some(a), Some(b)) if a == b => return Some(q.value),
        _ => {}
    }
    let want = unit.map_or("", Unit::as_str);
    cx.report(
        Diagnostic::new(
            Code::UnitMismatch,
            format!(
                "`{channel}` is in {want}, but the number is in {}",
                q.unit.map_or("", Unit::as_str)
            ),
        )
        .at(q.span)
        .label("wrong unit")
        .help(format!("write the number in `{want}` or without a unit")),
    );
    None
}

fn zone_id(cx: &mut Cx<'_>, scope: &Scope<'_>, z: &Ident) -> Option<ZoneId> {
    match scope.tables.zone_names.get(&z.name) {
        Some(i) => Some(ZoneId(i as u8)),
        // The zones come from `[arousal]`: if it is broken, say nothing.
        None if !scope.tables.zones_known => None,
        None => {
            let names: Vec<&str> = scope.tables.zone_names.iter().collect();
            cx.report(
                Diagnostic::new(Code::UnknownName, format!("unknown zone `{}`", z.name))
                    .at(z.span)
                    .label("not a zone of `[arousal]`")
                    .did_you_mean(z.span, &z.name, names.iter().copied())
                    .or_help(format!("zones are {}", names.join(", "))),
            );
            None
        }
    }
}

fn symbol_bit(cx: &mut Cx<'_>, scope: &Scope<'_>, c: ChannelId, values: &[String], s: &Ident) -> Option<u64> {
    if let Some(i) = values.iter().position(|v| *v == s.name) {
        return 1u64.checked_shl(i as u32);
    }
    let channel = scope.tables.channels.get(c.index()).map_or("", |ch| ch.name.as_str());
    cx.report(
        Diagnostic::new(
            Code::UnknownName,
            format!("unknown symbol `{}` for channel `{channel}`", s.name),
        )
        .at(s.span)
        .label(format!("not a value of `{channel}`"))
        .did_you_mean(s.span, &s.name, values.iter().map(String::as_str))
        .or_help(format!("`{channel}` takes {}", values.join(", "))),
    );
    None
}

fn membership(
    cx: &mut Cx<'_>,
    scope: &Scope<'_>,
    ops: &mut Vec<Op>,
    lhs: &Ident,
    kind: Lhs<'_>,
    set: &[Ident],
) -> Option<usize> {
    match kind {
        Lhs::Zone => {
            let zones: Vec<Option<ZoneId>> = set.iter().map(|z| zone_id(cx, scope, z)).collect();
            for (i, z) in zones.into_iter().enumerate() {
                ops.push(Op::Zone(CmpOp::Eq, z?));
                if i > 0 {
                    ops.push(Op::Or);
                }
            }
            Some(2)
        }
        Lhs::Channel(c, ChannelKind::Symbol(values)) => {
            let bits: Vec<Option<u64>> = set.iter().map(|s| symbol_bit(cx, scope, c, values, s)).collect();
            let mask = bits.into_iter().try_fold(0u64, |m, b| b.map(|b| m | b))?;
            ops.push(Op::InSet(c, mask));
            Some(1)
        }
        Lhs::Channel(_, k) => {
            cx.report(
                Diagnostic::new(
                    Code::TypeMismatch,
                    format!("`in` needs a symbol channel, and `{}` is {}", lhs.name, k.type_name()),
                )
                .at(lhs.span)
                .help("`in {a, b}` tests a symbol channel or `zone`"),
            );
            None
        }
    }
}
