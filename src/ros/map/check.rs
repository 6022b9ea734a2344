//! The checks of a mapping against the profile: channels of the right
//! kind, symbols of their channel, ROS topic names, settings in range.

use crate::diag::{Code, Diagnostic};
use crate::model::{ChannelKind, Model};
use crate::source::FileId;
use crate::tables;

use super::super::mapfile::Text;

/// Checking names against the profile.
pub(super) struct Check<'a> {
    pub(super) file: FileId,
    pub(super) model: &'a Model,
    pub(super) diags: &'a mut Vec<Diagnostic>,
}

impl Check<'_> {
    pub(super) fn report(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    /// A ROS topic name: absolute (`/a/b`), relative to the node's
    /// namespace (`a/b`) or private (`~/a`), each part a word; `{id}` in
    /// per-id ones, for the tracked id.
    pub(super) fn topic(&mut self, topic: &Text, per_id: bool) {
        let name = topic.get_ref();
        let bare = name.replace("{id}", "x");
        let word = |w: &str| {
            w.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && w.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        };
        let rest = bare
            .strip_prefix("~/")
            .or_else(|| bare.strip_prefix('/'))
            .unwrap_or(&bare);
        let problem = if rest.is_empty() || !rest.split('/').all(word) || bare.contains("__") {
            Some("is not a ROS topic name (`/humans/persons/tracked`, `humans/persons/tracked` or `~/trace`)")
        } else if per_id && !name.contains("{id}") {
            Some("needs `{id}` where the tracked id goes (`/humans/faces/{id}/expression`)")
        } else if !per_id && name.contains("{id}") {
            Some("is one topic, not one per id: it takes no `{id}`")
        } else {
            None
        };
        if let Some(p) = problem {
            self.report(
                Diagnostic::new(Code::UnknownName, format!("topic `{name}` {p}")).at(tables::span_of(self.file, topic)),
            );
        }
    }

    /// A setting of at least 0 and at most `max` (seconds, or an
    /// intensity), or its default when absent.
    pub(super) fn seconds(&mut self, value: Option<&tables::Spanned<f64>>, default: f64, max: f64) -> f64 {
        let Some(v) = value else { return default };
        let x = *v.get_ref();
        if x.is_finite() && (0.0..=max).contains(&x) {
            return x;
        }
        let range = if max < f64::MAX {
            format!("from 0 to {max}")
        } else {
            "0 or more".to_string()
        };
        self.report(
            Diagnostic::new(Code::OutOfRange, format!("`{x}` is not {range}")).at(tables::span_of(self.file, v)),
        );
        default
    }

    /// A channel of the profile of the wanted kind.
    pub(super) fn channel(&mut self, name: &Text, ok: impl Fn(&ChannelKind) -> bool, wanted: &str) {
        let span = tables::span_of(self.file, name);
        match self
            .model
            .channel_by_name(name.get_ref())
            .and_then(|c| self.model.channel(c))
        {
            Some(c) if ok(&c.kind) => {}
            Some(c) => self.report(
                Diagnostic::new(
                    Code::TypeMismatch,
                    format!(
                        "channel `{}` is {}, not {wanted} channel",
                        name.get_ref(),
                        c.kind.type_name()
                    ),
                )
                .at(span),
            ),
            None => self.report(
                Diagnostic::new(Code::UnknownName, format!("unknown channel `{}`", name.get_ref()))
                    .at(span)
                    .label("not a channel of the profile")
                    .did_you_mean(
                        span,
                        name.get_ref(),
                        self.model.channels().iter().map(|c| c.name.as_str()),
                    ),
            ),
        }
    }

    /// A symbol of a symbol channel.
    pub(super) fn symbol(&mut self, channel: &Text, symbol: &Text) {
        let Some(c) = self
            .model
            .channel_by_name(channel.get_ref())
            .and_then(|c| self.model.channel(c))
        else {
            self.channel(channel, |_| true, "a symbol");
            return;
        };
        let ChannelKind::Symbol(values) = &c.kind else {
            self.channel(channel, |k| matches!(k, ChannelKind::Symbol(_)), "a symbol");
            return;
        };
        if !values.iter().any(|v| v == symbol.get_ref()) {
            let span = tables::span_of(self.file, symbol);
            self.report(
                Diagnostic::new(
                    Code::UnknownName,
                    format!("unknown symbol `{}` for channel `{}`", symbol.get_ref(), c.name),
                )
                .at(span)
                .did_you_mean(span, symbol.get_ref(), values.iter().map(String::as_str))
                .or_help(format!("`{}` takes {}", c.name, values.join(", "))),
            );
        }
    }
}
