//! The replay loop of `appraise run`: lines in (from a file, or from a
//! reader thread for a live stream), ticks out, in either time model (one
//! frame one tick, or sampled and held at `--tick-rate`), until the input
//! ends, a signal asks to stop, or stdout closes.
//!
//! A live stream is read on its own thread into a bounded channel, so the
//! loop can keep the tick rate, notice SIGINT/SIGTERM and swap a reloaded
//! profile without waiting on a blocking read.

use std::io::{self, BufRead};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::time::{Duration, Instant};

use super::Status;
use super::run::{Sinks, write_tick};
use super::summary::Summary;
use super::watch::Watch;
use crate::input::{LineError, LineReader};
use crate::replay::Session;

/// How ticks are made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// One frame, one tick.
    PerFrame,
    /// Sampled and held, ticking at this rate (Hz).
    Ticks(f64),
}

/// Where time comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeSource {
    /// The frames' `t`.
    Frames,
    /// A monotonic clock, from the start of the run.
    Wall,
}

/// One thing the reader thread saw.
pub enum Msg {
    /// A line, with its number and when it arrived.
    Line(u64, Result<String, LineError>, Instant),
    /// The end of the stream, or why reading stopped.
    End(Option<io::Error>),
}

/// Lines waiting between the reader thread and the loop: enough to ride
/// out a burst, bounded so a fast producer cannot grow memory.
const QUEUE: usize = 4096;

/// Longest wait for input before the loop looks at the stop flag again.
const POLL: Duration = Duration::from_millis(50);

/// Read a live stream on a thread of its own.
pub fn spawn_reader(input: Box<dyn BufRead + Send>) -> Receiver<Msg> {
    let (tx, rx): (SyncSender<Msg>, Receiver<Msg>) = sync_channel(QUEUE);
    std::thread::spawn(move || {
        let mut lines = LineReader::new(input);
        loop {
            match lines.next_line() {
                Ok(Some((n, line))) => {
                    let line = line.map(str::to_string);
                    if tx.send(Msg::Line(n, line, Instant::now())).is_err() {
                        return;
                    }
                }
                Ok(None) => {
                    let _ = tx.send(Msg::End(None));
                    return;
                }
                Err(e) => {
                    let _ = tx.send(Msg::End(Some(e)));
                    return;
                }
            }
        }
    });
    rx
}

/// The input of a run.
pub enum Input {
    /// A file, read on this thread.
    File(LineReader<Box<dyn BufRead>>),
    /// A live stream, read by [`spawn_reader`].
    Live(Receiver<Msg>),
}

/// Everything the loop works on.
pub struct Driver<'a> {
    /// The agent.
    pub session: Session,
    /// Where output goes.
    pub sinks: Sinks,
    /// What is counted.
    pub summary: Summary,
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
}

/// What the loop does next.
enum Flow {
    Go,
    Done(Status),
}

impl Driver<'_> {
    /// Run until the input ends or something stops the run.
    pub fn run(&mut self, input: Input) -> Status {
        let start = Instant::now();
        if let (Mode::Ticks(_), TimeSource::Wall) = (self.mode, self.time) {
            // A live robot ticks from the start, perceiving or not.
            self.session.start_ticks(0.0);
        }
        match input {
            Input::File(mut lines) => loop {
                if self.stop.load(Ordering::Relaxed) {
                    return self.end(Status::Ok, "stopped by a signal");
                }
                let (number, line) = match lines.next_line() {
                    Ok(Some(l)) => l,
                    Ok(None) => return self.finish(),
                    Err(e) => {
                        eprintln!("error: reading frames: {e}");
                        return Status::Usage;
                    }
                };
                let now = start.elapsed().as_secs_f64();
                if let Flow::Done(s) = self.line(number, line, now) {
                    return s;
                }
            },
            Input::Live(rx) => loop {
                if self.stop.load(Ordering::Relaxed) {
                    return self.end(Status::Ok, "stopped by a signal");
                }
                // Lines that came while the loop was busy go first, each
                // after the ticks due before it arrived.
                while let Ok(msg) = rx.try_recv() {
                    if let Some(s) = self.message(msg, start) {
                        return s;
                    }
                }
                let now = start.elapsed().as_secs_f64();
                if let Flow::Done(s) = self.idle(now) {
                    return s;
                }
                let wait = match (self.mode, self.time, self.session.next_tick()) {
                    (Mode::Ticks(_), TimeSource::Wall, Some(next)) => {
                        Duration::from_secs_f64((next - now).clamp(0.0, POLL.as_secs_f64()))
                    }
                    _ => POLL,
                };
                match rx.recv_timeout(wait) {
                    Ok(msg) => {
                        if let Some(s) = self.message(msg, start) {
                            return s;
                        }
                    }
                    Err(RecvTimeoutError::Disconnected) => return self.finish(),
                    Err(RecvTimeoutError::Timeout) => {}
                }
            },
        }
    }

    /// One message of the reader thread; `Some` ends the run.
    fn message(&mut self, msg: Msg, start: Instant) -> Option<Status> {
        match msg {
            Msg::Line(number, line, at) => {
                let arrival = at.duration_since(start).as_secs_f64();
                if let Flow::Done(s) = self.idle(arrival) {
                    return Some(s);
                }
                let line = line.as_deref().map_err(Clone::clone);
                match self.line(number, line, arrival) {
                    Flow::Done(s) => Some(s),
                    Flow::Go => None,
                }
            }
            Msg::End(None) => Some(self.finish()),
            Msg::End(Some(e)) => {
                eprintln!("error: reading frames: {e}");
                Some(Status::Usage)
            }
        }
    }

    /// Ticks due on the wall clock.
    fn idle(&mut self, now: f64) -> Flow {
        if let (Mode::Ticks(_), TimeSource::Wall) = (self.mode, self.time) {
            let Self {
                session,
                sinks,
                summary,
                ..
            } = self;
            let r = session.advance_to(now, |model, tick, resync| {
                summary.add(model, tick);
                write_tick(sinks, model, tick, resync)
            });
            return self.written(r);
        }
        Flow::Go
    }

    /// One line of input.
    fn line(&mut self, number: u64, line: Result<&str, LineError>, arrival: f64) -> Flow {
        // A frame boundary: the only place a reloaded profile is swapped in.
        if let Some(model) = self.watch.and_then(Watch::latest) {
            self.session.swap_model(model);
            self.summary.rebind(self.session.model());
            self.summary.reloads += 1;
            eprintln!("profile reloaded (before line {number})");
        }
        let text = match line {
            Ok(t) => t,
            Err(e) => return self.bad(number, &e.to_string(), false),
        };
        let now = (self.time == TimeSource::Wall).then_some(arrival);
        match self.mode {
            Mode::PerFrame => {
                let fed = match now {
                    Some(t) => self.session.feed_at(text, t),
                    None => self.session.feed(text),
                };
                match fed {
                    Ok(Some(_)) => {
                        let resync = self.session.take_resynced();
                        let (model, tick) = (self.session.model(), self.session.last());
                        self.summary.add(model, tick);
                        if resync {
                            eprintln!("line {number}: the clock was resynchronised on this frame's `t`");
                        }
                        let r = write_tick(&mut self.sinks, model, tick, resync);
                        self.written(r)
                    }
                    Ok(None) => Flow::Go,
                    Err(e) => self.bad(number, &e.to_string(), e.quiet),
                }
            }
            Mode::Ticks(_) => {
                let Self {
                    session,
                    sinks,
                    summary,
                    ..
                } = self;
                let r = session.update(text, now, |model, tick, resync| {
                    summary.add(model, tick);
                    if resync {
                        eprintln!("line {number}: the clock was resynchronised on this update's `t`");
                    }
                    write_tick(sinks, model, tick, resync)
                });
                match r {
                    Ok(Ok(_)) => Flow::Go,
                    Ok(Err(e)) => self.bad(number, &e.to_string(), e.quiet),
                    Err(e) => self.written(Err(e)),
                }
            }
        }
    }

    /// A bad line: reported (unless it was reported as part of a run
    /// already), skipped, or the end under `--strict`.
    fn bad(&mut self, number: u64, message: &str, quiet: bool) -> Flow {
        self.summary.skipped += 1;
        if !quiet {
            eprintln!("line {number}: {message}");
        }
        if self.strict {
            self.summary.stopped = true;
            return Flow::Done(Status::Failure);
        }
        Flow::Go
    }

    /// The outcome of writing output.
    fn written(&mut self, r: io::Result<()>) -> Flow {
        match r {
            Ok(()) => Flow::Go,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => Flow::Done(self.end(Status::Ok, "stopped by a signal")),
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Flow::Done(self.end(Status::Ok, "stdout was closed")),
            Err(e) => {
                eprintln!("error: writing output: {e}");
                Flow::Done(Status::Usage)
            }
        }
    }

    /// The input ended: the last held updates get their tick.
    fn finish(&mut self) -> Status {
        if let Mode::Ticks(_) = self.mode {
            let Self {
                session,
                sinks,
                summary,
                ..
            } = self;
            let r = session.finish(|model, tick, resync| {
                summary.add(model, tick);
                write_tick(sinks, model, tick, resync)
            });
            if let Flow::Done(s) = self.written(r) {
                return s;
            }
        }
        Status::Ok
    }

    /// Stop early, saying why.
    fn end(&mut self, status: Status, why: &str) -> Status {
        eprintln!("{why}: ending the run");
        status
    }
}
