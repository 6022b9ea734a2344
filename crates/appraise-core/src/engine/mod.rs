//! The appraisal engine: one tick = one frame.
//!
//! The engine is split into the shared, immutable [`Model`] and a small
//! per-agent [`Agent`] state, so one profile serves any number of agents.
//! [`tick`] is a pure function of (model, agent state, frame): no IO, no
//! clock (time comes from the frame), no allocation, no name lookups. What
//! happened is written into a caller-owned [`Tick`] report, reused from tick
//! to tick.

mod affect;
pub mod cond;
mod motives;
mod select;
mod ticked;
pub mod why;

pub use select::{Action, Decision, Reason, Selector, candidates, candidates_in};
pub use ticked::Ticked;
pub use why::Why;

pub use cond::Slot;

use crate::model::mood::MoodClass;
use crate::model::{ChannelId, Classification, EmotionId, Model, MotiveId, ZoneId};

/// One decoded percept frame: the time and one slot per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Seconds, non-decreasing from frame to frame.
    pub t: f64,
    /// Values by channel id; `Slot::Absent` for "not perceived".
    pub slots: Vec<Slot>,
}

impl Frame {
    /// An empty frame (nothing perceived) for a model.
    pub fn new(model: &Model) -> Self {
        Frame {
            t: 0.0,
            slots: vec![Slot::Absent; model.channels.len()],
        }
    }

    /// Forget every value, keeping the allocation.
    pub fn clear(&mut self) {
        self.slots.iter_mut().for_each(|s| *s = Slot::Absent);
    }
}

/// Per-motive state of one agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotiveState {
    /// Whether the motive is engaged (else idle).
    pub engaged: bool,
    /// `once per`: satisfied for the current partner, do not engage again.
    pub done: bool,
    /// Satisfaction (meaningless while idle).
    pub s: f64,
    /// `once per`: hash of the last partner id seen.
    pub partner: Option<u64>,
}

/// Everything one agent remembers between ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Agent {
    /// Ticks processed.
    pub ticks: u64,
    /// Time of the last frame (None before the first).
    pub last_t: Option<f64>,
    /// Motives, by id.
    pub motives: Vec<MotiveState>,
    /// Hold timers: when each hold started to be true, `+inf` while false
    /// (not NaN, so that states compare equal).
    pub holds: Vec<f64>,
    /// Bit i: motive i was active at the end of the last tick.
    pub active: u64,
    /// Overall intensity of the last tick (I_{t-1}).
    pub intensity: f64,
    /// Arousal A.
    pub arousal: f64,
    /// Valence V.
    pub valence: f64,
    /// The mood point (valence, arousal); the baseline, and unused, in a
    /// profile without a mood.
    pub mood: (f64, f64),
    /// Behaviour selection.
    pub selector: Selector,
}

impl Agent {
    /// A fresh agent: every motive idle, A = V = 0, behaviour seed 0.
    pub fn new(model: &Model) -> Self {
        Self::with_seed(model, 0)
    }

    /// A fresh agent whose behaviour choices follow `seed`.
    pub fn with_seed(model: &Model, seed: u64) -> Self {
        let idle = MotiveState {
            engaged: false,
            done: false,
            s: 0.0,
            partner: None,
        };
        Agent {
            ticks: 0,
            last_t: None,
            motives: vec![idle; model.motives.len()],
            holds: vec![f64::INFINITY; model.holds],
            active: 0,
            intensity: 0.0,
            arousal: 0.0,
            valence: 0.0,
            mood: model.mood.as_ref().map_or((0.0, 0.0), |m| m.baseline),
            selector: Selector::new(seed),
        }
    }

    /// This agent's state moved to another model of the same profile (a
    /// reload): motive states by name, everything else that does not depend
    /// on the model's layout as it is. Hold timers carry over for motives
    /// that use as many of them as before (an edited step keeps them; a
    /// rewritten condition starts them afresh).
    pub fn carried_to(&self, old: &Model, new: &Model) -> Agent {
        let mut next = Agent::new(new);
        for (m, st) in new.motives.iter().zip(next.motives.iter_mut()) {
            let Some(prev) = old.motive_by_name(&m.name) else {
                continue;
            };
            if let Some(state) = self.motives.get(prev.index()) {
                *st = *state;
            }
            let Some(was) = old.motives.get(prev.index()).map(|p| p.holds.clone()) else {
                continue;
            };
            if was.len() == m.holds.len() {
                for (from, to) in was.zip(m.holds.clone()) {
                    if let (Some(x), Some(slot)) = (
                        self.holds.get(usize::from(from)).copied(),
                        next.holds.get_mut(usize::from(to)),
                    ) {
                        *slot = x;
                    }
                }
            }
        }
        next.active = new
            .motives
            .iter()
            .enumerate()
            .filter(|(_, m)| {
                old.motive_by_name(&m.name)
                    .is_some_and(|id| self.active >> id.0 & 1 == 1)
            })
            .fold(0, |mask, (i, _)| mask | 1u64 << i);
        next.ticks = self.ticks;
        next.last_t = self.last_t;
        next.intensity = self.intensity;
        next.arousal = self.arousal;
        next.valence = self.valence;
        // A mood goes on through a reload; one that is new starts at its baseline.
        if old.mood.is_some() && new.mood.is_some() {
            next.mood = self.mood;
        }
        next.selector = self.selector.carried();
        next
    }

    /// Bytes this agent occupies, inline and on the heap.
    pub fn footprint(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.motives.capacity() * std::mem::size_of::<MotiveState>()
            + self.holds.capacity() * std::mem::size_of::<f64>()
    }
}

/// What happened to one motive in a tick. Its one spelling is
/// [`Event::as_str`], which serde writes and reads (a test holds them
/// together).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Event {
    /// Idle and not triggered.
    None,
    /// Engaged this tick (S = initial).
    Engaged,
    /// Disengaged by its release condition.
    Released,
    /// Would have engaged, but `once per` partner is already satisfied.
    Blocked,
    /// Inhibited: S kept.
    Inhibited,
    /// Satisfying event: S rose (or was set).
    Satisfying,
    /// Dissatisfying event: S fell (or was set).
    Dissatisfying,
    /// Engaged, neither event: S kept.
    Steady,
    /// `once per`: satisfied and disengaged for this partner.
    Completed,
}

impl Event {
    /// Every event.
    pub const ALL: [Event; 9] = [
        Event::None,
        Event::Engaged,
        Event::Released,
        Event::Blocked,
        Event::Inhibited,
        Event::Satisfying,
        Event::Dissatisfying,
        Event::Steady,
        Event::Completed,
    ];

    /// Lowercase name for traces.
    pub fn as_str(self) -> &'static str {
        match self {
            Event::None => "none",
            Event::Engaged => "engaged",
            Event::Released => "released",
            Event::Blocked => "blocked",
            Event::Inhibited => "inhibited",
            Event::Satisfying => "satisfying",
            Event::Dissatisfying => "dissatisfying",
            Event::Steady => "steady",
            Event::Completed => "completed",
        }
    }
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::fmt::Display for Engagement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Whether a motive is engaged: a trace line's `state`, one spelling
/// (serde's is [`Engagement::as_str`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Engagement {
    /// Not engaged.
    Idle,
    /// Engaged.
    Engaged,
}

impl Engagement {
    /// Of a motive that is, or is not, engaged.
    pub fn of(engaged: bool) -> Engagement {
        if engaged { Engagement::Engaged } else { Engagement::Idle }
    }

    /// Its name in traces and scenarios.
    pub fn as_str(self) -> &'static str {
        match self {
            Engagement::Idle => "idle",
            Engagement::Engaged => "engaged",
        }
    }

    /// The engagement of a name, as a scenario writes it.
    pub fn from_name(name: &str) -> Option<Engagement> {
        [Engagement::Idle, Engagement::Engaged]
            .into_iter()
            .find(|e| e.as_str() == name)
    }
}

/// One motive in a tick report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotiveReport {
    /// Engaged after the tick.
    pub engaged: bool,
    /// S after the tick (None while idle).
    pub satisfaction: Option<f64>,
    /// S_min < S < S_max while engaged.
    pub active: bool,
    /// A motive above was active.
    pub inhibited: bool,
    /// What happened.
    pub event: Event,
}

/// How arousal moved this tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArousalEvent {
    /// Intensity changed: A = weight * I.
    Set,
    /// Intensity unchanged: A decayed by the step.
    Decayed,
}

/// The mood after a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoodReport {
    /// The mood's valence.
    pub valence: f64,
    /// The mood's arousal.
    pub arousal: f64,
    /// The circumplex word of the mood's point.
    pub emotion: EmotionId,
    /// Negative, positive, or neither (within the threshold).
    pub class: Option<MoodClass>,
}

/// What one tick did: everything a trace line shows.
#[derive(Debug, PartialEq)]
pub struct Tick {
    /// Tick number, from 0.
    pub tick: u64,
    /// Frame time.
    pub t: f64,
    /// Seconds since the previous frame (0 on the first).
    pub dt: f64,
    /// Per motive, by id.
    pub motives: Vec<MotiveReport>,
    /// The highest active motive.
    pub winner: Option<MotiveId>,
    /// Combined stimulus intensity s.
    pub stimulus: f64,
    /// The channel of the strongest stimulus percept, if any was recognised.
    pub stimulus_source: Option<ChannelId>,
    /// The person's zone.
    pub zone: ZoneId,
    /// Overall intensity I.
    pub intensity: f64,
    /// Set or decayed.
    pub arousal_event: ArousalEvent,
    /// Arousal after the tick.
    pub arousal: f64,
    /// Valence after the tick.
    pub valence: f64,
    /// Where (V, A) falls.
    pub emotion: Classification,
    /// The action emitted at this tick, if any.
    pub action: Option<Action>,
    /// The mood after the tick, in a profile with one.
    pub mood: Option<MoodReport>,
}

impl Clone for Tick {
    fn clone(&self) -> Self {
        let mut copy = Tick {
            motives: Vec::with_capacity(self.motives.len()),
            ..*self
        };
        copy.motives.extend_from_slice(&self.motives);
        copy
    }

    /// Copies into the existing motive buffer, so that keeping the last
    /// tick (a dashboard does) allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        let Tick {
            tick,
            t,
            dt,
            motives,
            winner,
            stimulus,
            stimulus_source,
            zone,
            intensity,
            arousal_event,
            arousal,
            valence,
            emotion,
            action,
            mood,
        } = source;
        self.motives.clone_from(motives);
        (self.tick, self.t, self.dt, self.winner) = (*tick, *t, *dt, *winner);
        (self.stimulus, self.stimulus_source, self.zone) = (*stimulus, *stimulus_source, *zone);
        (self.intensity, self.arousal_event, self.arousal) = (*intensity, *arousal_event, *arousal);
        (self.valence, self.emotion, self.action, self.mood) = (*valence, *emotion, *action, *mood);
    }
}

impl Tick {
    /// A report buffer sized for a model.
    pub fn new(model: &Model) -> Self {
        let idle = MotiveReport {
            engaged: false,
            satisfaction: None,
            active: false,
            inhibited: false,
            event: Event::None,
        };
        Tick {
            tick: 0,
            t: 0.0,
            dt: 0.0,
            motives: vec![idle; model.motives.len()],
            winner: None,
            stimulus: 0.0,
            stimulus_source: None,
            zone: ZoneId(0),
            intensity: 0.0,
            arousal_event: ArousalEvent::Set,
            arousal: 0.0,
            valence: 0.0,
            emotion: model.space.classify(0.0, 0.0),
            action: None,
            mood: None,
        }
    }
}

/// Run one tick: motives, fusion, arousal, valence, emotion. `frame.t` must
/// not be earlier than the last frame's (the caller rejects such frames);
/// a smaller value is treated as dt = 0.
pub fn tick(model: &Model, agent: &mut Agent, frame: &Frame, out: &mut Tick) {
    tick_at(model, agent, &frame.slots, frame.t, out);
}

/// [`tick`] on a frame given as its slots and its time, so that many
/// agents can share one frame buffer at different times.
pub fn tick_at(model: &Model, agent: &mut Agent, slots: &[Slot], t: f64, out: &mut Tick) {
    run(model, agent, slots, t, out, &mut why::Deaf);
}

/// [`tick`], recording in `why` what the tick saw and decided (see
/// [`why`]): the same code runs, with a listener.
pub fn tick_explained(model: &Model, agent: &mut Agent, frame: &Frame, out: &mut Tick, why: &mut Why) {
    run(model, agent, &frame.slots, frame.t, out, why);
}

fn run<L: why::Listener>(model: &Model, agent: &mut Agent, slots: &[Slot], t: f64, out: &mut Tick, why: &mut L) {
    why.before(agent);
    let dt = agent.last_t.map_or(0.0, |last| (t - last).max(0.0));
    out.tick = agent.ticks;
    out.t = t;
    out.dt = dt;
    let distance = match slots.get(model.arousal.distance.index()) {
        Some(Slot::Number(d)) => Some(*d),
        _ => None,
    };
    out.zone = model.arousal.zone_of(distance);
    out.winner = motives::step(model, agent, slots, t, out, why);
    affect::arousal(model, agent, slots, dt, out, why);
    let mut target = out
        .winner
        .and_then(|w| agent.motives.get(w.index()))
        .map_or(0.0, |m| m.s);
    if let Some(mood) = &model.mood {
        // The mood of the last tick biases this one.
        if mood.valence_bias != 0.0 {
            target = (target + mood.valence_bias * agent.mood.0).clamp(-1.0, 1.0);
        }
    }
    why.valence_target(target);
    agent.valence = affect::valence_step(agent.valence, target, model.valence.weight);
    out.valence = agent.valence;
    out.emotion = model.space.classify(agent.valence, agent.arousal);
    out.mood = model.mood.as_ref().map(|mood| {
        agent.mood = mood.step(agent.mood, (agent.valence, agent.arousal), dt);
        let (valence, arousal) = agent.mood;
        MoodReport {
            valence,
            arousal,
            emotion: model.space.classify(valence, arousal).emotion,
            class: mood.class(valence),
        }
    });
    let class = out.mood.and_then(|m| m.class);
    let decision = agent.selector.decide(model, t, out.emotion.emotion, out.winner, class);
    out.action = decision.action;
    agent.last_t = Some(t);
    agent.ticks += 1;
    why.after(&decision, agent);
}
