//! The one check of a percept value against its channel, for every door:
//! JSON frames (the serde seed and the plain scanner), scenario files and
//! ROS messages. What is refused is refused everywhere, for the same
//! reason; each door words the reason its own way only where it has more
//! to say (a scenario names the channel).

use std::fmt;

use crate::diag::suggest;
use crate::engine::Slot;
use crate::model::ChannelKind;

/// A value as an input carries it, before it meets its channel.
#[derive(Debug, Clone, Copy)]
pub enum Raw<'a> {
    /// `null`: the channel is not perceived.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// A number.
    Number(f64),
    /// A string: a symbol or an id.
    Str(&'a str),
    /// Anything else, named for the message (`an array`, `an object`).
    Other(&'static str),
}

/// Why a value does not fit its channel.
#[derive(Debug, Clone, PartialEq)]
pub enum ValueError {
    /// The wrong type: what the channel takes, and what came.
    Wrong {
        /// What the channel takes (`a number or null`).
        want: String,
        /// What came (`the string "x"`).
        got: String,
    },
    /// A number that is NaN or infinite.
    NotFinite,
    /// A number outside the channel's range.
    OutOfRange {
        /// The number.
        x: f64,
        /// The channel's least value.
        min: f64,
        /// The channel's largest value.
        max: f64,
    },
    /// A string that is none of the channel's symbols.
    UnknownSymbol {
        /// The string.
        got: String,
        /// The channel's symbols, joined by `, `.
        values: String,
        /// A did-you-mean, if one is near.
        hint: Option<String>,
    },
}

impl fmt::Display for ValueError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ValueError::Wrong { want, got } => write!(f, "expected {want}, found {got}"),
            ValueError::NotFinite => f.write_str("number is not finite"),
            ValueError::OutOfRange { x, min, max } => write!(f, "{x} is outside the valid range [{min}, {max}]"),
            ValueError::UnknownSymbol { got, values, hint } => {
                write!(f, "unknown symbol `{got}` (expected one of {values})")?;
                match hint {
                    Some(h) => write!(f, "; {h}"),
                    None => Ok(()),
                }
            }
        }
    }
}

/// The slot a value fills in a channel of this kind, or why it cannot.
pub fn admit(kind: &ChannelKind, raw: Raw<'_>) -> Result<Slot, ValueError> {
    let wrong = |got: String| ValueError::Wrong {
        want: match kind {
            ChannelKind::Bool => "true, false or null".to_string(),
            ChannelKind::Number { .. } => "a number or null".to_string(),
            ChannelKind::Symbol(values) => format!("one of {} or null", values.join(", ")),
            ChannelKind::Id => "an id string or null".to_string(),
        },
        got,
    };
    match (raw, kind) {
        (Raw::Null, _) => Ok(Slot::Absent),
        (Raw::Bool(b), ChannelKind::Bool) => Ok(Slot::Bool(b)),
        (Raw::Number(x), ChannelKind::Number { min, max, .. }) => {
            if !x.is_finite() {
                Err(ValueError::NotFinite)
            } else if x < *min || x > *max {
                Err(ValueError::OutOfRange {
                    x,
                    min: *min,
                    max: *max,
                })
            } else {
                Ok(Slot::Number(x))
            }
        }
        (Raw::Str(s), ChannelKind::Symbol(values)) => match values.iter().position(|v| v == s) {
            Some(i) => Ok(Slot::Symbol(i as u8)),
            None => Err(ValueError::UnknownSymbol {
                got: s.to_string(),
                values: values.join(", "),
                hint: suggest::did_you_mean(s, values.iter().map(String::as_str)),
            }),
        },
        (Raw::Str(s), ChannelKind::Id) => Ok(Slot::id(s)),
        (Raw::Bool(b), _) => Err(wrong(if b { "true" } else { "false" }.to_string())),
        (Raw::Number(x), _) => Err(wrong(format!("the number {x}"))),
        (Raw::Str(s), _) => Err(wrong(format!("the string \"{}\"", s.escape_debug()))),
        (Raw::Other(what), _) => Err(wrong(what.to_string())),
    }
}

/// Check a slot that did not come as text (a ROS message turned into
/// channel values) as its raw value would be: the same ranges, finiteness
/// and symbols.
pub fn recheck(kind: &ChannelKind, slot: Slot) -> Result<Slot, ValueError> {
    match (slot, kind) {
        (Slot::Number(x), _) => admit(kind, Raw::Number(x)),
        (Slot::Symbol(i), ChannelKind::Symbol(values)) if usize::from(i) < values.len() => Ok(slot),
        (Slot::Symbol(i), ChannelKind::Symbol(values)) => Err(ValueError::UnknownSymbol {
            got: format!("symbol #{i}"),
            values: values.join(", "),
            hint: None,
        }),
        (Slot::Bool(_), ChannelKind::Bool) | (Slot::Absent, _) => Ok(slot),
        (Slot::Id(_), ChannelKind::Id) => Ok(slot),
        (Slot::Bool(b), _) => admit(kind, Raw::Bool(b)),
        (_, _) => admit(kind, Raw::Other("a value of another type")),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn every_door_refuses_the_same_values() {
        let number = ChannelKind::Number {
            unit: None,
            min: 0.0,
            max: 10.0,
        };
        assert_eq!(admit(&number, Raw::Number(3.0)), Ok(Slot::Number(3.0)));
        assert!(matches!(
            admit(&number, Raw::Number(11.0)),
            Err(ValueError::OutOfRange { .. })
        ));
        assert_eq!(recheck(&number, Slot::Number(f64::NAN)), Err(ValueError::NotFinite));
        assert!(recheck(&number, Slot::Number(-1.0)).is_err());
        let symbols = ChannelKind::Symbol(vec!["a".into(), "b".into()]);
        assert_eq!(admit(&symbols, Raw::Str("b")), Ok(Slot::Symbol(1)));
        assert!(recheck(&symbols, Slot::Symbol(2)).is_err());
        assert!(admit(&symbols, Raw::Number(1.0)).is_err());
    }
}
