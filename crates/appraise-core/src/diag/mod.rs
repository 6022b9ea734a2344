//! Diagnostics: one type for every problem a profile, a frame or a scenario
//! can have.
//!
//! A [`Diagnostic`] is plain data (a stable [`Code`], a severity, a message, a
//! primary span with a label, and help). How it is shown is decided at the
//! edge by [`render`]; the loaders only collect.
//!
//! Message conventions (after cedar): lowercase, no final period, user input
//! in backticks; help text is a full sentence.

mod code;
pub mod render;
pub mod suggest;

pub use code::Code;

use crate::source::{SourceMap, Span};

/// How bad a problem is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// The profile works, but probably not as intended.
    Warning,
    /// The profile cannot be used.
    Error,
}

impl Severity {
    /// `"error"` or `"warning"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        }
    }
}

/// A machine-applicable fix: replace `from` inside `span` with `to` (the
/// span of a TOML string covers its quotes; [`Fix::range`] narrows it to the
/// name itself).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fix {
    /// The token the fix applies to.
    pub span: Span,
    /// The text written there (the misspelt name).
    pub from: String,
    /// What to write instead.
    pub to: String,
}

impl Fix {
    /// The exact byte range to replace: `from` within the span's text, or
    /// the whole span if it is not found there.
    pub fn range(&self, sources: &SourceMap) -> Span {
        let text = sources.slice(self.span);
        match text.find(self.from.as_str()) {
            Some(i) if !self.from.is_empty() => {
                let start = self.span.start as usize + i;
                Span::new(self.span.file, start, start + self.from.len())
            }
            _ => self.span,
        }
    }
}

/// One problem, tied to the place in the source that causes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// Stable code, e.g. `E0100`.
    pub code: Code,
    /// What is wrong, one lowercase line.
    pub message: String,
    /// Where; `None` for problems of the profile as a whole.
    pub span: Option<Span>,
    /// Short text under the caret.
    pub label: Option<String>,
    /// How to fix it.
    pub help: Option<String>,
    /// Other places that take part, each with its label (the first
    /// definition of a duplicate, say).
    pub secondary: Vec<(Span, String)>,
    /// Replacements a tool may apply (every "did you mean" has one).
    pub fixes: Vec<Fix>,
}

impl Diagnostic {
    /// An error with the severity its code implies.
    pub fn new(code: Code, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: code.severity(),
            code,
            message: message.into(),
            span: None,
            label: None,
            help: None,
            secondary: Vec::new(),
            fixes: Vec::new(),
        }
    }

    /// Attach the primary span.
    pub fn at(mut self, span: Span) -> Self {
        self.span = Some(span);
        self
    }

    /// Attach a label shown under the caret.
    pub fn label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// Attach help.
    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Attach help unless some is attached already.
    pub fn or_help(mut self, help: impl Into<String>) -> Self {
        if self.help.is_none() {
            self.help = Some(help.into());
        }
        self
    }

    /// Point at another place that takes part, with a label.
    pub fn also(mut self, span: Span, label: impl Into<String>) -> Self {
        self.secondary.push((span, label.into()));
        self
    }

    /// "did you mean `x`?" when a candidate is close to `name` (written at
    /// `span`), with the replacement as a machine-applicable fix.
    pub fn did_you_mean<'a>(mut self, span: Span, name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Self {
        if let Some(c) = suggest::closest(name, candidates) {
            self.help = Some(format!("did you mean `{c}`?"));
            self.fixes.push(Fix {
                span,
                from: name.to_string(),
                to: c.to_string(),
            });
        }
        self
    }

    /// Whether this is an error (not a warning).
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// Sort diagnostics for showing: root causes first (files that cannot be
/// read or parsed), then by file and position.
pub fn sort(list: &mut [Diagnostic]) {
    list.sort_by_key(|d| (!d.code.is_root_cause(), d.span.map(|s| (s.file, s.start, s.end))));
}

/// Number of errors and of warnings in a list.
pub fn counts(list: &[Diagnostic]) -> (usize, usize) {
    let errors = list.iter().filter(|d| d.is_error()).count();
    (errors, list.len() - errors)
}

/// A growing list of diagnostics; loaders push into one and keep going.
#[derive(Debug, Default)]
pub struct Diagnostics {
    list: Vec<Diagnostic>,
}

impl Diagnostics {
    /// Record a problem.
    pub fn push(&mut self, d: Diagnostic) {
        self.list.push(d);
    }

    /// Whether any error (not warning) was recorded.
    pub fn has_errors(&self) -> bool {
        self.list.iter().any(Diagnostic::is_error)
    }

    /// Number of errors and of warnings.
    pub fn counts(&self) -> (usize, usize) {
        counts(&self.list)
    }

    /// All diagnostics, root causes first (files that cannot be read or
    /// parsed), then by file and position, errors and warnings mixed.
    pub fn into_sorted(mut self) -> Vec<Diagnostic> {
        sort(&mut self.list);
        self.list
    }

    /// Whether any diagnostic has this code.
    pub fn any(&self, code: Code) -> bool {
        self.list.iter().any(|d| d.code == code)
    }

    /// The diagnostics in the order they were recorded.
    pub fn as_slice(&self) -> &[Diagnostic] {
        &self.list
    }
}
