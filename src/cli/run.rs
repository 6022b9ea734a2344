//! `appraise run`: replay percept frames, print actions and the trace.

use std::fs::File;
use std::io::{self, BufRead, BufReader, IsTerminal, Write};
use std::path::PathBuf;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::drive::{self, Driver, Input, Mode, Outputs, Pace, Sinks, TimeSource};
use super::inputs::Inputs;
use super::live::Dashboard;
use super::rescue::{BUFFER, Saved};
use super::summary::Summary;
use super::watch::Watch;
use super::{ProfileArg, Status, load_model_saying};
use crate::agents::{AgentKey, KeyError};
use crate::config::{ConfigError, MaxGap, Rate, SessionConfig, TickRate};
use crate::crowd::{Options, TraceKind};
use crate::host::Clock;
use crate::input::LineReader;
use crate::model::Model;
use crate::output::tick::TickWriter;
use crate::output::xml::Dialect;
use crate::replay::{DEFAULT_RATE_HZ, Session};
use crate::report::json as report;

/// The dashboard's name for the one agent a run drives.
pub(super) const RUN_AGENT: &str = "robot";

/// Arguments of `run`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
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
    /// Explain every tick in the JSON trace: each trace line then carries
    /// `why` (every condition's truth and hold timer, the percepts, the
    /// stimulus, the intensity's weights, valence's target, why an action
    /// was or was not chosen), for `appraise explain`.
    #[arg(long)]
    why: bool,
    /// XML dialect of the actions.
    #[arg(long, value_enum, default_value_t = DialectArg::Bml)]
    dialect: DialectArg,
    /// Indent the XML for people (one document then spans several lines).
    #[arg(long)]
    pretty: bool,
    /// Seed of the behaviour choice; same seed and input, same output.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = super::seed)]
    seed: u64,
    /// Stop at the first bad frame with exit status 1 (default: report it
    /// on stderr, skip it and go on).
    #[arg(long)]
    strict: bool,
    /// Frame rate in Hz for frames that carry no `t`.
    #[arg(long, default_value_t = DEFAULT_RATE_HZ, value_name = "HZ", allow_negative_numbers = true)]
    rate: f64,
    /// Tick at this fixed rate: input lines are then updates that may carry
    /// only some channels, merged into the current percepts (sample and
    /// hold; a channel's `hold` in `emotions/` makes a value expire).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    tick_rate: Option<f64>,
    /// Where time comes from: `frames` (the lines' `t`; the default for a
    /// file, so a recorded log replays byte for byte) or `wall` (a monotonic
    /// clock from the start of the run; the default for a live stream with
    /// --tick-rate).
    #[arg(long, value_enum, value_name = "SOURCE")]
    clock: Option<ClockArg>,
    /// Largest forward jump of `t` between two frames, in seconds; a larger
    /// one (or a step back) skips the frame, and three in a row on a new
    /// clock resynchronise the session.
    #[arg(long, default_value_t = crate::clock::DEFAULT_MAX_GAP, value_name = "SECONDS", allow_negative_numbers = true)]
    max_gap: f64,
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
    /// Quiet: neither the profile line nor the end-of-run summary on stderr
    /// (problems are still reported).
    #[arg(long, short)]
    quiet: bool,
    /// Play a file at the pace it was recorded: each tick leaves at its
    /// `t` after the first one's (for watching a replay live).
    #[arg(long)]
    realtime: bool,
    #[command(flatten)]
    serve: super::live::ServeArgs,
    /// Many agents in one stream: every line names its agent (`"agent":
    /// "npc42"`), each agent has its own state and seed, appears with its
    /// first line and ends with `{"agent": "npc42", "end": true}`; actions
    /// and trace lines carry the agent's id.
    #[arg(long)]
    agents: bool,
    /// The key that names a line's agent (implies --agents).
    #[arg(long, value_name = "KEY")]
    agent_key: Option<String>,
    /// With --agents: threads to tick the agents on. Each agent's output,
    /// and the whole output, is the same for any number.
    #[arg(long, value_name = "N", default_value_t = 1)]
    threads: usize,
}

/// `--clock` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ClockArg {
    /// The lines' `t`.
    Frames,
    /// A monotonic clock.
    Wall,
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
pub enum DialectArg {
    /// BML 1.0 with an embedded EmotionML 1.0 emotion.
    Bml,
    /// The ROBIN dialog system's `<behaviour>` element.
    Robin,
}

impl From<DialectArg> for Dialect {
    fn from(d: DialectArg) -> Dialect {
        match d {
            DialectArg::Bml => Dialect::Bml,
            DialectArg::Robin => Dialect::Robin,
        }
    }
}

/// `--trace-format` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum TraceFormat {
    /// JSON Lines: one object per tick (see README, "Trace").
    Json,
    /// The fixed-precision digest, for reading.
    Text,
}

impl From<TraceFormat> for TraceKind {
    fn from(f: TraceFormat) -> TraceKind {
        match f {
            TraceFormat::Json => TraceKind::Json,
            TraceFormat::Text => TraceKind::Text,
        }
    }
}

/// Run `run`.
pub(super) fn run(args: &Args) -> Status {
    let config = match check_numbers(args) {
        Ok(c) => c,
        Err(s) => return s,
    };
    let (loaded, model) = match load_model_saying(args.profile.profile.as_deref(), !args.quiet) {
        Ok(l) => l,
        Err(s) => return s,
    };
    if let Err(s) = refuse_own_input(args, &loaded.origin) {
        return s;
    }
    let model = &model;
    let watch = match super::watch::start_for(&loaded.origin, args.watch) {
        Ok(w) => w,
        Err(status) => return status,
    };
    if args.agents || args.agent_key.is_some() {
        return agents(args, model, watch, config);
    }
    let clock = crate::host::wall();
    let (input, live) = match open_input(args, Arc::clone(&clock)) {
        Ok(i) => i,
        Err(s) => return s,
    };
    let mode = args.tick_rate.map_or(Mode::PerFrame, Mode::Ticks);
    let time = match time_source(args, mode, live) {
        Ok(t) => t,
        Err(s) => return s,
    };
    let stop = super::stop_on_signal();
    // A live stream, a paced replay and a watched profile show each tick
    // as it is made, wherever the output goes; a file replayed as fast as
    // it can be keeps the big buffers.
    let sinks = match sinks(args, live || args.realtime || watch.is_some(), &stop) {
        Ok(s) => s,
        Err(s) => return s,
    };
    let label = loaded.origin.to_string();
    let dialect = Dialect::from(args.dialect);
    let shipped = crate::expression::Expressions::shipped();
    #[cfg_attr(not(feature = "serve"), allow(unused_mut))]
    let mut dashboard = match Dashboard::start(&args.serve, model, &label, dialect, RUN_AGENT, shipped) {
        Ok(d) => d,
        Err(s) => return s,
    };
    let mut driver = Driver {
        session: session(args, model, config),
        out: Outputs {
            summary: Summary::new(model),
            sinks,
            #[cfg(feature = "serve")]
            live: dashboard.as_mut().and_then(Dashboard::publisher),
            pace: args.realtime.then(|| Pace::new(Arc::clone(&stop))),
        },
        strict: args.strict,
        watch: watch.as_ref(),
        mode,
        time,
        stop,
        duration: None,
        source: source(args),
        clock,
    };
    let status = driver.run(input);
    let (status, stop) = finish(args, driver, status);
    if let Some(d) = dashboard {
        d.linger(&stop);
    }
    status
}

/// Neither the trace nor stdout may be the frames or a file of the
/// profile: checked before anything is created.
fn refuse_own_input(args: &Args, profile: &crate::profile::Origin) -> Result<(), Status> {
    let mut inputs = Inputs::new();
    match args.input.as_deref() {
        Some(p) if p.as_os_str() != "-" => inputs.add(p, "the frames this run reads"),
        _ => inputs.add_stdin("the frames this run reads on standard input"),
    }
    inputs.add_profile(profile);
    if let Some(trace) = args.trace.as_deref().filter(|p| p.as_os_str() != "-") {
        inputs.refuse("--trace", trace)?;
    }
    inputs.refuse_stdout()
}

/// What the lines come from, as a message names it.
fn source(args: &Args) -> String {
    match args.input.as_deref() {
        Some(p) if p.as_os_str() != "-" => p.display().to_string(),
        _ => "<stdin>".to_string(),
    }
}

/// The session's settings from the flags, each checked by its type (the
/// words are the core's, after the flag's name); with `--tick-rate` the
/// session's rate is the tick rate.
fn check_numbers(args: &Args) -> Result<SessionConfig, Status> {
    let usage = |flag: &str, e: ConfigError| {
        eprintln!("error: {flag} {e}");
        Status::Usage
    };
    let rate = Rate::new(args.rate).map_err(|e| usage("--rate", e))?;
    let ticks = args
        .tick_rate
        .map(TickRate::new)
        .transpose()
        .map_err(|e| usage("--tick-rate", e))?;
    let max_gap = MaxGap::new(args.max_gap).map_err(|e| usage("--max-gap", e))?;
    Ok(SessionConfig {
        rate: ticks.map_or(rate, Rate::from),
        max_gap,
        seed: args.seed,
    })
}

/// The frames' source, and whether it is live (a terminal or a pipe: read
/// on a thread of its own, every frame flushed).
fn open_input(args: &Args, clock: Arc<dyn Clock>) -> Result<(Input, bool), Status> {
    let stdin_live = || io::stdin().is_terminal() || !std::fs::metadata("/dev/stdin").is_ok_and(|m| m.is_file());
    match args.input.as_deref() {
        Some(p) if p.as_os_str() != "-" => match File::open(p) {
            Ok(f) if f.metadata().is_ok_and(|m| m.is_dir()) => {
                eprintln!("error: `{}` is a directory, not a file of frames", p.display());
                Err(Status::Usage)
            }
            // A FIFO or a device is a live stream: read on its own thread
            // (so a signal ends the run whatever the read waits for), each
            // frame flushed.
            Ok(f) if !f.metadata().is_ok_and(|m| m.is_file()) => Ok((
                Input::Live(drive::spawn_reader(Box::new(BufReader::new(f)), clock)),
                true,
            )),
            Ok(f) => {
                let reader: Box<dyn BufRead + Send> = Box::new(BufReader::with_capacity(1 << 16, f));
                Ok((Input::File(LineReader::new(reader)), false))
            }
            Err(e) => {
                eprintln!("error: cannot open `{}`: {e}", p.display());
                Err(Status::Usage)
            }
        },
        // A redirected regular file is buffered for throughput.
        _ if stdin_live() => {
            if io::stdin().is_terminal() {
                eprintln!(
                    "reading percept frames from standard input, one JSON object per line (Ctrl-D ends; see `appraise run --help`)"
                );
            }
            let reader = drive::spawn_reader(Box::new(BufReader::new(io::stdin())), clock);
            Ok((Input::Live(reader), true))
        }
        _ => {
            let reader: Box<dyn BufRead + Send> = Box::new(BufReader::with_capacity(1 << 16, io::stdin()));
            // `stdin_live` said it is a regular file.
            Ok((Input::File(LineReader::new(reader)), false))
        }
    }
}

/// Where time comes from: `--clock`, else the wall clock for a live stream
/// with `--tick-rate`, else the frames.
fn time_source(args: &Args, mode: Mode, live: bool) -> Result<TimeSource, Status> {
    if let (Some(ClockArg::Wall), Mode::Ticks(_), false) = (args.clock, mode, live) {
        eprintln!(
            "error: --clock wall with --tick-rate ticks in real time: it needs a live stream (a pipe), not a file"
        );
        return Err(Status::Usage);
    }
    let time = match (args.clock, mode, live) {
        (Some(ClockArg::Wall), ..) => TimeSource::Wall,
        (Some(ClockArg::Frames), ..) => TimeSource::Frames,
        (None, Mode::Ticks(_), true) => TimeSource::Wall,
        (None, ..) => TimeSource::Frames,
    };
    if args.realtime && time == TimeSource::Wall {
        eprintln!(
            "error: --realtime paces a recording by its frames' `t`; this run already ticks on the wall clock (--clock wall, or a live stream with --tick-rate)"
        );
        return Err(Status::Usage);
    }
    Ok(time)
}

/// The actions on stdout (unless the trace is there) and the trace where
/// `--trace` says; warnings for flags that do nothing.
fn sinks(args: &Args, live: bool, stop: &Arc<AtomicBool>) -> Result<Sinks, Status> {
    let to_stdout = args.trace.as_deref().is_some_and(|p| p.as_os_str() == "-");
    if args.trace.is_none() && args.trace_format != TraceFormat::Json {
        eprintln!("warning: --trace-format has no effect without --trace FILE");
    }
    if args.why && (args.trace.is_none() || args.trace_format != TraceFormat::Json) {
        eprintln!(
            "warning: --why explains the JSON trace; it has no effect without --trace FILE (and --trace-format json)"
        );
    }
    if to_stdout && (args.pretty || args.dialect != DialectArg::Bml) {
        eprintln!(
            "warning: --pretty and --dialect have no effect with --trace -, which writes the trace instead of the actions"
        );
    }
    let trace: Option<Box<dyn Write>> = match args.trace.as_deref() {
        None => None,
        Some(_) if to_stdout => Some(Box::new(Saved::stdout(BUFFER))),
        Some(p) => Some(Box::new(Saved::create(p)?)),
    };
    let actions: Option<Box<dyn Write>> = (!to_stdout).then(|| Box::new(Saved::stdout(BUFFER)) as Box<dyn Write>);
    Ok(Sinks {
        stop: Some(Arc::clone(stop)),
        writer: TickWriter::new(
            Some((Dialect::from(args.dialect), args.pretty)),
            trace.is_some().then_some(args.trace_format.into()),
        ),
        why: args.why && trace.is_some() && args.trace_format == TraceFormat::Json,
        actions,
        trace,
        live,
        action_xml: Vec::new(),
        trace_line: Vec::with_capacity(2048),
    })
}

/// The session, explaining under `--why` with a JSON trace, or for the
/// dashboard (`--serve`), which says each tick in sentences.
fn session(args: &Args, model: &Arc<Model>, config: SessionConfig) -> Session {
    let session = Session::new(model, config);
    let explain = (args.why && args.trace.is_some() && args.trace_format == TraceFormat::Json)
        || (cfg!(feature = "serve") && args.serve.serve.is_some());
    if explain { session.explaining() } else { session }
}

/// Flush the outputs and print the summary; the status, and the stop flag
/// (for the dashboard's lingering).
fn finish(args: &Args, driver: Driver<'_>, status: Status) -> (Status, Arc<AtomicBool>) {
    let Driver {
        out: Outputs { mut sinks, summary, .. },
        stop,
        ..
    } = driver;
    for w in [sinks.actions.as_mut(), sinks.trace.as_mut()].into_iter().flatten() {
        if let Err(e) = w.flush() {
            // A write error the loop reported already is not said twice.
            if e.kind() != io::ErrorKind::BrokenPipe && status != Status::Usage {
                eprintln!("error: writing output: {e}");
                return (Status::Usage, stop);
            }
        }
    }
    if !args.quiet {
        match args.summary {
            SummaryFormat::Text => eprint!("{}", summary.render()),
            SummaryFormat::Json => eprintln!("{}", report::run_summary(&summary.report())),
        }
    }
    if summary.ticks == 0 && summary.skipped > 0 {
        eprintln!(
            "hint: not one line was a valid frame. `appraise run` reads JSON Lines: one flat object per line, \
             such as {{\"t\": 0.1, \"face\": true}}; a JSON array, pretty-printed JSON or a scenario \
             (a `.toml` file, for `appraise test`) is not"
        );
    }
    (status, stop)
}

/// `run --agents`.
fn agents(args: &Args, model: &Arc<Model>, watch: Option<Watch>, config: SessionConfig) -> Status {
    let others = [
        (args.realtime, "--realtime"),
        (args.tick_rate.is_some(), "--tick-rate"),
        (args.clock == Some(ClockArg::Wall), "--clock wall"),
        (args.serve.serve.is_some(), "--serve"),
    ];
    if let Some((_, flag)) = others.iter().find(|(on, _)| *on) {
        eprintln!(
            "error: {flag} is not available with --agents yet: many agents replay one frame per tick, from a file or a pipe"
        );
        return Status::Usage;
    }
    let key = match AgentKey::new(model, args.agent_key.as_deref().unwrap_or("agent")) {
        Ok(key) => key,
        Err(e) => {
            match e {
                KeyError::Channel(_) => eprintln!("error: {e} (--agent-key)"),
                _ => eprintln!("error: --agent-key {e}"),
            }
            return Status::Usage;
        }
    };
    if args.threads == 0 || args.threads > 256 {
        eprintln!("error: --threads must be between 1 and 256");
        return Status::Usage;
    }
    let trace = args.trace.is_some().then_some(TraceKind::from(args.trace_format));
    let options = Options {
        key,
        session: config,
        dialect: Dialect::from(args.dialect),
        pretty: args.pretty,
        actions: true,
        trace,
        why: args.why && trace == Some(TraceKind::Json),
        threads: args.threads,
    };
    let (input, live) = match open_input(args, crate::host::wall()) {
        Ok(i) => i,
        Err(s) => return s,
    };
    super::agents::run(
        super::agents::Request {
            input,
            live,
            source: source(args),
            stop: super::stop_on_signal(),
            watch,
            trace: args.trace.clone(),
            strict: args.strict,
            quiet: args.quiet,
            summary_json: args.summary == SummaryFormat::Json,
            options,
        },
        model,
    )
}
