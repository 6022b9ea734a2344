//! Limits checked before parsing, so that no input can exhaust the stack or
//! memory of the recursive-descent parser.

use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};

/// Deepest nesting of `(` and `{` accepted.
pub const MAX_NESTING: usize = 32;

/// Reject files that are too large or nest too deeply. Brackets inside
/// comments are skipped; the scan is linear and allocation-free.
pub(super) fn check(file: FileId, text: &str) -> Result<(), Diagnostic> {
    crate::files::check_size(text)?;
    let mut depth = 0usize;
    let mut in_comment = false;
    let mut prev = '\0';
    for (i, c) in text.char_indices() {
        match c {
            '\n' => in_comment = false,
            '/' if prev == '/' => in_comment = true,
            '(' | '{' if !in_comment => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(
                        Diagnostic::new(Code::Limit, format!("nesting deeper than {MAX_NESTING} levels"))
                            .at(Span::new(file, i, i + 1))
                            .label("too deep")
                            .help("split the condition into simpler parts"),
                    );
                }
            }
            ')' | '}' if !in_comment => depth = depth.saturating_sub(1),
            _ => {}
        }
        prev = if c == '/' && prev == '/' { '\0' } else { c };
    }
    Ok(())
}
