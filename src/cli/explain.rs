//! `appraise explain (TRACE | FRAMES) --at T`: why the robot feels what it
//! feels at a moment, in sentences or as JSON.

use std::fs::File;
use std::io::{self, BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::{ProfileArg, Status, load_model};
use crate::config::{Rate, SessionConfig};
use crate::diag::render;
use crate::explain::{ExplainError, Explainer};
use crate::input::LineReader;
use crate::model::Model;
use crate::output::{trace, xml};
use crate::replay::{DEFAULT_RATE_HZ, Session, Ticked};
use crate::scenario::{self, Input};
use crate::source::SourceMap;

/// Arguments of `explain`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// A trace written with `run --trace FILE --why`, or percept frames
    /// (JSON Lines; `-` or nothing: standard input), which are replayed
    /// explaining, one frame per tick, as `run` does.
    #[arg(value_name = "TRACE|FRAMES")]
    input: Option<PathBuf>,
    #[command(flatten)]
    profile: ProfileArg,
    /// The moment to explain, in seconds: the last tick at or before it.
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    at: f64,
    /// Also explain this earlier moment and say what changed since.
    #[arg(long, value_name = "T0", allow_hyphen_values = true)]
    since: Option<f64>,
    /// Print one JSON object (the numbers are the trace's) instead of sentences.
    #[arg(long)]
    json: bool,
    /// The agent to explain, in a trace of many (`run --agents`).
    #[arg(long, value_name = "ID")]
    agent: Option<String>,
    /// Seed of the behaviour choice when replaying frames.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = super::seed)]
    seed: u64,
    /// Frame rate in Hz for frames that carry no `t`.
    #[arg(long, default_value_t = DEFAULT_RATE_HZ, value_name = "HZ")]
    rate: f64,
}

/// Run `explain`.
pub(super) fn run(args: &Args) -> Status {
    if !args.at.is_finite() || args.since.is_some_and(|s| !s.is_finite()) {
        eprintln!("error: --at and --since are times in seconds");
        return Status::Usage;
    }
    if args.since.is_some_and(|s| s > args.at) {
        eprintln!("error: --since {} is after --at {}", args.since.unwrap_or(0.0), args.at);
        return Status::Usage;
    }
    if let Err(s) = super::frame_rate(args.rate) {
        return s;
    }
    let (_, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let mut explainer = Explainer::new(args.at, args.since).for_model(&model);
    let followed = match args.input.as_deref() {
        Some(p) if p.extension().is_some_and(|e| e == "toml") => scenario(p, &model, &mut explainer),
        path => stream(path, args, &model, &mut explainer),
    };
    if let Err(s) = followed {
        return s;
    }
    match explainer.finish(&model) {
        Ok(report) if args.json => {
            println!("{}", crate::report::json::object(&report));
            Status::Ok
        }
        Ok(report) => {
            if let Some(since) = &report.since {
                println!("At the earlier moment:");
                for s in &since.sentences {
                    println!("  {s}");
                }
                println!("Now:");
            }
            for s in &report.at.sentences {
                println!("{}{s}", if report.since.is_some() { "  " } else { "" });
            }
            if !report.changes.is_empty() {
                println!("What changed:");
                for s in &report.changes {
                    println!("  {s}");
                }
            }
            Status::Ok
        }
        Err(e) => {
            eprintln!("error: {e}");
            Status::Failure
        }
    }
}

/// Write a tick's explained trace line and follow it: `Ok(Ok(false))`
/// once the tick is past the moment (that line still tells when the
/// input starts).
fn push_tick(
    explainer: &mut Explainer,
    buf: &mut Vec<u8>,
    tick: &Ticked<'_>,
) -> Result<Result<bool, ExplainError>, Status> {
    buf.clear();
    let id = tick.tick.action.as_ref().map(xml::action_id);
    let written = match tick.why {
        Some(why) => trace::write_explained(
            buf,
            tick.model,
            tick.tick,
            id.as_deref(),
            tick.resync,
            why,
            tick.percepts,
        ),
        None => trace::write_line(buf, tick.model, tick.tick, id.as_deref(), tick.resync),
    };
    if let Err(e) = written {
        eprintln!("error: {e}");
        return Err(Status::Usage);
    }
    Ok(explainer.push(String::from_utf8_lossy(buf).trim_end()))
}

/// Follow a trace, or replay frames explaining, until past the moment.
fn stream(path: Option<&Path>, args: &Args, model: &Arc<Model>, explainer: &mut Explainer) -> Result<(), Status> {
    let reader: Box<dyn BufRead> = match path {
        Some(p) if p.as_os_str() != "-" => match File::open(p) {
            Ok(f) => Box::new(BufReader::with_capacity(1 << 16, f)),
            Err(e) => {
                eprintln!("error: cannot read `{}`: {e}", p.display());
                return Err(Status::Usage);
            }
        },
        _ => Box::new(io::stdin().lock()),
    };
    let mut lines = LineReader::new(reader);
    let source = match path {
        Some(p) if p.as_os_str() != "-" => p.display().to_string(),
        _ => "<stdin>".to_string(),
    };
    // Frames are replayed explaining, and the trace lines written are read
    // back: one reading for both inputs.
    let mut frames: Option<(Session, Vec<u8>)> = None;
    let mut kind_known = false;
    let mut agents = trace::AgentFilter::new(args.agent.as_deref());
    loop {
        let (n, line) = match lines.next_line() {
            Ok(Some((n, Ok(line)))) => (n, line),
            Ok(Some((n, Err(e)))) => {
                eprintln!("warning: {source}:{n}: {e}");
                continue;
            }
            Ok(None) => return Ok(()),
            Err(e) => {
                eprintln!("error: cannot read `{source}`: {e}");
                return Err(Status::Usage);
            }
        };
        if line.trim().is_empty() {
            continue;
        }
        if !kind_known {
            kind_known = true;
            if trace::read_line(line).is_err() && trace::is_text_line(line) {
                eprintln!(
                    "error: {}: this is a `--trace-format text` trace, for reading; explain needs the JSON trace \
                     with `why` (`appraise run FRAMES --trace FILE --why`), or the frames themselves",
                    source
                );
                return Err(Status::Failure);
            }
            if trace::read_line(line).is_err() {
                // The rate was checked with the arguments.
                let config = SessionConfig {
                    rate: Rate::new(args.rate).unwrap_or_default(),
                    ..SessionConfig::seeded(args.seed)
                };
                frames = Some((Session::new(model, config).explaining(), Vec::new()));
            }
        }
        let more = match frames.as_mut() {
            None => {
                let agent = trace::read_line(line)
                    .ok()
                    .and_then(|l| l.agent.map(|a| a.into_owned()));
                match agents.keep(agent.as_deref()) {
                    Ok(true) => explainer.push(line),
                    Ok(false) => continue,
                    Err(why) => {
                        eprintln!("error: {why}");
                        return Err(Status::Failure);
                    }
                }
            }
            Some((session, buf)) => match session.feed(line) {
                Ok(Some(ticked)) => push_tick(explainer, buf, &ticked)?,
                Ok(None) => continue,
                Err(e) => {
                    let at = e.column.map_or(String::new(), |c| format!(":{c}"));
                    eprintln!("warning: {source}:{n}{at}: {e}; skipped");
                    continue;
                }
            },
        };
        if !settle(more)? {
            return Ok(());
        }
    }
}

/// Replay a scenario (its timeline or recording, its seed) explaining.
fn scenario(path: &Path, model: &Arc<Model>, explainer: &mut Explainer) -> Result<(), Status> {
    let mut sources = SourceMap::default();
    let scenario = match scenario::load(path, model, &mut sources) {
        Ok(s) => s,
        Err(diags) => {
            for d in &diags {
                eprint!("{}", render::human(d, &sources));
            }
            return Err(Status::Failure);
        }
    };
    let mut session = Session::new(model, scenario.config()).explaining();
    let mut buf = Vec::new();
    match &scenario.input {
        Input::Timeline(frames) => {
            for f in frames {
                if !settle(push_tick(explainer, &mut buf, &session.feed_frame(f))?)? {
                    break;
                }
            }
        }
        Input::Recording(text) => {
            for (i, line) in text.strip_prefix('\u{feff}').unwrap_or(text).lines().enumerate() {
                let ticked = match session.feed(line) {
                    Ok(Some(ticked)) => ticked,
                    Ok(None) => continue,
                    Err(e) => {
                        eprintln!("warning: recording line {}: {e}; skipped", i + 1);
                        continue;
                    }
                };
                if !settle(push_tick(explainer, &mut buf, &ticked)?)? {
                    break;
                }
            }
        }
    }
    Ok(())
}

/// Whether to go on after a line; an error that ends the command.
fn settle(more: Result<bool, ExplainError>) -> Result<bool, Status> {
    more.map_err(|e| {
        eprintln!("error: {e}");
        Status::Failure
    })
}
