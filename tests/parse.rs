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
fn the_books_motive_examples_parse() {
    let language = include_str!("../docs/src/language.md");
    let blocks: Vec<&str> = language
        .split("```motive\n")
        .skip(1)
        .map(|b| b.split("```").next().unwrap())
        .collect();
    assert!(blocks.len() >= 3);
    for block in blocks {
        let out = parse("language.md", block);
        assert!(!out.contains("error["), "{out}");
    }
}

/// The grammar's `keyword` rule and `vocab::grammar_keywords` list the same
/// words: each is refused as a name in a condition, and the other words
/// the language gives a meaning (`zone`, `satisfied`, ...) are names.
#[test]
fn the_grammar_reserves_exactly_the_vocabulary_keywords() {
    let parses = |word: &str| {
        let text = format!("motive M {{\n    triggering {word}\n}}\n");
        let (file, errors, _) = syntax::parse(appraise::source::FileId(0), &text);
        file.is_some() && errors.is_empty()
    };
    for word in appraise::vocab::grammar_keywords() {
        assert!(
            !parses(word),
            "`{word}` parses as a name, but the vocabulary reserves it"
        );
        // A longer name that starts with the word is a name.
        assert!(parses(&format!("{word}_x")), "`{word}_x` does not parse as a name");
    }
    for word in appraise::vocab::ATOMS.iter().chain(["human_present", "t"].iter()) {
        assert!(parses(word), "`{word}` does not parse as a name");
    }
    // Every property key is a key of the grammar: a line of it is no unknown property.
    let grammar = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/appraise-core/grammar/motive.pest"
    ))
    .unwrap();
    let keyword_rule = grammar.split("keyword = _{").nth(1).unwrap().split('}').next().unwrap();
    let listed: Vec<&str> = keyword_rule.split('"').skip(1).step_by(2).collect();
    let mut vocab: Vec<&str> = appraise::vocab::grammar_keywords().collect();
    let mut listed_sorted = listed.clone();
    vocab.sort_unstable();
    listed_sorted.sort_unstable();
    assert_eq!(
        listed_sorted, vocab,
        "grammar/motive.pest `keyword` and vocab::grammar_keywords differ"
    );
}

/// A letter outside ASCII in a name is pointed at, letter itself, with
/// what a name may hold.
#[test]
fn a_non_ascii_letter_in_a_name_is_pointed_at() {
    for (text, at) in [
        ("motive Fröhlich {\n    type event\n}\n", " --> f.motive:1:10"),
        (
            "motive A {\n    type event\n    triggering human_präsent\n}\n",
            " --> f.motive:3:24",
        ),
    ] {
        let shown = parse("f.motive", text);
        assert!(shown.contains("cannot be part of a name"), "{shown}");
        assert!(shown.contains(at), "{shown}");
        assert!(shown.contains("ASCII letters, digits and `_`"), "{shown}");
    }
}
