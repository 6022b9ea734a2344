//! appraise: a data-driven emotion-appraisal engine for social robots: the
//! tools and hosts around [`appraise_core`] (the command line, the language
//! server, the HTTP server and dashboard, ROS 2, plots, fitting, scenarios).
//! The core's façade (its root names: `load`, `Session`, `Tick`, ...) and,
//! through its `internals` feature, its modules are re-exported under their
//! own names, so `appraise::engine` is `appraise_core::engine`.
//!
//! The pipeline runs one way: [`syntax`] (the motive language) and [`tables`]
//! (the TOML schema) are read, [`resolve`] turns them into a [`model::Model`]
//! (names into ids, conditions compiled), [`engine`] ticks agents on percept
//! frames, and [`output`] writes traces and XML actions. [`profile`] loads a
//! whole profile through them and collects every diagnostic. See
//! `ARCHITECTURE.md` for the codemap.
//!
//! ```
//! use appraise::{ProfileSource, Session, SessionConfig, load};
//!
//! // The default profile, embedded in the crate.
//! let model = load(ProfileSource::embedded()).model.expect("the default profile is clean");
//! let mut session = Session::new(&model, SessionConfig::seeded(0));
//! // Nobody there: the robot keeps itself busy, calm and content.
//! for i in 0..40 {
//!     session.feed(&format!(r#"{{"t": {}}}"#, f64::from(i) / 10.0)).unwrap();
//! }
//! let tick = session.last();
//! let winner = tick.winner.and_then(|m| model.motive(m)).map(|m| m.name.as_str());
//! assert_eq!(winner, Some("SelfEntertainment"));
//! assert_eq!(model.space().name(tick.emotion.emotion), "calm");
//! ```

// The core's façade and (through its `internals` feature) its modules, by
// their own names.
pub use appraise_core::*;

#[doc(hidden)]
pub mod bench;
mod cli;
/// The `appraise` command: its arguments parsed from the process's, run;
/// the exit status (`src/main.rs` is this call and nothing else).
#[doc(hidden)]
pub use cli::main;
pub mod explain;
pub mod expression;
#[cfg(feature = "fit")]
pub mod fit;
#[doc(hidden)]
pub mod fuzzing;
pub mod host;
#[cfg(feature = "lsp")]
pub mod lsp;
#[cfg(feature = "plot")]
pub mod plot;
pub mod report;
#[cfg(feature = "ros2")]
pub mod ros;
pub mod scenario;
#[cfg(feature = "serve")]
pub mod serve;
