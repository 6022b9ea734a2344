//! `appraise run`: replay percept frames, print actions and the trace.

use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, IsTerminal, Write};
use std::path::PathBuf;

use super::summary::Summary;
use super::watch::Watch;
use super::{ProfileArg, Status, load_model};
use crate::engine::Tick;
use crate::input::LineReader;
use crate::model::Model;
use crate::output::xml::{self, Dialect};
use crate::output::{report, trace};
use crate::profile::Origin;
use crate::replay::{DEFAULT_RATE_HZ, Session};

/// Arguments of `run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Percept frames, JSON Lines (`-` or nothing: standard input).
    #[arg(value_name = "PERCEPTS")]
    input: Option<PathBuf>,
    #[command(flatten)]
    profile: ProfileArg,
    /// Write the per-tick trace (JSON Lines) to FILE, or `-` for stdout
    /// (which then carries the trace instead of the actions).
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// Trace format: `json` (one object per tick, full precision) or `text`
    /// (one fixed-width line per tick for people: time, arousal, valence,
    /// emotion, winner, each engaged motive's S, `!a3` for an action).
    #[arg(long, value_enum, default_value_t = TraceFormat::Json)]
    trace_format: TraceFormat,
    /// XML dialect of the actions.
    #[arg(long, value_enum, default_value_t = DialectArg::Bml)]
    dialect: DialectArg,
    /// Indent the XML for people (one document then spans several lines).
    #[arg(long)]
    pretty: bool,
    /// Seed of the behaviour choice; same seed and input, same output.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Stop at the first bad frame with exit status 1 (default: report it
    /// on stderr, skip it and go on).
    #[arg(long)]
    strict: bool,
    /// Frame rate in Hz for frames that carry no `t`.
    #[arg(long, default_value_t = DEFAULT_RATE_HZ, value_name = "HZ")]
    rate: f64,
    /// Watch the profile's folders; on a change, rebuild and check the whole
    /// profile and swap it in between two frames if it is clean (motive
    /// states carry over by name). A broken edit is reported and the last
    /// good profile keeps running.
    #[arg(long)]
    watch: bool,
    /// The end-of-run summary on stderr: `text` (ticks, time per winning
    /// motive, emotions visited, bad frames) or `json` (the same as one
    /// object on one line, the last line on stderr).
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text, value_name = "FORMAT")]
    summary: SummaryFormat,
    /// No end-of-run summary on stderr (the profile line is still printed).
    #[arg(long, short)]
    quiet: bool,
}

/// `--summary` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SummaryFormat {
    /// A few lines for people.
    Text,
    /// One JSON object.
    Json,
}

/// `--dialect` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum DialectArg {
    /// BML 1.0 with an embedded EmotionML 1.0 emotion.
    Bml,
    /// The ROBIN dialog system's `<behaviour>` element.
    Robin,
}

/// `--trace-format` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum TraceFormat {
    /// JSON Lines: one object per tick (see README, "Trace").
    Json,
    /// The fixed-precision digest, for reading.
    Text,
}

/// Where output goes, and whether to flush after every frame.
struct Sinks {
    actions: Option<Box<dyn Write>>,
    trace: Option<Box<dyn Write>>,
    trace_format: TraceFormat,
    live: bool,
    dialect: Dialect,
    pretty: bool,
}

/// Run `run`.
pub fn run(args: &Args) -> Status {
    if !(args.rate.is_finite() && args.rate > 0.0) {
        eprintln!(
            "error: --rate must be a positive number of frames per second, not {}",
            args.rate
        );
        return Status::Usage;
    }
    let (loaded, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let model = &model;
    let watch = match (&loaded.origin, args.watch) {
        (_, false) => None,
        (Origin::Embedded, true) => {
            eprintln!("error: --watch needs a profile directory (--profile DIR, or run inside one)");
            return Status::Usage;
        }
        (Origin::Dir(dir), true) => match Watch::start(dir) {
            Ok(w) => Some(w),
            Err(e) => {
                eprintln!("error: cannot watch `{}`: {e}", dir.display());
                return Status::Usage;
            }
        },
    };
    let stdin_live = || io::stdin().is_terminal() || !std::fs::metadata("/dev/stdin").is_ok_and(|m| m.is_file());
    let (reader, live): (Box<dyn BufRead>, bool) = match args.input.as_deref() {
        Some(p) if p.as_os_str() != "-" => match File::open(p) {
            Ok(f) => (Box::new(BufReader::with_capacity(1 << 16, f)), false),
            Err(e) => {
                eprintln!("error: cannot open `{}`: {e}", p.display());
                return Status::Usage;
            }
        },
        // A terminal or a pipe is live: flush every frame. A redirected
        // regular file is buffered for throughput.
        _ => {
            if io::stdin().is_terminal() {
                eprintln!(
                    "reading percept frames from standard input, one JSON object per line (Ctrl-D ends; see `appraise run --help`)"
                );
            }
            (Box::new(io::stdin().lock()), stdin_live())
        }
    };
    let to_stdout = args.trace.as_deref().is_some_and(|p| p.as_os_str() == "-");
    if args.trace.is_none() && args.trace_format != TraceFormat::Json {
        eprintln!("warning: --trace-format has no effect without --trace FILE");
    }
    if to_stdout && (args.pretty || args.dialect != DialectArg::Bml) {
        eprintln!(
            "warning: --pretty and --dialect have no effect with --trace -, which writes the trace instead of the actions"
        );
    }
    let trace: Option<Box<dyn Write>> = match args.trace.as_deref() {
        None => None,
        Some(_) if to_stdout => Some(Box::new(BufWriter::with_capacity(1 << 16, io::stdout().lock()))),
        Some(p) => match File::create(p) {
            Ok(f) => Some(Box::new(BufWriter::with_capacity(1 << 16, f))),
            Err(e) => {
                eprintln!("error: cannot create `{}`: {e}", p.display());
                return Status::Usage;
            }
        },
    };
    let actions: Option<Box<dyn Write>> = if to_stdout {
        None
    } else {
        Some(Box::new(BufWriter::with_capacity(1 << 16, io::stdout().lock())))
    };
    let dialect = match args.dialect {
        DialectArg::Bml => Dialect::Bml,
        DialectArg::Robin => Dialect::Robin,
    };
    let mut sinks = Sinks {
        actions,
        trace,
        trace_format: args.trace_format,
        live: live || watch.is_some(),
        dialect,
        pretty: args.pretty,
    };
    let mut session = Session::new(model, args.rate, args.seed);
    let mut summary = Summary::new(model);
    let status = replay(
        &mut LineReader::new(reader),
        &mut session,
        &mut sinks,
        &mut summary,
        args.strict,
        watch.as_ref(),
    );
    for w in [sinks.actions.as_mut(), sinks.trace.as_mut()].into_iter().flatten() {
        if let Err(e) = w.flush() {
            if e.kind() != io::ErrorKind::BrokenPipe {
                eprintln!("error: writing output: {e}");
                return Status::Usage;
            }
        }
    }
    if !args.quiet {
        match args.summary {
            SummaryFormat::Text => eprint!("{}", summary.render()),
            SummaryFormat::Json => eprintln!("{}", report::run_summary(&summary.report())),
        }
    }
    status
}

fn replay<R: BufRead>(
    lines: &mut LineReader<R>,
    session: &mut Session,
    sinks: &mut Sinks,
    summary: &mut Summary,
    strict: bool,
    watch: Option<&Watch>,
) -> Status {
    loop {
        let (number, line) = match lines.next_line() {
            Ok(Some(l)) => l,
            Ok(None) => return Status::Ok,
            Err(e) => {
                eprintln!("error: reading frames: {e}");
                return Status::Usage;
            }
        };
        // A frame boundary: the only place a reloaded profile is swapped in.
        if let Some(model) = watch.and_then(Watch::latest) {
            session.swap_model(model);
            summary.rebind(session.model());
            summary.reloads += 1;
            eprintln!("profile reloaded (before line {number})");
        }
        let result = match line {
            Ok(text) => session.feed(text).map(|t| t.is_some()).map_err(|e| e.to_string()),
            Err(e) => Err(e.to_string()),
        };
        match result {
            Ok(true) => {
                let (model, tick) = (session.model(), session.last());
                summary.add(model, tick);
                if let Err(e) = write_tick(sinks, model, tick) {
                    if e.kind() == io::ErrorKind::BrokenPipe {
                        return Status::Ok;
                    }
                    eprintln!("error: writing output: {e}");
                    return Status::Usage;
                }
            }
            Ok(false) => {}
            Err(message) => {
                summary.skipped += 1;
                eprintln!("line {number}: {message}");
                if strict {
                    summary.stopped = true;
                    return Status::Failure;
                }
            }
        }
    }
}

/// Write the action (if any) and the trace line of a tick; flush both when
/// live, so that speech, gesture and face leave together and at once.
fn write_tick(sinks: &mut Sinks, model: &Model, tick: &Tick) -> io::Result<()> {
    let id = tick.action.as_ref().map(xml::action_id);
    if let (Some(w), Some(action)) = (sinks.actions.as_mut(), tick.action.as_ref()) {
        xml::write_action(w, model, tick, action, sinks.dialect, sinks.pretty)?;
    }
    if let Some(w) = sinks.trace.as_mut() {
        match sinks.trace_format {
            TraceFormat::Json => trace::write_line(w, model, tick, id.as_deref())?,
            TraceFormat::Text => writeln!(w, "{}", trace::digest_line(model, tick, id.as_deref()))?,
        }
    }
    if sinks.live {
        for w in [sinks.actions.as_mut(), sinks.trace.as_mut()].into_iter().flatten() {
            w.flush()?;
        }
    }
    Ok(())
}
