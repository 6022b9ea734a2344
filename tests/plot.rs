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
/// rings on the disk are thinned (at most one per twelfth of the session),
/// the rest are dots; no two labels overlap; the winners' band names them.
#[test]
fn winner_rings_are_thinned_and_named_on_long_sessions() {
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
    let winners = std::fs::read_to_string(&t)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["winner"].clone())
        .collect::<Vec<_>>();
    let changes = winners.windows(2).filter(|w| w[0] != w[1]).count();
    assert!(
        changes > 100,
        "only {changes} winner changes: the test sees no crowding"
    );
    let svg = dir.path().join("long.svg");
    assert_eq!(appraise(&["plot", arg(&t), "--out", arg(&svg)]).code, Some(0));
    let doc = std::fs::read_to_string(&svg).unwrap();
    let rings = doc
        .matches(r##"r="6" opacity="1" fill="none" stroke="#FF0000""##)
        .count();
    assert!((2..=13).contains(&rings), "{rings} winner rings for {changes} changes");
    assert_no_overlaps(&doc);
    // Which motive wins when: the band names each winner.
    assert!(doc.contains("which motive wins when"));
    let names: std::collections::BTreeSet<&str> = winners.iter().map(|w| w.as_str().unwrap_or("none")).collect();
    assert!(names.len() >= 3, "{names:?}");
    for name in names {
        assert!(
            doc.contains(&format!(">\n{name}\n<")),
            "{name} missing from the winners' band"
        );
    }
}

/// Every text of an SVG plot, as a box (its width estimated at 0.55 em a
/// character, as DejaVu Sans is at most): no two overlap.
fn assert_no_overlaps(doc: &str) {
    let mut boxes: Vec<(String, [f64; 4])> = Vec::new();
    for piece in doc.split("<text ").skip(1) {
        let (attrs, rest) = piece.split_once('>').unwrap();
        let text = rest.split("</text>").next().unwrap().trim().to_string();
        let attr = |name: &str| {
            attrs
                .split(&format!(" {name}=\""))
                .nth(1)
                .or_else(|| attrs.strip_prefix(&format!("{name}=\"")))
                .map(|v| v.split('"').next().unwrap().to_string())
        };
        if attrs.contains("rotate(") || text.is_empty() {
            continue;
        }
        let (x, y): (f64, f64) = (attr("x").unwrap().parse().unwrap(), attr("y").unwrap().parse().unwrap());
        let size: f64 = attr("font-size").unwrap().parse().unwrap();
        let w = text.chars().count() as f64 * size * 0.55;
        let left = match attr("text-anchor").as_deref() {
            Some("end") => x - w,
            Some("middle") => x - w / 2.0,
            _ => x,
        };
        let top = match attr("dy").as_deref() {
            Some("0.76em") => y,
            Some("-0.5ex") => y - size,
            Some("0.5ex") => y - size / 2.0,
            _ => y - 0.8 * size,
        };
        // Half a pixel in from each side: touching is not overlapping.
        boxes.push((text, [left + 0.5, top + 0.5, left + w - 0.5, top + size - 0.5]));
    }
    assert!(boxes.len() > 40, "only {} texts read", boxes.len());
    for (i, (a, p)) in boxes.iter().enumerate() {
        for (b, q) in &boxes[i + 1..] {
            let apart = p[2] <= q[0] || q[2] <= p[0] || p[3] <= q[1] || q[3] <= p[1];
            assert!(apart, "the labels {a:?} and {b:?} overlap");
        }
    }
}

/// The shipped recordings' plots, of both profiles: no two labels overlap.
#[test]
fn no_two_labels_overlap() {
    let dir = tempdir();
    for (recording, profile) in [
        ("too_close", None),
        ("first_encounter", None),
        ("too_close", Some("profiles/lively")),
    ] {
        let t = trace(dir.path(), recording, profile);
        let svg = dir.path().join(format!("{recording}.svg"));
        let mut args = vec!["plot", arg(&t), "--out", arg(&svg)];
        if let Some(p) = profile {
            args.extend(["--profile", p]);
        }
        assert_eq!(appraise(&args).code, Some(0));
        assert_no_overlaps(&std::fs::read_to_string(&svg).unwrap());
    }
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
