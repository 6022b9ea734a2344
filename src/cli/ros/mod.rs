//! `appraise ros`: the engine as a ROS 2 node, beside a robot on DDS (the
//! default middleware) or rmw_zenoh (or behind zenoh-bridge-ros2dds).
//! REP-155 percepts in, the robot's expression, its BML actions and the
//! trace out; the node is a port of the host's driver, on the wall clock,
//! with the live time model of `run`.

mod flags;
mod port;
mod rosargs;

use std::path::PathBuf;
use std::sync::Arc;

use super::drive::{Driver, Input, Mode, Outputs, Sinks, TimeSource};
use super::live::Dashboard;
use super::summary::Summary;
use super::{ProfileArg, Status, load_model_saying};
use crate::diag::render;
use crate::model::Model;
use crate::output::xml;
use crate::replay::Session;
use crate::report::json as report;
use crate::ros::map::{self, Map};
use crate::ros::names::Names;
use crate::source::SourceMap;
pub(super) use flags::Rmw;
use flags::check;
use port::RosPort;

/// Arguments of `ros`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    #[command(flatten)]
    profile: ProfileArg,
    /// The mapping from REP-155 topics to the profile's channels (default:
    /// the shipped `ros/map.toml`).
    #[arg(long, value_name = "FILE")]
    map: Option<PathBuf>,
    /// The middleware: `dds` (rmw_fastrtps, rmw_cyclonedds: the ROS 2
    /// default) or `zenoh` (rmw_zenoh). Default: `zenoh` when
    /// `RMW_IMPLEMENTATION=rmw_zenoh_cpp`, else `dds`.
    #[arg(long, value_enum, value_name = "RMW")]
    rmw: Option<Rmw>,
    /// DDS: discover and talk on this machine only (also
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` or `ROS_LOCALHOST_ONLY=1`).
    #[arg(long)]
    localhost_only: bool,
    /// zenoh: an endpoint to connect to (repeatable; default rmw_zenohd's
    /// `tcp/127.0.0.1:7447`).
    #[arg(long, value_name = "ENDPOINT")]
    connect: Vec<String>,
    /// zenoh: an endpoint to listen on (repeatable; none by default).
    #[arg(long, value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// zenoh: find peers by multicast scouting (off by default, as in
    /// rmw_zenoh).
    #[arg(long)]
    scouting: bool,
    /// ROS domain id (default: `ROS_DOMAIN_ID`, else 0).
    #[arg(long, value_name = "N")]
    domain: Option<u32>,
    /// Node namespace.
    #[arg(long, default_value = "/", value_name = "NS")]
    namespace: String,
    /// Node name.
    #[arg(long, default_value = "appraise", value_name = "NAME")]
    name: String,
    /// zenoh: peers run ROS 2 Humble's rmw_zenoh (no type hashes in keys).
    #[arg(long, conflicts_with = "bridge")]
    humble: bool,
    /// zenoh: peers are DDS nodes behind zenoh-bridge-ros2dds (keys are the
    /// topic names; no attachments).
    #[arg(long)]
    bridge: bool,
    /// Ticks per second.
    #[arg(long, default_value_t = 10.0, value_name = "HZ")]
    tick_rate: f64,
    /// Also write the trace (JSON Lines) to FILE.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// Explain each trace line (`why`: every condition, the percepts, the
    /// stimulus), as `run --why` does.
    #[arg(long)]
    why: bool,
    /// Seed of the behaviour choice.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = super::seed)]
    seed: u64,
    /// Reload the profile when it changes (as `run --watch`).
    #[arg(long)]
    watch: bool,
    /// End after this many seconds (default: run until SIGINT/SIGTERM).
    #[arg(long, value_name = "SECONDS")]
    duration: Option<f64>,
    /// No end-of-run summary on stderr.
    #[arg(long, short)]
    quiet: bool,
    #[command(flatten)]
    serve: super::live::ServeArgs,
    /// ROS time: follow `/clock` (as the `use_sim_time` parameter).
    #[arg(long)]
    use_sim_time: bool,
    /// ROS arguments, as `ros2 run` and launch pass them, to the end or
    /// `--`: `-r from:=to` (`__node:=`, `__ns:=`, topics), `-p name:=value`
    /// (the flags' names: `tick_rate`, `use_sim_time`, `seed`, `why`,
    /// `trace`, `map`, `profile`, `duration`, `localhost_only`, `watch`,
    /// `quiet`), `--params-file FILE`, `--log-level LEVEL`.
    #[arg(long = "ros-args", num_args = 0.., allow_hyphen_values = true, value_name = "ARG")]
    ros_args: Option<Vec<String>>,
    /// Topic remappings of `--ros-args -r`.
    #[arg(skip)]
    remaps: Vec<(String, String)>,
    /// `--ros-args --log-level`: at `warn` and above, no start-up line.
    #[arg(skip)]
    log_level: Option<String>,
}

/// The parameters `-p` and `--params-file` may set.
const PARAMETERS: &str =
    "tick_rate, use_sim_time, seed, why, trace, map, profile, duration, localhost_only, watch, quiet";

/// `--ros-args` applied to the flags: name, namespace, remappings, log
/// level, and each parameter to the flag of its name. Parameters not of
/// appraise are said and ignored (as a node ignores undeclared ones).
fn apply_ros_args(args: &mut Args) -> Result<(), String> {
    let Some(list) = args.ros_args.take() else {
        return Ok(());
    };
    let ros = rosargs::parse(&list, &args.name)?;
    if let Some(n) = ros.node {
        args.name = n;
    }
    if let Some(ns) = ros.namespace {
        // rcl takes a namespace without its leading `/` as absolute.
        args.namespace = if ns.starts_with('/') { ns } else { format!("/{ns}") };
    }
    args.remaps = ros.remaps;
    args.log_level = ros.log_level;
    for (name, value) in ros.params {
        use rosargs::Value;
        let wrong = |what: &str| format!("parameter `{name}` is {what}, not {value}");
        match (name.as_str(), &value) {
            ("tick_rate", v) => args.tick_rate = v.number().ok_or_else(|| wrong("a number"))?,
            ("duration", v) => args.duration = Some(v.number().ok_or_else(|| wrong("a number"))?),
            ("seed", Value::Int(i)) => args.seed = u64::try_from(*i).map_err(|_| wrong("a seed (0 or more)"))?,
            ("use_sim_time", Value::Bool(b)) => args.use_sim_time = *b,
            ("why", Value::Bool(b)) => args.why = *b,
            ("localhost_only", Value::Bool(b)) => args.localhost_only = *b,
            ("watch", Value::Bool(b)) => args.watch = *b,
            ("quiet", Value::Bool(b)) => args.quiet = *b,
            ("trace", Value::Text(t)) => args.trace = (!t.is_empty()).then(|| PathBuf::from(t)),
            ("map", Value::Text(t)) => args.map = (!t.is_empty()).then(|| PathBuf::from(t)),
            ("profile", Value::Text(t)) => args.profile.profile = (!t.is_empty()).then(|| PathBuf::from(t)),
            ("seed", _) => return Err(wrong("an integer")),
            ("use_sim_time" | "why" | "localhost_only" | "watch" | "quiet", _) => return Err(wrong("a bool")),
            ("trace" | "map" | "profile", _) => return Err(wrong("a path")),
            _ => eprintln!("ros: parameter `{name}` is not one of appraise's ({PARAMETERS}): ignored"),
        }
    }
    Ok(())
}

/// The node's names: its namespace, name and remappings.
fn names_of(args: &Args) -> Names {
    let mut names = Names::new(&args.namespace, &args.name);
    names.remaps = args.remaps.clone();
    names
}

/// Run `ros`.
pub(super) fn run(mut args: Args) -> Status {
    let config = match apply_ros_args(&mut args).and_then(|()| check(&args)) {
        Ok(config) => config,
        Err(e) => return usage(&e),
    };
    let args = &args;
    let names = names_of(args);
    let (loaded, model) = match load_model_saying(args.profile.profile.as_deref(), !args.quiet) {
        Ok(l) => l,
        Err(s) => return s,
    };
    // A mapping that cannot be read is a usage error, as a file is for
    // every command; one with errors is a failure.
    if let Some(p) = args.map.as_ref().filter(|p| !p.is_file()) {
        eprintln!("error: cannot read `{}`: no such file", p.display());
        return Status::Usage;
    }
    let Some(map) = load_map(args.map.as_ref(), &model, &names) else {
        return Status::Failure;
    };
    let watch = match super::watch::start_for(&loaded.origin, args.watch) {
        Ok(w) => w,
        Err(status) => return status,
    };
    // The dashboard's face shows what the node publishes.
    let expressions = crate::expression::Expressions::from_table(map.expressions_out.clone());
    // With `use_sim_time`, the tick loop runs on `/clock`'s time.
    let sim = args.use_sim_time.then(crate::ros::simclock::SimClock::new);
    let clock: Arc<dyn crate::host::Clock> = match &sim {
        Some(s) => Arc::clone(s) as Arc<dyn crate::host::Clock>,
        None => crate::host::wall(),
    };
    let port = match RosPort::open(args, map, &model, sim) {
        Ok(p) => p,
        Err(s) => return s,
    };
    let stop = super::stop_on_signal();
    let label = loaded.origin.to_string();
    #[cfg_attr(not(feature = "serve"), allow(unused_mut))]
    let mut dashboard = match Dashboard::start(&args.serve, &model, &label, xml::Dialect::Bml, &args.name, expressions)
    {
        Ok(d) => d,
        Err(s) => return s,
    };
    let mut driver = Driver {
        // Explained for the dashboard, which says each tick in sentences.
        session: match (args.serve.serve.is_some(), args.why) {
            (false, false) => Session::new(&model, config),
            _ => Session::new(&model, config).explaining(),
        },
        out: Outputs {
            summary: Summary::new(&model),
            // The node publishes what it writes; nothing goes to stdout.
            sinks: Sinks::silent(Arc::clone(&stop), xml::Dialect::Bml),
            #[cfg(feature = "serve")]
            live: dashboard.as_mut().and_then(Dashboard::publisher),
            pace: None,
        },
        strict: false,
        watch: watch.as_ref(),
        mode: Mode::Ticks(args.tick_rate),
        time: TimeSource::Wall,
        stop,
        source: "ros".to_string(),
        clock,
        duration: args.duration,
    };
    let status = driver.run(Input::Port(Box::new(port)));
    if !args.quiet {
        let summary = &driver.out.summary;
        eprint!("{}", summary.render());
        if summary.ticks > 0 {
            eprintln!("{}", report::run_summary(&summary.report()));
        }
    }
    // A node ends by a signal or --duration: the dashboard ends with it.
    drop(driver);
    drop(dashboard);
    status
}

/// Read and check the mapping, its topics resolved in the node's namespace
/// and remapped; print its problems.
fn load_map(path: Option<&PathBuf>, model: &Model, names: &Names) -> Option<Map> {
    let (name, text) = match path {
        Some(p) => match std::fs::read_to_string(p) {
            Ok(t) => (p.display().to_string(), t),
            Err(e) => {
                eprintln!("error: cannot read `{}`: {e}", p.display());
                return None;
            }
        },
        None => ("ros/map.toml (built in)".to_string(), map::DEFAULT.to_string()),
    };
    let mut sources = SourceMap::default();
    let (map, diags) = map::load(&name, &text, model, &mut sources);
    // One misspelt channel is met once per output that names it: said once.
    let mut shown = Vec::new();
    for d in &diags {
        if shown.contains(&d) {
            continue;
        }
        shown.push(d);
        eprintln!("{}", render::human(d, &sources));
    }
    map.map(|m| m.resolved(names))
}

/// A usage error, said.
fn usage(e: &str) -> Status {
    eprintln!("error: {e}");
    Status::Usage
}
