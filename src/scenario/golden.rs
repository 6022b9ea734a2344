//! Golden files: where they live, and a readable diff when they differ.
//! The diff is data (lines with their kind); `cli` decides how it looks.

use std::path::{Path, PathBuf};

use similar::{ChangeTag, TextDiff};

/// The golden file of a scenario: `NAME.golden` beside `NAME.toml`.
pub fn path_for(scenario: &Path) -> PathBuf {
    scenario.with_extension("golden")
}

/// What a line of a diff is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `---` / `+++`: which texts are compared.
    File,
    /// `@@ -a,b +c,d @@`: where a hunk is.
    Hunk,
    /// A line only in the committed text.
    Removed,
    /// A line only in this run's text.
    Added,
    /// A line of context.
    Same,
}

/// One line of a unified diff, without its line break.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line {
    /// What it is.
    pub kind: Kind,
    /// Its text, with the `-`, `+` or blank in front.
    pub text: String,
}

/// A unified diff from `golden` to `actual` with three lines of context.
pub fn diff(golden: &str, actual: &str, name: &str) -> Vec<Line> {
    unified(
        golden,
        actual,
        &format!("{name}.golden (committed)"),
        &format!("{name} (this run)"),
    )
}

/// A unified diff from `old` to `new`, three lines of context, the two
/// sides labelled.
pub fn unified(old: &str, new: &str, old_label: &str, new_label: &str) -> Vec<Line> {
    let diff = TextDiff::from_lines(old, new);
    let line = |kind, text: String| Line { kind, text };
    let mut out = vec![
        line(Kind::File, format!("--- {old_label}")),
        line(Kind::File, format!("+++ {new_label}")),
    ];
    for group in diff.grouped_ops(3) {
        let (first, last) = match (group.first(), group.last()) {
            (Some(f), Some(l)) => (f, l),
            _ => continue,
        };
        let (old, new) = (
            first.old_range().start..last.old_range().end,
            first.new_range().start..last.new_range().end,
        );
        out.push(line(
            Kind::Hunk,
            format!(
                "@@ -{},{} +{},{} @@",
                old.start + 1,
                old.len(),
                new.start + 1,
                new.len()
            ),
        ));
        for op in &group {
            for change in diff.iter_changes(op) {
                let (sign, kind) = match change.tag() {
                    ChangeTag::Delete => ("-", Kind::Removed),
                    ChangeTag::Insert => ("+", Kind::Added),
                    ChangeTag::Equal => (" ", Kind::Same),
                };
                out.push(line(kind, format!("{sign}{}", change.value().trim_end_matches('\n'))));
            }
        }
    }
    out
}

/// Lines removed and added.
pub fn counts(diff: &[Line]) -> (usize, usize) {
    let n = |k| diff.iter().filter(|l| l.kind == k).count();
    (n(Kind::Removed), n(Kind::Added))
}

/// Where a run first departs from its golden file, in words: the tick,
/// its time and what differs on it (`Interact 0.006 -> 0.020, emotion
/// neutral -> content`), then how many lines differ in all; `None` when
/// the two agree (comment lines aside).
pub fn first_divergence(golden: &str, actual: &str) -> Option<String> {
    let body = |t: &'_ str| -> Vec<String> { t.lines().filter(|l| !l.starts_with('#')).map(str::to_string).collect() };
    let (old, new) = (body(golden), body(actual));
    let len = old.len().max(new.len());
    let at = (0..len).find(|&i| old.get(i) != new.get(i))?;
    let differ = (0..len).filter(|&i| old.get(i) != new.get(i)).count();
    let what = match (old.get(at), new.get(at)) {
        (Some(o), Some(n)) => describe(o, n),
        (Some(o), None) => format!("where this run ends, before `{}`", o.trim()),
        (None, Some(n)) => format!("where the golden file ends; this run goes on: `{}`", n.trim()),
        (None, None) => return None,
    };
    Some(format!("first difference {what}; {differ} of {len} lines differ"))
}

/// The difference between two lines: field by field for two text-trace
/// lines of the same tick, else the lines themselves.
fn describe(old: &str, new: &str) -> String {
    let (o, n) = (fields(old), fields(new));
    match (o.first(), o.get(1), n.first(), n.get(1)) {
        (Some(tick), Some(t), Some(tick_n), Some(t_n)) if tick == tick_n && t == t_n && t.0 == "t" => {
            let mut changes = Vec::new();
            for (key, was) in o.iter().skip(2) {
                let now = n.iter().find(|(k, _)| k == key).map_or("none", |(_, v)| v.as_str());
                if was != now {
                    changes.push(format!("{key} {was} -> {now}"));
                }
            }
            for (key, now) in n.iter().skip(2).filter(|(k, _)| !o.iter().any(|(ko, _)| ko == k)) {
                changes.push(format!("{key} none -> {now}"));
            }
            format!("at tick {} (t={}): {}", tick.1, t.1, changes.join(", "))
        }
        _ => format!("at `{}` (this run: `{}`)", old.trim(), new.trim()),
    }
}

/// A text-trace line as (name, value) pairs: `t=0.10` and `A=+0.250` by
/// their names, the leading tick number as `tick`, an action `!a3` as
/// `action`, a bare word as the `emotion` (or the mood's `mood word`).
fn fields(line: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for (i, token) in line.split_whitespace().enumerate() {
        let pair = match token.split_once('=') {
            Some((k, v)) => (k.to_string(), v.to_string()),
            None if i == 0 => ("tick".to_string(), token.to_string()),
            None if token.starts_with('!') => ("action".to_string(), token.trim_start_matches('!').to_string()),
            None if out.last().is_some_and(|(k, _)| k == "mood") => ("mood word".to_string(), token.to_string()),
            None => ("emotion".to_string(), token.to_string()),
        };
        out.push(pair);
    }
    out
}
