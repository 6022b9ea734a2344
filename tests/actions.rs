//! Behaviour selection and the XML actions.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::sync::Arc;

use appraise::engine::{Action, Tick};
use appraise::model::Model;
use appraise::output::xml::{self, Dialect};
use appraise::profile::{self, ProfileSource};
use appraise::replay::Session;
use proptest::prelude::*;
use quick_xml::Reader;
use quick_xml::events::Event;

/// The paper's profile: its actions are the recorded snapshots (the
/// default profile's are held by `tests/believable.rs` and the goldens).
fn model() -> Arc<Model> {
    profile::load(common::paper()).model.unwrap()
}

fn recordings() -> Vec<(String, String)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let mut out: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .map(|p| {
            (
                p.file_stem().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// Replay a recording; return (tick, action) for every action.
fn actions(model: &Arc<Model>, text: &str, seed: u64) -> Vec<(Tick, Action)> {
    let mut s = Session::new(model, appraise::config::SessionConfig::seeded(seed));
    let mut out = Vec::new();
    for line in text.lines() {
        if let Some(t) = s.feed(line).unwrap() {
            if let Some(a) = t.action {
                out.push((t.tick.clone(), a));
            }
        }
    }
    out
}

fn documents(model: &Arc<Model>, text: &str, seed: u64, dialect: Dialect) -> String {
    let mut buf = Vec::new();
    for (t, a) in actions(model, text, seed) {
        xml::write_action(&mut buf, model, &t, &a, dialect, false).unwrap();
    }
    String::from_utf8(buf).unwrap()
}

/// Parse a document completely; return the text of every element named `tag`.
fn well_formed(doc: &str, tag: &[u8]) -> Vec<String> {
    let mut reader = Reader::from_str(doc);
    reader.config_mut().check_end_names = true;
    let (mut depth, mut roots, mut texts, mut inside) = (0i32, 0, Vec::new(), false);
    loop {
        match reader.read_event().unwrap_or_else(|e| panic!("{e} in {doc}")) {
            Event::Start(e) => {
                if depth == 0 {
                    roots += 1;
                }
                depth += 1;
                inside = e.name().as_ref() == tag;
                for a in e.attributes() {
                    a.unwrap();
                }
            }
            Event::Empty(e) => {
                if depth == 0 {
                    roots += 1;
                }
                for a in e.attributes() {
                    a.unwrap();
                }
            }
            Event::End(_) => {
                depth -= 1;
                inside = false;
            }
            Event::Text(t) if inside => texts.push(t.decode().unwrap().into_owned()),
            Event::GeneralRef(r) if inside => {
                let name = r.decode().unwrap();
                let c = match name.as_ref() {
                    "amp" => "&",
                    "lt" => "<",
                    "gt" => ">",
                    "quot" => "\"",
                    "apos" => "'",
                    other => panic!("unexpected entity {other}"),
                };
                match texts.last_mut() {
                    Some(last) => last.push_str(c),
                    None => texts.push(c.to_string()),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!((depth, roots), (0, 1), "{doc}");
    texts
}

#[test]
fn actions_of_every_recording_in_both_dialects() {
    let m = model();
    for (name, text) in recordings() {
        for (dialect, label) in [(Dialect::Bml, "bml"), (Dialect::Robin, "robin")] {
            let docs = documents(&m, &text, 0, dialect);
            assert!(!docs.is_empty(), "{name} emits no action");
            for doc in docs.lines() {
                well_formed(doc, b"speech");
            }
            insta::assert_snapshot!(format!("{name}_{label}"), docs);
        }
    }
}

#[test]
fn bml_blocks_carry_what_a_realizer_needs() {
    let m = model();
    let (_, text) = recordings().into_iter().find(|(n, _)| n == "first_encounter").unwrap();
    let docs = documents(&m, &text, 0, Dialect::Bml);
    let mut ids = std::collections::HashSet::new();
    for doc in docs.lines() {
        assert!(
            doc.starts_with(r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="a"#),
            "{doc}"
        );
        assert!(doc.contains(r#"characterId="ROBIN" composition="REPLACE""#));
        assert!(doc.contains(r#"<emotion xmlns="http://www.w3.org/2009/10/emotionml""#));
        assert!(
            doc.contains("<speech id=") && doc.contains("<gesture id=") && doc.contains("<faceLexeme id="),
            "{doc}"
        );
        let id = doc
            .split("id=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .to_string();
        assert!(ids.insert(id), "ids are unique");
        for value in doc.split("<dimension name=").skip(1) {
            let v: f64 = value
                .split("value=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            assert!((0.0..=1.0).contains(&v), "EmotionML values live in [0, 1]: {doc}");
        }
    }
}

#[test]
fn same_seed_same_bytes_and_different_seeds_differ() {
    let m = model();
    let recs = recordings();
    let all = |seed| {
        recs.iter()
            .map(|(_, t)| documents(&m, t, seed, Dialect::Bml))
            .collect::<String>()
    };
    assert_eq!(all(7), all(7));
    let choices = |seed| {
        recs.iter()
            .flat_map(|(_, t)| actions(&m, t, seed))
            .map(|(_, a)| a.candidate)
            .collect::<Vec<_>>()
    };
    let base = choices(0);
    assert!((1..5).any(|s| choices(s) != base), "seeds 1..5 all chose like seed 0");
}

#[test]
fn never_the_same_candidate_twice_in_a_row() {
    let m = model();
    for (name, text) in recordings() {
        for seed in 0..20 {
            let picks: Vec<u32> = actions(&m, &text, seed).into_iter().map(|(_, a)| a.candidate).collect();
            for w in picks.windows(2) {
                assert_ne!(w[0], w[1], "{name} seed {seed}: {picks:?}");
            }
        }
    }
}

#[test]
fn motive_specific_candidates_come_first() {
    let m = model();
    let sp = m.motive_by_name("SelfPreservation").unwrap();
    let afraid = m.space().id("afraid").unwrap();
    let range = appraise::engine::candidates(&m, afraid, Some(sp)).unwrap();
    let speech = m.behaviours().candidates[range.start as usize].speech.clone().unwrap();
    assert!(speech.contains("step back"), "{speech}");
    // An emotion with no motive-specific entry falls back to the general ones.
    let general = appraise::engine::candidates(&m, afraid, None).unwrap();
    assert_ne!(range, general);
}

#[test]
fn the_trace_names_the_action() {
    let m = model();
    let (_, text) = recordings().into_iter().find(|(n, _)| n == "first_encounter").unwrap();
    let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
    let mut named = 0;
    for line in text.lines() {
        let t = s.feed(line).unwrap().unwrap();
        let mut buf = Vec::new();
        let id = t.action.as_ref().map(xml::action_id);
        appraise::output::trace::write_line(&mut buf, &m, &t, id.as_deref(), false).unwrap();
        let v: serde_json::Value = serde_json::from_slice(&buf).unwrap();
        match &t.action {
            Some(a) => {
                assert_eq!(v["action"], format!("a{}", a.seq));
                named += 1;
            }
            None => assert!(v["action"].is_null()),
        }
    }
    assert!(named > 0);
}

/// A TOML basic string for arbitrary text.
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn speech_round_trips_or_is_refused_at_load(speech in "(\\PC|[\"'<>&\\\\\u{0}-\u{1f}\u{7f}]){1,40}") {
        let overlay = format!("=== behaviours/zz.toml\n[[behaviour]]\nemotion = \"content\"\nmotive = \"SelfEntertainment\"\ncandidates = [{{ speech = {} }}]\n", toml_string(&speech));
        let loaded = profile::load(common::paper_overlay(&overlay));
        match &loaded.model {
            None => {
                let d = loaded.diagnostics.iter().find(|d| d.is_error()).unwrap();
                prop_assert!(d.span.is_some(), "unpositioned: {:?}", d);
                prop_assert!(speech.chars().any(char::is_control), "refused clean text: {:?}", d.message);
            }
            Some(m) => {
                prop_assert!(!speech.chars().any(char::is_control));
                let se = m.motive_by_name("SelfEntertainment").unwrap();
                let sleepy = m.space().id("content").unwrap();
                let range = appraise::engine::candidates(m, sleepy, Some(se)).unwrap();
                let action = Action { seq: 1, candidate: range.start, emotion: sleepy, motive: Some(se) };
                let tick = Tick::new(m);
                for (dialect, tag) in [(Dialect::Bml, b"text".as_slice()), (Dialect::Robin, b"speech".as_slice())] {
                    let mut buf = Vec::new();
                    xml::write_action(&mut buf, m, &tick, &action, dialect, false).unwrap();
                    let doc = String::from_utf8(buf).unwrap();
                    prop_assert_eq!(doc.matches('\n').count(), 1);
                    let texts = well_formed(&doc, tag);
                    prop_assert_eq!(texts.concat(), speech.clone());
                }
            }
        }
    }
}

#[test]
fn the_emotionml_vocabulary_document_lists_the_28_words() {
    let doc = include_str!("../docs/russell-circumplex-28.emotionml");
    well_formed(doc, b"item");
    let m = model();
    let listed: Vec<&str> = doc
        .split("<item name=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    let words: Vec<&str> = m.space().names().take(m.space().words()).collect();
    assert_eq!(listed, words);
}

#[test]
fn the_category_set_names_the_profiles_vocabulary() {
    let root = env!("CARGO_MANIFEST_DIR");
    let read = |p: &str| {
        std::fs::read_to_string(format!("{root}/{p}"))
            .unwrap()
            .replace("sleepy", "drowsy")
    };
    let space = read("emotions/space.toml");
    let emitted = |space: &str| {
        let source = ProfileSource::embedded()
            .with_file("emotions/space.toml", space)
            .with_file("behaviours/emotions.toml", &read("behaviours/emotions.toml"))
            .with_file("behaviours/motives.toml", &read("behaviours/motives.toml"));
        let model = profile::load(source).model.unwrap();
        let text = std::fs::read_to_string(format!("{root}/examples/nobody.jsonl")).unwrap();
        let (tick, action) = actions(&model, &text, 0).remove(0);
        let mut out = Vec::new();
        xml::write_action(&mut out, &model, &tick, &action, Dialect::Bml, false).unwrap();
        String::from_utf8(out).unwrap()
    };
    let declared = space.replace(
        "neutral_radius = 0.1",
        "neutral_radius = 0.1\nvocabulary = \"urn:my-lab:robot-28\"",
    );
    assert!(emitted(&declared).contains(r#"category-set="urn:my-lab:robot-28""#));
    assert!(emitted(&space).contains(r#"category-set="urn:appraise:vocabulary:undeclared""#));
    let russell = model();
    assert_eq!(
        russell.space().vocabulary,
        "urn:appraise:vocabulary:russell-circumplex-28"
    );
}
