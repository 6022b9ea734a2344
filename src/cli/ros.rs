//! `appraise ros`: the engine as a ROS 2 node, beside a robot on DDS (the
//! default middleware) or rmw_zenoh (or behind zenoh-bridge-ros2dds).
//! REP-155 percepts in, the robot's expression, its BML actions and the
//! trace out; the node is a port of the host's driver, on the wall clock,
//! with the live time model of `run`.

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
use crate::ros::dds::{DdsConfig, DdsNode};
use crate::ros::keys::Scheme;
use crate::ros::map::{self, Map};
use crate::ros::msgs::{Expression, Header, Time};
use crate::ros::node::{Node, NodeConfig};
use crate::ros::people::{Event, People};
use crate::ros::transport::{Follower, Text, Transport};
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

/// A ROS 2 middleware.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Rmw {
    /// DDS, as rmw_fastrtps_cpp and rmw_cyclonedds_cpp speak it.
    Dds,
    /// rmw_zenoh_cpp.
    Zenoh,
}

/// The middleware the flags and `RMW_IMPLEMENTATION` choose.
fn rmw(args: &Args) -> Rmw {
    args.rmw
        .unwrap_or_else(|| match std::env::var("RMW_IMPLEMENTATION").as_deref() {
            Ok("rmw_zenoh_cpp") => Rmw::Zenoh,
            _ => Rmw::Dds,
        })
}

/// The domain id: `--domain`, else `ROS_DOMAIN_ID`, else 0.
fn domain(args: &Args) -> Result<u32, String> {
    let id = match (args.domain, std::env::var("ROS_DOMAIN_ID")) {
        (Some(d), _) => d,
        (None, Ok(v)) if !v.trim().is_empty() => v
            .trim()
            .parse()
            .map_err(|_| format!("ROS_DOMAIN_ID=`{v}` is not a domain id (0 to 232)"))?,
        _ => 0,
    };
    // DDS maps a domain to UDP ports: 232 is the last that fits.
    if id > 232 {
        return Err(format!("domain {id} is out of range: ROS 2 domain ids are 0 to 232"));
    }
    Ok(id)
}

/// `--localhost-only` or the environment's way of saying it.
fn localhost_only(args: &Args) -> bool {
    args.localhost_only
        || std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE").is_ok_and(|v| v.eq_ignore_ascii_case("LOCALHOST"))
        || std::env::var("ROS_LOCALHOST_ONLY").is_ok_and(|v| v == "1")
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
        session: match (args.serve.serve.is_some(), args.why) {
            (false, false) => Session::new(&model, args.tick_rate, args.seed),
            _ => Session::new(&model, args.tick_rate, args.seed).explaining(),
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
    domain(args)?;
    if rmw(args) == Rmw::Dds {
        let zenoh_only = [
            (!args.connect.is_empty(), "--connect"),
            (!args.listen.is_empty(), "--listen"),
            (args.scouting, "--scouting"),
            (args.humble, "--humble"),
            (args.bridge, "--bridge"),
        ];
        if let Some((_, flag)) = zenoh_only.iter().find(|(set, _)| *set) {
            return Err(format!(
                "`{flag}` is a zenoh flag, and the middleware is DDS: add `--rmw zenoh` (or set RMW_IMPLEMENTATION=rmw_zenoh_cpp)"
            ));
        }
    } else if args.localhost_only {
        return Err(
            "`--localhost-only` is a DDS flag: zenoh listens and connects where `--listen` and `--connect` say".into(),
        );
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
    let domain = domain(args).unwrap_or(0);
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
    node: Box<dyn Transport>,
    /// The subscriptions, kept to what the mapping and the people ask for.
    follower: Follower,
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
    /// `--why`: trace lines carry their explanation.
    why: bool,
}

impl RosPort {
    /// Join the graph on the chosen middleware, subscribe, open the trace
    /// file.
    fn open(args: &Args, map: Map, model: &Arc<Model>) -> Result<RosPort, Status> {
        let config = node_config(args);
        let node: Box<dyn Transport> = match rmw(args) {
            Rmw::Zenoh => Box::new(Node::open(&config, &map).map_err(|e| {
                eprintln!("error: cannot open the zenoh session: {e}");
                Status::Usage
            })?),
            Rmw::Dds => {
                let dds = DdsConfig {
                    domain: u16::try_from(config.domain).unwrap_or(0),
                    namespace: config.namespace.clone(),
                    name: config.name.clone(),
                    localhost_only: localhost_only(args),
                };
                Box::new(DdsNode::open(&dds, &map).map_err(|e| {
                    eprintln!("error: cannot join DDS domain {}: {e}", dds.domain);
                    Status::Usage
                })?)
            }
        };
        eprintln!(
            "ros: node `{}` in domain {}, {}",
            args.name,
            config.domain,
            node.describe()
        );
        let trace = match &args.trace {
            Some(p) => Some(BufWriter::new(File::create(p).map_err(|e| {
                eprintln!("error: cannot create `{}`: {e}", p.display());
                Status::Usage
            })?)),
            None => None,
        };
        let mut port = RosPort {
            node,
            follower: Follower::default(),
            people: People::new(map.clone(), Arc::clone(model)),
            map_path: args.map.clone(),
            map,
            trace,
            writer: TickWriter::new(Some((xml::Dialect::Bml, false)), Some(TraceKind::Json)),
            action: Vec::new(),
            line: Vec::new(),
            why: args.why,
        };
        port.follow();
        Ok(port)
    }

    /// Subscriptions to what the mapping and the people tracked now ask for.
    fn follow(&mut self) {
        if let Err(e) = self.follower.follow(self.node.as_mut(), &self.people) {
            eprintln!("ros: {e}");
        }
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
        // Explained for the dashboard alone, the trace says nothing of why.
        let why = if self.why { done.why } else { None };
        let done = Ticked {
            resync: false,
            why,
            ..done
        };
        self.writer
            .write(&done, None, &mut self.action, &mut self.line)
            .map_err(|e| e.to_string())?;
        if !self.action.is_empty() {
            let doc = String::from_utf8_lossy(&self.action).trim_end().to_string();
            self.node.publish_text(Text::Actions, &doc, now_ns)?;
        }
        if let Some(w) = self.trace.as_mut() {
            w.write_all(&self.line).map_err(|e| e.to_string())?;
        }
        let line = String::from_utf8_lossy(&self.line).trim_end().to_string();
        self.node.publish_text(Text::Trace, &line, now_ns)?;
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
        let (mut events, mut problems) = (Vec::new(), Vec::new());
        self.node.poll(&mut events, &mut problems);
        for p in problems {
            eprintln!("ros: {p}");
        }
        let mut values = Vec::new();
        for event in events {
            let follows = matches!(event, Event::Persons(_) | Event::Faces(_) | Event::Bodies(_));
            values.extend(self.people.apply(event));
            if follows {
                self.follow();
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
        // The edited mapping may name other topics.
        self.follow();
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
