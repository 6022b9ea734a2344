//! `appraise fmt`: the shipped files are formatted; any re-spacing of them
//! formats back to the same text (so the layout is canonical), formatting
//! twice changes nothing, and a formatted profile runs byte for byte like
//! the original.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

mod common;

use appraise::profile::{self, ProfileSource, embedded};
use appraise::replay::Session;
use appraise::syntax::format::format;
use common::{appraise, appraise_in, arg, profile_copy};
use proptest::prelude::*;

/// The shipped `.motive` files.
fn motives() -> Vec<(&'static str, &'static str)> {
    embedded::FILES
        .iter()
        .copied()
        .filter(|(p, _)| p.ends_with(".motive"))
        .collect()
}

/// A re-spacing of a file that means the same: indentation, the spaces
/// between tokens (tabs, several, a line break), none beside punctuation.
/// Comments and the lines that are only comments or blank stay.
fn respace(text: &str, mut seed: u64) -> String {
    let mut next = move |n: u64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) % n
    };
    let punct = |t: &str| matches!(t, "(" | ")" | "{" | "}" | "," | "==" | "!=" | "<=" | ">=" | "<" | ">");
    let mut out = String::new();
    for line in text.lines() {
        let (code, comment) = match line.find("//") {
            Some(i) => (&line[..i], &line[i..]),
            None => (line, ""),
        };
        let words: Vec<&str> = code.split_whitespace().collect();
        if !words.is_empty() {
            out.push_str(["", " ", "  ", "\t", "        "][next(5) as usize]);
        }
        for (i, w) in words.iter().enumerate() {
            if i > 0 {
                let beside_punct = punct(w) || punct(words[i - 1]);
                let gap = if beside_punct && next(3) == 0 {
                    ""
                } else {
                    [" ", "  ", "\t", " \n    ", "   "][next(5) as usize]
                };
                out.push_str(gap);
            }
            out.push_str(w);
        }
        if !comment.is_empty() {
            out.push_str([" ", "   ", "\t"][next(3) as usize]);
            out.push_str(comment);
        }
        out.push_str(["", " ", "\t"][next(3) as usize]);
        out.push('\n');
    }
    out
}

#[test]
fn every_shipped_file_is_formatted() {
    for (path, text) in motives() {
        assert_eq!(format(text).unwrap(), text, "{path} is not laid out the canonical way");
    }
    let out = appraise(&["fmt", "--check"]);
    assert_eq!(out.code, Some(0), "{}{}", out.stdout, out.stderr);
    assert!(
        // It names what it formats.
        out.stderr
            .contains("0 to format, 7 already formatted, 0 with syntax errors (left alone), in `./motives`\n"),
        "{}",
        out.stderr
    );
}

#[test]
fn check_fails_on_a_mangled_copy_and_fmt_mends_it() {
    let dir = profile_copy();
    let interact = dir.path().join("motives/interact.motive");
    let original = std::fs::read_to_string(&interact).unwrap();
    std::fs::write(&interact, respace(&original, 7)).unwrap();
    let check = appraise_in(dir.path(), &["fmt", "--check"], None);
    assert_eq!(check.code, Some(1), "{}", check.stderr);
    assert!(
        check
            .stdout
            .starts_with("--- ./motives/interact.motive\n+++ ./motives/interact.motive (formatted)\n"),
        "{}",
        check.stdout
    );
    assert!(
        check.stderr.contains("1 to format, 6 already formatted"),
        "{}",
        check.stderr
    );
    assert_ne!(
        std::fs::read_to_string(&interact).unwrap(),
        original,
        "--check changed the file"
    );
    let fmt = appraise_in(dir.path(), &["fmt", "motives/interact.motive"], None);
    assert_eq!(fmt.code, Some(0), "{}", fmt.stderr);
    assert_eq!(std::fs::read_to_string(&interact).unwrap(), original);
    // A file that does not parse is left alone, with its error.
    std::fs::write(&interact, "motive Interact {\n    type event\n").unwrap();
    let broken = appraise(&["fmt", arg(&interact)]);
    assert_eq!(broken.code, Some(1));
    assert!(
        broken.stderr.contains("error[E0002]: expected one of `}`"),
        "{}",
        broken.stderr
    );
    assert_eq!(
        std::fs::read_to_string(&interact).unwrap(),
        "motive Interact {\n    type event\n"
    );
}

/// The trace of every example recording on a profile.
fn traces(source: ProfileSource) -> String {
    let model = profile::load(source).model.expect("the profile loads");
    let mut out = Vec::new();
    for name in [
        "first_encounter",
        "engagement_lost",
        "too_close",
        "command",
        "two_partners",
        "nobody",
    ] {
        let text = std::fs::read_to_string(common::root().join(format!("examples/{name}.jsonl"))).unwrap();
        let mut session = Session::new(&model, appraise::config::SessionConfig::seeded(0));
        for line in text.lines() {
            if session.feed(line).unwrap().is_some() {
                let t = session.last();
                let id = t.action.as_ref().map(appraise::output::xml::action_id);
                appraise::output::trace::write_line(&mut out, &model, t, id.as_deref(), false).unwrap();
            }
        }
    }
    String::from_utf8(out).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Any re-spacing formats back to the shipped text, and formatting is
    /// idempotent.
    #[test]
    fn formatting_is_canonical_and_idempotent(seed in any::<u64>()) {
        for (path, text) in motives() {
            let mangled = respace(text, seed);
            let once = format(&mangled).unwrap_or_else(|d| panic!("{path}: {}\n{mangled}", d.message));
            prop_assert_eq!(&once, text, "{} re-spaced:\n{}", path, mangled);
            prop_assert_eq!(format(&once).unwrap(), once.clone());
        }
    }
}

#[test]
fn a_formatted_profile_runs_byte_for_byte_like_the_original() {
    let original = traces(ProfileSource::embedded());
    let mut mangled = ProfileSource::embedded();
    let mut formatted = ProfileSource::embedded();
    for (i, (path, text)) in motives().into_iter().enumerate() {
        let m = respace(text, 1000 + i as u64);
        formatted = formatted.with_file(path, &format(&m).unwrap());
        mangled = mangled.with_file(path, &m);
    }
    assert!(original.lines().count() > 500);
    assert_eq!(traces(mangled), original, "a re-spaced profile runs differently");
    assert_eq!(traces(formatted), original, "the formatted profile runs differently");
}
