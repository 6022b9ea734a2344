//! A live run's output leaves when it is due, wherever it goes: a paced
//! replay (`--realtime`) writes each action and trace line as its tick is
//! made, into a pipe or a file alike, not at the end of the replay.
#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{arg, root, tempdir};

const BIN: &str = env!("CARGO_BIN_EXE_appraise");

/// The recording paced: 140 ticks over 13.9 s, its first action due at
/// 0.2 s.
const RECORDING: &str = "examples/first_encounter.jsonl";

/// Long before the replay's end (13.9 s), even on a loaded machine.
const SOON: Duration = Duration::from_secs(4);

/// `run RECORDING --realtime` and `extra`, stdout as given.
fn paced(extra: &[&str], stdout: Stdio) -> Child {
    Command::new(BIN)
        .args(["run", RECORDING, "--realtime", "-q"])
        .args(extra)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// End a child that is still running.
fn stop(mut child: Child) {
    let _ = child.kill();
    let _ = child.wait();
}

/// Poll `path` until `ready` holds of its text, at most [`SOON`] after
/// `start`; the text, or a failure naming `what`.
fn soon(path: &std::path::Path, start: Instant, what: &str, ready: impl Fn(&str) -> bool) -> String {
    loop {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        if ready(&text) {
            return text;
        }
        assert!(
            start.elapsed() < SOON,
            "{what} not written {SOON:?} into the replay: {text:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The actions through a pipe and the trace into a file, both read while
/// the replay is still going: the first action arrives at about its time.
#[test]
fn a_paced_replay_writes_to_a_pipe_and_a_file_as_it_goes() {
    let dir = tempdir();
    let trace = dir.path().join("rt.trace");
    let start = Instant::now();
    let mut child = paced(&["--trace", arg(&trace)], Stdio::piped());
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    let at = start.elapsed();
    assert!(first.contains("id=\"a1\""), "{first}");
    assert!(at < SOON, "the first action (due at 0.2 s) came at {at:?}");
    // The trace file has the ticks made so far, each line whole.
    let text = soon(&trace, start, "the trace", |t| t.lines().count() >= 3);
    assert!(text.ends_with('\n'), "{text:?}");
    assert!(child.try_wait().unwrap().is_none(), "the replay is still going");
    stop(child);
}

/// The actions into a file (`> out.xml`), then the trace on stdout
/// (`--trace -`) into a file, each read while the replay goes on.
#[test]
fn a_paced_replay_writes_to_a_file_on_stdout_as_it_goes() {
    let dir = tempdir();
    for (extra, name, ready) in [
        (
            &[][..],
            "the first action",
            (|t: &str| t.contains("id=\"a1\"")) as fn(&str) -> bool,
        ),
        (&["--trace", "-"][..], "the trace on stdout", |t: &str| {
            t.lines().count() >= 3
        }),
    ] {
        let out = dir.path().join("out");
        let start = Instant::now();
        let mut child = paced(extra, Stdio::from(std::fs::File::create(&out).unwrap()));
        soon(&out, start, name, ready);
        assert!(child.try_wait().unwrap().is_none(), "the replay is still going");
        stop(child);
    }
}
