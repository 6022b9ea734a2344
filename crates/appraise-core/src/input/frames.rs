//! Decoding one JSON object into a [`Frame`] of the profile's channels.
//!
//! Decoding goes straight from the JSON text into the frame's slots through
//! serde seeds: keys are matched against a name table built once per model,
//! symbols against their channel's values, ids are hashed; nothing is
//! allocated per frame unless a key or string contains escapes. Any problem
//! names the field and leaves the caller's state untouched (the frame is
//! scratch space). A plain frame, nearly every recorded one, is first
//! scanned without serde (`input::plain`), to the same result.

use std::cell::RefCell;
use std::fmt;
use std::sync::Arc;

use serde::de::{self, DeserializeSeed, MapAccess, Visitor};

use super::admit::{Raw, admit};
use super::plain::Keys;
use crate::diag::suggest;
use crate::engine::{Frame, Slot};
use crate::model::{ChannelId, ChannelKind, Model};

/// Why a frame was rejected.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameError {
    /// The field at fault, if one is.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
    /// Part of a run already reported once (a clock that jumped): count
    /// it, do not print it again.
    pub quiet: bool,
}

impl FrameError {
    /// An error about `field` (or the frame, with `None`).
    pub fn new(field: Option<String>, message: impl Into<String>) -> Self {
        FrameError {
            field,
            message: message.into(),
            quiet: false,
        }
    }

    /// Mark as already reported.
    pub fn quiet(mut self, quiet: bool) -> Self {
        self.quiet = quiet;
        self
    }
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.field {
            Some(field) => write!(f, "field `{field}`: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// Decodes frames for one model.
pub struct Decoder {
    pub(super) model: Arc<Model>,
    /// What each key is: `t`, a channel, or a key passed over (the agent
    /// key and `end` of a stream of many agents, read by [`super::route`]).
    pub(super) keys: Keys,
    /// Per channel: the generation of the frame that last set it (duplicate
    /// keys), and the field being decoded (for error messages).
    pub(super) scratch: RefCell<Scratch>,
}

pub(super) struct Scratch {
    pub(super) seen: Vec<u64>,
    pub(super) generation: u64,
    pub(super) field: Option<Field>,
    /// The key entries met at each place of the plain frames scanned
    /// (`NO_ENTRY` in `input::plain` for a key not in the table): the keys
    /// the scanner expects there next. A stale or partly learnt place only
    /// costs a miss.
    pub(super) order: Vec<u32>,
}

#[derive(Clone, Copy)]
pub(super) enum Field {
    Time,
    Channel(ChannelId),
    Skipped,
}

impl Decoder {
    /// A decoder for a model's channels.
    pub fn new(model: Arc<Model>) -> Self {
        let mut keys = Keys::default();
        keys.insert(crate::vocab::TIME_KEY, Field::Time);
        for (i, c) in model.channels.iter().enumerate() {
            keys.insert(&c.name, Field::Channel(ChannelId(i as u16)));
        }
        let scratch = Scratch {
            seen: vec![0; model.channels.len()],
            generation: 0,
            field: None,
            order: Vec::new(),
        };
        Decoder {
            model,
            keys,
            scratch: RefCell::new(scratch),
        }
    }

    /// This decoder passing over these keys (but those that name channels).
    pub fn skipping(mut self, keys: &[String]) -> Self {
        for k in keys {
            self.keys.insert(k, Field::Skipped);
        }
        self
    }

    /// Decode one line into `frame`. Returns the frame's `t` if it gave one.
    pub fn decode(&self, line: &str, frame: &mut Frame) -> Result<Option<f64>, FrameError> {
        match self.decode_plain(line, frame) {
            Some(t) => Ok(t),
            None => self.decode_general(line, frame),
        }
    }

    /// [`Decoder::decode`] through serde alone, without the plain-frame
    /// path: the definition that path is held to.
    pub fn decode_general(&self, line: &str, frame: &mut Frame) -> Result<Option<f64>, FrameError> {
        frame.clear();
        {
            let mut s = self.scratch.borrow_mut();
            s.generation += 1;
            s.field = None;
        }
        let mut de = serde_json::Deserializer::from_str(line);
        let result = FrameSeed { decoder: self, frame }
            .deserialize(&mut de)
            .and_then(|t| de.end().map(|()| t));
        result.map_err(|e| self.error(&e))
    }

    /// Whether the last decoded line gave channel `c` (a value or `null`):
    /// what an update changes when percepts are sampled and held.
    pub fn set_in_last(&self, c: ChannelId) -> bool {
        let s = self.scratch.borrow();
        s.seen.get(c.index()) == Some(&s.generation)
    }

    fn error(&self, e: &serde_json::Error) -> FrameError {
        let field = self.scratch.borrow().field.map(|f| match f {
            Field::Time => "t".to_string(),
            Field::Channel(c) => self.model.channel(c).map_or_else(String::new, |ch| ch.name.clone()),
            Field::Skipped => String::new(),
        });
        let text = match e.classify() {
            serde_json::error::Category::Syntax | serde_json::error::Category::Eof => format!("not valid JSON: {e}"),
            _ => e.to_string(),
        };
        // serde_json appends " at line 1 column N"; the column is useful, the line is not.
        let message = match text.rfind(" at line ") {
            Some(i) => {
                let column = text.get(i..).and_then(|t| t.rsplit(' ').next()).unwrap_or("");
                format!("{} (column {column})", text.get(..i).unwrap_or(&text))
            }
            None => text,
        };
        FrameError::new(field, message)
    }
}

struct FrameSeed<'a> {
    decoder: &'a Decoder,
    frame: &'a mut Frame,
}

impl<'de> DeserializeSeed<'de> for FrameSeed<'_> {
    type Value = Option<f64>;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for FrameSeed<'_> {
    type Value = Option<f64>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON object of percepts")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut t = None;
        loop {
            // A bad key is not the previous field's fault.
            self.decoder.scratch.borrow_mut().field = None;
            let Some(field) = map.next_key_seed(KeySeed(self.decoder))? else {
                break;
            };
            self.decoder.scratch.borrow_mut().field = Some(field);
            match field {
                Field::Time => {
                    if t.is_some() {
                        return Err(de::Error::custom("given twice"));
                    }
                    let v = map.next_value_seed(ValueSeed { kind: &NUMBER })?;
                    t = match v {
                        Slot::Number(x) => Some(x),
                        _ => return Err(de::Error::custom("time must be a number of seconds")),
                    };
                }
                Field::Skipped => {
                    map.next_value::<de::IgnoredAny>()?;
                }
                Field::Channel(c) => {
                    let ch = self
                        .decoder
                        .model
                        .channel(c)
                        .ok_or_else(|| de::Error::custom("internal: no such channel"))?;
                    let v = map.next_value_seed(ValueSeed { kind: &ch.kind })?;
                    if let Some(slot) = self.frame.slots.get_mut(c.index()) {
                        *slot = v;
                    }
                }
            }
        }
        self.decoder.scratch.borrow_mut().field = None;
        Ok(t)
    }
}

const NUMBER: ChannelKind = ChannelKind::Number {
    unit: None,
    min: 0.0,
    max: f64::INFINITY,
};

struct KeySeed<'a>(&'a Decoder);

impl<'de> DeserializeSeed<'de> for KeySeed<'_> {
    type Value = Field;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Field, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for KeySeed<'_> {
    type Value = Field;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a channel name")
    }

    fn visit_str<E: de::Error>(self, key: &str) -> Result<Field, E> {
        let c = match self.0.keys.get(key) {
            Some(Field::Channel(c)) => c,
            Some(other) => return Ok(other),
            None => {
                let channels = self.0.model.channels.iter().map(|c| c.name.as_str());
                let hint = suggest::did_you_mean(key, channels)
                    .map(|h| format!("; {h}"))
                    .unwrap_or_default();
                return Err(E::custom(format!("unknown channel `{key}`{hint}")));
            }
        };
        let mut s = self.0.scratch.borrow_mut();
        let generation = s.generation;
        match s.seen.get_mut(c.index()) {
            Some(g) if *g == generation => {
                s.field = Some(Field::Channel(c));
                Err(E::custom("given twice"))
            }
            Some(g) => {
                *g = generation;
                Ok(Field::Channel(c))
            }
            None => Err(E::custom("internal: no such channel")),
        }
    }
}

struct ValueSeed<'a> {
    /// The channel's kind: its type and, for a number, its range.
    kind: &'a ChannelKind,
}

impl<'de> DeserializeSeed<'de> for ValueSeed<'_> {
    type Value = Slot;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Slot, D::Error> {
        d.deserialize_any(self)
    }
}

impl ValueSeed<'_> {
    /// The one check ([`admit`]), in serde's error type.
    fn admit<E: de::Error>(&self, raw: Raw<'_>) -> Result<Slot, E> {
        admit(self.kind, raw).map_err(E::custom)
    }
}

impl<'de> Visitor<'de> for ValueSeed<'_> {
    type Value = Slot;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a percept value")
    }

    fn visit_unit<E: de::Error>(self) -> Result<Slot, E> {
        Ok(Slot::Absent)
    }

    fn visit_bool<E: de::Error>(self, b: bool) -> Result<Slot, E> {
        self.admit(Raw::Bool(b))
    }

    fn visit_f64<E: de::Error>(self, x: f64) -> Result<Slot, E> {
        self.admit(Raw::Number(x))
    }

    fn visit_i64<E: de::Error>(self, x: i64) -> Result<Slot, E> {
        self.admit(Raw::Number(x as f64))
    }

    fn visit_u64<E: de::Error>(self, x: u64) -> Result<Slot, E> {
        self.admit(Raw::Number(x as f64))
    }

    fn visit_str<E: de::Error>(self, s: &str) -> Result<Slot, E> {
        self.admit(Raw::Str(s))
    }

    fn visit_seq<A: de::SeqAccess<'de>>(self, _: A) -> Result<Slot, A::Error> {
        self.admit(Raw::Other("an array"))
    }

    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Slot, A::Error> {
        self.admit(Raw::Other("an object"))
    }
}
