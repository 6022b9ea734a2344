//! The seam between `appraise ros` and a ROS 2 middleware: what a topic
//! carries ([`Kind`]), which topics to follow for the people tracked now
//! ([`Follower`]), and what a middleware does ([`Transport`]: subscribe to
//! typed topics, poll what arrived, publish the robot's messages). The
//! zenoh backend (`node`) and the DDS backend (`dds`) implement it; the
//! node loop in `cli::ros` sees only this.

use std::collections::BTreeMap;

use super::map::Map;
use super::msgs::{
    self, BodyPosture, DecodeError, EngagementLevel, Expression, Gesture, IdsList, Intent, StringMsg, TfMessage,
};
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
        }
    }

    /// Transient-local durability, as the publishers use it: what was sent
    /// before appraise subscribed is delivered (tf2's `/tf_static`, the
    /// person manager's `face_id` and `body_id`).
    pub fn latched(&self) -> bool {
        matches!(self, Kind::FaceOf(_) | Kind::BodyOf(_) | Kind::Tf { latched: true })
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
            (Kind::Tf { .. }, Message::Tf(t)) => Event::Tf(t),
            (Kind::Intent, Message::Intent(i)) => Event::Intent(i.intent),
            _ => return None,
        })
    }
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
}

/// Which of the node's text publications.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Text {
    /// The BML documents (`[output] actions`).
    Actions,
    /// The trace lines (`[output] trace`).
    Trace,
}

/// What a middleware backend does for the node.
pub trait Transport {
    /// How the node is reached, for the start-up line.
    fn describe(&self) -> String;
    /// Subscribe to a topic (reliable; transient-local where the kind is
    /// latched).
    fn subscribe(&mut self, topic: &str, kind: &Kind) -> Result<(), String>;
    /// Drop a subscription.
    fn unsubscribe(&mut self, topic: &str);
    /// Every message waiting, as events; messages that do not decode as
    /// problems (topic: why). Never waits.
    fn poll(&mut self, events: &mut Vec<Event>, problems: &mut Vec<String>);
    /// Publish the robot's expression.
    fn publish_expression(&mut self, e: &Expression, now_ns: i64) -> Result<(), String>;
    /// Publish an action document or a trace line.
    fn publish_text(&mut self, which: Text, text: &str, now_ns: i64) -> Result<(), String>;
    /// Whether the node reaches another participant (a router or a peer),
    /// where the middleware can tell (zenoh can; DDS discovery is not asked).
    fn reaches_anyone(&self) -> Option<bool> {
        None
    }
}

/// The subscriptions the node holds, kept equal to what the mapping and the
/// people tracked now ask for.
#[derive(Debug, Default)]
pub struct Follower {
    subscribed: BTreeMap<String, Kind>,
}

impl Follower {
    /// Subscribe to what is wanted now and drop what is not; problems are
    /// joined (the rest is still done).
    pub fn follow(&mut self, transport: &mut dyn Transport, people: &People) -> Result<(), String> {
        let wanted = wanted(people);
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
        for (topic, kind) in wanted {
            if let std::collections::btree_map::Entry::Vacant(slot) = self.subscribed.entry(topic) {
                match transport.subscribe(slot.key(), &kind) {
                    Ok(()) => {
                        slot.insert(kind);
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

/// Every topic the node follows: the mapping's fixed ones, and the per-id
/// ones of the persons, faces and bodies tracked now.
pub fn wanted(people: &People) -> BTreeMap<String, Kind> {
    let map: &Map = people.map();
    let mut out = BTreeMap::new();
    out.insert(map.persons_tracked.clone(), Kind::Persons);
    out.insert(map.faces_tracked.clone(), Kind::Faces);
    out.insert(map.bodies_tracked.clone(), Kind::Bodies);
    out.insert(map.intents_topic.clone(), Kind::Intent);
    for t in &map.tf_topics {
        out.insert(
            t.clone(),
            Kind::Tf {
                latched: t.ends_with("/tf_static"),
            },
        );
    }
    let (persons, faces, bodies) = people.tracked();
    // Ids come from the network and go into topic names: only names a ROS
    // topic may hold are followed, each on its own.
    let ok = |id: &&String| !id.is_empty() && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    for f in faces.iter().filter(ok) {
        out.insert(map.expression_topic.replace("{id}", f), Kind::Expression(f.clone()));
    }
    for b in bodies.iter().filter(ok) {
        out.insert(map.gesture_topic.replace("{id}", b), Kind::Gesture(b.clone()));
        out.insert(map.posture_topic.replace("{id}", b), Kind::Posture(b.clone()));
    }
    for p in persons.iter().filter(ok) {
        out.insert(map.engagement_topic.replace("{id}", p), Kind::Engagement(p.clone()));
        out.insert(map.face_id_topic.replace("{id}", p), Kind::FaceOf(p.clone()));
        out.insert(map.body_id_topic.replace("{id}", p), Kind::BodyOf(p.clone()));
    }
    out
}
