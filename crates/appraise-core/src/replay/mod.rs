//! A replay session: lines of percept JSON in, ticks out.
//!
//! Owns one agent and the scratch buffers, so replaying a stream allocates
//! nothing per frame. Bad lines are reported as values and leave the agent
//! untouched; what to do with them (skip or stop) is the caller's choice.
//!
//! Two time models:
//!
//! - **One frame, one tick** ([`Session::feed`]): every line is a whole
//!   frame (a missing channel is not perceived) and runs a tick at its `t`.
//! - **Sampled and held** ([`Session::update`], `run --tick-rate`): ticks run
//!   at a fixed rate; each line is an update that may carry only some
//!   channels, merged into the current percepts. A channel with a `hold`
//!   reads as not perceived once that long has passed without an update.
//!   Ticks are scheduled on the engine's time, which comes from the updates'
//!   `t` (replaying a log) or from the caller's clock (a live stream).
//!
//! Either way time stamps go through a [`Clock`], so no single frame can
//! stop the session.

pub mod ahead;
mod held;

use held::Held;

use std::sync::Arc;

use crate::clock::{Clock, Verdict};
use crate::config::SessionConfig;
use crate::engine::{self, Agent, Frame, Slot, Tick, Why};
use crate::input::admit::Raw;
use crate::input::{Decoder, FrameError};
use crate::model::Model;

/// Most ticks one call runs before skipping ahead (a process that stalled
/// catches up to now, not through every tick it missed).
pub const MAX_CATCH_UP: u64 = 10_000;

pub use crate::config::DEFAULT_RATE_HZ;

/// One agent replaying one stream.
pub struct Session {
    model: Arc<Model>,
    decoder: Decoder,
    /// The agent's state.
    pub agent: Agent,
    frame: Frame,
    report: Tick,
    /// Explanations, when asked for ([`Session::explaining`]).
    why: Option<Box<Why>>,
    /// Keys the decoder passes over ([`Session::skipping`]).
    skip: Vec<String>,
    rate: f64,
    /// Whether a frame has carried `t`.
    timed: bool,
    clock: Clock,
    /// Whether the clock resynchronised since the last tick.
    resynced: bool,
    /// Whether it had on the frame of the last tick (its [`Ticked::resync`]).
    last_resync: bool,
    /// Lines admitted so far (the place of a line without `t`).
    admitted: u64,
    /// Sample-and-hold state, in `--tick-rate` mode.
    held: Held,
}

pub use crate::engine::Ticked;

/// What one update did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Applied {
    /// The line was blank.
    Nothing,
    /// Merged into the current percepts.
    Merged,
}

/// A copy of the session as it is now (a what-if branch): the same agent,
/// clock and settings, going on apart from the original.
impl Clone for Session {
    fn clone(&self) -> Self {
        Session {
            model: Arc::clone(&self.model),
            // The decoder holds only scratch buffers besides its keys.
            decoder: Decoder::new(Arc::clone(&self.model)).skipping(&self.skip),
            agent: self.agent.clone(),
            frame: self.frame.clone(),
            report: self.report.clone(),
            why: self.why.clone(),
            skip: self.skip.clone(),
            rate: self.rate,
            timed: self.timed,
            clock: self.clock.clone(),
            resynced: self.resynced,
            last_resync: self.last_resync,
            admitted: self.admitted,
            held: self.held.clone(),
        }
    }
}

impl Session {
    /// A fresh agent for `model`, keeping time and choosing behaviours as
    /// `config` says.
    pub fn new(model: &Arc<Model>, config: SessionConfig) -> Self {
        let model = Arc::clone(model);
        let rate = config.rate.hz();
        Session {
            decoder: Decoder::new(Arc::clone(&model)),
            agent: Agent::with_seed(&model, config.seed),
            frame: Frame::new(&model),
            report: Tick::new(&model),
            why: None,
            skip: Vec::new(),
            held: Held::new(&model),
            model,
            rate,
            timed: false,
            clock: Clock::new(config.max_gap.seconds(), 1.0 / rate),
            resynced: false,
            last_resync: false,
            admitted: 0,
        }
    }

    /// The model this session runs.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Switch to another model between two frames. Motive states carry over
    /// by name (motives that are new start idle), and so do hold timers of
    /// motives whose conditions use as many; arousal, valence, time and the
    /// behaviour seed carry over, and so do held percepts (by channel name).
    pub fn swap_model(&mut self, model: Arc<Model>) {
        let agent = self.agent.carried_to(&self.model, &model);
        self.decoder = Decoder::new(Arc::clone(&model)).skipping(&self.skip);
        self.frame = Frame::new(&model);
        self.report = Tick::new(&model);
        if self.why.is_some() {
            self.why = Some(Box::new(Why::new(&model)));
        }
        // Held percepts carry over by channel name (a presence reported
        // once is still there after a reload).
        let mut held = Held::new(&model);
        for (i, c) in model.channels.iter().enumerate() {
            let Some(old) = self.model.channel_by_name(&c.name) else {
                continue;
            };
            let same_kind = self.model.channel(old).is_some_and(|o| o.kind == c.kind);
            if let (true, Some(slot), Some(at)) = (
                same_kind,
                self.held.frame.slots.get(old.index()),
                self.held.updated.get(old.index()),
            ) {
                if let (Some(h), Some(u)) = (held.frame.slots.get_mut(i), held.updated.get_mut(i)) {
                    *h = *slot;
                    *u = *at;
                }
            }
        }
        held.next_tick = self.held.next_tick;
        held.ticks = self.held.ticks;
        held.start = self.held.start;
        held.pending = self.held.pending;
        self.held = held;
        self.agent = agent;
        self.model = model;
    }

    /// The engine time of a line's stamp (or of its place in the stream),
    /// through the clock's policy.
    fn admit(&mut self, stamp: Option<f64>) -> Result<f64, FrameError> {
        let t = self.admit_stamp(stamp)?;
        self.admitted += 1;
        Ok(t)
    }

    fn admit_stamp(&mut self, stamp: Option<f64>) -> Result<f64, FrameError> {
        // Without `t`: tick / rate while no frame had one; after a timed
        // frame, the previous time plus one frame period.
        let stamp = match (stamp, self.clock.last_stamp()) {
            (Some(t), _) => {
                self.timed = true;
                t
            }
            (None, Some(last)) if self.timed => last + 1.0 / self.rate,
            (None, _) => self.admitted as f64 / self.rate,
        };
        match self.clock.admit(stamp) {
            Verdict::Accept { t, resynced } => {
                // Kept until a tick reports it (several updates may come
                // between two ticks).
                self.resynced |= resynced;
                Ok(t)
            }
            Verdict::Skip { report, why } => {
                Err(FrameError::new(Some("t".to_string()), why).quiet(!report).passed_over())
            }
            Verdict::Absurd(why) => Err(FrameError::new(Some("t".to_string()), why)),
        }
    }

    /// Decode a line and run a tick on it. A blank line is no frame
    /// (`Ok(None)`); a bad one is an error and changes nothing.
    pub fn feed(&mut self, line: &str) -> Result<Option<Ticked<'_>>, FrameError> {
        if line.trim().is_empty() {
            return Ok(None);
        }
        let stamp = self.decoder.decode(line, &mut self.frame)?;
        let t = self.admit(stamp)?;
        self.frame.t = t;
        self.tick();
        Ok(Some(self.last_ticked()))
    }

    /// Like [`Session::feed`], but the frame's time is `now` (a live
    /// stream's clock), whatever its `t` says.
    pub fn feed_at(&mut self, line: &str, now: f64) -> Result<Option<Ticked<'_>>, FrameError> {
        if line.trim().is_empty() {
            return Ok(None);
        }
        self.decoder.decode(line, &mut self.frame)?;
        let t = self.clock.monotonic(now);
        self.admitted += 1;
        self.frame.t = t;
        self.tick();
        Ok(Some(self.last_ticked()))
    }

    /// [`Session::feed`] on a frame given as `(key, value)` pairs (an
    /// embedder's own data) instead of a JSON line: the same keys, checks
    /// and clock, so the same tick; a bad frame is an error and changes
    /// nothing.
    pub fn feed_pairs<'a, K: AsRef<str>>(
        &mut self,
        pairs: impl IntoIterator<Item = (K, Raw<'a>)>,
    ) -> Result<Ticked<'_>, FrameError> {
        let stamp = self.decoder.decode_pairs(pairs, &mut self.frame)?;
        let t = self.admit(stamp)?;
        self.frame.t = t;
        self.tick();
        Ok(self.last_ticked())
    }

    /// A decoder like this session's own (same model, same skipped keys),
    /// to decode lines elsewhere for [`Session::feed_decoded`].
    pub fn decoder(&self) -> Decoder {
        Decoder::new(Arc::clone(&self.model)).skipping(&self.skip)
    }

    /// [`Session::feed`] on a line already decoded by [`Session::decoder`]:
    /// its `t` (if it gave one) and its slots. The same admission and tick,
    /// so the same output.
    pub fn feed_decoded(&mut self, stamp: Option<f64>, slots: &[Slot]) -> Result<Ticked<'_>, FrameError> {
        let t = self.admit(stamp)?;
        for (to, from) in self.frame.slots.iter_mut().zip(slots) {
            *to = *from;
        }
        self.frame.t = t;
        self.tick();
        Ok(self.last_ticked())
    }

    /// Start the fixed-rate schedule at engine time `t0` (a live robot
    /// ticks from the start, perceiving or not); otherwise it starts at the
    /// first update.
    pub fn start_ticks(&mut self, t0: f64) {
        self.held.next_tick = Some(t0);
        self.held.start = t0;
        self.held.ticks = 0;
    }

    /// This session passing over keys that are not percepts (the agent key
    /// of a many-agent stream).
    pub fn skipping(mut self, keys: &[String]) -> Self {
        self.skip = keys.to_vec();
        self.decoder = Decoder::new(Arc::clone(&self.model)).skipping(keys);
        self
    }

    /// This session explaining every tick (see [`engine::why`]): the
    /// ticks are the same, and [`Ticked::why`] says why.
    pub fn explaining(mut self) -> Self {
        self.why = Some(Box::new(Why::new(&self.model)));
        self
    }

    /// Tick on the current frame; the resynchronisation since the last
    /// tick is this one's.
    fn tick(&mut self) {
        self.last_resync = std::mem::take(&mut self.resynced);
        match self.why.as_deref_mut() {
            Some(why) => engine::tick_explained(&self.model, &mut self.agent, &self.frame, &mut self.report, why),
            None => engine::tick(&self.model, &mut self.agent, &self.frame, &mut self.report),
        }
    }

    /// Run a tick on an already decoded frame (for generated input).
    pub fn feed_frame(&mut self, frame: &Frame) -> Ticked<'_> {
        // Kept as the current frame, so that the tick handed out shows
        // the percepts it saw.
        self.frame.clone_from(frame);
        self.tick();
        self.last_ticked()
    }

    /// The last tick's report.
    pub fn last(&self) -> &Tick {
        &self.report
    }

    /// The last tick, with its percepts, as its feed returned it.
    pub fn last_ticked(&self) -> Ticked<'_> {
        Ticked {
            model: &self.model,
            tick: &self.report,
            percepts: &self.frame.slots,
            resync: self.last_resync,
            why: self.why.as_deref(),
        }
    }
}
