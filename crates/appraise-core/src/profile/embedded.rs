//! The default ROBIN profile, compiled into the binary so that `appraise`
//! works from anywhere. A test checks this list against the folders.

/// `(path relative to the profile root, text)`, folder by folder, sorted.
pub const FILES: &[(&str, &str)] = &[
    (
        "motives/capture_skeleton.motive",
        include_str!("../../../../motives/capture_skeleton.motive"),
    ),
    (
        "motives/greeting.motive",
        include_str!("../../../../motives/greeting.motive"),
    ),
    (
        "motives/hierarchy.motive",
        include_str!("../../../../motives/hierarchy.motive"),
    ),
    (
        "motives/interact.motive",
        include_str!("../../../../motives/interact.motive"),
    ),
    (
        "motives/obey_humans.motive",
        include_str!("../../../../motives/obey_humans.motive"),
    ),
    (
        "motives/self_entertainment.motive",
        include_str!("../../../../motives/self_entertainment.motive"),
    ),
    (
        "motives/self_preservation.motive",
        include_str!("../../../../motives/self_preservation.motive"),
    ),
    (
        "emotions/appraisal.toml",
        include_str!("../../../../emotions/appraisal.toml"),
    ),
    (
        "emotions/percepts.toml",
        include_str!("../../../../emotions/percepts.toml"),
    ),
    ("emotions/space.toml", include_str!("../../../../emotions/space.toml")),
    (
        "behaviours/character.toml",
        include_str!("../../../../behaviours/character.toml"),
    ),
    (
        "behaviours/emotions.toml",
        include_str!("../../../../behaviours/emotions.toml"),
    ),
    (
        "behaviours/motives.toml",
        include_str!("../../../../behaviours/motives.toml"),
    ),
];
