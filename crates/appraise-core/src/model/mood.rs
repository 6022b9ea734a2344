//! The mood: a slow point in the same (valence, arousal) space as the
//! emotion, pulled by the emotion and drawn back to a baseline that the
//! personality sets (as ALMA does it: Gebhard 2005, with Mehrabian's
//! mapping of the Big Five). Optional: a profile without `[mood]` has none,
//! and runs exactly as before.

use std::cell::Cell;

/// The Big Five, each in [-1, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Personality {
    /// Openness to experience.
    pub openness: f64,
    /// Conscientiousness.
    pub conscientiousness: f64,
    /// Extraversion.
    pub extraversion: f64,
    /// Agreeableness.
    pub agreeableness: f64,
    /// Neuroticism.
    pub neuroticism: f64,
}

impl Personality {
    /// Mehrabian's mapping as ALMA uses it, on the two axes of the
    /// circumplex, with emotional stability S = -neuroticism:
    /// V = 0.21 E + 0.59 A + 0.19 S, A = 0.15 O + 0.30 A - 0.57 S (A on the
    /// right is agreeableness), each clamped to [-1, 1].
    pub fn baseline(&self) -> (f64, f64) {
        let stability = -self.neuroticism;
        let valence = 0.21 * self.extraversion + 0.59 * self.agreeableness + 0.19 * stability;
        let arousal = 0.15 * self.openness + 0.30 * self.agreeableness - 0.57 * stability;
        (valence.clamp(-1.0, 1.0), arousal.clamp(-1.0, 1.0))
    }
}

/// Which side of neutral the mood is on, for behaviours chosen by mood.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MoodClass {
    /// The mood's valence is below -threshold.
    Negative,
    /// The mood's valence is above +threshold.
    Positive,
}

impl MoodClass {
    /// Both classes, in table order.
    pub const ALL: [MoodClass; 2] = [MoodClass::Negative, MoodClass::Positive];

    /// Its name in the behaviour tables and the trace.
    pub fn as_str(self) -> &'static str {
        match self {
            MoodClass::Negative => "negative",
            MoodClass::Positive => "positive",
        }
    }

    /// The class of a name.
    pub fn from_name(name: &str) -> Option<MoodClass> {
        MoodClass::ALL.into_iter().find(|c| c.as_str() == name)
    }

    /// Its index in tables of both classes.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The mood model of a profile (`[mood]`, `[personality]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Mood {
    /// The personality, when one was given.
    pub personality: Option<Personality>,
    /// Where the mood starts and returns to: (valence, arousal).
    pub baseline: (f64, f64),
    /// Seconds: the time constant of the pull toward the emotion, at radius 1.
    pub pull: f64,
    /// Seconds: the half-life of the return to the baseline.
    pub half_life: f64,
    /// Largest distance the mood point moves in one tick.
    pub max_step: f64,
    /// Negative below -threshold, positive above.
    pub threshold: f64,
    /// Share of the mood's valence added to the valence target.
    pub valence_bias: f64,
    /// Arousal decays by its step times (1 + decay_bias * the mood's
    /// valence), never less than nothing.
    pub decay_bias: f64,
}

impl Mood {
    /// The class of a mood point, if it is not neutral.
    pub fn class(&self, valence: f64) -> Option<MoodClass> {
        if valence < -self.threshold {
            Some(MoodClass::Negative)
        } else if valence > self.threshold {
            Some(MoodClass::Positive)
        } else {
            None
        }
    }

    /// One tick of the mood, `dt` seconds after the last: a first-order
    /// pull toward the emotion's point `(v, a)`, as strong as its radius
    /// (a faint emotion barely moves the mood), plus an exponential return
    /// to the baseline with the half-life; the move is at most `max_step`
    /// long, and the point stays in [-1, 1]².
    pub fn step(&self, mood: (f64, f64), emotion: (f64, f64), dt: f64) -> (f64, f64) {
        if dt <= 0.0 {
            return mood;
        }
        let radius = emotion.0.hypot(emotion.1).min(1.0);
        let pull = 1.0 - (-dt * radius / self.pull).exp();
        let back = back_share(dt, self.half_life);
        let mut dv = pull * (emotion.0 - mood.0) + back * (self.baseline.0 - mood.0);
        let mut da = pull * (emotion.1 - mood.1) + back * (self.baseline.1 - mood.1);
        // A move whose coordinates are both within half of max_step is no
        // longer than sqrt(2)/2 of it (and `hypot` is within an ulp of the
        // length), so it needs no length. Doubling is exact, and NaN fails
        // the test: such a move takes the long way, as it always did.
        let short = dv.abs() * 2.0 <= self.max_step && da.abs() * 2.0 <= self.max_step;
        if !short {
            let length = dv.hypot(da);
            if length > self.max_step {
                let k = self.max_step / length;
                dv *= k;
                da *= k;
            }
        }
        ((mood.0 + dv).clamp(-1.0, 1.0), (mood.1 + da).clamp(-1.0, 1.0))
    }
}

thread_local! {
    /// The last `(dt, half_life)` (as bits) and its return share: a run's
    /// frames mostly come at one rate, so one `exp` serves them all.
    static BACK_SHARE: Cell<(u64, u64, f64)> = const { Cell::new((0, 0, 0.0)) };
}

/// The share of the way back to the baseline a mood goes in `dt` seconds
/// (`dt > 0`): `1 - exp(-dt ln 2 / half_life)`, computed once per distinct
/// `(dt, half_life)` in a row, which gives the same bits as every time.
fn back_share(dt: f64, half_life: f64) -> f64 {
    let key = (dt.to_bits(), half_life.to_bits());
    let (d, h, share) = BACK_SHARE.get();
    if (d, h) == key {
        return share;
    }
    let share = 1.0 - (-dt * std::f64::consts::LN_2 / half_life).exp();
    BACK_SHARE.set((key.0, key.1, share));
    share
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mood() -> Mood {
        Mood {
            personality: None,
            baseline: (0.1, -0.1),
            pull: 30.0,
            half_life: 120.0,
            max_step: 0.02,
            threshold: 0.1,
            valence_bias: 0.0,
            decay_bias: 0.0,
        }
    }

    /// Mehrabian's coefficients, on a personality worked by hand.
    #[test]
    fn the_baseline_is_mehrabians_mapping() {
        let p = Personality {
            openness: 0.4,
            conscientiousness: 0.9,
            extraversion: 0.6,
            agreeableness: 0.5,
            neuroticism: -0.3,
        };
        let (v, a) = p.baseline();
        // S = 0.3: V = 0.126 + 0.295 + 0.057, A = 0.06 + 0.15 - 0.171.
        assert!((v - 0.478).abs() < 1e-12, "{v}");
        assert!((a - 0.039).abs() < 1e-12, "{a}");
        let extreme = Personality {
            openness: 1.0,
            conscientiousness: 1.0,
            extraversion: 1.0,
            agreeableness: 1.0,
            neuroticism: 1.0,
        };
        assert_eq!(extreme.baseline().1, 1.0, "clamped");
    }

    /// The step as written out in full: every `exp` and both lengths
    /// computed each time.
    fn step_in_full(m: &Mood, mood: (f64, f64), emotion: (f64, f64), dt: f64) -> (f64, f64) {
        if dt <= 0.0 {
            return mood;
        }
        let radius = emotion.0.hypot(emotion.1).min(1.0);
        let pull = 1.0 - (-dt * radius / m.pull).exp();
        let back = 1.0 - (-dt * std::f64::consts::LN_2 / m.half_life).exp();
        let mut dv = pull * (emotion.0 - mood.0) + back * (m.baseline.0 - mood.0);
        let mut da = pull * (emotion.1 - mood.1) + back * (m.baseline.1 - mood.1);
        let length = dv.hypot(da);
        if length > m.max_step {
            let k = m.max_step / length;
            dv *= k;
            da *= k;
        }
        ((mood.0 + dv).clamp(-1.0, 1.0), (mood.1 + da).clamp(-1.0, 1.0))
    }

    /// The step's shortcuts (the return share kept from the last step with
    /// the same dt and half-life, no length for a short move) give the
    /// bits of the step in full: on random points with gaps that repeat
    /// and change, moves short, long and near max_step, and two moods
    /// taking turns (so the kept share is another's at times).
    #[test]
    fn the_shortcuts_give_the_full_steps_bits() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let moods = [
            mood(),
            Mood {
                half_life: 7.0,
                pull: 0.5,
                max_step: 0.3,
                ..mood()
            },
        ];
        let gaps = [0.1, 0.1, 0.033, 1.0 / 7.0, 2.5, 0.0, -1.0, 40.0];
        let (mut short, mut long) = (0, 0);
        for k in 0..200_000 {
            let m = &moods[k % 2 * usize::from(next() < 0.5)];
            let at = |x: f64| 2.0 * x - 1.0;
            let (p, e) = ((at(next()), at(next())), (at(next()), at(next())));
            let dt = gaps[(next() * gaps.len() as f64) as usize % gaps.len()];
            let full = step_in_full(m, p, e, dt);
            let got = m.step(p, e, dt);
            assert_eq!(
                (got.0.to_bits(), got.1.to_bits()),
                (full.0.to_bits(), full.1.to_bits()),
                "{p:?} toward {e:?} after {dt}s"
            );
            let moved = (full.0 - p.0).hypot(full.1 - p.1);
            if dt > 0.0 && moved < m.max_step * 0.5 {
                short += 1;
            } else if moved > m.max_step * 0.99 {
                long += 1;
            }
        }
        assert!(short > 10_000 && long > 10_000, "short {short}, long {long}");
    }

    /// No step is longer than max_step, even after a long gap.
    #[test]
    fn a_step_is_bounded() {
        let m = mood();
        let next = m.step((0.0, 0.0), (-1.0, 1.0), 30.0);
        assert!((next.0.hypot(next.1) - 0.02).abs() < 1e-12);
        assert_eq!(m.step((0.3, 0.2), (-1.0, 1.0), 0.0), (0.3, 0.2));
    }

    /// With no emotion the mood returns halfway to the baseline in one
    /// half-life.
    #[test]
    fn the_mood_returns_with_its_half_life() {
        let m = Mood {
            max_step: 1.0,
            ..mood()
        };
        let mut p = (-0.5, 0.3);
        for _ in 0..1200 {
            p = m.step(p, (0.0, 0.0), 0.1);
        }
        let (dv, da) = (p.0 - 0.1, p.1 + 0.1);
        assert!((dv - (-0.3)).abs() < 1e-9, "{dv}");
        assert!((da - 0.2).abs() < 1e-9, "{da}");
    }
}
