//! The DDS backend of `appraise ros`: a participant on the ROS 2 default
//! middleware (what `rmw_fastrtps_cpp` and `rmw_cyclonedds_cpp` nodes
//! speak), through `ros2-client` on RustDDS, as a [`Transport`]. The node
//! announces itself and its endpoints on `ros_discovery_info`, so
//! `ros2 node list` and rclpy's graph see it with its topics' types.
//!
//! Readers take the QoS the transport seam gives (`Kind::default_qos`,
//! then the mapping's `[qos]`): best effort for the streams a tracker
//! repeats, which matches reliable and sensor-data writers alike; a
//! `Durability::Any` topic gets two readers, a transient-local one for the
//! history of latched writers and a best-effort volatile one for every
//! other. A writer whose QoS no reader of a topic can match is said once
//! per topic, with what to change. Publications never wait: a reader whose
//! queue is full loses the oldest sample (keep-last) instead of stalling
//! the tick.

use std::collections::{BTreeSet, HashMap};
use std::net::{IpAddr, Ipv4Addr};

use ros2_client::dds::rustdds::{
    DomainParticipantBuilder, DomainParticipantStatusEvent, DomainParticipantStatusListener, GUID, QosPolicies,
    StatusEvented, policy,
};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, Message as RosMessage, MessageTypeName, Name, Node as RosNode, NodeName, NodeOptions, Publisher,
    QosProfile, Subscription,
};
use serde::Serialize;
use serde::de::DeserializeOwned;

mod params;

use super::map::Map;
use super::msgs::{
    BodyPosture, Clock, EngagementLevel, Expression, Gesture, IdsList, Intent, StringMsg, TfMessage, Time,
};
use super::params::Params;
use super::people::Event;
use super::transport::{self, Kind, Message, Qos, Reliability, Text, Transport};
use super::typehash;
use params::ParamServers;

impl RosMessage for IdsList {}
impl RosMessage for Expression {}
impl RosMessage for Gesture {}
impl RosMessage for BodyPosture {}
impl RosMessage for EngagementLevel {}
impl RosMessage for StringMsg {}
impl RosMessage for TfMessage {}
impl RosMessage for Intent {}
impl RosMessage for Clock {}
impl RosMessage for LogMsg {}

/// rcl_interfaces/msg/Log, as `/rosout` carries it.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct LogMsg {
    /// When.
    pub stamp: Time,
    /// 10 debug, 20 info, 30 warn, 40 error, 50 fatal.
    pub level: u8,
    /// The logger: the node's name.
    pub name: String,
    /// The line.
    pub msg: String,
    /// Source file, function and line (none here).
    pub file: String,
    /// .
    pub function: String,
    /// .
    pub line: u32,
}

/// How to join the DDS domain.
#[derive(Debug, Clone)]
pub struct DdsConfig {
    /// ROS domain id (0–232).
    pub domain: u16,
    /// Node namespace (`/` for none).
    pub namespace: String,
    /// Node name.
    pub name: String,
    /// Discovery and traffic on loopback only (`ROS_LOCALHOST_ONLY`,
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`).
    pub localhost_only: bool,
}

/// Most samples taken from one subscription per poll: a flood on one topic
/// cannot starve the tick.
const MAX_TAKE: usize = 256;

/// Samples taken from one subscription into events.
type Drain = Box<dyn FnMut(&mut Vec<Event>, &mut Vec<String>) + Send>;

/// The ROS types of the node's endpoints.
const TYPES: [&str; 8] = [
    "hri_msgs/msg/IdsList",
    "hri_msgs/msg/Expression",
    "hri_msgs/msg/Gesture",
    "hri_msgs/msg/BodyPosture",
    "hri_msgs/msg/EngagementLevel",
    "hri_actions_msgs/msg/Intent",
    "tf2_msgs/msg/TFMessage",
    "std_msgs/msg/String",
];

/// Most topics whose incompatible writers are said (one line each).
const MAX_SAID: usize = 256;

/// The participant.
pub struct DdsNode {
    node: RosNode,
    localhost_only: bool,
    subs: HashMap<String, Drain>,
    /// Each reader's topic, for what the participant reports of it.
    readers: HashMap<GUID, String>,
    /// The participant's status events (incompatible writers).
    status: DomainParticipantStatusListener,
    /// Topics whose incompatible writer was said.
    said: BTreeSet<String>,
    expression: Publisher<Expression>,
    actions: Publisher<StringMsg>,
    trace: Publisher<StringMsg>,
    partner: Publisher<StringMsg>,
    rosout: Publisher<LogMsg>,
    params: ParamServers,
    /// The node's name, the logger's.
    logger: String,
}

fn err(e: impl std::fmt::Debug) -> String {
    format!("{e:?}")
}

/// `/a/b/c` as ros2-client's name: namespace `/a/b`, base `c`.
fn name_of(topic: &str) -> Result<Name, String> {
    let (ns, base) = topic.rsplit_once('/').unwrap_or(("", topic));
    let ns = if ns.is_empty() { "/" } else { ns };
    Name::new(ns, base).map_err(|e| format!("`{topic}` is not a ROS name: {e:?}"))
}

/// `pkg/msg/Name` as ros2-client's type name.
fn type_of(ty: &str) -> MessageTypeName {
    let mut parts = ty.split('/');
    let pkg = parts.next().unwrap_or_default();
    let name = parts.next_back().unwrap_or_default();
    MessageTypeName::new(pkg, name)
}

/// A reader's profile: `latched` picks transient-local (of a
/// `Durability::Any` pair, the transient-local reader is reliable, the
/// volatile one best effort).
fn reader_qos(q: Qos, latched: bool) -> QosProfile {
    let p = QosProfile::subscription_default().history(History::KeepLast {
        depth: usize::from(q.depth.max(1)),
    });
    let best_effort = match q.durability {
        transport::Durability::Any => !latched,
        _ => q.reliability == Reliability::BestEffort,
    };
    let p = if best_effort {
        p.reliability_best_effort()
    } else {
        p.reliability_reliable(WhenFull::Fail)
    };
    if latched {
        p.durability(Durability::TransientLocal)
    } else {
        p.durability(Durability::Volatile)
    }
}

/// What to change so that a reader matches a writer it could not.
fn advice(requested: &QosPolicies, offered: &QosPolicies) -> String {
    let reliable = |q: &QosPolicies| matches!(q.reliability(), Some(policy::Reliability::Reliable { .. }));
    let latched = |q: &QosPolicies| {
        matches!(
            q.durability(),
            Some(policy::Durability::TransientLocal | policy::Durability::Transient | policy::Durability::Persistent)
        )
    };
    let mut fixes = Vec::new();
    if reliable(requested) && !reliable(offered) {
        fixes.push("the writer is best effort: `reliability = \"best_effort\"`");
    }
    if latched(requested) && !latched(offered) {
        fixes.push("the writer is volatile: `durability = \"any\"` (or \"volatile\")");
    }
    if fixes.is_empty() {
        fixes.push("its deadline, liveliness or ownership differ");
    }
    fixes.join(", ")
}

/// Reliable keep-last, transient-local where latched (the publishers).
fn qos(latched: bool) -> QosProfile {
    let q = QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Fail)
        .history(History::KeepLast { depth: 10 });
    if latched {
        q.durability(Durability::TransientLocal)
    } else {
        q.durability(Durability::Volatile)
    }
}

impl DdsNode {
    /// Join the domain and declare the node and its publishers.
    pub fn open(cfg: &DdsConfig, map: &Map) -> Result<DdsNode, String> {
        let mut participant = DomainParticipantBuilder::new(cfg.domain);
        if cfg.localhost_only {
            participant = participant.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
        }
        // Each endpoint's USER_DATA carries its type's hash, as
        // rmw_fastrtps puts it (`typehash=RIHS01_…;`): rclpy and `ros2 topic
        // info -v` show it. Types without a vendored definition carry none.
        for ty in TYPES {
            if let Ok(hash) = typehash::rihs01(ty) {
                let user_data = format!("typehash={hash};").into_bytes();
                ros2_client::dds::rustdds::set_type_user_data(&typehash::dds_name(ty), user_data);
            }
        }
        let context = Context::from_domain_participant(participant.build().map_err(err)?).map_err(err)?;
        let name = NodeName::new(&cfg.namespace, &cfg.name).map_err(err)?;
        let status = context.domain_participant().status_listener();
        let mut node = context
            .new_node(name, NodeOptions::new().enable_rosout(false))
            .map_err(err)?;
        let topic = |node: &RosNode, topic: &str, ty: &str| {
            node.create_topic(&name_of(topic)?, type_of(ty), &qos(false))
                .map_err(err)
        };
        let t = topic(&node, &map.expression_out, "hri_msgs/msg/Expression")?;
        let expression = node.create_publisher(&t, None).map_err(err)?;
        let t = topic(&node, &map.actions_out, "std_msgs/msg/String")?;
        let actions = node.create_publisher(&t, None).map_err(err)?;
        let t = topic(&node, &map.trace_out, "std_msgs/msg/String")?;
        let trace = node.create_publisher(&t, None).map_err(err)?;
        // Latched, depth 1: a gaze controller or dialog manager that starts
        // later still learns whom the robot addresses.
        let t = node
            .create_topic(&name_of(&map.partner_out)?, type_of("std_msgs/msg/String"), &qos(true))
            .map_err(err)?;
        let latched = qos(true).history(History::KeepLast { depth: 1 });
        let partner = node.create_publisher(&t, Some(latched)).map_err(err)?;
        // As rcl's /rosout: reliable, transient-local, a deep history.
        let t = node
            .create_topic(&name_of("/rosout")?, type_of("rcl_interfaces/msg/Log"), &qos(true))
            .map_err(err)?;
        let rosout_qos = qos(true).history(History::KeepLast { depth: 100 });
        let rosout = node.create_publisher(&t, Some(rosout_qos)).map_err(err)?;
        let params = ParamServers::open(&mut node, cfg)?;
        Ok(DdsNode {
            node,
            localhost_only: cfg.localhost_only,
            subs: HashMap::new(),
            readers: HashMap::new(),
            status,
            said: BTreeSet::new(),
            expression,
            actions,
            trace,
            partner,
            rosout,
            params,
            logger: cfg.name.clone(),
        })
    }

    /// A typed subscription (two readers for `Durability::Any`) and how
    /// its samples become events.
    fn reader<M>(&mut self, topic: &str, kind: &Kind, q: Qos, wrap: fn(M) -> Message) -> Result<Drain, String>
    where
        M: RosMessage + DeserializeOwned + Send + 'static,
    {
        let durabilities: &[bool] = match q.durability {
            transport::Durability::Volatile => &[false],
            transport::Durability::TransientLocal => &[true],
            transport::Durability::Any => &[true, false],
        };
        let mut subs: Vec<Subscription<M>> = Vec::new();
        for latched in durabilities {
            let profile = reader_qos(q, *latched);
            let t = self
                .node
                .create_topic(&name_of(topic)?, type_of(kind.type_name()), &profile)
                .map_err(err)?;
            let sub: Subscription<M> = self.node.create_subscription(&t, Some(profile)).map_err(err)?;
            self.readers.insert(sub.guid(), topic.to_string());
            subs.push(sub);
        }
        let (kind, topic) = (kind.clone(), topic.to_string());
        Ok(Box::new(move |events: &mut Vec<Event>, problems: &mut Vec<String>| {
            for sub in &subs {
                for _ in 0..MAX_TAKE {
                    match sub.take() {
                        Ok(Some((m, _))) => events.extend(kind.event(wrap(m))),
                        Ok(None) => break,
                        Err(e) => {
                            problems.push(format!("{topic}: {e:?}"));
                            break;
                        }
                    }
                }
            }
        }))
    }

    /// Writers no reader of a topic can match, once per topic (of a
    /// `Durability::Any` pair, the best-effort volatile reader matches
    /// every writer, so only a real mismatch is said).
    fn incompatible(&mut self, problems: &mut Vec<String>) {
        for _ in 0..MAX_TAKE {
            let Some(event) = self.status.try_recv_status() else {
                break;
            };
            let DomainParticipantStatusEvent::RemoteWriterQosIncompatible {
                local_reader,
                requested_qos,
                offered_qos,
                ..
            } = event
            else {
                continue;
            };
            let Some(topic) = self.readers.get(&local_reader) else {
                continue;
            };
            let pair = self.readers.values().filter(|t| *t == topic).count() > 1;
            if pair || self.said.contains(topic) || self.said.len() >= MAX_SAID {
                continue;
            }
            problems.push(format!(
                "{topic}: a writer's QoS does not match appraise's reader ({}); set it in the mapping's [qos] for this topic (its pattern, for a per-id one)",
                advice(&requested_qos, &offered_qos)
            ));
            self.said.insert(topic.clone());
        }
    }
}

fn publish<M: Serialize + std::fmt::Debug>(p: &Publisher<M>, m: M) -> Result<(), String> {
    p.publish(m).map_err(|e| format!("{e:?}"))
}

impl Transport for DdsNode {
    fn describe(&self) -> String {
        let reach = if self.localhost_only { ", this machine only" } else { "" };
        format!("on DDS (RustDDS{reach})")
    }

    fn subscribe(&mut self, topic: &str, kind: &Kind, q: Qos) -> Result<(), String> {
        let drain = match kind {
            Kind::Persons | Kind::Faces | Kind::Bodies => self.reader::<IdsList>(topic, kind, q, Message::Ids)?,
            Kind::Expression(_) => self.reader::<Expression>(topic, kind, q, Message::Expression)?,
            Kind::Gesture(_) => self.reader::<Gesture>(topic, kind, q, Message::Gesture)?,
            Kind::Posture(_) => self.reader::<BodyPosture>(topic, kind, q, Message::Posture)?,
            Kind::Engagement(_) => self.reader::<EngagementLevel>(topic, kind, q, Message::Engagement)?,
            Kind::FaceOf(_) | Kind::BodyOf(_) => self.reader::<StringMsg>(topic, kind, q, Message::Text)?,
            Kind::Tf { .. } => self.reader::<TfMessage>(topic, kind, q, Message::Tf)?,
            Kind::Intent => self.reader::<Intent>(topic, kind, q, Message::Intent)?,
            Kind::Clock => self.reader::<Clock>(topic, kind, q, Message::Clock)?,
        };
        self.subs.insert(topic.to_string(), drain);
        Ok(())
    }

    fn unsubscribe(&mut self, topic: &str) {
        // Dropping the subscription disposes its DDS reader (the SEDP
        // dispose); the node's entity list forgets it too.
        self.subs.remove(topic);
        let gone: Vec<GUID> = self
            .readers
            .iter()
            .filter(|(_, t)| *t == topic)
            .map(|(g, _)| *g)
            .collect();
        for g in gone {
            self.readers.remove(&g);
            self.node.remove_reader(g.into());
        }
    }

    fn poll(&mut self, events: &mut Vec<Event>, problems: &mut Vec<String>) {
        self.incompatible(problems);
        for drain in self.subs.values_mut() {
            drain(events, problems);
        }
    }

    fn serve_parameters(&mut self, params: &mut Params, changed: &mut Vec<String>) {
        self.params.serve(params, changed);
    }

    fn log(&mut self, level: u8, text: &str, now_ns: i64) {
        let m = LogMsg {
            stamp: Time::from_nanos(now_ns),
            level,
            name: self.logger.clone(),
            msg: text.to_string(),
            file: String::new(),
            function: String::new(),
            line: 0,
        };
        // A log line lost is no reason to stop: stderr has it.
        let _ = self.rosout.publish(m);
    }

    fn publish_expression(&mut self, e: &Expression, _now_ns: i64) -> Result<(), String> {
        publish(&self.expression, e.clone())
    }

    fn publish_text(&mut self, which: Text, text: &str, _now_ns: i64) -> Result<(), String> {
        let p = match which {
            Text::Actions => &self.actions,
            Text::Trace => &self.trace,
            Text::Partner => &self.partner,
        };
        publish(p, StringMsg { data: text.to_string() })
    }
}
