//! Frame-to-output latency over a pipe, on the path users meet: `appraise
//! run - --trace -` (a live stream: the reader thread, the tick, the
//! flush) is fed one frame at a time, and the time until its line comes
//! back is recorded, first back to back, then with the frames 5 ms apart
//! as a perception pipeline sends them (the process idles between frames,
//! so each one pays for waking it). The figures include both pipe hops and
//! this process's own reading, so they are an upper bound for the engine's
//! share. Run with `cargo bench --bench latency`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // benches may panic
#![allow(missing_docs)]

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::Instant;

fn main() {
    measure(5_000, None);
    measure(1_000, Some(std::time::Duration::from_millis(5)));
}

/// Feed `frames` frames, `pause` apart (none: back to back), and print the
/// percentiles of frame-to-line latency.
fn measure(frames: usize, pause: Option<std::time::Duration>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(["run", "-", "--trace", "-", "-q"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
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
    micros.sort_by(f64::total_cmp);
    let q = |p: f64| micros[((micros.len() as f64 - 1.0) * p) as usize];
    println!(
        "frame-to-line latency over {frames} frames{}: p50 {:.1} us, p90 {:.1} us, p99 {:.1} us, max {:.1} us",
        pause.map_or(String::from(", back to back"), |p| format!(
            ", {} ms apart",
            p.as_millis()
        )),
        q(0.5),
        q(0.9),
        q(0.99),
        q(1.0)
    );
}
