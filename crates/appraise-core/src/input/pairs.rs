//! Frames that do not come as JSON text: key and value pairs from an
//! embedder's own data (a Python dict, a game's percept struct). The same
//! keys, the same value check ([`admit`]) and the same messages as a JSON
//! line, but no columns: there is no text to point into.

use super::admit::{Raw, admit};
use super::frames::{Decoder, FrameError};
use super::keys::Field;
use crate::diag::suggest;
use crate::engine::{Frame, Slot};
use crate::model::ChannelKind;

/// What `t` takes: a number of seconds, at least 0.
const SECONDS: ChannelKind = ChannelKind::Number {
    unit: None,
    min: 0.0,
    max: f64::INFINITY,
};

impl Decoder {
    /// Decode a frame given as `(key, value)` pairs into `frame`, as
    /// [`Decoder::decode`] decodes a line: `t`, channels by name, the keys
    /// this decoder skips; an unknown key, a key given twice or a value
    /// its channel refuses is an error naming the field. Returns the
    /// frame's `t` if it gave one.
    pub fn decode_pairs<'a, K: AsRef<str>>(
        &self,
        pairs: impl IntoIterator<Item = (K, Raw<'a>)>,
        frame: &mut Frame,
    ) -> Result<Option<f64>, FrameError> {
        frame.clear();
        let generation = {
            let mut s = self.scratch.borrow_mut();
            s.generation += 1;
            s.field = None;
            s.generation
        };
        let mut t = None;
        for (key, raw) in pairs {
            let key = key.as_ref();
            let field = |message: String| FrameError::new(Some(key.to_string()), message);
            match self.keys.get(key) {
                Some(Field::Time) => {
                    if t.is_some() {
                        return Err(field("given twice".to_string()));
                    }
                    t = match admit(&SECONDS, raw).map_err(|e| field(e.to_string()))? {
                        Slot::Number(x) => Some(x),
                        _ => return Err(field("time must be a number of seconds".to_string())),
                    };
                }
                Some(Field::Skipped) => {}
                Some(Field::Channel(c)) => {
                    let kind = self.model.channel(c).map(|ch| &ch.kind);
                    let mut s = self.scratch.borrow_mut();
                    match (s.seen.get_mut(c.index()), kind) {
                        (Some(g), _) if *g == generation => return Err(field("given twice".to_string())),
                        (Some(g), Some(kind)) => {
                            *g = generation;
                            let slot = admit(kind, raw).map_err(|e| field(e.to_string()))?;
                            if let Some(to) = frame.slots.get_mut(c.index()) {
                                *to = slot;
                            }
                        }
                        _ => return Err(field("internal: no such channel".to_string())),
                    }
                }
                None => {
                    let channels = self.model.channels.iter().map(|c| c.name.as_str());
                    let hint = suggest::did_you_mean(key, channels)
                        .map(|h| format!("; {h}"))
                        .unwrap_or_default();
                    return Err(FrameError::new(None, format!("unknown channel `{key}`{hint}")));
                }
            }
        }
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::profile::{self, ProfileSource};

    fn decoder() -> (Decoder, Frame) {
        let model = profile::load(ProfileSource::embedded())
            .model
            .expect("the default profile");
        (Decoder::new(Arc::clone(&model)), Frame::new(&model))
    }

    /// Pairs decode to the slots the same frame as JSON decodes to.
    #[test]
    fn pairs_decode_as_the_json_line_does() {
        let (d, mut from_json) = decoder();
        let mut from_pairs = from_json.clone();
        let line = r#"{"t": 1.5, "human_present": true, "distance": 2.1, "looking": "forward", "partner": "p1", "command": null}"#;
        let t = d.decode(line, &mut from_json).expect("valid");
        let pairs = [
            ("t", Raw::Number(1.5)),
            ("human_present", Raw::Bool(true)),
            ("distance", Raw::Number(2.1)),
            ("looking", Raw::Str("forward")),
            ("partner", Raw::Str("p1")),
            ("command", Raw::Null),
        ];
        assert_eq!(d.decode_pairs(pairs, &mut from_pairs).expect("valid"), t);
        assert_eq!(from_pairs.slots, from_json.slots);
    }

    /// Every refusal names its field with the JSON path's words.
    #[test]
    fn pairs_are_refused_with_the_json_words() {
        let (d, mut frame) = decoder();
        let cases: [(&[(&str, Raw<'_>)], &str); 6] = [
            (
                &[("distanse", Raw::Number(1.0))],
                "unknown channel `distanse`; did you mean `distance`?",
            ),
            (
                &[("distance", Raw::Number(-3.0))],
                "field `distance`: -3 is outside the valid range [0, inf]",
            ),
            (&[("looking", Raw::Str("fwd"))], "field `looking`: unknown symbol `fwd`"),
            (
                &[("human_present", Raw::Number(1.0))],
                "field `human_present`: expected true, false or null, found the number 1",
            ),
            (
                &[("t", Raw::Str("x"))],
                "field `t`: expected a number or null, found the string \"x\"",
            ),
            (
                &[("face", Raw::Bool(true)), ("face", Raw::Bool(false))],
                "field `face`: given twice",
            ),
        ];
        for (pairs, want) in cases {
            let got = d
                .decode_pairs(pairs.iter().copied(), &mut frame)
                .expect_err("refused")
                .to_string();
            assert!(got.starts_with(want), "{got:?} does not start with {want:?}");
            let json = pairs
                .iter()
                .map(|(k, v)| format!("{k:?}: {}", json_of(*v)))
                .collect::<Vec<_>>()
                .join(", ");
            let from_line = d
                .decode(&format!("{{{json}}}"), &mut frame)
                .expect_err("refused")
                .to_string();
            assert!(
                from_line.starts_with(want),
                "{from_line:?} does not start with {want:?}"
            );
        }
    }

    fn json_of(v: Raw<'_>) -> String {
        match v {
            Raw::Null => "null".into(),
            Raw::Bool(b) => b.to_string(),
            Raw::Number(x) => x.to_string(),
            Raw::Str(s) => format!("{s:?}"),
            Raw::Other(_) => "[]".into(),
        }
    }
}
