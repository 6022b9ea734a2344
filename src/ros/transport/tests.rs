//! Tests of the seam: topic names, ids said once, QoS by kind and by the mapping.

use super::*;
use crate::profile::{self, ProfileSource};
use crate::ros::map;
use crate::source::SourceMap;

fn people() -> People {
    let model = profile::load(ProfileSource::embedded()).model.expect("clean");
    let (map, _) = map::load("map.toml", map::DEFAULT, &model, &mut SourceMap::default());
    People::new(map.expect("the shipped mapping fits"), model)
}

/// A transport that only counts.
#[derive(Default)]
struct Counting {
    subscribed: BTreeSet<String>,
    subscribes: usize,
}

impl Transport for Counting {
    fn describe(&self) -> String {
        String::new()
    }
    fn subscribe(&mut self, topic: &str, _: &Kind, _: Qos) -> Result<(), String> {
        self.subscribes += 1;
        self.subscribed.insert(topic.to_string());
        Ok(())
    }
    fn unsubscribe(&mut self, topic: &str) {
        self.subscribed.remove(topic);
    }
    fn poll(&mut self, _: &mut Vec<Event>, _: &mut Vec<String>) {}
    fn publish_expression(&mut self, _: &Expression, _: i64) -> Result<(), String> {
        Ok(())
    }
    fn publish_text(&mut self, _: Text, _: &str, _: i64) -> Result<(), String> {
        Ok(())
    }
}

#[test]
fn topic_names_follow_ros_rules() {
    for good in ["/humans/persons/p1/face_id", "/a/_b", "/tf", "/x/a_b_c"] {
        assert!(is_topic_name(good), "{good}");
    }
    let long = format!("/{}", "a".repeat(MAX_TOPIC_LEN));
    for bad in [
        "/humans/persons/42/face_id",
        "/a/__/b",
        "/a/p__1",
        "a/b",
        "/a//b",
        "/a/",
        "/a/pé",
        "/a/p-1",
        &long,
    ] {
        assert!(!is_topic_name(bad), "{bad}");
    }
}

/// Ids that cannot be in a ROS name (a digit first, `__`, empty) are
/// not followed and said once each, however often the list repeats;
/// the good ids of the same list are followed.
#[test]
fn a_bad_id_is_said_once_and_the_rest_followed() {
    let mut p = people();
    let mut t = Counting::default();
    let mut f = Follower::default();
    let mut said = Vec::new();
    for _ in 0..30 {
        p.apply(Event::Persons(vec!["42".into(), "pA".into(), "__".into()]));
        p.apply(Event::Faces(vec!["7".into(), "fA".into()]));
        if let Err(e) = f.follow(&mut t, &p) {
            said.push(e);
        }
    }
    assert_eq!(said.len(), 1, "{said:?}");
    for id in ["\"42\"", "\"__\"", "\"7\""] {
        assert!(said[0].contains(id), "{id} not said: {said:?}");
    }
    assert!(t.subscribed.contains("/humans/persons/pA/face_id"));
    assert!(t.subscribed.contains("/humans/faces/fA/expression"));
    assert!(!t.subscribed.iter().any(|s| s.contains("42") || s.contains("/7/")));
    // Repeated lists never subscribe again.
    let once = t.subscribes;
    f.follow(&mut t, &p).unwrap();
    assert_eq!(t.subscribes, once);
}

/// Streams are read best effort (a best-effort reader matches both
/// kinds of writer), events reliably, face_id both ways; the mapping's
/// `[qos]` overrides a topic by its pattern.
#[test]
fn qos_by_kind_and_by_the_mapping() {
    let text = format!(
        "{}\n[qos]\n\"/humans/bodies/{{id}}/gesture\" = {{ reliability = \"best_effort\", depth = 3 }}\n\"/tf_static\" = {{ durability = \"any\" }}\n",
        map::DEFAULT
    );
    let model = profile::load(ProfileSource::embedded()).model.expect("clean");
    let (m, diags) = map::load("map.toml", &text, &model, &mut SourceMap::default());
    assert!(diags.is_empty(), "{diags:?}");
    let mut p = People::new(m.expect("fits"), model);
    p.apply(Event::Persons(vec!["pA".into()]));
    p.apply(Event::Bodies(vec!["bA".into()]));
    let (w, _) = wanted(&p);
    let q = |t: &str| w.get(t).map(|w| w.qos).expect(t);
    assert_eq!(q("/humans/persons/tracked").reliability, Reliability::BestEffort);
    assert_eq!(q("/tf").reliability, Reliability::BestEffort);
    assert_eq!(q("/intents").reliability, Reliability::Reliable);
    assert_eq!(q("/humans/persons/pA/face_id").durability, Durability::Any);
    let g = q("/humans/bodies/bA/gesture");
    assert_eq!((g.reliability, g.depth), (Reliability::BestEffort, 3));
    assert_eq!(q("/tf_static").durability, Durability::Any);
    // Without the override, gestures are reliable.
    let (w, _) = wanted(&people_with(&p));
    assert_eq!(
        w.get("/humans/bodies/bA/gesture").map(|w| w.qos.reliability),
        Some(Reliability::Reliable)
    );
}

/// The shipped mapping's people, tracking what `p` tracks.
fn people_with(p: &People) -> People {
    let mut q = people();
    let (persons, faces, bodies) = p.tracked();
    q.apply(Event::Persons(persons.to_vec()));
    q.apply(Event::Faces(faces.to_vec()));
    q.apply(Event::Bodies(bodies.to_vec()));
    q
}

#[test]
fn a_qos_entry_names_a_topic_of_the_mapping() {
    let text = format!("{}\n[qos]\n\"/humans/faces/trackd\" = {{ depth = 0 }}\n", map::DEFAULT);
    let model = profile::load(ProfileSource::embedded()).model.expect("clean");
    let mut sources = SourceMap::default();
    let (m, diags) = map::load("map.toml", &text, &model, &mut sources);
    assert!(m.is_none());
    let all: Vec<String> = diags.iter().map(|d| crate::diag::render::human(d, &sources)).collect();
    let all = all.join("\n");
    assert!(all.contains("is not a topic this mapping subscribes to"), "{all}");
    assert!(all.contains("did you mean `/humans/faces/tracked`?"), "{all}");
    assert!(all.contains("a depth of 0 keeps nothing"), "{all}");
}
