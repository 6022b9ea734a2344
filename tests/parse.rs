//! The motive grammar: one fixture per construct, snapshotted as the parsed
//! tree (or the rendered syntax error).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use appraise::diag::render;
use appraise::source::{SourceFile, SourceMap};
use appraise::syntax;

fn parse(name: &str, text: &str) -> String {
    let mut sources = SourceMap::default();
    let id = sources.add(SourceFile::new(name, text));
    let (file, errors, _) = syntax::parse(id, text);
    let mut out: String = errors.iter().map(|d| render::human(d, &sources)).collect();
    match (file, errors.is_empty()) {
        (Some(file), true) => out.push_str(&syntax::show_file(&file)),
        (Some(file), false) => {
            out.push_str("--- what was recovered\n");
            out.push_str(&syntax::show_file(&file));
        }
        (None, _) => {}
    }
    out
}

#[test]
fn parse_fixtures() {
    insta::glob!("fixtures/parse/*.motive", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        let name = format!("{}", path.file_name().unwrap().to_string_lossy());
        insta::assert_snapshot!(parse(&name, &text));
    });
}

#[test]
fn shipped_motives_parse() {
    for (path, text) in appraise::profile::ProfileSource::embedded().files {
        if path.ends_with(".motive") {
            let out = parse(&path, &text);
            assert!(!out.contains("error["), "{path}: {out}");
        }
    }
}

#[test]
fn deep_nesting_is_refused_not_overflowed() {
    let deep = format!("motive M {{ triggering {}face{} }}", "(".repeat(5000), ")".repeat(5000));
    assert!(parse("deep.motive", &deep).contains("E0900"));
    let nots = format!(
        "motive M {{ triggering {} face satisfying face }}",
        "not ".repeat(100_000)
    );
    assert!(parse("nots.motive", &nots).starts_with("motive M"));
}

#[test]
fn readme_motive_examples_parse() {
    let readme = include_str!("../README.md");
    let blocks: Vec<&str> = readme
        .split("```motive\n")
        .skip(1)
        .map(|b| b.split("```").next().unwrap())
        .collect();
    assert!(blocks.len() >= 3);
    for block in blocks {
        let out = parse("README.md", block);
        assert!(!out.contains("error["), "{out}");
    }
}
