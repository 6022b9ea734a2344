//! The live time model through the binary: time stamps that jump or go
//! back lose only themselves, a new clock is adopted, updates are sampled
//! and held at a fixed tick rate with expiring channels, and a live run
//! ends cleanly on SIGTERM or a closed stdout.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::Duration;

use common::{appraise_stdin, arg, tempdir};

/// The binary with all three streams piped, in the repository root.
fn live(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(args)
        .current_dir(common::root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn frames(times: &[f64]) -> String {
    times
        .iter()
        .map(|t| format!("{{\"t\":{t},\"human_present\":true}}\n"))
        .collect()
}

/// The case: one frame stamped in milliseconds, a run of frames
/// earlier than the last, and a 1e308: only those frames are lost.
#[test]
fn a_clock_mixup_loses_only_the_bad_frames() {
    let mut times: Vec<f64> = (0..10).map(|i| 100.0 + f64::from(i) / 10.0).collect();
    times.push(100_950.0); // milliseconds
    times.extend([101.0, 101.1]);
    times.extend([50.0, 50.1]); // a run going back
    times.extend([101.2, 101.3]);
    times.push(1e308);
    times.extend([101.4, 101.5]);
    let out = appraise_stdin(
        &["run", "-", "--trace", "-", "--trace-format", "text"],
        frames(&times).as_bytes(),
    );
    assert_eq!(out.code, Some(0));
    assert_eq!(out.stdout.lines().count(), times.len() - 4, "{}", out.stderr);
    insta::assert_snapshot!(out.shown(&[]));
}

#[test]
fn three_frames_on_a_new_clock_resynchronise_and_the_trace_marks_it() {
    let times = [500.0, 500.1, 500.2, 3.0, 3.1, 3.2, 3.3];
    let out = appraise_stdin(&["run", "-", "--trace", "-"], frames(&times).as_bytes());
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let lines: Vec<serde_json::Value> = out.stdout.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let t: Vec<f64> = lines
        .iter()
        .map(|v| (v["t"].as_f64().unwrap() * 1e6).round() / 1e6)
        .collect();
    assert_eq!(t, [500.0, 500.1, 500.2, 500.3, 500.4]);
    let marked: Vec<bool> = lines.iter().map(|v| v.get("resync").is_some()).collect();
    assert_eq!(marked, [false, false, false, true, false]);
    assert!(
        out.stderr.contains("<stdin>:6: the clock was resynchronised"),
        "{}",
        out.stderr
    );
}

/// An update log replayed at a fixed tick rate: ticks every 0.1 s, values
/// held between updates, a gesture (`hold = "0.5s"` in the default
/// profile) expiring; the same bytes on every run.
#[test]
fn updates_are_sampled_and_held_at_the_tick_rate() {
    let log = concat!(
        "{\"t\":0.0,\"human_present\":true,\"distance\":2.0}\n",
        "{\"t\":0.25,\"hand_gesture\":\"wave_one_hand\"}\n",
        "{\"t\":0.6,\"looking\":\"forward\"}\n",
        "{\"t\":1.32}\n",
    );
    let args = ["run", "-", "--tick-rate", "10", "--clock", "frames", "--trace", "-"];
    let a = appraise_stdin(&args, log.as_bytes());
    let b = appraise_stdin(&args, log.as_bytes());
    assert_eq!(a.code, Some(0), "{}", a.stderr);
    assert_eq!(a.stdout, b.stdout, "two replays of one log differ");
    let lines: Vec<serde_json::Value> = a.stdout.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let t: Vec<f64> = lines
        .iter()
        .map(|v| (v["t"].as_f64().unwrap() * 1e6).round() / 1e6)
        .collect();
    let expect: Vec<f64> = (0..=14).map(|i| f64::from(i) / 10.0).collect();
    assert_eq!(t, expect, "one tick every 0.1 s, the last after the last update");
    // The wave arrives at 0.25: seen from the tick at 0.3, held 0.5 s, gone
    // after 0.75.
    let stimulus: Vec<bool> = lines.iter().map(|v| v["stimulus"].as_f64().unwrap() > 0.0).collect();
    let expect: Vec<bool> = t.iter().map(|&t| (0.3..=0.75).contains(&t)).collect();
    assert_eq!(stimulus, expect);
    // Presence, updated only once, is held all along.
    assert!(lines.iter().all(|v| v["zone"] == "social"), "{}", a.stdout);
}

#[test]
fn sigterm_ends_a_live_run_cleanly() {
    let dir = tempdir();
    let trace = dir.path().join("trace.jsonl");
    let mut child = live(&[
        "run",
        "-",
        "--tick-rate",
        "20",
        "--trace",
        arg(&trace),
        "--summary",
        "json",
    ]);
    let mut stdin = child.stdin.take().unwrap();
    writeln!(stdin, "{{\"human_present\":true,\"distance\":1.0}}").unwrap();
    // Ticking on the wall clock while the stream stays open.
    std::thread::sleep(Duration::from_millis(600));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    drop(stdin);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("stopped by a signal: ending the run"), "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(stderr.lines().last().unwrap()).unwrap();
    let ticks = summary["ticks"].as_u64().unwrap();
    assert!(ticks >= 5, "{ticks} ticks in 0.6 s at 20 Hz");
    // The trace file is complete: one whole JSON line per tick.
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(text.ends_with('\n'));
    assert_eq!(text.lines().count() as u64, ticks);
    for line in text.lines() {
        serde_json::from_str::<serde_json::Value>(line).unwrap();
    }
}

#[test]
fn a_closed_stdout_ends_the_run_with_a_message() {
    let mut child = live(&["run", "-", "--trace", "-"]);
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    writeln!(stdin, "{{\"t\":0}}").unwrap();
    let mut first = String::new();
    stdout.read_line(&mut first).unwrap();
    assert!(first.starts_with("{\"tick\":0"));
    drop(stdout);
    // Writing goes on until the run notices; it must end by itself.
    for i in 1..200 {
        if writeln!(stdin, "{{\"t\":{}}}", f64::from(i) / 10.0).is_err() {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("stdout was closed: ending the run"), "{stderr}");
}

/// Updates without `t` in tick mode are one frame period apart.
#[test]
fn untimed_updates_at_the_tick_rate_are_a_period_apart() {
    let log = "{\"human_present\":true}\n{\"distance\":1.0}\n{\"looking\":\"forward\"}\n{}\n";
    let out = appraise_stdin(
        &["run", "-", "--tick-rate", "10", "--clock", "frames", "--trace", "-"],
        log.as_bytes(),
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let t: Vec<f64> = out
        .stdout
        .lines()
        .map(|l| {
            (serde_json::from_str::<serde_json::Value>(l).unwrap()["t"]
                .as_f64()
                .unwrap()
                * 1e6)
                .round()
                / 1e6
        })
        .collect();
    assert_eq!(t, [0.0, 0.1, 0.2, 0.3]);
}

// Wall-clock silence longer than --max-gap (no jump) is tested in
// `cli::drive::tests` on a test clock, without sleeping.

/// A stalled process (or a long gap at a high rate) catches up to now in a
/// bounded number of ticks, and the schedule goes on from now.
#[test]
fn catching_up_is_bounded() {
    let model = appraise::profile::load(appraise::profile::ProfileSource::embedded())
        .model
        .unwrap();
    let mut s = appraise::replay::Session::new(
        &model,
        appraise::SessionConfig::new(1000.0, appraise::clock::DEFAULT_MAX_GAP, 0).unwrap(),
    );
    s.start_ticks(0.0);
    let mut ticks = 0u64;
    let mut last = 0.0;
    let r: Result<(), ()> = s.advance_to(3600.0, |done| {
        ticks += 1;
        last = done.tick.t;
        Ok(())
    });
    assert!(r.is_ok());
    let most = 3 * appraise::replay::MAX_CATCH_UP;
    assert!(ticks <= most, "{ticks} ticks to catch up an hour at 1 kHz");
    assert!((last - 3600.0).abs() < 1e-6, "the last tick is at {last}, not now");
    assert!(s.next_tick().is_some_and(|n| n > 3600.0));
}

/// Values that come without a line (ROS messages) meet the check a frame's
/// values meet: a distance that is NaN or outside its range is refused,
/// named, and leaves the held percept as it was.
#[test]
fn values_without_a_line_are_checked_as_frames_are() {
    use appraise::engine::Slot;
    use appraise::profile::{self, ProfileSource};
    use appraise::replay::Session;
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let distance = model.channel_by_name("distance").unwrap();
    let mut session = Session::new(&model, appraise::config::SessionConfig::seeded(0));
    session.start_ticks(0.0);
    let none = |_: appraise::replay::Ticked<'_>| Ok::<(), ()>(());
    let ok = session
        .update_values(&[(distance, Slot::Number(1.5))], 0.05, none)
        .unwrap();
    assert!(ok.is_empty(), "{ok:?}");
    let refused = session
        .update_values(
            &[(distance, Slot::Number(f64::NAN)), (distance, Slot::Number(-1.0))],
            0.1,
            none,
        )
        .unwrap();
    assert_eq!(refused.len(), 2, "{refused:?}");
    assert!(
        refused[0].contains("`distance`") && refused[0].contains("not finite"),
        "{refused:?}"
    );
    assert!(refused[1].contains("outside the valid range"), "{refused:?}");
    session.advance_to(0.2, none).unwrap();
    assert_eq!(session.last_ticked().percepts[distance.index()], Slot::Number(1.5));
}
