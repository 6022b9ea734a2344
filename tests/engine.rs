//! The engine against the paper: emotion sectors, Algorithms 1 and 2, the
//! Table I dynamics, the hierarchy, once-per-partner, per-second rates, and
//! snapshots of the example recordings.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::sync::Arc;

use appraise::engine::{ArousalEvent, Event, Tick};
use appraise::model::{EmotionId, Model};
use appraise::output::trace;
use appraise::profile;
use appraise::replay::Session;

/// The paper's profile: these tests hold the engine to Table I and
/// Algorithms 1 and 2 with the published values.
fn model() -> Arc<Model> {
    profile::load(common::paper()).model.unwrap()
}

fn overlay_model(text: &str) -> Arc<Model> {
    let loaded = profile::load(common::paper_overlay(text));
    assert!(loaded.model.is_some(), "{}", common::rendered(&loaded));
    loaded.model.unwrap()
}

/// Feed JSON frames; return a copy of every tick report.
fn run(model: &Arc<Model>, frames: &[String]) -> Vec<Tick> {
    let mut s = Session::new(model, appraise::config::SessionConfig::seeded(0));
    frames
        .iter()
        .map(|f| s.feed(f).unwrap().unwrap().tick.clone())
        .collect()
}

fn frame(t: f64, fields: &str) -> String {
    if fields.is_empty() {
        format!("{{\"t\":{t}}}")
    } else {
        format!("{{\"t\":{t},{fields}}}")
    }
}

fn motive(model: &Model, name: &str) -> usize {
    model.motive_by_name(name).unwrap().index()
}

// ------------------------------------------------------------------ emotion

#[test]
fn papers_example_is_annoyed() {
    let space = model().space().clone();
    let rad = 127.52f64.to_radians();
    let c = space.classify(0.5 * rad.cos(), 0.5 * rad.sin());
    assert_eq!(space.name(c.emotion), "annoyed");
    assert!((c.angle_deg() - 127.52).abs() < 1e-9);
    let [(a, wa), (b, wb)] = space.blend(&c);
    assert_eq!((space.name(a), space.name(b)), ("annoyed", "distressed"));
    assert!((wa - (138.0 - 127.52) / 15.0).abs() < 1e-9 && (wa + wb - 1.0).abs() < 1e-12);
}

#[test]
fn every_sector_at_its_angle_and_on_both_edges() {
    let space = model().space().clone();
    let n = space.words();
    assert_eq!(n, 28);
    // Through the trigonometry at the word's own angle; edges by angle,
    // where atan2 round-off would blur a half-open boundary.
    let via_point = |deg: f64| {
        let r = deg.to_radians();
        space.name(space.classify(r.cos(), r.sin()).emotion).to_string()
    };
    let at = |deg: f64| space.name(space.sector(deg)).to_string();
    for i in 0..n {
        let id = EmotionId(i as u16);
        let next = EmotionId(((i + 1) % n) as u16);
        let name = space.name(id);
        let lower = space.lower_edge(id).unwrap();
        let upper = space.lower_edge(next).unwrap();
        assert_eq!(via_point(space.angle(id).unwrap()), name, "at its angle");
        assert_eq!(at(lower), name, "on its lower edge {lower}");
        assert_eq!(at(upper - 1e-9), name, "just below its upper edge {upper}");
        assert_eq!(
            at(upper),
            space.name(next),
            "the upper edge {upper} belongs to the next word"
        );
    }
    // The spec's worked edge: happy owns [0.5, 16.35).
    let happy = space.id("happy").unwrap();
    assert!((space.lower_edge(happy).unwrap() - 0.5).abs() < 1e-9);
    assert_eq!(at(0.4999), "pleased");
    assert_eq!(at(16.3499), "happy");
    assert_eq!(at(16.35), "delighted");
}

/// `classify` finds the sector without `atan2`: it must agree with the
/// sector of the exact angle everywhere, and most of all next to the edges,
/// on the axes, and at every radius.
#[test]
fn classify_finds_the_sector_of_the_exact_angle() {
    let space = model().space().clone();
    let exact = |v: f64, a: f64| {
        let c = space.classify(v, a);
        (c.sector, space.sector(c.angle_deg()))
    };
    let mut points = Vec::new();
    for i in 0..space.words() {
        let edge = space.lower_edge(EmotionId(i as u16)).unwrap();
        for offset in [0.0, 1e-15, 1e-13, 1e-11, 1e-9, 1e-7, 1e-5, 1e-3] {
            for deg in [edge - offset, edge + offset] {
                let r = deg.to_radians();
                for radius in [1e-300, 1e-9, 0.05, 0.5, 1.0, 1.414] {
                    points.push((radius * r.cos(), radius * r.sin()));
                }
            }
        }
    }
    // The axes, signed zeros, points too far out for the pseudo-angle's
    // sums, and a dense sweep of the circle.
    for (v, a) in [
        (0.0, 0.0),
        (-0.0, 0.0),
        (0.0, -0.0),
        (-0.0, -0.0),
        (0.5, 0.0),
        (-0.5, 0.0),
        (0.0, 0.5),
        (0.0, -0.5),
        (1e308, 1e308),
        (-1e308, 1.7e308),
        (f64::MAX, -f64::MAX),
        (f64::NAN, 0.5),
        (f64::INFINITY, 1.0),
    ] {
        points.push((v, a));
    }
    for k in 0..100_000 {
        let r = (k as f64 * 0.0036).to_radians();
        points.push((0.7 * r.cos(), 0.7 * r.sin()));
    }
    // West and the origin from negative zeros (atan2 gives -180 there).
    points.extend([(-0.5, -0.0), (-0.0, 0.5), (-0.0, -0.5), (1e-300, -0.0), (-1e-300, -0.0)]);
    // The pseudo-angle lookup's bucket boundaries, in every quadrant and at
    // several radii: quadrant 0's point (1 - q, q) has pseudo-angle q
    // exactly for a q of a few bits, and the others are its turns.
    for b in 0..=256 {
        let q = f64::from(b) / 256.0;
        for radius in [1e-200, 0.3, 1.0, 1e200] {
            let (x, y) = (radius * (1.0 - q), radius * q);
            points.extend([(x, y), (-y, x), (-x, -y), (y, -x)]);
            for nudge in [1.0 + 1e-15, 1.0 - 1e-15] {
                points.extend([(x * nudge, y), (-y * nudge, x), (-x, -y * nudge), (y, -x * nudge)]);
            }
        }
    }
    // Random points of every scale (a property test with a fixed seed).
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..200_000 {
        let scale = 10f64.powf(uniform() * 40.0 - 20.0);
        points.push(((uniform() - 0.5) * scale, (uniform() - 0.5) * scale));
    }
    for (v, a) in points {
        let (fast, by_angle) = exact(v, a);
        assert_eq!(fast, by_angle, "at ({v:e}, {a:e})");
    }
}

#[test]
fn neutral_inside_the_radius() {
    let space = model().space().clone();
    assert_eq!(space.name(space.classify(0.05, 0.05).emotion), "neutral");
    assert_eq!(space.name(space.classify(0.0, 0.0).emotion), "neutral");
    // Radius 0.1 is outside; 0 degrees is in pleased's sector [351.1, 0.5).
    assert_eq!(space.name(space.classify(0.1, 0.0).emotion), "pleased");
}

// ------------------------------------------------------------------ Algorithm 1

#[test]
fn arousal_follows_algorithm_one() {
    let m = model();
    // Hand-computed with the default table: smile 0.5, wave_both_hands 0.8,
    // combine = max; zones intimate < 0.45 <= personal < 1.2 <= social < 3.6.
    let frames = [
        frame(0.0, ""),                                                   // I=0 unchanged: A = 0 - 0.25
        frame(0.1, r#""distance":2.0,"facial_expression":"smile""#),      // social: I = 0.5
        frame(0.2, r#""distance":2.0,"facial_expression":"smile""#),      // unchanged: 0.25
        frame(0.3, r#""distance":1.0,"facial_expression":"smile""#),      // personal: .5*.5+.5 = 0.75
        frame(0.4, r#""distance":0.3,"facial_expression":"smile""#),      // intimate: 1
        frame(0.5, r#""distance":0.3,"hand_gesture":"wave_both_hands""#), // intimate still 1: 0.75
        frame(
            0.6,
            r#""distance":5.0,"hand_gesture":"wave_both_hands","facial_expression":"smile""#,
        ), // public: .25*.8 = 0.2
        frame(0.7, ""),                                                   // no distance = public, s=0: I=0
        frame(0.8, ""),
        frame(0.9, ""),
        frame(1.0, ""),
        frame(1.1, ""),
        frame(1.2, ""), // decays to -1 and stays
    ];
    let ticks = run(&m, &frames);
    let got: Vec<(f64, f64)> = ticks.iter().map(|t| (t.intensity, t.arousal)).collect();
    let want = [
        (0.0, -0.25),
        (0.5, 0.5),
        (0.5, 0.25),
        (0.75, 0.75),
        (1.0, 1.0),
        (1.0, 0.75),
        (0.2, 0.2),
        (0.0, 0.0),
        (0.0, -0.25),
        (0.0, -0.5),
        (0.0, -0.75),
        (0.0, -1.0),
        (0.0, -1.0),
    ];
    for (i, (g, w)) in got.iter().zip(want.iter()).enumerate() {
        assert!(
            (g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12,
            "tick {i}: got {g:?}, want {w:?}"
        );
    }
    assert_eq!(ticks[2].arousal_event, ArousalEvent::Decayed);
    assert_eq!(ticks[3].arousal_event, ArousalEvent::Set);
    let zones: Vec<&str> = ticks[..7]
        .iter()
        .map(|t| m.arousal().zones[t.zone.index()].name.as_str())
        .collect();
    assert_eq!(
        zones,
        [
            "public", "social", "social", "personal", "intimate", "intimate", "public"
        ]
    );
}

#[test]
fn stimuli_combine_by_sum_and_mean() {
    let frames = [frame(
        0.0,
        r#""distance":2.0,"facial_expression":"smile","hand_gesture":"wave_both_hands","head_gesture":"nod""#,
    )];
    for (combine, want) in [("max", 0.8), ("sum", 1.0), ("mean", (0.5 + 0.8 + 0.3) / 3.0)] {
        let table = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/emotions/appraisal.toml"))
            .unwrap()
            .replace("combine = \"max\"", &format!("combine = \"{combine}\""));
        let m = overlay_model(&format!("=== emotions/appraisal.toml\n{table}"));
        let t = &run(&m, &frames)[0];
        assert!((t.stimulus - want).abs() < 1e-12, "{combine}: {}", t.stimulus);
    }
}

#[test]
fn weighted_arousal_form() {
    let table = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/emotions/appraisal.toml"))
        .unwrap()
        .replace("model = \"zones\"", "model = \"weighted\"");
    let m = overlay_model(&format!("=== emotions/appraisal.toml\n{table}"));
    // rf 0.2 * face + pr 0.3 * zone intensity (personal: 1) + sm 0.5 * 0.5 (smile)
    let t = &run(
        &m,
        &[frame(0.0, r#""face":true,"distance":1.0,"facial_expression":"smile""#)],
    )[0];
    assert!((t.intensity - (0.2 + 0.3 + 0.25)).abs() < 1e-12, "{}", t.intensity);
}

// ------------------------------------------------------------------ Algorithm 2

#[test]
fn valence_follows_algorithm_two() {
    let m = model();
    // A person looking away engages Interact (S = 0) and then S falls by
    // 0.02 a tick; valence moves toward S by at most 0.1 a tick.
    let person = r#""human_present":true,"skeleton":true,"partner":"p","distance":2.0,"looking":"away""#;
    let mut frames: Vec<String> = (0..3).map(|i| frame(i as f64 / 10.0, person)).collect();
    let ticks = run(&m, &frames);
    let g = motive(&m, "Greeting");
    // Greeting (initial -0.5) is above Interact, active, and wins: V steps -0.1.
    assert_eq!(ticks[0].winner.map(|w| w.index()), Some(g));
    assert!((ticks[0].valence + 0.1).abs() < 1e-12);
    assert!((ticks[1].valence + 0.2).abs() < 1e-12);
    // Nobody: no winner, valence returns toward 0 by the same rule.
    frames.extend((3..8).map(|i| frame(i as f64 / 10.0, "")));
    let ticks = run(&m, &frames);
    let v: Vec<f64> = ticks.iter().map(|t| (t.valence * 1e9).round() / 1e9).collect();
    assert_eq!(v, [-0.1, -0.2, -0.3, -0.2, -0.1, 0.0, 0.0, 0.0]);
}

#[test]
fn valence_step_never_overshoots() {
    let m = model();
    let weight = m.valence().weight;
    // Recorded sessions move the winner (and so the target S) up and down,
    // and through ticks with no winner (target 0).
    for example in ["first_encounter", "engagement_lost", "too_close", "two_partners"] {
        let text = std::fs::read_to_string(format!("{}/examples/{example}.jsonl", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let frames: Vec<String> = text.lines().map(str::to_string).collect();
        let ticks = run(&m, &frames);
        let mut prev = 0.0;
        let mut moved = 0;
        for t in &ticks {
            let target = t.winner.and_then(|w| t.motives[w.index()].satisfaction).unwrap_or(0.0);
            let v = t.valence;
            assert!(
                (v - prev).abs() <= weight + 1e-12,
                "{example} tick {}: V jumped {prev} -> {v}",
                t.tick
            );
            // V moves toward the target and stops there: it never crosses it.
            assert!(
                (prev <= target && v <= target + 1e-12) || (prev >= target && v >= target - 1e-12),
                "{example} tick {}: V went from {prev} past the target {target} to {v}",
                t.tick
            );
            if (v - prev).abs() > 1e-12 {
                moved += 1;
            }
            prev = v;
        }
        assert!(moved > 0, "{example}: valence never moved, the test saw nothing");
    }
}

// ------------------------------------------------------------------ motives

/// Interact alone: a profile whose hierarchy holds only Interact.
fn interact_only() -> Arc<Model> {
    overlay_model(
        "=== motives/hierarchy.motive\nhierarchy { Interact }\n=== delete motives/obey_humans.motive\n=== delete motives/self_preservation.motive\n=== delete motives/capture_skeleton.motive\n=== delete motives/greeting.motive\n=== delete motives/self_entertainment.motive\n=== delete behaviours/motives.toml\n",
    )
}

#[test]
fn table_one_interact_is_abandoned_after_forty_ticks_of_looking_away() {
    let m = interact_only();
    let away = r#""human_present":true,"looking":"away""#;
    let ticks = run(&m, &(0..60).map(|i| frame(i as f64 / 10.0, away)).collect::<Vec<_>>());
    assert_eq!(ticks[0].motives[0].event, Event::Engaged);
    // S = 0 on engagement, then -0.02 per tick: -0.8 (= min) after 40 steps.
    let abandoned = ticks.iter().position(|t| !t.motives[0].active).unwrap();
    assert_eq!(abandoned, 40, "S at 39: {:?}", ticks[39].motives[0].satisfaction);
    assert!((ticks[40].motives[0].satisfaction.unwrap() + 0.8).abs() < 1e-9);
    // Abandoned but still engaged: it stays while the person is present.
    assert!(ticks[59].motives[0].engaged && ticks[59].winner.is_none());
}

#[test]
fn table_one_interact_is_satisfied_after_three_hundred_ticks_of_looking_forward() {
    let m = interact_only();
    let fwd = r#""human_present":true,"looking":"forward""#;
    let ticks = run(&m, &(0..320).map(|i| frame(i as f64 / 10.0, fwd)).collect::<Vec<_>>());
    let satisfied = ticks.iter().position(|t| !t.motives[0].active).unwrap();
    assert!((299..=301).contains(&satisfied), "{satisfied}");
    assert!(ticks[satisfied - 1].motives[0].satisfaction.unwrap() < 0.9);
}

#[test]
fn the_hierarchy_inhibits_lower_motives() {
    let m = model();
    let (sp, inter) = (motive(&m, "SelfPreservation"), motive(&m, "Interact"));
    let close = r#""human_present":true,"skeleton":true,"partner":"p","distance":0.3,"looking":"forward""#;
    let ticks = run(&m, &(0..10).map(|i| frame(i as f64 / 10.0, close)).collect::<Vec<_>>());
    let last = &ticks[9];
    assert_eq!(last.winner.map(|w| w.index()), Some(sp));
    assert!(last.motives[inter].inhibited && last.motives[inter].engaged);
    // Inhibited motives do not move: Interact keeps S = 0 from its engagement.
    assert_eq!(last.motives[inter].satisfaction, Some(0.0));
    assert_eq!(last.motives[inter].event, Event::Inhibited);
    assert!(!last.motives[sp].inhibited);
}

#[test]
fn once_per_partner_greets_each_partner_once() {
    let m = model();
    let g = motive(&m, "Greeting");
    let p = |id: &str, extra: &str| {
        format!(r#""human_present":true,"skeleton":true,"partner":"{id}","distance":1.5,"looking":"forward"{extra}"#)
    };
    let frames = vec![
        frame(0.0, &p("p1", "")),
        frame(0.1, &p("p1", r#","hand_gesture":"wave_one_hand""#)),
        frame(0.2, &p("p1", "")),
        frame(0.3, ""),           // p1 leaves
        frame(0.4, &p("p1", "")), // p1 is back: not greeted again
        frame(0.5, &p("p2", "")), // a new partner: greeted
    ];
    let ticks = run(&m, &frames);
    let ev: Vec<Event> = ticks.iter().map(|t| t.motives[g].event).collect();
    assert_eq!(
        ev,
        [
            Event::Engaged,
            Event::Completed,
            Event::Blocked,
            Event::None,
            Event::Blocked,
            Event::Engaged
        ]
    );
}

#[test]
fn release_and_hold_times() {
    let m = model();
    let se = motive(&m, "SelfEntertainment");
    // `triggering not human_present for 3s`: engages at t = 3.0, not before.
    let ticks = run(&m, &(0..40).map(|i| frame(i as f64 / 10.0, "")).collect::<Vec<_>>());
    let engaged = ticks.iter().position(|t| t.motives[se].engaged).unwrap();
    assert_eq!(engaged, 30);
    // Someone arrives: triggering is false, the default release disengages it.
    let mut frames: Vec<String> = (0..35).map(|i| frame(i as f64 / 10.0, "")).collect();
    frames.push(frame(3.5, r#""human_present":true"#));
    let ticks = run(&m, &frames);
    assert_eq!(ticks[35].motives[se].event, Event::Released);
}

#[test]
fn per_second_rates_do_not_depend_on_the_frame_rate() {
    let m = model();
    let se = motive(&m, "SelfEntertainment");
    let end_s = |hz: f64| {
        let n = (13.0 * hz) as usize;
        let ticks = run(&m, &(0..=n).map(|i| frame(i as f64 / hz, "")).collect::<Vec<_>>());
        ticks.last().unwrap().motives[se].satisfaction.unwrap()
    };
    let (ten, thirty) = (end_s(10.0), end_s(30.0));
    // 10 s of 0.03/s after the 3 s hold: 0.3 either way.
    assert!(
        (ten - 0.3).abs() < 0.01 && (thirty - 0.3).abs() < 0.01,
        "{ten} vs {thirty}"
    );
    assert!((ten - thirty).abs() < 0.005, "{ten} vs {thirty}");
}

#[test]
fn bad_frames_change_nothing() {
    let m = model();
    let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
    s.feed(&frame(0.0, r#""human_present":true"#)).unwrap();
    let before = s.agent.clone();
    for bad in [
        "not json",
        "[1,2]",
        r#"{"t":0.1,"looking":"sideways"}"#,
        r#"{"t":0.1,"lookin":"forward"}"#,
        r#"{"t":0.1,"distance":-1}"#,
        r#"{"t":0.1,"distance":1e999}"#,
        r#"{"t":0.1,"human_present":"yes"}"#,
        r#"{"t":-0.5}"#,
        r#"{"t":0.1,"face":true,"face":false}"#,
    ] {
        assert!(s.feed(bad).is_err(), "{bad} accepted");
        assert_eq!(s.agent, before, "{bad} changed the state");
    }
    s.feed(&frame(1.0, "")).unwrap();
    let err = s.feed(&frame(0.5, "")).unwrap_err();
    assert_eq!(err.field.as_deref(), Some("t"));
}

#[test]
fn frame_errors_name_the_field() {
    let m = model();
    let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
    let e = s.feed(r#"{"t":0,"looking":"sideways"}"#).unwrap_err().to_string();
    assert!(e.starts_with("field `looking`: unknown symbol `sideways`"), "{e}");
    let e = s.feed(r#"{"t":0,"lookng":"away"}"#).unwrap_err().to_string();
    assert!(e.contains("unknown channel `lookng`; did you mean `looking`?"), "{e}");
}

// ------------------------------------------------------------------ recordings

#[test]
fn example_recordings_trace_snapshots() {
    let m = model();
    insta::glob!("../examples", "*.jsonl", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
        let mut out = String::new();
        for line in text.lines() {
            if let Some(t) = s.feed(line).unwrap() {
                out.push_str(&trace::digest_line(&m, &t, None));
                out.push('\n');
            }
        }
        insta::assert_snapshot!(out);
    });
}

#[test]
fn trace_lines_are_json_with_the_spec_fields() {
    let m = model();
    let mut s = Session::new(&m, appraise::config::SessionConfig::seeded(0));
    let t = s
        .feed(r#"{"t":0,"human_present":true,"distance":1.0,"looking":"forward"}"#)
        .unwrap()
        .unwrap();
    let mut buf = Vec::new();
    trace::write_line(&mut buf, &m, &t, None, false).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&buf).unwrap();
    for k in [
        "tick",
        "t",
        "winner",
        "motives",
        "stimulus",
        "zone",
        "intensity",
        "arousal",
        "valence",
        "angle_deg",
        "radius",
        "emotion",
        "blend",
        "action",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["motives"]["Interact"]["state"], "engaged");
    // No skeleton yet: CaptureSkeleton, above Interact, is active and wins.
    assert_eq!(v["motives"]["Interact"]["inhibited"], true);
    assert_eq!(v["winner"], "CaptureSkeleton");
    assert_eq!(v["zone"], "personal");
}

// ------------------------------------------------------------------ arousal options

/// The paper's `emotions/appraisal.toml` with a change.
fn arousal_variant(from: &str, to: &str) -> Arc<Model> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/profiles/paper/emotions/appraisal.toml"
    ))
    .unwrap();
    assert!(text.contains(from));
    overlay_model(&format!("=== emotions/appraisal.toml\n{}", text.replacen(from, to, 1)))
}

/// Someone waves for half a second, then stands still: arousal is set,
/// then decays.
fn wave_then_still(hz: f64) -> Vec<String> {
    let n = (2.0 * hz) as usize;
    (0..=n)
        .map(|i| {
            let t = i as f64 / hz;
            let gesture = if t < 0.5 {
                r#","hand_gesture":"wave_both_hands""#
            } else {
                ""
            };
            frame(t, &format!(r#""human_present":true,"distance":2.0{gesture}"#))
        })
        .collect()
}

fn arousal_at(ticks: &[Tick], t: f64) -> f64 {
    ticks.iter().find(|k| (k.t - t).abs() < 1e-9).unwrap().arousal
}

#[test]
fn a_per_second_arousal_rate_is_the_same_at_10_and_30_hz() {
    let per_second = arousal_variant("step = 0.25", "rate = 1.5");
    let (a10, a30) = (
        run(&per_second, &wave_then_still(10.0)),
        run(&per_second, &wave_then_still(30.0)),
    );
    for t in [0.6, 0.8, 1.0, 1.2] {
        assert!((arousal_at(&a10, t) - arousal_at(&a30, t)).abs() < 1e-9, "t = {t}");
    }
    assert!(arousal_at(&a10, 1.0) > -1.0 && arousal_at(&a10, 1.0) < arousal_at(&a10, 0.6));
    // The paper's per-tick step does depend on the rate: the point of `rate`.
    let per_tick = model();
    let (p10, p30) = (
        run(&per_tick, &wave_then_still(10.0)),
        run(&per_tick, &wave_then_still(30.0)),
    );
    assert!((arousal_at(&p10, 0.6) - arousal_at(&p30, 0.6)).abs() > 0.1);
}

/// Algorithm 1 as printed decays arousal whenever the overall intensity is
/// unchanged: someone standing in the intimate zone leaves the robot at
/// A = -1 within a second. Read as "decay when the intensity is zero", the
/// robot stays aroused while someone is too close, and calms down when
/// nobody is there.
#[test]
fn the_two_readings_of_algorithm_one() {
    let too_close: Vec<String> = (0..30)
        .map(|i| frame(f64::from(i) / 10.0, r#""human_present":true,"distance":0.3"#))
        .chain((30..60).map(|i| frame(f64::from(i) / 10.0, "")))
        .collect();
    let printed = run(&model(), &too_close);
    assert_eq!(arousal_at(&printed, 1.5), -1.0);
    let zero = arousal_variant("weight = 1.0", "weight = 1.0\ndecay_when = \"zero\"");
    let read = run(&zero, &too_close);
    assert!(arousal_at(&read, 1.5) > 0.5, "{}", arousal_at(&read, 1.5));
    assert!(arousal_at(&read, 2.9) > 0.5);
    assert_eq!(arousal_at(&read, 5.9), -1.0, "nobody there: it calms down");
}

#[test]
fn step_and_rate_exclude_each_other() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/profiles/paper/emotions/appraisal.toml"
    ))
    .unwrap();
    let check = |to: &str| {
        common::rendered(&profile::load(common::paper_overlay(&format!(
            "=== emotions/appraisal.toml\n{}",
            text.replacen("step = 0.25", to, 1)
        ))))
    };
    let both = check("step = 0.25\nrate = 2.5");
    assert!(
        both.contains("error[E0112]: `[arousal]` has both `step` and `rate`"),
        "{both}"
    );
    let neither = check("");
    assert!(
        neither.contains("error[E0106]: `[arousal]` says neither `step` nor `rate`"),
        "{neither}"
    );
}
