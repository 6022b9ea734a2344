//! A tick as handed to a host: the report with the model it ran on, the
//! percepts it saw, whether the clock resynchronised on its frame, and why
//! (when asked). Every feed of a session returns one; the writers take one.

use super::{Slot, Tick, Why};
use crate::model::Model;

/// A tick just run, as handed to the caller: the report, the percepts it
/// saw and whether the clock resynchronised on its frame.
#[derive(Clone, Copy)]
pub struct Ticked<'a> {
    /// The model the tick ran on.
    pub model: &'a Model,
    /// What the tick did.
    pub tick: &'a Tick,
    /// The frame's channel values, by channel id.
    pub percepts: &'a [Slot],
    /// Whether the clock was resynchronised on this tick's frame.
    pub resync: bool,
    /// Why the tick came out as it did, when the session explains.
    pub why: Option<&'a Why>,
}


/// A `Ticked` reads as its tick (`ticked.winner`, `ticked.action`).
impl std::ops::Deref for Ticked<'_> {
    type Target = Tick;
    fn deref(&self) -> &Tick {
        self.tick
    }
}

impl std::fmt::Debug for Ticked<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ticked")
            .field("tick", self.tick)
            .field("percepts", &self.percepts)
            .field("resync", &self.resync)
            .field("explained", &self.why.is_some())
            .finish_non_exhaustive()
    }
}
