//! `appraise.Diagnostic`: one problem of a profile, as `check --json`
//! reports it (1-based line and column, in characters) and as `check`
//! prints it (`str(d)`).

use pyo3::prelude::*;

use appraise_core::diag::{Diagnostic as CoreDiagnostic, render};
use appraise_core::output::diagnostics;
use appraise_core::source::SourceMap;

/// One problem of a profile: its stable `code` (`E0100`), `severity`
/// (`"error"` or `"warning"`), `message`, where it is (`file`, `line`,
/// `column`, `end_line`, `end_column`, 1-based; all None for a problem of
/// the profile as a whole), the `label` under the caret and the `help`.
/// `str(d)` is the diagnostic as `appraise check` prints it.
#[pyclass(frozen, get_all, module = "appraise")]
pub struct Diagnostic {
    /// The stable code (`E0100`); `appraise check --explain CODE` says more.
    code: &'static str,
    /// `"error"` or `"warning"`.
    severity: &'static str,
    /// What is wrong.
    message: String,
    /// The file, as the user can open it (None: the profile as a whole).
    file: Option<String>,
    /// First line, from 1.
    line: Option<usize>,
    /// First column, from 1, in characters.
    column: Option<usize>,
    /// Last line.
    end_line: Option<usize>,
    /// The column after the last character.
    end_column: Option<usize>,
    /// The text under the caret.
    label: Option<String>,
    /// How to fix it.
    help: Option<String>,
    /// The human rendering, with the source line and its underline.
    rendered: String,
}

impl Diagnostic {
    /// The Python form of a core diagnostic, placed in `sources`.
    pub(crate) fn of(d: &CoreDiagnostic, sources: &SourceMap) -> Diagnostic {
        let j = diagnostics::to_json(d, sources);
        Diagnostic {
            code: j.code,
            severity: j.severity,
            message: j.message.to_string(),
            file: j.file.map(str::to_string),
            line: j.line,
            column: j.column,
            end_line: j.end_line,
            end_column: j.end_column,
            label: j.label.map(str::to_string),
            help: j.help.map(str::to_string),
            rendered: render::human(d, sources),
        }
    }
}

#[pymethods]
impl Diagnostic {
    fn __str__(&self) -> String {
        self.rendered.trim_end().to_string()
    }

    fn __repr__(&self) -> String {
        let place = match (&self.file, self.line, self.column) {
            (Some(f), Some(l), Some(c)) => format!(" at {f}:{l}:{c}"),
            _ => String::new(),
        };
        format!("<Diagnostic {} {}{place}: {}>", self.severity, self.code, self.message)
    }
}
