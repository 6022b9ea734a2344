//! Behaviour selection: when to act, and which candidate.
//!
//! An action is due when the (emotion, winning motive) pair differs from
//! the one last acted on, has held `min_dwell` ticks, and the cooldown since
//! the last action has passed. Candidates restricted to the winning motive
//! come first, then the emotion's general ones, then neutral's; in a mood
//! (a profile with `[mood]`), the candidates for that mood come before all
//! of them. The choice
//! is pseudo-random but never repeats the previous candidate when another
//! exists.
//!
//! Randomness: each choice draws from a ChaCha8 stream keyed by the seed,
//! positioned by the number of choices made so far. The agent keeps only
//! the seed and that count (16 bytes instead of a generator's buffer), and
//! the output is a pure function of (seed, inputs).

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

use crate::model::mood::MoodClass;
use crate::model::{EmotionId, Model, MotiveId};

/// An action chosen at a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Action {
    /// Sequence number of this agent's actions, from 1 (the id is `a{seq}`).
    pub seq: u64,
    /// Index into the model's candidates.
    pub candidate: u32,
    /// The emotion acted on.
    pub emotion: EmotionId,
    /// The winning motive acted on.
    pub motive: Option<MotiveId>,
}

impl Action {
    /// What an action's id starts with; the sequence number follows.
    pub const ID_PREFIX: char = 'a';

    /// Its id in the output: `a{seq}`.
    pub fn id(&self) -> String {
        format!("{}{}", Self::ID_PREFIX, self.seq)
    }
}

/// What the selector decided at a tick, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// The action, if one was chosen.
    pub action: Option<Action>,
    /// Why there is an action, or none.
    pub reason: Reason,
    /// Ticks the (emotion, motive) pair has held, this one included.
    pub held: u32,
    /// Seconds since the last action (`inf` before the first).
    pub since_last: f64,
    /// The candidate left out of the draw (the previous action's, when
    /// another exists): a choice never repeats itself.
    pub excluded: Option<u32>,
}

/// Why an action was or was not emitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// Due: a candidate was chosen.
    Chosen,
    /// This pair was already acted on.
    AlreadyActed,
    /// The pair has not held `min_dwell` ticks yet.
    Dwelling,
    /// The cooldown since the last action has not passed.
    CoolingDown,
    /// Due, but no candidate fits the pair (nor neutral's).
    NoCandidates,
}

impl Reason {
    /// Its name in the trace.
    pub fn as_str(self) -> &'static str {
        match self {
            Reason::Chosen => "chosen",
            Reason::AlreadyActed => "already_acted",
            Reason::Dwelling => "dwelling",
            Reason::CoolingDown => "cooling_down",
            Reason::NoCandidates => "no_candidates",
        }
    }

    /// Its name as read back from a trace.
    pub fn from_name(name: &str) -> Option<Reason> {
        [
            Reason::Chosen,
            Reason::AlreadyActed,
            Reason::Dwelling,
            Reason::CoolingDown,
            Reason::NoCandidates,
        ]
        .into_iter()
        .find(|r| r.as_str() == name)
    }
}

/// Per-agent selection state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Selector {
    seed: u64,
    draws: u64,
    pair: Option<(EmotionId, Option<MotiveId>)>,
    held: u32,
    acted: Option<(EmotionId, Option<MotiveId>)>,
    last_action_t: f64,
    last_candidate: Option<u32>,
    actions: u64,
}

impl Selector {
    /// A selector with a seed.
    pub fn new(seed: u64) -> Self {
        Selector {
            seed,
            draws: 0,
            pair: None,
            held: 0,
            acted: None,
            last_action_t: f64::NEG_INFINITY,
            last_candidate: None,
            actions: 0,
        }
    }

    /// The selector after a reload: the random stream, the action count and
    /// the cooldown go on; the pair is observed afresh (ids may have moved).
    pub fn carried(&self) -> Selector {
        Selector {
            pair: None,
            held: 0,
            acted: None,
            last_candidate: None,
            ..*self
        }
    }

    /// Observe this tick's pair (and the mood's class, which chooses among
    /// the candidates, not when to act): the action if one is due, and why
    /// it acted or did not.
    #[inline(always)]
    pub fn decide(
        &mut self,
        model: &Model,
        t: f64,
        emotion: EmotionId,
        motive: Option<MotiveId>,
        mood: Option<MoodClass>,
    ) -> Decision {
        let pair = (emotion, motive);
        if self.pair == Some(pair) {
            self.held = self.held.saturating_add(1);
        } else {
            self.pair = Some(pair);
            self.held = 1;
        }
        let b = &model.behaviours;
        let since_last = t - self.last_action_t;
        let reason = if self.acted == Some(pair) {
            Reason::AlreadyActed
        } else if self.held < b.min_dwell {
            Reason::Dwelling
        } else if since_last < b.cooldown {
            Reason::CoolingDown
        } else {
            Reason::Chosen
        };
        let decision = |action, reason| Decision {
            action,
            reason,
            held: self.held,
            since_last,
            excluded: None,
        };
        if reason != Reason::Chosen {
            return decision(None, reason);
        }
        self.acted = Some(pair);
        let Some(range) = candidates_in(model, emotion, motive, mood) else {
            return decision(None, Reason::NoCandidates);
        };
        let n = range.end - range.start;
        let excluded = self
            .last_candidate
            .filter(|&c| n > 1 && c >= range.start && c < range.end);
        let candidate = self.choose(range.start, n);
        self.last_candidate = Some(candidate);
        self.last_action_t = t;
        self.actions += 1;
        let action = Action {
            seq: self.actions,
            candidate,
            emotion,
            motive,
        };
        Decision {
            action: Some(action),
            reason,
            held: self.held,
            since_last,
            excluded,
        }
    }

    /// Pick one of `n` candidates starting at `start`, avoiding the last one.
    fn choose(&mut self, start: u32, n: u32) -> u32 {
        let last = self
            .last_candidate
            .filter(|&c| c >= start && c < start + n)
            .map(|c| c - start);
        let pool = if last.is_some() && n > 1 { n - 1 } else { n };
        let r = self.draw(pool);
        let pick = match last {
            Some(l) if n > 1 && r >= l => r + 1,
            _ => r,
        };
        start + pick
    }

    /// A uniform draw in `0..n` (n >= 1) from the seeded stream.
    fn draw(&mut self, n: u32) -> u32 {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        // Each draw uses two 32-bit words of the stream.
        rng.set_word_pos(u128::from(self.draws) * 2);
        self.draws += 1;
        ((u128::from(rng.next_u64()) * u128::from(n)) >> 64) as u32
    }
}

/// The candidates for an emotion under a motive: motive-specific, general,
/// then neutral's; `None` if there are none at all.
pub fn candidates(model: &Model, emotion: EmotionId, motive: Option<MotiveId>) -> Option<std::ops::Range<u32>> {
    candidates_in(model, emotion, motive, None)
}

/// [`candidates`] in a mood: the candidates for that mood come first
/// (motive-specific, then general), then those for every mood.
pub fn candidates_in(
    model: &Model,
    emotion: EmotionId,
    motive: Option<MotiveId>,
    mood: Option<MoodClass>,
) -> Option<std::ops::Range<u32>> {
    let b = &model.behaviours;
    let n_motives = model.motives.len();
    let in_mood = mood.and_then(|c| {
        let specific = motive
            .and_then(|m| {
                b.mood_specific
                    .get(c.index())?
                    .get(emotion.index() * n_motives + m.index())
            })
            .filter(|r| !r.is_empty());
        let general = || {
            b.mood_general
                .get(c.index())?
                .get(emotion.index())
                .filter(|r| !r.is_empty())
        };
        specific.or_else(general).cloned()
    });
    in_mood.or_else(|| any_mood(model, emotion, motive))
}

/// The candidates for every mood.
fn any_mood(model: &Model, emotion: EmotionId, motive: Option<MotiveId>) -> Option<std::ops::Range<u32>> {
    let b = &model.behaviours;
    let n_motives = model.motives.len();
    let specific = motive
        .and_then(|m| b.specific.get(emotion.index() * n_motives + m.index()))
        .filter(|r| !r.is_empty());
    let general = || b.general.get(emotion.index()).filter(|r| !r.is_empty());
    let neutral = || b.general.get(model.space.neutral().index()).filter(|r| !r.is_empty());
    specific.or_else(general).or_else(neutral).cloned()
}
