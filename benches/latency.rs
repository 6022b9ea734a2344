//! Frame-to-output latency over a pipe, on the path users meet: the
//! release binary's `appraise run -` (a live stream: the reader thread,
//! the tick, the writer, the flush), fed one frame at a time.
//!
//! - **actions**: `appraise run -` with the actions on stdout, fed the
//!   example recordings one after the other (their `t` moved on, so the
//!   stream is one interaction after another), a frame every 3 ms as a
//!   perception pipeline sends them: for each frame that acts, the time
//!   from writing it until the action's first byte is read back. Which
//!   frames act is learnt first from a replay of the same stream with
//!   `--trace` (the output is deterministic), so the loop knows when to
//!   wait for a document and never waits for one that does not come.
//! - **trace**: `appraise run - --trace -`, where every frame writes a
//!   line: back to back, then 5 ms apart.
//!
//! The process idles between frames, so each one pays for waking it. The
//! figures include both pipe hops and this process's own reading: an upper
//! bound for the engine's share. Run with `cargo bench --bench latency`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // benches may panic
#![allow(missing_docs)]

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

/// How often the example stream goes round.
const ROUNDS: usize = 4;

fn main() {
    actions(ROUNDS, Duration::from_millis(3));
    trace(5_000, None);
    trace(1_000, Some(Duration::from_millis(5)));
}

/// The binary on `args` in the repository's root, stdin and stdout piped.
fn spawn(args: &[&str]) -> (Child, ChildStdin, BufReader<ChildStdout>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdin = child.stdin.take().unwrap();
    let stdout = BufReader::new(child.stdout.take().unwrap());
    (child, stdin, stdout)
}

/// The example recordings, `rounds` times, one after the other: each
/// frame's `t` moved past the previous recording's end.
fn example_stream(rounds: usize) -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .collect();
    files.sort();
    let mut frames = Vec::new();
    let mut offset = 0.0;
    for _ in 0..rounds {
        for f in &files {
            let mut last = 0.0;
            for line in std::fs::read_to_string(f).unwrap().lines() {
                let mut frame: serde_json::Map<String, serde_json::Value> = serde_json::from_str(line).unwrap();
                let t = frame["t"].as_f64().unwrap();
                last = t;
                frame.insert("t".into(), serde_json::json!(((offset + t) * 1000.0).round() / 1000.0));
                frames.push(serde_json::to_string(&frame).unwrap() + "\n");
            }
            offset += last + 1.0;
        }
    }
    frames
}

/// For each frame, whether its tick acts: a replay of the same stream,
/// read from its trace.
fn acting(frames: &[String]) -> Vec<bool> {
    let (mut child, mut stdin, stdout) = spawn(&["run", "-", "--trace", "-", "-q"]);
    let all: String = frames.concat();
    let writer = std::thread::spawn(move || stdin.write_all(all.as_bytes()).unwrap());
    let acts: Vec<bool> = stdout
        .lines()
        .map(|l| !serde_json::from_str::<serde_json::Value>(&l.unwrap()).unwrap()["action"].is_null())
        .collect();
    writer.join().unwrap();
    child.wait().unwrap();
    assert_eq!(acts.len(), frames.len(), "one trace line a frame");
    acts
}

/// `appraise run -`, actions on stdout: a frame every `pause`, and for
/// each frame that acts the time until its document's first byte.
fn actions(rounds: usize, pause: Duration) {
    let frames = example_stream(rounds);
    let acts = acting(&frames);
    let (mut child, mut stdin, mut stdout) = spawn(&["run", "-", "-q"]);
    let mut micros = Vec::new();
    let mut first = [0u8; 1];
    let mut rest = Vec::new();
    for (frame, acts) in frames.iter().zip(&acts) {
        let start = Instant::now();
        stdin.write_all(frame.as_bytes()).unwrap();
        stdin.flush().unwrap();
        if *acts {
            stdout.read_exact(&mut first).unwrap();
            micros.push(start.elapsed().as_secs_f64() * 1e6);
            assert_eq!(&first, b"<", "an XML document");
            rest.clear();
            stdout.read_until(b'\n', &mut rest).unwrap();
        }
        std::thread::sleep(pause.saturating_sub(start.elapsed()));
    }
    drop(stdin);
    // Nothing more: every action was read where it was expected.
    rest.clear();
    stdout.read_to_end(&mut rest).unwrap();
    assert!(rest.is_empty(), "an action that the trace did not announce");
    child.wait().unwrap();
    assert!(!micros.is_empty(), "no frame acted");
    report(
        &mut micros,
        &format!(
            "frame-to-action latency, {} actions of {} frames {} ms apart",
            acts.iter().filter(|a| **a).count(),
            frames.len(),
            pause.as_millis()
        ),
    );
}

/// `appraise run - --trace -`: `frames` frames, `pause` apart (none: back
/// to back), and the time until each one's line.
fn trace(frames: usize, pause: Option<Duration>) {
    let (mut child, mut stdin, mut stdout) = spawn(&["run", "-", "--trace", "-", "-q"]);
    let mut line = String::new();
    let mut micros = Vec::with_capacity(frames);
    for i in 0..frames {
        let frame = format!(
            "{{\"t\":{},\"human_present\":true,\"partner\":\"p1\",\"skeleton\":true,\"distance\":1.5,\"looking\":\"forward\",\"facial_expression\":\"{}\"}}\n",
            i as f64 / 10.0,
            if i % 3 == 0 { "smile" } else { "neutral" }
        );
        let start = Instant::now();
        stdin.write_all(frame.as_bytes()).unwrap();
        stdin.flush().unwrap();
        line.clear();
        stdout.read_line(&mut line).unwrap();
        micros.push(start.elapsed().as_secs_f64() * 1e6);
        assert!(line.starts_with("{\"tick\":"), "{line}");
        if let Some(p) = pause {
            std::thread::sleep(p);
        }
    }
    drop(stdin);
    child.wait().unwrap();
    let what = match pause {
        None => format!("frame-to-line latency over {frames} frames, back to back"),
        Some(p) => format!("frame-to-line latency over {frames} frames, {} ms apart", p.as_millis()),
    };
    report(&mut micros, &what);
}

/// Print the percentiles of `micros`.
fn report(micros: &mut [f64], what: &str) {
    micros.sort_by(f64::total_cmp);
    let q = |p: f64| micros[((micros.len() as f64 - 1.0) * p) as usize];
    println!(
        "{what}: p50 {:.1} us, p90 {:.1} us, p99 {:.1} us, max {:.1} us",
        q(0.5),
        q(0.9),
        q(0.99),
        q(1.0)
    );
}
