//! Explanations: what a tick saw and decided, recorded by the tick itself.
//!
//! [`tick_explained`](super::tick_explained) runs the very code of
//! [`tick`](super::tick) with a [`Why`] listening: the motive step reports
//! the truth of every condition it decided on, the arousal and valence
//! steps their inputs, the selector its reason. Nothing here re-derives a
//! decision, so an explanation cannot disagree with the tick it explains.
//!
//! The plain tick listens with [`Deaf`], whose methods are empty and whose
//! `ON` is false: the compiler removes every call, and the conditions that
//! the engine would skip are skipped.

use super::select::{Decision, Reason};
use super::{Agent, Slot};
use crate::model::{ChannelId, Model};

/// One motive's inputs at a tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotiveWhy {
    /// S before the tick (None while idle).
    pub s_before: Option<f64>,
    /// The truth of `triggering` this tick.
    pub triggering: bool,
    /// The truth of `satisfying`.
    pub satisfying: bool,
    /// The truth of `dissatisfying` (None: not written).
    pub dissatisfying: Option<bool>,
    /// The truth of `release` (None: not written).
    pub release: Option<bool>,
}

/// The percept that set the stimulus: its channel, its symbol, the
/// intensity the table gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stimulus {
    /// The channel.
    pub channel: ChannelId,
    /// The symbol's index in the channel's values.
    pub symbol: u8,
    /// Its intensity.
    pub intensity: f64,
}

/// Why a tick came out as it did. Owned by the caller and reused from tick
/// to tick: after the first tick it allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct Why {
    /// Per motive, by id.
    pub motives: Vec<MotiveWhy>,
    /// When each hold timer started to be true (`+inf`: false), after the tick.
    pub holds: Vec<f64>,
    /// The strongest recognised stimulus percept.
    pub stimulus: Option<Stimulus>,
    /// The overall intensity of the previous tick (I_{t-1}).
    pub previous_intensity: f64,
    /// Arousal before the tick.
    pub arousal_before: f64,
    /// Valence before the tick.
    pub valence_before: f64,
    /// The valence target: the winner's S, or 0 with no winner.
    pub valence_target: f64,
    /// The selector's decision.
    pub decision: Decision,
}

impl Why {
    /// A buffer sized for a model.
    pub fn new(model: &Model) -> Self {
        Why {
            motives: vec![MotiveWhy::default(); model.motives.len()],
            holds: vec![f64::INFINITY; model.holds],
            stimulus: None,
            previous_intensity: 0.0,
            arousal_before: 0.0,
            valence_before: 0.0,
            valence_target: 0.0,
            decision: Decision {
                action: None,
                reason: Reason::Dwelling,
                held: 0,
                since_last: f64::INFINITY,
                excluded: None,
            },
        }
    }
}

/// Who listens to a tick.
pub trait Listener {
    /// Whether anyone listens: if so, every condition is evaluated (they
    /// are pure but for hold timers, which run every tick anyway).
    const ON: bool;
    /// The agent before the tick.
    fn before(&mut self, agent: &Agent);
    /// A motive's inputs.
    fn motive(&mut self, index: usize, why: MotiveWhy);
    /// The strongest stimulus.
    fn stimulus(&mut self, slots: &[Slot], source: Option<(ChannelId, f64)>);
    /// The valence target.
    fn valence_target(&mut self, target: f64);
    /// The selector's decision, and the agent after the tick.
    fn after(&mut self, decision: &Decision, agent: &Agent);
}

/// Nobody listens (the plain tick).
pub struct Deaf;

impl Listener for Deaf {
    const ON: bool = false;
    #[inline(always)]
    fn before(&mut self, _: &Agent) {}
    #[inline(always)]
    fn motive(&mut self, _: usize, _: MotiveWhy) {}
    #[inline(always)]
    fn stimulus(&mut self, _: &[Slot], _: Option<(ChannelId, f64)>) {}
    #[inline(always)]
    fn valence_target(&mut self, _: f64) {}
    #[inline(always)]
    fn after(&mut self, _: &Decision, _: &Agent) {}
}

impl Listener for Why {
    const ON: bool = true;
    fn before(&mut self, agent: &Agent) {
        self.previous_intensity = agent.intensity;
        self.arousal_before = agent.arousal;
        self.valence_before = agent.valence;
        for (w, m) in self.motives.iter_mut().zip(&agent.motives) {
            w.s_before = m.engaged.then_some(m.s);
        }
    }

    fn motive(&mut self, index: usize, why: MotiveWhy) {
        if let Some(w) = self.motives.get_mut(index) {
            *w = MotiveWhy {
                s_before: w.s_before,
                ..why
            };
        }
    }

    fn stimulus(&mut self, slots: &[Slot], source: Option<(ChannelId, f64)>) {
        self.stimulus = source.and_then(|(channel, intensity)| match slots.get(channel.index()) {
            Some(Slot::Symbol(symbol)) => Some(Stimulus {
                channel,
                symbol: *symbol,
                intensity,
            }),
            _ => None,
        });
    }

    fn valence_target(&mut self, target: f64) {
        self.valence_target = target;
    }

    fn after(&mut self, decision: &Decision, agent: &Agent) {
        self.decision = *decision;
        self.holds.clone_from(&agent.holds);
    }
}
