//! The command line's own reports, as other programs read them: JUnit XML
//! for `appraise test --junit` (`junit.rs`), and the one-object JSON of
//! `run --summary json`, `classify --json`, `bench --json` and the
//! reports of `explain` and `fit` (`json.rs`). Hosts' formats, not the
//! engine's: they live beside the CLI, not in the core.

pub mod json;
pub mod junit;
