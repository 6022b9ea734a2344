//! The loop on a test clock: a live stream's lines carry the instant they
//! arrived by the run's clock, so a test says when each line comes and
//! where the clock stands, and nothing sleeps.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use std::io::Write;
use std::sync::mpsc::sync_channel;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::{Driver, Input, Mode, Msg, Outputs, Sinks, TimeSource};
use crate::cli::Status;
use crate::cli::summary::Summary;
use crate::host::Clock;
use crate::output::tick::{TickWriter, TraceKind};
use crate::profile::{self, ProfileSource};
use crate::replay::Session;

/// A trace the test reads after the run.
#[derive(Clone, Default)]
struct Shared(Arc<Mutex<Vec<u8>>>);

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A clock that gives the instants it was told, one a read, then the last
/// one for ever.
#[derive(Debug)]
struct Script(Mutex<Vec<Instant>>);

impl Clock for Script {
    fn now(&self) -> Instant {
        let mut reads = self.0.lock().unwrap();
        if reads.len() > 1 { reads.remove(0) } else { reads[0] }
    }
}

/// `run - --tick-rate HZ --max-gap GAP --trace -` on a live stream whose
/// lines are `(seconds after the start, text)`; the clock stands at `end`
/// when the stream closes. The trace's lines and the summary.
fn live_run(hz: f64, max_gap: f64, lines: &[(f64, &str)], end: f64) -> (Vec<serde_json::Value>, Summary, Status) {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let start = Instant::now();
    let (tx, rx) = sync_channel(lines.len().max(1));
    for (n, (at, text)) in (1..).zip(lines) {
        let at = start + Duration::from_secs_f64(*at);
        tx.send(Msg::Line(n, Ok((*text).to_string()), at)).unwrap();
    }
    // The run starts at `start`; by the time the loop has handed over the
    // lines waiting, the clock stands at `end`, and the stream closes: the
    // loop ticks up to `end`, then sees the end.
    drop(tx);
    let clock = Arc::new(Script(Mutex::new(vec![start, start + Duration::from_secs_f64(end)])));
    let trace = Shared::default();
    let mut driver = Driver {
        session: Session::new(&model, crate::config::SessionConfig::new(hz, max_gap, 0).unwrap()),
        out: Outputs {
            sinks: Sinks {
                stop: None,
                actions: None,
                trace: Some(Box::new(trace.clone())),
                live: true,
                writer: TickWriter::new(None, Some(TraceKind::Json)),
                why: false,
                action_xml: Vec::new(),
                trace_line: Vec::new(),
            },
            summary: Summary::new(&model),
            #[cfg(feature = "serve")]
            live: None,
            pace: None,
        },
        strict: false,
        watch: None,
        mode: Mode::Ticks(hz),
        time: TimeSource::Wall,
        stop: Arc::default(),
        duration: None,
        source: "<stdin>".to_string(),
        clock,
    };
    let status = driver.run(Input::Live(rx));
    drop(driver.out.sinks);
    let text = String::from_utf8(trace.0.lock().unwrap().clone()).unwrap();
    let lines = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    (lines, driver.out.summary, status)
}

/// On the wall clock, silence longer than `--max-gap` is no jump: the
/// next update is taken when it comes and what was held stays held, tick
/// after tick at the rate, up to where the clock stands.
#[test]
fn wall_clock_silence_is_not_a_clock_jump() {
    let (trace, summary, status) = live_run(
        20.0,
        0.2,
        &[
            (0.0, r#"{"human_present":true,"distance":0.3}"#),
            (0.7, r#"{"looking":"forward"}"#),
        ],
        1.0,
    );
    assert_eq!(status, Status::Ok);
    assert_eq!(summary.skipped, 0, "no update refused");
    let t: Vec<f64> = trace
        .iter()
        .map(|v| (v["t"].as_f64().unwrap() * 1e6).round() / 1e6)
        .collect();
    let every_tick: Vec<f64> = (0..=20).map(|i| f64::from(i) / 20.0).collect();
    assert_eq!(t, every_tick, "a tick every 50 ms from 0 to the clock's 1 s");
    // The first tick comes before the first update; after it the person
    // is held in the intimate zone all along, through the silence.
    let zones: Vec<&str> = trace.iter().map(|v| v["zone"].as_str().unwrap()).collect();
    assert_eq!(zones[0], "beyond", "no distance yet: the last zone");
    assert!(zones.iter().skip(1).all(|z| *z == "intimate"), "{zones:?}");
}
