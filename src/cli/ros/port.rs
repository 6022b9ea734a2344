//! The node as the driver's port: the chosen middleware behind the
//! transport seam, the people it reports, and each tick published.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};

use super::flags::{Rmw, localhost_only, node_config, rmw};
use super::{Args, load_map, names_of};
use crate::cli::Status;
use crate::cli::drive::Port;
use crate::cli::rescue::Saved;
use crate::engine::Slot;
use crate::model::{ChannelId, Model};
use crate::output::tick::{TickWriter, TraceKind};
use crate::output::xml;
use crate::replay::Ticked;
use crate::ros::address;
use crate::ros::dds::{DdsConfig, DdsNode};
use crate::ros::face::Steady;
use crate::ros::map::Map;
use crate::ros::msgs::{Expression, Header, Time};
use crate::ros::names::Names;
use crate::ros::node::Node;
use crate::ros::params::{ParamValue, Params};
use crate::ros::people::{Event, People};
use crate::ros::simclock::SimClock;
use crate::ros::transport::{Follower, Text, Transport};

/// The node as the driver's port: REP-155 messages in as channel values,
/// each tick out as the expression, the BML action and the trace line.
pub(super) struct RosPort {
    node: Box<dyn Transport>,
    /// The subscriptions, kept to what the mapping and the people ask for.
    follower: Follower,
    people: People,
    /// The mapping file (`None`: the built-in one), read again on a reload.
    map_path: Option<PathBuf>,
    map: Map,
    /// The node's names, which a reloaded mapping's topics resolve in.
    names: Names,
    /// `--trace FILE`: each line flushed as it is written (a node is live).
    trace: Option<Saved>,
    /// How a tick is written: BML actions, the JSON trace line.
    writer: TickWriter,
    /// The action document being written.
    action: Vec<u8>,
    /// The trace line being written.
    line: Vec<u8>,
    /// `--why`: trace lines carry their explanation.
    why: bool,
    /// Where the node connects and listens, for the warning below.
    endpoints: String,
    /// When the node opened: a node that reaches nobody for [`ALONE_AFTER`]
    /// says so (a router not started is the usual mistake).
    opened: Instant,
    /// Whether that was said, and whether someone was reached since.
    alone_said: bool,
    reached: bool,
    /// The published expression, held and neutral when weak.
    face: Steady,
    /// The partner last published (`None`: not yet published).
    partner_said: Option<Option<String>>,
    /// The node's parameters (`ros2 param`).
    params: Params,
    /// ROS time from `/clock` (`use_sim_time`), shared with the tick loop.
    sim: Option<Arc<SimClock>>,
}

/// rcl_interfaces/Log's levels.
const INFO: u8 = 20;
const WARN: u8 = 30;
const ERROR: u8 = 40;

/// The actions' dialects, by the `dialect` parameter's value.
fn dialect_of(name: &str) -> Option<xml::Dialect> {
    match name {
        "bml" => Some(xml::Dialect::Bml),
        "robin" => Some(xml::Dialect::Robin),
        _ => None,
    }
}

/// The parameters `ros2 param` shows: the live ones (`trace`, `dialect`)
/// and the settings fixed at start, read-only.
fn params_of(args: &Args) -> Params {
    let mut p = Params::default();
    let text = |v: &Option<PathBuf>| ParamValue::Text(v.as_ref().map(|p| p.display().to_string()).unwrap_or_default());
    p.fixed("tick_rate", ParamValue::Double(args.tick_rate), "ticks per second");
    p.fixed(
        "use_sim_time",
        ParamValue::Bool(args.use_sim_time),
        "ROS time from /clock",
    );
    p.fixed(
        "seed",
        ParamValue::Int(i64::try_from(args.seed).unwrap_or(i64::MAX)),
        "seed of the behaviour choice",
    );
    p.fixed("why", ParamValue::Bool(args.why), "trace lines carry their explanation");
    p.fixed("map", text(&args.map), "the REP-155 mapping (empty: the shipped one)");
    p.fixed(
        "profile",
        text(&args.profile.profile),
        "the profile directory (empty: the default)",
    );
    p.fixed(
        "watch",
        ParamValue::Bool(args.watch),
        "reload the profile when it changes",
    );
    p.live(
        "trace",
        text(&args.trace),
        "also write the trace to this file (empty: none)",
        |v| match v {
            ParamValue::Text(_) => Ok(()),
            _ => Err("a path".into()),
        },
    );
    p.live(
        "dialect",
        ParamValue::Text("bml".into()),
        "the actions' XML: bml or robin",
        |v| match v {
            ParamValue::Text(t) if dialect_of(t).is_some() => Ok(()),
            _ => Err("`bml` or `robin`".into()),
        },
    );
    p
}

/// The wall clock in nanoseconds since the epoch (ROS time).
fn wall_ns() -> i64 {
    SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}

/// How long a node may reach nobody before it says so.
const ALONE_AFTER: Duration = Duration::from_secs(2);

impl RosPort {
    /// Join the graph on the chosen middleware, subscribe, open the trace
    /// file.
    pub(super) fn open(
        args: &Args,
        map: Map,
        model: &Arc<Model>,
        sim: Option<Arc<SimClock>>,
    ) -> Result<RosPort, Status> {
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
        // `--ros-args --log-level warn` (and above): no start-up line.
        let info = !matches!(args.log_level.as_deref(), Some("warn" | "error" | "fatal" | "none"));
        if info {
            eprintln!(
                "ros: node `{}` in domain {}, {}",
                args.name,
                config.domain,
                node.describe()
            );
        }
        let trace = match &args.trace {
            Some(p) => Some(Saved::create(p)?),
            None => None,
        };
        let map_hold = (map.expression_hold_s, map.neutral_below);
        let mut port = RosPort {
            node,
            follower: Follower::default(),
            people: People::new(map.clone(), Arc::clone(model)),
            map_path: args.map.clone(),
            map,
            names: names_of(args),
            trace,
            writer: TickWriter::new(Some((xml::Dialect::Bml, false)), Some(TraceKind::Json)),
            action: Vec::new(),
            line: Vec::new(),
            why: args.why,
            endpoints: format!(
                "connecting to {}, listening on {}",
                list(&config.connect),
                list(&config.listen)
            ),
            opened: Instant::now(),
            alone_said: false,
            reached: false,
            face: Steady::new(map_hold.0, map_hold.1),
            partner_said: None,
            params: params_of(args),
            sim,
        };
        if port.sim.is_some() {
            port.follower.clock = Some("/clock".to_string());
        }
        port.follow();
        Ok(port)
    }

    /// Subscriptions to what the mapping and the people tracked now ask for.
    /// Say once that the node reaches no router or peer yet, and once that
    /// it does after that.
    fn say_whether_alone(&mut self) {
        if self.reached {
            return;
        }
        match self.node.reaches_anyone() {
            Some(false) if !self.alone_said && self.opened.elapsed() >= ALONE_AFTER => {
                eprintln!(
                    "ros: no zenoh router or peer reached after {} s ({}): is `rmw_zenohd` running? still trying",
                    ALONE_AFTER.as_secs(),
                    self.endpoints
                );
                self.alone_said = true;
            }
            Some(false) => {}
            Some(true) => {
                if self.alone_said {
                    eprintln!("ros: reached a zenoh router or peer");
                }
                self.reached = true;
            }
            // The middleware cannot tell: nothing to say.
            None => self.reached = true,
        }
    }

    fn follow(&mut self) {
        if let Err(e) = self.follower.follow(self.node.as_mut(), &self.people) {
            self.say(WARN, &e);
        }
    }

    /// A line on stderr and on `/rosout`.
    fn say(&mut self, level: u8, text: &str) {
        eprintln!("ros: {text}");
        let now = self.ros_now();
        self.node.log(level, text, now);
    }

    /// ROS time: `/clock`'s with `use_sim_time`, else the wall clock's.
    fn ros_now(&self) -> i64 {
        self.sim.as_ref().map_or_else(wall_ns, |s| s.ros_ns())
    }

    /// Apply what `ros2 param set` changed.
    fn parameters(&mut self) {
        let mut changed = Vec::new();
        self.node.serve_parameters(&mut self.params, &mut changed);
        for name in changed {
            let value = self.params.get(&name).map(|p| p.value.clone());
            match (name.as_str(), value) {
                ("dialect", Some(ParamValue::Text(d))) => {
                    if let Some(d) = dialect_of(&d) {
                        self.writer = TickWriter::new(Some((d, false)), Some(TraceKind::Json));
                    }
                }
                ("trace", Some(ParamValue::Text(path))) => {
                    if let Some(w) = self.trace.as_mut() {
                        let _ = w.flush();
                    }
                    self.trace = None;
                    if !path.is_empty() {
                        // Saved::create says why it cannot, on stderr.
                        self.trace = Saved::create(std::path::Path::new(&path)).ok();
                    }
                }
                _ => {}
            }
            self.say(INFO, &format!("parameter `{name}` set"));
        }
    }

    /// Publish one tick: its action, its trace line (and write it to the
    /// file), the expression.
    fn publish(&mut self, done: Ticked<'_>) -> Result<(), String> {
        let (model, t) = (done.model, done.tick);
        let now_ns = self.ros_now();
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
        let partner = self.people.partner().map(str::to_string);
        if self.partner_said.as_ref() != Some(&partner) {
            self.node
                .publish_text(Text::Partner, partner.as_deref().unwrap_or(""), now_ns)?;
            self.partner_said = Some(partner.clone());
        }
        if !self.action.is_empty() {
            let doc = String::from_utf8_lossy(&self.action).trim_end().to_string();
            // Addressed to the partner's frame, for a gaze controller.
            let doc = match &partner {
                Some(p) => address::with_gaze(&doc, &self.map.person_frame.replace("{id}", p)),
                None => doc,
            };
            self.node.publish_text(Text::Actions, &doc, now_ns)?;
        }
        if let Some(w) = self.trace.as_mut() {
            w.write_all(&self.line)
                .and_then(|()| w.flush())
                .map_err(|e| e.to_string())?;
        }
        let line = String::from_utf8_lossy(&self.line).trim_end().to_string();
        self.node.publish_text(Text::Trace, &line, now_ns)?;
        let word = model.space().name(t.emotion.emotion);
        let intensity = t.emotion.radius();
        let mapped = self.map.expressions_out.get(word).map_or("neutral", String::as_str);
        let shown = self.face.show(mapped, intensity, t.t).to_string();
        let expression = Expression {
            header: Header {
                stamp: Time::from_secs(now_ns as f64 / 1e9),
                frame_id: String::new(),
            },
            expression: shown,
            valence: t.valence as f32,
            arousal: t.arousal as f32,
            confidence: intensity.min(1.0) as f32,
        };
        self.node.publish_expression(&expression, now_ns)
    }
}

impl Port for RosPort {
    fn poll(&mut self) -> Vec<(ChannelId, Slot)> {
        self.say_whether_alone();
        let (mut events, mut problems) = (Vec::new(), Vec::new());
        self.node.poll(&mut events, &mut problems);
        for p in problems {
            self.say(WARN, &p);
        }
        self.parameters();
        // ROS time first: what follows is aged by it.
        for e in &events {
            if let (Event::Clock(ns), Some(sim)) = (e, &self.sim) {
                sim.set(*ns);
            }
        }
        // Lists not repeated are forgotten, stale frames age out.
        let before = tracked_counts(&self.people);
        let mut values = self.people.at(self.ros_now());
        if tracked_counts(&self.people) != before {
            self.follow();
        }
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
        let Some(map) = load_map(self.map_path.as_ref(), model, &self.names) else {
            return Err("the edited profile is clean, but the ROS mapping does not fit it (its errors are on stderr): still running the last good one\n".into());
        };
        self.people.remap(map.clone(), Arc::clone(model));
        self.face.set(map.expression_hold_s, map.neutral_below);
        self.map = map;
        // The edited mapping may name other topics.
        self.follow();
        Ok(())
    }

    fn tick(&mut self, done: Ticked<'_>) {
        if let Err(e) = self.publish(done) {
            eprintln!("error: {e}");
            let now = self.ros_now();
            self.node.log(ERROR, &e, now);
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

/// How many persons, faces and bodies are tracked.
fn tracked_counts(people: &People) -> (usize, usize, usize) {
    let (p, f, b) = people.tracked();
    (p.len(), f.len(), b.len())
}

/// Endpoints for a message: `tcp/127.0.0.1:7447, …`, or `nothing`.
fn list(endpoints: &[String]) -> String {
    if endpoints.is_empty() {
        "nothing".to_string()
    } else {
        endpoints.join(", ")
    }
}
