//! Live operation through the binary: output flushed per frame on a pipe,
//! and `--watch` swapping in an edited profile between frames (or keeping
//! the last good one when the edit is broken), losing no frame.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use common::{paper_copy, root};

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

struct Live {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<String>,
    stderr: Arc<Mutex<String>>,
}

impl Live {
    fn start(args: &[&str]) -> Live {
        let mut child = Command::new(env!("CARGO_BIN_EXE_appraise"))
            .args(args)
            .current_dir(root())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        let (tx, lines) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                if tx.send(line.unwrap()).is_err() {
                    return;
                }
            }
        });
        let stderr = Arc::new(Mutex::new(String::new()));
        let sink = Arc::clone(&stderr);
        let mut err = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = err.read(&mut buf) {
                if n == 0 {
                    return;
                }
                sink.lock().unwrap().push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
        Live {
            child,
            stdin,
            lines,
            stderr,
        }
    }

    /// Send one frame and wait for its trace line: it must come while the
    /// input is still open, so it was flushed at once.
    fn frame(&mut self, json: &str) -> serde_json::Value {
        writeln!(self.stdin, "{json}").unwrap();
        self.stdin.flush().unwrap();
        let line = self
            .lines
            .recv_timeout(Duration::from_secs(10))
            .expect("no output for a frame on a live pipe");
        serde_json::from_str(&line).unwrap()
    }

    fn wait_stderr(&self, needle: &str) -> bool {
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(10) {
            if self.stderr.lock().unwrap().contains(needle) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }

    /// Send `frame` until SelfEntertainment's S steps by more than 0.01
    /// (an edit took), for at most 10 s; the last step. `last` and `sent`
    /// follow along.
    fn until_it_steps(&mut self, frame: &str, last: &mut serde_json::Value, sent: &mut i32) -> f64 {
        let s = |v: &serde_json::Value| v["motives"]["SelfEntertainment"]["satisfaction"].as_f64().unwrap();
        let start = Instant::now();
        let mut step = 0.0;
        while start.elapsed() < Duration::from_secs(10) {
            let prev = s(last);
            *last = self.frame(frame);
            *sent += 1;
            step = s(last) - prev;
            if step > 0.01 {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        step
    }

    fn finish(mut self) -> (i32, String) {
        drop(self.stdin);
        let status = self.child.wait().unwrap();
        std::thread::sleep(Duration::from_millis(50));
        let err = self.stderr.lock().unwrap().clone();
        (status.code().unwrap_or(-1), err)
    }
}

/// Make SelfEntertainment's rate a hundred times larger in the profile at
/// `dir`; the motive file's path.
fn faster_entertainment(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("motives/self_entertainment.motive");
    let original = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, original.replace("pos_rate    0.03/s", "pos_rate    0.3/s")).unwrap();
    path
}

#[test]
fn a_pipe_gets_every_line_as_soon_as_its_frame_is_processed() {
    let mut live = Live::start(&["run", "-", "--trace", "-"]);
    for i in 0..5 {
        let v = live.frame(&format!("{{\"t\":{i}.0,\"human_present\":true}}"));
        assert_eq!(v["tick"], i);
    }
    let (code, _) = live.finish();
    assert_eq!(code, 0);
}

#[test]
fn watch_swaps_a_clean_edit_in_and_keeps_running_on_a_broken_one() {
    let dir = paper_copy();
    let d = dir.path().to_str().unwrap().to_string();
    let mut live = Live::start(&["run", "--watch", "--profile", &d, "-", "--trace", "-"]);
    let s = |v: &serde_json::Value| v["motives"]["SelfEntertainment"]["satisfaction"].as_f64();
    // Nobody there: after 3 s (30 frames at 10 Hz) SelfEntertainment engages
    // and grows 0.03/s, i.e. 0.003 a frame.
    let mut sent = 0;
    let mut last = serde_json::Value::Null;
    while s(&last).is_none() || sent < 35 {
        last = live.frame("{}");
        sent += 1;
    }
    let before = s(&last).unwrap();
    last = live.frame("{}");
    sent += 1;
    assert!((s(&last).unwrap() - before - 0.003).abs() < 1e-9);

    // A clean edit: the rate a hundred times larger.
    let path = faster_entertainment(dir.path());
    let step = live.until_it_steps("{}", &mut last, &mut sent);
    assert!((step - 0.03).abs() < 1e-9, "the edit did not take: step {step}");
    assert!(live.wait_stderr("profile reloaded"));
    // The state carried over: S went on from where it was, it did not restart.
    assert!(s(&last).unwrap() > before);

    // A broken edit: reported, and the last good profile keeps running.
    std::fs::write(
        &path,
        "motive SelfEntertainment {\n    triggering not human_present for\n}\n",
    )
    .unwrap();
    assert!(live.wait_stderr("still running the last good one"));
    for _ in 0..3 {
        let prev = s(&last).unwrap();
        last = live.frame("{}");
        sent += 1;
        assert!((s(&last).unwrap() - prev - 0.03).abs() < 1e-9 || s(&last).unwrap() >= 0.9);
    }
    assert_eq!(last["tick"], sent - 1, "a frame was lost or processed twice");
    let (code, err) = live.finish();
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("error[E0002]"), "{err}");
}

/// `run --agents --watch`: an edit reaches every agent at once, each
/// going on from its own state, and no line is lost.
#[test]
fn watch_swaps_an_edit_into_every_agent() {
    let dir = paper_copy();
    let d = dir.path().to_str().unwrap().to_string();
    let mut live = Live::start(&["run", "--agents", "--watch", "--profile", &d, "-", "--trace", "-"]);
    let s = |v: &serde_json::Value| v["motives"]["SelfEntertainment"]["satisfaction"].as_f64();
    // Nobody there: SelfEntertainment engages after 3 s (30 lines at 10 Hz).
    let mut last = [serde_json::Value::Null, serde_json::Value::Null];
    let mut sent = 0;
    for _ in 0..35 {
        for (i, agent) in ["a", "b"].iter().enumerate() {
            last[i] = live.frame(&format!("{{\"agent\":\"{agent}\"}}"));
            assert_eq!(last[i]["agent"], *agent);
            sent += 1;
        }
    }
    let before: Vec<f64> = last.iter().map(|v| s(v).unwrap()).collect();
    faster_entertainment(dir.path());
    // The swap comes at a line: agent a's lines go on until one steps at
    // the new rate.
    let step = live.until_it_steps("{\"agent\":\"a\"}", &mut last[0], &mut sent);
    assert!((step - 0.03).abs() < 1e-9, "the edit did not take: step {step}");
    assert!(live.wait_stderr("profile reloaded (before line"));
    // Agent b, silent meanwhile, steps at the new rate from its own state.
    let prev = s(&last[1]).unwrap();
    last[1] = live.frame("{\"agent\":\"b\"}");
    sent += 1;
    let step = s(&last[1]).unwrap() - prev;
    assert!((step - 0.03).abs() < 1e-9, "b: the edit did not take: step {step}");
    assert_eq!(last[1]["tick"], 35, "b: a line was lost");
    for (i, agent) in ["a", "b"].iter().enumerate() {
        assert!(s(&last[i]).unwrap() > before[i], "{agent} restarted");
    }
    let (code, err) = live.finish();
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(&format!("{} ticks", sent)), "{err}");
}

#[test]
fn watch_needs_a_directory() {
    let dir = common::tempdir();
    let out = common::appraise_in(dir.path(), &["run", "--watch", "examples/nobody.jsonl"], None);
    insta::assert_snapshot!(out.shown(&[(dir.path(), "[TMP]")]));
}
