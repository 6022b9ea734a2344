//! The one writer of a tick, for every host: its action as an XML
//! document and its trace line (JSON, fast or explained, or the text
//! digest), an agent named in both when it is one of many. `run`,
//! `run --agents` (the crowd's workers), the dashboard's publisher and the
//! ROS node all write through it, so a tick looks the same whichever door
//! it left by.

use std::io::{self, Write};

use super::fast_trace::FastTrace;
use super::{trace, xml};
use crate::model::Model;
use crate::engine::Ticked;

/// The trace's form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceKind {
    /// JSON Lines, full precision.
    Json,
    /// The fixed-width digest (led by the agent's id, for many agents).
    Text,
}

/// How a tick is written, and what is kept between ticks for it.
#[derive(Debug)]
pub struct TickWriter {
    /// The actions' XML dialect and whether it is indented; `None`: no
    /// action documents.
    actions: Option<(xml::Dialect, bool)>,
    trace: Option<TraceKind>,
    /// The fast JSON writer's pieces, for the model of this fingerprint
    /// (made again when a reload swaps another model in).
    fast: Option<(u64, FastTrace)>,
}

impl TickWriter {
    /// A writer of action documents in `actions` (dialect, indented) and
    /// of trace lines in `trace`, either of them left out when `None`.
    pub fn new(actions: Option<(xml::Dialect, bool)>, trace: Option<TraceKind>) -> TickWriter {
        TickWriter {
            actions,
            trace,
            fast: None,
        }
    }

    /// The trace's form, if a trace is written.
    pub fn trace_kind(&self) -> Option<TraceKind> {
        self.trace
    }

    /// Append the tick's action document (if it has an action) to
    /// `action`, and its trace line to `trace`; `agent` names the agent
    /// (BML `characterId`, the trace line's `agent`, the digest's lead).
    pub fn write(
        &mut self,
        done: &Ticked<'_>,
        agent: Option<&str>,
        action: &mut Vec<u8>,
        trace: &mut Vec<u8>,
    ) -> io::Result<()> {
        let (model, tick) = (done.model, done.tick);
        let id = tick.action.as_ref().map(xml::action_id);
        if let (Some(a), Some((dialect, pretty))) = (tick.action.as_ref(), self.actions) {
            xml::write_action_for(action, model, tick, a, dialect, pretty, agent)?;
        }
        match self.trace {
            Some(TraceKind::Json) => match done.why {
                Some(why) => trace::write_full(
                    trace,
                    model,
                    tick,
                    id.as_deref(),
                    done.resync,
                    agent,
                    Some((why, done.percepts)),
                )?,
                None => self
                    .fast_for(model)
                    .write(trace, tick, id.as_deref(), done.resync, agent)?,
            },
            Some(TraceKind::Text) => {
                let mark = if done.resync { " resync" } else { "" };
                let digest = trace::digest_line(model, tick, id.as_deref());
                match agent {
                    Some(a) => writeln!(trace, "{a} {digest}{mark}")?,
                    None => writeln!(trace, "{digest}{mark}")?,
                }
            }
            None => {}
        }
        Ok(())
    }

    /// The fast writer for `model`, made on the first tick and after a
    /// reload (the fingerprint changes) or when its names do not fit.
    fn fast_for(&mut self, model: &Model) -> &FastTrace {
        let stale = self
            .fast
            .as_ref()
            .is_none_or(|(f, w)| *f != model.fingerprint || !w.fits(model));
        if stale {
            self.fast = None;
        }
        &self
            .fast
            .get_or_insert_with(|| (model.fingerprint, FastTrace::new(model)))
            .1
    }
}
