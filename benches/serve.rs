//! What serving costs the engine: one agent replays frames as fast as it
//! can (writing its actions' XML, as `run` does), and the ticks per second
//! are measured without a dashboard, with a dashboard
//! publisher and nobody watching, with 4 dashboard clients connected
//! (reading every board they are sent), and with 4 clients streaming every
//! tick. The clients run on the server's runtime, on the other core, as
//! they do under `run --serve`. Run with `cargo bench --bench serve`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // benches may panic
#![allow(missing_docs)]

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use appraise::output::xml::{self, Dialect};
use appraise::profile::{self, ProfileSource};
use appraise::replay::Session;
use appraise::serve::board::Board;
use appraise::serve::publish::Publisher;
use appraise::serve::{Registry, routes};
use axum::body::Body;
use axum::http::Request;
use http_body_util::BodyExt;
use tower::ServiceExt;

const FRAMES: usize = 500_000;
const RUNS: usize = 5;

fn frames() -> Vec<String> {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut lines = Vec::new();
    for name in [
        "first_encounter",
        "engagement_lost",
        "too_close",
        "command",
        "two_partners",
        "nobody",
    ] {
        let text = std::fs::read_to_string(format!("{root}/examples/{name}.jsonl")).unwrap();
        lines.extend(text.lines().map(str::to_string));
    }
    // A running `t`, so the clock accepts every frame.
    (0..FRAMES)
        .map(|i| {
            let line = &lines[i % lines.len()];
            // Each recorded line starts with its `t`: replace it.
            let rest = line.split_once(',').map_or("}", |(_, r)| r.trim_start());
            let sep = if rest == "}" { "" } else { ", " };
            format!("{{\"t\": {:.1}{sep}{rest}", i as f64 / 10.0)
        })
        .collect()
}

#[derive(Clone, Copy, PartialEq)]
enum Case {
    Bare,
    Publisher,
    Boards(usize),
    Ticks(usize),
}

fn run(case: Case, frames: &[String]) -> f64 {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let (mut publisher, subs) = Publisher::new(Board::new("robot", &model), Dialect::Bml);
    // As `run --serve` serves it: each tick explained, the board saying it.
    publisher.explaining();
    let profile = publisher.profile_channel(&model, "bench", appraise::expression::Expressions::shipped());
    let app = routes::router(Arc::new(Registry::single("robot", subs, profile)), None);
    let received = Arc::new(AtomicU64::new(0));
    let clients = match case {
        Case::Boards(n) => (n, "live"),
        Case::Ticks(n) => (n, "events"),
        _ => (0, ""),
    };
    for _ in 0..clients.0 {
        let request = Request::builder()
            .uri(format!("/api/agents/robot/{}", clients.1))
            .body(Body::empty())
            .unwrap();
        let mut body = rt.block_on(app.clone().oneshot(request)).unwrap().into_body();
        let received = Arc::clone(&received);
        rt.spawn(async move {
            while let Some(Ok(frame)) = body.frame().await {
                if let Ok(d) = frame.into_data() {
                    received.fetch_add(d.len() as u64, Ordering::Relaxed);
                }
            }
        });
    }
    std::thread::sleep(Duration::from_millis(50));
    // The first board (sent at once) is in; what comes after is the run's.
    let before = received.load(Ordering::Relaxed);
    // Bare is `run` without `--serve`: a session that does not explain.
    let mut session = match case {
        Case::Bare => Session::new(&model, appraise::config::SessionConfig::seeded(0)),
        _ => Session::new(&model, appraise::config::SessionConfig::seeded(0)).explaining(),
    };
    let mut action = Vec::new();
    let start = Instant::now();
    for f in frames {
        session.feed(f).unwrap();
        let done = session.last_ticked();
        // What `run` does with every tick anyway: its action's XML.
        action.clear();
        if let Some(a) = &done.tick.action {
            xml::write_action(&mut action, done.model, done.tick, a, Dialect::Bml, false).unwrap();
        }
        if case != Case::Bare {
            publisher.observe_written(done, &action);
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    publisher.flush();
    std::thread::sleep(Duration::from_millis(50));
    if clients.0 > 0 {
        assert!(
            received.load(Ordering::Relaxed) > before,
            "the clients received nothing of the run"
        );
    }
    frames.len() as f64 / seconds
}

fn main() {
    let frames = frames();
    let cases = [
        ("no dashboard", Case::Bare),
        ("dashboard, nobody watching", Case::Publisher),
        ("4 dashboard clients (boards, <= 30/s each)", Case::Boards(4)),
        ("4 clients streaming every tick (/events)", Case::Ticks(4)),
    ];
    let mut results: Vec<Vec<f64>> = vec![Vec::new(); cases.len()];
    // Interleaved, so a burst of load on the shared machine hits every case.
    for _ in 0..RUNS {
        for (i, (_, case)) in cases.iter().enumerate() {
            results[i].push(run(*case, &frames));
        }
    }
    println!("ticks per second replaying {FRAMES} frames, median of {RUNS} interleaved runs:");
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let base = median(&mut results[0].clone());
    for ((name, _), r) in cases.iter().zip(results.iter_mut()) {
        let m = median(r);
        println!(
            "  {name:<45} {:>6.2} M ticks/s ({:+.0} %)",
            m / 1e6,
            (m / base - 1.0) * 100.0
        );
    }
}
