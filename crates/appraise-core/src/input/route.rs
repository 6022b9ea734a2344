//! Which agent a line of a many-agent stream is for: its agent key (a
//! string, `"agent": "npc42"` by default), and whether it ends the agent
//! (`"end": true`). Only those two keys are read; the rest of the line is
//! the agent's frame, decoded by its own session.

use std::borrow::Cow;
use std::fmt;

use serde::de::{self, DeserializeSeed, IgnoredAny, MapAccess, Visitor};

use super::FrameError;
use super::scan::{self, Value};

/// Where a line goes.
#[derive(Debug, Clone, PartialEq)]
pub struct Route<'a> {
    /// The agent's id.
    pub agent: Cow<'a, str>,
    /// The line ends the agent (its state is dropped; the id may start afresh).
    pub end: bool,
}

/// Longest agent id, in bytes.
pub const MAX_AGENT_ID: usize = 256;

/// Read the agent key (and `end`) of a line. `end_key` is `None` when a
/// channel of the profile is called `end`: then the line cannot end its agent.
pub fn route<'a>(line: &'a str, key: &str, end_key: Option<&str>) -> Result<Route<'a>, FrameError> {
    match plain(line, key, end_key) {
        Some(found) => checked(found, key),
        None => route_general(line, key, end_key),
    }
}

/// [`route`] through serde alone, without the plain-line path: the
/// definition that path is held to.
pub fn route_general<'a>(line: &'a str, key: &str, end_key: Option<&str>) -> Result<Route<'a>, FrameError> {
    let mut de = serde_json::Deserializer::from_str(line);
    let found = RouteSeed { key, end_key }
        .deserialize(&mut de)
        .and_then(|r| de.end().map(|()| r))
        .map_err(|e| refused(line, key, &e))?;
    checked(found, key)
}

/// Why serde refused a line: a syntax error is the JSON's, at its column
/// and in the field it stopped in (as one agent's decoder says it); any
/// other is the agent key's.
fn refused(line: &str, key: &str, e: &serde_json::Error) -> FrameError {
    let text = e.to_string();
    let text = text
        .rfind(" at line ")
        .map_or(text.as_str(), |i| text.get(..i).unwrap_or(""));
    let words = super::frames::plain_words(text);
    let syntax = matches!(
        e.classify(),
        serde_json::error::Category::Syntax | serde_json::error::Category::Eof
    );
    if !syntax {
        return FrameError::new(Some(key.to_string()), words);
    }
    let err = FrameError::new(field_at(line, e.column()), format!("not valid JSON: {words}"));
    match super::frames::char_column(line, e.column()) {
        Some(c) => err.at_column(c),
        None => err,
    }
}

/// The key whose value the JSON stopped making sense in, at serde's
/// 1-based byte `column`: the last `"key":` before it, unless a `,` ended
/// that value first.
fn field_at(line: &str, column: usize) -> Option<String> {
    let before = line.get(..column.saturating_sub(1).min(line.len()))?;
    let colon = before.rfind("\":")?;
    if before.get(colon..)?.contains(',') {
        return None;
    }
    let open = before.get(..colon)?.rfind('"')?;
    Some(before.get(open + 1..colon)?.to_string())
}

/// The agent and `end` of a plain line ([`scan`]), as serde reads them;
/// `None` leaves the line to serde, which decides anything unusual.
fn plain<'a>(line: &'a str, key: &str, end_key: Option<&str>) -> Option<(Option<Cow<'a, str>>, bool)> {
    let (mut agent, mut end) = (None, false);
    let plain = scan::members(line, |k, v| {
        if k == key {
            match v {
                Value::Str(id) if agent.is_none() => agent = Some(Cow::Borrowed(id)),
                _ => return false,
            }
        } else if Some(k) == end_key {
            match v {
                Value::Bool(b) => end = b,
                _ => return false,
            }
        }
        true
    });
    plain.then_some((agent, end))
}

fn checked<'a>(found: (Option<Cow<'a, str>>, bool), key: &str) -> Result<Route<'a>, FrameError> {
    match found {
        (Some(agent), end) => check_id(&agent, key).map(|()| Route { agent, end }),
        (None, _) => Err(FrameError::new(Some(key.to_string()), format!("no `{key}`: {UNNAMED}"))),
    }
}

/// Whether `id` (the value of agent key `key`) can name an agent: 1 to
/// [`MAX_AGENT_ID`] bytes.
pub fn check_id(id: &str, key: &str) -> Result<(), FrameError> {
    if id.is_empty() || id.len() > MAX_AGENT_ID {
        return Err(FrameError::new(
            Some(key.to_string()),
            format!("an agent id is 1 to {MAX_AGENT_ID} bytes"),
        ));
    }
    Ok(())
}

/// Why a line without its agent key is refused.
const UNNAMED: &str = "in a stream of many agents every line names its agent";

/// Whether a line was refused for naming no agent (a one-agent recording
/// read as many agents says so on every line).
pub fn names_no_agent(e: &FrameError) -> bool {
    e.message.starts_with("no `") && e.message.ends_with(UNNAMED)
}

struct RouteSeed<'k> {
    key: &'k str,
    end_key: Option<&'k str>,
}

impl<'de> DeserializeSeed<'de> for RouteSeed<'_> {
    type Value = (Option<Cow<'de, str>>, bool);
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for RouteSeed<'_> {
    type Value = (Option<Cow<'de, str>>, bool);

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON object of percepts")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let (mut agent, mut end) = (None, false);
        while let Some(Id(k)) = map.next_key::<Id<'de>>()? {
            if k == self.key {
                if agent.is_some() {
                    return Err(de::Error::custom("given twice"));
                }
                agent = Some(map.next_value::<Id<'de>>()?.0);
            } else if Some(k.as_ref()) == self.end_key {
                end = map.next_value::<bool>()?;
            } else {
                map.next_value::<IgnoredAny>()?;
            }
        }
        Ok((agent, end))
    }
}

/// A string, borrowed from the line when it has no escapes (serde's own
/// `Cow<str>` always copies).
struct Id<'de>(Cow<'de, str>);

impl<'de> serde::Deserialize<'de> for Id<'de> {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Id<'de>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an agent id string")
            }
            fn visit_borrowed_str<E: de::Error>(self, v: &'de str) -> Result<Id<'de>, E> {
                Ok(Id(Cow::Borrowed(v)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Id<'de>, E> {
                Ok(Id(Cow::Owned(v.to_string())))
            }
        }
        d.deserialize_str(V)
    }
}
