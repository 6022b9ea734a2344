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
