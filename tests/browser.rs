//! The dashboard in a real browser: a recording is streamed in real time
//! into `appraise run --serve`, Debian's chromium (headless, driven by
//! playwright-core from `tests/browser/`) loads the page, and what the page
//! shows is checked against the run's own trace, tick by tick.
//!
//! Needs `/usr/bin/chromium` (or `$CHROMIUM`) and `npm ci` in
//! `tests/browser/`; `.ci/run` installs both. Without them each test is
//! reported `ignored`, with the reason, unless `CI` is set, where it fails
//! (`common::harness`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use std::collections::BTreeSet;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn main() -> std::process::ExitCode {
    let needs = || browser().map(|_| ());
    common::harness::main(&[
        common::harness::Trial {
            name: "the_dashboard_follows_a_live_stream",
            needs,
            run: the_dashboard_follows_a_live_stream,
        },
        common::harness::Trial {
            name: "the_face_the_mood_and_the_layout_at_1280x800",
            needs,
            run: the_face_the_mood_and_the_layout_at_1280x800,
        },
    ])
}

/// The browser and the driver, or why not.
fn browser() -> Result<PathBuf, String> {
    let chromium = std::env::var_os("CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from);
    if !chromium.exists() {
        return Err(format!("no browser at {}", chromium.display()));
    }
    if !Path::new(ROOT)
        .join("tests/browser/node_modules/playwright-core")
        .exists()
    {
        return Err("playwright-core is not installed: run `npm ci` in tests/browser".into());
    }
    Ok(chromium)
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

/// What a live run showed: the page's samples and the run's own trace.
struct Live {
    seen: Value,
    trace: Vec<Value>,
    frames: usize,
}

/// Stream `recording` at 10 Hz into `run --serve` (with `args` besides)
/// while the page driver samples the dashboard.
fn live(args: &[&str], recording: &str, viewport: &str) -> Live {
    let chromium = browser().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let trace_path = dir.path().join("trace.jsonl");
    let mut app = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(["run", "--serve", "127.0.0.1:0", "--quiet", "--trace"])
        .arg(&trace_path)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (lines_tx, lines) = mpsc::channel();
    let stderr = app.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if lines_tx.send(line).is_err() {
                return;
            }
        }
    });
    let url = loop {
        let line = lines
            .recv_timeout(Duration::from_secs(20))
            .expect("the server announces its address");
        if let Some(rest) = line.strip_prefix("dashboard at ") {
            break format!("{}/", rest.trim());
        }
    };

    // The page is open before the first frame, as when someone watches.
    let recording = std::fs::read_to_string(Path::new(ROOT).join(recording)).unwrap();
    let frames: Vec<&str> = recording.lines().collect();
    // Sampling starts once the page has loaded and outlasts the stream by
    // a few seconds, however long the browser takes to start.
    let seconds = frames.len() as f64 / 10.0 + 4.0;
    let shot = dir.path().join("dashboard.png");
    let page = Command::new("node")
        .arg(Path::new(ROOT).join("tests/browser/dashboard.mjs"))
        .arg(&url)
        .arg(seconds.to_string())
        .arg(&shot)
        .arg(viewport)
        .env("CHROMIUM", &chromium)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));

    // Stream the recording at its own pace, 10 frames a second.
    let mut stdin = app.stdin.take().unwrap();
    let started = Instant::now();
    for (i, frame) in frames.iter().enumerate() {
        let due = started + Duration::from_millis(100 * i as u64);
        std::thread::sleep(due.saturating_duration_since(Instant::now()));
        writeln!(stdin, "{frame}").unwrap();
        stdin.flush().unwrap();
    }
    let out = page.wait_with_output().unwrap();
    drop(stdin);
    let _ = app.kill();
    let _ = app.wait();
    assert!(
        out.status.success(),
        "the page driver failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let seen = json(String::from_utf8_lossy(&out.stdout).trim());
    assert_eq!(seen["errors"], serde_json::json!([]), "the page logged errors");
    assert!(shot.exists(), "a screenshot was taken");
    // `APPRAISE_SCREENSHOT=docs/dashboard.png cargo test --test browser
    // 1280x800` keeps the book's picture of the dashboard the page of today.
    if let Some(keep) = std::env::var_os("APPRAISE_SCREENSHOT") {
        std::fs::copy(&shot, keep).unwrap();
    }

    let trace: Vec<Value> = std::fs::read_to_string(&trace_path)
        .unwrap()
        .lines()
        .map(json)
        .collect();
    assert_eq!(trace.len(), frames.len(), "every frame ran a tick");
    // The session explains for the dashboard; the trace stays as asked.
    assert!(
        trace.iter().all(|l| l.get("why").is_none()),
        "`why` in a trace without --why"
    );
    Live {
        seen,
        trace,
        frames: frames.len(),
    }
}

fn the_dashboard_follows_a_live_stream() {
    let Live { seen, trace, frames } = live(&[], "examples/first_encounter.jsonl", "1600x1000");
    let samples = seen["samples"].as_array().unwrap();
    let shown: Vec<&Value> = samples.iter().filter(|s| !s["tick"].is_null()).collect();
    let mut ticks = Vec::new();
    let mut words = BTreeSet::new();
    for s in &shown {
        let tick = s["tick"].as_u64().unwrap() as usize;
        let line = &trace[tick];
        // Everything on the page is that tick's, as the engine wrote it.
        let word = line["emotion"].as_str().unwrap().replace('_', " ");
        assert_eq!(
            s["emotion"].as_str(),
            Some(word.as_str()),
            "tick {tick}: the emotion word"
        );
        let (v, a) = (line["valence"].as_f64().unwrap(), line["arousal"].as_f64().unwrap());
        let (x, y) = (s["x"].as_f64().unwrap(), s["y"].as_f64().unwrap());
        assert!(
            (x - v).abs() < 1e-9 && (y + a).abs() < 1e-9,
            "tick {tick}: point ({x}, {y}) for V {v}, A {a}"
        );
        assert_eq!(s["winner"], line["winner"], "tick {tick}: the winner");
        assert!(
            s["mood"].is_null(),
            "tick {tick}: a mood drawn for a profile without one"
        );
        for (name, m) in line["motives"].as_object().unwrap() {
            let bar = &s["bars"][name];
            match m["satisfaction"].as_f64() {
                Some(want) => {
                    let got = bar["s"].as_f64().unwrap_or(f64::NAN);
                    assert!(
                        (got - want).abs() < 1e-9,
                        "tick {tick}: {name}'s bar shows {got}, S is {want}"
                    );
                    assert_ne!(bar["width"], "0px", "tick {tick}: {name}'s bar is drawn");
                }
                None => assert!(
                    bar["s"].is_null(),
                    "tick {tick}: {name} is idle but its bar shows {bar}"
                ),
            }
        }
        ticks.push(tick);
        words.insert(word);
    }
    // The page kept up: it moved on through the whole stream, not stuck on
    // one board, and went through the session's changes of feeling.
    assert!(ticks.windows(2).all(|w| w[0] <= w[1]), "ticks went back: {ticks:?}");
    let distinct: BTreeSet<usize> = ticks.iter().copied().collect();
    assert!(
        distinct.len() >= frames / 4,
        "the page showed only {} ticks of {}: {ticks:?}",
        distinct.len(),
        frames
    );
    assert!(
        *ticks.last().unwrap() + 5 >= frames,
        "the page ended at tick {:?} of {}",
        ticks.last(),
        frames
    );
    assert!(words.len() >= 3, "the page showed only {words:?}");
    // The page says the tick in `appraise explain`'s sentences.
    let last = shown.last().unwrap();
    let t = trace[last["tick"].as_u64().unwrap() as usize]["t"].as_f64().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args([
            "explain",
            "examples/first_encounter.jsonl",
            "--json",
            "--at",
            &t.to_string(),
        ])
        .current_dir(ROOT)
        .output()
        .unwrap();
    let report = json(&String::from_utf8_lossy(&out.stdout));
    assert!(!last["why"].as_array().unwrap().is_empty(), "no sentences on the page");
    assert_eq!(last["why"], report["at"]["sentences"], "the page's why at {t} s");
}

/// `too_close` streamed at 10 Hz into the lively profile, watched at
/// 1280x800: the face shows the expression `appraise ros` would publish
/// for each tick, the mood's point is where the trace says it is, every
/// percept row is on screen, no two words of the circumplex overlap, and
/// the history has its time labels.
fn the_face_the_mood_and_the_layout_at_1280x800() {
    let Live { seen, trace, .. } = live(
        &["--profile", "profiles/lively"],
        "examples/too_close.jsonl",
        "1280x800",
    );
    let map: toml::Table = std::fs::read_to_string(Path::new(ROOT).join("ros/map.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let expressions = map["output"]["expressions"].as_table().unwrap();
    let mut shown = BTreeSet::new();
    for s in seen["samples"].as_array().unwrap() {
        let Some(tick) = s["tick"].as_u64() else { continue };
        let word = trace[tick as usize]["emotion"].as_str().unwrap();
        let want = expressions.get(word).and_then(|e| e.as_str()).unwrap_or("neutral");
        assert_eq!(s["expression"].as_str(), Some(want), "tick {tick}: the face for {word}");
        shown.insert(want.to_string());
    }
    assert!(shown.len() >= 3, "the face showed only {shown:?}");
    let layout = &seen["layout"];
    let (w, h) = (
        layout["viewport"]["width"].as_f64().unwrap(),
        layout["viewport"]["height"].as_f64().unwrap(),
    );
    let percepts = layout["percepts"].as_array().unwrap();
    assert_eq!(percepts.len(), 11, "a row per channel");
    for p in percepts {
        assert!(
            p["top"].as_f64().unwrap() >= 0.0
                && p["left"].as_f64().unwrap() >= 0.0
                && p["bottom"].as_f64().unwrap() <= h
                && p["right"].as_f64().unwrap() <= w,
            "percept row off screen at {w}x{h}: {p}"
        );
    }
    let words = layout["words"].as_array().unwrap();
    assert_eq!(words.len(), 28);
    let edge = |b: &Value, k: &str| b[k].as_f64().unwrap();
    for (i, a) in words.iter().enumerate() {
        for b in &words[i + 1..] {
            let apart = edge(a, "right") <= edge(b, "left")
                || edge(b, "right") <= edge(a, "left")
                || edge(a, "bottom") <= edge(b, "top")
                || edge(b, "bottom") <= edge(a, "top");
            assert!(apart, "the words {} and {} overlap", a["word"], b["word"]);
        }
    }
    let ticks = layout["ticks"].as_array().unwrap();
    assert!(ticks.len() >= 5, "the history has {} labelled ticks", ticks.len());
    // The Why panel is the one below the fold at 1280x800, as the book
    // says: whole within 1,024 px of page height, across the width.
    let why = &layout["why"];
    assert!(
        edge(why, "top") >= 0.0 && edge(why, "left") >= 0.0 && edge(why, "bottom") <= 1024.0 && edge(why, "right") <= w,
        "the Why panel is not whole within 1280x1024: {why}"
    );
    // Paused and scrubbed back: the page shows an earlier tick, all of it
    // that tick's.
    let scrub = &seen["scrub"];
    assert_eq!(scrub["button"], "live", "paused: the button goes back to live");
    let tick = scrub["tick"].as_u64().unwrap() as usize;
    let newest = seen["samples"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s["tick"].as_u64())
        .max()
        .unwrap();
    assert!(
        scrub["max"].as_u64().unwrap() > 20 && (tick as u64) < newest,
        "scrubbed to {scrub} of {newest}"
    );
    let line = &trace[tick];
    assert_eq!(
        scrub["emotion"].as_str(),
        Some(line["emotion"].as_str().unwrap().replace('_', " ").as_str())
    );
    let want = expressions
        .get(line["emotion"].as_str().unwrap())
        .and_then(|e| e.as_str())
        .unwrap_or("neutral");
    assert_eq!(scrub["expression"].as_str(), Some(want), "the face of tick {tick}");
    assert!(ticks.iter().all(|t| t.as_str().unwrap().ends_with(" s")), "{ticks:?}");
    assert_eq!(seen["errors"], serde_json::json!([]), "the page logged errors");
    let mut checked = 0;
    for s in seen["samples"].as_array().unwrap() {
        let Some(tick) = s["tick"].as_u64() else { continue };
        let mood = &trace[tick as usize]["mood"];
        assert_eq!(s["mood"]["word"], mood["word"], "tick {tick}: the mood's word");
        let (x, y) = (s["mood"]["x"].as_f64().unwrap(), s["mood"]["y"].as_f64().unwrap());
        let (v, a) = (mood["valence"].as_f64().unwrap(), mood["arousal"].as_f64().unwrap());
        assert!(
            (x - v).abs() < 1e-9 && (y + a).abs() < 1e-9,
            "tick {tick}: mood at ({x}, {y}) for {mood}"
        );
        assert!(s["mood"]["trail"].as_u64().unwrap() >= 1, "tick {tick}: no trail");
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} samples showed a tick");
}
