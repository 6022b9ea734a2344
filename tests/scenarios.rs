//! Scenarios: the paper's (`profiles/paper/tests/scenarios/`) hold on the
//! paper's profile, and the default profile meets the windows of every
//! example recording (`tests/scenarios/`) and of the held-out sessions
//! (`tests/heldout/`), each outcome matching its committed golden file.
//! Bad scenario files get positioned diagnostics (one fixture per problem).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use appraise::diag::render;
use appraise::profile::{self, ProfileSource};
use appraise::scenario::{self, golden};
use appraise::source::SourceMap;

/// The profile with the paper's published values.
fn paper() -> std::sync::Arc<appraise::model::Model> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper");
    profile::load(ProfileSource::from_dir(&dir)).model.unwrap()
}

/// Run every scenario of a folder: each meets its expectations and its
/// golden file. The names, sorted.
fn every_scenario_of(model: &std::sync::Arc<appraise::model::Model>, folder: &str) -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(folder);
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let mut sources = SourceMap::default();
        let s =
            scenario::load(&path, model, &mut sources).unwrap_or_else(|d| panic!("{}", render::human(&d[0], &sources)));
        let outcome = scenario::run(model, &s);
        assert!(outcome.failures.is_empty(), "{}: {:?}", s.name, outcome.failures);
        assert!(outcome.bad_lines.is_empty());
        let committed = std::fs::read_to_string(golden::path_for(&path)).unwrap();
        assert!(
            committed == outcome.golden,
            "{}:\n{}",
            s.name,
            golden::diff(&committed, &outcome.golden, &s.name)
                .iter()
                .map(|l| l.text.as_str())
                .collect::<Vec<_>>()
                .join("\n")
        );
        names.push(s.name);
    }
    names.sort();
    names
}

#[test]
fn the_papers_scenarios_hold_on_the_papers_profile() {
    assert_eq!(
        every_scenario_of(&paper(), "profiles/paper/tests/scenarios"),
        [
            "annoyed",
            "command",
            "first_encounter",
            "lost_engagement",
            "nobody",
            "recorded_first_encounter",
            "too_close",
            "two_partners"
        ]
    );
}

#[test]
fn the_default_profile_meets_every_window_of_every_example() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let names = every_scenario_of(&model, "tests/scenarios");
    let mut examples: Vec<String> =
        std::fs::read_dir(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"))
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                (p.extension().is_some_and(|x| x == "jsonl"))
                    .then(|| format!("recorded_{}", p.file_stem().unwrap().to_str().unwrap()))
            })
            .collect();
    examples.push("first_encounter".to_string());
    examples.sort();
    assert_eq!(names, examples, "one scenario of windows per example recording");
}

#[test]
fn the_default_profile_meets_the_held_out_windows() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let names = every_scenario_of(&model, "tests/heldout");
    assert_eq!(names.len(), 7, "{names:?}");
}

#[test]
fn bad_scenario_diagnostics() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    insta::glob!("fixtures/scenario/*.toml", |path| {
        let mut sources = SourceMap::default();
        let rel = path.strip_prefix(env!("CARGO_MANIFEST_DIR")).unwrap();
        let out = match scenario::load(rel, &model, &mut sources) {
            Ok(_) => "loaded".to_string(),
            Err(diags) => diags
                .iter()
                .map(|d| render::human(d, &sources))
                .collect::<Vec<_>>()
                .join("\n"),
        };
        insta::assert_snapshot!(out);
    });
}

#[test]
fn the_books_scenario_runs_and_holds() {
    // The book's scenario describes the paper's Interact (Table I).
    let model = paper();
    let chapter = include_str!("../docs/src/scenarios.md");
    let block = chapter
        .split("```toml\n")
        .find(|b| b.starts_with("description"))
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("book.toml");
    std::fs::write(&path, block).unwrap();
    let mut sources = SourceMap::default();
    let s =
        scenario::load(&path, &model, &mut sources).unwrap_or_else(|d| panic!("{}", render::human(&d[0], &sources)));
    let outcome = scenario::run(&model, &s);
    assert!(outcome.failures.is_empty(), "{:?}", outcome.failures);
}
