//! The lively profile (`profiles/lively/`): it meets every annotation, the
//! held-out ones too, where the paper profile meets few; and its fit file
//! makes it again, byte for byte, with the committed report.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use common::root;

/// The binary in the repository root: (status, stdout, stderr).
fn appraise(args: &[&str]) -> (i32, String, String) {
    common::appraise(args).parts()
}

const HELD_OUT: [&str; 4] = [
    "profiles/lively/tests/scenarios/greeted_back.toml",
    "profiles/lively/tests/scenarios/ignored.toml",
    "profiles/lively/tests/scenarios/crowded.toml",
    "profiles/lively/tests/scenarios/stop_command.toml",
];

#[test]
fn the_lively_profile_meets_its_annotations_and_the_paper_profile_does_not() {
    let (code, out, err) = appraise(&["test", "--profile", "profiles/lively"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.ends_with("12 passed, 0 failed; 18 of 18 expectations met\n"),
        "{out}"
    );
    let held: Vec<&str> = HELD_OUT.to_vec();
    let (code, out, _) = appraise(&[&["test", "--profile", "profiles/lively"][..], &held].concat());
    assert_eq!(code, 0);
    assert!(out.ends_with("4 passed, 0 failed; 6 of 6 expectations met\n"), "{out}");
    // The paper's values on the same annotations (the figures the README gives).
    let (code, out, _) = appraise(&[
        "test",
        "--profile",
        "profiles/paper",
        "--no-golden",
        "profiles/lively/tests/scenarios",
    ]);
    assert_eq!(code, 1);
    assert!(
        out.ends_with("1 passed, 11 failed; 2 of 18 expectations met\n"),
        "{out}"
    );
    let (_, out, _) = appraise(&[&["test", "--profile", "profiles/paper", "--no-golden"][..], &held].concat());
    assert!(out.ends_with("0 passed, 4 failed; 0 of 6 expectations met\n"), "{out}");
    // Every held-out scenario is held out by the fit file.
    let fit = std::fs::read_to_string(root().join("profiles/lively/fit.toml")).unwrap();
    let holdout = fit.split("holdout = [").nth(1).unwrap().split(']').next().unwrap();
    for h in HELD_OUT {
        let name = h.trim_start_matches("profiles/lively/");
        assert!(holdout.contains(name), "{name} is not held out in fit.toml");
    }
}

#[test]
fn the_fit_file_makes_the_lively_profile_again() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lively");
    let (code, report, err) = appraise(&[
        "fit",
        "profiles/lively/fit.toml",
        "--profile",
        "profiles/lively",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let committed = std::fs::read_to_string(root().join("profiles/lively/fit-report.txt")).unwrap();
    assert_eq!(report, committed);
    let mut compared = 0;
    for folder in ["motives", "emotions", "behaviours"] {
        for entry in std::fs::read_dir(root().join("profiles/lively").join(folder)).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap();
            let made = std::fs::read_to_string(out.join(folder).join(name)).unwrap();
            assert_eq!(made, std::fs::read_to_string(&path).unwrap(), "{}", path.display());
            compared += 1;
        }
    }
    assert!(compared >= 12, "{compared}");
}
