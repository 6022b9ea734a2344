//! Many agents in one stream (`run --agents`) under the one loop of
//! [`super::lines`]: lines are held and ticked together as a [`Crowd`]
//! batch (over its worker threads), a full batch from a file, or whatever
//! a live stream had waiting, at once.

use std::io::{self, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use super::lines::{Flow, Target};
use super::{Input, POLL};
use crate::cli::Status;
use crate::cli::watch::Watch;
use crate::crowd::Crowd;
use crate::host::Clock;
use crate::input::LineError;

/// Lines ticked together: enough to keep every thread busy, few enough
/// that output leaves often.
const BATCH: usize = 4096;

/// The crowd, its outputs and what the loop keeps for it.
pub(crate) struct Many<'a> {
    /// The agents.
    pub crowd: Crowd,
    /// Their actions (a sink when the trace is on stdout).
    pub actions: Box<dyn Write>,
    /// Their trace (a sink without `--trace`).
    pub trace: Box<dyn Write>,
    /// A live stream: each batch is flushed as soon as it is written.
    pub live: bool,
    /// Set by SIGINT/SIGTERM.
    pub stop: Arc<AtomicBool>,
    /// What the lines come from, as a message names it.
    pub source: String,
    /// Lines not used, so far.
    pub bad_lines: u64,
    /// The profile watcher, under `--watch`.
    pub watch: Option<&'a Watch>,
    /// Lines that named no agent (only the first is reported).
    pub unnamed: u64,
    /// Lines held for the next batch.
    pending: Vec<(u64, String)>,
}

impl Many<'_> {
    /// A crowd fed from `source`, nothing held yet.
    pub(crate) fn new(crowd: Crowd, actions: Box<dyn Write>, trace: Box<dyn Write>, source: String) -> Self {
        Many {
            crowd,
            actions,
            trace,
            live: false,
            stop: Arc::new(AtomicBool::new(false)),
            source,
            bad_lines: 0,
            watch: None,
            unnamed: 0,
            pending: Vec::with_capacity(BATCH),
        }
    }

    /// Run until the input ends or something stops the run; the outputs
    /// are flushed.
    pub(crate) fn run(&mut self, input: Input) -> Status {
        // Many agents take time from their frames alone: the clock only
        // stamps a live stream's lines.
        let clock = crate::host::Wall;
        let start = clock.now();
        let status = match input {
            Input::File(lines) => super::lines::file(self, lines, &clock, start),
            Input::Live(rx) => super::lines::live(self, &rx, &clock, start),
            Input::Port(_) => {
                eprintln!("error: many agents read JSON Lines, not a port");
                Status::Usage
            }
        };
        for w in [&mut self.actions, &mut self.trace] {
            if let Err(e) = w.flush() {
                // A write error the loop reported already is not said twice.
                if e.kind() != io::ErrorKind::BrokenPipe && status != Status::Usage {
                    eprintln!("error: writing output: {e}");
                    return Status::Usage;
                }
            }
        }
        status
    }

    /// Swap in the profiles the watcher rebuilt, before line `number`: the
    /// lines held run on the profile they came under.
    fn reload(&mut self, number: u64) -> Flow {
        let Some(watch) = self.watch else {
            return Flow::Go;
        };
        for reloaded in watch.reloads() {
            let Some(model) = reloaded.model else {
                continue;
            };
            if let Flow::Done(s) = self.tick_held() {
                return Flow::Done(s);
            }
            self.crowd.swap_model(&model);
            eprintln!("profile reloaded (before line {number})");
        }
        Flow::Go
    }

    /// Tick the lines held, write their outputs in the lines' order and
    /// report those not used.
    fn tick_held(&mut self) -> Flow {
        if self.pending.is_empty() {
            return Flow::Go;
        }
        let fed = self.crowd.feed(&self.pending, &mut self.actions, &mut self.trace);
        self.pending.clear();
        let bad = match fed {
            Ok(bad) => bad,
            Err(e) => return self.written(Err(e)),
        };
        // A live batch leaves before its bad lines are reported, so a
        // terminal shows each report after the output of the lines before.
        let flushed = if self.live {
            self.actions.flush().and_then(|()| self.trace.flush())
        } else {
            Ok(())
        };
        for b in &bad {
            self.bad_lines += 1;
            // A one-agent recording names no agent on any line: said once.
            if crate::input::route::names_no_agent(&b.error) {
                self.unnamed += 1;
                if self.unnamed > 1 {
                    continue;
                }
                report(&self.source, b.line, b.error.column, None, &b.error.to_string());
                eprintln!(
                    "hint: a recording of one agent names none; replay it without --agents (`appraise run FILE`); \
                     lines without an agent are not reported again"
                );
                continue;
            }
            report(
                &self.source,
                b.line,
                b.error.column,
                b.agent.as_deref(),
                &b.error.to_string(),
            );
        }
        if self.crowd.stops_at_the_first_bad_line() && !bad.is_empty() {
            return Flow::Done(Status::Failure);
        }
        self.written(flushed)
    }
}

impl Target for Many<'_> {
    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn line(&mut self, number: u64, line: Result<&str, LineError>, _arrival: f64) -> Flow {
        if let Flow::Done(s) = self.reload(number) {
            return Flow::Done(s);
        }
        match line {
            Ok(text) => {
                self.pending.push((number, text.to_string()));
                if self.pending.len() >= BATCH {
                    return self.tick_held();
                }
                Flow::Go
            }
            Err(e) => {
                // The lines before it run first, so that reports come in
                // the lines' order and `--strict` stops at the first bad
                // line (a batch's bounds change nothing in the output).
                if let Flow::Done(s) = self.tick_held() {
                    return Flow::Done(s);
                }
                self.bad_lines += 1;
                report(&self.source, number, None, None, &e.to_string());
                if self.crowd.stops_at_the_first_bad_line() {
                    Flow::Done(Status::Failure)
                } else {
                    Flow::Go
                }
            }
        }
    }

    fn caught_up(&mut self) -> Flow {
        self.tick_held()
    }

    fn idle(&mut self, _now: f64) -> Flow {
        Flow::Go
    }

    fn wait(&self, _now: f64) -> Duration {
        POLL
    }

    fn finish(&mut self) -> Status {
        match self.tick_held() {
            Flow::Go => Status::Ok,
            Flow::Done(s) => s,
        }
    }

    fn end(&mut self, status: Status, why: &str) -> Status {
        // Lines held and not ticked are dropped, as a signal drops a tick
        // before it is counted.
        self.pending.clear();
        eprintln!("{why}: ending the run");
        status
    }
}

/// A bad line, as `FILE:LINE:COLUMN:` and its agent when it named one.
fn report(source: &str, line: u64, column: Option<usize>, agent: Option<&str>, error: &str) {
    // A too-long line's message says "skipped" already.
    let error = error.strip_suffix("; skipped").unwrap_or(error);
    let at = match column {
        Some(c) => format!("{source}:{line}:{c}"),
        None => format!("{source}:{line}"),
    };
    match agent {
        Some(a) => eprintln!("{at} (agent `{a}`): {error}; skipped"),
        None => eprintln!("{at}: {error}; skipped"),
    }
}
