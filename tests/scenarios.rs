//! The paper's scenarios in `tests/scenarios/`: every expectation holds and
//! every outcome matches its committed golden file. Bad scenario files get
//! positioned diagnostics (one fixture per problem).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use appraise::diag::render;
use appraise::profile::{self, ProfileSource};
use appraise::scenario::{self, golden};
use appraise::source::SourceMap;

#[test]
fn every_scenario_meets_its_expectations_and_golden() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenarios");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let mut sources = SourceMap::default();
        let s = scenario::load(&path, &model, &mut sources)
            .unwrap_or_else(|d| panic!("{}", render::human(&d[0], &sources)));
        let outcome = scenario::run(&model, &s);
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
    assert_eq!(
        names,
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
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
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
