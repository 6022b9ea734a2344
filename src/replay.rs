//! A replay session: lines of percept JSON in, ticks out.
//!
//! Owns one agent and the scratch buffers, so replaying a stream allocates
//! nothing per frame. Bad lines are reported as values and leave the agent
//! untouched; what to do with them (skip or stop) is the caller's choice.

use std::sync::Arc;

use crate::engine::{self, Agent, Frame, Tick};
use crate::input::{Decoder, FrameError};
use crate::model::Model;

/// Default frame rate for frames without `t`.
pub const DEFAULT_RATE_HZ: f64 = 10.0;

/// One agent replaying one stream.
pub struct Session {
    model: Arc<Model>,
    decoder: Decoder,
    /// The agent's state.
    pub agent: Agent,
    frame: Frame,
    report: Tick,
    rate: f64,
    /// Whether a frame has carried `t`.
    timed: bool,
}

impl Session {
    /// A fresh agent for `model`; frames without `t` are `rate_hz` apart;
    /// behaviour choices follow `seed`.
    pub fn new(model: &Arc<Model>, rate_hz: f64, seed: u64) -> Self {
        let model = Arc::clone(model);
        Session {
            decoder: Decoder::new(Arc::clone(&model)),
            agent: Agent::with_seed(&model, seed),
            frame: Frame::new(&model),
            report: Tick::new(&model),
            model,
            rate: if rate_hz.is_finite() && rate_hz > 0.0 {
                rate_hz
            } else {
                DEFAULT_RATE_HZ
            },
            timed: false,
        }
    }

    /// The model this session runs.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Switch to another model between two frames. Motive states carry over
    /// by name (motives that are new start idle); arousal, valence, time and
    /// the behaviour seed carry over; hold timers start afresh.
    pub fn swap_model(&mut self, model: Arc<Model>) {
        let agent = self.agent.carried_to(&self.model, &model);
        self.decoder = Decoder::new(Arc::clone(&model));
        self.frame = Frame::new(&model);
        self.report = Tick::new(&model);
        self.agent = agent;
        self.model = model;
    }

    /// Decode a line and run a tick on it. A blank line is no frame
    /// (`Ok(None)`); a bad one is an error and changes nothing.
    pub fn feed(&mut self, line: &str) -> Result<Option<&Tick>, FrameError> {
        if line.trim().is_empty() {
            return Ok(None);
        }
        let t = self.decoder.decode(line, &mut self.frame)?;
        // Without `t`: tick / rate while no frame had one; after a timed
        // frame, the previous time plus one frame period.
        let t = match (t, self.agent.last_t) {
            (Some(t), _) => {
                self.timed = true;
                t
            }
            (None, Some(last)) if self.timed => last + 1.0 / self.rate,
            (None, _) => self.agent.ticks as f64 / self.rate,
        };
        if let Some(last) = self.agent.last_t {
            if t < last {
                return Err(FrameError {
                    field: Some("t".to_string()),
                    message: format!("time {t} is earlier than the previous frame's {last}"),
                });
            }
        }
        self.frame.t = t;
        engine::tick(&self.model, &mut self.agent, &self.frame, &mut self.report);
        Ok(Some(&self.report))
    }

    /// Run a tick on an already decoded frame (for generated input).
    pub fn feed_frame(&mut self, frame: &Frame) -> &Tick {
        engine::tick(&self.model, &mut self.agent, frame, &mut self.report);
        &self.report
    }

    /// The last tick's report.
    pub fn last(&self) -> &Tick {
        &self.report
    }
}
