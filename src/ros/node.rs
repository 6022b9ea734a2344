//! The zenoh side of `appraise ros`: one session, the liveliness tokens
//! that make the node and its endpoints visible to ROS 2 tools, a
//! subscription per topic (per-id topics follow the tracked lists), and the
//! three publications. Everything is polled from the tick loop: subscribers
//! queue samples in zenoh's own FIFO handlers, so no thread of ours waits.

use std::collections::HashMap;

use zenoh::Wait as _;
use zenoh::handlers::FifoChannelHandler;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::sample::Sample;

use super::keys::{self, Entity, NodeName, Scheme};
use super::map::Map;
use super::msgs::{self, BodyPosture, EngagementLevel, Expression, Gesture, IdsList, Intent, StringMsg, TfMessage};
use super::people::{Event, People};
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

/// What a subscription delivers.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Kind {
    Persons,
    Faces,
    Bodies,
    Expression(String),
    Gesture(String),
    Posture(String),
    Engagement(String),
    Tf,
    Intent,
}

struct Sub {
    kind: Kind,
    sub: Subscriber<FifoChannelHandler<Sample>>,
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
    fixed: Vec<Sub>,
    per_id: HashMap<String, Sub>,
    expression: Pub,
    actions: Pub,
    trace: Pub,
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
        let mut node = Node {
            session,
            name,
            scheme: cfg.scheme,
            next_id,
            fixed: Vec::new(),
            per_id: HashMap::new(),
            expression,
            actions,
            trace,
            _node_token: node_token,
        };
        let mut fixed = vec![
            node.subscribe(&map.persons_tracked, "hri_msgs/msg/IdsList", Kind::Persons)?,
            node.subscribe(&map.faces_tracked, "hri_msgs/msg/IdsList", Kind::Faces)?,
            node.subscribe(&map.bodies_tracked, "hri_msgs/msg/IdsList", Kind::Bodies)?,
            node.subscribe(&map.intents_topic, "hri_actions_msgs/msg/Intent", Kind::Intent)?,
        ];
        for t in &map.tf_topics {
            fixed.push(node.subscribe(t, "tf2_msgs/msg/TFMessage", Kind::Tf)?);
        }
        node.fixed = fixed;
        Ok(node)
    }

    /// The zenoh session id.
    pub fn zid(&self) -> &str {
        &self.name.zid
    }

    fn subscribe(&mut self, topic: &str, ty: &str, kind: Kind) -> Result<Sub, String> {
        let (dds, hash) = type_of(self.scheme, ty);
        let id = self.next_id;
        self.next_id += 1;
        let token = keys::liveliness(&self.name, id, Entity::Subscription, Some((topic, &dds, &hash)));
        let _token = self.session.liveliness().declare_token(token).wait().map_err(err)?;
        let key = keys::subscription_key(self.scheme, self.name.domain, topic, &dds);
        let sub = self.session.declare_subscriber(key).wait().map_err(err)?;
        Ok(Sub { kind, sub, _token })
    }

    /// Subscribe to the per-id topics of the ids tracked now and drop those
    /// of ids gone.
    pub fn follow(&mut self, people: &People) -> Result<(), String> {
        let map = people.map();
        let (persons, faces, bodies) = people.tracked();
        // Ids come from the network and go into key expressions: only
        // names a ROS topic may hold are followed, each on its own.
        let ok = |id: &&String| !id.is_empty() && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        let (persons, faces, bodies): (Vec<&String>, Vec<&String>, Vec<&String>) = (
            persons.iter().filter(ok).collect(),
            faces.iter().filter(ok).collect(),
            bodies.iter().filter(ok).collect(),
        );
        let mut wanted: Vec<(String, &str, Kind)> = Vec::new();
        for f in faces {
            wanted.push((
                map.expression_topic.replace("{id}", f),
                "hri_msgs/msg/Expression",
                Kind::Expression(f.clone()),
            ));
        }
        for b in bodies {
            wanted.push((
                map.gesture_topic.replace("{id}", b),
                "hri_msgs/msg/Gesture",
                Kind::Gesture(b.clone()),
            ));
            wanted.push((
                map.posture_topic.replace("{id}", b),
                "hri_msgs/msg/BodyPosture",
                Kind::Posture(b.clone()),
            ));
        }
        for p in persons {
            wanted.push((
                map.engagement_topic.replace("{id}", p),
                "hri_msgs/msg/EngagementLevel",
                Kind::Engagement(p.clone()),
            ));
        }
        self.per_id.retain(|topic, _| wanted.iter().any(|(t, ..)| t == topic));
        let mut problems = Vec::new();
        for (topic, ty, kind) in wanted {
            if !self.per_id.contains_key(&topic) {
                match self.subscribe(&topic, ty, kind) {
                    Ok(sub) => {
                        self.per_id.insert(topic, sub);
                    }
                    Err(e) => problems.push(format!("{topic}: {e}")),
                }
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.join("; "))
        }
    }

    /// Every sample waiting, as events; payloads that do not decode are
    /// returned as problems (topic: why).
    pub fn poll(&mut self) -> (Vec<Event>, Vec<String>) {
        let mut events = Vec::new();
        let mut problems = Vec::new();
        for s in self.fixed.iter().chain(self.per_id.values()) {
            while let Ok(Some(sample)) = s.sub.try_recv() {
                let payload = sample.payload().to_bytes();
                match decode(&s.kind, &payload) {
                    Ok(e) => events.push(e),
                    Err(e) => problems.push(format!("{}: {}", sample.key_expr().as_str(), e.0)),
                }
            }
        }
        (events, problems)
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

    /// Publish the robot's expression.
    pub fn publish_expression(&mut self, e: &Expression, now_ns: i64) -> Result<(), String> {
        Self::put(self.scheme, &mut self.expression, msgs::encode(e), now_ns)
    }

    /// Publish an action's BML document.
    pub fn publish_action(&mut self, doc: &str, now_ns: i64) -> Result<(), String> {
        Self::put_text(self.scheme, &mut self.actions, doc, now_ns)
    }

    /// Publish a trace line.
    pub fn publish_trace(&mut self, line: &str, now_ns: i64) -> Result<(), String> {
        Self::put_text(self.scheme, &mut self.trace, line, now_ns)
    }

    /// Text as a std_msgs/String sample.
    fn put_text(scheme: Scheme, p: &mut Pub, text: &str, now_ns: i64) -> Result<(), String> {
        let m = StringMsg { data: text.to_string() };
        Self::put(scheme, p, msgs::encode(&m), now_ns)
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

fn decode(kind: &Kind, payload: &[u8]) -> Result<Event, msgs::DecodeError> {
    Ok(match kind {
        Kind::Persons => Event::Persons(msgs::decode::<IdsList>(payload)?.ids),
        Kind::Faces => Event::Faces(msgs::decode::<IdsList>(payload)?.ids),
        Kind::Bodies => Event::Bodies(msgs::decode::<IdsList>(payload)?.ids),
        Kind::Expression(id) => Event::Expression(id.clone(), msgs::decode::<Expression>(payload)?.expression),
        Kind::Gesture(id) => Event::Gesture(id.clone(), msgs::decode::<Gesture>(payload)?.gesture),
        Kind::Posture(id) => Event::Posture(id.clone(), msgs::decode::<BodyPosture>(payload)?.posture),
        Kind::Engagement(id) => Event::Engagement(id.clone(), msgs::decode::<EngagementLevel>(payload)?.level),
        Kind::Tf => Event::Tf(msgs::decode::<TfMessage>(payload)?),
        Kind::Intent => Event::Intent(msgs::decode::<Intent>(payload)?.intent),
    })
}
