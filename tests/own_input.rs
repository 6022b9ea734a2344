//! A command never destroys its own input: an output that is one of the
//! files it reads (the same path, a symbolic link or a hard link to it) is
//! refused with status 2 before anything is written, and the input is
//! left as it was.
#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::path::Path;

use common::{appraise_in, root, tempdir};

/// `dir/rec.jsonl` (a copy of a recording), a symbolic and a hard link to it.
fn recording_and_links(dir: &Path) -> String {
    let rec = dir.join("rec.jsonl");
    std::fs::copy(root().join("examples/first_encounter.jsonl"), &rec).unwrap();
    std::os::unix::fs::symlink("rec.jsonl", dir.join("soft.jsonl")).unwrap();
    std::fs::hard_link(&rec, dir.join("hard.jsonl")).unwrap();
    std::fs::read_to_string(&rec).unwrap()
}

/// `args` in `dir` must be refused, saying `says`, with `file` unchanged.
fn refused(dir: &Path, args: &[&str], says: &str, file: &str, before: &str) {
    let out = appraise_in(dir, args, None);
    assert_eq!(out.code, Some(2), "{args:?}: {}", out.stderr);
    assert!(out.stderr.contains(says), "{args:?}: {}", out.stderr);
    assert!(out.stderr.contains("is left as it was"), "{}", out.stderr);
    assert_eq!(std::fs::read_to_string(dir.join(file)).unwrap(), before, "{args:?}");
}

#[test]
fn run_refuses_a_trace_that_is_its_recording() {
    let dir = tempdir();
    let before = recording_and_links(dir.path());
    for trace in ["rec.jsonl", "./rec.jsonl", "soft.jsonl", "hard.jsonl"] {
        refused(
            dir.path(),
            &["run", "rec.jsonl", "--trace", trace],
            &format!("error: --trace `{trace}` is the frames this run reads"),
            "rec.jsonl",
            &before,
        );
    }
    // Many agents write the same outputs.
    refused(
        dir.path(),
        &["run", "--agents", "rec.jsonl", "--trace", "soft.jsonl"],
        "--trace `soft.jsonl` is the frames this run reads, `rec.jsonl` (the same file)",
        "rec.jsonl",
        &before,
    );
}

#[test]
fn run_refuses_a_trace_that_is_a_file_of_its_profile() {
    let profile = common::profile_copy();
    let motive = profile.path().join("motives/interact.motive");
    let before = std::fs::read_to_string(&motive).unwrap();
    let frames = root().join("examples/first_encounter.jsonl");
    refused(
        profile.path(),
        &["run", frames.to_str().unwrap(), "--trace", "motives/interact.motive"],
        "is a file of the profile",
        "motives/interact.motive",
        &before,
    );
}

#[test]
fn run_refuses_a_stdout_or_stdin_that_is_the_trace() {
    let dir = tempdir();
    let before = recording_and_links(dir.path());
    // `run - --trace rec.jsonl < rec.jsonl`
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(["run", "-", "--trace", "rec.jsonl"])
        .current_dir(dir.path())
        .stdin(std::fs::File::open(dir.path().join("rec.jsonl")).unwrap())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("is the frames this run reads on standard input"),
        "{stderr}"
    );
    // `run rec.jsonl >> rec.jsonl` would read its own actions.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(["run", "rec.jsonl"])
        .current_dir(dir.path())
        .stdout(
            std::fs::OpenOptions::new()
                .append(true)
                .open(dir.path().join("hard.jsonl"))
                .unwrap(),
        )
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("error: standard output is the frames this run reads"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(dir.path().join("rec.jsonl")).unwrap(), before);
}

#[test]
#[cfg(feature = "plot")]
fn plot_refuses_to_draw_over_its_trace() {
    let dir = tempdir();
    let frames = root().join("examples/first_encounter.jsonl");
    let out = appraise_in(
        dir.path(),
        &["run", frames.to_str().unwrap(), "--trace", "t.jsonl", "-q"],
        None,
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    std::os::unix::fs::symlink("t.jsonl", dir.path().join("t.svg")).unwrap();
    let before = std::fs::read_to_string(dir.path().join("t.jsonl")).unwrap();
    refused(
        dir.path(),
        &["plot", "t.jsonl", "--out", "t.svg"],
        "error: --out `t.svg` is the trace it plots, `t.jsonl` (the same file)",
        "t.jsonl",
        &before,
    );
}

#[test]
fn bless_refuses_a_golden_file_that_is_its_scenario_or_recording() {
    let dir = tempdir();
    let out = appraise_in(dir.path(), &["init", "p"], None);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let scenarios = dir.path().join("p/tests/scenarios");
    std::fs::remove_file(scenarios.join("first_encounter.golden")).unwrap();
    std::os::unix::fs::symlink("first_encounter.toml", scenarios.join("first_encounter.golden")).unwrap();
    let scenario = "p/tests/scenarios/first_encounter.toml";
    let before = std::fs::read_to_string(dir.path().join(scenario)).unwrap();
    refused(
        dir.path(),
        &["test", "--profile", "p", "--bless"],
        "error: --bless `p/tests/scenarios/first_encounter.golden` is a scenario",
        scenario,
        &before,
    );
    // A recording's golden file linked to the recording.
    std::fs::remove_file(scenarios.join("first_encounter.golden")).unwrap();
    let rec = dir.path().join("p/rec.jsonl");
    std::fs::copy(root().join("examples/first_encounter.jsonl"), &rec).unwrap();
    std::fs::write(
        scenarios.join("first_encounter.toml"),
        "recording = \"../../rec.jsonl\"\n",
    )
    .unwrap();
    std::os::unix::fs::symlink("../../rec.jsonl", scenarios.join("first_encounter.golden")).unwrap();
    let recorded = std::fs::read_to_string(&rec).unwrap();
    let out = appraise_in(dir.path(), &["test", "--profile", "p", "--bless"], None);
    assert_eq!(out.code, Some(1), "{}{}", out.stdout, out.stderr);
    assert!(
        out.stdout.contains("is the same file as the recording it replays"),
        "{}",
        out.stdout
    );
    assert_eq!(std::fs::read_to_string(&rec).unwrap(), recorded);
}

#[test]
#[cfg(feature = "fit")]
fn fit_refuses_to_write_over_the_profile_it_tunes() {
    let dir = tempdir();
    let out = appraise_in(dir.path(), &["init", "p"], None);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    std::fs::write(
        dir.path().join("tune.toml"),
        "scenarios = [\"p/tests/scenarios\"]\nevaluations = 2\n\n[[param]]\nname = \"Interact.pos_step\"\nmin = 0.001\nmax = 0.05\n",
    )
    .unwrap();
    std::os::unix::fs::symlink("p", dir.path().join("same")).unwrap();
    let motive = "p/motives/interact.motive";
    let before = std::fs::read_to_string(dir.path().join(motive)).unwrap();
    for (out, says) in [
        ("p", "error: --out `p` is the profile it tunes"),
        ("same", "error: --out `same` is the profile it tunes, `p`"),
        (
            "p/tests/tuned",
            "error: --out `p/tests/tuned` is inside `p/tests`, which is copied into it",
        ),
    ] {
        let got = appraise_in(
            dir.path(),
            &["fit", "tune.toml", "--profile", "p", "--out", out, "--force"],
            None,
        );
        assert_eq!(got.code, Some(2), "{out}: {}", got.stderr);
        assert!(got.stderr.contains(says), "{out}: {}", got.stderr);
        assert_eq!(std::fs::read_to_string(dir.path().join(motive)).unwrap(), before);
    }
    assert!(!dir.path().join("p/tests/tuned").exists());
}
