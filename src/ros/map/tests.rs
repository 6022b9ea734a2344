//! Tests of the mapping: the shipped one fits, bad ones are positioned, settings and names.

use super::*;
use crate::profile::{self, ProfileSource};

#[allow(clippy::expect_used)] // tests may panic
fn model() -> std::sync::Arc<Model> {
    profile::load(ProfileSource::embedded())
        .model
        .expect("the default profile is clean")
}

#[test]
fn the_shipped_mapping_fits_the_default_profile() {
    let mut sources = SourceMap::default();
    let (map, diags) = load("ros/map.toml", DEFAULT, &model(), &mut sources);
    assert!(diags.is_empty(), "{diags:?}");
    let map = map.unwrap_or_default();
    assert_eq!(map.gesture_symbols.get(&6).map(String::as_str), Some("wave_one_hand"));
    assert_eq!(map.engagement_symbols.get(&3).map(String::as_str), Some("forward"));
    assert_eq!(map.expressions_out.len(), 29);
}

#[test]
fn a_bad_mapping_gets_positioned_diagnostics() {
    let text = DEFAULT
        .replace("channel = \"looking\"", "channel = \"lookin\"")
        .replace("WAVING = \"wave_one_hand\"", "WAVING = \"wave_one_hnd\"")
        .replace("sleepy = \"asleep\"", "sleepy = \"asleeep\"")
        .replace("\"/humans/faces/{id}/expression\"", "\"/humans/faces/expression\"");
    let mut sources = SourceMap::default();
    let (map, diags) = load("map.toml", &text, &model(), &mut sources);
    assert!(map.is_none());
    let shown: Vec<String> = diags.iter().map(|d| crate::diag::render::human(d, &sources)).collect();
    let all = shown.join("\n");
    for want in [
        "unknown channel `lookin`",
        "did you mean `looking`?",
        "unknown symbol `wave_one_hnd`",
        "`asleeep` is not an hri_msgs/Expression constant",
        "map.toml:",
    ] {
        assert!(all.contains(want), "{want} missing in:\n{all}");
    }
}

/// Relative and private names are topics too, resolved in the node's
/// namespace when the node starts.
#[test]
fn relative_topics_resolve_in_the_namespace() {
    // The shipped trace is `~/trace` already.
    let text = DEFAULT.replace(
        "tracked = \"/humans/persons/tracked\"",
        "tracked = \"humans/persons/tracked\"",
    );
    let mut sources = SourceMap::default();
    let (map, diags) = load("map.toml", &text, &model(), &mut sources);
    assert!(diags.is_empty(), "{diags:?}");
    let map = map.unwrap_or_default().resolved(&Names::new("/robot1", "emotion"));
    assert_eq!(map.persons_tracked, "/robot1/humans/persons/tracked");
    assert_eq!(map.trace_out, "/robot1/emotion/trace");
    assert_eq!(map.faces_tracked, "/humans/faces/tracked");
    let bad = DEFAULT.replace("trace = \"~/trace\"", "trace = \"~trace\"");
    let (map, diags) = load("map.toml", &bad, &model(), &mut sources);
    assert!(map.is_none() && !diags.is_empty());
}

/// The settings of the partner, the lists' and frames' ages and the
/// face: defaults when absent, checked when given.
#[test]
fn the_node_settings_have_defaults_and_are_checked() {
    let mut sources = SourceMap::default();
    let bare = DEFAULT
        .replace("not_partner = [\"DISENGAGED\"]\n", "")
        .replace("hold = 1.0\n", "");
    let (map, diags) = load("map.toml", &bare, &model(), &mut sources);
    assert!(diags.is_empty(), "{diags:?}");
    let map = map.unwrap_or_default();
    assert_eq!(map.not_partner, [1]);
    assert_eq!(map.expression_hold_s, defaults::HOLD_S);
    assert_eq!(map.partner_out, "~/partner");
    let bad = DEFAULT
        .replace("not_partner = [\"DISENGAGED\"]", "not_partner = [\"DISENGAGE\"]")
        .replace("neutral_below = 0.25", "neutral_below = 1.5")
        .replace("forget_after = 2.0", "forget_after = -1.0");
    let (map, diags) = load("map.toml", &bad, &model(), &mut sources);
    assert!(map.is_none());
    let all: Vec<String> = diags.iter().map(|d| crate::diag::render::human(d, &sources)).collect();
    let all = all.join("\n");
    for want in [
        "`DISENGAGE` is not an hri_msgs/EngagementLevel constant",
        "did you mean `DISENGAGED`?",
        "`1.5` is not from 0 to 1",
        "`-1` is not 0 or more",
    ] {
        assert!(all.contains(want), "{want} missing in:\n{all}");
    }
}
