//! Each command says what it did, and each mistake in its arguments reads
//! as the mistake it is: a profile's warnings are mentioned by the
//! commands that run it, a text trace handed to `explain` is named, and a
//! negative rate, a negative seed or zero ticks get their own words.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use common::{appraise, appraise_in, tempdir};

#[test]
fn run_and_test_say_that_the_profile_has_warnings() {
    let dir = tempdir();
    assert_eq!(appraise_in(dir.path(), &["init", "p"], None).code, Some(0));
    let motive = dir.path().join("p/motives/interact.motive");
    let text = std::fs::read_to_string(&motive).unwrap();
    let warned = text.replace("pos_step       0.002", "pos_step       -0.002");
    assert_ne!(warned, text);
    std::fs::write(&motive, warned).unwrap();
    let frames = common::root().join("examples/nobody.jsonl");
    let said = "warning: the profile has 1 warning: `appraise check --profile p` shows it\n";
    for args in [
        &["run", frames.to_str().unwrap(), "--profile", "p", "-q"][..],
        &["test", "--profile", "p", "--no-golden"][..],
    ] {
        let out = appraise_in(dir.path(), args, None);
        assert_eq!(out.code, Some(0), "{args:?}: {}", out.stderr);
        assert!(out.stderr.contains(said), "{args:?}: {}", out.stderr);
    }
    // A clean profile says nothing of warnings.
    let out = appraise(&["run", "examples/nobody.jsonl", "-q"]);
    assert_eq!(out.stderr, "");
}

#[test]
fn explain_names_a_text_trace() {
    let dir = tempdir();
    let trace = dir.path().join("trace.txt");
    let made = appraise(&[
        "run",
        "examples/first_encounter.jsonl",
        "-q",
        "--trace",
        trace.to_str().unwrap(),
        "--trace-format",
        "text",
    ]);
    assert_eq!(made.code, Some(0), "{}", made.stderr);
    let out = appraise(&["explain", trace.to_str().unwrap(), "--at", "1"]);
    assert_eq!(out.code, Some(1));
    let said = format!(
        "error: {}: this is a `--trace-format text` trace, for reading; explain needs the JSON trace with `why` \
         (`appraise run FRAMES --trace FILE --why`), or the frames themselves\n",
        trace.display()
    );
    assert!(out.stderr.ends_with(&said), "{}", out.stderr);
}

#[test]
fn numbers_out_of_range_read_as_such() {
    for (args, said) in [
        (
            &["run", "examples/nobody.jsonl", "--rate", "-5"][..],
            "error: --rate must be a positive number of frames per second, not -5\n",
        ),
        (
            &["run", "examples/nobody.jsonl", "--seed", "-1"][..],
            "error: invalid value '-1' for '--seed <SEED>': a seed is a whole number from 0 to 18446744073709551615\n",
        ),
        (
            &["bench", "--ticks", "0"][..],
            "error: invalid value '0' for '--ticks <TICKS>': a whole number of at least 1\n",
        ),
    ] {
        let out = appraise(args);
        assert_eq!(out.code, Some(2), "{args:?}");
        assert!(out.stderr.contains(said), "{args:?}: {}", out.stderr);
        assert!(!out.stderr.contains("to pass '-"), "{args:?}: {}", out.stderr);
    }
}

/// A one-number change to a profile: `test` says where the run first
/// departs from the golden file and why, before the diff; `--stat` says
/// only that.
#[test]
fn a_golden_diff_starts_with_the_first_difference() {
    let dir = tempdir();
    assert_eq!(appraise_in(dir.path(), &["init", "p"], None).code, Some(0));
    let motive = dir.path().join("p/motives/interact.motive");
    let text = std::fs::read_to_string(&motive).unwrap();
    let changed = text.replace("pos_step       0.002", "pos_step       0.01");
    assert_ne!(changed, text);
    std::fs::write(&motive, changed).unwrap();
    let first = "  first difference at tick 40 (t=4.00): V +0.702 -> +0.710, Interact 0.702 -> 0.710; 103 of 146 lines differ\n";
    let out = appraise_in(dir.path(), &["test", "--profile", "p"], None);
    assert_eq!(out.code, Some(1));
    let (before, diff) = out
        .stdout
        .split_once("--- first_encounter.golden (committed)\n")
        .unwrap();
    assert!(before.ends_with(first), "{}", out.stdout);
    assert!(
        diff.starts_with("+++ first_encounter (this run)\n@@ -40,"),
        "{}",
        out.stdout
    );
    let out = appraise_in(dir.path(), &["test", "--profile", "p", "--stat"], None);
    assert_eq!(out.code, Some(1));
    assert!(out.stdout.contains(first), "{}", out.stdout);
    assert!(!out.stdout.contains("@@"), "{}", out.stdout);
}

/// `plot -` reads the trace from standard input, as `explain -` does; and
/// `explain` on a folder names it.
#[test]
fn plot_reads_stdin_and_explain_names_what_it_cannot_read() {
    let dir = tempdir();
    let trace = dir.path().join("t.jsonl");
    let made = appraise(&["run", "examples/nobody.jsonl", "-q", "--trace", trace.to_str().unwrap()]);
    assert_eq!(made.code, Some(0), "{}", made.stderr);
    #[cfg(feature = "plot")]
    {
        let out = dir.path().join("t.svg");
        let plotted = common::appraise_stdin(
            &["plot", "-", "--out", out.to_str().unwrap()],
            &std::fs::read(&trace).unwrap(),
        );
        assert_eq!(plotted.code, Some(0), "{}", plotted.stderr);
        assert!(std::fs::read_to_string(&out).unwrap().starts_with("<svg"));
    }
    let out = appraise(&["explain", "examples", "--at", "1"]);
    assert_eq!(out.code, Some(2));
    assert!(out.stderr.contains("error: cannot read `examples`: "), "{}", out.stderr);
}
