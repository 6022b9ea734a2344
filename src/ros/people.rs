//! Who is around, as ROS4HRI reports it, turned into the profile's
//! percepts: the tracked persons, faces and bodies, each person's
//! engagement, each face's expression, each body's gesture and posture,
//! intents, and where each person is (TF, composed with nalgebra).
//!
//! Every message becomes an *update* (channel values) for the live time
//! model; percepts that messages do not repeat (a gesture) expire by the
//! channel's `hold`. The partner is chosen by the mapping's policy: the
//! engaged person, else the nearest, else the first tracked. A face's
//! expression and a body's gesture count when that face or body is tracked
//! (REP-155's person-to-face matching topics are not followed: the first
//! tracked face and the first tracked body stand for the partner's).

use std::collections::HashMap;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use super::map::Map;
use super::mapfile::Policy;
use super::msgs::{TfMessage, TransformStamped};
use crate::engine::Slot;
use crate::model::{ChannelId, ChannelKind, Model};

/// One message, as the node received it.
#[derive(Debug, Clone)]
pub enum Event {
    /// `/humans/persons/tracked`.
    Persons(Vec<String>),
    /// `/humans/faces/tracked`.
    Faces(Vec<String>),
    /// `/humans/bodies/tracked`.
    Bodies(Vec<String>),
    /// A face's expression.
    Expression(String, String),
    /// A body's gesture constant.
    Gesture(String, u8),
    /// A body's posture constant.
    Posture(String, u8),
    /// A person's engagement level.
    Engagement(String, u8),
    /// Transforms (`/tf`, `/tf_static`).
    Tf(TfMessage),
    /// An intent.
    Intent(String),
}

/// The channels the mapping names, resolved once.
#[derive(Debug, Clone, Copy)]
struct Channels {
    present: Option<ChannelId>,
    partner: Option<ChannelId>,
    face: Option<ChannelId>,
    body: Option<ChannelId>,
    expression: Option<ChannelId>,
    gesture: Option<ChannelId>,
    posture: Option<ChannelId>,
    engagement: Option<ChannelId>,
    distance: Option<ChannelId>,
    intent: Option<ChannelId>,
}

/// The state of the people around the robot.
pub struct People {
    map: Map,
    channels: Channels,
    model: std::sync::Arc<Model>,
    persons: Vec<String>,
    faces: Vec<String>,
    bodies: Vec<String>,
    engagement: HashMap<String, u8>,
    tf: Frames,
    partner: Option<String>,
    distance: Option<f64>,
}

impl People {
    /// Nobody yet.
    pub fn new(map: Map, model: std::sync::Arc<Model>) -> Self {
        let id = |name: &str| model.channel_by_name(name);
        let channels = Channels {
            present: id(&map.person_present),
            partner: id(&map.partner),
            face: id(&map.face_present),
            body: id(&map.body_present),
            expression: id(&map.expression_channel),
            gesture: id(&map.gesture_channel),
            posture: id(&map.posture_channel),
            engagement: id(&map.engagement_channel),
            distance: id(&map.distance_channel),
            intent: id(&map.intents_channel),
        };
        People {
            map,
            channels,
            model,
            persons: Vec::new(),
            faces: Vec::new(),
            bodies: Vec::new(),
            engagement: HashMap::new(),
            tf: Frames::default(),
            partner: None,
            distance: None,
        }
    }

    /// Take a new mapping and model (both checked together); who is
    /// tracked, engagement and TF stay.
    pub fn remap(&mut self, map: Map, model: std::sync::Arc<Model>) {
        let state = std::mem::replace(self, People::new(map, model));
        self.persons = state.persons;
        self.faces = state.faces;
        self.bodies = state.bodies;
        self.engagement = state.engagement;
        self.tf = state.tf;
    }

    /// The mapping.
    pub fn map(&self) -> &Map {
        &self.map
    }

    /// The ids tracked now: (persons, faces, bodies), for the per-id topics.
    pub fn tracked(&self) -> (&[String], &[String], &[String]) {
        (&self.persons, &self.faces, &self.bodies)
    }

    /// The slot of a symbol of a channel.
    fn symbol(&self, c: Option<ChannelId>, symbol: &str) -> Option<(ChannelId, Slot)> {
        let c = c?;
        match &self.model.channel(c)?.kind {
            ChannelKind::Symbol(values) => {
                let i = values.iter().position(|v| v == symbol)?;
                Some((c, Slot::Symbol(u8::try_from(i).ok()?)))
            }
            _ => None,
        }
    }

    /// Apply a message; the channel values it changes.
    pub fn apply(&mut self, event: Event) -> Vec<(ChannelId, Slot)> {
        let mut out = Vec::new();
        let mut push = |c: Option<ChannelId>, s: Slot| {
            if let Some(c) = c {
                out.push((c, s));
            }
        };
        match event {
            Event::Persons(ids) => {
                // The frames of people who left go too (memory stays bounded).
                for gone in self.persons.iter().filter(|p| !ids.contains(p)) {
                    self.tf.remove(&self.map.person_frame.replace("{id}", gone));
                }
                self.persons = ids;
                self.engagement.retain(|k, _| self.persons.contains(k));
                push(self.channels.present, Slot::Bool(!self.persons.is_empty()));
            }
            Event::Faces(ids) => {
                self.faces = ids;
                push(self.channels.face, Slot::Bool(!self.faces.is_empty()));
                if self.faces.is_empty() {
                    push(self.channels.expression, Slot::Absent);
                }
            }
            Event::Bodies(ids) => {
                self.bodies = ids;
                push(self.channels.body, Slot::Bool(!self.bodies.is_empty()));
                if self.bodies.is_empty() {
                    push(self.channels.gesture, Slot::Absent);
                    push(self.channels.posture, Slot::Absent);
                }
            }
            Event::Expression(face, e) if self.faces.first() == Some(&face) => {
                let symbol = self.map.expression_symbols.get(&e).cloned();
                let slot = symbol.and_then(|s| self.symbol(self.channels.expression, &s));
                out.extend(slot.or(self.channels.expression.map(|c| (c, Slot::Absent))));
            }
            Event::Gesture(body, g) if self.bodies.first() == Some(&body) => {
                let symbol = self.map.gesture_symbols.get(&g).cloned();
                let slot = symbol.and_then(|s| self.symbol(self.channels.gesture, &s));
                out.extend(slot.or(self.channels.gesture.map(|c| (c, Slot::Absent))));
            }
            Event::Posture(body, p) if self.bodies.first() == Some(&body) => {
                let symbol = self.map.posture_symbols.get(&p).cloned();
                let slot = symbol.and_then(|s| self.symbol(self.channels.posture, &s));
                out.extend(slot.or(self.channels.posture.map(|c| (c, Slot::Absent))));
            }
            Event::Engagement(person, level) => {
                self.engagement.insert(person, level);
            }
            Event::Tf(msg) => {
                for t in &msg.transforms {
                    self.tf.insert(t);
                }
            }
            Event::Intent(intent) => {
                let symbol = self.map.intent_symbols.get(&intent).cloned();
                out.extend(symbol.and_then(|s| self.symbol(self.channels.intent, &s)));
            }
            // A face or body that is not tracked (any more).
            Event::Expression(..) | Event::Gesture(..) | Event::Posture(..) => {}
        }
        out.extend(self.partner_values());
        out
    }

    /// The partner by the policy, its engagement and its distance, when
    /// they changed.
    fn partner_values(&mut self) -> Vec<(ChannelId, Slot)> {
        let distance_of = |p: &String| {
            let frame = self.map.person_frame.replace("{id}", p);
            self.tf.distance(&self.map.base_frame, &frame)
        };
        let nearest = || {
            self.persons
                .iter()
                .filter_map(|p| distance_of(p).map(|d| (p, d)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(p, _)| p.clone())
        };
        let engaged = || {
            self.persons
                .iter()
                .find(|p| self.engagement.get(*p).is_some_and(|l| *l == 3 || *l == 2))
                .cloned()
        };
        let partner = match self.map.policy.unwrap_or(Policy::EngagedThenNearest) {
            Policy::EngagedThenNearest => engaged().or_else(nearest),
            Policy::Nearest => nearest(),
            Policy::First => None,
        }
        .or_else(|| self.persons.first().cloned());
        let mut out = Vec::new();
        if partner != self.partner {
            if let Some(c) = self.channels.partner {
                out.push((c, partner.as_deref().map_or(Slot::Absent, Slot::id)));
            }
            self.partner = partner.clone();
        }
        let level = partner.as_ref().and_then(|p| self.engagement.get(p)).copied();
        let looking = level
            .and_then(|l| self.map.engagement_symbols.get(&l).cloned())
            .and_then(|s| self.symbol(self.channels.engagement, &s));
        out.extend(looking.or(self.channels.engagement.map(|c| (c, Slot::Absent))));
        let distance = partner.as_ref().and_then(distance_of);
        let moved = match (distance, self.distance) {
            (Some(a), Some(b)) => (a - b).abs() > 1e-3,
            (a, b) => a.is_some() != b.is_some(),
        };
        if moved {
            self.distance = distance;
            if let Some(c) = self.channels.distance {
                out.push((c, distance.map_or(Slot::Absent, Slot::Number)));
            }
        }
        out
    }
}

/// The TF tree: each frame's pose in its parent.
#[derive(Debug, Default)]
pub struct Frames {
    parent: HashMap<String, (String, Isometry3<f64>)>,
}

/// Most frames followed up a TF chain (a cycle ends the walk).
const MAX_CHAIN: usize = 64;

impl Frames {
    /// Record a transform (child in parent).
    pub fn insert(&mut self, t: &TransformStamped) {
        let tr = t.transform.translation;
        let r = t.transform.rotation;
        let q = UnitQuaternion::from_quaternion(Quaternion::new(r.w, r.x, r.y, r.z));
        let pose = Isometry3::from_parts(Translation3::new(tr.x, tr.y, tr.z), q);
        if pose.translation.vector.iter().all(|x| x.is_finite()) && q.coords.iter().all(|x| x.is_finite()) {
            self.parent
                .insert(t.child_frame_id.clone(), (t.header.frame_id.clone(), pose));
        }
    }

    /// Forget a frame.
    pub fn remove(&mut self, frame: &str) {
        self.parent.remove(frame);
    }

    /// A frame's pose in the root of its tree, and that root.
    fn in_root(&self, frame: &str) -> (String, Isometry3<f64>) {
        let mut pose = Isometry3::identity();
        let mut at = frame.to_string();
        for _ in 0..MAX_CHAIN {
            match self.parent.get(&at) {
                Some((parent, p)) => {
                    pose = p * pose;
                    at = parent.clone();
                }
                None => break,
            }
        }
        (at, pose)
    }

    /// `frame`'s pose relative to `base`, if they are in one tree.
    pub fn relative(&self, base: &str, frame: &str) -> Option<Isometry3<f64>> {
        let (root_a, a) = self.in_root(base);
        let (root_b, b) = self.in_root(frame);
        (root_a == root_b).then(|| a.inverse() * b)
    }

    /// Distance in the floor plane (x, y) from `base` to `frame`.
    pub fn distance(&self, base: &str, frame: &str) -> Option<f64> {
        let t = self.relative(base, frame)?.translation.vector;
        Some(t.x.hypot(t.y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::msgs::{Header, Quaternion as Q, Transform, Vector3};

    fn tf(parent: &str, child: &str, x: f64, y: f64, yaw_deg: f64) -> TransformStamped {
        let half = yaw_deg.to_radians() / 2.0;
        TransformStamped {
            header: Header {
                frame_id: parent.into(),
                ..Header::default()
            },
            child_frame_id: child.into(),
            transform: Transform {
                translation: Vector3 { x, y, z: 1.0 },
                rotation: Q {
                    x: 0.0,
                    y: 0.0,
                    z: half.sin(),
                    w: half.cos(),
                },
            },
        }
    }

    /// map -> odom -> base_link (turned 90 degrees), map -> person_1: the
    /// person's distance from the robot composes the chain.
    #[test]
    fn distance_composes_the_tf_chain() {
        let mut f = Frames::default();
        f.insert(&tf("map", "odom", 1.0, 0.0, 0.0));
        f.insert(&tf("odom", "base_link", 1.0, 0.0, 90.0));
        f.insert(&tf("map", "person_1", 2.0, 3.0, 0.0));
        // The robot is at (2, 0) facing +y; the person at (2, 3): 3 m ahead.
        let rel = f.relative("base_link", "person_1").unwrap_or_else(Isometry3::identity);
        assert!((rel.translation.vector.x - 3.0).abs() < 1e-9, "{rel}");
        assert!(rel.translation.vector.y.abs() < 1e-9);
        assert!((f.distance("base_link", "person_1").unwrap_or(0.0) - 3.0).abs() < 1e-9);
        assert_eq!(f.distance("base_link", "person_9"), None);
    }
}
