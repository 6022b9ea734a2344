//! `run --agents`: many agents in one stream of frames, each line naming
//! its agent (see `crate::crowd`), driven by the one line loop
//! (`drive::Many`): the same input, signals and ends as `run`.

use std::io::{self, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::Status;
use super::drive::{Input, Many};
use super::rescue::{BUFFER, Saved};
use super::watch::Watch;
use crate::crowd::{Crowd, Options};
use crate::model::Model;
use crate::report::json::{self as report, CrowdSummary};

/// What `run --agents` was asked.
pub(super) struct Request {
    /// The frames, opened as `run` opens them.
    pub input: Input,
    /// Whether they are a live stream (each batch then flushed at once).
    pub live: bool,
    /// What the messages name the input by.
    pub source: String,
    /// The trace's file (`-`: stdout, instead of the actions).
    pub trace: Option<PathBuf>,
    /// Stop at the first bad line.
    pub strict: bool,
    /// No summary.
    pub quiet: bool,
    /// The summary as one JSON object (`--summary json`).
    pub summary_json: bool,
    /// How the agents run.
    pub options: Options,
    /// Set by SIGINT/SIGTERM.
    pub stop: Arc<AtomicBool>,
    /// The profile watcher, under `--watch`.
    pub watch: Option<Watch>,
}

/// Run many agents.
pub(super) fn run(req: Request, model: &Arc<Model>) -> Status {
    let to_stdout = req.trace.as_deref().is_some_and(|p| p.as_os_str() == "-");
    let trace: Box<dyn Write> = match req.trace.as_deref() {
        None => Box::new(io::sink()),
        Some(_) if to_stdout => Box::new(Saved::stdout(BUFFER)),
        Some(p) => match Saved::create(p) {
            Ok(w) => Box::new(w),
            Err(s) => return s,
        },
    };
    let actions: Box<dyn Write> = if to_stdout {
        Box::new(io::sink())
    } else {
        Box::new(Saved::stdout(BUFFER))
    };
    let mut options = req.options;
    options.actions = !to_stdout;
    let crowd = Crowd::new(model, options);
    let crowd = if req.strict {
        crowd.stopping_at_the_first_bad_line()
    } else {
        crowd
    };
    let mut many = Many::new(crowd, actions, trace, req.source);
    // A watched profile flushes each batch, as `run --watch` does each tick.
    many.live = req.live || req.watch.is_some();
    let watch = req.watch;
    many.watch = watch.as_ref();
    many.stop = req.stop;
    let status = many.run(req.input);
    let (crowd, bad_lines) = (&many.crowd, many.bad_lines);
    if many.unnamed > 1 {
        eprintln!("{} more lines named no agent (not shown)", many.unnamed - 1);
    }
    if !req.quiet {
        let s = crowd.stats();
        let summary = CrowdSummary {
            agents: s.agents,
            ended: s.ended,
            // Equal to the agents alive, and under `--strict` counts only
            // the lines before the stop.
            running: s.agents.saturating_sub(s.ended),
            ticks: s.ticks,
            actions: s.actions,
            bad_lines,
        };
        if req.summary_json {
            eprintln!("{}", report::crowd_summary(&summary));
        } else {
            let plural = |n: u64| if n == 1 { "" } else { "s" };
            eprintln!(
                "{} agent{} ({} ended, {} still running), {} tick{}, {} action{}, {} bad line{}",
                summary.agents,
                plural(summary.agents),
                summary.ended,
                summary.running,
                summary.ticks,
                plural(summary.ticks),
                summary.actions,
                plural(summary.actions),
                summary.bad_lines,
                plural(summary.bad_lines)
            );
        }
    }
    status
}
