//! What an author starts from: `init` (a profile that checks and tests
//! clean), `schema` (what a perception bridge must send, checked by an
//! independent JSON Schema validator against the example recordings),
//! shell completions and the man page (generated from the CLI definition).
//! The schema's validator is Python's `jsonschema`: without it here that
//! test is reported ignored, with the reason (under `CI`, where `.ci/run`
//! installs it, it fails: `common::harness`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

mod common;

use std::process::Command;

use common::harness::Trial;
use common::{appraise, arg, root, tempdir};
use serde_json::Value;

fn main() -> std::process::ExitCode {
    let always = || Ok(());
    common::harness::main(&[
        Trial {
            name: "init_writes_a_profile_that_checks_and_tests_clean",
            needs: always,
            run: init_writes_a_profile_that_checks_and_tests_clean,
        },
        Trial {
            name: "the_schema_names_every_channel_and_its_values",
            needs: always,
            run: the_schema_names_every_channel_and_its_values,
        },
        Trial {
            name: "the_example_recordings_validate_against_the_schema",
            needs: || {
                let have = Command::new("python3").args(["-c", "import jsonschema"]).status();
                have.is_ok_and(|s| s.success())
                    .then_some(())
                    .ok_or("no python3 jsonschema (`python3 -m pip install jsonschema`)".into())
            },
            run: the_example_recordings_validate_against_the_schema,
        },
        Trial {
            name: "completions_and_the_man_page_cover_every_command",
            needs: always,
            run: completions_and_the_man_page_cover_every_command,
        },
    ])
}

fn init_writes_a_profile_that_checks_and_tests_clean() {
    let dir = tempdir();
    let profile = dir.path().join("my_robot");
    let made = appraise(&["init", arg(&profile)]);
    assert_eq!(made.code, Some(0), "{}", made.stderr);
    assert!(made.stderr.contains("(16 files)"), "{}", made.stderr);
    let check = appraise(&["check", "--deny-warnings", "--profile", arg(&profile)]);
    assert_eq!(check.code, Some(0), "{}", check.stderr);
    let test = appraise(&["test", "--profile", arg(&profile)]);
    assert_eq!(test.code, Some(0), "{}{}", test.stdout, test.stderr);
    assert!(test.stdout.contains("1 passed, 0 failed"), "{}", test.stdout);
    // The copy is the default profile, byte for byte.
    for (rel, text) in appraise::profile::embedded::FILES {
        assert_eq!(std::fs::read_to_string(profile.join(rel)).unwrap(), *text, "{rel}");
    }
    // The mood's file is there, commented out; uncommented, it gives the
    // profile a mood that checks clean.
    let mood = profile.join("emotions/mood.toml");
    let text = std::fs::read_to_string(&mood).unwrap();
    let uncommented: String = text
        .lines()
        .map(|l| match l.strip_prefix("# ") {
            Some(rest) if rest.starts_with('[') || is_key(rest) => format!("{rest}\n"),
            _ => format!("{l}\n"),
        })
        .collect();
    std::fs::write(&mood, uncommented).unwrap();
    let check = appraise(&["check", "--deny-warnings", "--profile", arg(&profile)]);
    assert_eq!(check.code, Some(0), "{}", check.stderr);
    let loaded = appraise::profile::load(appraise::profile::ProfileSource::from_dir(&profile));
    let model = loaded.model.unwrap();
    let mood = model.mood().cloned().expect("a mood once uncommented");
    assert!((mood.baseline.0 - 0.539).abs() < 1e-12, "{mood:?}");
    // A second init overwrites nothing.
    std::fs::write(profile.join("motives/interact.motive"), "edited").unwrap();
    let again = appraise(&["init", arg(&profile)]);
    assert_eq!(again.code, Some(2));
    assert!(again.stderr.contains("is not empty"), "{}", again.stderr);
    assert_eq!(
        std::fs::read_to_string(profile.join("motives/interact.motive")).unwrap(),
        "edited"
    );
}

/// A line that sets a TOML key (`pull = "30s"`), not prose.
fn is_key(line: &str) -> bool {
    line.split_once(" = ")
        .is_some_and(|(k, _)| !k.is_empty() && k.bytes().all(|b| b.is_ascii_lowercase() || b == b'_'))
}

fn the_schema_names_every_channel_and_its_values() {
    let out = appraise(&["schema"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let schema: Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(schema["additionalProperties"], Value::Bool(false));
    let model = appraise::profile::load(appraise::profile::ProfileSource::embedded())
        .model
        .unwrap();
    let props = schema["properties"].as_object().unwrap();
    assert_eq!(props.len(), model.channels().len() + 1, "every channel and `t`");
    assert_eq!(
        props["looking"]["enum"],
        serde_json::json!(["forward", "away", "down", "back", null])
    );
    assert_eq!(props["distance"]["x-unit"], "m");
    assert_eq!(props["human_present"]["type"], serde_json::json!(["boolean", "null"]));
}

/// An independent validator (Python's `jsonschema`, which `.ci/run`
/// installs) accepts every frame of every example recording and refuses
/// the frames the decoder refuses.
fn the_example_recordings_validate_against_the_schema() {
    let dir = tempdir();
    let schema = dir.path().join("frame.schema.json");
    std::fs::write(&schema, appraise(&["schema"]).stdout).unwrap();
    let script = r#"
import json, sys, glob, jsonschema
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
n = 0
for path in sorted(glob.glob(sys.argv[2] + "/examples/*.jsonl")):
    for i, line in enumerate(open(path), 1):
        if line.strip():
            errors = list(v.iter_errors(json.loads(line)))
            assert not errors, f"{path}:{i}: {errors[0].message}"
            n += 1
bad = [{"looking": "sideways"}, {"distance": "far"}, {"distance": -1}, {"lookin": "forward"}, {"face": 1}]
refused = [b for b in bad if list(v.iter_errors(b))]
assert refused == bad, f"accepted: {[b for b in bad if b not in refused]}"
print(n)
"#;
    let out = Command::new("python3")
        .args(["-c", script, arg(&schema), arg(root())])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let frames: usize = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    assert!(frames > 500, "{frames} frames validated");
}

fn completions_and_the_man_page_cover_every_command() {
    let commands = [
        "check",
        "run",
        "test",
        "plot",
        "bench",
        "serve",
        "fmt",
        "lsp",
        "init",
        "schema",
        "completions",
        "man",
        "classify",
    ];
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let out = appraise(&["completions", shell]);
        assert_eq!(out.code, Some(0), "{shell}: {}", out.stderr);
        for c in commands {
            let named = [
                format!("\"{c}\""),
                format!("'{c}'"),
                format!(" {c} "),
                format!("({c})"),
                format!("{c}:"),
            ];
            assert!(
                named.iter().any(|n| out.stdout.contains(n.as_str())),
                "{shell} completions lack `{c}`"
            );
        }
        assert!(
            out.stdout.contains("realtime"),
            "{shell} completions lack run's options"
        );
    }
    assert_eq!(appraise(&["completions", "tcsh"]).code, Some(2));
    let man = appraise(&["man"]);
    assert_eq!(man.code, Some(0));
    assert!(
        man.stdout.starts_with(".ie") || man.stdout.contains(".TH appraise 1"),
        "{}",
        &man.stdout[..200]
    );
    for c in commands {
        assert!(
            man.stdout.contains(&format!(".SH \"APPRAISE {}\"", c.to_uppercase())),
            "no section for `{c}`"
        );
    }
    // The exit statuses: the whole page's, and each command's own.
    assert!(man.stdout.contains(".SH \"EXIT STATUS\""), "no EXIT STATUS section");
    assert!(
        man.stdout.matches("Exit status: 0").count() >= commands.len(),
        "a command's section lacks its exit statuses"
    );
    for option in ["\\-\\-realtime", "\\-\\-serve", "\\-\\-max\\-agents", "\\-\\-bless"] {
        assert!(man.stdout.contains(option), "the man page lacks {option}");
    }
}
