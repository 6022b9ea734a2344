//! The seam between `appraise ros` and a ROS 2 middleware: what a topic
//! carries ([`Kind`]), which topics to follow for the people tracked now
//! ([`Follower`]), and what a middleware does ([`Transport`]: subscribe to
//! typed topics, poll what arrived, publish the robot's messages). The
//! zenoh backend (`node`) and the DDS backend (`dds`) implement it; the
//! node loop in `cli::ros` sees only this.

use std::collections::{BTreeMap, BTreeSet};

use super::map::Map;
pub use super::mapfile::{Durability, Reliability};
use super::msgs::{
    self, BodyPosture, Clock, DecodeError, EngagementLevel, Expression, Gesture, IdsList, Intent, StringMsg, TfMessage,
};
use super::params::Params;
use super::people::{Event, People};

/// What a subscribed topic delivers, and for whom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Kind {
    /// The tracked persons.
    Persons,
    /// The tracked faces.
    Faces,
    /// The tracked bodies.
    Bodies,
    /// A face's expression (the face id).
    Expression(String),
    /// A body's gesture (the body id).
    Gesture(String),
    /// A body's posture (the body id).
    Posture(String),
    /// A person's engagement (the person id).
    Engagement(String),
    /// A person's face id (the person id).
    FaceOf(String),
    /// A person's body id (the person id).
    BodyOf(String),
    /// Transforms; `latched` for `/tf_static`.
    Tf {
        /// Transient-local (`/tf_static`).
        latched: bool,
    },
    /// Intents.
    Intent,
    /// ROS time (`/clock`, with `use_sim_time`).
    Clock,
}

impl Kind {
    /// The ROS type of the topic.
    pub fn type_name(&self) -> &'static str {
        match self {
            Kind::Persons | Kind::Faces | Kind::Bodies => "hri_msgs/msg/IdsList",
            Kind::Expression(_) => "hri_msgs/msg/Expression",
            Kind::Gesture(_) => "hri_msgs/msg/Gesture",
            Kind::Posture(_) => "hri_msgs/msg/BodyPosture",
            Kind::Engagement(_) => "hri_msgs/msg/EngagementLevel",
            Kind::FaceOf(_) | Kind::BodyOf(_) => "std_msgs/msg/String",
            Kind::Tf { .. } => "tf2_msgs/msg/TFMessage",
            Kind::Intent => "hri_actions_msgs/msg/Intent",
            Kind::Clock => "rosgraph_msgs/msg/Clock",
        }
    }

    /// The reader's QoS where the mapping's `[qos]` says nothing. Streams a
    /// tracker repeats (lists, expressions, postures, engagement, `/tf`)
    /// are read best effort, which matches reliable and best-effort
    /// (sensor-data) writers alike; one-off events (intents, gestures)
    /// reliable; `/tf_static` transient-local as tf2 publishes it; a
    /// person's `face_id` and `body_id` both ways (latched by
    /// hri_person_manager, volatile by others).
    pub fn default_qos(&self) -> Qos {
        let (reliability, durability) = match self {
            Kind::Persons
            | Kind::Faces
            | Kind::Bodies
            | Kind::Expression(_)
            | Kind::Posture(_)
            | Kind::Engagement(_)
            | Kind::Tf { latched: false }
            | Kind::Clock => (Reliability::BestEffort, Durability::Volatile),
            Kind::Gesture(_) | Kind::Intent => (Reliability::Reliable, Durability::Volatile),
            Kind::Tf { latched: true } => (Reliability::Reliable, Durability::TransientLocal),
            Kind::FaceOf(_) | Kind::BodyOf(_) => (Reliability::Reliable, Durability::Any),
        };
        Qos {
            reliability,
            durability,
            depth: 10,
        }
    }

    /// The event of a message of this kind, from its CDR payload.
    pub fn decode(&self, payload: &[u8]) -> Result<Event, DecodeError> {
        let m = match self {
            Kind::Persons | Kind::Faces | Kind::Bodies => Message::Ids(msgs::decode(payload)?),
            Kind::Expression(_) => Message::Expression(msgs::decode(payload)?),
            Kind::Gesture(_) => Message::Gesture(msgs::decode(payload)?),
            Kind::Posture(_) => Message::Posture(msgs::decode(payload)?),
            Kind::Engagement(_) => Message::Engagement(msgs::decode(payload)?),
            Kind::FaceOf(_) | Kind::BodyOf(_) => Message::Text(msgs::decode(payload)?),
            Kind::Tf { .. } => Message::Tf(msgs::decode(payload)?),
            Kind::Intent => Message::Intent(msgs::decode(payload)?),
            Kind::Clock => Message::Clock(msgs::decode(payload)?),
        };
        self.event(m)
            .ok_or_else(|| DecodeError("the message is not of the topic's type".into()))
    }

    /// The event of a decoded message of this kind (`None`: the message is
    /// of another type).
    pub fn event(&self, m: Message) -> Option<Event> {
        Some(match (self, m) {
            (Kind::Persons, Message::Ids(l)) => Event::Persons(l.ids),
            (Kind::Faces, Message::Ids(l)) => Event::Faces(l.ids),
            (Kind::Bodies, Message::Ids(l)) => Event::Bodies(l.ids),
            (Kind::Expression(id), Message::Expression(e)) => Event::Expression(id.clone(), e.expression),
            (Kind::Gesture(id), Message::Gesture(g)) => Event::Gesture(id.clone(), g.gesture),
            (Kind::Posture(id), Message::Posture(p)) => Event::Posture(id.clone(), p.posture),
            (Kind::Engagement(id), Message::Engagement(e)) => Event::Engagement(id.clone(), e.level),
            (Kind::FaceOf(id), Message::Text(t)) => Event::FaceOf(id.clone(), t.data),
            (Kind::BodyOf(id), Message::Text(t)) => Event::BodyOf(id.clone(), t.data),
            (Kind::Tf { latched }, Message::Tf(t)) => Event::Tf(t, *latched),
            (Kind::Intent, Message::Intent(i)) => Event::Intent(i.intent),
            (Kind::Clock, Message::Clock(c)) => Event::Clock(c.clock.nanos()),
            _ => return None,
        })
    }
}

/// A subscription's QoS.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Reliable or best effort.
    pub reliability: Reliability,
    /// Volatile, transient-local, or both.
    pub durability: Durability,
    /// Keep-last depth.
    pub depth: u16,
}

impl Qos {
    /// Whether the reader asks for what was published before it (a
    /// transient-local reader, alone or beside a volatile one).
    pub fn latched(&self) -> bool {
        self.durability != Durability::Volatile
    }
}

/// What a topic is followed for, and how.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Want {
    /// What it carries.
    pub kind: Kind,
    /// Its reader's QoS.
    pub qos: Qos,
}

/// A message of one of the types appraise reads.
#[derive(Debug, Clone)]
pub enum Message {
    /// hri_msgs/IdsList.
    Ids(IdsList),
    /// hri_msgs/Expression.
    Expression(Expression),
    /// hri_msgs/Gesture.
    Gesture(Gesture),
    /// hri_msgs/BodyPosture.
    Posture(BodyPosture),
    /// hri_msgs/EngagementLevel.
    Engagement(EngagementLevel),
    /// std_msgs/String.
    Text(StringMsg),
    /// tf2_msgs/TFMessage.
    Tf(TfMessage),
    /// hri_actions_msgs/Intent.
    Intent(Intent),
    /// rosgraph_msgs/Clock.
    Clock(Clock),
}

/// Which of the node's text publications.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Text {
    /// The BML documents (`[output] actions`).
    Actions,
    /// The trace lines (`[output] trace`).
    Trace,
    /// The partner's person id, on each change (`[output] partner`;
    /// latched on DDS; empty: nobody).
    Partner,
}

/// What a middleware backend does for the node.
pub trait Transport {
    /// How the node is reached, for the start-up line.
    fn describe(&self) -> String;
    /// Subscribe to a topic with the QoS given (middlewares without QoS
    /// matching read only its durability).
    fn subscribe(&mut self, topic: &str, kind: &Kind, qos: Qos) -> Result<(), String>;
    /// Drop a subscription.
    fn unsubscribe(&mut self, topic: &str);
    /// Every message waiting, as events; messages that do not decode as
    /// problems (topic: why). Never waits.
    fn poll(&mut self, events: &mut Vec<Event>, problems: &mut Vec<String>);
    /// Publish the robot's expression.
    fn publish_expression(&mut self, e: &Expression, now_ns: i64) -> Result<(), String>;
    /// Publish an action document or a trace line.
    fn publish_text(&mut self, which: Text, text: &str, now_ns: i64) -> Result<(), String>;
    /// Answer the parameter services' requests waiting (list, get, set,
    /// describe) from `params`; the names a `set` changed are pushed to
    /// `changed`. Middlewares without them do nothing.
    fn serve_parameters(&mut self, _params: &mut Params, _changed: &mut Vec<String>) {}
    /// Log a line on `/rosout` too (`level`: rcl_interfaces/Log's, 20
    /// info, 30 warn, 40 error), where the middleware has it.
    fn log(&mut self, _level: u8, _text: &str, _now_ns: i64) {}
    /// Whether the node reaches another participant (a router or a peer),
    /// where the middleware can tell (zenoh can; DDS discovery is not asked).
    fn reaches_anyone(&self) -> Option<bool> {
        None
    }
}

/// The subscriptions the node holds, kept equal to what the mapping and the
/// people tracked now ask for, and the ids already said to be unfollowable.
#[derive(Debug, Default)]
pub struct Follower {
    subscribed: BTreeMap<String, Want>,
    /// Ids whose per-id topics cannot be ROS names, each said once (a
    /// tracker repeats its list many times a second).
    refused: BTreeSet<String>,
    /// Whether [`MAX_REFUSED`] was reached and said.
    refused_full: bool,
    /// `/clock`, followed with `use_sim_time`.
    pub clock: Option<String>,
}

/// Most refused ids remembered (each said once): past that, one line says
/// that more are not said, so memory stays bounded under any churn.
pub const MAX_REFUSED: usize = 1024;

impl Follower {
    /// Subscribe to what is wanted now and drop what is not; problems are
    /// joined (the rest is still done). An id that cannot go into a ROS
    /// name is a problem the first time it is seen only.
    pub fn follow(&mut self, transport: &mut dyn Transport, people: &People) -> Result<(), String> {
        let (mut wanted, refused) = wanted(people);
        if let Some(c) = &self.clock {
            wanted.insert(
                c.clone(),
                Want {
                    kind: Kind::Clock,
                    qos: Kind::Clock.default_qos(),
                },
            );
        }
        let gone: Vec<String> = self
            .subscribed
            .iter()
            .filter(|(t, k)| wanted.get(*t) != Some(*k))
            .map(|(t, _)| t.clone())
            .collect();
        for topic in gone {
            transport.unsubscribe(&topic);
            self.subscribed.remove(&topic);
        }
        let mut problems = Vec::new();
        for id in refused {
            if self.refused.contains(&id) || self.refused_full {
                continue;
            }
            if self.refused.len() >= MAX_REFUSED {
                self.refused_full = true;
                problems.push(format!(
                    "{MAX_REFUSED} ids were not ROS name tokens; further ones are not said"
                ));
                continue;
            }
            problems.push(format!(
                "id {id:?} is not a ROS name token (a letter or `_` first, then letters, digits, single `_`): its topics are not followed"
            ));
            self.refused.insert(id);
        }
        for (topic, want) in wanted {
            if let std::collections::btree_map::Entry::Vacant(slot) = self.subscribed.entry(topic) {
                match transport.subscribe(slot.key(), &want.kind, want.qos) {
                    Ok(()) => {
                        slot.insert(want);
                    }
                    Err(e) => problems.push(format!("{}: {e}", slot.key())),
                }
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.join("; "))
        }
    }
}

/// Longest topic name a DDS middleware takes (rmw's
/// `RMW_TOPIC_MAX_NAME_LENGTH`: 255 less the `rt/` prefix and its margin).
pub const MAX_TOPIC_LEN: usize = 247;

/// Whether `name` is a valid absolute ROS 2 topic name: `/`-separated
/// tokens, each a letter or `_` first, then letters, digits and `_`, never
/// two `_` in a row, and not too long for DDS.
pub fn is_topic_name(name: &str) -> bool {
    let token = |t: &str| {
        t.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    name.len() <= MAX_TOPIC_LEN
        && !name.contains("__")
        && name.strip_prefix('/').is_some_and(|rest| rest.split('/').all(token))
}

/// Every topic the node follows: the mapping's fixed ones, and the per-id
/// ones of the persons, faces and bodies tracked now; and the ids whose
/// topics would not be ROS names (not followed).
pub fn wanted(people: &People) -> (BTreeMap<String, Want>, BTreeSet<String>) {
    let map: &Map = people.map();
    let mut out = BTreeMap::new();
    let mut refused = BTreeSet::new();
    // The kind's QoS, with the mapping's `[qos]` entry for the topic as
    // written (a pattern for per-id topics).
    let want = |written: &String, kind: Kind| {
        let mut qos = kind.default_qos();
        if let Some(o) = map.qos.get(written) {
            qos.reliability = o.reliability.unwrap_or(qos.reliability);
            qos.durability = o.durability.unwrap_or(qos.durability);
            qos.depth = o.depth.unwrap_or(qos.depth);
        }
        Want { kind, qos }
    };
    out.insert(map.persons_tracked.clone(), want(&map.persons_tracked, Kind::Persons));
    out.insert(map.faces_tracked.clone(), want(&map.faces_tracked, Kind::Faces));
    out.insert(map.bodies_tracked.clone(), want(&map.bodies_tracked, Kind::Bodies));
    out.insert(map.intents_topic.clone(), want(&map.intents_topic, Kind::Intent));
    for t in &map.tf_topics {
        let kind = Kind::Tf {
            latched: t.ends_with("/tf_static"),
        };
        out.insert(t.clone(), want(t, kind));
    }
    let (persons, faces, bodies) = people.tracked();
    // Ids come from the network and go into topic names: an id is followed
    // only if every topic it makes is a ROS name.
    let mut per_id = |id: &String, topics: &[(&String, Kind)]| {
        let names: Vec<String> = topics.iter().map(|(pattern, _)| pattern.replace("{id}", id)).collect();
        if id.is_empty() || !names.iter().all(|n| is_topic_name(n)) {
            refused.insert(id.clone());
            return;
        }
        for (name, (pattern, kind)) in names.into_iter().zip(topics) {
            out.insert(name, want(pattern, kind.clone()));
        }
    };
    for f in faces {
        per_id(f, &[(&map.expression_topic, Kind::Expression(f.clone()))]);
    }
    for b in bodies {
        per_id(
            b,
            &[
                (&map.gesture_topic, Kind::Gesture(b.clone())),
                (&map.posture_topic, Kind::Posture(b.clone())),
            ],
        );
    }
    for p in persons {
        per_id(
            p,
            &[
                (&map.engagement_topic, Kind::Engagement(p.clone())),
                (&map.face_id_topic, Kind::FaceOf(p.clone())),
                (&map.body_id_topic, Kind::BodyOf(p.clone())),
            ],
        );
    }
    (out, refused)
}

#[cfg(test)]
#[allow(clippy::expect_used, clippy::unwrap_used)] // tests may panic
mod tests;
