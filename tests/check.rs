//! Profile checking: one fixture per error class, each an overlay of the
//! default profile, snapshotted as rendered diagnostics.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

mod common;

use appraise::profile::{self, ProfileSource};

#[test]
fn diagnostics_of_each_error_class() {
    insta::glob!("fixtures/check/*.overlay", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        insta::assert_snapshot!(common::check_overlay(&text));
    });
}

#[test]
fn the_shipped_profile_loads_and_checks_clean() {
    let loaded = profile::load(ProfileSource::from_dir(env!("CARGO_MANIFEST_DIR").as_ref()));
    assert_eq!(common::rendered(&loaded), "0 errors, 0 warnings, model: built\n");
    let model = loaded.model.unwrap();
    let names: Vec<&str> = model.motives().iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "ObeyHumans",
            "SelfPreservation",
            "CaptureSkeleton",
            "Greeting",
            "Interact",
            "SelfEntertainment"
        ]
    );
    assert_eq!(model.groups().len(), 1);
    assert_eq!(model.space().words(), 28);
}

#[test]
fn the_embedded_profile_is_the_shipped_one() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let disk = ProfileSource::from_dir(root);
    let embedded = ProfileSource::embedded();
    assert!(disk.problems.is_empty());
    assert_eq!(
        disk.files, embedded.files,
        "crates/appraise-core/src/profile/embedded.rs must list exactly the shipped files"
    );
}

#[test]
fn interact_has_table_one_values() {
    let model = profile::load(common::paper()).model.unwrap();
    let m = &model.motives()[model.motive_by_name("Interact").unwrap().index()];
    assert_eq!((m.max, m.min, m.initial), (0.9, -0.8, 0.0));
    assert_eq!(m.on_satisfy, appraise::model::Change::Step(0.003));
    assert_eq!(m.on_dissatisfy, appraise::model::Change::Step(-0.02));
}

#[test]
fn every_emotion_and_neutral_has_two_general_candidates() {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    for i in 0..model.space().len() {
        let r = &model.behaviours().general[i];
        assert!(
            r.len() >= 2,
            "{} has {} candidates",
            model.space().name(appraise::model::EmotionId(i as u16)),
            r.len()
        );
    }
}
