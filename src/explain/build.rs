//! One moment of a trace as an [`Explanation`]: the trace line's numbers
//! and `why`, with the profile's conditions and thresholds beside them.

use serde::Serialize;

use super::{ExplainError, Since};
use crate::engine::{Engagement, Event};
use crate::model::{Decay, DecayWhen, Model, show};
use crate::output::trace::Read;
use crate::output::why::{PerceptValue, StimulusLine, WhyLine};

/// One moment, explained.
#[derive(Debug, Clone, Serialize)]
pub struct Explanation {
    /// Tick number.
    pub tick: u64,
    /// Frame time, seconds.
    pub t: f64,
    /// The emotion word.
    pub emotion: String,
    /// Since when the emotion has been this one (within what was read).
    pub emotion_since: f64,
    /// Angle of (V, A), degrees.
    pub angle_deg: f64,
    /// Radius of (V, A).
    pub radius: f64,
    /// Valence.
    pub valence: f64,
    /// Arousal.
    pub arousal: f64,
    /// The word's sector, `[lower, upper)` degrees (none for neutral).
    pub sector: Option<[f64; 2]>,
    /// The neutral radius.
    pub neutral_radius: f64,
    /// The two bracketing words and their weights.
    #[serde(serialize_with = "as_map")]
    pub blend: Vec<(String, f64)>,
    /// The winning motive.
    pub winner: Option<Winner>,
    /// Every motive, in priority order.
    pub motives: Vec<MotiveNow>,
    /// What set or decayed arousal.
    pub arousal_cause: ArousalCause,
    /// What moved valence.
    pub valence_cause: ValenceCause,
    /// Why an action was or was not emitted.
    pub action: ActionCause,
    /// The perceived channels and their values.
    #[serde(serialize_with = "as_map")]
    pub percepts: Vec<(String, PerceptValue)>,
    /// The mood and what set it, in a profile with one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mood: Option<MoodNow>,
    /// All of it, in sentences.
    pub sentences: Vec<String>,
}

/// The mood at a moment, and the stretch of time that set it.
#[derive(Debug, Clone, Serialize)]
pub struct MoodNow {
    /// The mood's valence.
    pub valence: f64,
    /// The mood's arousal.
    pub arousal: f64,
    /// The circumplex word of its point.
    pub word: String,
    /// Its side since when, and how that time was spent.
    #[serde(flatten)]
    pub since: super::mood::MoodSince,
}

/// The winner and what moved its S.
#[derive(Debug, Clone, Serialize)]
pub struct Winner {
    /// Its name.
    pub name: String,
    /// Since when it has won.
    pub since: f64,
    /// Its S after the tick.
    pub satisfaction: Option<f64>,
    /// Its S before the tick.
    pub s_before: Option<f64>,
    /// What happened to it (`satisfying`, `dissatisfying`, `steady`, `engaged`).
    pub event: Event,
    /// Its thresholds.
    pub min: f64,
    /// S_max.
    pub max: f64,
    /// The condition that decided the event.
    pub cause: Option<Cause>,
}

/// A condition, its truth and the percepts it reads.
#[derive(Debug, Clone, Serialize)]
pub struct Cause {
    /// `triggering`, `satisfying`, `dissatisfying` or `release`.
    pub property: String,
    /// The condition, as the DSL writes it.
    pub condition: String,
    /// Whether it held.
    pub holds: bool,
    /// The channels it reads and their values (none: not perceived).
    #[serde(serialize_with = "as_map")]
    pub percepts: Vec<(String, Option<PerceptValue>)>,
}

/// One motive at the moment.
#[derive(Debug, Clone, Serialize)]
pub struct MotiveNow {
    /// Its name.
    pub name: String,
    /// `idle` or `engaged`.
    pub state: Engagement,
    /// Since when it has been in that state.
    pub since: f64,
    /// S after the tick.
    pub satisfaction: Option<f64>,
    /// Active after the tick.
    pub active: bool,
    /// Held back by an active motive above.
    pub inhibited: bool,
    /// What happened this tick.
    pub event: Event,
    /// The condition behind the event, if one decided it.
    pub cause: Option<Cause>,
}

/// What set or decayed arousal.
#[derive(Debug, Clone, Serialize)]
pub struct ArousalCause {
    /// `set` or `decayed`.
    pub event: String,
    /// A after the tick.
    pub value: f64,
    /// A before.
    pub before: f64,
    /// Overall intensity I.
    pub intensity: f64,
    /// I of the previous tick.
    pub previous_intensity: f64,
    /// Stimulus intensity s.
    pub stimulus: f64,
    /// The percept that set s.
    pub source: Option<StimulusLine>,
    /// The zone.
    pub zone: String,
    /// The intensity formula (`zones` or `weighted`).
    pub form: String,
    /// The zone's share of s.
    pub stimulus_weight: f64,
    /// The zone intensity's share.
    pub zone_weight: f64,
    /// The zone's intensity.
    pub zone_intensity: f64,
    /// A = weight × I when set.
    pub weight: f64,
    /// The decay, in words (`0.25 per tick`).
    pub decay: String,
    /// When arousal decays: `unchanged` (as printed) or `zero`.
    pub decay_when: String,
}

/// What moved valence.
#[derive(Debug, Clone, Serialize)]
pub struct ValenceCause {
    /// V before.
    pub before: f64,
    /// V after.
    pub value: f64,
    /// The target: the winner's S, or 0.
    pub target: f64,
    /// The largest step per tick.
    pub weight: f64,
}

/// Why an action was or was not emitted.
#[derive(Debug, Clone, Serialize)]
pub struct ActionCause {
    /// The action's id, if one was emitted.
    pub id: Option<String>,
    /// The selector's reason.
    pub reason: String,
    /// Ticks the pair has held.
    pub held: u32,
    /// Ticks it must hold.
    pub min_dwell: u32,
    /// Candidates for the pair.
    pub candidates: u32,
    /// Whose candidates: `motive`, `emotion` or `neutral`.
    pub pool: Option<String>,
    /// The chosen one's place among them, from 1.
    pub chosen: Option<u32>,
    /// The one left out of the draw (the previous action's), by place.
    pub excluded: Option<u32>,
    /// Seconds since the last action.
    pub since_last: Option<f64>,
    /// Seconds between actions.
    pub cooldown: f64,
}

/// Explain one trace line that carries `why`.
pub(super) fn explanation(model: &Model, line: &Read<'_>, since: &Since) -> Result<Explanation, ExplainError> {
    let Some(why) = line.why.as_ref() else {
        return Err(ExplainError::NoWhy(line.tick + 1));
    };
    if why
        .profile
        .as_deref()
        .is_some_and(|p| p != format!("{:016x}", model.fingerprint()))
    {
        return Err(ExplainError::OtherProfile);
    }
    let percepts = why.percepts.0.clone();
    let mut motives = Vec::new();
    for (name, m) in &line.motives.0 {
        let id = model
            .motive_by_name(name)
            .ok_or_else(|| ExplainError::Mismatch(name.clone()))?;
        let decl = model
            .motives()
            .get(id.index())
            .ok_or_else(|| ExplainError::Mismatch(name.clone()))?;
        let w = why.motives.0.iter().find(|(n, _)| n == name).map(|(_, w)| w);
        let cause = w.and_then(|w| {
            let (property, cond, holds) = match m.event {
                Event::Engaged | Event::Blocked => ("triggering", decl.triggering, w.triggering),
                Event::Released => match (decl.release, w.release) {
                    (Some(r), Some(v)) => ("release", r, v),
                    _ => ("triggering", decl.triggering, w.triggering),
                },
                Event::Satisfying => ("satisfying", decl.satisfying, w.satisfying),
                Event::Dissatisfying | Event::Steady => match (decl.dissatisfying, w.dissatisfying) {
                    (Some(d), Some(v)) if m.event == Event::Dissatisfying => ("dissatisfying", d, v),
                    _ => ("satisfying", decl.satisfying, w.satisfying),
                },
                Event::None | Event::Inhibited | Event::Completed => return None,
            };
            Some(Cause {
                property: property.to_string(),
                condition: show::condition(model, cond),
                holds,
                percepts: show::channels(model, cond)
                    .into_iter()
                    .filter_map(|c| model.channels().get(c.index()))
                    .map(|c| {
                        let v = percepts.iter().find(|(n, _)| *n == c.name).map(|(_, v)| v.clone());
                        (c.name.clone(), v)
                    })
                    .collect(),
            })
        });
        let state_since = since
            .motives
            .iter()
            .find(|(n, _, _)| n == name)
            .map_or(line.t, |(_, _, t)| *t);
        motives.push((
            MotiveNow {
                name: name.clone(),
                state: m.state,
                since: state_since,
                satisfaction: m.satisfaction,
                active: m.active,
                inhibited: m.inhibited,
                event: m.event,
                cause,
            },
            decl,
            w.and_then(|w| w.s_before),
        ));
    }
    let winner = line.winner.as_deref().and_then(|name| {
        let (now, decl, s_before) = motives.iter().find(|(m, _, _)| m.name == name)?;
        Some(Winner {
            name: name.to_string(),
            since: since.winner.as_ref().map_or(line.t, |(_, t)| *t),
            satisfaction: now.satisfaction,
            s_before: *s_before,
            event: now.event,
            min: decl.min,
            max: decl.max,
            cause: now.cause.clone(),
        })
    });
    let emotion_id = model.space().id(&line.emotion);
    let sector = emotion_id.and_then(|id| {
        let lower = model.space().lower_edge(id)?;
        let next = (id.index() + 1) % model.space().words().max(1);
        let upper = model.space().lower_edge(crate::model::EmotionId(next as u16))?;
        Some([lower, upper])
    });
    let a = &model.arousal();
    let explanation = Explanation {
        tick: line.tick,
        t: line.t,
        emotion: line.emotion.to_string(),
        emotion_since: since.emotion.as_ref().map_or(line.t, |(_, t)| *t),
        angle_deg: line.angle_deg,
        radius: line.radius,
        valence: line.valence,
        arousal: line.arousal,
        sector,
        neutral_radius: model.space().neutral_radius(),
        blend: line.blend.0.clone(),
        winner,
        motives: motives.into_iter().map(|(m, _, _)| m).collect(),
        arousal_cause: arousal_cause(line, why, a),
        valence_cause: ValenceCause {
            before: why.valence.before,
            value: line.valence,
            target: why.valence.target,
            weight: why.valence.weight,
        },
        action: ActionCause {
            id: line.action.as_deref().map(str::to_string),
            reason: why.action.reason.clone(),
            held: why.action.held,
            min_dwell: why.action.min_dwell,
            candidates: why.action.candidates,
            pool: why.action.pool.clone(),
            chosen: why.action.chosen,
            excluded: why.action.excluded,
            since_last: why.action.since_last,
            cooldown: why.action.cooldown,
        },
        percepts,
        mood: line.mood.as_ref().zip(since.mood.clone()).map(|(m, s)| MoodNow {
            valence: m.valence,
            arousal: m.arousal,
            word: m.word.to_string(),
            since: s.sorted(),
        }),
        sentences: Vec::new(),
    };
    Ok(explanation)
}

fn arousal_cause(line: &Read<'_>, why: &WhyLine, a: &crate::model::Arousal) -> ArousalCause {
    ArousalCause {
        event: match line.arousal_event {
            crate::output::trace::ArousalName::Set => "set",
            crate::output::trace::ArousalName::Decayed => "decayed",
        }
        .to_string(),
        value: line.arousal,
        before: why.arousal.before,
        intensity: line.intensity,
        previous_intensity: why.arousal.previous_intensity,
        stimulus: line.stimulus,
        source: why.stimulus.clone(),
        zone: line.zone.to_string(),
        form: why.intensity.form.clone(),
        stimulus_weight: why.intensity.stimulus_weight,
        zone_weight: why.intensity.zone_weight,
        zone_intensity: why.intensity.zone_intensity,
        weight: a.weight,
        decay: match a.decay {
            Decay::PerTick(step) => format!("{step} per tick"),
            Decay::PerSecond(rate) => format!("{rate} per second"),
        },
        decay_when: match a.decay_when {
            DecayWhen::Unchanged => "unchanged",
            DecayWhen::Zero => "zero",
        }
        .to_string(),
    }
}

/// Pairs written as an object, in their order.
fn as_map<S: serde::Serializer, V: Serialize>(pairs: &[(String, V)], s: S) -> Result<S::Ok, S::Error> {
    s.collect_map(pairs.iter().map(|(k, v)| (k, v)))
}
