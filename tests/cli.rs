//! The command line, tested through the binary. Each test compares the
//! whole run (exit status, stdout, stderr) with a snapshot, temporary paths
//! replaced by labels; a few also look inside files the run wrote.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use common::{appraise, appraise_in, appraise_stdin, arg, edit, paper_copy, profile_copy, root, tempdir};
use insta::assert_snapshot;

#[test]
fn check_on_the_repository_is_clean() {
    assert_snapshot!(appraise(&["check"]).shown(&[]));
}

#[test]
fn check_uses_the_embedded_profile_elsewhere() {
    let dir = tempdir();
    assert_snapshot!(appraise_in(dir.path(), &["check"], None).shown(&[(dir.path(), "[TMP]")]));
}

#[test]
fn misspelt_looking_is_positioned_with_a_hint_and_a_fix() {
    let dir = paper_copy();
    let path = dir.path().join("motives/interact.motive");
    edit(&path, "looking == forward", "lokking == forward");
    let d = arg(dir.path());
    let human = appraise(&["check", "--profile", d]);
    let json = appraise(&["check", "--profile", d, "--format", "json"]);
    assert_snapshot!(format!(
        "{}\n{}",
        human.shown(&[(dir.path(), "[TMP]")]),
        json.shown(&[(dir.path(), "[TMP]")])
    ));
    // The path opens from the current directory, and the fix is structured.
    let v: serde_json::Value = serde_json::from_str(json.stdout.lines().next().unwrap()).unwrap();
    assert!(root().join(v["file"].as_str().unwrap()).is_file());
    assert_eq!(v["fixes"][0]["text"], "looking");
}

/// The acceptance case: one mistake in each of five files, all
/// reported by one `check`, in both forms, with paths that open from the
/// directory `check` runs in.
#[test]
fn five_broken_files_give_five_errors_at_once() {
    let dir = tempdir();
    let profile = dir.path().join("robot");
    std::fs::create_dir(&profile).unwrap();
    for folder in ["motives", "emotions", "behaviours"] {
        std::fs::create_dir(profile.join(folder)).unwrap();
        for e in std::fs::read_dir(root().join("profiles/paper").join(folder)).unwrap() {
            let p = e.unwrap().path();
            std::fs::copy(&p, profile.join(folder).join(p.file_name().unwrap())).unwrap();
        }
    }
    edit(
        &profile.join("motives/interact.motive"),
        "max         0.9",
        "max         1.5",
    );
    edit(
        &profile.join("motives/hierarchy.motive"),
        "Greeting Interact",
        "Greting Interact",
    );
    edit(&profile.join("emotions/space.toml"), "sad = 207.5", "sad = 407.5");
    edit(
        &profile.join("emotions/percepts.toml"),
        "type = \"bool\"",
        "type = \"boolean\"",
    );
    edit(
        &profile.join("behaviours/emotions.toml"),
        "gesture = \"open_arms\"",
        "gesture = \"open_armz\"",
    );
    let human = appraise_in(dir.path(), &["check", "--profile", "robot"], None);
    let json = appraise_in(dir.path(), &["check", "--profile", "robot", "--format", "json"], None);
    assert_eq!((human.code, json.code), (Some(1), Some(1)));
    assert_snapshot!(format!("{}\n{}", human.shown(&[]), json.shown(&[])));
    let files: std::collections::BTreeSet<String> = json
        .stdout
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["file"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    assert_eq!(files.len(), 5, "{files:?}");
    for f in &files {
        assert!(
            dir.path().join(f).is_file(),
            "{f} does not open from the current directory"
        );
    }
}

#[test]
fn warnings_pass_unless_denied() {
    let dir = paper_copy();
    edit(
        &dir.path().join("motives/interact.motive"),
        "pos_step    0.003",
        "pos_step    -0.003",
    );
    let d = arg(dir.path());
    let allowed = appraise(&["check", "--profile", d]);
    let denied = appraise(&["check", "--profile", d, "--deny-warnings"]);
    let paths = [(dir.path(), "[TMP]")];
    assert_snapshot!(format!("{}\n{}", allowed.shown(&paths), denied.shown(&paths)));
}

#[test]
fn usage_and_io_errors_exit_2() {
    let dir = tempdir();
    let runs = [
        appraise(&["check", "--profile", "/nonexistent/profile"]),
        appraise(&["check", "--format", "xml"]),
        appraise(&["frobnicate"]),
        // A directory that is not a profile: one I/O error per folder.
        appraise(&["check", "--profile", arg(dir.path())]),
        appraise(&["run", "examples/nobody.jsonl", "--rate", "0"]),
        appraise(&["bench", "--agents", "0"]),
        appraise(&["bench", "--threads", "0"]),
        appraise(&["classify", "2", "3"]),
        appraise(&["check", "--explain", "E9999"]),
        // A directory given as frames, for one agent and for many.
        appraise(&["run", arg(dir.path()), "-q"]),
        appraise(&["run", "--agents", arg(dir.path()), "-q"]),
    ];
    let shown: Vec<String> = runs.iter().map(|r| r.shown(&[(dir.path(), "[TMP]")])).collect();
    assert!(runs.iter().all(|r| r.code == Some(2)));
    assert_snapshot!(shown.join("\n"));
}

#[test]
fn classify_takes_negative_numbers() {
    let runs = [
        appraise(&["classify", "-0.4", "0.6", "--json"]),
        appraise(&["classify", "-0.4", "0.6"]),
        appraise(&["classify", "0.01", "0.02"]),
    ];
    let shown: Vec<String> = runs.iter().map(|r| r.shown(&[])).collect();
    assert_snapshot!(shown.join("\n"));
}

#[test]
fn explain_prints_a_page_per_code() {
    assert_snapshot!(appraise(&["check", "--explain", "e0100"]).shown(&[]));
}

#[test]
fn every_command_states_its_exit_statuses_and_cites_nothing_outside() {
    for command in ["check", "run", "test", "plot", "bench", "classify"] {
        let help = appraise(&[command, "--help"]);
        assert_eq!(help.code, Some(0));
        assert!(help.stdout.contains("Exit status: 0 "), "{command}: {}", help.stdout);
        assert!(!help.stdout.contains("SPEC"), "{command}: {}", help.stdout);
    }
}

#[test]
fn run_prints_bml_actions_and_a_summary() {
    let bml = appraise(&["run", "examples/first_encounter.jsonl"]);
    let robin = appraise(&["run", "examples/first_encounter.jsonl", "--dialect", "robin", "-q"]);
    assert_snapshot!(format!("{}\n{}", bml.shown(&[]), robin.shown(&[])));
}

#[test]
fn run_summary_as_json() {
    let out = appraise(&["run", "examples/engagement_lost.jsonl", "--summary", "json"]);
    let last = out.stderr.lines().last().unwrap();
    let v: serde_json::Value = serde_json::from_str(last).unwrap();
    assert_eq!(v["ticks"], 140);
    assert_eq!(v["bad_frames"], 0);
    assert_eq!(v["winners"][0]["motive"], serde_json::Value::Null);
    assert_snapshot!(last);
}

#[test]
fn run_trace_to_stdout_is_one_json_object_per_tick() {
    let out = appraise(&["run", "examples/nobody.jsonl", "--trace", "-", "-q"]);
    assert_eq!(out.stdout.lines().count(), 200);
    for line in out.stdout.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(v["emotion"].is_string());
    }
}

#[test]
fn bad_frames_are_reported_and_skipped_or_stop_under_strict() {
    let input = b"{\"t\":0}\nnot json\n{\"t\":0.2,\"looking\":\"sideways\"}\n{\"t\":0.3}\n";
    let lenient = appraise_stdin(&["run", "-", "--trace", "-", "--trace-format", "text"], input);
    let strict = appraise_stdin(&["run", "--strict", "--trace", "-", "--trace-format", "text"], input);
    assert_snapshot!(format!("{}\n{}", lenient.shown(&[]), strict.shown(&[])));
}

#[test]
fn a_byte_order_mark_is_skipped_and_untimed_frames_follow_timed_ones() {
    let input = "\u{feff}{\"t\":5.0,\"human_present\":true}\n{\"human_present\":true}\n{\"human_present\":true}\n";
    let out = appraise_stdin(
        &["run", "-", "--trace", "-", "--trace-format", "text", "--rate", "4"],
        input.as_bytes(),
    );
    assert_snapshot!(out.shown(&[]));
}

#[test]
fn editing_a_copied_profile_changes_the_trace_without_a_rebuild() {
    let dir = paper_copy();
    let d = arg(dir.path());
    let trace = || {
        appraise(&[
            "run",
            "examples/engagement_lost.jsonl",
            "--profile",
            d,
            "--trace",
            "-",
            "-q",
        ])
        .stdout
    };
    let before = trace();
    edit(
        &dir.path().join("motives/interact.motive"),
        "neg_step    -0.02",
        "neg_step    -0.05",
    );
    let after = trace();
    assert_ne!(before, after);
    assert_eq!(before.lines().count(), after.lines().count());
}

/// A copy of the paper's profile with its scenarios, their recordings
/// pointed at the repository.
fn profile_with_scenarios() -> tempfile::TempDir {
    let dir = paper_copy();
    let scen = dir.path().join("tests/scenarios");
    std::fs::create_dir_all(&scen).unwrap();
    for entry in std::fs::read_dir(root().join("profiles/paper/tests/scenarios")).unwrap() {
        let p = entry.unwrap().path();
        std::fs::copy(&p, scen.join(p.file_name().unwrap())).unwrap();
    }
    let rec = scen.join("recorded_first_encounter.toml");
    edit(
        &rec,
        "../../../../examples/",
        &format!("{}/examples/", root().display()),
    );
    dir
}

#[test]
fn scenario_goldens_catch_a_changed_step_and_bless_accepts_it() {
    let dir = profile_with_scenarios();
    let d = arg(dir.path());
    let clean = appraise(&["test", "--profile", d]);
    edit(
        &dir.path().join("motives/interact.motive"),
        "pos_step    0.003",
        "pos_step    0.004",
    );
    let changed = appraise(&["test", "--profile", d, "first_encounter"]);
    let blessed = appraise(&["test", "--profile", d, "--bless"]);
    let again = appraise(&["test", "--profile", d]);
    assert_eq!(
        (clean.code, changed.code, blessed.code, again.code),
        (Some(0), Some(1), Some(0), Some(0))
    );
    let paths = [(dir.path(), "[TMP]")];
    assert_snapshot!([clean, changed, blessed, again].map(|r| r.shown(&paths)).join("\n"));
}

#[test]
fn bless_leaves_the_golden_of_a_failing_scenario_untouched() {
    let dir = profile_with_scenarios();
    let d = arg(dir.path());
    let golden = dir.path().join("tests/scenarios/too_close.golden");
    let before = std::fs::read(&golden).unwrap();
    // The outcome changes, and an expectation of the scenario now fails.
    edit(
        &dir.path().join("motives/self_preservation.motive"),
        "pos_step    0.2",
        "pos_step    0.3",
    );
    edit(
        &dir.path().join("tests/scenarios/too_close.toml"),
        "winner = \"SelfPreservation\"",
        "winner = \"Interact\"",
    );
    let out = appraise(&["test", "--profile", d, "too_close", "--bless"]);
    assert_eq!(out.code, Some(1));
    assert_eq!(std::fs::read(&golden).unwrap(), before, "the golden file was rewritten");
    assert_snapshot!(out.shown(&[(dir.path(), "[TMP]")]));
}

#[test]
fn test_filters_by_name_and_writes_junit() {
    let dir = profile_with_scenarios();
    let d = arg(dir.path());
    edit(
        &dir.path().join("motives/interact.motive"),
        "pos_step    0.003",
        "pos_step    0.004",
    );
    let junit = dir.path().join("report.xml");
    let out = appraise(&[
        "test",
        "--profile",
        d,
        "first_encounter",
        "nobody",
        "--junit",
        arg(&junit),
    ]);
    assert_eq!(out.code, Some(1));
    let xml = std::fs::read_to_string(&junit).unwrap();
    let doc = roxmltree_lite(&xml);
    assert_eq!(
        doc,
        [
            "testsuite appraise tests=3 failures=2",
            "first_encounter FAIL",
            "nobody ok",
            "recorded_first_encounter FAIL"
        ]
    );
    let none = appraise(&["test", "--profile", d, "no_such_scenario"]);
    assert_eq!(none.code, Some(2));
    assert_snapshot!(none.shown(&[(dir.path(), "[TMP]")]));
}

/// The suite and each case of a JUnit document, read with quick-xml.
fn roxmltree_lite(xml: &str) -> Vec<String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out = Vec::new();
    let mut case: Option<(String, bool)> = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => {
                let attr = |k: &str| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == k.as_bytes())
                        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
                        .unwrap_or_default()
                };
                match e.name().as_ref() {
                    b"testsuite" => out.push(format!(
                        "testsuite {} tests={} failures={}",
                        attr("name"),
                        attr("tests"),
                        attr("failures")
                    )),
                    b"testcase" => {
                        if let Some((n, failed)) = case.take() {
                            out.push(format!("{n} {}", if failed { "FAIL" } else { "ok" }));
                        }
                        case = Some((attr("name"), false));
                    }
                    b"failure" => {
                        if let Some(c) = case.as_mut() {
                            c.1 = true;
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    if let Some((n, failed)) = case.take() {
        out.push(format!("{n} {}", if failed { "FAIL" } else { "ok" }));
    }
    out
}

#[test]
fn a_bad_scenario_gets_positioned_diagnostics() {
    let dir = tempdir();
    let file = dir.path().join("bad.toml");
    std::fs::write(
        &file,
        "[[segment]]\nduration = 1\nset = { lookng = \"forward\", distance = \"far\" }\n[[expect]]\nat = 0.5\nwinner = \"Interactt\"\n",
    )
    .unwrap();
    assert_snapshot!(appraise(&["test", arg(&file)]).shown(&[(dir.path(), "[TMP]")]));
}

#[test]
fn a_text_trace_for_people() {
    let out = appraise(&[
        "run",
        "examples/too_close.jsonl",
        "--trace",
        "-",
        "--trace-format",
        "text",
        "-q",
    ]);
    assert_snapshot!(out.shown(&[]));
}

/// `--max-gap` is bounded as its documentation says: (0, 3600] seconds.
#[test]
fn max_gap_is_bounded_as_documented() {
    for gap in ["1e9", "3600.5", "0", "-1", "NaN", "inf"] {
        let flag = format!("--max-gap={gap}");
        let r = appraise(&["run", "examples/nobody.jsonl", &flag, "-q"]);
        assert_eq!(r.code, Some(2), "--max-gap {gap}");
        assert!(
            r.stderr.contains("--max-gap must be a number of seconds in (0, 3600]"),
            "--max-gap {gap}: {}",
            r.stderr
        );
    }
    assert_eq!(
        appraise(&["run", "examples/nobody.jsonl", "--max-gap", "3600", "-q"]).code,
        Some(0)
    );
}

/// Mistyped commands and flags get clap's suggestion.
#[test]
fn mistyped_commands_and_flags_get_a_suggestion() {
    let r = appraise(&["chek"]);
    assert_eq!(r.code, Some(2));
    assert!(
        r.stderr.contains("tip:") && r.stderr.contains("'check'"),
        "{}",
        r.stderr
    );
    let r = appraise(&["run", "--dialog", "bml"]);
    assert_eq!(r.code, Some(2));
    assert!(
        r.stderr.contains("a similar argument exists: '--dialect'"),
        "{}",
        r.stderr
    );
}

/// `--color always` styles the diagnostics (and stripped of the styles
/// they are the plain text); `auto` into a pipe and `never` do not.
#[test]
fn colour_is_asked_for_or_left_out() {
    let dir = profile_copy();
    edit(
        &dir.path().join("motives/interact.motive"),
        "looking == forward",
        "lookng == forward",
    );
    let check = |color: &str| appraise(&["check", "--profile", arg(dir.path()), "--color", color]);
    let (always, auto, never) = (check("always"), check("auto"), check("never"));
    assert!(
        always.stderr.contains("\u{1b}[1m\u{1b}[31merror[E0100]"),
        "{}",
        always.stderr
    );
    assert!(
        !auto.stderr.contains('\u{1b}') && !never.stderr.contains('\u{1b}'),
        "{}",
        auto.stderr
    );
    let mut stripped = always.stderr.clone();
    while let Some(at) = stripped.find('\u{1b}') {
        let end = stripped[at..].find('m').map_or(stripped.len(), |m| at + m + 1);
        stripped.replace_range(at..end, "");
    }
    assert_eq!(stripped, never.stderr);
    assert_eq!(always.code, Some(1));
}

/// A profile file that cannot be read (a dangling symbolic link, a FIFO)
/// is named, with exit 2, not left out unseen; a FIFO does not hang it.
#[cfg(unix)]
#[test]
fn unreadable_profile_files_are_named() {
    let dir = profile_copy();
    let motives = dir.path().join("motives");
    std::os::unix::fs::symlink(motives.join("gone.motive.orig"), motives.join("dangling.motive")).unwrap();
    let fifo = motives.join("pipe.motive");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let r = appraise(&["check", "--profile", arg(dir.path())]);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(r.stderr.contains("dangling.motive"), "{}", r.stderr);
    assert!(r.stderr.contains("pipe.motive`: not a regular file"), "{}", r.stderr);
    assert!(r.stderr.contains("error[E0001]"), "{}", r.stderr);
}

/// A profile's files are read only from inside its folder (or their own
/// folder, which may be a link to a shared one): a link that leads out
/// (to `/proc/self/environ`, a device, a file elsewhere) is E0001 for
/// `check` and `run` alike, and what it points at is never quoted
/// (before, the environment's secrets were the source line of an E0002).
/// A link that stays inside the folder is read as before, and so is a
/// folder that is a link.
#[cfg(unix)]
#[test]
fn profile_links_out_of_its_folder_are_refused_unread() {
    let secret = "FAKE-SECRET-abcdef0123456789";
    let dir = profile_copy();
    let motives = dir.path().join("motives");
    // Inside: the real file moved to another folder of the profile.
    std::fs::create_dir(dir.path().join("kept")).unwrap();
    std::fs::rename(motives.join("greeting.motive"), dir.path().join("kept/greeting.motive")).unwrap();
    std::os::unix::fs::symlink("../kept/greeting.motive", motives.join("greeting.motive")).unwrap();
    let inside = appraise(&["check", "--profile", arg(dir.path())]);
    assert_eq!(inside.code, Some(0), "{}", inside.stderr);
    // A folder that is a link to a shared one, elsewhere.
    let shared = tempdir();
    std::fs::rename(dir.path().join("emotions"), shared.path().join("emotions")).unwrap();
    std::os::unix::fs::symlink(shared.path().join("emotions"), dir.path().join("emotions")).unwrap();
    let linked = appraise(&["check", "--profile", arg(dir.path())]);
    assert_eq!(linked.code, Some(0), "{}", linked.stderr);
    let elsewhere = tempdir();
    std::fs::write(elsewhere.path().join("x.motive"), format!("{secret}\n")).unwrap();
    std::os::unix::fs::symlink(elsewhere.path().join("x.motive"), motives.join("x.motive")).unwrap();
    std::os::unix::fs::symlink("/proc/self/environ", motives.join("env.motive")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", motives.join("zero.motive")).unwrap();
    for command in [
        &["check", "--profile"][..],
        &["run", "examples/first_encounter.jsonl", "--profile"],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_appraise"))
            .args(command)
            .arg(dir.path())
            .current_dir(root())
            .env("APPRAISE_TOKEN", secret)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command:?}: {stderr}");
        for name in ["x.motive", "env.motive", "zero.motive"] {
            assert!(
                stderr.contains(&format!("{name}`: it leads out of the profile's folder")),
                "{command:?} {name}: {stderr}"
            );
        }
        assert_eq!(stderr.matches("error[E0001]").count(), 3, "{stderr}");
        assert!(!stderr.contains(secret), "{command:?} quoted the secret: {stderr}");
        assert!(!String::from_utf8_lossy(&out.stdout).contains(secret));
    }
}

/// `test` on a file that is no scenario says so once, with a hint, instead
/// of a TOML error per line.
#[test]
fn test_on_a_file_of_the_wrong_kind_says_so_once() {
    let readme = appraise(&["test", "README.md"]);
    assert_eq!(readme.code, Some(2));
    assert!(
        readme.stderr.contains("`README.md` is not a scenario"),
        "{}",
        readme.stderr
    );
    assert!(readme.stderr.lines().count() <= 4, "{}", readme.stderr);
    let frames = appraise(&["test", "examples/too_close.jsonl"]);
    assert_eq!(frames.code, Some(2));
    assert!(
        frames.stderr.contains("appraise run examples/too_close.jsonl"),
        "{}",
        frames.stderr
    );
}

/// A run in which not one line was a valid frame ends with a hint.
#[test]
fn a_run_without_one_valid_frame_gives_a_hint() {
    // Pretty-printed JSON: no line of it is a frame.
    let r = appraise_stdin(&["run", "-"], b"{\n  \"t\": 0.0\n}\n");
    assert!(
        r.stderr.contains("hint: not one line was a valid frame"),
        "{}",
        r.stderr
    );
    let fine = appraise_stdin(&["run", "-"], b"{\"t\": 0.0}\n[1]\n");
    assert!(!fine.stderr.contains("hint:"), "{}", fine.stderr);
}

/// `explain` and `plot` refuse a trace of many agents unless one is named,
/// and with `--agent` read that one's ticks alone.
#[test]
fn many_agent_traces_need_an_agent_named() {
    let dir = tempdir();
    let frames = dir.path().join("two.jsonl");
    let trace = dir.path().join("two.trace");
    let lines: String = (0..60)
        .flat_map(|i| {
            let t = f64::from(i) / 10.0;
            [
                format!("{{\"agent\": \"a\", \"t\": {t}, \"human_present\": true, \"distance\": 0.3}}\n"),
                format!("{{\"agent\": \"b\", \"t\": {t}}}\n"),
            ]
        })
        .collect();
    std::fs::write(&frames, lines).unwrap();
    let run = appraise(&["run", "--agents", arg(&frames), "--trace", arg(&trace), "--why", "-q"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let mixed = appraise(&["explain", arg(&trace), "--at", "5"]);
    assert_eq!(mixed.code, Some(1));
    assert!(
        mixed.stderr.contains("more than one agent") && mixed.stderr.contains("--agent"),
        "{}",
        mixed.stderr
    );
    let b = appraise(&["explain", arg(&trace), "--at", "5", "--agent", "b"]);
    assert_eq!(b.code, Some(0), "{}", b.stderr);
    assert!(b.stdout.contains("SelfEntertainment wins"), "{}", b.stdout);
    let svg = dir.path().join("a.svg");
    let plot_mixed = appraise(&["plot", arg(&trace), "--out", arg(&svg)]);
    assert_eq!(plot_mixed.code, Some(1), "{}", plot_mixed.stderr);
    let plot_a = appraise(&["plot", arg(&trace), "--out", arg(&svg), "--agent", "a"]);
    assert_eq!(plot_a.code, Some(0), "{}", plot_a.stderr);
    assert!(plot_a.stderr.contains("(60 ticks)"), "{}", plot_a.stderr);
}

/// `check DIR` is `check --profile DIR`, and `--json` is `--format json`.
#[test]
fn check_takes_a_directory_and_json_as_the_others_spell_it() {
    let dir = profile_copy();
    edit(
        &dir.path().join("motives/interact.motive"),
        "looking == forward",
        "lookng == forward",
    );
    let positional = appraise(&["check", arg(dir.path()), "--json"]);
    let flagged = appraise(&["check", "--profile", arg(dir.path()), "--format", "json"]);
    assert_eq!(positional.code, Some(1));
    assert_eq!(positional.stdout, flagged.stdout);
    assert!(
        positional.stdout.contains("\"code\":\"E0100\""),
        "{}",
        positional.stdout
    );
    assert_eq!(
        appraise(&["check", arg(dir.path()), "--profile", arg(dir.path())]).code,
        Some(2)
    );
}

/// The origin has no angle, and inside the neutral radius no blend.
#[test]
fn classify_at_the_origin_has_no_angle_and_no_blend() {
    let r = appraise(&["classify", "0", "0"]);
    assert_eq!(r.code, Some(0));
    assert!(r.stdout.contains("angle    none (the origin)"), "{}", r.stdout);
    assert!(
        r.stdout.contains("blend    none (within the neutral radius)"),
        "{}",
        r.stdout
    );
}
