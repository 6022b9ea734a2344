//! The command line, tested through the binary.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use common::{profile_copy, root};
use std::path::Path;

use std::process::{Command, Output};

fn appraise(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn check_on_the_repository_is_clean() {
    let out = appraise(&["check"], root());
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("using profile ."), "{err}");
    assert!(err.contains("ok: 6 motives, 28 emotions, 11 channels,"), "{err}");
}

#[test]
fn check_uses_the_embedded_profile_elsewhere() {
    let out = appraise(&["check"], &std::env::temp_dir());
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("embedded default profile"), "{err}");
}

#[test]
fn misspelt_looking_is_positioned_with_a_hint() {
    let dir = profile_copy("misspelt");
    let path = dir.join("motives/interact.motive");
    let src = std::fs::read_to_string(&path)
        .unwrap()
        .replace("looking == forward", "lokking == forward");
    std::fs::write(&path, src).unwrap();
    let out = appraise(&["check", "--profile", dir.to_str().unwrap()], root());
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("motives/interact.motive:7:17"), "{err}");
    assert!(err.contains("did you mean `looking`?"), "{err}");
    assert!(err.contains("^^^^^^^"), "{err}");

    let out = appraise(
        &["check", "--profile", dir.to_str().unwrap(), "--format", "json"],
        root(),
    );
    assert_eq!(out.status.code(), Some(1));
    let line = text(&out.stdout);
    let v: serde_json::Value = serde_json::from_str(line.lines().next().unwrap()).unwrap();
    // The path opens from the current directory.
    assert_eq!(v["file"], path.to_str().unwrap());
    assert!(std::path::Path::new(v["file"].as_str().unwrap()).is_file());
    assert_eq!((v["line"].as_u64(), v["column"].as_u64()), (Some(7), Some(17)));
    // The did-you-mean as a machine-applicable replacement.
    let fix = &v["fixes"][0];
    assert_eq!(fix["text"], "looking");
    assert_eq!(
        (fix["line"].as_u64(), fix["column"].as_u64(), fix["end_column"].as_u64()),
        (Some(7), Some(17), Some(24))
    );
    assert_eq!((v["end_line"].as_u64(), v["end_column"].as_u64()), (Some(7), Some(24)));
    assert_eq!(v["severity"], "error");
    assert_eq!(v["code"], "E0100");
    assert_eq!(v["help"], "did you mean `looking`?");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn warnings_pass_unless_denied() {
    let dir = profile_copy("warn");
    let path = dir.join("motives/interact.motive");
    let src = std::fs::read_to_string(&path)
        .unwrap()
        .replace("pos_step    0.003", "pos_step    -0.003");
    std::fs::write(&path, src).unwrap();
    let d = dir.to_str().unwrap();
    let out = appraise(&["check", "--profile", d], root());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("warning[W0113]"));
    let out = appraise(&["check", "--profile", d, "--deny-warnings"], root());
    assert_eq!(out.status.code(), Some(1));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn usage_and_io_errors_exit_2() {
    let out = appraise(&["check", "--profile", "/nonexistent/profile"], root());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("is not a directory"));
    let out = appraise(&["check", "--format", "xml"], root());
    assert_eq!(out.status.code(), Some(2));
    let out = appraise(&["frobnicate"], root());
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn classify_takes_negative_numbers() {
    let out = appraise(&["classify", "-0.4", "0.6", "--json"], root());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&text(&out.stdout)).unwrap();
    assert_eq!(v["emotion"], "annoyed");
    let angle = v["angle_deg"].as_f64().unwrap();
    assert!((angle - 123.69).abs() < 0.01, "{angle}");
    let out = appraise(&["classify", "0.01", "0.02"], root());
    assert!(text(&out.stdout).contains("emotion  neutral"));
}

fn appraise_stdin(args: &[&str], input: &str) -> Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(args)
        .current_dir(root())
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn run_prints_bml_actions_and_a_summary() {
    let out = appraise(&["run", "examples/first_encounter.jsonl"], root());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.lines().count() >= 2);
    assert!(
        stdout
            .lines()
            .all(|l| l.starts_with("<bml xmlns=\"http://www.bml-initiative.org/bml/bml-1.0\"")),
        "{stdout}"
    );
    let err = text(&out.stderr);
    assert!(
        err.contains("140 ticks over 13.90 s") && err.contains("emotions visited:"),
        "{err}"
    );
    let robin = text(
        &appraise(
            &["run", "examples/first_encounter.jsonl", "--dialect", "robin", "-q"],
            root(),
        )
        .stdout,
    );
    assert!(robin.lines().all(|l| l.starts_with("<behaviour id=\"a")), "{robin}");
}

#[test]
fn run_trace_to_stdout_is_one_json_object_per_tick() {
    let out = appraise(&["run", "examples/nobody.jsonl", "--trace", "-", "-q"], root());
    let stdout = text(&out.stdout);
    assert_eq!(stdout.lines().count(), 200);
    for line in stdout.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(v["emotion"].is_string());
    }
}

#[test]
fn bad_frames_are_reported_and_skipped_or_stop_under_strict() {
    let input = "{\"t\":0}\nnot json\n{\"t\":0.2,\"looking\":\"sideways\"}\n{\"t\":0.3}\n";
    let out = appraise_stdin(&["run", "-", "--trace", "-"], input);
    assert_eq!(out.status.code(), Some(0));
    let err = text(&out.stderr);
    assert!(err.contains("line 2: "), "{err}");
    assert!(
        err.contains("line 3: field `looking`: unknown symbol `sideways`"),
        "{err}"
    );
    assert!(err.contains("2 bad frames skipped"), "{err}");
    assert_eq!(text(&out.stdout).lines().count(), 2);

    let out = appraise_stdin(&["run", "--strict", "--trace", "-"], input);
    assert_eq!(out.status.code(), Some(1));
    // The good frame before the bad one was written out.
    assert_eq!(text(&out.stdout).lines().count(), 1);
}

#[test]
fn editing_a_copied_profile_changes_the_trace_without_a_rebuild() {
    let dir = profile_copy("edit");
    let d = dir.to_str().unwrap().to_string();
    let trace = |d: &str| {
        text(
            &appraise(
                &[
                    "run",
                    "examples/engagement_lost.jsonl",
                    "--profile",
                    d,
                    "--trace",
                    "-",
                    "-q",
                ],
                root(),
            )
            .stdout,
        )
    };
    let before = trace(&d);
    let path = dir.join("motives/interact.motive");
    let src = std::fs::read_to_string(&path)
        .unwrap()
        .replace("neg_step    -0.02", "neg_step    -0.05");
    std::fs::write(&path, src).unwrap();
    let after = trace(&d);
    assert_ne!(before, after);
    assert_eq!(before.lines().count(), after.lines().count());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn scenario_goldens_catch_a_changed_step_and_bless_accepts_it() {
    let dir = profile_copy("scenarios");
    let scen = dir.join("tests/scenarios");
    std::fs::create_dir_all(&scen).unwrap();
    for entry in std::fs::read_dir(root().join("tests/scenarios")).unwrap() {
        let p = entry.unwrap().path();
        std::fs::copy(&p, scen.join(p.file_name().unwrap())).unwrap();
    }
    // The recording path is relative to the scenario: point it at the repository.
    let rec = scen.join("recorded_first_encounter.toml");
    let src = std::fs::read_to_string(&rec)
        .unwrap()
        .replace("../../examples/", &format!("{}/examples/", root().display()));
    std::fs::write(&rec, src).unwrap();
    let d = dir.to_str().unwrap();
    let out = appraise(&["test", "--profile", d], root());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    assert!(text(&out.stdout).ends_with("8 passed, 0 failed\n"));

    let path = dir.join("motives/interact.motive");
    let src = std::fs::read_to_string(&path)
        .unwrap()
        .replace("pos_step    0.003", "pos_step    0.004");
    std::fs::write(&path, src).unwrap();
    let out = appraise(&["test", "--profile", d], root());
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("FAIL first_encounter"), "{stdout}");
    assert!(
        stdout.contains("--- first_encounter.golden (committed)") && stdout.contains("\n@@ -"),
        "{stdout}"
    );
    assert!(
        stdout.contains("\n-   50 t=5.00") && stdout.contains("\n+   50 t=5.00"),
        "{stdout}"
    );
    assert!(stdout.contains("(accept it with --bless)"));

    let out = appraise(&["test", "--profile", d, "--bless"], root());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    let out = appraise(&["test", "--profile", d], root());
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_bad_scenario_gets_positioned_diagnostics() {
    let dir = std::env::temp_dir().join(format!("appraise-bad-scenario-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(&file, "[[segment]]\nduration = 1\nset = { lookng = \"forward\", distance = \"far\" }\n[[expect]]\nat = 0.5\nwinner = \"Interactt\"\n").unwrap();
    let out = appraise(&["test", file.to_str().unwrap()], root());
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stdout.contains("bad.toml:3:9") && stdout.contains("did you mean `looking`?"),
        "{stdout}"
    );
    assert!(stdout.contains("channel `distance` takes a number"), "{stdout}");
    assert!(stdout.contains("did you mean `Interact`?"), "{stdout}");
    assert!(stdout.ends_with("0 passed, 1 failed\n"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn plot_writes_svg_and_png_with_the_bundled_font() {
    let dir = std::env::temp_dir().join(format!("appraise-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("trace.jsonl");
    let out = appraise(
        &[
            "run",
            "examples/too_close.jsonl",
            "-q",
            "--trace",
            trace.to_str().unwrap(),
        ],
        root(),
    );
    assert_eq!(out.status.code(), Some(0));
    let svg = dir.join("plot.svg");
    let out = appraise(
        &["plot", trace.to_str().unwrap(), "--out", svg.to_str().unwrap()],
        root(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert!(doc.starts_with("<svg") && doc.trim_end().ends_with("</svg>"));
    for word in [
        "happy",
        "annoyed",
        "at ease",
        "pleased",
        "neutral",
        "SelfPreservation",
        "arousal",
        "valence",
    ] {
        assert!(doc.contains(word), "{word} missing from the SVG");
    }
    let png = dir.join("plot.png");
    let out = appraise(
        &["plot", trace.to_str().unwrap(), "--out", png.to_str().unwrap()],
        root(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(bytes.len() > 10_000);
    let out = appraise(
        &[
            "plot",
            trace.to_str().unwrap(),
            "--out",
            dir.join("plot.gif").to_str().unwrap(),
        ],
        root(),
    );
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_bad_rate_is_a_usage_error() {
    let out = appraise(&["run", "examples/nobody.jsonl", "--rate", "0"], root());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--rate must be a positive number"));
}

#[test]
fn a_text_trace_for_people() {
    let out = appraise(
        &[
            "run",
            "examples/too_close.jsonl",
            "--trace",
            "-",
            "--trace-format",
            "text",
            "-q",
        ],
        root(),
    );
    let stdout = text(&out.stdout);
    assert_eq!(stdout.lines().count(), 120);
    let line = stdout.lines().nth(30).unwrap();
    assert!(
        line.starts_with("   30 t=3.00") && line.contains("win=SelfPreservation"),
        "{line}"
    );
}
