//! Criterion benchmarks: one agent's tick, 10,000 agents' ticks, profile
//! load + check, frame decoding, XML encoding, a trace line (serde's and
//! the fast writer's), and `run --agents` over a batch of 1,000 agents'
//! lines on one thread and two. Run with `cargo bench --bench engine`;
//! `python3 benches/compare.py` compares a run with `benches/baseline.json`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // benches may panic
#![allow(missing_docs)]

use std::hint::black_box;

use appraise::bench;
use appraise::crowd::{Crowd, Options, TraceKind};
use appraise::engine::{self, Action, Agent, Frame, Tick};
use appraise::input::Decoder;
use appraise::output::fast_trace::FastTrace;
use appraise::output::trace;
use appraise::output::xml::{self, Dialect};
use appraise::profile::{self, ProfileSource};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

const LINE: &str = r#"{"t":1.5,"human_present":true,"partner":"p1","face":true,"skeleton":true,"distance":2.1,"looking":"forward","hand_gesture":"wave_both_hands","facial_expression":"smile","head_gesture":"nod","body_posture":"open","command":null}"#;

fn benches(c: &mut Criterion) {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let frames = bench::workload(&model).unwrap_or_else(|_| panic!("workload"));

    let mut g = c.benchmark_group("tick");
    g.throughput(Throughput::Elements(1));
    let mut agent = Agent::new(&model);
    let mut out = Tick::new(&model);
    let mut i = 0usize;
    g.bench_function("one_agent", |b| {
        b.iter(|| {
            let f = &frames[i % frames.len()];
            engine::tick_at(&model, &mut agent, &f.slots, i as f64 * 0.1, &mut out);
            i += 1;
            black_box(out.emotion.emotion)
        })
    });
    let mut agents: Vec<Agent> = (0..10_000).map(|s| Agent::with_seed(&model, s)).collect();
    g.throughput(Throughput::Elements(agents.len() as u64));
    let mut tick = 0usize;
    g.bench_function("10k_agents", |b| {
        b.iter(|| {
            let t = tick as f64 * 0.1;
            for (a, agent) in agents.iter_mut().enumerate() {
                let f = &frames[(a * 7919 + tick) % frames.len()];
                engine::tick_at(&model, agent, &f.slots, t, &mut out);
            }
            tick += 1;
            black_box(out.arousal)
        })
    });
    g.finish();

    c.bench_function("profile_load_and_check", |b| {
        b.iter(|| black_box(profile::load(ProfileSource::embedded()).model.is_some()))
    });

    let decoder = Decoder::new(model.clone());
    let mut frame = Frame::new(&model);
    let mut g = c.benchmark_group("decode");
    g.throughput(Throughput::Bytes(LINE.len() as u64));
    g.bench_function("frame", |b| {
        b.iter(|| black_box(decoder.decode(black_box(LINE), &mut frame).unwrap()))
    });
    g.finish();

    let tick = Tick::new(&model);
    let sleepy = model.space().id("annoyed").unwrap();
    let interact = model.motive_by_name("Interact");
    let range = engine::candidates(&model, sleepy, interact).unwrap();
    let action = Action {
        seq: 1,
        candidate: range.start,
        emotion: sleepy,
        motive: interact,
    };
    let mut buf = Vec::with_capacity(4096);
    // A trace line of a busy tick (six motives, an action).
    let mut session = appraise::replay::Session::new(&model, appraise::config::SessionConfig::seeded(0));
    let busy = session.feed(LINE).unwrap().unwrap().tick.clone();
    let fast = FastTrace::new(&model);
    let mut g = c.benchmark_group("trace");
    g.bench_function("serde_line", |b| {
        b.iter(|| {
            buf.clear();
            trace::write_line(&mut buf, &model, black_box(&busy), Some("a1"), false).unwrap();
            black_box(buf.len())
        })
    });
    g.bench_function("fast_line", |b| {
        b.iter(|| {
            buf.clear();
            fast.write(&mut buf, black_box(&busy), Some("a1"), false, None).unwrap();
            black_box(buf.len())
        })
    });
    g.finish();

    // `run --agents`: 1,000 agents, 4 lines each, in one batch, with the
    // actions and the JSON trace written; the agents live on from batch to
    // batch (the lines carry no `t`: each is the agent's next frame).
    let lines: Vec<(u64, String)> = (0..4096u64)
        .map(|i| {
            let line = LINE.replace("\"t\":1.5,", "");
            (
                i + 1,
                line.replacen('{', &format!("{{\"agent\":\"npc{}\",", i % 1000), 1),
            )
        })
        .collect();
    let mut g = c.benchmark_group("agents");
    g.throughput(Throughput::Elements(lines.len() as u64));
    for threads in [1usize, 2] {
        let key = appraise::AgentKey::new(&model, "agent").unwrap();
        let opts = Options {
            trace: Some(TraceKind::Json),
            threads,
            ..Options::new(key, appraise::SessionConfig::seeded(0))
        };
        let mut crowd = Crowd::new(&model, opts);
        let (mut actions, mut trace) = (Vec::new(), Vec::new());
        g.bench_function(format!("batch_4096_lines_{threads}_threads"), |b| {
            b.iter(|| {
                actions.clear();
                trace.clear();
                let bad = crowd.feed(&lines, &mut actions, &mut trace).unwrap();
                assert!(bad.is_empty());
                black_box((actions.len(), trace.len()))
            })
        });
    }
    g.finish();

    for (name, dialect) in [("xml_bml", Dialect::Bml), ("xml_robin", Dialect::Robin)] {
        c.bench_function(name, |b| {
            b.iter(|| {
                buf.clear();
                xml::write_action(&mut buf, &model, &tick, &action, dialect, false).unwrap();
                black_box(buf.len())
            })
        });
    }
}

criterion_group!(engine_benches, benches);
criterion_main!(engine_benches);
