//! `appraise fit`: from a profile with Interact's steps moved far off, the
//! fit brings every expectation of the shipped scenarios back within the
//! bounds given, the same for a seed on one thread or two; the tuned copy
//! differs only in the tuned literals; bad fit files get positioned
//! diagnostics.

#![cfg(feature = "fit")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use std::path::{Path, PathBuf};

use appraise::fit::params;
use appraise::profile::ProfileSource;

mod common;

use common::root;

/// The binary in the repository root: (status, stdout, stderr).
fn appraise(args: &[&str]) -> (i32, String, String) {
    common::appraise(args).parts()
}

/// A copy of the paper's profile with Interact's steps far off (Table I's
/// are the answer), and a fit file for them on the paper's scenarios.
fn off_profile(dir: &Path) -> (PathBuf, PathBuf) {
    let copy = common::paper_copy();
    let profile = dir.join("off");
    std::fs::rename(copy.path(), &profile).unwrap();
    let motive = profile.join("motives/interact.motive");
    let text = std::fs::read_to_string(&motive).unwrap();
    let off = text
        .replace("pos_step    0.003", "pos_step    0.3")
        .replace("neg_step    -0.02", "neg_step    -0.4");
    assert_ne!(off, text);
    std::fs::write(&motive, off).unwrap();
    let fit = dir.join("tune.toml");
    std::fs::write(
        &fit,
        format!(
            "scenarios = [\"{}\"]\nseed = 4\nevaluations = 600\n\n[[param]]\nname = \"Interact.pos_step\"\nmin = 0.0005\nmax = 0.5\n\n[[param]]\nname = \"Interact.neg_step\"\nmin = -0.5\nmax = -0.001\n",
            root().join("profiles/paper/tests/scenarios").display()
        ),
    )
    .unwrap();
    (profile, fit)
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

#[test]
fn fit_brings_every_expectation_back_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let (profile, fit) = off_profile(dir.path());
    let run = |threads: &str, out: &str| {
        let out = dir.path().join(out);
        let (code, stdout, err) = appraise(&[
            "fit",
            fit.to_str().unwrap(),
            "--profile",
            profile.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--json",
        ]);
        assert_eq!(code, 0, "{err}\n{stdout}");
        (json(&stdout), out)
    };
    let (report, out) = run("2", "tuned");
    // Far off, many expectations failed; now none does.
    let fitted = &report["fitted"];
    assert!(
        fitted["passed_before"].as_u64().unwrap() + 5 <= fitted["total"].as_u64().unwrap(),
        "{fitted}"
    );
    assert_eq!(fitted["passed_after"], fitted["total"]);
    assert!(report["evaluations"].as_u64().unwrap() >= 600, "{report}");
    let params = report["params"].as_array().unwrap();
    assert_eq!(params.len(), 2);
    for p in params {
        let (min, max, after) = (
            p["min"].as_f64().unwrap(),
            p["max"].as_f64().unwrap(),
            p["after"].as_f64().unwrap(),
        );
        assert!(min <= after && after <= max, "{p}");
        assert_eq!(p["file"], "motives/interact.motive");
    }
    assert_eq!(params[0]["before"], 0.3);
    assert_eq!(params[0]["line"], 10);
    // The tuned copy: the same text but for the two literals, and clean.
    let before = std::fs::read_to_string(profile.join("motives/interact.motive")).unwrap();
    let after = std::fs::read_to_string(out.join("motives/interact.motive")).unwrap();
    let changed: Vec<(&str, &str)> = before.lines().zip(after.lines()).filter(|(a, b)| a != b).collect();
    assert_eq!(changed.len(), 2, "{changed:?}");
    assert_eq!(
        changed[0].1,
        format!(
            "    pos_step    {}",
            params::literal(params[0]["after"].as_f64().unwrap(), false)
        )
    );
    for f in [
        "emotions/appraisal.toml",
        "behaviours/character.toml",
        "motives/greeting.motive",
    ] {
        assert_eq!(
            std::fs::read_to_string(profile.join(f)).unwrap(),
            std::fs::read_to_string(out.join(f)).unwrap(),
            "{f}"
        );
    }
    let (code, _, err) = appraise(&["check", "--profile", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    // The tuned profile meets the expectations when run by `test` (the
    // goldens are the paper profile's, so only expectations are asked).
    let scenarios = root().join("profiles/paper/tests/scenarios");
    let (code, stdout, err) = appraise(&[
        "test",
        "--profile",
        out.to_str().unwrap(),
        "--no-golden",
        scenarios.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{err}");
    let tally = stdout.lines().last().and_then(|l| l.split("; ").nth(1)).unwrap_or("");
    let counts: Vec<&str> = tally.split(' ').collect();
    assert!(
        counts.len() > 3 && counts[0] == counts[2] && counts[3] == "expectations",
        "every expectation met: {stdout}"
    );
    // Same seed, one thread: the same report and the same files.
    let (again, out1) = run("1", "tuned1");
    assert_eq!(report, again);
    assert_eq!(
        after,
        std::fs::read_to_string(out1.join("motives/interact.motive")).unwrap()
    );
}

/// The mood's numbers are tunable, its durations in the unit written.
#[test]
fn the_moods_numbers_and_durations_are_tunable() {
    let source = ProfileSource::from_dir(&common::root().join("profiles/lively"));
    let all = params::catalogue(&source);
    let find = |name: &str| {
        all.iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    assert_eq!(find("mood.pull").value, 30.0);
    assert_eq!(find("mood.half_life").value, 2.0);
    assert_eq!(find("mood.decay_bias").value, 0.6);
    assert_eq!(find("personality.extraversion").value, 0.7);
    let edited = params::apply(
        &source,
        &[find("mood.pull").clone(), find("mood.half_life").clone()],
        &[45.5, 3.0],
    );
    let (_, text) = edited.files.iter().find(|(p, _)| p == "emotions/mood.toml").unwrap();
    assert!(
        text.contains("pull = \"45.5s\"") && text.contains("half_life = \"3.0min\""),
        "{text}"
    );
    let model = appraise::profile::load(edited).model.expect("the edited profile loads");
    let mood = model.mood().unwrap();
    assert_eq!((mood.pull, mood.half_life), (45.5, 180.0));
}

#[test]
fn the_catalogue_names_every_written_number_and_apply_edits_only_those() {
    let source = common::paper();
    let all = params::catalogue(&source);
    let names: Vec<&str> = all.iter().map(|p| p.name.as_str()).collect();
    for want in [
        "Interact.pos_step",
        "Interact.neg_step",
        "Interact.max",
        "arousal.step",
        "arousal.weight",
        "valence.weight",
        "arousal.zones.intimate.zone_weight",
        "arousal.zones.public.stimulus_weight",
        "channels.hand_gesture.intensity.wave_one_hand",
        "space.neutral_radius",
    ] {
        assert!(names.contains(&want), "no {want} in {names:?}");
    }
    let step = all.iter().find(|p| p.name == "arousal.step").unwrap();
    assert_eq!(step.value, 0.25);
    let wave = all
        .iter()
        .find(|p| p.name == "channels.hand_gesture.intensity.wave_one_hand")
        .unwrap();
    let edited = params::apply(&source, &[step.clone(), wave.clone()], &[0.123_456, 0.9]);
    let mut differing = 0;
    for ((path, a), (_, b)) in source.files.iter().zip(&edited.files) {
        if a != b {
            differing += 1;
            let lines: Vec<(&str, &str)> = a.lines().zip(b.lines()).filter(|(x, y)| x != y).collect();
            assert_eq!(lines.len(), 1, "{path}: {lines:?}");
            assert!(
                lines[0] == ("step = 0.25", "step = 0.123")
                    || lines[0] == ("wave_one_hand = 0.5", "wave_one_hand = 0.9"),
                "{lines:?}"
            );
        }
    }
    assert_eq!(differing, if step.file == wave.file { 1 } else { 2 });
    let loaded = appraise::profile::load(edited);
    let model = loaded.model.expect("the edited profile loads");
    assert_eq!(model.arousal().decay, appraise::model::Decay::PerTick(0.123));
    // Literals: three significant digits, a float stays a float.
    assert_eq!(params::literal(0.0031249, false), "0.00312");
    assert_eq!(params::literal(1.0, false), "1.0");
    assert_eq!(params::literal(-0.4, false), "-0.4");
    assert_eq!(params::literal(123.456, false), "123.0");
    assert_eq!(params::literal(2.6, true), "3");
}

#[test]
fn a_bad_fit_file_gets_positioned_diagnostics() {
    let dir = tempfile::tempdir().unwrap();
    let fit = dir.path().join("bad.toml");
    std::fs::write(
        &fit,
        format!(
            "scenarios = [\"{s}\", \"{s}/annoyed.toml\", \"nowhere\", \"nowhere.toml\"]\nholdout = [\"{s}/annoyed.toml\"]\n\n[[param]]\nname = \"Interact.pos_stp\"\nmin = 0.0\nmax = 1.0\n\n[[param]]\nname = \"arousal.step\"\nmin = 0.5\nmax = 0.1\n\n[[param]]\nname = \"behaviour.0.candidates.0.amount\"\nmin = 0.0\nmax = 1.0\n",
            s = root().join("profiles/paper/tests/scenarios").display()
        ),
    )
    .unwrap();
    let (code, _, err) = appraise(&["fit", fit.to_str().unwrap(), "--profile", "profiles/paper"]);
    assert_eq!(code, 1, "{err}");
    let f = fit.display().to_string();
    for want in [
        "error[E0100]: no number `Interact.pos_stp` is written in the profile".to_string(),
        format!("{f}:5:8"),
        "`Interact.pos_step`".to_string(),
        "error[E0402]: `min` must be below `max` (0.5 >= 0.1)".to_string(),
        format!("{f}:11:7"),
        "error[E0402]: cannot read `nowhere`: not a `.toml` file or a folder".to_string(),
        "error[E0402]: cannot read `nowhere.toml`: no such file".to_string(),
        // Named in both lists; held out of a folder fitted on is fine.
        "annoyed.toml` is both fitted on and held out".to_string(),
        "error[E0402]: `behaviour.0.candidates.0.amount` is written in more than one place".to_string(),
        "name one: `behaviours/emotions.toml:behaviour.0.candidates.0.amount`, `behaviours/motives.toml:behaviour.0.candidates.0.amount`".to_string(),
    ] {
        assert!(err.contains(&want), "missing {want:?} in:\n{err}");
    }
    let (code, _, err) = appraise(&["check", "--explain", "E0402"]);
    assert_eq!(code, 0, "{err}");
    // A fit file that cannot be read is an I/O error.
    let (code, _, err) = appraise(&["fit", "no-such-fit.toml"]);
    assert_eq!(code, 2, "{err}");
}

/// The lively profile and the recordings its scenarios replay
/// (`../../../../examples/…`), laid out under `dir` as in the repository.
fn lively_layout(dir: &Path) {
    let copy = |from: &Path, to: &Path| {
        let status = std::process::Command::new("cp")
            .arg("-r")
            .arg(from)
            .arg(to)
            .status()
            .unwrap();
        assert!(status.success());
    };
    std::fs::create_dir_all(dir.join("profiles")).unwrap();
    copy(&root().join("profiles/lively"), &dir.join("profiles/lively"));
    copy(&root().join("examples"), &dir.join("examples"));
}

/// `fit --out DIR` at another depth than the profile (outside the
/// repository, as the README's example): the copied scenarios find their
/// recordings, so `appraise test --profile DIR` passes at once. A fit
/// that starts from the written values with a budget of one writes the
/// profile again, so even the goldens match.
#[test]
fn a_tuned_copy_tests_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let repo = dir.path().join("repo");
    lively_layout(&repo);
    std::fs::write(
        repo.join("once.toml"),
        "scenarios = [\"profiles/lively/tests/scenarios\"]\nevaluations = 1\n\n[[param]]\nname = \"Interact.pos_step\"\nmin = 0.0001\nmax = 0.05\n",
    )
    .unwrap();
    let out = dir.path().join("elsewhere/tuned");
    let fit = common::appraise_in(
        &repo,
        &[
            "fit",
            "once.toml",
            "--profile",
            "profiles/lively",
            "--out",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(fit.code, Some(0), "{}", fit.stderr);
    assert!(
        fit.stderr
            .contains("12 scenarios' `recording` rewritten to name the same files from there"),
        "{}",
        fit.stderr
    );
    let scenario = std::fs::read_to_string(out.join("tests/scenarios/command.toml")).unwrap();
    assert!(
        scenario.contains("recording = \"../../../../repo/examples/command.jsonl\""),
        "{scenario}"
    );
    let test = common::appraise_in(dir.path(), &["test", "--profile", out.to_str().unwrap()], None);
    assert_eq!(test.code, Some(0), "{}{}", test.stdout, test.stderr);
    assert!(test.stdout.contains("12 passed, 0 failed"), "{}", test.stdout);
}
