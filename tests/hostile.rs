//! Hostile input: bad frames through the binary, resource limits, the
//! regression inputs found by fuzzing, and property tests over mutated
//! profile files and random frame streams.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use std::path::Path;

use appraise::diag::Code;
use appraise::fuzzing;
use appraise::profile::{self, ProfileSource};
use appraise::replay::Session;
use proptest::prelude::*;

/// One good frame, the hostile one, one good frame, run leniently and then
/// under `--strict`; both whole runs are snapshotted. Leniently the bad
/// frame is reported with its line number and skipped and the others run;
/// under `--strict` the run stops at it with exit 1 after writing the first.
fn hostile(name: &str, bad: &[u8]) {
    let mut input = b"{\"t\":0}\n".to_vec();
    input.extend_from_slice(bad);
    input.extend_from_slice(b"\n{\"t\":1}\n");
    let args = ["run", "-", "--trace", "-", "--trace-format", "text"];
    let lenient = common::appraise_stdin(&args, &input);
    assert_eq!(
        (lenient.code, lenient.stdout.lines().count()),
        (Some(0), 2),
        "{}",
        lenient.stderr
    );
    let strict = common::appraise_stdin(&[&args[..], &["--strict"]].concat(), &input);
    assert_eq!(
        (strict.code, strict.stdout.lines().count()),
        (Some(1), 1),
        "{}",
        strict.stderr
    );
    insta::assert_snapshot!(name, format!("{}\n{}", lenient.shown(&[]), strict.shown(&[])));
}

#[test]
fn not_json() {
    hostile("not_json", b"this is not json");
    hostile("json_cut_short", b"{\"t\":0.5,");
}

#[test]
fn not_an_object() {
    hostile("an_array", b"[1, 2, 3]");
    hostile("a_number", b"42");
}

#[test]
fn wrong_types() {
    hostile("a_string_for_a_bool", br#"{"t":0.5,"human_present":"yes"}"#);
    hostile("a_string_for_a_number", br#"{"t":0.5,"distance":"far"}"#);
    hostile("a_number_for_a_symbol", br#"{"t":0.5,"looking":3}"#);
    hostile("a_string_for_t", br#"{"t":"soon"}"#);
}

#[test]
fn unknown_channels_and_symbols() {
    hostile("an_unknown_channel", br#"{"t":0.5,"gaze":"forward"}"#);
    hostile("an_unknown_symbol", br#"{"t":0.5,"looking":"sideways"}"#);
}

#[test]
fn numbers_out_of_range() {
    hostile("a_negative_distance", br#"{"t":0.5,"distance":-1}"#);
    hostile("an_infinite_number", br#"{"t":0.5,"distance":1e999}"#);
}

#[test]
fn time_going_backwards() {
    let out = common::appraise_stdin(
        &["run", "-", "--trace", "-", "--trace-format", "text"],
        b"{\"t\":5}\n{\"t\":4}\n{\"t\":6}\n",
    );
    insta::assert_snapshot!(out.shown(&[]));
}

#[test]
fn invalid_utf8() {
    hostile("invalid_utf8", b"{\"t\":0.5,\"looking\":\"\xff\xfe\"}");
}

#[test]
fn a_line_of_several_megabytes_is_refused_with_bounded_memory() {
    let mut bad = b"{\"t\":0.5,\"partner\":\"".to_vec();
    bad.extend(std::iter::repeat_n(b'x', 5 << 20));
    bad.extend_from_slice(b"\"}");
    hostile("a_line_of_five_megabytes", &bad);
}

#[test]
fn an_empty_stream() {
    insta::assert_snapshot!(common::appraise_stdin(&["run", "-", "--trace", "-"], b"").shown(&[]));
}

// ------------------------------------------------------------------ limits

fn load_with(path: &str, body: String) -> appraise::profile::Loaded {
    profile::load(ProfileSource::embedded().with_file(path, &body))
}

fn has(loaded: &appraise::profile::Loaded, code: Code) -> bool {
    loaded.diagnostics.iter().any(|d| d.code == code)
}

#[test]
fn a_thousand_nested_parentheses_are_an_error_not_a_stack_overflow() {
    let cond = format!("{}human_present{}", "(".repeat(1000), ")".repeat(1000));
    let loaded = load_with(
        "motives/interact.motive",
        format!("motive Interact {{ triggering {cond} satisfying face }}"),
    );
    assert!(has(&loaded, Code::Limit));
    // 32 levels are fine.
    let cond = format!("{}human_present{}", "(".repeat(30), ")".repeat(30));
    let loaded = load_with(
        "motives/interact.motive",
        format!("motive Interact {{ triggering {cond} satisfying face }}"),
    );
    assert!(loaded.model.is_some(), "{:?}", loaded.diagnostics);
}

#[test]
fn oversized_files_are_refused() {
    let big = format!("// {}\n", "x".repeat(2 << 20));
    assert!(has(&load_with("motives/interact.motive", big.clone()), Code::Limit));
    assert!(has(
        &load_with("emotions/space.toml", big.replace("//", "#")),
        Code::Limit
    ));
}

#[test]
fn too_many_motives_are_refused() {
    let mut text = String::new();
    let mut names = Vec::new();
    for i in 0..70 {
        text.push_str(&format!("motive M{i} {{ triggering face satisfying face }}\n"));
        names.push(format!("M{i}"));
    }
    let mut s = ProfileSource::embedded();
    s.files
        .retain(|(p, _)| !p.starts_with("motives/") && p != "behaviours/motives.toml");
    s.files.push(("motives/many.motive".to_string(), text));
    s.files.push((
        "motives/hierarchy.motive".to_string(),
        format!("hierarchy {{ {} }}", names.join(" ")),
    ));
    let loaded = profile::load(s);
    assert!(has(&loaded, Code::Limit), "{:?}", loaded.diagnostics);
}

#[test]
fn too_many_behaviour_candidates_are_refused() {
    let candidates = "{ speech = \"hi\" },\n".repeat(10_001);
    let loaded = load_with(
        "behaviours/zz.toml",
        format!("[[behaviour]]\nemotion = \"content\"\nmotive = \"Interact\"\ncandidates = [\n{candidates}]\n"),
    );
    assert!(has(&loaded, Code::Limit));
}

// ------------------------------------------------------------------ fuzz findings

#[test]
fn fuzz_findings_replay_clean() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fuzz");
    for target in ["motive", "tables", "frames", "scenario", "fmt", "lsp"] {
        let mut n = 0;
        for entry in std::fs::read_dir(dir.join(target)).unwrap() {
            let path = entry.unwrap().path();
            if path.file_name().is_some_and(|f| f == ".gitkeep") {
                continue;
            }
            let data = std::fs::read(&path).unwrap();
            let text = String::from_utf8_lossy(&data);
            let result = match target {
                "motive" => fuzzing::check_motive_text(&text),
                "tables" => match data.split_first() {
                    Some((&w, rest)) => fuzzing::check_table_text(w, &String::from_utf8_lossy(rest)),
                    None => Ok(()),
                },
                "frames" => fuzzing::replay_bytes(&data),
                "fmt" => fuzzing::format_text(&text),
                #[cfg(feature = "lsp")]
                "lsp" => fuzzing::lsp_stream(&data),
                #[cfg(not(feature = "lsp"))]
                "lsp" => Ok(()),
                _ => fuzzing::check_scenario_text(&text),
            };
            assert_eq!(result, Ok(()), "{}", path.display());
            n += 1;
        }
        // An emptied corpus folder must not pass for a clean replay.
        assert!(n > 0, "no fuzz inputs replayed for `{target}`");
    }
}

// ------------------------------------------------------------------ properties

/// Shipped files to mutate: (path, text).
fn shipped() -> Vec<(String, String)> {
    ProfileSource::embedded().files
}

/// A shipped `.motive` file with a random insertion.
fn mutated_motive() -> impl Strategy<Value = String> {
    let files = [
        "motives/interact.motive",
        "motives/greeting.motive",
        "motives/hierarchy.motive",
    ];
    let texts: Vec<String> = files
        .iter()
        .map(|f| std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(f)).unwrap())
        .collect();
    (0..texts.len(), any::<prop::sample::Index>(), "[a-z{}()/ \n]{0,12}").prop_map(move |(i, at, insert)| {
        let text = &texts[i];
        let mut at = at.index(text.len() + 1);
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        format!("{}{insert}{}", &text[..at], &text[at..])
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// `fmt` on a mutated shipped file formats or refuses; what it formats
    /// is idempotent and means the same.
    #[test]
    fn fmt_formats_mutated_files_idempotently(text in mutated_motive()) {
        prop_assert_eq!(fuzzing::format_text(&text), Ok(()));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Deleting, duplicating or replacing a stretch of any shipped file
    /// never panics, and every error carries a position.
    #[test]
    fn mutated_shipped_files_never_panic_and_errors_are_positioned(
        file in 0usize..13,
        at in 0.0f64..1.0,
        len in 0usize..40,
        op in 0u8..3,
        junk in "[ -~\n]{0,12}",
    ) {
        let files = shipped();
        let (path, text) = &files[file % files.len()];
        let bytes = text.as_bytes();
        let start = ((bytes.len() as f64) * at) as usize;
        let end = (start + len).min(bytes.len());
        let mut mutated = bytes[..start].to_vec();
        match op {
            0 => {}
            1 => mutated.extend_from_slice(&bytes[start..end]),
            _ => mutated.extend_from_slice(junk.as_bytes()),
        }
        if op != 1 {
            mutated.extend_from_slice(&bytes[end..]);
        } else {
            mutated.extend_from_slice(&bytes[start..]);
        }
        let mutated = String::from_utf8_lossy(&mutated).into_owned();
        let loaded = load_with(path, mutated);
        let unpositioned: Vec<_> = loaded
            .diagnostics
            .iter()
            .filter(|d| d.is_error() && d.span.is_none() && !matches!(d.code, Code::MissingProperty | Code::Hierarchy | Code::Limit))
            .collect();
        let result = unpositioned.is_empty();
        prop_assert!(result, "{:?}", unpositioned);
    }

    /// Random frame streams: S, arousal and valence stay in [-1, 1], the
    /// winner is the highest active motive, inhibited motives do not move,
    /// and the same input gives the same output.
    #[test]
    fn engine_invariants_on_random_streams(frames in prop::collection::vec(frame(), 1..120)) {
        let model = fuzzing::default_model().unwrap();
        let mut a = Session::new(&model, appraise::config::SessionConfig::seeded(3));
        let mut b = Session::new(&model, appraise::config::SessionConfig::seeded(3));
        let mut prev_s: Vec<Option<f64>> = vec![None; model.motives().len()];
        for (i, f) in frames.iter().enumerate() {
            let line = format!("{{\"t\":{}{f}}}", i as f64 * 0.1);
            let ta = a.feed(&line).unwrap().unwrap().tick.clone();
            let tb = b.feed(&line).unwrap().unwrap().tick.clone();
            prop_assert_eq!(&ta, &tb);
            prop_assert_eq!(fuzzing::tick_invariants(&model, &ta), Ok(()));
            for (m, r) in ta.motives.iter().enumerate() {
                if r.event == appraise::engine::Event::Inhibited {
                    prop_assert_eq!(r.satisfaction, prev_s[m], "inhibited motive {} moved", m);
                }
                prev_s[m] = r.satisfaction;
            }
        }
    }
}

/// One random frame's fields (after `t`), drawn from the default channels.
fn frame() -> impl Strategy<Value = String> {
    let opt = |s: &'static [&'static str]| prop::option::of(prop::sample::select(s));
    (
        any::<bool>(),
        prop::option::of(prop::sample::select(&["p1", "p2"][..])),
        any::<bool>(),
        prop::option::of(0.0f64..5.0),
        opt(&["forward", "away", "down", "back"]),
        opt(&["wave_one_hand", "wave_both_hands", "pointing", "fist"]),
        opt(&["smile", "angry", "neutral", "laugh"]),
        opt(&["stop", "come_here"]),
    )
        .prop_map(|(present, partner, skeleton, distance, looking, hand, face, command)| {
            let mut s = format!(",\"human_present\":{present},\"skeleton\":{skeleton}");
            let mut put = |k: &str, v: Option<String>| {
                if let Some(v) = v {
                    s.push_str(&format!(",\"{k}\":{v}"));
                }
            };
            put("partner", partner.map(|p| format!("\"{p}\"")));
            put("distance", distance.map(|d| format!("{d}")));
            put("looking", looking.map(|x| format!("\"{x}\"")));
            put("hand_gesture", hand.map(|x| format!("\"{x}\"")));
            put("facial_expression", face.map(|x| format!("\"{x}\"")));
            put("command", command.map(|x| format!("\"{x}\"")));
            s
        })
}

#[test]
fn too_many_hold_times_are_refused() {
    let cond = vec!["face for 1s"; 1100].join(" and ");
    let loaded = load_with(
        "motives/interact.motive",
        format!("motive Interact {{ triggering {cond} satisfying face }}"),
    );
    assert!(has(&loaded, Code::Limit), "{:?}", loaded.diagnostics.first());
}
