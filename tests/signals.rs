//! Signals end every run promptly, whatever it reads, and after one the
//! summary and the trace agree on what ran.
#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{arg, root, tempdir};

const BIN: &str = env!("CARGO_BIN_EXE_appraise");

/// The binary on `args` in the repository root, stdout and stderr piped.
fn spawn(args: &[&str]) -> Child {
    Command::new(BIN)
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The binary on `args`, fed through a pipe: the child (stderr piped,
/// stdout as given) and its stdin.
fn spawn_fed(args: &[&str], stdout: Stdio) -> (Child, std::process::ChildStdin) {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(stdout)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdin = child.stdin.take().unwrap();
    (child, stdin)
}

fn interrupt(child: &Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

/// Wait for the child at most `limit`; its exit code, or a failure.
fn wait_at_most(child: &mut Child, limit: Duration) -> i32 {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code().unwrap_or(-1);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("the run did not end within {limit:?} of SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Interrupt a run of `--summary json`: it ends with status 0 within 5 s,
/// saying why; its summary and its whole stderr.
fn summary_after_sigint(child: &mut Child) -> (serde_json::Value, String) {
    interrupt(child);
    assert_eq!(wait_at_most(child, Duration::from_secs(5)), 0);
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert!(stderr.contains("stopped by a signal"), "{stderr}");
    let summary = serde_json::from_str(stderr.lines().last().unwrap()).unwrap();
    (summary, stderr)
}

/// A FIFO named as the input is a live stream: frames come out as they
/// go in, and SIGINT ends the run while the writer stays silent.
#[test]
fn a_fifo_run_streams_and_ends_on_sigint() {
    let dir = tempdir();
    let fifo = dir.path().join("frames");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let mut child = spawn(&["run", arg(&fifo), "--trace", "-"]);
    // Opening the writing end lets the run open its reading end.
    let mut writer = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
    writer.write_all(b"{\"t\": 0.0}\n").unwrap();
    writer.flush().unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    assert!(line.starts_with("{\"tick\":0"), "{line}");
    // The writer stays open and silent: the read waits, the signal does not.
    std::thread::sleep(Duration::from_millis(200));
    interrupt(&child);
    assert_eq!(wait_at_most(&mut child, Duration::from_secs(5)), 0);
    drop(writer);
}

/// `run --agents` on a pipe that stays open and silent streams each
/// agent's tick as its line arrives and ends on SIGINT, with its summary:
/// the same loop as one agent's run.
#[test]
fn many_agents_on_a_silent_pipe_end_on_sigint() {
    let (mut child, mut stdin) = spawn_fed(
        &["run", "--agents", "-", "--trace", "-", "--summary", "json"],
        Stdio::piped(),
    );
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    for agent in ["a", "b"] {
        writeln!(stdin, "{{\"agent\": \"{agent}\", \"t\": 0.0, \"human_present\": true}}").unwrap();
        stdin.flush().unwrap();
        line.clear();
        out.read_line(&mut line).unwrap();
        assert!(
            line.starts_with(&format!("{{\"agent\":\"{agent}\",\"tick\":0")),
            "{line}"
        );
    }
    // The pipe stays open and silent: the read waits, the signal does not.
    std::thread::sleep(Duration::from_millis(200));
    let (summary, stderr) = summary_after_sigint(&mut child);
    assert_eq!(summary["agents"].as_u64(), Some(2), "{stderr}");
    assert_eq!(summary["ticks"].as_u64(), Some(2), "{stderr}");
    drop(stdin);
}

/// A producer faster than the ticks keeps `run --agents`' queue full:
/// SIGINT still ends the run at once, not at the end of an endless input.
#[test]
fn many_agents_on_a_busy_pipe_end_on_sigint() {
    let (mut child, mut stdin) = spawn_fed(&["run", "--agents", "-", "--summary", "json"], Stdio::null());
    // Writes until the run has ended and the pipe breaks.
    let writer = std::thread::spawn(move || {
        for i in 0u64.. {
            let line = format!(
                "{{\"agent\": \"a{}\", \"t\": {}.0, \"human_present\": true}}\n",
                i % 50,
                i / 50
            );
            if stdin.write_all(line.as_bytes()).is_err() {
                return;
            }
        }
    });
    std::thread::sleep(Duration::from_millis(500));
    let (summary, stderr) = summary_after_sigint(&mut child);
    assert!(summary["ticks"].as_u64().unwrap() > 0, "{stderr}");
    writer.join().unwrap();
}

/// A run blocked writing to a stdout nobody reads cannot end cleanly: the
/// first SIGINT waits with it, the second ends it at once, status 130.
#[test]
fn a_second_sigint_ends_a_run_blocked_on_its_stdout() {
    let (mut child, mut stdin) = spawn_fed(&["run", "-", "--trace", "-"], Stdio::piped());
    let writer = std::thread::spawn(move || {
        for i in 0u64.. {
            if writeln!(stdin, "{{\"t\": {i}.0}}").is_err() {
                return;
            }
        }
    });
    // Nobody reads stdout: the pipe fills and the run blocks on it.
    std::thread::sleep(Duration::from_millis(500));
    interrupt(&child);
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the first signal waits for the write"
    );
    interrupt(&child);
    assert_eq!(wait_at_most(&mut child, Duration::from_secs(5)), 130);
    writer.join().unwrap();
}

/// Interrupted mid-replay, the summary counts exactly the ticks the
/// trace has.
#[test]
fn after_sigint_the_summary_and_the_trace_agree() {
    let dir = tempdir();
    let trace = dir.path().join("trace.jsonl");
    let mut child = spawn(&[
        "run",
        "examples/too_close.jsonl",
        "--realtime",
        "--summary",
        "json",
        "--trace",
        arg(&trace),
    ]);
    std::thread::sleep(Duration::from_millis(700));
    let (summary, stderr) = summary_after_sigint(&mut child);
    let lines = std::fs::read_to_string(&trace).unwrap().lines().count() as u64;
    assert!(lines > 0, "{stderr}");
    assert_eq!(summary["ticks"].as_u64(), Some(lines), "{stderr}");
}

/// `fit` interrupted reports and writes the best found so far, with the
/// scenarios `test` needs beside it.
#[test]
fn an_interrupted_fit_writes_its_best() {
    let dir = tempdir();
    let out = dir.path().join("tuned");
    let mut child = spawn(&[
        "fit",
        "profiles/lively/fit.toml",
        "--profile",
        "profiles/lively",
        "--out",
        arg(&out),
        "--evaluations",
        "1000000",
    ]);
    std::thread::sleep(Duration::from_millis(1500));
    interrupt(&child);
    let code = wait_at_most(&mut child, Duration::from_secs(30));
    let mut stdout = String::new();
    std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut stdout).unwrap();
    assert!(code == 0 || code == 1, "{code}");
    assert!(stdout.contains("interrupted: the best found so far"), "{stdout}");
    assert!(out.join("motives/interact.motive").is_file());
    assert!(out.join("tests/scenarios").is_dir());
}

/// Two SIGINTs close together, as `timeout -s INT` sends them (to the
/// child, then to its group): the run ends, and the trace file and the
/// actions (stdout, a file here) hold every tick made before it.
#[test]
fn timeout_s_int_keeps_every_tick_made() {
    let dir = tempdir();
    let (trace, actions) = (dir.path().join("int.trace"), dir.path().join("out.xml"));
    let code = Command::new("timeout")
        .args(["-s", "INT", "--preserve-status", "2", BIN])
        .args([
            "run",
            "examples/first_encounter.jsonl",
            "--realtime",
            "--trace",
            arg(&trace),
        ])
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&actions).unwrap())
        .stderr(Stdio::null())
        .status()
        .unwrap()
        .code();
    // 0 if the run noticed the first signal before the second came.
    assert!(matches!(code, Some(0 | 130)), "{code:?}");
    let text = std::fs::read_to_string(&trace).unwrap();
    let ticks: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    // Ticks every 0.1 s from the start: 2 s make about 20 (a debug build
    // on a loaded machine starts late).
    assert!(ticks.len() >= 10, "{} ticks in the trace", ticks.len());
    assert!(text.ends_with('\n'));
    let out = std::fs::read_to_string(&actions).unwrap();
    assert!(out.contains("id=\"a1\""), "the action due at 0.2 s: {out:?}");
}

/// A second signal while the run is stuck writing to a stderr nobody
/// reads (a report per bad line): status 130, and the trace and the
/// actions, two files, are flushed: every frame before the last bad line
/// reported has its tick in the trace.
#[test]
fn a_second_signal_flushes_the_files_of_a_stuck_run() {
    let dir = tempdir();
    let (frames, trace, actions) = (
        dir.path().join("frames.jsonl"),
        dir.path().join("trace.jsonl"),
        dir.path().join("out.xml"),
    );
    // A good frame, then a bad line, 20,000 times.
    let mut text = String::new();
    for i in 0..20_000 {
        let present = (i / 50) % 2 == 1;
        text.push_str(&format!(
            "{{\"t\": {:.1}, \"human_present\": {present}}}\nx\n",
            f64::from(i) * 0.1
        ));
    }
    std::fs::write(&frames, text).unwrap();
    let mut child = Command::new(BIN)
        .args(["run", arg(&frames), "--trace", arg(&trace)])
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&actions).unwrap())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Nobody reads stderr: its pipe fills and the run blocks on a report.
    std::thread::sleep(Duration::from_millis(800));
    interrupt(&child);
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the first signal waits for the write"
    );
    interrupt(&child);
    assert_eq!(wait_at_most(&mut child, Duration::from_secs(5)), 130);
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    // The last bad line reported: `frames.jsonl:2N:1: …`, after N frames.
    let reported: u64 = stderr
        .lines()
        .filter_map(|l| l.split(':').nth(1)?.parse().ok())
        .max()
        .unwrap();
    let written = std::fs::read_to_string(&trace).unwrap();
    assert!(written.ends_with('\n'), "a whole trace line last");
    let ticks = written.lines().count() as u64;
    assert!(
        ticks >= reported / 2,
        "{ticks} ticks in the trace, {reported} lines reported"
    );
    let out = std::fs::read_to_string(&actions).unwrap();
    assert!(out.is_empty() || out.ends_with('\n'), "whole action documents");
}
