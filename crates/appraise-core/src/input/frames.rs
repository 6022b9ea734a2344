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
use super::keys::{Field, Keys};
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
    /// Passed over by the clock (a stamp off the session's timeline),
    /// which counts it toward a resynchronisation; any other refused
    /// frame changed nothing.
    pub passed_over: bool,
    /// Where in the line, 1-based, in characters: the start of the value
    /// at fault, or where the JSON stopped making sense (none for a frame
    /// that did not come as text).
    pub column: Option<usize>,
}

impl FrameError {
    /// An error about `field` (or the frame, with `None`).
    pub fn new(field: Option<String>, message: impl Into<String>) -> Self {
        FrameError {
            field,
            message: message.into(),
            quiet: false,
            passed_over: false,
            column: None,
        }
    }

    /// At this column of its line (1-based, in characters).
    pub fn at_column(mut self, column: usize) -> Self {
        self.column = Some(column);
        self
    }

    /// Mark as passed over by the clock.
    pub fn passed_over(mut self) -> Self {
        self.passed_over = true;
        self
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
        result.map_err(|e| self.error(line, &e))
    }

    /// Whether the last decoded line gave channel `c` (a value or `null`):
    /// what an update changes when percepts are sampled and held.
    pub fn set_in_last(&self, c: ChannelId) -> bool {
        let s = self.scratch.borrow();
        s.seen.get(c.index()) == Some(&s.generation)
    }

    fn error(&self, line: &str, e: &serde_json::Error) -> FrameError {
        let field = self.scratch.borrow().field.map(|f| match f {
            Field::Time => "t".to_string(),
            Field::Channel(c) => self.model.channel(c).map_or_else(String::new, |ch| ch.name.clone()),
            Field::Skipped => String::new(),
        });
        // serde_json appends " at line 1 column N": the line is ours to say.
        let text = e.to_string();
        let text = text.rfind(" at line ").and_then(|i| text.get(..i)).unwrap_or(&text);
        let syntax = matches!(
            e.classify(),
            serde_json::error::Category::Syntax | serde_json::error::Category::Eof
        );
        let message = if syntax {
            format!("not valid JSON: {}", plain_words(text))
        } else {
            plain_words(text)
        };
        // A value's error points at the value; serde's column is where it
        // stopped reading (past the value), and a syntax error's is the
        // character it stopped at. Columns count characters, from 1.
        let unknown = message
            .strip_prefix("unknown channel `")
            .and_then(|rest| rest.split('`').next());
        let column = match (field.as_deref(), unknown) {
            (Some(name), _) if !syntax && !name.is_empty() => value_column(line, name),
            // An unknown key points at the key.
            (None, Some(key)) => key_column(line, key),
            _ => None,
        }
        .or_else(|| char_column(line, e.column()));
        let err = FrameError::new(field, message);
        match column {
            Some(c) => err.at_column(c),
            None => err,
        }
    }
}

/// serde_json's words for what it expected, in a frame's terms.
pub(super) fn plain_words(text: &str) -> String {
    match text {
        "expected ident" => "expected `true`, `false` or `null` (a frame is one JSON object a line)".to_string(),
        "expected value" => "expected a value".to_string(),
        "key must be a string" => "a key is a string in double quotes".to_string(),
        "trailing characters" => "more text after the frame's object".to_string(),
        "trailing comma" => "a comma before the end of the object".to_string(),
        "EOF while parsing an object" => {
            "the line ends inside the frame's object (is it pretty-printed? a frame is one line)".to_string()
        }
        "EOF while parsing a value" => "the line ends before a value".to_string(),
        "EOF while parsing a string" => "the line ends inside a string".to_string(),
        _ => match text
            .strip_prefix("invalid type: ")
            .and_then(|t| t.split_once(", expected "))
        {
            Some((got, want)) => format!("expected {want}, found {}", unexpected(got)),
            None => text.to_string(),
        },
    }
}

/// serde's name of what came (`sequence`, ``integer `3` ``) as the
/// percept check names it (`an array`, `the number 3`).
fn unexpected(got: &str) -> String {
    let quoted = |prefix: &str| got.strip_prefix(prefix).map(|v| v.trim_matches('`').to_string());
    match got {
        "sequence" => "an array".to_string(),
        "map" => "an object".to_string(),
        "null" | "unit value" => "null".to_string(),
        _ => quoted("integer ")
            .or_else(|| quoted("floating point "))
            .map(|n| format!("the number {n}"))
            .or_else(|| quoted("boolean "))
            .or_else(|| got.strip_prefix("string ").map(|s| format!("the string {s}")))
            .unwrap_or_else(|| got.to_string()),
    }
}

/// The 1-based column, in characters, of byte column `byte_column` (1-based,
/// as serde counts) of a one-line text.
pub(super) fn char_column(line: &str, byte_column: usize) -> Option<usize> {
    let at = byte_column.saturating_sub(1).min(line.len());
    let chars = line.get(..at).map(|s| s.chars().count())?;
    Some(chars + 1)
}

/// The column of the first `"key"` in the line.
fn key_column(line: &str, key: &str) -> Option<usize> {
    let at = line.find(&format!("\"{key}\""))?;
    Some(line.get(..at)?.chars().count() + 1)
}

/// The column where the value of key `name` starts, found as `"name"`, then
/// spaces, a colon and spaces (its last occurrence: a key given twice is
/// at fault the second time). `None` when the key is written with escapes.
fn value_column(line: &str, name: &str) -> Option<usize> {
    let quoted = format!("\"{name}\"");
    let at = line.rfind(&quoted)? + quoted.len();
    let rest = line.get(at..)?;
    let after_colon = rest.trim_start().strip_prefix(':')?;
    let value = at + (rest.len() - after_colon.len()) + (after_colon.len() - after_colon.trim_start().len());
    Some(line.get(..value)?.chars().count() + 1)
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
