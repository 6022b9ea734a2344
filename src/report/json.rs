//! One-object JSON reports: `classify --json`, `bench --json` and
//! `run --summary json` (one agent, or `--agents`). Field names are part
//! of the interface.

use serde::Serialize;
use serde::ser::SerializeMap;

use crate::model::{Classification, EmotionSpace};

/// The blend as an object `{word: weight, word: weight}`.
struct Blend<'a>(&'a EmotionSpace, [(crate::model::EmotionId, f64); 2]);

impl Serialize for Blend<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(2))?;
        for (id, w) in self.1 {
            m.serialize_entry(self.0.name(id), &w)?;
        }
        m.end()
    }
}

/// `classify --json`.
pub fn classification(space: &EmotionSpace, valence: f64, arousal: f64, c: &Classification) -> String {
    #[derive(Serialize)]
    struct Out<'a> {
        valence: f64,
        arousal: f64,
        emotion: &'a str,
        sector: &'a str,
        angle_deg: f64,
        radius: f64,
        blend: Blend<'a>,
    }
    let out = Out {
        valence,
        arousal,
        emotion: space.name(c.emotion),
        sector: space.name(c.sector),
        angle_deg: c.angle_deg(),
        radius: c.radius(),
        blend: Blend(space, space.blend(c)),
    };
    serde_json::to_string(&out).unwrap_or_default()
}

/// What `bench --json` reports.
#[derive(Debug, Serialize)]
pub struct BenchFigures {
    /// Agents ticked.
    pub agents: usize,
    /// Ticks per agent.
    pub ticks: u64,
    /// Worker threads.
    pub threads: usize,
    /// agents x ticks.
    pub agent_ticks: f64,
    /// Wall time of the ticking, seconds.
    pub seconds: f64,
    /// Throughput.
    pub agent_ticks_per_s: f64,
    /// Cost of one agent-tick.
    pub ns_per_agent_tick: f64,
    /// State per agent, inline and on the heap.
    pub bytes_per_agent: usize,
    /// Actions emitted.
    pub actions: u64,
}

/// `bench --json`.
pub fn bench(r: &BenchFigures) -> String {
    serde_json::to_string(r).unwrap_or_default()
}

/// The end of a run, for `run --summary json`.
#[derive(Debug, Serialize)]
pub struct RunSummary<'a> {
    /// Frames run as ticks.
    pub ticks: u64,
    /// Actions sent.
    pub actions: u64,
    /// From the first tick's `t` to the last's, in seconds.
    pub seconds: f64,
    /// Frames rejected as bad input.
    pub bad_frames: u64,
    /// Profile reloads under `--watch`.
    pub reloads: u64,
    /// Seconds each motive was the winner (`null`: no winner), in order of
    /// the hierarchy.
    pub winners: Vec<(Option<&'a str>, f64)>,
    /// Ticks spent in each emotion, in order of first visit.
    pub emotions: Vec<(&'a str, u64)>,
}

/// `run --agents --summary json`: the counts the text summary gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct CrowdSummary {
    /// Agents started (an id started again after its `end` counts again).
    pub agents: u64,
    /// Agents ended by an `end` line.
    pub ended: u64,
    /// Agents still running at the end of the input.
    pub running: u64,
    /// Ticks run, all agents together.
    pub ticks: u64,
    /// Actions emitted, all agents together.
    pub actions: u64,
    /// Lines rejected as bad input.
    pub bad_lines: u64,
}

/// [`CrowdSummary`] as one JSON object, without the line break.
pub fn crowd_summary(s: &CrowdSummary) -> String {
    serde_json::to_string(s).unwrap_or_default()
}

/// One JSON object, without the line break.
pub fn run_summary(s: &RunSummary<'_>) -> String {
    #[derive(Serialize)]
    struct Winner<'a> {
        motive: Option<&'a str>,
        seconds: f64,
    }
    #[derive(Serialize)]
    struct Emotion<'a> {
        emotion: &'a str,
        ticks: u64,
    }
    #[derive(Serialize)]
    struct Out<'a> {
        ticks: u64,
        actions: u64,
        seconds: f64,
        bad_frames: u64,
        reloads: u64,
        winners: Vec<Winner<'a>>,
        emotions: Vec<Emotion<'a>>,
    }
    let out = Out {
        ticks: s.ticks,
        actions: s.actions,
        seconds: s.seconds,
        bad_frames: s.bad_frames,
        reloads: s.reloads,
        winners: s
            .winners
            .iter()
            .map(|&(motive, seconds)| Winner { motive, seconds })
            .collect(),
        emotions: s
            .emotions
            .iter()
            .map(|&(emotion, ticks)| Emotion { emotion, ticks })
            .collect(),
    };
    serde_json::to_string(&out).unwrap_or_default()
}

/// Any report as one line of JSON (`explain --json`); its field names are
/// its type's.
pub fn object(value: &impl Serialize) -> String {
    serde_json::to_string(value).unwrap_or_else(|e| serde_json::json!({ "error": e.to_string() }).to_string())
}
