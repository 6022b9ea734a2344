//! The mood and the personality (`emotions/mood.toml`): the baseline is
//! Mehrabian's mapping of the personality, the mood moves a little each
//! tick, a sustained episode leaves a mark that lasts and then fades, it
//! chooses among behaviours, and a profile without it is as before.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

mod common;

use std::sync::Arc;

use appraise::model::Model;
use appraise::profile::{self, ProfileSource};
use appraise::replay::Session;

fn lively() -> ProfileSource {
    ProfileSource::from_dir(&common::root().join("profiles/lively"))
}

fn model(source: ProfileSource) -> Arc<Model> {
    let loaded = profile::load(source);
    let rendered = common::rendered(&loaded);
    loaded.model.unwrap_or_else(|| panic!("the profile loads:\n{rendered}"))
}

/// The lively profile with another personality.
fn with_personality(traits: [f64; 5]) -> Arc<Model> {
    let [o, c, e, a, n] = traits;
    let text = std::fs::read_to_string(common::root().join("profiles/lively/emotions/mood.toml")).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let line = match line.split(" = ").next() {
            Some("openness") => format!("openness = {o}"),
            Some("conscientiousness") => format!("conscientiousness = {c}"),
            Some("extraversion") => format!("extraversion = {e}"),
            Some("agreeableness") => format!("agreeableness = {a}"),
            Some("neuroticism") => format!("neuroticism = {n}"),
            _ => line.to_string(),
        };
        out.push_str(&line);
        out.push('\n');
    }
    model(lively().with_file("emotions/mood.toml", &out))
}

/// Someone 30 cm away, looking at the robot.
fn too_close(t: f64) -> String {
    format!(
        r#"{{"t": {t:.1}, "human_present": true, "face": true, "skeleton": true, "distance": 0.3, "looking": "forward"}}"#
    )
}

/// Nobody there.
fn quiet(t: f64) -> String {
    format!(r#"{{"t": {t:.1}}}"#)
}

/// Run `frames(t)` at 10 Hz from `from` to `to` seconds; the mood's
/// (valence, arousal) at each tick.
fn run(session: &mut Session, from: f64, to: f64, frame: fn(f64) -> String, moods: &mut Vec<(f64, f64, f64)>) {
    let mut i = (from * 10.0).round() as i64;
    while (i as f64) < to * 10.0 {
        let t = i as f64 / 10.0;
        let tick = session.feed(&frame(t)).expect("a valid frame").expect("a frame");
        let mood = tick.mood.expect("the lively profile has a mood");
        moods.push((t, mood.valence, mood.arousal));
        i += 1;
    }
}

/// Mehrabian's coefficients, written out here rather than taken from the
/// code: V = 0.21 E + 0.59 A + 0.19 S, A = 0.15 O + 0.30 A - 0.57 S.
fn mehrabian([o, _c, e, a, n]: [f64; 5]) -> (f64, f64) {
    let s = -n;
    (
        (0.21 * e + 0.59 * a + 0.19 * s).clamp(-1.0, 1.0),
        (0.15 * o + 0.30 * a - 0.57 * s).clamp(-1.0, 1.0),
    )
}

#[test]
fn the_first_ticks_mood_is_the_personalitys_baseline() {
    for traits in [
        [0.5, 0.3, 0.7, 0.6, -0.2],
        [-0.8, 0.1, -0.4, -0.9, 0.7],
        [0.0; 5],
        [1.0, 1.0, -1.0, 1.0, 1.0],
    ] {
        let m = model_for(traits);
        let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
        let mood = s.feed(&quiet(0.0)).unwrap().unwrap().mood.unwrap();
        let (v, a) = mehrabian(traits);
        assert!(
            (mood.valence - v).abs() < 1e-12 && (mood.arousal - a).abs() < 1e-12,
            "{traits:?}: {mood:?} vs ({v}, {a})"
        );
        assert_eq!(m.mood().as_ref().unwrap().baseline, (mood.valence, mood.arousal));
    }
}

fn model_for(traits: [f64; 5]) -> Arc<Model> {
    with_personality(traits)
}

#[test]
fn the_mood_never_moves_more_than_its_step() {
    let m = model(lively());
    let max_step = m.mood().as_ref().unwrap().max_step;
    assert_eq!(max_step, 0.02);
    for entry in std::fs::read_dir(common::root().join("examples")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "jsonl") {
            continue;
        }
        let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
        let mut last: Option<(f64, f64)> = None;
        for line in std::fs::read_to_string(&path).unwrap().lines() {
            let Ok(Some(tick)) = s.feed(line) else { continue };
            let mood = tick.mood.unwrap();
            if let Some((v, a)) = last {
                let moved = (mood.valence - v).hypot(mood.arousal - a);
                assert!(moved <= max_step + 1e-12, "{}: moved {moved}", path.display());
            }
            last = Some((mood.valence, mood.arousal));
        }
    }
    // A long gap is one tick too: the step is still bounded.
    let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
    let before = s.feed(&too_close(0.0)).unwrap().unwrap().mood.unwrap();
    let after = s.feed(&too_close(29.0)).unwrap().unwrap().mood.unwrap();
    assert!((after.valence - before.valence).hypot(after.arousal - before.arousal) <= max_step + 1e-12);
}

#[test]
fn a_minute_too_close_leaves_a_mark_that_lasts_then_fades() {
    let m = model(lively());
    let (mut crowded, mut calm) = (
        Session::new(&m, appraise::config::SessionConfig::seeded(0)),
        Session::new(&m, appraise::config::SessionConfig::seeded(0)),
    );
    let (mut a, mut b) = (Vec::new(), Vec::new());
    run(&mut crowded, 0.0, 60.0, too_close, &mut a);
    run(&mut calm, 0.0, 60.0, quiet, &mut b);
    run(&mut crowded, 60.0, 360.0, quiet, &mut a);
    run(&mut calm, 60.0, 360.0, quiet, &mut b);
    let gap = |t: f64| {
        let i = a.iter().position(|(at, ..)| (*at - t).abs() < 1e-9).unwrap();
        b[i].1 - a[i].1
    };
    let (after, later, much_later) = (gap(59.9), gap(69.9), gap(359.9));
    eprintln!(
        "the mood's valence below a quiet minute's: {after:.3} at 60 s, {later:.3} at 70 s, {much_later:.4} at 360 s"
    );
    assert!(after >= 0.1, "a minute too close lowers the mood by {after} only");
    assert!(later >= 0.1, "ten seconds later the mark is {later}");
    assert!(
        much_later <= after / 2.0,
        "five minutes later the mark is {much_later}, from {after}"
    );
    assert!(a[599].1 < 0.0, "the crowded robot's mood is negative: {:?}", a[599]);
}

/// Same frames, same seed: a robot of the opposite personality acts
/// otherwise (its mood chooses other behaviours).
#[test]
fn the_opposite_personality_acts_otherwise() {
    let friendly = [0.5, 0.3, 0.7, 0.6, -0.2];
    let grumpy = friendly.map(|x: f64| -x);
    let recording = std::fs::read_to_string(common::root().join("examples/first_encounter.jsonl")).unwrap();
    let speech = |traits: [f64; 5]| {
        let m = with_personality(traits);
        let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(7));
        let mut said = Vec::new();
        for line in recording.lines() {
            if let Ok(Some(tick)) = s.feed(line) {
                if let Some(a) = tick.action {
                    said.push(m.behaviours().candidates[a.candidate as usize].speech.clone());
                }
            }
        }
        said
    };
    let (a, b) = (speech(friendly), speech(grumpy));
    assert!(!a.is_empty() && !b.is_empty());
    assert_ne!(a, b, "the same actions whatever the personality");
}

/// A profile without `[mood]` has no mood, and its trace no `mood` key.
#[test]
fn the_default_profile_has_no_mood() {
    let m = model(ProfileSource::embedded());
    assert!(m.mood().is_none());
    let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
    let tick = s.feed(&too_close(0.0)).unwrap().unwrap();
    assert!(tick.mood.is_none());
    let mut line = Vec::new();
    appraise::output::trace::write_line(&mut line, &m, &tick, None, false).unwrap();
    assert!(!String::from_utf8(line).unwrap().contains("mood"));
}
