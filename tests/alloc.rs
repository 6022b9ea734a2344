//! The per-tick path allocates nothing: a tick, a decoded frame, and a whole
//! replay step of a session, measured with a counting global allocator.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use appraise::bench;
use appraise::engine::{self, Agent, Frame, Tick};
use appraise::input::Decoder;
use appraise::profile::{self, ProfileSource};
use appraise::replay::Session;

#[test]
fn the_counter_counts() {
    let info = allocation_counter::measure(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert!(info.count_total >= 1);
}

#[test]
fn a_tick_allocates_nothing() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let frames = bench::workload(&model).unwrap_or_else(|_| panic!("workload"));
    let mut agent = Agent::new(&model);
    let mut out = Tick::new(&model);
    // Warm up through a whole loop of situations, then measure another.
    for (i, f) in frames.iter().enumerate() {
        engine::tick_at(&model, &mut agent, &f.slots, i as f64 * 0.1, &mut out);
    }
    let n = frames.len();
    let info = allocation_counter::measure(|| {
        for (i, f) in frames.iter().enumerate() {
            engine::tick_at(&model, &mut agent, &f.slots, (n + i) as f64 * 0.1, &mut out);
        }
    });
    assert!(out.tick > 0);
    assert_eq!(info.count_total, 0, "{} allocations in {n} ticks", info.count_total);
}

#[test]
fn decoding_a_frame_and_feeding_a_session_allocate_nothing() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let line = r#"{"t":1.5,"human_present":true,"partner":"p1","face":true,"skeleton":true,"distance":2.1,"looking":"forward","hand_gesture":"wave_both_hands","facial_expression":"smile","head_gesture":"nod","body_posture":"open","command":null}"#;
    let decoder = Decoder::new(model.clone());
    let mut frame = Frame::new(&model);
    decoder.decode(line, &mut frame).unwrap();
    let info = allocation_counter::measure(|| {
        for _ in 0..100 {
            decoder.decode(line, &mut frame).unwrap();
        }
    });
    assert_eq!(info.count_total, 0);
    let mut session = Session::new(&model, appraise::config::SessionConfig::seeded(0));
    let lines: Vec<String> = (0..200)
        .map(|i| line.replace("1.5", &format!("{}", i as f64 / 10.0)))
        .collect();
    for l in &lines[..100] {
        session.feed(l).unwrap();
    }
    let info = allocation_counter::measure(|| {
        for l in &lines[100..] {
            session.feed(l).unwrap();
        }
    });
    assert_eq!(info.count_total, 0);
}

/// A dashboard's board keeps the last tick, its percepts and a history
/// sample without allocating (only an action, a few a minute, allocates).
#[cfg(feature = "serve")]
#[test]
fn observing_a_tick_on_a_board_allocates_nothing() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let mut session = Session::new(&model, appraise::config::SessionConfig::seeded(0));
    let mut board = appraise::serve::board::Board::new("robot", &model);
    // Nobody there and nothing happening: no action is chosen for a while
    // after the first ones.
    let lines: Vec<String> = (0..2_000).map(|i| format!(r#"{{"t":{}}}"#, i as f64 / 10.0)).collect();
    for l in &lines[..1_000] {
        session.feed(l).unwrap();
        board.observe(session.last_ticked(), String::new);
    }
    let mut actions = 0;
    let info = allocation_counter::measure(|| {
        for l in &lines[1_000..] {
            session.feed(l).unwrap();
            actions += usize::from(session.last().action.is_some());
            if session.last().action.is_none() {
                board.observe(session.last_ticked(), String::new);
            }
        }
    });
    assert_eq!(board.ticks, 2_000 - actions as u64);
    assert_eq!(
        info.count_total, 0,
        "{} allocations in 1,000 observed ticks",
        info.count_total
    );
}
