//! Every command is a good pipe citizen: with its stdout (or stderr)
//! closed before it writes, as `| head` leaves it, it ends quietly (no
//! panic, no exit 101) with the status it would have had.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_appraise");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Commands that write to stdout, each with the status it ends with.
const COMMANDS: &[(&[&str], i32)] = &[
    (&["schema"], 0),
    (&["classify", "0.5", "0.5"], 0),
    (&["classify", "0.5", "0.5", "--json"], 0),
    (&["check", "--format", "json"], 0),
    (&["run", "examples/first_encounter.jsonl"], 0),
    (&["run", "examples/first_encounter.jsonl", "--trace", "-"], 0),
    (&["explain", "tests/scenarios/first_encounter.toml", "--at", "5.5"], 0),
    (
        &[
            "explain",
            "tests/scenarios/first_encounter.toml",
            "--at",
            "5.5",
            "--json",
        ],
        0,
    ),
    (&["test"], 0),
    (&["fmt", "--check"], 0),
    (&["bench", "--ticks", "200", "--agents", "2"], 0),
    (&["man"], 0),
    (&["completions", "bash"], 0),
    (&["classify", "7", "0"], 2),
];

/// Run `args` with stdout (or stderr) a pipe whose reading end is closed
/// before the command starts writing.
fn closed(args: &[&str], stderr_too: bool) -> std::process::Output {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(ROOT)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    if stderr_too {
        drop(child.stderr.take());
    }
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_stdout_ends_every_command_quietly_with_its_status() {
    for (args, status) in COMMANDS {
        let out = closed(args, false);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !stderr.contains("panicked"),
            "appraise {args:?} | head panicked:\n{stderr}"
        );
        assert_eq!(out.status.code(), Some(*status), "appraise {args:?} | head:\n{stderr}");
    }
}

#[test]
fn a_closed_stderr_too_changes_no_status() {
    for (args, status) in COMMANDS {
        let out = closed(args, true);
        assert_eq!(out.status.code(), Some(*status), "appraise {args:?} with both closed");
    }
}

/// An output that fails (`--trace /dev/full`, stdout on `/dev/full`) is
/// reported once, by its name, with status 2, for one agent and many: not
/// once per tick, and not as an unnamed "writing output".
#[cfg(target_os = "linux")]
#[test]
fn a_full_output_is_reported_once_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let crowd = dir.path().join("crowd.jsonl");
    let lines: String = (0..50)
        .map(|i| format!("{{\"agent\":\"a{}\",\"t\":{}}}\n", i % 2, f64::from(i / 2) * 0.1))
        .collect();
    std::fs::write(&crowd, lines).unwrap();
    let crowd = crowd.to_str().unwrap();
    for (args, stdout_full, name) in [
        (
            &["run", "examples/first_encounter.jsonl", "--trace", "/dev/full"][..],
            false,
            "`/dev/full`",
        ),
        (
            &["run", crowd, "--agents", "--trace", "/dev/full"],
            false,
            "`/dev/full`",
        ),
        (&["run", "examples/first_encounter.jsonl"], true, "stdout"),
    ] {
        let stdout = if stdout_full {
            Stdio::from(std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap())
        } else {
            Stdio::null()
        };
        let out = Command::new(BIN)
            .args(args)
            .current_dir(ROOT)
            .stdout(stdout)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.matches("error:").count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains(&format!("error: writing output: {name}: No space left on device")),
            "{args:?}: {stderr}"
        );
    }
}
