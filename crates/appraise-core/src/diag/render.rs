//! Rendering diagnostics for people, rustc style. (The JSON form, a wire
//! format, is `output::diagnostics`.)

use std::fmt::Write as _;

use super::Diagnostic;
use crate::source::{SourceFile, SourceMap, Span};

/// Render one diagnostic the way rustc does:
///
/// ```text
/// error[E0100]: unknown channel `lookng`
///   --> motives/interact.motive:5:17
///    |
///  5 |     satisfying  lookng == forward
///    |                 ^^^^^^ not a declared channel
///    |
///    = help: did you mean `looking`?
/// ```
///
/// Secondary places follow the primary one, each under its own `:::`
/// header and underlined with `-`.
pub fn human(d: &Diagnostic, sources: &SourceMap) -> String {
    let mut out = format!("{}[{}]: {}\n", d.severity.as_str(), d.code.as_str(), d.message);
    let located = |s: Span| sources.get(s.file).map(|f| (s, f));
    let mut places: Vec<(Span, &SourceFile, char, Option<&str>)> = Vec::new();
    if let Some((span, file)) = d.span.and_then(located) {
        places.push((span, file, '^', d.label.as_deref()));
    }
    for (span, label) in &d.secondary {
        if let Some((span, file)) = located(*span) {
            places.push((span, file, '-', Some(label.as_str())));
        }
    }
    let width = places
        .iter()
        .map(|(s, f, ..)| f.line_col(s.start as usize).line.to_string().len())
        .max()
        .unwrap_or(1);
    let pad = " ".repeat(width);
    for (i, (span, file, mark, label)) in places.iter().enumerate() {
        let arrow = if i == 0 { "-->" } else { ":::" };
        snippet(&mut out, file, *span, *mark, *label, &pad, arrow);
    }
    if let Some(help) = &d.help {
        if !places.is_empty() {
            let _ = writeln!(out, "{pad} |");
        }
        let _ = writeln!(out, "{pad} = help: {help}");
    }
    out
}

/// Write the `--> path:line:col` header and the underlined source line.
fn snippet(out: &mut String, file: &SourceFile, span: Span, mark: char, label: Option<&str>, pad: &str, arrow: &str) {
    let from = file.line_col(span.start as usize);
    let to = file.line_col(span.end as usize);
    let number = format!("{:>w$}", from.line, w = pad.len());
    let _ = writeln!(out, "{pad}{arrow} {}:{}:{}", file.path, from.line, from.column);
    let line = file.line_text(from.line);
    let _ = writeln!(out, "{pad} |");
    let _ = writeln!(out, "{number} | {}", line.replace('\t', " "));
    let width = if to.line == from.line {
        to.column.saturating_sub(from.column)
    } else {
        0
    };
    let max = line.chars().count().saturating_sub(from.column - 1).max(1);
    let marks = mark.to_string().repeat(width.clamp(1, max));
    let label = label.map(|l| format!(" {l}")).unwrap_or_default();
    let _ = writeln!(out, "{pad} | {}{marks}{label}", " ".repeat(from.column - 1));
}
