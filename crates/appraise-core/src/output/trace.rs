//! The trace: one JSON object per tick, and a fixed-precision digest of it
//! for snapshots and scenario goldens.
//!
//! [`TraceLine`] is the one definition of a trace line: `run` writes it
//! (with views that borrow the model and the tick, so nothing is copied)
//! and `plot` reads it back (into owned maps), so the two cannot drift.

use std::borrow::Cow;
use std::io::{self, Write};


use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize, Serializer};

pub use super::named::Named;
use super::why::{WhyLine, WhyView};
use crate::engine::{ArousalEvent, Engagement, Event, Slot, Tick, Why};
use crate::model::Model;

/// One tick of the trace. `M` holds the motives, `B` the blend and `W`
/// the explanation: views when writing ([`Written`]), name-ordered maps
/// and owned records when reading ([`Read`]).
#[derive(Debug, Serialize, Deserialize)]
pub struct TraceLine<'a, M, B, W> {
    /// The agent, in a stream of many (`run --agents`; written only then).
    #[serde(borrow, default, skip_serializing_if = "Option::is_none")]
    pub agent: Option<Cow<'a, str>>,
    /// Tick number, from 0.
    pub tick: u64,
    /// Frame time, seconds.
    pub t: f64,
    /// The winning motive.
    #[serde(borrow)]
    pub winner: Option<Cow<'a, str>>,
    /// Every motive by name, in priority order.
    pub motives: M,
    /// The overall stimulus intensity.
    pub stimulus: f64,
    /// The proxemic zone.
    #[serde(borrow)]
    pub zone: Cow<'a, str>,
    /// The overall intensity I.
    pub intensity: f64,
    /// Arousal A.
    pub arousal: f64,
    /// Whether A was set from I or decayed.
    pub arousal_event: ArousalName,
    /// Valence V.
    pub valence: f64,
    /// Angle of (V, A), degrees.
    pub angle_deg: f64,
    /// Radius of (V, A).
    pub radius: f64,
    /// The emotion word.
    #[serde(borrow)]
    pub emotion: Cow<'a, str>,
    /// The two bracketing words and their weights.
    pub blend: B,
    /// The mood after the tick (a profile with `[mood]`; written only then).
    #[serde(borrow, default, skip_serializing_if = "Option::is_none")]
    pub mood: Option<MoodLine<'a>>,
    /// The id of the action emitted at this tick.
    #[serde(borrow)]
    pub action: Option<Cow<'a, str>>,
    /// Whether the session resynchronised its clock on this tick's frame
    /// (written only when it did).
    #[serde(default, skip_serializing_if = "is_false")]
    pub resync: bool,
    /// Why the tick came out as it did (`run --why`; written only then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<W>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// `set` or `decayed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ArousalName {
    /// A = weight * I.
    Set,
    /// A decayed by the step.
    Decayed,
}

/// The mood in a trace line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MoodLine<'a> {
    /// The mood's valence.
    pub valence: f64,
    /// The mood's arousal.
    pub arousal: f64,
    /// The circumplex word of its point.
    #[serde(borrow)]
    pub word: Cow<'a, str>,
}

/// One motive in a trace line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotiveLine {
    /// `idle` or `engaged`.
    pub state: Engagement,
    /// S while engaged.
    pub satisfaction: Option<f64>,
    /// Engaged and between its thresholds.
    pub active: bool,
    /// Held back by an active motive above it.
    pub inhibited: bool,
    /// What happened to it this tick.
    pub event: Event,
}

/// A trace line as `run` writes it.
pub type Written<'a> = TraceLine<'a, MotivesView<'a>, BlendView<'a>, WhyView<'a>>;
/// A trace line as `plot` and `explain` read it.
pub type Read<'a> = TraceLine<'a, Named<MotiveLine>, Named<f64>, WhyLine>;

/// The motives of a tick, serialized as `{name: MotiveLine}` in priority order.
pub struct MotivesView<'a>(&'a Model, &'a Tick);

impl Serialize for MotivesView<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.motives.len()))?;
        for (m, r) in self.0.motives.iter().zip(&self.1.motives) {
            let line = MotiveLine {
                state: Engagement::of(r.engaged),
                satisfaction: r.satisfaction,
                active: r.active,
                inhibited: r.inhibited,
                event: r.event,
            };
            map.serialize_entry(m.name.as_str(), &line)?;
        }
        map.end()
    }
}

/// The blend of a tick, serialized as `{word: weight, word: weight}`.
pub struct BlendView<'a>(&'a Model, &'a Tick);

impl Serialize for BlendView<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(2))?;
        for (id, w) in self.0.space.blend(&self.1.emotion) {
            map.serialize_entry(self.0.space.name(id), &w)?;
        }
        map.end()
    }
}

/// The trace line of a tick, borrowing the model's names.
pub fn line<'a>(model: &'a Model, t: &'a Tick, action: Option<&'a str>, resync: bool) -> Written<'a> {
    TraceLine {
        agent: None,
        tick: t.tick,
        t: t.t,
        winner: t
            .winner
            .and_then(|m| model.motives.get(m.index()))
            .map(|m| Cow::Borrowed(m.name.as_str())),
        motives: MotivesView(model, t),
        stimulus: t.stimulus,
        zone: Cow::Borrowed(model.arousal.zones.get(t.zone.index()).map_or("", |z| z.name.as_str())),
        intensity: t.intensity,
        arousal: t.arousal,
        arousal_event: match t.arousal_event {
            ArousalEvent::Set => ArousalName::Set,
            ArousalEvent::Decayed => ArousalName::Decayed,
        },
        valence: t.valence,
        angle_deg: t.emotion.angle_deg(),
        radius: t.emotion.radius(),
        emotion: Cow::Borrowed(model.space.name(t.emotion.emotion)),
        blend: BlendView(model, t),
        mood: t.mood.map(|m| MoodLine {
            valence: m.valence,
            arousal: m.arousal,
            word: Cow::Borrowed(model.space.name(m.emotion)),
        }),
        action: action.map(Cow::Borrowed),
        resync,
        why: None,
    }
}

/// Write one trace line with its explanation: `why` recorded by the tick,
/// `percepts` the frame it saw.
pub fn write_explained(
    w: &mut impl Write,
    model: &Model,
    t: &Tick,
    action: Option<&str>,
    resync: bool,
    why: &Why,
    percepts: &[Slot],
) -> io::Result<()> {
    write_full(w, model, t, action, resync, None, Some((why, percepts)))
}

/// Write one trace line, naming its agent and carrying its explanation
/// when given.
pub fn write_full(
    w: &mut impl Write,
    model: &Model,
    t: &Tick,
    action: Option<&str>,
    resync: bool,
    agent: Option<&str>,
    why: Option<(&Why, &[Slot])>,
) -> io::Result<()> {
    let line = TraceLine {
        agent: agent.map(Cow::Borrowed),
        why: why.map(|(why, percepts)| WhyView::new(model, t, why, percepts)),
        ..line(model, t, action, resync)
    };
    serde_json::to_writer(&mut *w, &line).map_err(io::Error::other)?;
    w.write_all(b"\n")
}

/// Write one trace line (with its newline). `action` is the id of the
/// action emitted at this tick, if any; `resync` marks a tick whose frame
/// resynchronised the clock.
pub fn write_line(w: &mut impl Write, model: &Model, t: &Tick, action: Option<&str>, resync: bool) -> io::Result<()> {
    serde_json::to_writer(&mut *w, &line(model, t, action, resync)).map_err(io::Error::other)?;
    w.write_all(b"\n")
}

/// Which lines of a trace to read, by their `agent`: a trace of one agent
/// is read whole; one of many (`run --agents`) needs the agent named, or
/// the agents' ticks would be read as one story.
#[derive(Debug, Default)]
pub struct AgentFilter {
    wanted: Option<String>,
    /// The first agent seen, while none is wanted.
    seen: Option<Option<String>>,
}

impl AgentFilter {
    /// Keep the lines of `wanted`, or, if `None`, of the one agent there is.
    pub fn new(wanted: Option<&str>) -> AgentFilter {
        AgentFilter {
            wanted: wanted.map(str::to_string),
            seen: None,
        }
    }

    /// Whether a line of `agent` is read; an error (what to pass) once a
    /// second agent appears and none was named.
    pub fn keep(&mut self, agent: Option<&str>) -> Result<bool, String> {
        if let Some(w) = &self.wanted {
            return Ok(agent == Some(w.as_str()));
        }
        match &self.seen {
            None => {
                self.seen = Some(agent.map(str::to_string));
                Ok(true)
            }
            Some(first) if first.as_deref() == agent => Ok(true),
            Some(first) => Err(format!(
                "the trace holds more than one agent (`{}`, `{}`, …): name one with --agent ID",
                first.as_deref().unwrap_or("-"),
                agent.unwrap_or("-")
            )),
        }
    }
}

/// Whether a line is of the text trace (`--trace-format text`: the tick,
/// then `t=…`), which is for reading, not for reading back.
pub fn is_text_line(line: &str) -> bool {
    let mut words = line.split_whitespace();
    words.next().is_some_and(|n| n.parse::<u64>().is_ok()) && words.next().is_some_and(|t| t.starts_with("t="))
}

/// Read one trace line.
pub fn read_line(text: &str) -> Result<Read<'_>, serde_json::Error> {
    serde_json::from_str(text)
}

/// A number to three decimals, with its sign when `signed`; a value that
/// rounds to zero is `0.000` (`+0.000`), never `-0.000`.
fn fixed(x: f64, signed: bool) -> String {
    let x = if (x * 1000.0).round() == 0.0 { 0.0 } else { x };
    if signed { format!("{x:+.3}") } else { format!("{x:.3}") }
}

/// A compact, fixed-precision line per tick for snapshots: time, winner,
/// each engaged motive's S, arousal, valence, emotion. Stable under
/// last-digit float noise, readable in a diff.
pub fn digest_line(model: &Model, t: &Tick, action: Option<&str>) -> String {
    let winner = t
        .winner
        .and_then(|m| model.motives.get(m.index()))
        .map_or("-", |m| m.name.as_str());
    let mut motives = String::new();
    for (m, r) in model.motives.iter().zip(&t.motives) {
        if let Some(s) = r.satisfaction {
            let flag = if r.active { "" } else { "~" };
            motives.push_str(&format!(" {}{flag}={}", m.name, fixed(s, false)));
        }
    }
    let action = action.map(|a| format!(" !{a}")).unwrap_or_default();
    let mood = t
        .mood
        .map(|m| {
            format!(
                " mood={}/{} {}",
                fixed(m.valence, true),
                fixed(m.arousal, true),
                model.space.name(m.emotion)
            )
        })
        .unwrap_or_default();
    format!(
        "{:>5} t={:<7.2} A={} V={} {:<11} win={}{motives}{mood}{action}",
        t.tick,
        t.t,
        fixed(t.arousal, true),
        fixed(t.valence, true),
        model.space.name(t.emotion.emotion),
        winner
    )
}

#[cfg(test)]
mod tests {
    use super::fixed;
    use crate::engine::{Engagement, Event};

    /// An event and a state have one spelling: serde's is `as_str`, both
    /// ways.
    #[test]
    fn names_have_one_spelling() {
        for e in Event::ALL {
            let json = serde_json::to_string(&e).unwrap_or_default();
            assert_eq!(json, format!("\"{}\"", e.as_str()));
            assert_eq!(serde_json::from_str::<Event>(&json).ok(), Some(e));
        }
        for s in [Engagement::Idle, Engagement::Engaged] {
            assert_eq!(serde_json::to_string(&s).unwrap_or_default(), format!("\"{s}\""));
            assert_eq!(Engagement::from_name(s.as_str()), Some(s));
        }
    }

    /// A value that rounds to zero is never `-0.000` in a digest.
    #[test]
    fn no_negative_zero() {
        assert_eq!(fixed(-0.0001, true), "+0.000");
        assert_eq!(fixed(-0.0, false), "0.000");
        assert_eq!(fixed(-0.0006, true), "-0.001");
        assert_eq!(fixed(0.25, true), "+0.250");
    }
}
