//! The JSON Schema of a profile's percept frames: what a perception bridge
//! must send, generated from the channels, so it cannot drift from what the
//! frame decoder accepts (unknown keys are refused, `null` clears a value,
//! numbers have their channel's range, symbols their declared values).

use serde_json::{Map, Value, json};

use crate::model::{ChannelKind, Model};
use crate::vocab::TIME_KEY;

/// The schema (JSON Schema 2020-12) of one frame of `model`, pretty-printed.
pub fn frame(model: &Model, origin: &str) -> String {
    let mut properties = Map::new();
    properties.insert(
        TIME_KEY.to_string(),
        json!({
            "description": "Time of the frame in seconds (any origin, non-decreasing, at most 1e11 in size). Without it a frame is one period after the last.",
            "type": "number",
            "minimum": -crate::clock::MAX_TIME,
            "maximum": crate::clock::MAX_TIME,
        }),
    );
    for (i, c) in model.channels.iter().enumerate() {
        let stimulus = model.arousal.stimuli.iter().any(|s| s.channel.index() == i);
        let mut p = Map::new();
        match &c.kind {
            ChannelKind::Bool => {
                p.insert("type".into(), json!(["boolean", "null"]));
            }
            ChannelKind::Number { unit, min, max } => {
                p.insert("type".into(), json!(["number", "null"]));
                if min.is_finite() {
                    p.insert("minimum".into(), json!(min));
                }
                if max.is_finite() {
                    p.insert("maximum".into(), json!(max));
                }
                if let Some(u) = unit {
                    p.insert("x-unit".into(), json!(u.as_str()));
                }
            }
            ChannelKind::Symbol(values) => {
                let mut e: Vec<Value> = values.iter().map(|v| json!(v)).collect();
                e.push(Value::Null);
                p.insert("enum".into(), Value::Array(e));
            }
            ChannelKind::Id => {
                p.insert("type".into(), json!(["string", "null"]));
            }
        }
        let mut text = format!("`{}` channel ({})", c.name, c.kind.type_name());
        if let ChannelKind::Number { unit: Some(u), .. } = &c.kind {
            text.push_str(&format!(", in {}", u.as_str()));
        }
        if stimulus {
            text.push_str("; a stimulus: its values have intensities");
        }
        if let Some(h) = c.hold {
            text.push_str(&format!("; held {h} s under --tick-rate"));
        }
        text.push_str(". null: not perceived.");
        p.insert("description".into(), json!(text));
        let p = Value::Object(p);
        properties.insert(c.name.clone(), p);
    }
    let schema = json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "urn:appraise:percept-frame",
        "title": "appraise percept frame",
        "description": format!(
            "One line of the JSON Lines that `appraise run` reads, for {origin}. A channel left out is not perceived in a whole frame (or keeps its value under --tick-rate)."
        ),
        "type": "object",
        "properties": Value::Object(properties),
        "additionalProperties": false,
    });
    let mut text = serde_json::to_string_pretty(&schema).unwrap_or_default();
    text.push('\n');
    text
}
