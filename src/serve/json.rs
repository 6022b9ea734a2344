//! The JSON of the live dashboard and the HTTP API: a profile's shape (what
//! the page draws once), an agent's board (what it redraws), the events a
//! client streams, and error bodies. The tick inside a board or an event is
//! the trace line, so a dashboard, an API client and `run --trace` read the
//! same fields.

use serde::Serialize;

use crate::engine::Slot;
use crate::expression::Expressions;
use crate::model::{ChannelKind, EmotionId, Model};
use crate::output::trace;
use crate::serve::board::{Board, Reload, Sample, Sent};

/// A profile as a page draws it.
#[derive(Serialize)]
struct ProfileView<'a> {
    /// Where the profile came from.
    origin: &'a str,
    version: u64,
    motives: Vec<MotiveShape<'a>>,
    emotions: Vec<EmotionShape<'a>>,
    /// Per word (neutral too): the hri_msgs/Expression a face shows.
    expressions: std::collections::BTreeMap<&'a str, &'a str>,
    neutral_radius: f64,
    zones: Vec<&'a str>,
    channels: Vec<ChannelShape<'a>>,
}

#[derive(Serialize)]
struct MotiveShape<'a> {
    name: &'a str,
    /// Enclosing groups, outermost first.
    groups: Vec<&'a str>,
    initial: f64,
    /// `null` when not given (infinite).
    min: Option<f64>,
    max: Option<f64>,
}

#[derive(Serialize)]
struct EmotionShape<'a> {
    word: &'a str,
    angle: f64,
    /// Where its sector starts, degrees.
    lower_edge: f64,
}

#[derive(Serialize)]
struct ChannelShape<'a> {
    name: &'a str,
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    values: Option<&'a [String]>,
    stimulus: bool,
}

/// The profile's shape: motives in priority order with their groups and
/// thresholds, the emotion words with their angles and sectors, zones and
/// channels.
pub fn profile(model: &Model, origin: &str, version: u64, expressions: &Expressions) -> String {
    let finite = |x: f64| x.is_finite().then_some(x);
    let view = ProfileView {
        origin,
        version,
        motives: model
            .motives()
            .iter()
            .enumerate()
            .map(|(i, m)| MotiveShape {
                name: &m.name,
                groups: model
                    .groups()
                    .iter()
                    .filter(|g| (g.first.index()..g.first.index() + g.len).contains(&i))
                    .map(|g| g.name.as_str())
                    .collect(),
                initial: m.initial,
                min: finite(m.min),
                max: finite(m.max),
            })
            .collect(),
        emotions: (0..model.space().words())
            .filter_map(|i| {
                let id = EmotionId(i as u16);
                Some(EmotionShape {
                    word: model.space().name(id),
                    angle: model.space().angle(id)?,
                    lower_edge: model.space().lower_edge(id)?,
                })
            })
            .collect(),
        expressions: model.space().names().map(|w| (w, expressions.of(w))).collect(),
        neutral_radius: model.space().neutral_radius(),
        zones: model.arousal().zones.iter().map(|z| z.name.as_str()).collect(),
        channels: model
            .channels()
            .iter()
            .enumerate()
            .map(|(i, c)| ChannelShape {
                name: &c.name,
                kind: c.kind.type_name(),
                values: match &c.kind {
                    ChannelKind::Symbol(v) => Some(v.as_slice()),
                    _ => None,
                },
                stimulus: model.arousal().stimuli.iter().any(|s| s.channel.index() == i),
            })
            .collect(),
    };
    to_string(&view)
}

#[derive(Serialize)]
struct BoardView<'a> {
    agent: &'a str,
    profile_version: u64,
    ticks: u64,
    /// The last tick as a trace line; `null` before the first.
    tick: Option<trace::Written<'a>>,
    percepts: PerceptsView<'a>,
    stimulus_source: Option<&'a str>,
    /// `[t, V, A, S]` rows, S `null` without a winner.
    history: HistoryView<'a>,
    actions: Vec<SentView<'a>>,
    reloads: Vec<ReloadView<'a>>,
    /// The last tick in `appraise explain`'s sentences (empty when the
    /// session does not explain).
    explain: &'a [String],
}

/// The percepts as `{channel: value}`: numbers, booleans, symbols by name,
/// ids as `true` (their text is not kept), `null` when not perceived.
struct PerceptsView<'a>(&'a Model, &'a [Slot]);

impl Serialize for PerceptsView<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.0.channels().len()))?;
        for (c, slot) in self.0.channels().iter().zip(self.1) {
            match (slot, &c.kind) {
                (Slot::Absent, _) => map.serialize_entry(&c.name, &())?,
                (Slot::Bool(b), _) => map.serialize_entry(&c.name, b)?,
                (Slot::Number(x), _) => map.serialize_entry(&c.name, x)?,
                (Slot::Symbol(i), ChannelKind::Symbol(values)) => {
                    map.serialize_entry(&c.name, values.get(usize::from(*i)).map_or("?", String::as_str))?
                }
                (Slot::Symbol(_), _) => map.serialize_entry(&c.name, "?")?,
                // An id is kept as the hash of its text (the tick needs no
                // more): shown as `why` shows it, so a new partner shows.
                (Slot::Id(h), _) => map.serialize_entry(&c.name, &format!("#{h:016x}"))?,
            }
        }
        map.end()
    }
}

struct HistoryView<'a>(&'a std::collections::VecDeque<Sample>);

impl Serialize for HistoryView<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|x| (x.t, x.valence, x.arousal, x.winner_s)))
    }
}

#[derive(Serialize)]
struct SentView<'a> {
    id: &'a str,
    t: f64,
    emotion: &'a str,
    motive: Option<&'a str>,
    speech: Option<&'a str>,
    gesture: Option<&'a str>,
    face: Option<&'a str>,
    xml: &'a str,
}

impl<'a> From<&'a Sent> for SentView<'a> {
    fn from(a: &'a Sent) -> Self {
        SentView {
            id: &a.id,
            t: a.t,
            emotion: &a.emotion,
            motive: a.motive.as_deref(),
            speech: a.speech.as_deref(),
            gesture: a.gesture.as_deref(),
            face: a.face.as_deref(),
            xml: &a.xml,
        }
    }
}

#[derive(Serialize)]
struct ReloadView<'a> {
    number: u64,
    t: f64,
    ok: bool,
    diagnostics: &'a str,
}

impl<'a> From<&'a Reload> for ReloadView<'a> {
    fn from(r: &'a Reload) -> Self {
        ReloadView {
            number: r.number,
            t: r.t,
            ok: r.ok,
            diagnostics: &r.diagnostics,
        }
    }
}

#[derive(Serialize)]
struct Lagged {
    skipped: u64,
}

/// Told to a client that fell behind: how many events it missed.
pub fn lagged(skipped: u64) -> String {
    to_string(&Lagged { skipped })
}

/// A reload as an API client streams it.
pub fn reload(r: &Reload) -> String {
    to_string(&ReloadView::from(r))
}

/// An agent's board, as one line of JSON.
pub fn board(b: &Board) -> String {
    let model = &*b.model;
    let view = BoardView {
        agent: &b.agent,
        profile_version: b.profile_version,
        ticks: b.ticks,
        tick: last_tick(b),
        percepts: PerceptsView(model, &b.percepts),
        stimulus_source: b
            .last
            .stimulus_source
            .and_then(|c| model.channel(c))
            .map(|c| c.name.as_str()),
        history: HistoryView(&b.history),
        actions: b.actions.iter().map(SentView::from).collect(),
        reloads: b.reloads.iter().map(ReloadView::from).collect(),
        explain: &b.explain,
    };
    to_string(&view)
}

/// An action as an API client streams it.
pub fn action(a: &Sent) -> String {
    to_string(&SentView::from(a))
}

#[derive(Serialize)]
struct ErrorBody<'a> {
    error: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    line: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    field: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    applied: Option<u64>,
}

/// An error body: the message, and for a bad frame its line (from 1 in the
/// request body), the field at fault and the lines applied before it.
pub fn error(message: &str, line: Option<u64>, field: Option<&str>, applied: Option<u64>) -> String {
    to_string(&ErrorBody {
        error: message,
        line,
        field,
        applied,
    })
}

#[derive(Serialize)]
struct AgentsView<'a> {
    agents: Vec<&'a str>,
    limit: usize,
}

/// The agents' ids, and how many there may be.
pub fn agents<'a>(ids: impl Iterator<Item = &'a str>, limit: usize) -> String {
    to_string(&AgentsView {
        agents: ids.collect(),
        limit,
    })
}

#[derive(Serialize)]
struct Fed<'a> {
    agent: &'a str,
    /// Lines that were frames and ran a tick.
    ticks: u64,
    /// The actions those ticks sent, as XML documents.
    actions: &'a [String],
    /// The last tick, as a trace line.
    tick: Option<trace::Written<'a>>,
}

/// The reply to posted frames: ticks run, the actions they sent, the last
/// tick.
pub fn fed(b: &Board, ticks: u64, actions: &[String]) -> String {
    to_string(&Fed {
        agent: &b.agent,
        ticks,
        actions,
        tick: last_tick(b),
    })
}

#[derive(Serialize)]
struct FedStream<'a> {
    /// Lines that were frames and ran a tick, over all agents.
    ticks: u64,
    /// The actions those ticks sent, in line order (each names its agent).
    actions: &'a [String],
}

/// The reply to a posted many-agent stream.
pub fn fed_stream(ticks: u64, actions: &[String]) -> String {
    to_string(&FedStream { ticks, actions })
}

/// The board's last tick as a trace line, once there is one.
fn last_tick(b: &Board) -> Option<trace::Written<'_>> {
    b.ticked
        .then(|| trace::line(&b.model, &b.last, b.last_action.as_deref(), b.resync))
}

/// Serializing these types cannot fail (string keys, no maps of floats);
/// an empty object stands in if it ever did.
fn to_string(value: &impl Serialize) -> String {
    serde_json::to_string(value).unwrap_or_else(|_| "{}".to_string())
}

/// A tick as an API client streams it: the trace line.
pub fn tick(done: crate::replay::Ticked<'_>, action: Option<&str>) -> String {
    to_string(&trace::line(done.model, done.tick, action, done.resync))
}
