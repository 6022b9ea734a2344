//! The one tick loop of `appraise run`, `run --agents` and `appraise ros`:
//! lines in (from a file, or from a reader thread for a live stream, through
//! [`lines`]) or channel values polled from a [`Port`] (a ROS node), ticks
//! out, in either time model (one frame one tick, or sampled and held at
//! `--tick-rate`), until the input ends, a signal asks to stop, `--duration`
//! is up, or stdout closes. One agent is a [`Driver`]; many in one stream
//! are [`Many`], the same loop's other [`lines::Target`].
//!
//! A live stream is read on its own thread into a bounded channel, so the
//! loop can keep the tick rate, notice SIGINT/SIGTERM and swap a reloaded
//! profile without waiting on a blocking read.

use std::io::{self, BufRead};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::time::Duration;

use super::Status;
use super::summary::Summary;
use super::watch::Watch;
use crate::host::Clock;
use crate::input::{FrameError, LineError, LineReader};
use crate::replay::ahead;

mod lines;
mod many;
mod pace;
mod port;
mod reader;
mod sinks;

use lines::{Flow, Target};
pub(super) use many::Many;
pub(super) use pace::Pace;
pub(super) use port::Port;
pub(super) use reader::{Msg, spawn_reader};
pub(super) use sinks::{Sinks, write_tick};

/// Longest wait for input before the loop looks at the stop flag again.
const POLL: Duration = Duration::from_millis(50);

use crate::replay::{Session, Ticked};
#[cfg(feature = "serve")]
use crate::serve::Publisher;

/// How ticks are made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Mode {
    /// One frame, one tick.
    PerFrame,
    /// Sampled and held, ticking at this rate (Hz).
    Ticks(f64),
}

/// Where time comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum TimeSource {
    /// The frames' `t`.
    Frames,
    /// A monotonic clock, from the start of the run.
    Wall,
}

/// The input of a run.
pub(super) enum Input {
    /// A regular file, read on this thread or decoded ahead on another
    /// ([`super::ahead`]); a FIFO or a device is [`Input::Live`].
    File(LineReader<Box<dyn BufRead + Send>>),
    /// A live stream, read by [`spawn_reader`].
    Live(Receiver<Msg>),
    /// Values polled from a port, sampled and held on the wall clock.
    #[cfg_attr(not(feature = "ros2"), allow(dead_code))] // only `ros` has one
    Port(Box<dyn Port>),
}

/// Where each tick goes: the outputs, the summary, the dashboard.
pub(super) struct Outputs {
    /// Actions and trace.
    pub sinks: Sinks,
    /// What is counted.
    pub summary: Summary,
    /// The dashboard, under `--serve`.
    #[cfg(feature = "serve")]
    pub live: Option<Publisher>,
    /// Pacing by the frames' `t`, under `--realtime`.
    pub pace: Option<Pace>,
}

impl Outputs {
    /// One tick: wait for its time (under `--realtime`), count it, show it,
    /// write it.
    fn tick(&mut self, done: Ticked<'_>) -> io::Result<()> {
        if let Some(pace) = self.pace.as_mut() {
            #[cfg(feature = "serve")]
            let live = &mut self.live;
            pace.wait(done.tick.t, done.resync, || {
                #[cfg(feature = "serve")]
                if let Some(l) = live.as_mut() {
                    l.flush_if_due(std::time::Instant::now());
                }
            })?;
        }
        // A signal drops the tick before it is counted, so the summary and
        // the trace agree on what ran (and a long stretch of ticks, a gap at
        // a high rate, stops there).
        if self.sinks.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
            return Err(io::Error::from(io::ErrorKind::Interrupted));
        }
        self.summary.add(done.model, done.tick);
        let written = write_tick(&mut self.sinks, &done);
        #[cfg(feature = "serve")]
        if let Some(l) = self.live.as_mut() {
            // The dashboard shows the action exactly as it was sent.
            l.observe_written(done, &self.sinks.action_xml);
        }
        written
    }

    /// Send out a dashboard update still waiting.
    fn flush_live(&mut self) {
        #[cfg(feature = "serve")]
        if let Some(l) = self.live.as_mut() {
            l.flush();
        }
    }
}

/// Everything the loop works on.
pub(super) struct Driver<'a> {
    /// The agent.
    pub session: Session,
    /// Where ticks go.
    pub out: Outputs,
    /// Stop at the first bad frame.
    pub strict: bool,
    /// The profile watcher, under `--watch`.
    pub watch: Option<&'a Watch>,
    /// How ticks are made.
    pub mode: Mode,
    /// Where time comes from.
    pub time: TimeSource,
    /// Set by SIGINT/SIGTERM.
    pub stop: Arc<AtomicBool>,
    /// End after this many seconds of a port's run (`ros --duration`).
    pub duration: Option<f64>,
    /// What the lines come from, as a message names it (`frames.jsonl`,
    /// `<stdin>`): `frames.jsonl:2:30: field …`.
    pub source: String,
    /// Where "now" comes from: the wall clock, or a test's (a live
    /// stream's lines are stamped by the same clock).
    pub clock: Arc<dyn Clock>,
}

impl Driver<'_> {
    /// Run until the input ends or something stops the run.
    pub(super) fn run(&mut self, input: Input) -> Status {
        let clock = Arc::clone(&self.clock);
        let start = clock.now();
        if let (Mode::Ticks(_), TimeSource::Wall) = (self.mode, self.time) {
            // A live robot ticks from the start, perceiving or not.
            self.session.start_ticks(0.0);
        }
        match input {
            Input::File(lines) if self.decodes_ahead() => {
                let channels = self.session.model().channels().len();
                self.ahead(ahead::spawn(lines, self.session.decoder(), channels), channels)
            }
            Input::File(lines) => lines::file(self, lines, &*clock, start),
            Input::Live(rx) => lines::live(self, &rx, &*clock, start),
            Input::Port(port) => self.ported(port, start),
        }
    }

    /// Swap in the profiles the watcher rebuilt, if the port (when there is
    /// one) follows them; tell the dashboard either way. `line`: the line
    /// the swap comes before, for the message.
    fn reload(&mut self, mut port: Option<&mut dyn Port>, line: Option<u64>) {
        for reloaded in self.watch.map(Watch::reloads).unwrap_or_default() {
            #[cfg_attr(not(feature = "serve"), allow(unused_mut))]
            let mut diagnostics = reloaded.diagnostics;
            let model = reloaded.model.filter(|m| match port.as_deref_mut() {
                Some(p) => p.reload(m).map_err(|why| diagnostics.push_str(&why)).is_ok(),
                None => true,
            });
            if let Some(model) = &model {
                self.session.swap_model(Arc::clone(model));
                self.out.summary.rebind(self.session.model());
                self.out.summary.reloads += 1;
                match line {
                    Some(n) => eprintln!("profile reloaded (before line {n})"),
                    None => eprintln!("profile reloaded"),
                }
            }
            #[cfg(feature = "serve")]
            if let Some(l) = self.out.live.as_mut() {
                l.reloaded(model.as_ref(), diagnostics);
            }
            #[cfg(not(feature = "serve"))]
            let _ = (model, diagnostics);
        }
    }

    /// Whether to decode a regular file on a second core (a FIFO, which may
    /// pause and would hold lines for a whole batch, is a live stream):
    /// one frame one tick, by the frames' time, on a machine with a core to
    /// spare. A watched profile decodes on this thread, since a reload
    /// changes the decoder between two lines.
    fn decodes_ahead(&self) -> bool {
        self.mode == Mode::PerFrame
            && self.time == TimeSource::Frames
            && self.watch.is_none()
            && std::thread::available_parallelism().is_ok_and(|n| n.get() > 1)
    }

    /// The loop over lines decoded ahead: each is admitted, ticked and
    /// written as [`Driver::line`] would.
    fn ahead(&mut self, ahead: ahead::Ahead, channels: usize) -> Status {
        for msg in ahead.batches.iter() {
            let batch = match msg {
                ahead::Msg::Batch(batch) => batch,
                // As the line-by-line loop, a signal wins over the end.
                ahead::Msg::End(_) if self.stop.load(Ordering::Relaxed) => {
                    return self.end(Status::Ok, "stopped by a signal");
                }
                ahead::Msg::End(None) => return self.finish(),
                ahead::Msg::End(Some(e)) => {
                    eprintln!("error: reading frames: {e}");
                    return Status::Usage;
                }
            };
            for (number, decoded) in &batch.lines {
                if self.stop.load(Ordering::Relaxed) {
                    return self.end(Status::Ok, "stopped by a signal");
                }
                let flow = match decoded {
                    ahead::Decoded::Blank => Flow::Go,
                    ahead::Decoded::BadLine(e) => self.bad(*number, None, &e.to_string(), false),
                    ahead::Decoded::BadFrame(e) => self.bad(*number, e.column, &e.to_string(), e.quiet),
                    ahead::Decoded::Frame { stamp, slots } => {
                        let fed = self
                            .session
                            .feed_decoded(*stamp, batch.frame(*slots, channels))
                            .map(|_| true);
                        self.fed(*number, fed)
                    }
                };
                if let Flow::Done(s) = flow {
                    return s;
                }
            }
            // The decoder may have ended: then the batch is dropped.
            let _ = ahead.recycle.try_send(batch);
        }
        self.finish()
    }

    /// After a frame was fed (`Ok(false)`: a blank line): write its tick,
    /// or report why it was refused.
    fn fed(&mut self, number: u64, fed: Result<bool, FrameError>) -> Flow {
        match fed {
            Ok(true) => {
                if self.session.last_ticked().resync {
                    eprintln!(
                        "{}:{number}: the clock was resynchronised on this frame's `t`",
                        self.source
                    );
                }
                let r = self.out.tick(self.session.last_ticked());
                self.written(r)
            }
            Ok(false) => Flow::Go,
            Err(e) => self.bad(number, e.column, &e.to_string(), e.quiet),
        }
    }

    /// A bad line: reported (unless it was reported as part of a run
    /// already), skipped, or the end under `--strict`.
    fn bad(&mut self, number: u64, column: Option<usize>, message: &str, quiet: bool) -> Flow {
        self.out.summary.skipped += 1;
        if !quiet {
            match column {
                Some(c) => eprintln!("{}:{number}:{c}: {message}", self.source),
                None => eprintln!("{}:{number}: {message}", self.source),
            }
        }
        if self.strict {
            self.out.summary.stopped = true;
            return Flow::Done(Status::Failure);
        }
        Flow::Go
    }
}

impl Target for Driver<'_> {
    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn wait(&self, now: f64) -> Duration {
        #[cfg_attr(not(feature = "serve"), allow(unused_mut))]
        let mut wait = match (self.mode, self.time, self.session.next_tick()) {
            (Mode::Ticks(_), TimeSource::Wall, Some(next)) => {
                Duration::from_secs_f64((next - now).clamp(0.0, POLL.as_secs_f64()))
            }
            _ => POLL,
        };
        // A dashboard update held back by the rate limit leaves when it is
        // due, not at the next frame.
        #[cfg(feature = "serve")]
        if let Some(due) = self.out.live.as_ref().and_then(Publisher::due) {
            wait = wait.min(due.saturating_duration_since(self.clock.now()));
        }
        wait
    }

    /// Ticks due on the wall clock.
    fn idle(&mut self, now: f64) -> Flow {
        if let (Mode::Ticks(_), TimeSource::Wall) = (self.mode, self.time) {
            let Self { session, out, .. } = self;
            let r = session.advance_to(now, |done| out.tick(done));
            if let Flow::Done(s) = self.written(r) {
                return Flow::Done(s);
            }
        }
        #[cfg(feature = "serve")]
        if let Some(l) = self.out.live.as_mut() {
            l.flush_if_due(self.clock.now());
        }
        Flow::Go
    }

    /// One line of input.
    fn line(&mut self, number: u64, line: Result<&str, LineError>, arrival: f64) -> Flow {
        // A frame boundary: the only place a reloaded profile is swapped in.
        if self.watch.is_some() {
            self.reload(None, Some(number));
        }
        let text = match line {
            Ok(t) => t,
            Err(e) => return self.bad(number, None, &e.to_string(), false),
        };
        let now = (self.time == TimeSource::Wall).then_some(arrival);
        match self.mode {
            Mode::PerFrame => {
                let fed = match now {
                    Some(t) => self.session.feed_at(text, t),
                    None => self.session.feed(text),
                }
                .map(|tick| tick.is_some());
                self.fed(number, fed)
            }
            Mode::Ticks(_) => {
                let Self { session, out, .. } = self;
                let r = session.update(text, now, |done| {
                    if done.resync {
                        eprintln!(
                            "{}:{number}: the clock was resynchronised on this update's `t`",
                            self.source
                        );
                    }
                    out.tick(done)
                });
                match r {
                    Ok(Ok(_)) => Flow::Go,
                    Ok(Err(e)) => self.bad(number, e.column, &e.to_string(), e.quiet),
                    Err(e) => self.written(Err(e)),
                }
            }
        }
    }

    /// The input ended: the last held updates get their tick.
    fn finish(&mut self) -> Status {
        if let Mode::Ticks(_) = self.mode {
            let Self { session, out, .. } = self;
            let r = session.finish(|done| out.tick(done));
            if let Flow::Done(s) = self.written(r) {
                return s;
            }
        }
        self.out.flush_live();
        Status::Ok
    }

    /// Stop early, saying why.
    fn end(&mut self, status: Status, why: &str) -> Status {
        self.out.flush_live();
        eprintln!("{why}: ending the run");
        status
    }
}

#[cfg(test)]
mod tests;
