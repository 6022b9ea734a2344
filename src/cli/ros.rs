//! `appraise ros`: the engine as a ROS 2 node, beside a robot whose nodes
//! run rmw_zenoh (or behind zenoh-bridge-ros2dds). REP-155 percepts in,
//! the robot's expression, its BML actions and the trace out; the tick
//! loop runs here, on the wall clock, with the live time model of `run`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::SystemTime;

use super::drive::{Driver, Input, Mode, Outputs, Port, Sinks, TimeSource};
use super::live::Dashboard;
use super::summary::Summary;
use super::{ProfileArg, Status, load_model_saying};
use crate::diag::render;
use crate::engine::Slot;
use crate::model::{ChannelId, Model};
use crate::output::tick::{TickWriter, TraceKind};
use crate::output::{report, xml};
use crate::replay::{Session, Ticked};
use crate::ros::keys::Scheme;
use crate::ros::map::{self, Map};
use crate::ros::msgs::{Expression, Header, Time};
use crate::ros::node::{Node, NodeConfig};
use crate::ros::people::{Event, People};
use crate::source::SourceMap;

/// Arguments of `ros`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    profile: ProfileArg,
    /// The mapping from REP-155 topics to the profile's channels (default:
    /// the shipped `ros/map.toml`).
    #[arg(long, value_name = "FILE")]
    map: Option<PathBuf>,
    /// A zenoh endpoint to connect to (repeatable; default rmw_zenohd's
    /// `tcp/127.0.0.1:7447`).
    #[arg(long, value_name = "ENDPOINT")]
    connect: Vec<String>,
    /// A zenoh endpoint to listen on (repeatable; none by default).
    #[arg(long, value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// Find peers by multicast scouting (off by default, as in rmw_zenoh).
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
    /// Peers run ROS 2 Humble's rmw_zenoh (no type hashes in keys).
    #[arg(long, conflicts_with = "bridge")]
    humble: bool,
    /// Peers are DDS nodes behind zenoh-bridge-ros2dds (keys are the topic
    /// names; no attachments).
    #[arg(long)]
    bridge: bool,
    /// Ticks per second.
    #[arg(long, default_value_t = 10.0, value_name = "HZ")]
    tick_rate: f64,
    /// Also write the trace (JSON Lines) to FILE.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// Seed of the behaviour choice.
    #[arg(long, default_value_t = 0)]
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
}

/// Run `ros`.
pub fn run(args: &Args) -> Status {
    if let Err(e) = check(args) {
        eprintln!("error: {e}");
        return Status::Usage;
    }
    let (loaded, model) = match load_model_saying(args.profile.profile.as_deref(), !args.quiet) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let Some(map) = load_map(args.map.as_ref(), &model) else {
        return Status::Failure;
    };
    let watch = match super::watch::start_for(&loaded.origin, args.watch) {
        Ok(w) => w,
        Err(status) => return status,
    };
    // The dashboard's face shows what the node publishes.
    let expressions = crate::expression::Expressions::from_table(map.expressions_out.clone());
    let port = match RosPort::open(args, map, &model) {
        Ok(p) => p,
        Err(s) => return s,
    };
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed));
    }
    let label = loaded.origin.to_string();
    #[cfg_attr(not(feature = "serve"), allow(unused_mut))]
    let mut dashboard = match Dashboard::start(&args.serve, &model, &label, xml::Dialect::Bml, &args.name, expressions)
    {
        Ok(d) => d,
        Err(s) => return s,
    };
    let mut driver = Driver {
        // Explained for the dashboard, which says each tick in sentences.
        session: match args.serve.serve {
            Some(_) => Session::new(&model, args.tick_rate, args.seed).explaining(),
            None => Session::new(&model, args.tick_rate, args.seed),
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

/// The flags that need more than clap's checks.
fn check(args: &Args) -> Result<(), String> {
    if !(args.tick_rate.is_finite() && args.tick_rate > 0.0 && args.tick_rate <= 1000.0) {
        return Err(format!(
            "--tick-rate must be a number of ticks per second in (0, 1000], not {}",
            args.tick_rate
        ));
    }
    ros_names(&args.namespace, &args.name)
}

/// The zenoh session's configuration from the flags and `ROS_DOMAIN_ID`.
fn node_config(args: &Args) -> NodeConfig {
    let scheme = match (args.humble, args.bridge) {
        (true, _) => Scheme::Humble,
        (_, true) => Scheme::Bridge,
        _ => Scheme::RmwZenoh,
    };
    let domain = args
        .domain
        .or_else(|| std::env::var("ROS_DOMAIN_ID").ok().and_then(|d| d.parse().ok()))
        .unwrap_or(0);
    let connect = if args.connect.is_empty() && args.listen.is_empty() {
        vec!["tcp/127.0.0.1:7447".to_string()]
    } else {
        args.connect.clone()
    };
    NodeConfig {
        domain,
        namespace: args.namespace.clone(),
        name: args.name.clone(),
        scheme,
        connect,
        listen: args.listen.clone(),
        scouting: args.scouting,
    }
}

/// A namespace is `/` or `/a/b` and a node name a word, as ROS 2 names are.
fn ros_names(namespace: &str, name: &str) -> Result<(), String> {
    let word = |w: &str| {
        w.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && w.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if !word(name) {
        return Err(format!(
            "--name `{name}` is not a ROS 2 node name (letters, digits and `_`, not first a digit)"
        ));
    }
    let ns_ok = namespace == "/"
        || (namespace.starts_with('/') && !namespace.ends_with('/') && namespace[1..].split('/').all(word));
    if !ns_ok {
        return Err(format!(
            "--namespace `{namespace}` is not a ROS 2 namespace (`/` or `/robot/arm`)"
        ));
    }
    Ok(())
}

/// Read and check the mapping; print its problems.
fn load_map(path: Option<&PathBuf>, model: &Model) -> Option<Map> {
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
    for d in &diags {
        eprintln!("{}", render::human(d, &sources));
    }
    map
}

/// The node as the driver's port: REP-155 messages in as channel values,
/// each tick out as the expression, the BML action and the trace line.
struct RosPort {
    node: Node,
    people: People,
    /// The mapping file (`None`: the built-in one), read again on a reload.
    map_path: Option<PathBuf>,
    map: Map,
    trace: Option<BufWriter<File>>,
    /// How a tick is written: BML actions, the JSON trace line.
    writer: TickWriter,
    /// The action document being written.
    action: Vec<u8>,
    /// The trace line being written.
    line: Vec<u8>,
}

impl RosPort {
    /// Open the zenoh session and the trace file.
    fn open(args: &Args, map: Map, model: &Arc<Model>) -> Result<RosPort, Status> {
        let config = node_config(args);
        let node = Node::open(&config, &map).map_err(|e| {
            eprintln!("error: cannot open the zenoh session: {e}");
            Status::Usage
        })?;
        eprintln!(
            "ros: node `{}` in domain {}, zenoh id {}",
            args.name,
            config.domain,
            node.zid()
        );
        let trace = match &args.trace {
            Some(p) => Some(BufWriter::new(File::create(p).map_err(|e| {
                eprintln!("error: cannot create `{}`: {e}", p.display());
                Status::Usage
            })?)),
            None => None,
        };
        Ok(RosPort {
            node,
            people: People::new(map.clone(), Arc::clone(model)),
            map_path: args.map.clone(),
            map,
            trace,
            writer: TickWriter::new(Some((xml::Dialect::Bml, false)), Some(TraceKind::Json)),
            action: Vec::new(),
            line: Vec::new(),
        })
    }

    /// Publish one tick: its action, its trace line (and write it to the
    /// file), the expression.
    fn publish(&mut self, done: Ticked<'_>) -> Result<(), String> {
        let (model, t) = (done.model, done.tick);
        let now_ns = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX));
        self.action.clear();
        self.line.clear();
        // The node's session ticks on the wall clock: no resynchronisation
        // to mark.
        let done = Ticked { resync: false, ..done };
        self.writer
            .write(&done, None, &mut self.action, &mut self.line)
            .map_err(|e| e.to_string())?;
        if !self.action.is_empty() {
            let doc = String::from_utf8_lossy(&self.action).trim_end().to_string();
            self.node.publish_action(&doc, now_ns)?;
        }
        if let Some(w) = self.trace.as_mut() {
            w.write_all(&self.line).map_err(|e| e.to_string())?;
        }
        let line = String::from_utf8_lossy(&self.line).trim_end().to_string();
        self.node.publish_trace(&line, now_ns)?;
        let word = model.space.name(t.emotion.emotion);
        let expression = Expression {
            header: Header {
                stamp: Time::from_secs(now_ns as f64 / 1e9),
                frame_id: String::new(),
            },
            expression: self
                .map
                .expressions_out
                .get(word)
                .cloned()
                .unwrap_or_else(|| "neutral".to_string()),
            valence: t.valence as f32,
            arousal: t.arousal as f32,
            confidence: t.emotion.radius().min(1.0) as f32,
        };
        self.node.publish_expression(&expression, now_ns)
    }
}

impl Port for RosPort {
    fn poll(&mut self) -> Vec<(ChannelId, Slot)> {
        let (events, problems) = self.node.poll();
        for p in problems {
            eprintln!("ros: {p}");
        }
        let mut values = Vec::new();
        for event in events {
            let follows = matches!(event, Event::Persons(_) | Event::Faces(_) | Event::Bodies(_));
            values.extend(self.people.apply(event));
            if follows {
                if let Err(e) = self.node.follow(&self.people) {
                    eprintln!("ros: {e}");
                }
            }
        }
        values
    }

    /// The mapping is read again and checked against the new profile; both
    /// are swapped in together, or neither.
    fn reload(&mut self, model: &Arc<Model>) -> Result<(), String> {
        let Some(map) = load_map(self.map_path.as_ref(), model) else {
            return Err("the edited profile is clean, but the ROS mapping does not fit it (its errors are on stderr): still running the last good one\n".into());
        };
        self.people.remap(map.clone(), Arc::clone(model));
        self.map = map;
        Ok(())
    }

    fn tick(&mut self, done: Ticked<'_>) {
        if let Err(e) = self.publish(done) {
            eprintln!("error: {e}");
        }
    }
}

impl Drop for RosPort {
    fn drop(&mut self) {
        if let Some(t) = self.trace.as_mut() {
            let _ = t.flush();
        }
    }
}
