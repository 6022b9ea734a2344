//! Compiled conditions shown as the DSL writes them, for explanations.
//!
//! The model keeps no source text (one profile serves any number of agents
//! and reloads), so a condition is shown by reading its postfix program
//! back into infix: `looking == forward`, `distance < 0.45m for 2s`. The
//! text is equivalent to what was written, not always the same spelling
//! (`looking != away` may come back as `not looking == away`).

use super::{ChannelId, ChannelKind, Cond, Model, Op};
use crate::vocab::Unit;

/// Binding strength, loosest first.
#[derive(Clone, Copy, PartialEq, PartialOrd)]
enum Bind {
    Or,
    And,
    Held,
    Atom,
}

/// A condition as text.
pub fn condition(model: &Model, cond: Cond) -> String {
    let mut stack: Vec<(String, Bind)> = Vec::new();
    for op in model.program.ops(cond) {
        let item = match *op {
            Op::Not => {
                let (inner, bind) = pop(&mut stack);
                (format!("not {}", wrap(inner, bind, Bind::Atom)), Bind::Atom)
            }
            Op::And | Op::Or => {
                let (b, bb) = pop(&mut stack);
                let (a, ab) = pop(&mut stack);
                let (word, bind) = if *op == Op::And {
                    ("and", Bind::And)
                } else {
                    ("or", Bind::Or)
                };
                (format!("{} {word} {}", wrap(a, ab, bind), wrap(b, bb, bind)), bind)
            }
            Op::Hold(_, secs) => {
                let (inner, bind) = pop(&mut stack);
                (
                    format!("{} for {}s", wrap(inner, bind, Bind::Atom), number(secs)),
                    Bind::Held,
                )
            }
            leaf => (leaf_text(model, leaf), Bind::Atom),
        };
        stack.push(item);
    }
    stack.pop().map(|(s, _)| s).unwrap_or_default()
}

/// The channels a condition reads, each once, in the order written.
pub fn channels(model: &Model, cond: Cond) -> Vec<ChannelId> {
    let mut out = Vec::new();
    for op in model.program.ops(cond) {
        let c = match *op {
            Op::Bool(c) | Op::Present(c) | Op::InSet(c, _) | Op::Number(c, ..) => c,
            Op::Zone(..) => model.arousal.distance,
            _ => continue,
        };
        if !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// The top of the stack (a compiled program never underflows; `?` if one did).
fn pop(stack: &mut Vec<(String, Bind)>) -> (String, Bind) {
    stack.pop().unwrap_or_else(|| (String::from("?"), Bind::Atom))
}

/// `text` in parentheses if it binds more loosely than its place needs.
fn wrap(text: String, bind: Bind, needs: Bind) -> String {
    if bind < needs { format!("({text})") } else { text }
}

fn leaf_text(model: &Model, op: Op) -> String {
    let name = |c: ChannelId| model.channels.get(c.index()).map_or("?", |ch| ch.name.as_str());
    match op {
        Op::Const(b) => b.to_string(),
        Op::Bool(c) | Op::Present(c) => name(c).to_string(),
        Op::InSet(c, mask) => {
            let values: Vec<&str> = match model.channels.get(c.index()).map(|ch| &ch.kind) {
                Some(ChannelKind::Symbol(values)) => values
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| mask.checked_shr(*i as u32).is_some_and(|m| m & 1 == 1))
                    .map(|(_, v)| v.as_str())
                    .collect(),
                _ => Vec::new(),
            };
            match values.as_slice() {
                [one] => format!("{} == {one}", name(c)),
                many => format!("{} in {{{}}}", name(c), many.join(", ")),
            }
        }
        Op::Number(c, cmp, v) => {
            let unit = match model.channels.get(c.index()).map(|ch| &ch.kind) {
                Some(ChannelKind::Number {
                    unit: Some(Unit::Metre),
                    ..
                }) => "m",
                _ => "",
            };
            format!("{} {} {}{unit}", name(c), cmp.as_str(), number(v))
        }
        Op::Zone(cmp, z) => format!(
            "zone {} {}",
            cmp.as_str(),
            model.arousal.zones.get(z.index()).map_or("?", |z| z.name.as_str())
        ),
        Op::Satisfied => "satisfied".to_string(),
        Op::Abandoned => "abandoned".to_string(),
        Op::Active(m) => model
            .motives
            .get(m.index())
            .map_or("?", |m| m.name.as_str())
            .to_string(),
        Op::Not | Op::And | Op::Or | Op::Hold(..) => "?".to_string(),
    }
}

/// A number without a needless fraction: `2`, `0.45`.
fn number(x: f64) -> String {
    format!("{x}")
}
