//! The `why` of a trace line (`run --trace FILE --why`): what a tick saw
//! and decided, as the engine recorded it in [`Why`].
//!
//! Written through views that borrow the model, the tick and the record
//! (nothing copied), read back into [`WhyLine`] by `appraise explain`; a
//! test writes and reads every tick of the shipped recordings, so the two
//! shapes cannot drift.

use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Deserialize, Serialize, Serializer};

use super::named::Named;
use crate::engine::{Slot, Tick, Why, candidates_in};
use crate::model::{ChannelKind, IntensityForm, Model, Op};

/// The `why` object of a tick, as written.
pub struct WhyView<'a> {
    model: &'a Model,
    tick: &'a Tick,
    why: &'a Why,
    percepts: &'a [Slot],
}

impl<'a> WhyView<'a> {
    /// A view of one tick's record; `percepts` are the frame's slots.
    pub fn new(model: &'a Model, tick: &'a Tick, why: &'a Why, percepts: &'a [Slot]) -> Self {
        WhyView {
            model,
            tick,
            why,
            percepts,
        }
    }
}

/// `why` as read back.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct WhyLine {
    /// The profile's fingerprint (hex), to tell another profile's trace.
    #[serde(default)]
    pub profile: Option<String>,
    /// Per motive, in priority order.
    pub motives: Named<MotiveWhyLine>,
    /// The perceived channels' values (ids as `#` and their hash).
    pub percepts: Named<PerceptValue>,
    /// The percept that set the stimulus.
    pub stimulus: Option<StimulusLine>,
    /// The intensity formula's weights.
    pub intensity: IntensityLine,
    /// Arousal's inputs.
    pub arousal: ArousalWhyLine,
    /// Valence's inputs.
    pub valence: ValenceWhyLine,
    /// The selector's decision.
    pub action: ActionWhyLine,
}

/// A perceived value as read back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerceptValue {
    /// A bool channel.
    Bool(bool),
    /// A number channel.
    Number(f64),
    /// A symbol, or an id's hash.
    Text(String),
}

impl std::fmt::Display for PerceptValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PerceptValue::Bool(b) => write!(f, "{b}"),
            PerceptValue::Number(x) => write!(f, "{x}"),
            PerceptValue::Text(s) => f.write_str(s),
        }
    }
}

/// One motive's inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotiveWhyLine {
    /// S before the tick (null while idle).
    pub s_before: Option<f64>,
    /// Truth of `triggering`.
    pub triggering: bool,
    /// Truth of `satisfying`.
    pub satisfying: bool,
    /// Truth of `dissatisfying` (null: not written).
    pub dissatisfying: Option<bool>,
    /// Truth of `release` (null: not written).
    pub release: Option<bool>,
    /// Its hold timers, in the order they are written.
    pub holds: Vec<HoldLine>,
}

/// One hold timer: what it needs and how long its condition has held.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HoldLine {
    /// The duration it needs, seconds.
    #[serde(rename = "for")]
    pub needs: f64,
    /// Seconds its condition has held (null: it does not hold).
    pub held: Option<f64>,
}

/// The percept that set the stimulus.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StimulusLine {
    /// Its channel.
    pub channel: String,
    /// Its value.
    pub value: String,
    /// The table's intensity for it.
    pub intensity: f64,
}

/// The weights that made the overall intensity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IntensityLine {
    /// `zones` (Algorithm 1) or `weighted`.
    pub form: String,
    /// The zone's share of the stimulus (or `sm`).
    pub stimulus_weight: f64,
    /// The zone intensity's share (or `pr`).
    pub zone_weight: f64,
    /// The zone's own intensity.
    pub zone_intensity: f64,
    /// `rf`, the weight of a recognised face (weighted form only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub face_weight: Option<f64>,
}

/// Arousal's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArousalWhyLine {
    /// A before the tick.
    pub before: f64,
    /// I of the previous tick.
    pub previous_intensity: f64,
}

/// Valence's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValenceWhyLine {
    /// V before the tick.
    pub before: f64,
    /// What V moves toward: the winner's S, or 0.
    pub target: f64,
    /// The largest step per tick.
    pub weight: f64,
}

/// The selector's decision.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionWhyLine {
    /// `chosen`, `already_acted`, `dwelling`, `cooling_down` or `no_candidates`.
    pub reason: String,
    /// Ticks the (emotion, winner) pair has held.
    pub held: u32,
    /// Ticks it must hold.
    pub min_dwell: u32,
    /// Seconds since the last action (null before the first).
    pub since_last: Option<f64>,
    /// Seconds between actions.
    pub cooldown: f64,
    /// Candidates for the pair.
    pub candidates: u32,
    /// Whose candidates they are: `motive` (the winner's own for this
    /// emotion), `emotion` (the emotion's general ones) or `neutral`
    /// (neutral's, when the emotion has none); null with none at all.
    #[serde(default)]
    pub pool: Option<String>,
    /// The chosen candidate's place among them, from 1 (null: no action).
    #[serde(default)]
    pub chosen: Option<u32>,
    /// The candidate left out of the draw (the previous action's), by place.
    #[serde(default)]
    pub excluded: Option<u32>,
}

impl Serialize for WhyView<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (model, why) = (self.model, self.why);
        let mut map = s.serialize_map(Some(8))?;
        map.serialize_entry("profile", &format!("{:016x}", model.fingerprint))?;
        map.serialize_entry("motives", &MotivesWhy(self))?;
        map.serialize_entry("percepts", &Percepts(model, self.percepts))?;
        let stimulus = why.stimulus.and_then(|st| {
            let channel = model.channels.get(st.channel.index())?;
            let ChannelKind::Symbol(values) = &channel.kind else {
                return None;
            };
            Some(StimulusLine {
                channel: channel.name.clone(),
                value: values.get(usize::from(st.symbol))?.clone(),
                intensity: st.intensity,
            })
        });
        map.serialize_entry("stimulus", &stimulus)?;
        let zone = model.arousal.zones.get(self.tick.zone.index());
        let zone_intensity = zone.map_or(0.0, |z| z.zone_intensity);
        let intensity = match model.arousal.form {
            IntensityForm::Zones => IntensityLine {
                form: "zones".to_string(),
                stimulus_weight: zone.map_or(0.0, |z| z.stimulus_weight),
                zone_weight: zone.map_or(0.0, |z| z.zone_weight),
                zone_intensity,
                face_weight: None,
            },
            IntensityForm::Weighted { rf, pr, sm, .. } => IntensityLine {
                form: "weighted".to_string(),
                stimulus_weight: sm,
                zone_weight: pr,
                zone_intensity,
                face_weight: Some(rf),
            },
        };
        map.serialize_entry("intensity", &intensity)?;
        map.serialize_entry(
            "arousal",
            &ArousalWhyLine {
                before: why.arousal_before,
                previous_intensity: why.previous_intensity,
            },
        )?;
        map.serialize_entry(
            "valence",
            &ValenceWhyLine {
                before: why.valence_before,
                target: why.valence_target,
                weight: model.valence.weight,
            },
        )?;
        let d = &why.decision;
        let range = candidates_in(
            model,
            self.tick.emotion.emotion,
            self.tick.winner,
            self.tick.mood.and_then(|m| m.class),
        );
        let pool = range.as_ref().map_or(0, |r| r.end - r.start);
        let whose = range.as_ref().map(|r| {
            let b = &model.behaviours;
            let n = model.motives.len();
            let specific = self
                .tick
                .winner
                .and_then(|m| b.specific.get(self.tick.emotion.emotion.index() * n + m.index()));
            if specific.is_some_and(|s| s == r) {
                "motive"
            } else if b.general.get(self.tick.emotion.emotion.index()) == Some(r) {
                "emotion"
            } else {
                "neutral"
            }
            .to_string()
        });
        let place = |c: u32| range.as_ref().and_then(|r| c.checked_sub(r.start)).map(|i| i + 1);
        map.serialize_entry(
            "action",
            &ActionWhyLine {
                reason: d.reason.as_str().to_string(),
                held: d.held,
                min_dwell: model.behaviours.min_dwell,
                since_last: d.since_last.is_finite().then_some(d.since_last),
                cooldown: model.behaviours.cooldown,
                candidates: pool,
                pool: whose,
                chosen: d.action.and_then(|a| place(a.candidate)),
                excluded: d.excluded.and_then(place),
            },
        )?;
        map.end()
    }
}

struct MotivesWhy<'a>(&'a WhyView<'a>);

impl Serialize for MotivesWhy<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        let mut map = s.serialize_map(Some(v.model.motives.len()))?;
        for (m, w) in v.model.motives.iter().zip(&v.why.motives) {
            map.serialize_entry(
                m.name.as_str(),
                &MotiveEntry {
                    s_before: w.s_before,
                    triggering: w.triggering,
                    satisfying: w.satisfying,
                    dissatisfying: w.dissatisfying,
                    release: w.release,
                    holds: Holds(v, m),
                },
            )?;
        }
        map.end()
    }
}

#[derive(Serialize)]
struct MotiveEntry<'a> {
    s_before: Option<f64>,
    triggering: bool,
    satisfying: bool,
    dissatisfying: Option<bool>,
    release: Option<bool>,
    holds: Holds<'a>,
}

/// A motive's hold timers, in the order its conditions write them.
struct Holds<'a>(&'a WhyView<'a>, &'a crate::model::Motive);

impl Serialize for Holds<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (v, m) = (self.0, self.1);
        let mut seq = s.serialize_seq(Some(m.holds.len()))?;
        let conds = [Some(m.triggering), Some(m.satisfying), m.dissatisfying, m.release];
        for c in conds.into_iter().flatten() {
            for op in v.model.program.ops(c) {
                if let Op::Hold(id, needs) = *op {
                    let since = v.why.holds.get(id.index()).copied().unwrap_or(f64::INFINITY);
                    let held = since.is_finite().then_some(v.tick.t - since);
                    seq.serialize_element(&HoldLine { needs, held })?;
                }
            }
        }
        seq.end()
    }
}

/// The perceived channels of a frame, by name.
struct Percepts<'a>(&'a Model, &'a [Slot]);

impl Serialize for Percepts<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(None)?;
        for (c, slot) in self.0.channels.iter().zip(self.1) {
            let name = c.name.as_str();
            match (*slot, &c.kind) {
                (Slot::Absent, _) => {}
                (Slot::Bool(b), _) => map.serialize_entry(name, &b)?,
                (Slot::Number(x), _) => map.serialize_entry(name, &x)?,
                (Slot::Symbol(i), ChannelKind::Symbol(values)) => {
                    map.serialize_entry(name, values.get(usize::from(i)).map_or("?", String::as_str))?;
                }
                (Slot::Symbol(i), _) => map.serialize_entry(name, &i)?,
                (Slot::Id(h), _) => map.serialize_entry(name, &format!("#{h:016x}"))?,
            }
        }
        map.end()
    }
}
