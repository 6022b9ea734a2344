//! The checks of a table's numbers that several tables share: a fraction
//! in [0, 1], a non-negative finite number. Each reports where the number
//! is and returns a value the resolution can go on with.

use super::Cx;
use crate::diag::{Code, Diagnostic};
use crate::source::FileId;
use crate::tables::{self, Spanned};

/// A value that must be in [0, 1]; reported and clamped otherwise.
pub(super) fn fraction(cx: &mut Cx<'_>, file: FileId, v: &Spanned<f64>, what: &str) -> f64 {
    let x = *v.get_ref();
    if !(0.0..=1.0).contains(&x) {
        cx.report(
            Diagnostic::new(Code::Intensity, format!("{what} {x} is outside [0, 1]"))
                .at(tables::span_of(file, v))
                .label("not in [0, 1]")
                .help("weights and intensities are fractions between 0 and 1"),
        );
    }
    x.clamp(0.0, 1.0)
}

/// A value that must be finite and >= 0; reported and replaced by 0 otherwise.
pub(super) fn non_negative(cx: &mut Cx<'_>, file: FileId, v: &Spanned<f64>, what: &str) -> f64 {
    let x = *v.get_ref();
    if x.is_finite() && x >= 0.0 {
        return x;
    }
    cx.report(
        Diagnostic::new(Code::OutOfRange, format!("{what} {x} is negative or not finite"))
            .at(tables::span_of(file, v))
            .label("must be >= 0"),
    );
    0.0
}
