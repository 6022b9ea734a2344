//! Scenarios: hand-written (or recorded) interactions with expectations,
//! run against a profile and compared with a golden outcome.
//!
//! A scenario is a TOML file: a timeline of segments (or a JSONL recording),
//! plus expectations at a time or over a range. It is resolved against the
//! model like any profile file, with positioned diagnostics, then run by
//! [`run::run`] and checked by [`expect`]; [`golden`] renders and compares
//! the outcome.

pub mod expect;
mod expectations;
pub mod golden;
mod resolve;
pub mod run;
mod table;

pub use resolve::{Input, Scenario, load, load_text, recording_at, recording_path};
pub use run::{Outcome, run, ticks};
