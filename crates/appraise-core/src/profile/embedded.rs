//! The default ROBIN profile, compiled into the binary so that `appraise`
//! works from anywhere. A test checks this list against the folders.

/// `(path relative to the profile root, text)`, folder by folder, sorted.
pub const FILES: &[(&str, &str)] = &[
    (
        "motives/capture_skeleton.motive",
        include_str!("../../profile/motives/capture_skeleton.motive"),
    ),
    (
        "motives/greeting.motive",
        include_str!("../../profile/motives/greeting.motive"),
    ),
    (
        "motives/hierarchy.motive",
        include_str!("../../profile/motives/hierarchy.motive"),
    ),
    (
        "motives/interact.motive",
        include_str!("../../profile/motives/interact.motive"),
    ),
    (
        "motives/obey_humans.motive",
        include_str!("../../profile/motives/obey_humans.motive"),
    ),
    (
        "motives/self_entertainment.motive",
        include_str!("../../profile/motives/self_entertainment.motive"),
    ),
    (
        "motives/self_preservation.motive",
        include_str!("../../profile/motives/self_preservation.motive"),
    ),
    (
        "emotions/appraisal.toml",
        include_str!("../../profile/emotions/appraisal.toml"),
    ),
    (
        "emotions/percepts.toml",
        include_str!("../../profile/emotions/percepts.toml"),
    ),
    ("emotions/space.toml", include_str!("../../profile/emotions/space.toml")),
    (
        "behaviours/character.toml",
        include_str!("../../profile/behaviours/character.toml"),
    ),
    (
        "behaviours/emotions.toml",
        include_str!("../../profile/behaviours/emotions.toml"),
    ),
    (
        "behaviours/motives.toml",
        include_str!("../../profile/behaviours/motives.toml"),
    ),
];
