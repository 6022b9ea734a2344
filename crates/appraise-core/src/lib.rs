//! appraise-core: the appraise engine alone, for embedders (a game, a
//! simulator, a robot's own process, the Python package).
//!
//! The pipeline runs one way: [`syntax`] (the motive language) and [`tables`]
//! (the TOML schema) are read, [`resolve`] turns them into a [`model::Model`]
//! (names into ids, conditions compiled), [`engine`] ticks agents on percept
//! frames, and [`output`] writes traces and XML actions. [`profile`] loads a
//! whole profile through them and collects every diagnostic; [`replay`]
//! drives one agent on a stream of frames, [`crowd`] many. See
//! `ARCHITECTURE.md` for the codemap.
//!
//! ```
//! use appraise_core::output::xml::{self, Dialect};
//! use appraise_core::profile::{self, ProfileSource};
//! use appraise_core::replay::Session;
//!
//! // The default ROBIN profile, embedded in the crate.
//! let loaded = profile::load(ProfileSource::embedded());
//! let model = loaded.model.expect("the default profile is clean");
//! let mut session = Session::new(&model, 10.0, 0);
//! // Nobody there: ten frames, a tenth of a second apart.
//! let mut actions = Vec::new();
//! for i in 0..10 {
//!     session.feed(&format!(r#"{{"t": {}}}"#, f64::from(i) / 10.0)).expect("a valid frame");
//!     let tick = session.last();
//!     if let Some(action) = tick.action.as_ref() {
//!         xml::write_action(&mut actions, &model, tick, action, Dialect::Bml, false).unwrap();
//!     }
//! }
//! // The robot entertains itself; arousal sinks and it grows calm...
//! let tick = session.last();
//! let winner = tick.winner.map(|m| model.motives[m.index()].name.as_str());
//! assert_eq!(winner, Some("SelfEntertainment"));
//! assert_eq!(model.space.name(tick.emotion.emotion), "calm");
//! // ...and says so: one BML document (speech, gesture, face, EmotionML).
//! let actions = String::from_utf8(actions).unwrap();
//! assert!(actions.starts_with("<bml"));
//! assert!(actions.contains("Let me hum a little tune."));
//! assert!(actions.contains(r#"<category name="calm"/>"#));
//! ```

pub mod clock;
pub mod crowd;
pub mod diag;
pub mod engine;
pub mod files;
pub mod input;
pub mod model;
pub mod output;
pub mod profile;
pub mod replay;
pub mod resolve;
pub mod source;
pub mod syntax;
pub mod tables;
pub mod vocab;
