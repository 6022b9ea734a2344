//! Name tables with duplicate detection and "did you mean" hints.

use std::collections::HashMap;

use super::{Cx, duplicate};
use crate::source::Span;

/// Names defined so far, in definition order, with their spans.
#[derive(Debug, Default)]
pub(super) struct Names {
    index: HashMap<String, usize>,
    spans: Vec<(String, Span)>,
}

impl Names {
    /// Define `name`; report a duplicate and return `None` if it exists.
    pub(super) fn define(&mut self, cx: &mut Cx<'_>, what: &str, name: &str, span: Span) -> Option<usize> {
        if let Some(&i) = self.index.get(name) {
            let first = self.spans.get(i).map_or(span, |s| s.1);
            cx.report(duplicate(what, name, span, first));
            return None;
        }
        let i = self.spans.len();
        self.index.insert(name.to_string(), i);
        self.spans.push((name.to_string(), span));
        Some(i)
    }

    /// The index of a defined name.
    pub(super) fn get(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }

    /// All names in definition order.
    pub(super) fn iter(&self) -> impl Iterator<Item = &str> {
        self.spans.iter().map(|s| s.0.as_str())
    }
}

/// Whether `name` is a valid identifier of the motive language.
pub(super) fn is_ident(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}
