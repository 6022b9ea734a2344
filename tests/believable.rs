//! The default profile as people watching the example recordings see it:
//! motives switch as fast as people expect (after each satisfying event the
//! winner and the emotion change within half a second), and speech,
//! gesture, face and EmotionML agree (every action of every example, in both
//! dialects, carries the emotion of the tick that emitted it, and what it
//! says and shows was chosen for that emotion and that winner). The windows
//! themselves are the scenarios of `tests/scenarios/` (`tests/scenarios.rs`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::collections::BTreeMap;
use std::sync::Arc;

use appraise::model::Model;
use appraise::profile::{self, ProfileSource};
use quick_xml::Reader;
use quick_xml::events::Event;

fn model() -> Arc<Model> {
    profile::load(ProfileSource::embedded()).model.unwrap()
}

fn examples() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(common::root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// One tick of a trace: time, winner, emotion, the action's id.
struct Line {
    t: f64,
    winner: Option<String>,
    emotion: String,
    action: Option<String>,
}

/// Replay an example through the binary, as a user does: the trace lines
/// and the action documents of a dialect.
fn replay(example: &str, dialect: &str) -> (Vec<Line>, String) {
    let dir = common::tempdir();
    let trace = dir.path().join("trace.jsonl");
    let recording = format!("examples/{example}.jsonl");
    let out = common::appraise(&[
        "run",
        &recording,
        "--dialect",
        dialect,
        "--trace",
        common::arg(&trace),
        "-q",
    ]);
    assert_eq!(out.code, Some(0), "{example}: {}", out.stderr);
    let lines = std::fs::read_to_string(&trace)
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            Line {
                t: v["t"].as_f64().unwrap(),
                winner: v["winner"].as_str().map(str::to_string),
                emotion: v["emotion"].as_str().unwrap().to_string(),
                action: v["action"].as_str().map(str::to_string),
            }
        })
        .collect();
    (lines, out.stdout)
}

/// The satisfying events of the examples: the frame's time, the motive it
/// satisfies (or, for a command, engages), and what happens. The test
/// checks that the frame at that time is where the motive's event is.
const EVENTS: &[(&str, f64, &str, &str)] = &[
    ("first_encounter", 2.5, "CaptureSkeleton", "the skeleton is captured"),
    ("first_encounter", 4.0, "Greeting", "greeted back with both hands"),
    ("greeted_back", 2.0, "CaptureSkeleton", "the skeleton is captured"),
    ("greeted_back", 3.0, "Greeting", "greeted back with one hand"),
    ("turned_away", 2.0, "CaptureSkeleton", "the skeleton is captured"),
    ("engagement_lost", 0.5, "Greeting", "greeted back"),
    ("too_close", 0.3, "Greeting", "greeted back"),
    (
        "too_close",
        7.2,
        "SelfPreservation",
        "steps back out of the intimate zone",
    ),
    ("crowded", 0.5, "Greeting", "greeted back"),
    (
        "crowded",
        9.1,
        "SelfPreservation",
        "steps back out of the intimate zone",
    ),
    ("command", 0.3, "Greeting", "greeted back"),
    ("command", 2.0, "ObeyHumans", "the command is given"),
    ("stop_command", 0.3, "Greeting", "greeted back"),
    ("stop_command", 4.0, "ObeyHumans", "the command is given"),
    ("two_partners", 0.5, "Greeting", "the first partner greets back"),
    ("two_partners", 8.0, "Greeting", "the second partner greets back"),
    ("left_alone", 0.5, "Greeting", "greeted back"),
];

const EPS: f64 = 1e-9;

#[test]
fn after_each_satisfying_event_winner_and_emotion_change_within_half_a_second() {
    let mut report = Vec::new();
    for &(example, t0, motive, what) in EVENTS {
        let (lines, _) = replay(example, "bml");
        let before = lines.iter().rev().find(|l| l.t < t0 - EPS).unwrap();
        let within: Vec<&Line> = lines
            .iter()
            .filter(|l| l.t >= t0 - EPS && l.t <= t0 + 0.5 + EPS)
            .collect();
        // The event belongs to the motive: it was winning before, or (a
        // command) it wins after.
        let engages = motive == "ObeyHumans";
        if engages {
            assert_ne!(
                before.winner.as_deref(),
                Some(motive),
                "{example} {t0}: {motive} wins before {what}"
            );
        } else {
            assert_eq!(
                before.winner.as_deref(),
                Some(motive),
                "{example} {t0}: who wins before {what}"
            );
        }
        let switched = within.iter().find(|l| {
            l.winner != before.winner
                && l.emotion != before.emotion
                && (!engages || l.winner.as_deref() == Some(motive))
        });
        let Some(at) = switched else {
            panic!(
                "{example}: {what} at {t0} s: the winner ({:?}) and the emotion ({}) do not both change within 0.5 s: {:?}",
                before.winner,
                before.emotion,
                within
                    .iter()
                    .map(|l| (l.t, l.winner.clone(), l.emotion.clone()))
                    .collect::<Vec<_>>()
            );
        };
        report.push(format!(
            "{example} {t0:.1} s, {what}: {:?}/{} -> {:?}/{} after {:.1} s",
            before.winner,
            before.emotion,
            at.winner,
            at.emotion,
            at.t - t0
        ));
    }
    eprintln!("{}", report.join("\n"));
}

/// What one action document says and shows.
#[derive(Debug, Default)]
struct Shown {
    id: String,
    category: Option<String>,
    motive: Option<String>,
    speech: Option<String>,
    gesture: Option<String>,
    face: Option<String>,
}

/// Parse one document of either dialect.
fn shown(doc: &str) -> Shown {
    let mut reader = Reader::from_str(doc);
    let mut s = Shown::default();
    let mut in_text = false;
    let mut in_motive = false;
    loop {
        let event = reader.read_event().unwrap();
        let attrs = |e: &quick_xml::events::BytesStart| -> BTreeMap<String, String> {
            e.attributes()
                .map(|a| {
                    let a = a.unwrap();
                    (
                        String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                        a.unescape_value().unwrap().into_owned(),
                    )
                })
                .collect()
        };
        match &event {
            Event::Start(e) | Event::Empty(e) => {
                let a = attrs(e);
                match e.name().as_ref() {
                    b"bml" => s.id = a["id"].clone(),
                    b"behaviour" => {
                        s.id = a["id"].clone();
                        s.category = a.get("emotion").cloned();
                        s.motive = a.get("motive").cloned();
                    }
                    b"category" => s.category = a.get("name").cloned(),
                    b"gesture" => s.gesture = a.get("lexeme").or_else(|| a.get("name")).cloned(),
                    b"faceLexeme" => s.face = a.get("lexeme").cloned(),
                    b"face" => s.face = a.get("expression").cloned(),
                    b"text" | b"speech" => in_text = matches!(event, Event::Start(_)),
                    b"motive" => in_motive = matches!(event, Event::Start(_)),
                    _ => {}
                }
            }
            Event::Text(t) if in_text => s.speech.get_or_insert_with(String::new).push_str(&t.decode().unwrap()),
            Event::GeneralRef(r) if in_text => {
                let c = match r.decode().unwrap().as_ref() {
                    "apos" => "'",
                    "quot" => "\"",
                    "amp" => "&",
                    "lt" => "<",
                    "gt" => ">",
                    other => panic!("unexpected entity {other}"),
                };
                s.speech.get_or_insert_with(String::new).push_str(c);
            }
            Event::Text(t) if in_motive => s.motive = Some(t.decode().unwrap().into_owned()),
            Event::End(_) => {
                in_text = false;
                in_motive = false;
            }
            Event::Eof => break,
            _ => {}
        }
    }
    s
}

/// The faces people read as pleased and as displeased: a smile shown with
/// a word of negative valence (or a frown with a positive one) is a robot
/// out of step with itself.
const SMILES: &[&str] = &["smile", "broad_smile", "SMILE", "BROAD_SMILE"];
const FROWNS: &[&str] = &[
    "frown",
    "anger",
    "fear",
    "sad",
    "disgust",
    "LOWER_BROWS",
    "ANGER",
    "FEAR",
    "SAD",
    "DISGUST",
];

/// Whether a face agrees with the valence of an emotion at that angle.
fn face_fits(face: &str, angle_deg: f64) -> bool {
    let valence = angle_deg.to_radians().cos();
    !(SMILES.contains(&face) && valence < -EPS || FROWNS.contains(&face) && valence > EPS)
}

#[test]
fn every_action_of_every_example_says_and_shows_its_ticks_emotion_in_both_dialects() {
    let m = model();
    let mut actions = 0;
    for example in examples() {
        for dialect in ["bml", "robin"] {
            let (lines, docs) = replay(&example, dialect);
            let by_id: BTreeMap<&str, &Line> = lines
                .iter()
                .filter_map(|l| l.action.as_deref().map(|a| (a, l)))
                .collect();
            assert_eq!(
                by_id.len(),
                docs.lines().count(),
                "{example} {dialect}: one document per action in the trace"
            );
            for doc in docs.lines() {
                let s = shown(doc);
                let tick = by_id[s.id.as_str()];
                let here = format!("{example} {dialect} {} at {} s", s.id, tick.t);
                // EmotionML (or ROBIN's attribute) is the tick's emotion and
                // its winner.
                let expected = (tick.emotion != "neutral").then(|| tick.emotion.clone());
                assert_eq!(s.category, expected, "{here}: the category");
                assert_eq!(s.motive, tick.winner, "{here}: the motive");
                // What it says and shows is one candidate of those for that
                // emotion and that winner.
                let emotion = m.space().id(&tick.emotion).unwrap();
                let winner = tick.winner.as_deref().map(|w| m.motive_by_name(w).unwrap());
                let range = appraise::engine::candidates(&m, emotion, winner).unwrap();
                let b = &m.behaviours();
                let fits = b.candidates[range.start as usize..range.end as usize].iter().any(|c| {
                    let gesture = c.gesture.map(|g| {
                        let g = &b.gestures[g.index()];
                        if dialect == "bml" {
                            g.lexeme.clone()
                        } else {
                            g.name.clone()
                        }
                    });
                    let face = c.face.map(|(f, _)| {
                        let f = &b.faces[f.index()];
                        if dialect == "bml" {
                            f.lexeme.clone()
                        } else {
                            f.name.clone()
                        }
                    });
                    gesture == s.gesture && face == s.face && c.speech == s.speech
                });
                assert!(
                    fits,
                    "{here}: {s:?} is none of the candidates for {} under {:?}",
                    tick.emotion, tick.winner
                );
                let angle = m.space().angle(emotion).unwrap_or(0.0);
                if let Some(face) = &s.face {
                    assert!(
                        face_fits(face, angle),
                        "{here}: the face {face} does not fit {}",
                        tick.emotion
                    );
                }
                actions += 1;
            }
        }
    }
    assert!(actions > 50, "{actions} actions");
}

#[test]
fn every_face_of_the_default_profile_fits_the_valence_of_its_emotion() {
    let m = model();
    let b = &m.behaviours();
    let mut misfits = Vec::new();
    for e in 0..m.space().words() {
        let emotion = appraise::model::EmotionId(e as u16);
        let Some(angle) = m.space().angle(emotion) else {
            continue;
        };
        let mut motives: Vec<Option<appraise::model::MotiveId>> = vec![None];
        motives.extend((0..m.motives().len()).map(|i| Some(appraise::model::MotiveId(i as u16))));
        for motive in motives {
            let Some(range) = appraise::engine::candidates(&m, emotion, motive) else {
                continue;
            };
            for c in &b.candidates[range.start as usize..range.end as usize] {
                if let Some((f, _)) = c.face {
                    let face = &b.faces[f.index()].name;
                    if !face_fits(face, angle) {
                        misfits.push(format!("{} {face}: {:?}", m.space().name(emotion), c.speech));
                    }
                }
            }
        }
    }
    misfits.sort();
    misfits.dedup();
    assert!(misfits.is_empty(), "{misfits:#?}");
}
