//! Hovers: what a property means, and what the profile says of the name
//! under the cursor (a motive, a channel, a symbol, an emotion word, a zone).

use lsp_types::{Hover, HoverContents, HoverParams, MarkupContent, MarkupKind};

use super::Server;
use super::text;
use crate::model::{Change, ChannelKind, Model};

/// What each property means, for hovers.
pub(super) const PROPERTIES: &[(&str, &str)] = &[
    (
        "type",
        "`event` (S changes by steps per tick) or `time` (by rates per second)",
    ),
    ("triggering", "when an idle motive engages (S = initial)"),
    ("satisfying", "when S rises (by pos_step, pos_rate or on_satisfy)"),
    (
        "dissatisfying",
        "when S falls (default: whenever satisfying does not hold)",
    ),
    (
        "release",
        "when an engaged motive disengages (default: when triggering is false)",
    ),
    ("initial", "S when the motive engages"),
    ("max", "satisfied at or above this S"),
    ("min", "abandoned at or below this S"),
    ("pos_step", "S added per tick while satisfying"),
    ("neg_step", "S added per tick while dissatisfying (negative)"),
    ("pos_rate", "S added per second while satisfying (`0.05/s`)"),
    ("neg_rate", "S added per second while dissatisfying (`-0.02/s`)"),
    ("on_satisfy", "`set X`: S jumps to X when satisfying"),
    ("on_dissatisfy", "`set X`: S jumps to X when dissatisfying"),
    (
        "once",
        "`once per CHANNEL`: satisfied once per value of that id channel",
    ),
];

fn markdown(value: String) -> Hover {
    Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value,
        }),
        range: None,
    }
}

fn change(c: Change) -> String {
    match c {
        Change::Step(x) => format!("{x:+} per tick"),
        Change::Rate(x) => format!("{x:+}/s"),
        Change::Set(x) => format!("set {x}"),
    }
}

/// What the word under the cursor is.
pub(super) fn hover(server: &Server, p: HoverParams) -> Option<Hover> {
    let uri = &p.text_document_position_params.text_document.uri;
    let text = server.text(uri).unwrap_or_default();
    let at = text::offset(&text, p.text_document_position_params.position, server.encoding());
    let (_, _, word) = text::word_at(&text, at)?;
    if let Some((_, meaning)) = PROPERTIES.iter().find(|(k, _)| *k == word) {
        return Some(markdown(format!("**{word}**: {meaning}")));
    }
    let model = server.model(uri)?;
    describe(&model, word).map(markdown)
}

fn describe(model: &Model, word: &str) -> Option<String> {
    if let Some(id) = model.motive_by_name(word) {
        let m = model.motives().get(id.index())?;
        let group = m
            .group
            .and_then(|g| model.groups().get(g))
            .map(|g| format!(", in group `{}`", g.name));
        let bound = |x: f64| if x.is_finite() { format!("{x}") } else { "none".into() };
        return Some(format!(
            "**motive {word}** — priority {} of {}{}\n\n| initial | min | max | satisfying | dissatisfying |\n| --- | --- | --- | --- | --- |\n| {} | {} | {} | {} | {} |",
            id.index() + 1,
            model.motives().len(),
            group.unwrap_or_default(),
            m.initial,
            bound(m.min),
            bound(m.max),
            change(m.on_satisfy),
            change(m.on_dissatisfy),
        ));
    }
    if let Some(id) = model.channel_by_name(word) {
        let c = model.channel(id)?;
        let mut s = format!("**channel {word}**: {}", c.kind.type_name());
        match &c.kind {
            ChannelKind::Number { unit, min, max } => {
                s.push_str(&format!(
                    " in [{min}, {max}]{}",
                    unit.map(|u| format!(" {}", u.as_str())).unwrap_or_default()
                ));
            }
            ChannelKind::Symbol(values) => {
                let list: Vec<String> = values
                    .iter()
                    .enumerate()
                    .map(|(i, v)| match c.intensity.as_ref().and_then(|t| t.get(i)) {
                        Some(x) => format!("`{v}` ({x})"),
                        None => format!("`{v}`"),
                    })
                    .collect();
                s.push_str(&format!(" — {}", list.join(", ")));
            }
            _ => {}
        }
        if let Some(h) = c.hold {
            s.push_str(&format!("; held {h} s"));
        }
        return Some(s);
    }
    if let Some(id) = model.space().id(word) {
        let angle = model.space().angle(id)?;
        let lower = model.space().lower_edge(id)?;
        return Some(format!(
            "**{word}**: at {angle}° on the circumplex, its sector starts at {lower:.2}°"
        ));
    }
    if let Some(z) = model.arousal().zones.iter().find(|z| z.name == word) {
        return Some(format!(
            "**zone {word}**: below {} m; stimulus weight {}, zone weight {}, zone intensity {}",
            z.below, z.stimulus_weight, z.zone_weight, z.zone_intensity
        ));
    }
    for c in model.channels() {
        if let ChannelKind::Symbol(values) = &c.kind {
            if values.iter().any(|v| v == word) {
                return Some(format!("**{word}**: a value of channel `{}`", c.name));
            }
        }
    }
    None
}
