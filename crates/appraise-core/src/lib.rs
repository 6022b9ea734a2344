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
//! // Nobody there: three frames, a tenth of a second apart.
//! let mut actions = Vec::new();
//! for frame in [r#"{"t": 0.0}"#, r#"{"t": 0.1}"#, r#"{"t": 0.2}"#] {
//!     session.feed(frame).expect("a valid frame");
//!     let tick = session.last();
//!     if let Some(action) = tick.action.as_ref() {
//!         xml::write_action(&mut actions, &model, tick, action, Dialect::Bml, false).unwrap();
//!     }
//! }
//! // No motive is engaged; arousal sinks and the robot grows sleepy...
//! let tick = session.last();
//! assert_eq!(tick.winner, None);
//! assert_eq!(model.space.name(tick.emotion.emotion), "sleepy");
//! // ...and says so: one BML document (speech, gesture, face, EmotionML).
//! let actions = String::from_utf8(actions).unwrap();
//! assert!(actions.starts_with("<bml"));
//! assert!(actions.contains("Maybe I will take a nap."));
//! assert!(actions.contains(r#"<category name="sleepy"/>"#));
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
