//! Who is around, as ROS4HRI (REP-155) reports it, turned into the
//! profile's percepts: the tracked persons, faces and bodies, each person's
//! engagement and matched face and body, each face's expression, each
//! body's gesture and posture, intents, and where each person is (TF,
//! composed with nalgebra).
//!
//! Every message becomes an *update* (channel values) for the live time
//! model; percepts that messages do not repeat (a gesture) expire by the
//! channel's `hold`. The partner is a person, chosen by the mapping's
//! policy: the engaged person, else the nearest, else the first tracked;
//! never one whose engagement is a level the mapping excludes
//! (`not_partner`, `DISENGAGED` by default). The empty id is nobody.
//!
//! Nothing stays for good: a tracked list not repeated for the mapping's
//! `forget_after` is empty (a tracker that died leaves no phantom), and a
//! transform older than `[tf] max_age` by its stamp is no distance.
//! The partner's face and body are the ones its `face_id` and `body_id`
//! topics name; only a pipeline that matches no one at all (no person
//! manager) has a lone tracked face or body stand for the partner's, so a
//! bystander's face never does. The partner's distance is that of its TF
//! frame, else of its face's, else of its body's.

use std::collections::HashMap;

use super::map::Map;
use super::mapfile::Policy;
use super::msgs::TfMessage;
use super::tf::Frames;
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
    /// Transforms, and whether latched (`/tf_static`: they never age).
    Tf(TfMessage, bool),
    /// A person's face (`/humans/persons/<id>/face_id`; empty: none).
    FaceOf(String, String),
    /// A person's body (`/humans/persons/<id>/body_id`; empty: none).
    BodyOf(String, String),
    /// An intent.
    Intent(String),
    /// ROS time from `/clock` (ns); the node's clock, not a percept.
    Clock(i64),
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
    /// Person -> face, person -> body, as the person manager matched them.
    face_of: HashMap<String, String>,
    body_of: HashMap<String, String>,
    /// The last expression of each tracked face, posture of each body.
    expression_of: HashMap<String, String>,
    posture_of: HashMap<String, u8>,
    tf: Frames,
    partner: Option<String>,
    /// The partner's face and body as last told to the model.
    partner_face: Option<String>,
    partner_body: Option<String>,
    distance: Option<f64>,
    /// The node's clock (ROS time, ns; 0: not known, nothing ages).
    now_ns: i64,
    /// When each tracked list last arrived (ns of the node's clock).
    heard: [i64; 3],
}

/// Which tracked list, for [`People::heard`].
#[derive(Debug, Clone, Copy)]
enum List {
    Persons = 0,
    Faces = 1,
    Bodies = 2,
}

/// Nanoseconds in `s` seconds (saturating).
fn ns(s: f64) -> i64 {
    (s * 1e9).min(i64::MAX as f64) as i64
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
            face_of: HashMap::new(),
            body_of: HashMap::new(),
            expression_of: HashMap::new(),
            posture_of: HashMap::new(),
            tf: Frames::default(),
            partner: None,
            partner_face: None,
            partner_body: None,
            distance: None,
            now_ns: 0,
            heard: [0; 3],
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
        self.face_of = state.face_of;
        self.body_of = state.body_of;
        self.expression_of = state.expression_of;
        self.posture_of = state.posture_of;
        self.tf = state.tf;
        self.now_ns = state.now_ns;
        self.heard = state.heard;
    }

    /// The partner's person id, if someone is.
    pub fn partner(&self) -> Option<&str> {
        self.partner.as_deref()
    }

    /// The node's clock moved to `now_ns` (ROS time): lists not repeated
    /// for `forget_after` are emptied, and the partner's values follow
    /// (a stale frame is no distance). The channel values that changed.
    pub fn at(&mut self, now_ns: i64) -> Vec<(ChannelId, Slot)> {
        self.now_ns = now_ns;
        let limit = ns(self.map.forget_after_s);
        let mut out = Vec::new();
        for list in [List::Persons, List::Faces, List::Bodies] {
            let heard = self.heard.get(list as usize).copied().unwrap_or(0);
            let tracked = match list {
                List::Persons => &self.persons,
                List::Faces => &self.faces,
                List::Bodies => &self.bodies,
            };
            if !tracked.is_empty() && heard > 0 && now_ns.saturating_sub(heard) > limit {
                let forget = match list {
                    List::Persons => Event::Persons(Vec::new()),
                    List::Faces => Event::Faces(Vec::new()),
                    List::Bodies => Event::Bodies(Vec::new()),
                };
                out.extend(self.apply(forget));
            }
        }
        // A frame that just went stale: the partner and its distance again
        // (only then, so that a quiet tick sets no channel).
        let distance = self.partner.as_ref().and_then(|p| self.distance_of(p));
        if distance.is_some() != self.distance.is_some() {
            out.extend(self.partner_values());
        }
        out
    }

    /// When a tracked list arrived, by the node's clock.
    fn heard(&mut self, list: List) {
        if let Some(h) = self.heard.get_mut(list as usize) {
            *h = self.now_ns;
        }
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
            Event::Persons(mut ids) => {
                ids.retain(|id| !id.is_empty());
                self.heard(List::Persons);
                // The frames of people who left go too (memory stays bounded).
                for gone in self.persons.iter().filter(|p| !ids.contains(p)) {
                    self.tf.remove(&self.map.person_frame.replace("{id}", gone));
                }
                self.persons = ids;
                let persons = &self.persons;
                self.engagement.retain(|k, _| persons.contains(k));
                self.face_of.retain(|k, _| persons.contains(k));
                self.body_of.retain(|k, _| persons.contains(k));
                push(self.channels.present, Slot::Bool(!self.persons.is_empty()));
            }
            Event::Faces(mut ids) => {
                ids.retain(|id| !id.is_empty());
                self.heard(List::Faces);
                for gone in self.faces.iter().filter(|f| !ids.contains(f)) {
                    self.tf.remove(&self.map.face_frame.replace("{id}", gone));
                }
                self.faces = ids;
                let faces = &self.faces;
                self.expression_of.retain(|k, _| faces.contains(k));
                push(self.channels.face, Slot::Bool(!self.faces.is_empty()));
            }
            Event::Bodies(mut ids) => {
                ids.retain(|id| !id.is_empty());
                self.heard(List::Bodies);
                for gone in self.bodies.iter().filter(|b| !ids.contains(b)) {
                    self.tf.remove(&self.map.body_frame.replace("{id}", gone));
                }
                self.bodies = ids;
                let bodies = &self.bodies;
                self.posture_of.retain(|k, _| bodies.contains(k));
                push(self.channels.body, Slot::Bool(!self.bodies.is_empty()));
            }
            Event::FaceOf(person, face) => {
                if face.is_empty() {
                    self.face_of.remove(&person);
                } else if self.persons.contains(&person) {
                    self.face_of.insert(person, face);
                }
            }
            Event::BodyOf(person, body) => {
                if body.is_empty() {
                    self.body_of.remove(&person);
                } else if self.persons.contains(&person) {
                    self.body_of.insert(person, body);
                }
            }
            Event::Expression(face, e) if self.faces.contains(&face) => {
                if self.partner_face.as_ref() == Some(&face) {
                    out.extend(self.expression_value(Some(&e)));
                }
                self.expression_of.insert(face, e);
            }
            Event::Gesture(body, g) if self.partner_body.as_ref() == Some(&body) => {
                let symbol = self.map.gesture_symbols.get(&g).cloned();
                let slot = symbol.and_then(|s| self.symbol(self.channels.gesture, &s));
                out.extend(slot.or(self.channels.gesture.map(|c| (c, Slot::Absent))));
            }
            Event::Posture(body, p) if self.bodies.contains(&body) => {
                if self.partner_body.as_ref() == Some(&body) {
                    out.extend(self.posture_value(Some(p)));
                }
                self.posture_of.insert(body, p);
            }
            Event::Engagement(person, level) => {
                if self.persons.contains(&person) {
                    self.engagement.insert(person, level);
                }
            }
            Event::Tf(msg, latched) => {
                for t in &msg.transforms {
                    self.tf.insert(t, latched);
                }
            }
            Event::Intent(intent) => {
                let symbol = self.map.intent_symbols.get(&intent).cloned();
                out.extend(symbol.and_then(|s| self.symbol(self.channels.intent, &s)));
            }
            // A face or body that is not tracked (any more), or a bystander's
            // gesture; the clock is the node's.
            Event::Expression(..) | Event::Gesture(..) | Event::Posture(..) | Event::Clock(_) => {}
        }
        out.extend(self.partner_values());
        out
    }

    /// The expression channel's value for a face's expression (`None`: the
    /// channel is not in the profile).
    fn expression_value(&self, e: Option<&String>) -> Option<(ChannelId, Slot)> {
        let c = self.channels.expression?;
        let symbol = e.and_then(|e| self.map.expression_symbols.get(e));
        Some(
            symbol
                .and_then(|s| self.symbol(Some(c), s))
                .unwrap_or((c, Slot::Absent)),
        )
    }

    /// The posture channel's value for a body's posture.
    fn posture_value(&self, p: Option<u8>) -> Option<(ChannelId, Slot)> {
        let c = self.channels.posture?;
        let symbol = p.and_then(|p| self.map.posture_symbols.get(&p));
        Some(
            symbol
                .and_then(|s| self.symbol(Some(c), s))
                .unwrap_or((c, Slot::Absent)),
        )
    }

    /// The tracked face or body that is the person's: the one the person
    /// manager matched to it; where it matches no one at all, a lone
    /// tracked one.
    fn matched(person: &String, of: &HashMap<String, String>, tracked: &[String]) -> Option<String> {
        match of.get(person) {
            Some(id) => tracked.contains(id).then(|| id.clone()),
            None if of.is_empty() => Self::lone(tracked),
            None => None,
        }
    }

    /// The one tracked, if there is just one.
    fn lone(tracked: &[String]) -> Option<String> {
        match tracked {
            [one] => Some(one.clone()),
            _ => None,
        }
    }

    /// A person's distance: its own frame's, else its face's, else its
    /// body's.
    fn distance_of(&self, person: &String) -> Option<f64> {
        let base = &self.map.base_frame;
        let own = self.map.person_frame.replace("{id}", person);
        let fresh = (self.now_ns > 0).then(|| (self.now_ns, ns(self.map.tf_max_age_s)));
        let at = |frame: &str| self.tf.distance_at(base, frame, fresh);
        let of = |frame: &str, id: String| at(&frame.replace("{id}", &id));
        at(&own)
            .or_else(|| Self::matched(person, &self.face_of, &self.faces).and_then(|f| of(&self.map.face_frame, f)))
            .or_else(|| Self::matched(person, &self.body_of, &self.bodies).and_then(|b| of(&self.map.body_frame, b)))
    }

    /// The partner by the policy, its engagement, face, body and distance,
    /// when they changed.
    fn partner_values(&mut self) -> Vec<(ChannelId, Slot)> {
        // Only persons whose engagement the mapping does not exclude can
        // be the partner (a disengaged bystander is not addressed).
        let can = |p: &&String| {
            self.engagement
                .get(*p)
                .is_none_or(|l| !self.map.not_partner.contains(l))
        };
        let nearest = || {
            self.persons
                .iter()
                .filter(can)
                .filter_map(|p| self.distance_of(p).map(|d| (p, d)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(p, _)| p.clone())
        };
        let engaged = || {
            self.persons
                .iter()
                .filter(can)
                .find(|p| self.engagement.get(*p).is_some_and(|l| *l == 3 || *l == 2))
                .cloned()
        };
        let partner = match self.map.policy.unwrap_or(Policy::EngagedThenNearest) {
            Policy::EngagedThenNearest => engaged().or_else(nearest),
            Policy::Nearest => nearest(),
            Policy::First => None,
        }
        .or_else(|| self.persons.iter().find(can).cloned());
        let mut out = Vec::new();
        if partner != self.partner {
            if let Some(c) = self.channels.partner {
                out.push((c, partner.as_deref().map_or(Slot::Absent, Slot::id)));
            }
            self.partner = partner.clone();
        }
        // A pipeline without persons (faces and bodies only) still has a
        // face and a body to read: the lone tracked one.
        let face = match &partner {
            Some(p) => Self::matched(p, &self.face_of, &self.faces),
            None => Self::lone(&self.faces),
        };
        let body = match &partner {
            Some(p) => Self::matched(p, &self.body_of, &self.bodies),
            None => Self::lone(&self.bodies),
        };
        if face != self.partner_face {
            out.extend(self.expression_value(face.as_ref().and_then(|f| self.expression_of.get(f))));
            self.partner_face = face;
        }
        if body != self.partner_body {
            out.extend(self.posture_value(body.as_ref().and_then(|b| self.posture_of.get(b)).copied()));
            out.extend(self.channels.gesture.map(|c| (c, Slot::Absent)));
            self.partner_body = body;
        }
        let level = partner.as_ref().and_then(|p| self.engagement.get(p)).copied();
        let looking = level
            .and_then(|l| self.map.engagement_symbols.get(&l).cloned())
            .and_then(|s| self.symbol(self.channels.engagement, &s));
        out.extend(looking.or(self.channels.engagement.map(|c| (c, Slot::Absent))));
        let distance = partner.as_ref().and_then(|p| self.distance_of(p));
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

#[cfg(test)]
#[allow(clippy::expect_used, clippy::unwrap_used)] // tests may panic
mod tests;
