//! `appraise plot` through the binary: both formats with the bundled font,
//! the options, and the traces it must refuse.

#![cfg(feature = "plot")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use common::{appraise, arg, edit, edit_all, profile_copy, tempdir};

/// A JSON trace of a shipped recording in `dir`.
fn trace(dir: &std::path::Path, recording: &str, profile: Option<&str>) -> std::path::PathBuf {
    let path = dir.join(format!("{recording}.jsonl"));
    let mut args = vec!["run", "-q", "--trace", arg(&path)];
    let rec = format!("examples/{recording}.jsonl");
    args.insert(1, &rec);
    if let Some(p) = profile {
        args.extend(["--profile", p]);
    }
    assert_eq!(appraise(&args).code, Some(0));
    path
}

#[test]
fn svg_and_png_with_the_bundled_font() {
    let dir = tempdir();
    let t = trace(dir.path(), "too_close", None);
    let svg = dir.path().join("plot.svg");
    let out = appraise(&["plot", arg(&t), "--out", arg(&svg), "--title", "Too close"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert!(doc.starts_with("<svg") && doc.trim_end().ends_with("</svg>"));
    for word in [
        "Too close",
        "happy",
        "annoyed",
        "at ease",
        "pleased",
        "neutral",
        "SelfPreservation",
        "arousal",
        "valence",
        "time",
        "its max",
    ] {
        assert!(doc.contains(word), "{word} missing from the SVG");
    }
    assert!(!doc.contains(">-0.0<"), "a negative zero on an axis");
    // Upper-case extensions and a chosen size.
    let png = dir.path().join("plot.PNG");
    let out = appraise(&["plot", arg(&t), "--out", arg(&png), "--size", "600x1000"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // Width and height from the IHDR chunk.
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    assert_eq!((be(&bytes[16..20]), be(&bytes[20..24])), (600, 1000));
}

#[test]
fn a_trace_of_another_profile_is_refused_naming_the_difference() {
    let dir = tempdir();
    let other = profile_copy();
    edit(
        &other.path().join("motives/interact.motive"),
        "motive Interact",
        "motive Converse",
    );
    edit(&other.path().join("motives/hierarchy.motive"), "Interact", "Converse");
    edit_all(
        &other.path().join("behaviours/motives.toml"),
        "motive = \"Interact\"",
        "motive = \"Converse\"",
    );
    let t = trace(dir.path(), "engagement_lost", Some(arg(other.path())));
    let out = appraise(&["plot", arg(&t), "--out", arg(&dir.path().join("x.svg"))]);
    assert_eq!(out.code, Some(1));
    insta::assert_snapshot!(out.shown(&[(dir.path(), "[TMP]")]));
    // With the profile that made it, it draws.
    let ok = appraise(&[
        "plot",
        arg(&t),
        "--out",
        arg(&dir.path().join("x.svg")),
        "--profile",
        arg(other.path()),
    ]);
    assert_eq!(ok.code, Some(0), "{}", ok.stderr);
}

#[test]
fn clear_errors_for_a_text_trace_a_missing_folder_and_a_bad_format() {
    let dir = tempdir();
    let text = dir.path().join("text.txt");
    let out = appraise(&[
        "run",
        "examples/nobody.jsonl",
        "-q",
        "--trace",
        arg(&text),
        "--trace-format",
        "text",
    ]);
    assert_eq!(out.code, Some(0));
    let t = trace(dir.path(), "nobody", None);
    let runs = [
        appraise(&["plot", arg(&text), "--out", arg(&dir.path().join("a.svg"))]),
        appraise(&["plot", arg(&t), "--out", arg(&dir.path().join("no/such/folder/a.png"))]),
        appraise(&["plot", arg(&t), "--out", arg(&dir.path().join("a.gif"))]),
        appraise(&[
            "plot",
            arg(&t),
            "--out",
            arg(&dir.path().join("a.svg")),
            "--size",
            "10x10",
        ]),
    ];
    let shown: Vec<String> = runs.iter().map(|r| r.shown(&[(dir.path(), "[TMP]")])).collect();
    insta::assert_snapshot!(shown.join("\n"));
}

/// A five-minute session whose winner changes hundreds of times: the
/// labels are thinned (at most one per twelfth of the session), the rest
/// are dots.
#[test]
fn winner_labels_are_thinned_on_long_sessions() {
    let dir = tempdir();
    let mut frames = String::new();
    for i in 0..3000 {
        let t = f64::from(i) / 10.0;
        // Someone comes and goes every 1.5 s, and sometimes steps too close.
        let present = (i / 15) % 2 == 0;
        let distance = if (i / 45) % 3 == 0 { 0.3 } else { 1.5 };
        frames.push_str(&format!(
            "{{\"t\":{t},\"human_present\":{present},\"partner\":\"p1\",\"skeleton\":true,\"distance\":{distance},\"looking\":\"forward\"}}\n"
        ));
    }
    let rec = dir.path().join("long.jsonl");
    std::fs::write(&rec, frames).unwrap();
    let t = dir.path().join("trace.jsonl");
    assert_eq!(appraise(&["run", arg(&rec), "-q", "--trace", arg(&t)]).code, Some(0));
    let changes = std::fs::read_to_string(&t)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["winner"].clone())
        .collect::<Vec<_>>()
        .windows(2)
        .filter(|w| w[0] != w[1])
        .count();
    assert!(
        changes > 100,
        "only {changes} winner changes: the test sees no crowding"
    );
    let svg = dir.path().join("long.svg");
    assert_eq!(appraise(&["plot", arg(&t), "--out", arg(&svg)]).code, Some(0));
    let doc = std::fs::read_to_string(&svg).unwrap();
    let labels = doc.matches("s</text>").filter(|_| true).count();
    let at_labels = doc.matches(" @").count();
    assert!(
        at_labels <= 13,
        "{at_labels} winner labels drawn for {changes} changes ({labels} texts)"
    );
    assert!(at_labels >= 2, "no winner labels at all");
}

/// A profile with a mood: the plot draws its trail, labelled; a profile
/// without one draws none.
#[test]
fn the_moods_trail_is_drawn_when_there_is_a_mood() {
    let dir = tempdir();
    let lively = trace(dir.path(), "too_close", Some("profiles/lively"));
    let svg = dir.path().join("lively.svg");
    let out = appraise(&["plot", arg(&lively), "--profile", "profiles/lively", "--out", arg(&svg)]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert!(doc.contains(">\nmood\n<"), "no mood label");
    assert!(doc.contains("stroke=\"#7A5CC2\""), "no mood trail");
    let plain = trace(dir.path(), "nobody", None);
    let svg = dir.path().join("plain.svg");
    assert_eq!(appraise(&["plot", arg(&plain), "--out", arg(&svg)]).code, Some(0));
    assert!(!std::fs::read_to_string(&svg).unwrap().contains("#7A5CC2"));
}
