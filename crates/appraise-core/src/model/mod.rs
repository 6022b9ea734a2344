//! The resolved model: what the engine runs on.
//!
//! Built once per profile by [`crate::profile`], shared read-only by any
//! number of agents. Every name is resolved to a typed index, conditions are
//! compiled to postfix [`cond::Program`]s, and motives are stored in
//! hierarchy order so that a motive's index is its priority (0 = highest).
//! Names are kept only for output.

pub mod atoms;
pub mod cond;
pub mod mood;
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
    pub channels: Vec<Channel>,
    /// Motives in hierarchy order, by [`MotiveId`].
    pub motives: Vec<Motive>,
    /// Named hierarchy groups.
    pub groups: Vec<Group>,
    /// All compiled conditions.
    pub program: Program,
    /// Number of hold timers an agent needs.
    pub holds: usize,
    /// The emotion words and neutral.
    pub space: EmotionSpace,
    /// How arousal is computed.
    pub arousal: Arousal,
    /// How valence follows the winner.
    pub valence: Valence,
    /// The mood and the personality that sets its baseline, if the profile
    /// has `[mood]`.
    pub mood: Option<mood::Mood>,
    /// Behaviour vocabulary and candidates.
    pub behaviours: Behaviours,
    /// A hash of the profile's files (paths and text), set by
    /// `profile::load`: a trace's `why` names it, so that `explain` can
    /// tell a trace written with another profile.
    pub fingerprint: u64,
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
    /// Its four conditions as truth tables, when each has one and none
    /// has a hold timer ([`Motive::tabulate`]): the tick's fast path.
    pub tabled: Option<Tabled>,
}

/// A motive's conditions as truth tables over the atom mask, defaults made
/// explicit: no `dissatisfying` is a table that always holds, no `release`
/// the complement of `triggering`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tabled {
    /// When an idle motive engages.
    pub triggering: cond::Table,
    /// When S rises.
    pub satisfying: cond::Table,
    /// When S falls (unless it rises).
    pub dissatisfying: cond::Table,
    /// When an engaged motive disengages.
    pub release: cond::Table,
    /// Whether a table reads the motive's own `satisfied` or `abandoned`.
    pub own: bool,
}

impl Motive {
    /// Its conditions as tables, when all of them are tabled without a
    /// hold timer.
    pub fn tabulate(&self) -> Option<Tabled> {
        let plain = |c: &Cond| c.table.filter(|_| !c.has_holds);
        let triggering = plain(&self.triggering)?;
        let table = |c: &Option<Cond>, default| match c {
            Some(c) => plain(c),
            None => Some(default),
        };
        let satisfying = plain(&self.satisfying)?;
        let dissatisfying = table(&self.dissatisfying, cond::Table::ALWAYS)?;
        let release = table(&self.release, triggering.complement())?;
        let own = [triggering, satisfying, dissatisfying, release]
            .iter()
            .any(cond::Table::reads_own);
        Some(Tabled {
            triggering,
            satisfying,
            dissatisfying,
            release,
            own,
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
    /// Stimulus channels (symbol channels with intensity tables).
    pub stimuli: Vec<ChannelId>,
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
