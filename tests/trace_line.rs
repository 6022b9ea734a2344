//! The JSON trace line is an interface (plot, explain, people's own
//! scripts read it): one line with `why` and one without, pinned whole as
//! snapshots, so that a renamed or moved field is a reviewed change.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

mod common;

use appraise::SessionConfig;
use appraise::output::tick::{TickWriter, TraceKind};
use appraise::profile;
use appraise::replay::Session;

/// The trace lines of `examples/first_encounter.jsonl` on the paper's
/// profile, explained or not, at the ticks `at` (one with an action).
fn lines(why: bool, at: &[u64]) -> Vec<String> {
    let model = profile::load(common::paper()).model.expect("the paper's profile loads");
    let session = Session::new(&model, SessionConfig::seeded(0));
    let mut session = if why { session.explaining() } else { session };
    let mut writer = TickWriter::new(None, Some(TraceKind::Json));
    let text = std::fs::read_to_string(common::root().join("examples/first_encounter.jsonl")).unwrap();
    let mut out = Vec::new();
    for line in text.lines() {
        let Ok(Some(ticked)) = session.feed(line) else { continue };
        if at.contains(&ticked.tick.tick) {
            let mut trace = Vec::new();
            writer.write(&ticked, None, &mut Vec::new(), &mut trace).unwrap();
            // The bytes as written, a field to a line (broken before each
            // key), so that a change shows as the field it is, in its place.
            let line = String::from_utf8(trace).unwrap();
            serde_json::from_str::<serde_json::Value>(&line).expect("a trace line is JSON");
            out.push(line.trim_end().replace(",\"", ",\n\""));
        }
    }
    out
}

#[test]
fn the_json_trace_line_is_pinned_whole() {
    let plain = lines(false, &[12, 22]);
    assert_eq!(plain.len(), 2);
    insta::assert_snapshot!("trace_line_plain", plain.join("\n"));
}

#[test]
fn the_json_trace_line_with_why_is_pinned_whole() {
    let explained = lines(true, &[22]);
    assert_eq!(explained.len(), 1);
    assert!(explained[0].contains("\"why\""));
    insta::assert_snapshot!("trace_line_why", explained.join("\n"));
}
