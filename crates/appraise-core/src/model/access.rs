//! What a `Model` holds, read from outside the core: its fields are the
//! core's own (only the resolver builds a model), these are the reads.

use super::mood::Mood;
use super::{Arousal, Behaviours, Channel, EmotionSpace, Group, Model, Motive, MotiveId, Program, Valence};

impl Model {
    /// Percept channels, by [`ChannelId`].
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Motives in hierarchy order, by [`MotiveId`].
    pub fn motives(&self) -> &[Motive] {
        &self.motives
    }

    /// Named hierarchy groups.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// All compiled conditions.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// Number of hold timers an agent needs.
    pub fn holds(&self) -> usize {
        self.holds
    }

    /// The emotion words and neutral.
    pub fn space(&self) -> &EmotionSpace {
        &self.space
    }

    /// How arousal is computed.
    pub fn arousal(&self) -> &Arousal {
        &self.arousal
    }

    /// How valence follows the winner.
    pub fn valence(&self) -> &Valence {
        &self.valence
    }

    /// The mood and the personality that sets its baseline, if the profile has `[mood]`.
    pub fn mood(&self) -> Option<&Mood> {
        self.mood.as_ref()
    }

    /// Behaviour vocabulary and candidates.
    pub fn behaviours(&self) -> &Behaviours {
        &self.behaviours
    }

    /// A hash of the profile's files (paths and text): a trace's `why` names it, so that `explain` can tell a trace written with another profile.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// The motive behind an id.
    pub fn motive(&self, id: MotiveId) -> Option<&Motive> {
        self.motives.get(id.index())
    }
}

