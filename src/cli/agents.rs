//! `run --agents`: many agents in one stream of frames, each line naming
//! its agent (see `crate::crowd`).

use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Arc;

use super::Status;
use crate::crowd::{Crowd, Options};
use crate::input::LineReader;
use crate::model::Model;
use crate::output::report::{self, CrowdSummary};

/// Lines ticked together: enough to keep every thread busy, few enough
/// that output leaves often.
const BATCH: usize = 4096;

/// What `run --agents` was asked.
pub struct Request {
    /// The frames (`None` or `-`: stdin).
    pub input: Option<PathBuf>,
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
}

/// Run many agents.
pub fn run(req: Request, model: &Arc<Model>) -> Status {
    // What the messages name the input by.
    let source = match req.input.as_deref() {
        Some(p) if p.as_os_str() != "-" => p.display().to_string(),
        _ => "<stdin>".to_string(),
    };
    let live_stdin = || io::stdin().is_terminal() || !std::fs::metadata("/dev/stdin").is_ok_and(|m| m.is_file());
    let (reader, live): (Box<dyn BufRead>, bool) = match req.input.as_deref() {
        Some(p) if p.as_os_str() != "-" => match File::open(p) {
            Ok(f) => (Box::new(BufReader::with_capacity(1 << 16, f)), false),
            Err(e) => {
                eprintln!("error: cannot open `{}`: {e}", p.display());
                return Status::Usage;
            }
        },
        _ => (Box::new(io::stdin().lock()), live_stdin()),
    };
    let to_stdout = req.trace.as_deref().is_some_and(|p| p.as_os_str() == "-");
    let mut trace: Box<dyn Write> = match req.trace.as_deref() {
        None => Box::new(io::sink()),
        Some(_) if to_stdout => Box::new(BufWriter::with_capacity(1 << 16, io::stdout().lock())),
        Some(p) => match File::create(p) {
            Ok(f) => Box::new(BufWriter::with_capacity(1 << 16, f)),
            Err(e) => {
                eprintln!("error: cannot create `{}`: {e}", p.display());
                return Status::Usage;
            }
        },
    };
    let mut actions: Box<dyn Write> = if to_stdout {
        Box::new(io::sink())
    } else {
        Box::new(BufWriter::with_capacity(1 << 16, io::stdout().lock()))
    };
    let mut options = req.options;
    options.actions = !to_stdout;
    let mut crowd = Crowd::new(model, options);
    let mut lines = LineReader::new(reader);
    // A live stream is ticked line by line, so nothing waits for a batch.
    let batch = if live { 1 } else { BATCH };
    let mut pending: Vec<(u64, String)> = Vec::with_capacity(batch);
    let mut bad_lines = 0u64;
    let mut status = Status::Ok;
    let mut done = false;
    while !done {
        pending.clear();
        while pending.len() < batch {
            match lines.next_line() {
                Ok(Some((n, Ok(line)))) => pending.push((n, line.to_string())),
                Ok(Some((n, Err(e)))) => {
                    bad_lines += 1;
                    report(&source, n, None, None, &e.to_string());
                    if req.strict {
                        done = true;
                        status = Status::Failure;
                        break;
                    }
                }
                Ok(None) => {
                    done = true;
                    break;
                }
                Err(e) => {
                    eprintln!("error: cannot read the input: {e}");
                    return Status::Usage;
                }
            }
        }
        let bad = match crowd.feed(&pending, &mut actions, &mut trace) {
            Ok(bad) => bad,
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => break,
            Err(e) => {
                eprintln!("error: cannot write: {e}");
                return Status::Usage;
            }
        };
        for b in &bad {
            bad_lines += 1;
            report(
                &source,
                b.line,
                b.error.column,
                b.agent.as_deref(),
                &b.error.to_string(),
            );
        }
        if req.strict && !bad.is_empty() {
            status = Status::Failure;
            break;
        }
        if live {
            let _ = actions.flush();
            let _ = trace.flush();
        }
    }
    for w in [&mut actions, &mut trace] {
        if let Err(e) = w.flush() {
            if e.kind() != io::ErrorKind::BrokenPipe {
                eprintln!("error: cannot write: {e}");
                return Status::Usage;
            }
        }
    }
    if !req.quiet {
        let s = crowd.stats();
        let summary = CrowdSummary {
            agents: s.agents,
            ended: s.ended,
            running: crowd.alive() as u64,
            ticks: s.ticks,
            actions: s.actions,
            bad_lines,
        };
        if req.summary_json {
            eprintln!("{}", report::crowd_summary(&summary));
        } else {
            eprintln!(
                "{} agents ({} ended, {} still running), {} ticks, {} actions, {} bad lines",
                summary.agents, summary.ended, summary.running, summary.ticks, summary.actions, summary.bad_lines
            );
        }
    }
    status
}

/// A bad line, as `FILE:LINE:COLUMN:` and its agent when it named one.
fn report(source: &str, line: u64, column: Option<usize>, agent: Option<&str>, error: &str) {
    let at = match column {
        Some(c) => format!("{source}:{line}:{c}"),
        None => format!("{source}:{line}"),
    };
    match agent {
        Some(a) => eprintln!("{at} (agent `{a}`): {error}; skipped"),
        None => eprintln!("{at}: {error}; skipped"),
    }
}
