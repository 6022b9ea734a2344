//! The zenoh backend of `appraise ros` (rmw_zenoh's keys): one session,
//! the liveliness tokens that make the node and its endpoints visible to
//! ROS 2 tools, a subscription per topic, and the three publications, as a
//! [`Transport`]. Everything is polled from the tick loop: subscribers
//! queue samples in zenoh's own FIFO handlers, so no thread of ours waits.
//!
//! Transient-local topics (`/tf_static`, a person's `face_id`) are
//! subscribed as rmw_zenoh subscribes to them: zenoh-ext's advanced
//! subscriber, which queries the publishers' caches (rmw_zenoh's advanced
//! publishers keep one for each transient-local topic) for what was
//! published before it came, late publishers included.

use std::collections::HashMap;

use zenoh::Wait as _;
use zenoh::handlers::FifoChannelHandler;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::sample::Sample;
use zenoh_ext::{AdvancedSubscriber, AdvancedSubscriberBuilderExt as _, HistoryConfig};

use super::keys::{self, Entity, NodeName, Scheme};
use super::map::Map;
use super::msgs::{self, Expression, StringMsg};
use super::people::Event;
use super::transport::{Kind, Qos, Text, Transport};
use super::typehash;

/// How to reach the ROS 2 graph.
#[derive(Debug, Clone)]
pub struct NodeConfig {
    /// ROS domain id.
    pub domain: u32,
    /// Node namespace (`/` for none).
    pub namespace: String,
    /// Node name.
    pub name: String,
    /// Key scheme of the peers.
    pub scheme: Scheme,
    /// Endpoints to connect to (rmw_zenohd: `tcp/127.0.0.1:7447`).
    pub connect: Vec<String>,
    /// Endpoints to listen on (none by default).
    pub listen: Vec<String>,
    /// Multicast scouting (off unless asked for, as in rmw_zenoh).
    pub scouting: bool,
}

/// A subscription: a plain one, or for a latched topic one that also
/// fetches the publishers' caches.
enum Receiver {
    Plain(Subscriber<FifoChannelHandler<Sample>>),
    Latched(AdvancedSubscriber<FifoChannelHandler<Sample>>),
}

impl Receiver {
    fn try_recv(&self) -> Option<Sample> {
        let handler: &FifoChannelHandler<Sample> = match self {
            Receiver::Plain(s) => s,
            Receiver::Latched(s) => s,
        };
        handler.try_recv().ok().flatten()
    }
}

struct Sub {
    kind: Kind,
    sub: Receiver,
    _token: LivelinessToken,
}

struct Pub {
    publisher: Publisher<'static>,
    gid: [u8; 16],
    sequence: i64,
    _token: LivelinessToken,
}

/// The participant.
pub struct Node {
    session: zenoh::Session,
    name: NodeName,
    scheme: Scheme,
    next_id: u32,
    subs: HashMap<String, Sub>,
    expression: Pub,
    actions: Pub,
    trace: Pub,
    partner: Pub,
    _node_token: LivelinessToken,
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// `pkg/msg/Name`'s DDS name and type hash (the scheme's).
fn type_of(scheme: Scheme, ty: &str) -> (String, String) {
    let hash = match scheme {
        Scheme::Humble => keys::NO_TYPE_HASH.to_string(),
        _ => typehash::rihs01(ty).unwrap_or_else(|_| keys::NO_TYPE_HASH.to_string()),
    };
    (typehash::dds_name(ty), hash)
}

impl Node {
    /// Open the session and declare the node, its publishers and its fixed
    /// subscriptions.
    pub fn open(cfg: &NodeConfig, map: &Map) -> Result<Node, String> {
        let mut config = zenoh::Config::default();
        let list = |v: &[String]| json5_list(v);
        config.insert_json5("mode", "\"peer\"").map_err(err)?;
        config
            .insert_json5("connect/endpoints", &list(&cfg.connect))
            .map_err(err)?;
        config
            .insert_json5("listen/endpoints", &list(&cfg.listen))
            .map_err(err)?;
        let scouting = if cfg.scouting { "true" } else { "false" };
        config
            .insert_json5("scouting/multicast/enabled", scouting)
            .map_err(err)?;
        // As rmw_zenoh's session config: samples carry timestamps, which
        // the advanced (latched) subscriptions order by.
        config.insert_json5("timestamping/enabled", "true").map_err(err)?;
        let session = zenoh::open(config).wait().map_err(err)?;
        let name = NodeName {
            domain: cfg.domain,
            zid: session.zid().to_string(),
            node_id: 0,
            namespace: cfg.namespace.clone(),
            name: cfg.name.clone(),
        };
        let node_token = session
            .liveliness()
            .declare_token(keys::liveliness(&name, 0, Entity::Node, None))
            .wait()
            .map_err(err)?;
        let mut next_id = 1;
        let mut publisher = |topic: &str, ty: &str| -> Result<Pub, String> {
            let (dds, hash) = type_of(cfg.scheme, ty);
            let id = next_id;
            next_id += 1;
            let token_key = keys::liveliness(&name, id, Entity::Publisher, Some((topic, &dds, &hash)));
            let _token = session
                .liveliness()
                .declare_token(token_key.clone())
                .wait()
                .map_err(err)?;
            let key = keys::data_key(cfg.scheme, cfg.domain, topic, &dds, &hash);
            let publisher = session.declare_publisher(key).wait().map_err(err)?;
            Ok(Pub {
                publisher,
                gid: keys::gid(&token_key),
                sequence: 0,
                _token,
            })
        };
        let expression = publisher(&map.expression_out, "hri_msgs/msg/Expression")?;
        let actions = publisher(&map.actions_out, "std_msgs/msg/String")?;
        let trace = publisher(&map.trace_out, "std_msgs/msg/String")?;
        // Volatile on zenoh (DDS latches it): sent on each change.
        let partner = publisher(&map.partner_out, "std_msgs/msg/String")?;
        Ok(Node {
            session,
            name,
            scheme: cfg.scheme,
            next_id,
            subs: HashMap::new(),
            expression,
            actions,
            trace,
            partner,
            _node_token: node_token,
        })
    }

    /// The zenoh session id.
    pub fn zid(&self) -> &str {
        &self.name.zid
    }

    fn put(scheme: Scheme, p: &mut Pub, payload: Vec<u8>, now_ns: i64) -> Result<(), String> {
        p.sequence += 1;
        let put = p.publisher.put(payload);
        // zenoh-bridge-ros2dds carries no attachment; rmw_zenoh drops
        // samples without one.
        let put = match scheme {
            Scheme::Bridge => put,
            _ => put.attachment(keys::attachment(p.sequence, now_ns, &p.gid)),
        };
        put.wait().map_err(err)
    }

    /// Text as a std_msgs/String sample.
    fn put_text(scheme: Scheme, p: &mut Pub, text: &str, now_ns: i64) -> Result<(), String> {
        let m = StringMsg { data: text.to_string() };
        Self::put(scheme, p, msgs::encode(&m), now_ns)
    }
}

impl Transport for Node {
    fn describe(&self) -> String {
        format!("zenoh id {}", self.name.zid)
    }

    fn reaches_anyone(&self) -> Option<bool> {
        let info = self.session.info();
        let routers = info.routers_zid().wait().count();
        Some(routers > 0 || info.peers_zid().wait().count() > 0)
    }

    fn subscribe(&mut self, topic: &str, kind: &Kind, qos: Qos) -> Result<(), String> {
        let (dds, hash) = type_of(self.scheme, kind.type_name());
        let id = self.next_id;
        self.next_id += 1;
        // zenoh matches no QoS: only durability matters (latched topics
        // are read with history).
        let latched = qos.latched();
        let qos = if latched { keys::LATCHED_QOS } else { keys::DEFAULT_QOS };
        let token = keys::liveliness_with(&self.name, id, Entity::Subscription, Some((topic, &dds, &hash)), qos);
        let _token = self.session.liveliness().declare_token(token).wait().map_err(err)?;
        let key = keys::subscription_key(self.scheme, self.name.domain, topic, &dds);
        let subscriber = self.session.declare_subscriber(key);
        let sub = if latched {
            let history = HistoryConfig::default().detect_late_publishers();
            Receiver::Latched(subscriber.history(history).wait().map_err(err)?)
        } else {
            Receiver::Plain(subscriber.wait().map_err(err)?)
        };
        self.subs.insert(
            topic.to_string(),
            Sub {
                kind: kind.clone(),
                sub,
                _token,
            },
        );
        Ok(())
    }

    fn unsubscribe(&mut self, topic: &str) {
        self.subs.remove(topic);
    }

    fn poll(&mut self, events: &mut Vec<Event>, problems: &mut Vec<String>) {
        for s in self.subs.values() {
            while let Some(sample) = s.sub.try_recv() {
                let payload = sample.payload().to_bytes();
                match s.kind.decode(&payload) {
                    Ok(e) => events.push(e),
                    Err(e) => problems.push(format!("{}: {}", sample.key_expr().as_str(), e.0)),
                }
            }
        }
    }

    fn publish_expression(&mut self, e: &Expression, now_ns: i64) -> Result<(), String> {
        Self::put(self.scheme, &mut self.expression, msgs::encode(e), now_ns)
    }

    fn publish_text(&mut self, which: Text, text: &str, now_ns: i64) -> Result<(), String> {
        let p = match which {
            Text::Actions => &mut self.actions,
            Text::Trace => &mut self.trace,
            Text::Partner => &mut self.partner,
        };
        Self::put_text(self.scheme, p, text, now_ns)
    }
}

/// `["a", "b"]` for zenoh's JSON5 configuration.
fn json5_list(items: &[String]) -> String {
    let quoted: Vec<String> = items
        .iter()
        .map(|i| format!("\"{}\"", i.replace('\\', "\\\\").replace('"', "\\\"")))
        .collect();
    format!("[{}]", quoted.join(", "))
}
