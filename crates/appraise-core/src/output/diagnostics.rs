//! Diagnostics as JSON, one object per line, for editors and CI: the same
//! path a person would open from the current directory, 1-based line and
//! column (columns in characters, ends exclusive), the secondary places, and
//! every machine-applicable fix as a span and its replacement text.

use serde::Serialize;

use crate::diag::Diagnostic;
use crate::source::{SourceMap, Span};

/// A span as a position range in a named file.
#[derive(Debug, Serialize)]
pub struct Place<'a> {
    /// The file, as the user can open it.
    pub file: &'a str,
    /// First line, from 1.
    pub line: usize,
    /// First column, from 1, in characters.
    pub column: usize,
    /// Last line.
    pub end_line: usize,
    /// Column after the last character.
    pub end_column: usize,
}

impl<'a> Place<'a> {
    /// Where `span` is, if its file is known.
    pub fn of(sources: &'a SourceMap, span: Span) -> Option<Place<'a>> {
        let f = sources.get(span.file)?;
        let (a, b) = (f.line_col(span.start as usize), f.line_col(span.end as usize));
        Some(Place {
            file: &f.path,
            line: a.line,
            column: a.column,
            end_line: b.line,
            end_column: b.column,
        })
    }
}

/// A secondary place with its label.
#[derive(Debug, Serialize)]
pub struct Secondary<'a> {
    /// Where.
    #[serde(flatten)]
    pub place: Place<'a>,
    /// What it is.
    pub label: &'a str,
}

/// A replacement a tool may apply.
#[derive(Debug, Serialize)]
pub struct Replacement<'a> {
    /// The exact range to replace.
    #[serde(flatten)]
    pub place: Place<'a>,
    /// The text to write there.
    pub text: &'a str,
}

/// One diagnostic on the wire.
#[derive(Debug, Serialize)]
pub struct JsonDiagnostic<'a> {
    /// The file (null for a problem of the profile as a whole).
    pub file: Option<&'a str>,
    /// First line.
    pub line: Option<usize>,
    /// First column.
    pub column: Option<usize>,
    /// Last line.
    pub end_line: Option<usize>,
    /// Column after the last character.
    pub end_column: Option<usize>,
    /// `error` or `warning`.
    pub severity: &'static str,
    /// The stable code.
    pub code: &'static str,
    /// What is wrong.
    pub message: &'a str,
    /// The text under the caret.
    pub label: Option<&'a str>,
    /// How to fix it.
    pub help: Option<&'a str>,
    /// Other places that take part.
    pub secondary: Vec<Secondary<'a>>,
    /// Machine-applicable fixes.
    pub fixes: Vec<Replacement<'a>>,
}

/// The wire form of one diagnostic.
pub fn to_json<'a>(d: &'a Diagnostic, sources: &'a SourceMap) -> JsonDiagnostic<'a> {
    let place = d.span.and_then(|s| Place::of(sources, s));
    JsonDiagnostic {
        file: place.as_ref().map(|p| p.file),
        line: place.as_ref().map(|p| p.line),
        column: place.as_ref().map(|p| p.column),
        end_line: place.as_ref().map(|p| p.end_line),
        end_column: place.as_ref().map(|p| p.end_column),
        severity: d.severity.as_str(),
        code: d.code.as_str(),
        message: &d.message,
        label: d.label.as_deref(),
        help: d.help.as_deref(),
        secondary: d
            .secondary
            .iter()
            .filter_map(|(s, label)| {
                Some(Secondary {
                    place: Place::of(sources, *s)?,
                    label,
                })
            })
            .collect(),
        fixes: d
            .fixes
            .iter()
            .filter_map(|f| {
                Some(Replacement {
                    place: Place::of(sources, f.range(sources))?,
                    text: &f.to,
                })
            })
            .collect(),
    }
}

/// One line of JSON for one diagnostic (without the newline).
pub fn line(d: &Diagnostic, sources: &SourceMap) -> String {
    serde_json::to_string(&to_json(d, sources)).unwrap_or_default()
}
