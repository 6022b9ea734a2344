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
