//! Explanations (`run --why`, `appraise explain`): an explaining tick is
//! the same tick; what `why` records agrees with what the tick did; the
//! explanation of the paper's "annoyed" scenario names its causes and its
//! JSON agrees with the trace; a trace and its frames explain alike.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use std::path::{Path, PathBuf};
use std::sync::Arc;

use appraise::engine::{Event, Reason};
use appraise::model::Model;
use appraise::output::{trace, why::WhyLine};
use appraise::profile::{self, ProfileSource};
use appraise::replay::Session;
use appraise::scenario::{self, Input};
use appraise::source::SourceMap;

mod common;

use common::root;

/// The binary in the repository root: (status, stdout, stderr).
fn appraise(args: &[&str]) -> (i32, String, String) {
    common::appraise(args).parts()
}

/// The paper's profile, whose scenario `annoyed` is the paper's example.
fn model() -> Arc<Model> {
    profile::load(common::paper()).model.unwrap()
}

fn recordings() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .collect();
    out.sort();
    assert!(out.len() >= 5, "{out:?}");
    out
}

/// Every tick of every shipped recording and scenario, plain and
/// explaining: the same trace, and a `why` that agrees with the tick.
#[test]
fn explaining_changes_no_tick_and_why_agrees_with_each_tick() {
    // The paper's profile, the lively one (per-second decay, decaying only
    // when nothing is perceived) and the default (the held-out sessions are
    // its timelines).
    let lively = profile::load(ProfileSource::from_dir(&root().join("profiles/lively")))
        .model
        .unwrap();
    assert_eq!(
        lively.arousal().decay_when,
        appraise::model::DecayWhen::Zero,
        "the lively profile reads Algorithm 1 the other way"
    );
    for (model, scenarios) in [
        (model(), root().join("profiles/paper/tests/scenarios")),
        (lively, root().join("profiles/lively/tests/scenarios")),
        (
            profile::load(ProfileSource::embedded()).model.unwrap(),
            root().join("tests/heldout"),
        ),
    ] {
        explaining_agrees(model, &scenarios);
    }
}

fn explaining_agrees(model: Arc<Model>, scenarios: &Path) {
    let mut inputs: Vec<(String, Vec<String>)> = recordings()
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            (p.display().to_string(), text.lines().map(str::to_string).collect())
        })
        .collect();
    // The scenarios' timelines, as frame lines of their own.
    let mut timelines = Vec::new();
    for e in std::fs::read_dir(scenarios).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = scenario::load(&p, &model, &mut SourceMap::default()).unwrap();
            if let Input::Timeline(frames) = s.input {
                timelines.push((p.display().to_string(), frames));
            }
        }
    }
    // The paper's scenarios and the held-out sessions are timelines; the
    // lively ones recordings.
    let timelines_expected = if scenarios.to_string_lossy().contains("lively") {
        0
    } else {
        5
    };
    assert!(timelines.len() >= timelines_expected);
    let mut checked = 0;
    let mut events = std::collections::BTreeSet::new();
    let mut reasons = std::collections::BTreeSet::new();
    let mut check_tick =
        |name: &str, plain: &Session, explained: &Session, events: &mut std::collections::BTreeSet<&'static str>| {
            let (a, b) = (plain.last_ticked(), explained.last_ticked());
            assert_eq!(a.tick, b.tick, "{name}: the explaining tick differs");
            assert!(a.why.is_none());
            let why = b.why.unwrap();
            let mut plain_line = Vec::new();
            trace::write_line(&mut plain_line, &model, a.tick, None, false).unwrap();
            let mut line = Vec::new();
            trace::write_explained(&mut line, &model, b.tick, None, false, why, b.percepts).unwrap();
            let text = String::from_utf8(line).unwrap();
            let read = trace::read_line(&text).unwrap();
            let w: &WhyLine = read.why.as_ref().unwrap();
            // Without its `why`, the explained line is the plain line.
            let cut = text.find(",\"why\":").unwrap();
            assert_eq!(format!("{}}}\n", &text[..cut]), String::from_utf8(plain_line).unwrap());
            for (i, (m, r)) in model.motives().iter().zip(&b.tick.motives).enumerate() {
                let mw = &why.motives[i];
                let (_, line_w) = &w.motives.0[i];
                assert_eq!(line_w.triggering, mw.triggering);
                assert_eq!(line_w.s_before, mw.s_before);
                let ok = match r.event {
                    Event::Engaged => mw.triggering && mw.s_before.is_none(),
                    Event::Blocked => mw.triggering,
                    Event::None => !mw.triggering,
                    Event::Released => match mw.release {
                        Some(rel) => rel,
                        None => !mw.triggering,
                    },
                    Event::Satisfying => mw.satisfying,
                    Event::Dissatisfying => !mw.satisfying && mw.dissatisfying.unwrap_or(true),
                    Event::Steady => !mw.satisfying && mw.dissatisfying == Some(false),
                    Event::Inhibited | Event::Completed => mw.s_before.is_some(),
                };
                assert!(ok, "{name} t={}: {} {:?} with {mw:?}", b.tick.t, m.name, r.event);
                events.insert(r.event.as_str());
            }
            let eps = model.arousal().epsilon;
            let decays = match model.arousal().decay_when {
                appraise::model::DecayWhen::Unchanged => (b.tick.intensity - why.previous_intensity).abs() <= eps,
                appraise::model::DecayWhen::Zero => b.tick.intensity.abs() <= eps,
            };
            assert_eq!(
                decays,
                b.tick.arousal_event == appraise::engine::ArousalEvent::Decayed,
                "{name} t={}",
                b.tick.t
            );
            // Algorithm 2 from the recorded inputs gives the tick's valence.
            let (v0, target) = (why.valence_before, why.valence_target);
            let step = (target - v0).abs().min(model.valence().weight);
            let v = if target >= v0 { v0 + step } else { v0 - step };
            assert_eq!(v.clamp(-1.0, 1.0), b.tick.valence, "{name} t={}", b.tick.t);
            assert_eq!(why.decision.action, b.tick.action);
            // A choice never repeats the previous action's candidate.
            if let (Some(chosen), Some(excluded)) = (w.action.chosen, w.action.excluded) {
                assert_ne!(chosen, excluded, "{name} t={}", b.tick.t);
            }
            assert_eq!(w.action.chosen.is_some(), b.tick.action.is_some());
            assert_eq!(why.decision.reason == Reason::Chosen, b.tick.action.is_some());
            match (why.stimulus, b.tick.stimulus_source) {
                (Some(s), Some(c)) => {
                    assert_eq!(s.channel, c);
                    assert!(s.intensity <= b.tick.stimulus + 1e-12);
                    assert_eq!(w.stimulus.as_ref().unwrap().intensity, s.intensity);
                }
                (None, None) => assert_eq!(b.tick.stimulus, 0.0),
                other => panic!("{name}: {other:?}"),
            }
            checked += 1;
        };
    for (name, lines) in &mut inputs {
        let mut plain = Session::new(&model, appraise::config::SessionConfig::seeded(7));
        let mut explained = Session::new(&model, appraise::config::SessionConfig::seeded(7)).explaining();
        for line in lines.iter() {
            let (a, b) = (
                plain.feed(line).map(|t| t.map(|t| t.tick.clone())),
                explained.feed(line).map(|t| t.map(|t| t.tick.clone())),
            );
            assert_eq!(a.is_ok(), b.is_ok());
            if let (Ok(Some(_)), Ok(Some(_))) = (a, b) {
                check_tick(name, &plain, &explained, &mut events);
                reasons.insert(explained.last_ticked().why.unwrap().decision.reason.as_str());
            }
        }
    }
    for (name, frames) in &timelines {
        let mut plain = Session::new(&model, appraise::config::SessionConfig::seeded(3));
        let mut explained = Session::new(&model, appraise::config::SessionConfig::seeded(3)).explaining();
        for f in frames {
            plain.feed_frame(f);
            explained.feed_frame(f);
            check_tick(name, &plain, &explained, &mut events);
        }
    }
    assert!(checked > 1000, "{checked}");
    // The checks met every kind of event and reason worth explaining.
    for e in [
        "engaged",
        "released",
        "satisfying",
        "dissatisfying",
        "inhibited",
        "completed",
        "none",
    ] {
        assert!(events.contains(e), "no `{e}` among {events:?}");
    }
    for r in ["chosen", "already_acted", "dwelling", "cooling_down"] {
        assert!(reasons.contains(r), "no `{r}` among {reasons:?}");
    }
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

#[test]
fn the_annoyed_scenario_is_explained_by_its_winner_condition_and_stimulus() {
    let (code, text, err) = appraise(&[
        "explain",
        "profiles/paper/tests/scenarios/annoyed.toml",
        "--at",
        "5.5",
        "--profile",
        "profiles/paper",
    ]);
    assert_eq!(code, 0, "{err}");
    for want in [
        "At 5.50 s (tick 55) the robot is annoyed",
        "121.74°",
        "annoyed's sector [119.50°, 130.50°)",
        "Interact wins",
        "its satisfying condition `looking == forward` does not hold (looking = away)",
        "s = 0.7 comes from hand_gesture = stop_sign (intensity 0.7)",
        "in the social zone",
    ] {
        assert!(text.contains(want), "missing {want:?} in:\n{text}");
    }
    // The JSON agrees with the trace line of that tick, as `run` writes it.
    let (code, out, err) = appraise(&[
        "explain",
        "profiles/paper/tests/scenarios/annoyed.toml",
        "--at",
        "5.5",
        "--json",
        "--profile",
        "profiles/paper",
    ]);
    assert_eq!(code, 0, "{err}");
    let report = json(&out);
    let at = &report["at"];
    let model = model();
    let s = scenario::load(
        &root().join("profiles/paper/tests/scenarios/annoyed.toml"),
        &model,
        &mut SourceMap::default(),
    )
    .unwrap();
    let Input::Timeline(frames) = &s.input else { panic!() };
    let mut session = Session::new(&model, s.config()).explaining();
    let mut line = Vec::new();
    for f in frames {
        let t = session.feed_frame(f);
        if t.tick.tick == 55 {
            let done = session.last_ticked();
            trace::write_explained(
                &mut line,
                &model,
                done.tick,
                None,
                false,
                done.why.unwrap(),
                done.percepts,
            )
            .unwrap();
            break;
        }
    }
    let traced = json(std::str::from_utf8(&line).unwrap());
    for (ours, theirs) in [
        ("t", "t"),
        ("emotion", "emotion"),
        ("angle_deg", "angle_deg"),
        ("radius", "radius"),
        ("valence", "valence"),
        ("arousal", "arousal"),
    ] {
        assert_eq!(at[ours], traced[theirs], "{ours}");
    }
    assert_eq!(at["blend"], traced["blend"]);
    assert_eq!(at["winner"]["name"], traced["winner"]);
    assert_eq!(
        at["winner"]["satisfaction"],
        traced["motives"]["Interact"]["satisfaction"]
    );
    assert_eq!(
        at["winner"]["s_before"],
        traced["why"]["motives"]["Interact"]["s_before"]
    );
    assert_eq!(
        at["winner"]["cause"]["holds"],
        traced["why"]["motives"]["Interact"]["satisfying"]
    );
    assert_eq!(at["arousal_cause"]["intensity"], traced["intensity"]);
    assert_eq!(at["arousal_cause"]["stimulus"], traced["stimulus"]);
    assert_eq!(at["arousal_cause"]["source"], traced["why"]["stimulus"]);
    assert_eq!(at["arousal_cause"]["zone"], traced["zone"]);
    assert_eq!(at["arousal_cause"]["event"], traced["arousal_event"]);
    assert_eq!(at["valence_cause"]["target"], traced["why"]["valence"]["target"]);
    assert_eq!(at["action"]["reason"], traced["why"]["action"]["reason"]);
    assert_eq!(at["percepts"], traced["why"]["percepts"]);
}

#[test]
fn a_trace_and_its_frames_explain_alike_and_since_says_what_changed() {
    let dir = tempfile::tempdir().unwrap();
    let trace_path = dir.path().join("fe.trace");
    let trace_arg = trace_path.to_str().unwrap();
    let (code, _, err) = appraise(&["run", "examples/first_encounter.jsonl", "--trace", trace_arg, "--why"]);
    assert_eq!(code, 0, "{err}");
    let args = ["--at", "6", "--since", "2", "--json"];
    let (c1, from_trace, e1) = appraise(&[&["explain", trace_arg][..], &args].concat());
    let (c2, from_frames, e2) = appraise(&[&["explain", "examples/first_encounter.jsonl"][..], &args].concat());
    assert_eq!((c1, c2), (0, 0), "{e1}{e2}");
    assert_eq!(from_trace, from_frames);
    let report = json(&from_trace);
    assert_eq!(report["since"]["t"], 2.0);
    assert_eq!(report["at"]["t"], 6.0);
    let changes = report["changes"].as_array().unwrap();
    let all: String = changes
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        all.contains("The winner changed from CaptureSkeleton to Interact"),
        "{all}"
    );
    assert!(all.contains("head_gesture appeared (nod)"), "{all}");
    // The plain trace is the explained one without `why`.
    let (_, plain, _) = appraise(&["run", "examples/first_encounter.jsonl", "--trace", "-"]);
    let explained = std::fs::read_to_string(&trace_path).unwrap();
    for (p, e) in plain.lines().zip(explained.lines()) {
        let mut e = json(e);
        e.as_object_mut().unwrap().remove("why");
        assert_eq!(json(p), e);
    }
    assert_eq!(plain.lines().count(), explained.lines().count());
}

#[test]
fn what_cannot_be_explained_is_said_plainly() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.trace");
    let (code, _, _) = appraise(&["run", "examples/nobody.jsonl", "--trace", plain.to_str().unwrap()]);
    assert_eq!(code, 0);
    let (code, _, err) = appraise(&["explain", plain.to_str().unwrap(), "--at", "1"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("has no `why`: write the trace with `appraise run FRAMES --trace FILE --why`"),
        "{err}"
    );
    let (code, _, err) = appraise(&["explain", "examples/nobody.jsonl", "--at", "-1"]);
    assert_eq!(code, 1);
    assert!(err.contains("no tick at or before -1 s: the first is at 0 s"), "{err}");
    let (code, _, err) = appraise(&["explain", "examples/nobody.jsonl", "--at", "1", "--since", "2"]);
    assert_eq!(code, 2);
    assert!(err.contains("--since 2 is after --at 1"), "{err}");
    // A trace of the lively profile explained with the paper's is refused.
    let lively = dir.path().join("lively.trace");
    let lively_arg = lively.to_str().unwrap();
    let (code, _, _) = appraise(&[
        "run",
        "examples/nobody.jsonl",
        "--profile",
        "profiles/lively",
        "--trace",
        lively_arg,
        "--why",
    ]);
    assert_eq!(code, 0);
    let (code, _, err) = appraise(&["explain", lively_arg, "--at", "1"]);
    assert_eq!(code, 1);
    assert!(err.contains("the trace was written with another profile"), "{err}");
    let (code, _, err) = appraise(&["explain", lively_arg, "--at", "1", "--profile", "profiles/lively"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = appraise(&["explain", "examples/nothing-here.jsonl", "--at", "1"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
}
