//! The loop over lines, whatever they feed: one agent's session (`run`,
//! [`super::Driver`]) or many agents in one stream (`run --agents`,
//! [`super::Many`]). A regular file is read on this thread; a live stream
//! comes from the reader thread, each line handled as it arrives, after
//! the ticks due before it. Either way the loop stops at the end of the
//! input, on a signal, when stdout closes or at a bad line under
//! `--strict`, and says so the same way.

use std::io::{self, BufRead};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use super::reader::Msg;
use crate::cli::Status;
use crate::host::Clock;
use crate::input::{LineError, LineReader};

/// What the loop does next.
pub(super) enum Flow {
    /// Go on.
    Go,
    /// The run ends with this status.
    Done(Status),
}

/// What lines feed: the steps of the loop that differ between one agent
/// and many.
pub(super) trait Target {
    /// Whether SIGINT/SIGTERM asked to stop.
    fn stopped(&self) -> bool;

    /// One line, `arrival` seconds after the start of the run.
    fn line(&mut self, number: u64, line: Result<&str, LineError>, arrival: f64) -> Flow;

    /// Every line waiting on a live stream has been handed over: whatever
    /// is held for a batch is ticked and written now.
    fn caught_up(&mut self) -> Flow {
        Flow::Go
    }

    /// Ticks due on the wall clock by `now` (seconds since the start).
    fn idle(&mut self, now: f64) -> Flow;

    /// The longest a live loop may wait for its next line at `now`.
    fn wait(&self, now: f64) -> Duration;

    /// The input ended: what is held gets its ticks.
    fn finish(&mut self) -> Status;

    /// Stop early, saying why.
    fn end(&mut self, status: Status, why: &str) -> Status;

    /// The outcome of writing output: a signal (`Interrupted`) or a closed
    /// stdout ends the run cleanly, any other error with status 2.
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
}

/// A regular file, line by line on this thread; `start`: the start of the
/// run by `clock`.
pub(super) fn file<T: Target>(
    target: &mut T,
    mut lines: LineReader<Box<dyn BufRead + Send>>,
    clock: &dyn Clock,
    start: Instant,
) -> Status {
    loop {
        if target.stopped() {
            return target.end(Status::Ok, "stopped by a signal");
        }
        let (number, line) = match lines.next_line() {
            Ok(Some(l)) => l,
            Ok(None) => return target.finish(),
            Err(e) => return unreadable(target, &e),
        };
        let now = since(clock, start);
        if let Flow::Done(s) = target.line(number, line, now) {
            return s;
        }
    }
}

/// A live stream: the messages of [`super::spawn_reader`], stamped by
/// `clock`; `start`: the start of the run by that clock.
pub(super) fn live<T: Target>(target: &mut T, rx: &Receiver<Msg>, clock: &dyn Clock, start: Instant) -> Status {
    loop {
        if target.stopped() {
            return target.end(Status::Ok, "stopped by a signal");
        }
        // Lines that came while the loop was busy go first, each after the
        // ticks due before it arrived.
        // A producer faster than the ticks keeps the queue full: the stop
        // flag is looked at before each line, not only once it is empty.
        while let Ok(msg) = rx.try_recv() {
            if let Some(s) = message(target, msg, start) {
                return s;
            }
            if target.stopped() {
                return target.end(Status::Ok, "stopped by a signal");
            }
        }
        if let Flow::Done(s) = target.caught_up() {
            return s;
        }
        let now = since(clock, start);
        if let Flow::Done(s) = target.idle(now) {
            return s;
        }
        match rx.recv_timeout(target.wait(now)) {
            Ok(msg) => {
                if let Some(s) = message(target, msg, start) {
                    return s;
                }
            }
            Err(RecvTimeoutError::Disconnected) => return target.finish(),
            Err(RecvTimeoutError::Timeout) => {}
        }
    }
}

/// One message of the reader thread; `Some` ends the run.
fn message<T: Target>(target: &mut T, msg: Msg, start: Instant) -> Option<Status> {
    match msg {
        Msg::Line(number, line, at) => {
            let arrival = at.saturating_duration_since(start).as_secs_f64();
            if let Flow::Done(s) = target.idle(arrival) {
                return Some(s);
            }
            let line = line.as_deref().map_err(Clone::clone);
            match target.line(number, line, arrival) {
                Flow::Done(s) => Some(s),
                Flow::Go => None,
            }
        }
        Msg::End(None) => Some(target.finish()),
        Msg::End(Some(e)) => Some(unreadable(target, &e)),
    }
}

/// The input could not be read on: the lines held before go out first.
fn unreadable<T: Target>(target: &mut T, e: &io::Error) -> Status {
    if let Flow::Done(s) = target.caught_up() {
        return s;
    }
    eprintln!("error: reading frames: {e}");
    Status::Usage
}

/// Seconds from `start` to now, by `clock`.
pub(super) fn since(clock: &dyn Clock, start: Instant) -> f64 {
    clock.now().saturating_duration_since(start).as_secs_f64()
}
