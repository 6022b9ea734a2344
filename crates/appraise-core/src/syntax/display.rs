//! A compact, stable text form of syntax trees, used by parse snapshots.
//!
//! Conditions print as fully parenthesised prefix expressions so that
//! precedence is visible: `looking != forward for 2s or not face` prints as
//! `(or (for 2s (!= looking forward)) (not face))`.

use std::fmt::Write as _;

use super::ast::*;

/// Render a whole file, one property per line.
pub fn show_file(file: &MotiveFile) -> String {
    let mut out = String::new();
    for m in &file.motives {
        let _ = writeln!(out, "motive {}", m.name.name);
        for p in &m.properties {
            let _ = writeln!(out, "  {} {}", p.key.name, show_value(&p.value));
        }
    }
    for h in &file.hierarchies {
        let _ = writeln!(out, "hierarchy {}", show_entries(&h.entries));
    }
    out
}

fn show_value(v: &Value) -> String {
    match v {
        Value::Condition(e) => show_expr(e),
        Value::Number(n, _) => n.to_string(),
        Value::Rate(n, _) => format!("{n}/s"),
        Value::Set(n, _) => format!("set {n}"),
        Value::OncePer(id) => format!("per {}", id.name),
        Value::Type(id) => id.name.clone(),
        Value::Unknown => "<unknown>".to_string(),
    }
}

fn show_entries(entries: &[Entry]) -> String {
    let parts: Vec<String> = entries
        .iter()
        .map(|e| match e {
            Entry::Motive(id) => id.name.clone(),
            Entry::Group(id, inner) => format!("{} {}", id.name, show_entries(inner)),
        })
        .collect();
    format!("[{}]", parts.join(" "))
}

/// Render one condition in prefix form.
pub(super) fn show_expr(e: &Expr) -> String {
    match &e.kind {
        ExprKind::And(items) => list("and", items),
        ExprKind::Or(items) => list("or", items),
        ExprKind::Not(inner) => format!("(not {})", show_expr(inner)),
        ExprKind::Hold(inner, q) => format!("(for {} {})", show_quantity(q), show_expr(inner)),
        ExprKind::Compare(lhs, op, rhs) => {
            let rhs = match rhs {
                Operand::Quantity(q) => show_quantity(q),
                Operand::Symbol(s) => s.name.clone(),
            };
            format!("({} {} {rhs})", op.as_str(), lhs.name)
        }
        ExprKind::In(lhs, set) => {
            let names: Vec<&str> = set.iter().map(|s| s.name.as_str()).collect();
            format!("(in {} {{{}}})", lhs.name, names.join(" "))
        }
        ExprKind::Name(id) => id.name.clone(),
    }
}

fn list(op: &str, items: &[Expr]) -> String {
    let parts: Vec<String> = items.iter().map(show_expr).collect();
    format!("({op} {})", parts.join(" "))
}

fn show_quantity(q: &Quantity) -> String {
    format!("{}{}", q.value, q.unit.map_or("", Unit::as_str))
}
