//! The command line's live modes for an `Agent`: `clock="wall"` (a
//! frame's time is the wall clock since the agent started, whatever its
//! `t` says: `run --clock wall`) and `tick_rate` (ticks at a fixed rate on
//! sampled-and-held percepts, each frame an update of some channels:
//! `run --tick-rate`).

use std::time::Instant;

use appraise_core::input::FrameError;
use appraise_core::replay::Session;

use crate::convert::Value;
use crate::settings::Frame;
use crate::tick::{Actions, Record};

/// Seconds on the wall clock since `start`.
pub(crate) fn since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

/// A frame as a JSON line, for the session's calls that take text (the
/// live modes): the pairs' values written as JSON writes them.
pub(crate) fn line_of(frame: &Frame<'_>) -> Result<String, FrameError> {
    let pairs = match frame {
        Frame::Line(line) => return Ok((*line).to_string()),
        Frame::Pairs(pairs) => pairs,
    };
    let mut out = String::from("{");
    for (i, (key, value)) in pairs.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        quote(&mut out, key);
        out.push(':');
        match value {
            Value::Null => out.push_str("null"),
            Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
            // Rust writes the shortest form that reads back the same.
            Value::Number(x) if x.is_finite() => out.push_str(&format!("{x:?}")),
            Value::Number(_) => return Err(FrameError::new(Some(key.clone()), "number is not finite")),
            Value::Str(s) => quote(&mut out, s),
            Value::Other(what) => {
                return Err(FrameError::new(Some(key.clone()), format!("found {what}")));
            }
        }
    }
    out.push('}');
    Ok(out)
}

/// `s` as a JSON string.
fn quote(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
}

/// One frame at the wall clock's time `now` (per-frame mode).
pub(crate) fn feed_at(
    session: &mut Session,
    frame: &Frame<'_>,
    now: f64,
    actions: Actions,
) -> Result<Option<Record>, FrameError> {
    let line = line_of(frame)?;
    match session.feed_at(&line, now)? {
        Some(_) => Ok(Some(Record::of(session, actions, None))),
        None => Ok(None),
    }
}

/// Merge an update (`tick_rate` mode) at `now` (the wall clock) or at its
/// `t`; the ticks due before it, in order.
pub(crate) fn update(
    session: &mut Session,
    frame: &Frame<'_>,
    now: Option<f64>,
    actions: Actions,
) -> Result<Vec<Record>, FrameError> {
    let line = line_of(frame)?;
    let mut ticks = Vec::new();
    let merged = session.update(&line, now, |t| {
        ticks.push(Record::of_ticked(t, actions, None));
        Ok::<(), std::convert::Infallible>(())
    });
    match merged {
        Ok(Ok(_)) => Ok(ticks),
        Ok(Err(e)) if e.quiet => Ok(ticks),
        Ok(Err(e)) => Err(e),
        Err(never) => match never {},
    }
}

/// The ticks due at or before `now` (`tick_rate` mode), or, with None, the
/// last tick of a recording's end (one more if updates came after the
/// last tick).
pub(crate) fn advance(session: &mut Session, now: Option<f64>, actions: Actions) -> Vec<Record> {
    let mut ticks = Vec::new();
    let emit = |t: appraise_core::replay::Ticked<'_>| {
        ticks.push(Record::of_ticked(t, actions, None));
        Ok::<(), std::convert::Infallible>(())
    };
    let _ = match now {
        Some(now) => session.advance_to(now, emit),
        None => session.finish(emit),
    };
    ticks
}
