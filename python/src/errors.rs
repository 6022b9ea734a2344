//! The exceptions: `AppraiseError` and below it `ProfileError` (a profile
//! that does not load, with its diagnostics) and `FrameError` (a frame that
//! was refused, with its field and the words `appraise run` prints);
//! `FrameWarning` for a frame skipped by a run that is not strict.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::PyList;

use appraise_core::input::FrameError as CoreFrameError;

create_exception!(
    appraise,
    AppraiseError,
    PyException,
    "The base of appraise's own exceptions."
);
create_exception!(
    appraise,
    ProfileError,
    AppraiseError,
    "A profile that does not load: `.diagnostics` are `check`'s diagnostics (errors and warnings, by position)."
);
create_exception!(
    appraise,
    FrameError,
    AppraiseError,
    "A frame that was refused: `.field` (or None), `.message`, `.line` (in a recording, from 1, or None), `.column` (from 1, or None); the agent is as it was."
);
create_exception!(
    appraise,
    FrameWarning,
    PyUserWarning,
    "A frame skipped by a run that is not strict, worded as `appraise run` reports it (`line N: ...`)."
);

/// Where a bad line of a run is, as `appraise run` says it: the file's
/// name with line and column (`frames.jsonl:3:12`), or, for frames given
/// as a list, `line 3, column 12`.
pub(crate) fn place(file: Option<&str>, line: u64, column: Option<usize>) -> String {
    match (file, column) {
        (Some(f), Some(c)) => format!("{f}:{line}:{c}"),
        (Some(f), None) => format!("{f}:{line}"),
        (None, Some(c)) => format!("line {line}, column {c}"),
        (None, None) => format!("line {line}"),
    }
}

/// A `FrameError` for a refused frame, at `line` of a recording (`file`,
/// when it is one) when it came from one.
pub(crate) fn frame_error(py: Python<'_>, e: &CoreFrameError, file: Option<&str>, line: Option<u64>) -> PyErr {
    let text = match line {
        Some(n) => format!("{}: {e}", place(file, n, e.column)),
        None => e.to_string(),
    };
    let err = FrameError::new_err(in_python(&text));
    let value = err.value(py);
    // An unknown channel is at fault by its key, which the core's words
    // name (they do not say "field", as the key is none of the profile's).
    let field = e.field.clone().or_else(|| {
        let rest = e.message.strip_prefix("unknown channel `")?;
        rest.split('`').next().map(str::to_string)
    });
    // Setting attributes on a fresh exception cannot fail but for memory.
    let _ = value.setattr("field", field);
    let _ = value.setattr("message", in_python(&e.message));
    let _ = value.setattr("line", line);
    let _ = value.setattr("column", e.column);
    err
}

/// A `FrameError` for a line that is not text (too long, not UTF-8).
pub(crate) fn line_error(py: Python<'_>, message: String, file: Option<&str>, line: u64) -> PyErr {
    let err = FrameError::new_err(format!("{}: {message}", place(file, line, None)));
    let value = err.value(py);
    let _ = value.setattr("field", py.None());
    let _ = value.setattr("message", message);
    let _ = value.setattr("line", line);
    let _ = value.setattr("column", py.None());
    err
}

/// A `ProfileError` carrying its diagnostics.
pub(crate) fn profile_error(py: Python<'_>, summary: String, diagnostics: Bound<'_, PyList>) -> PyErr {
    let err = ProfileError::new_err(summary);
    let _ = err.value(py).setattr("diagnostics", diagnostics);
    err
}

/// Warn with a `FrameWarning` attributed to the Python line that called
/// into the engine (level 1: from native code, that is the caller's
/// frame), so that `filterwarnings(module=...)` and the once-per-line
/// registry work as for a warning raised in Python.
pub(crate) fn warn(py: Python<'_>, text: &str) -> PyResult<()> {
    let category = py.get_type::<FrameWarning>();
    py.import("warnings")?
        .call_method1("warn", (in_python(text), category, 1))?;
    Ok(())
}

/// The core's words as Python says them: the setting `run --max-gap` is
/// the keyword `max_gap` here.
fn in_python(words: &str) -> String {
    words.replace("--max-gap", "max_gap")
}
