//! Where a tick's output goes: the actions' and the trace's streams,
//! written through the core's one tick writer and flushed per tick when
//! live.

use std::io::{self, Write};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::output::tick::TickWriter;
use crate::output::xml::Dialect;
use crate::replay::Ticked;

/// Where output goes, and whether to flush after every frame.
pub(crate) struct Sinks {
    /// Set by SIGINT/SIGTERM.
    pub stop: Option<Arc<AtomicBool>>,
    /// The actions' stream (none when the trace takes stdout).
    pub actions: Option<Box<dyn Write>>,
    /// The trace's stream.
    pub trace: Option<Box<dyn Write>>,
    /// Flush after every tick (a live stream, or a watched profile).
    pub live: bool,
    /// How a tick is written (the core's one tick writer).
    pub writer: TickWriter,
    /// Whether the trace carries `why` (`--why`); a session may explain
    /// for the dashboard without it.
    pub why: bool,
    /// The last action's XML, as written (kept for the dashboard).
    pub action_xml: Vec<u8>,
    /// The trace line being written: serialized into this reused buffer,
    /// then handed to the writer in one call (the writer is a trait
    /// object: a call per JSON token through it cost three times more).
    pub trace_line: Vec<u8>,
}

impl Sinks {
    /// No output of its own (a host that publishes its ticks elsewhere,
    /// as `ros` does): the action's XML is still made, for the dashboard.
    #[cfg_attr(not(feature = "ros2"), allow(dead_code))] // only `ros` has no output of its own
    pub(crate) fn silent(stop: Arc<AtomicBool>, dialect: Dialect) -> Sinks {
        Sinks {
            stop: Some(stop),
            actions: None,
            trace: None,
            live: false,
            writer: TickWriter::new(Some((dialect, false)), None),
            why: false,
            action_xml: Vec::new(),
            trace_line: Vec::new(),
        }
    }
}

/// Write the action (if any) and the trace line of a tick; flush both when
/// live, so that speech, gesture and face leave together and at once.
pub(crate) fn write_tick(sinks: &mut Sinks, done: &Ticked<'_>) -> io::Result<()> {
    sinks.action_xml.clear();
    sinks.trace_line.clear();
    let done = if sinks.why {
        *done
    } else {
        Ticked { why: None, ..*done }
    };
    sinks
        .writer
        .write(&done, None, &mut sinks.action_xml, &mut sinks.trace_line)?;
    if let Some(w) = sinks.actions.as_mut() {
        w.write_all(&sinks.action_xml)?;
    }
    if let Some(w) = sinks.trace.as_mut() {
        w.write_all(&sinks.trace_line)?;
    }
    if sinks.live {
        for w in [sinks.actions.as_mut(), sinks.trace.as_mut()].into_iter().flatten() {
            w.flush()?;
        }
    }
    Ok(())
}
