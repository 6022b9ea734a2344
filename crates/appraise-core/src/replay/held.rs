//! The sampled-and-held time model of a [`Session`] (`run --tick-rate`,
//! `appraise ros`): updates merge into the held percepts, ticks run at a
//! fixed rate on the engine's time, a channel with a `hold` expires.

use super::{Applied, MAX_CATCH_UP, Session, Ticked};
use crate::engine::{Frame, Slot};
use crate::input::{FrameError, admit};
use crate::model::{ChannelId, Model};

/// Percepts sampled and held between ticks.
#[derive(Clone)]
pub(super) struct Held {
    /// The current value of each channel.
    pub(super) frame: Frame,
    /// The update being decoded (scratch: the tick frame is built apart).
    pub(super) update: Frame,
    /// Engine time of each channel's last update.
    pub(super) updated: Vec<f64>,
    /// Engine time of the next tick, once the first update has come.
    pub(super) next_tick: Option<f64>,
    /// Ticks run so far at the fixed rate (the schedule is `start + k / rate`,
    /// counted, so it does not drift).
    pub(super) ticks: u64,
    /// Time of the first tick.
    pub(super) start: f64,
    /// Whether an update came after the last tick.
    pub(super) pending: bool,
}

impl Held {
    pub(super) fn new(model: &Model) -> Self {
        Held {
            frame: Frame::new(model),
            update: Frame::new(model),
            updated: vec![f64::NEG_INFINITY; model.channels.len()],
            next_tick: None,
            ticks: 0,
            start: 0.0,
            pending: false,
        }
    }
}

impl Session {
    /// Merge an update into the held percepts (`--tick-rate` mode). Its
    /// time is `now` when the caller keeps the clock (a live stream), else
    /// the line's `t`. Ticks due before it run first, each handed to `emit`.
    pub fn update<E>(
        &mut self,
        line: &str,
        now: Option<f64>,
        mut emit: impl FnMut(Ticked<'_>) -> Result<(), E>,
    ) -> Result<Result<Applied, FrameError>, E> {
        if line.trim().is_empty() {
            return Ok(Ok(Applied::Nothing));
        }
        let stamp = match self.decoder.decode(line, &mut self.held.update) {
            Ok(s) => s,
            Err(e) => return Ok(Err(e)),
        };
        let resynced_before = std::mem::take(&mut self.resynced);
        let t = match now {
            Some(now) => {
                self.admitted += 1;
                self.clock.monotonic(now)
            }
            None => match self.admit(stamp) {
                Ok(t) => t,
                Err(e) => {
                    self.resynced |= resynced_before;
                    return Ok(Err(e));
                }
            },
        };
        // Ticks strictly before the update see the percepts before it (and
        // the resynchronisation, if this update made one, is marked on the
        // first tick after it).
        let resynced_now = std::mem::replace(&mut self.resynced, resynced_before);
        self.run_ticks(|next| next < t, &mut emit)?;
        self.resynced |= resynced_now;
        self.start_if_first(t);
        for (i, slot) in self.held.update.slots.iter().enumerate() {
            if self.decoder.set_in_last(ChannelId(i as u16)) {
                if let (Some(h), Some(u)) = (self.held.frame.slots.get_mut(i), self.held.updated.get_mut(i)) {
                    *h = *slot;
                    *u = t;
                }
            }
        }
        self.held.pending = true;
        Ok(Ok(Applied::Merged))
    }

    /// Merge values that did not come as a line (a ROS message turned into
    /// channel values) at engine time `now`, after the ticks due before it.
    /// Each value goes through the check a frame's value does
    /// ([`admit::recheck`]: range, finiteness, symbols); the refused are
    /// left out and returned, with their channel's name and the reason.
    pub fn update_values<E>(
        &mut self,
        values: &[(ChannelId, Slot)],
        now: f64,
        mut emit: impl FnMut(Ticked<'_>) -> Result<(), E>,
    ) -> Result<Vec<String>, E> {
        let ticked = self.run_ticks(|next| next < now, &mut emit);
        let now = self.clock.monotonic(now);
        self.start_if_first(now);
        let mut refused = Vec::new();
        for &(c, slot) in values {
            let Some(channel) = self.model.channel(c) else { continue };
            let slot = match admit::recheck(&channel.kind, slot) {
                Ok(slot) => slot,
                Err(e) => {
                    refused.push(format!("`{}`: {e}", channel.name));
                    continue;
                }
            };
            if let (Some(h), Some(u)) = (
                self.held.frame.slots.get_mut(c.index()),
                self.held.updated.get_mut(c.index()),
            ) {
                *h = slot;
                *u = now;
            }
        }
        self.held.pending = true;
        ticked.map(|()| refused)
    }

    fn start_if_first(&mut self, t: f64) {
        if self.held.next_tick.is_none() {
            self.held.next_tick = Some(t);
            self.held.start = t;
        }
    }

    /// Run the ticks due at or before engine time `now` (a live stream's
    /// clock; `--tick-rate` mode).
    pub fn advance_to<E>(&mut self, now: f64, mut emit: impl FnMut(Ticked<'_>) -> Result<(), E>) -> Result<(), E> {
        self.run_ticks(|next| next <= now, &mut emit)
    }

    /// At the end of the stream: one last tick if updates came after the
    /// last one, so that every update is seen.
    pub fn finish<E>(&mut self, mut emit: impl FnMut(Ticked<'_>) -> Result<(), E>) -> Result<(), E> {
        if self.held.pending {
            let mut once = true;
            self.run_ticks(|_| std::mem::take(&mut once), &mut emit)?;
        }
        Ok(())
    }

    /// The engine time of the next scheduled tick.
    pub fn next_tick(&self) -> Option<f64> {
        self.held.next_tick
    }

    /// Run scheduled ticks while `due(next)` holds.
    fn run_ticks<E>(
        &mut self,
        mut due: impl FnMut(f64) -> bool,
        emit: &mut impl FnMut(Ticked<'_>) -> Result<(), E>,
    ) -> Result<(), E> {
        let mut run = 0u64;
        while let Some(next) = self.held.next_tick.filter(|n| due(*n)) {
            // Far behind (a stalled process, a long gap at a high rate):
            // skip to the last due tick instead of a burst without end.
            run += 1;
            if run > MAX_CATCH_UP {
                // Jump a chunk at a time while the chunk's end is still due,
                // then tick the last stretch.
                let mut k = self.held.ticks;
                while due(self.held.start + (k + MAX_CATCH_UP) as f64 / self.rate) {
                    k += MAX_CATCH_UP;
                }
                self.held.ticks = k;
                self.held.next_tick = Some(self.held.start + k as f64 / self.rate);
                run = 0;
                continue;
            }
            self.held_frame_at(next);
            self.tick();
            // The schedule moves on before the tick is handed out, so a
            // failing `emit` never runs the same tick twice.
            self.held.pending = false;
            self.held.ticks += 1;
            self.held.next_tick = Some(self.held.start + self.held.ticks as f64 / self.rate);
            emit(self.last_ticked())?;
        }
        Ok(())
    }

    /// The tick frame at time `t`: the held values, those past their hold
    /// read as not perceived.
    fn held_frame_at(&mut self, t: f64) {
        self.frame.t = t;
        for (i, (out, (held, updated))) in self
            .frame
            .slots
            .iter_mut()
            .zip(self.held.frame.slots.iter().zip(&self.held.updated))
            .enumerate()
        {
            let expired = self
                .model
                .channels
                .get(i)
                .and_then(|c| c.hold)
                .is_some_and(|h| t - updated > h + 1e-9);
            *out = if expired { Slot::Absent } else { *held };
        }
    }
}
