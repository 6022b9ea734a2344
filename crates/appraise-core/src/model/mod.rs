//! The resolved model: what the engine runs on.
//!
//! Built once per profile by [`crate::profile`], shared read-only by any
//! number of agents. Every name is resolved to a typed index, conditions are
//! compiled to postfix [`cond::Program`]s, and motives are stored in
//! hierarchy order so that a motive's index is its priority (0 = highest).
//! Names are kept only for output.

mod access;
pub mod atoms;
pub mod cond;
pub mod mood;
mod op;
pub mod space;

use crate::vocab::Unit;
pub mod show;

pub use cond::{Cond, Op, Program};
pub use space::{Classification, EmotionSpace};

macro_rules! id {
    ($(#[$doc:meta])* $name:ident($t:ty)) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub $t);

        impl $name {
            /// The index this id stands for.
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}

id!(/// A percept channel.
    ChannelId(u16));
id!(/// A motive; its index is its priority, 0 the highest.
    MotiveId(u16));
id!(/// An emotion word, or the neutral state (the last id).
    EmotionId(u16));
id!(/// A proxemic zone, 0 the nearest.
    ZoneId(u8));
id!(/// A hold timer (`... for 2s`), one slot of per-agent state.
    HoldId(u16));
id!(/// A gesture of the behaviour vocabulary.
    GestureId(u16));
id!(/// A facial expression of the behaviour vocabulary.
    FaceId(u16));

/// A resolved, checked profile.
#[derive(Debug)]
pub struct Model {
    /// Percept channels, by [`ChannelId`].
    pub(crate) channels: Vec<Channel>,
    /// Motives in hierarchy order, by [`MotiveId`].
    pub(crate) motives: Vec<Motive>,
    /// Named hierarchy groups.
    pub(crate) groups: Vec<Group>,
    /// All compiled conditions.
    pub(crate) program: Program,
    /// Number of hold timers an agent needs.
    pub(crate) holds: usize,
    /// The emotion words and neutral.
    pub(crate) space: EmotionSpace,
    /// How arousal is computed.
    pub(crate) arousal: Arousal,
    /// How valence follows the winner.
    pub(crate) valence: Valence,
    /// The mood and the personality that sets its baseline, if the profile
    /// has `[mood]`.
    pub(crate) mood: Option<mood::Mood>,
    /// Behaviour vocabulary and candidates.
    pub(crate) behaviours: Behaviours,
    /// A hash of the profile's files (paths and text), set by
    /// `profile::load`: a trace's `why` names it, so that `explain` can
    /// tell a trace written with another profile.
    pub(crate) fingerprint: u64,
}

impl Model {
    /// The channel with this name (for decoders and tools, never per tick).
    pub fn channel_by_name(&self, name: &str) -> Option<ChannelId> {
        self.channels
            .iter()
            .position(|c| c.name == name)
            .map(|i| ChannelId(i as u16))
    }

    /// The motive with this name (for tools, never per tick).
    pub fn motive_by_name(&self, name: &str) -> Option<MotiveId> {
        self.motives
            .iter()
            .position(|m| m.name == name)
            .map(|i| MotiveId(i as u16))
    }

    /// The channel behind an id.
    pub fn channel(&self, id: ChannelId) -> Option<&Channel> {
        self.channels.get(id.index())
    }
}

/// A percept channel.
#[derive(Debug, Clone)]
pub struct Channel {
    /// Name, as in frames and conditions.
    pub name: String,
    /// Value type.
    pub kind: ChannelKind,
    /// Intensity per symbol, for stimulus channels (indexed like the values).
    pub intensity: Option<Vec<f64>>,
    /// Seconds a value stays perceived without an update, when percepts are
    /// sampled and held (`run --tick-rate`); `None`: until the next update.
    pub hold: Option<f64>,
}

/// The type of a channel.
#[derive(Debug, Clone, PartialEq)]
pub enum ChannelKind {
    /// true / false.
    Bool,
    /// A number with an optional unit and a valid range.
    Number {
        /// Unit of measure.
        unit: Option<Unit>,
        /// Smallest valid value.
        min: f64,
        /// Largest valid value.
        max: f64,
    },
    /// One of a declared set (at most 64).
    Symbol(Vec<String>),
    /// An opaque identifier.
    Id,
}

impl ChannelKind {
    /// The type's name as users write it.
    pub fn type_name(&self) -> &'static str {
        match self {
            ChannelKind::Bool => "bool",
            ChannelKind::Number { .. } => "number",
            ChannelKind::Symbol(_) => "symbol",
            ChannelKind::Id => "id",
        }
    }
}

/// `type event` or `type time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotiveKind {
    /// Driven by events, step per tick (or rate).
    Event,
    /// Driven by elapsed time: rates only.
    Time,
}

/// How S changes when an event applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Change {
    /// Add this much per tick.
    Step(f64),
    /// Add this much per second of the frame's dt.
    Rate(f64),
    /// Jump to this value.
    Set(f64),
}

/// A resolved motive.
#[derive(Debug, Clone)]
pub struct Motive {
    /// Name, for output.
    pub name: String,
    /// Event- or time-based.
    pub kind: MotiveKind,
    /// When an idle motive engages.
    pub triggering: Cond,
    /// When S rises.
    pub satisfying: Cond,
    /// When S falls; `None`: whenever `satisfying` does not hold.
    pub dissatisfying: Option<Cond>,
    /// When an engaged motive disengages; `None`: when `triggering` is false.
    pub release: Option<Cond>,
    /// S on engagement.
    pub initial: f64,
    /// Satisfied at or above this (`+inf` if not given).
    pub max: f64,
    /// Abandoned at or below this (`-inf` if not given).
    pub min: f64,
    /// Change when satisfying.
    pub on_satisfy: Change,
    /// Change when dissatisfying.
    pub on_dissatisfy: Change,
    /// `once per CHANNEL`.
    pub once_per: Option<ChannelId>,
    /// The innermost group, if any.
    pub group: Option<usize>,
    /// The hold timers its conditions use (contiguous ids).
    pub holds: std::ops::Range<u16>,
    /// Its four conditions as terms over the atom mask, when each has a
    /// table, held as a whole or not held ([`Motive::tabulate`]): the
    /// tick's fast path.
    pub tabled: Option<Tabled>,
}

/// A motive's conditions as terms over the atom mask (see
/// [`cond::Terms`]), in the order of [`Tabled::TRIGGERING`] and the others,
/// defaults made explicit: no `dissatisfying` always holds, no `release` is
/// `not triggering`. A condition held as a whole (`not human_present for
/// 3s`) is its inner condition's terms and a timer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tabled {
    /// Triggering, satisfying, dissatisfying and release.
    pub conds: [cond::Terms; 4],
    /// For a condition held as a whole, its timer and the seconds it needs.
    pub timers: [Option<(HoldId, f64)>; 4],
    /// Bit k: condition k is held (its timer must see every tick).
    pub timed: u8,
    /// No `release` was given and `triggering` is held: release is the
    /// negation of the held value (for a `triggering` that is not held, the
    /// release's terms are its complement).
    pub implicit_release: bool,
    /// Whether a condition reads the motive's own `satisfied` or `abandoned`.
    pub own: bool,
}

impl Tabled {
    /// The place of `triggering` in [`Tabled::conds`].
    pub const TRIGGERING: usize = 0;
    /// The place of `satisfying`.
    pub const SATISFYING: usize = 1;
    /// The place of `dissatisfying`.
    pub const DISSATISFYING: usize = 2;
    /// The place of `release`.
    pub const RELEASE: usize = 3;
}

impl Motive {
    /// Its conditions as terms, when each of them has a table (held as a
    /// whole or not held) that fits in [`cond::MAX_TERMS`] terms.
    pub fn tabulate(&self, program: &Program) -> Option<Tabled> {
        // A condition's terms, and its timer when it is held as a whole.
        let compile = |c: &Cond| -> Option<(cond::Terms, Option<(HoldId, f64)>)> {
            let terms = cond::Terms::of(c.table?)?;
            match c.held_by {
                None if !c.has_holds => Some((terms, None)),
                Some(at) => match program.ops.get(at as usize) {
                    Some(Op::Hold(id, secs)) => Some((terms, Some((*id, *secs)))),
                    _ => None,
                },
                None => None,
            }
        };
        let always = (cond::Terms::ALWAYS, None);
        let triggering = compile(&self.triggering)?;
        let satisfying = compile(&self.satisfying)?;
        let dissatisfying = match &self.dissatisfying {
            Some(c) => compile(c)?,
            None => always,
        };
        let release = match (&self.release, triggering) {
            (Some(c), _) => compile(c)?,
            (None, (terms, None)) => (terms.complement(), None),
            (None, (_, Some(_))) => always,
        };
        let all = [triggering, satisfying, dissatisfying, release];
        Some(Tabled {
            conds: all.map(|(terms, _)| terms),
            timers: all.map(|(_, timer)| timer),
            timed: all
                .iter()
                .enumerate()
                .filter(|(_, (_, timer))| timer.is_some())
                .fold(0, |mask, (k, _)| mask | 1 << k),
            implicit_release: self.release.is_none() && triggering.1.is_some(),
            own: all.iter().any(|(terms, _)| terms.reads_own()),
        })
    }
}

/// A named run of motives in the hierarchy.
#[derive(Debug, Clone)]
pub struct Group {
    /// Group name.
    pub name: String,
    /// First motive.
    pub first: MotiveId,
    /// Number of motives (including nested groups).
    pub len: usize,
}

/// A proxemic zone.
#[derive(Debug, Clone)]
pub struct Zone {
    /// Name, for conditions and output.
    pub name: String,
    /// Exclusive upper bound in metres (`+inf` for the last).
    pub below: f64,
    /// Share of the stimulus.
    pub stimulus_weight: f64,
    /// Share of the zone intensity.
    pub zone_weight: f64,
    /// The zone's own intensity.
    pub zone_intensity: f64,
}

/// The overall-intensity formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntensityForm {
    /// Algorithm 1.
    Zones,
    /// rf * face + pr * proximity + sm * stimulus.
    Weighted {
        /// The recognised-face channel.
        face: ChannelId,
        /// Weight of the face.
        rf: f64,
        /// Weight of proximity.
        pr: f64,
        /// Weight of the stimulus.
        sm: f64,
    },
}

/// Arousal's decay: per tick (the paper's `step`) or per second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Decay {
    /// This much per decaying tick, whatever the frame rate.
    PerTick(f64),
    /// This much per second, times each frame's dt.
    PerSecond(f64),
}

/// When arousal decays (the two readings of Algorithm 1's test).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DecayWhen {
    /// The overall intensity did not change: the test as printed.
    #[default]
    Unchanged,
    /// The overall intensity is zero: nothing is perceived.
    Zero,
}

/// How the intensities of several percepts of one frame combine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Combine {
    /// The strongest percept.
    #[default]
    Max,
    /// The sum, clamped to 1.
    Sum,
    /// The mean of the percepts present.
    Mean,
}

/// The arousal model.
#[derive(Debug, Clone)]
pub struct Arousal {
    /// Intensity formula.
    pub form: IntensityForm,
    /// How percepts combine into the stimulus.
    pub combine: Combine,
    /// How much arousal decays, and per what.
    pub decay: Decay,
    /// When it decays.
    pub decay_when: DecayWhen,
    /// Gain on a changed intensity.
    pub weight: f64,
    /// "No change" tolerance.
    pub epsilon: f64,
    /// The distance channel.
    pub distance: ChannelId,
    /// Zones, nearest first; the last is where an absent distance puts a person.
    pub zones: Vec<Zone>,
    /// Stimulus channels (symbol channels with intensity tables), with
    /// their tables: a tick reads them without looking the channel up.
    pub stimuli: Vec<Stimulus>,
}

/// A stimulus channel and the intensity of each of its symbols.
#[derive(Debug, Clone, PartialEq)]
pub struct Stimulus {
    /// The channel.
    pub channel: ChannelId,
    /// The intensity of symbol `i`, by `i`.
    pub intensity: Vec<f64>,
}

impl Arousal {
    /// The zone a distance falls in; absent = the farthest zone.
    pub fn zone_of(&self, distance: Option<f64>) -> ZoneId {
        let last = self.zones.len().saturating_sub(1);
        let i = match distance {
            Some(d) => self.zones.iter().position(|z| d < z.below).unwrap_or(last),
            None => last,
        };
        ZoneId(i as u8)
    }
}

/// The valence model.
#[derive(Debug, Clone, Copy)]
pub struct Valence {
    /// Largest change per tick.
    pub weight: f64,
}

/// A gesture lexeme.
#[derive(Debug, Clone)]
pub struct Gesture {
    /// Profile name (robin dialect).
    pub name: String,
    /// BML lexeme.
    pub lexeme: String,
    /// BML mode.
    pub mode: Option<String>,
}

/// A face lexeme.
#[derive(Debug, Clone)]
pub struct Face {
    /// Profile name (robin dialect).
    pub name: String,
    /// BML faceLexeme.
    pub lexeme: String,
}

/// One candidate behaviour.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Gesture, if any.
    pub gesture: Option<GestureId>,
    /// Face and amount, if any.
    pub face: Option<(FaceId, f64)>,
    /// Speech text, if any.
    pub speech: Option<String>,
}

/// Behaviour vocabulary and the candidates for each emotion.
#[derive(Debug, Clone, Default)]
pub struct Behaviours {
    /// BML characterId.
    pub character_id: String,
    /// Ticks a pair must hold.
    pub min_dwell: u32,
    /// Seconds between actions.
    pub cooldown: f64,
    /// Gestures by id.
    pub gestures: Vec<Gesture>,
    /// Faces by id.
    pub faces: Vec<Face>,
    /// All candidates; the tables below hold ranges into it.
    pub candidates: Vec<Candidate>,
    /// Per emotion: the general candidates.
    pub general: Vec<std::ops::Range<u32>>,
    /// Per (emotion * motives + motive): the motive-specific candidates.
    pub specific: Vec<std::ops::Range<u32>>,
    /// Per mood class ([`mood::MoodClass::index`]): the candidates only
    /// for that mood, laid out as `general` (empty without `[mood]`).
    pub mood_general: [Vec<std::ops::Range<u32>>; 2],
    /// Per mood class: laid out as `specific`.
    pub mood_specific: [Vec<std::ops::Range<u32>>; 2],
}
