//! Tests of who is around: matching faces to persons, the partner, forgetting.

use super::*;
use crate::profile::{self, ProfileSource};
use crate::ros::map;
use crate::ros::msgs::{Header, Quaternion, Transform, TransformStamped, Vector3};
use crate::source::SourceMap;

fn people() -> People {
    let model = profile::load(ProfileSource::embedded()).model.expect("clean");
    let (map, _) = map::load("map.toml", map::DEFAULT, &model, &mut SourceMap::default());
    People::new(map.expect("the shipped mapping fits"), model)
}

/// The symbol the expression channel was last given in `values`.
fn expression(p: &People, values: &[(ChannelId, Slot)]) -> Option<Option<String>> {
    let c = p.channels.expression?;
    let ChannelKind::Symbol(names) = &p.model.channel(c)?.kind else {
        return None;
    };
    values.iter().rev().find(|(id, _)| *id == c).map(|(_, s)| match s {
        Slot::Symbol(i) => names.get(usize::from(*i)).cloned(),
        _ => None,
    })
}

fn at(parent: &str, child: &str, x: f64) -> TfMessage {
    TfMessage {
        transforms: vec![TransformStamped {
            header: Header {
                frame_id: parent.into(),
                ..Header::default()
            },
            child_frame_id: child.into(),
            transform: Transform {
                translation: Vector3 { x, y: 0.0, z: 0.0 },
                rotation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            },
        }],
    }
}

/// A bystander's face listed first never stands for the partner's: the
/// partner's is the one its face_id names.
#[test]
fn the_partners_face_is_the_one_its_face_id_names() {
    let mut p = people();
    p.apply(Event::Persons(vec!["p1".into(), "p2".into()]));
    p.apply(Event::Faces(vec!["f1".into(), "f2".into()]));
    p.apply(Event::Engagement("p2".into(), 3));
    p.apply(Event::FaceOf("p1".into(), "f1".into()));
    // Before p2's face is known, neither face is the partner's.
    let v = p.apply(Event::Expression("f1".into(), "angry".into()));
    assert_eq!(expression(&p, &v), None);
    let v = p.apply(Event::FaceOf("p2".into(), "f2".into()));
    // Matched: no expression known for f2 yet.
    assert_eq!(expression(&p, &v), Some(None));
    let v = p.apply(Event::Expression("f2".into(), "happy".into()));
    assert_eq!(expression(&p, &v), Some(Some("smile".into())));
    let v = p.apply(Event::Expression("f1".into(), "angry".into()));
    assert_eq!(expression(&p, &v), None, "the bystander's expression reached the model");
    // p2 disengages: p1 (the first tracked) is the partner, and its
    // face's last expression counts.
    let v = p.apply(Event::Engagement("p2".into(), 1));
    assert_eq!(expression(&p, &v), Some(Some("angry".into())));
}

/// A pipeline that matches no one (no person manager): a lone tracked
/// face is the partner's; of two, neither is.
#[test]
fn without_matching_only_a_lone_face_counts() {
    let mut p = people();
    p.apply(Event::Persons(vec!["p1".into()]));
    p.apply(Event::Faces(vec!["f1".into()]));
    let v = p.apply(Event::Expression("f1".into(), "happy".into()));
    assert_eq!(expression(&p, &v), Some(Some("smile".into())));
    let v = p.apply(Event::Faces(vec!["f9".into(), "f1".into()]));
    assert_eq!(expression(&p, &v), Some(None));
}

/// The distance of a person without a frame of its own is its face's.
#[test]
fn a_person_without_a_frame_is_where_its_face_is() {
    let mut p = people();
    p.apply(Event::Persons(vec!["p1".into()]));
    p.apply(Event::Faces(vec!["f1".into(), "f2".into()]));
    p.apply(Event::FaceOf("p1".into(), "f2".into()));
    p.apply(Event::Tf(at("base_link", "face_f1", 3.0), false));
    p.apply(Event::Tf(at("base_link", "face_f2", 1.25), false));
    assert_eq!(p.distance, Some(1.25));
    p.apply(Event::Tf(at("base_link", "person_p1", 0.5), false));
    assert_eq!(p.distance, Some(0.5));
}

/// The empty id is nobody: `[""]` is no one present, and `["", "p1"]`
/// has p1 as the partner.
#[test]
fn the_empty_id_is_nobody() {
    let mut p = people();
    p.apply(Event::Persons(vec![String::new()]));
    assert_eq!(p.partner(), None);
    assert!(p.tracked().0.is_empty());
    p.apply(Event::Persons(vec![String::new(), "p1".into()]));
    assert_eq!(p.partner(), Some("p1"));
}

/// A disengaged bystander is not the partner when the engaged person
/// leaves, even as the nearest; nobody is, until someone else is
/// there. With `not_partner = []` the mapping lets him be.
#[test]
fn a_disengaged_bystander_is_not_the_partner() {
    let mut p = people();
    p.apply(Event::Persons(vec!["ben".into(), "anna".into()]));
    p.apply(Event::Engagement("ben".into(), 1));
    p.apply(Event::Engagement("anna".into(), 3));
    p.apply(Event::Tf(at("base_link", "person_ben", 4.0), false));
    assert_eq!(p.partner(), Some("anna"));
    p.apply(Event::Persons(vec!["ben".into()]));
    assert_eq!(p.partner(), None, "the disengaged bystander was addressed");
    p.apply(Event::Engagement("ben".into(), 2));
    assert_eq!(p.partner(), Some("ben"), "an engaging person is a partner");
    let mut map = p.map().clone();
    map.not_partner.clear();
    let model = std::sync::Arc::clone(&p.model);
    let mut q = People::new(map, model);
    q.apply(Event::Persons(vec!["ben".into()]));
    q.apply(Event::Engagement("ben".into(), 1));
    assert_eq!(q.partner(), Some("ben"));
}

/// A tracker that dies leaves no phantom: its last list is forgotten
/// after `forget_after`, while one that repeats stays.
#[test]
fn a_list_not_repeated_is_forgotten() {
    let s = 1_000_000_000_i64;
    let mut p = people();
    let forget = ns(p.map().forget_after_s);
    p.at(100 * s);
    p.apply(Event::Persons(vec!["p1".into()]));
    p.apply(Event::Faces(vec!["f1".into()]));
    p.at(100 * s + forget / 2);
    p.apply(Event::Faces(vec!["f1".into()]));
    p.at(100 * s + forget + 1);
    assert_eq!(p.partner(), None, "a phantom person stayed");
    assert_eq!(p.tracked().1, ["f1".to_string()], "a repeated list was forgotten");
}

/// A person whose frame stopped is no longer where it was last seen.
#[test]
fn a_stale_frame_is_no_distance() {
    let s = 1_000_000_000_i64;
    let mut p = people();
    let mut tf = at("base_link", "person_p1", 0.3);
    tf.transforms[0].header.stamp.sec = 100;
    p.at(100 * s);
    p.apply(Event::Persons(vec!["p1".into()]));
    p.apply(Event::Tf(tf, false));
    assert_eq!(p.distance, Some(0.3));
    p.apply(Event::Persons(vec!["p1".into()]));
    p.at(100 * s + ns(p.map().tf_max_age_s) + 1);
    assert_eq!(p.distance, None, "a stale frame still counted");
}
