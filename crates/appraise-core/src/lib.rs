//! appraise-core: the appraise engine alone, for embedders (a game, a
//! simulator, a robot's own process, the Python package).
//!
//! An embedder meets four steps, each a handful of names re-exported here:
//! **load** a profile, open a **session** per agent, **tick** it on percept
//! frames, **write** what it does. Many agents share one model.
//!
//! # Load
//!
//! [`load`] reads a [`ProfileSource`] (the embedded default, a folder, or
//! files the caller supplies) and returns a [`Loaded`]: the [`Model`] when
//! the profile is clean, and every [`Diagnostic`] either way.
//!
//! ```
//! use appraise_core::{ProfileSource, Severity, load};
//!
//! let loaded = load(ProfileSource::embedded());
//! assert!(loaded.diagnostics.iter().all(|d| d.severity != Severity::Error));
//! let model = loaded.model.expect("the default profile is clean");
//! assert!(model.motive_by_name("Greeting").is_some());
//!
//! // A profile with a mistake: no model, and a diagnostic that says where.
//! let broken = ProfileSource::embedded().with_file("motives/m.motive", "motive Oops {");
//! let loaded = load(broken);
//! assert!(loaded.model.is_none());
//! let first = &loaded.diagnostics[0];
//! assert!(appraise_core::render(first, &loaded.sources).contains("motives/m.motive"));
//! ```
//!
//! # Session and tick
//!
//! A [`Session`] is one agent on a stream of frames: it decodes a JSON
//! line (or takes values), keeps the clock, and runs the appraisal. Its
//! settings are a [`SessionConfig`], checked when it is made. Every feed
//! returns the same [`Ticked`]: the [`Tick`] and what came with it.
//!
//! ```
//! use appraise_core::{ProfileSource, Session, SessionConfig, load};
//!
//! let model = load(ProfileSource::embedded()).model.expect("clean");
//! let mut session = Session::new(&model, SessionConfig::default());
//! let ticked = session.feed(r#"{"t": 0.0, "human_present": true}"#).expect("a valid frame");
//! let tick = ticked.expect("a frame is a tick").tick;
//! assert_eq!(tick.tick, 0);
//! // A frame with a mistake is refused with where and why, and changes nothing.
//! let err = session.feed(r#"{"t": 0.1, "human_present": 7}"#).unwrap_err();
//! assert!(err.to_string().contains("human_present"));
//! ```
//!
//! # Actions
//!
//! A tick may carry an [`Action`]; [`TickWriter`] writes it as XML in a
//! [`Dialect`] (BML with EmotionML, or ROBIN's), and the trace line beside it.
//!
//! ```
//! use appraise_core::{Dialect, ProfileSource, Session, SessionConfig, TickWriter, load};
//!
//! let model = load(ProfileSource::embedded()).model.expect("clean");
//! let mut session = Session::new(&model, SessionConfig::default());
//! let mut writer = TickWriter::new(Some((Dialect::Bml, false)), None);
//! let (mut actions, mut trace) = (Vec::new(), Vec::new());
//! // Nobody there: ten frames, a tenth of a second apart.
//! for i in 0..10 {
//!     let line = format!(r#"{{"t": {}}}"#, f64::from(i) / 10.0);
//!     if let Some(ticked) = session.feed(&line).expect("a valid frame") {
//!         writer.write(&ticked, None, &mut actions, &mut trace).expect("into memory");
//!     }
//! }
//! // The robot keeps itself busy, and says so in BML.
//! let tick = session.last();
//! let winner = tick.winner.and_then(|m| model.motive(m)).map(|m| m.name.as_str());
//! assert_eq!(winner, Some("SelfEntertainment"));
//! let actions = String::from_utf8(actions).expect("XML is UTF-8");
//! assert!(actions.starts_with("<bml"));
//! ```
//!
//! # Many agents
//!
//! [`Agents`] keeps one session per agent id of a stream whose lines name
//! their agent (`{"agent": "kiosk-1", "t": ...}`): it checks the key,
//! starts an agent on its first line, ends it on `"end": true`, and
//! returns each line's tick. [`Crowd`] runs it on worker threads and
//! writes the ticks in input order.
//!
//! ```
//! use appraise_core::{AgentKey, Agents, ProfileSource, SessionConfig, load};
//!
//! let model = load(ProfileSource::embedded()).model.expect("clean");
//! let key = AgentKey::new(&model, "agent").expect("a key that is not a channel");
//! assert!(AgentKey::new(&model, "t").is_err());
//! let mut agents = Agents::new(&model, key, SessionConfig::default());
//! for line in [r#"{"agent": "a", "t": 0}"#, r#"{"agent": "b", "t": 0}"#, r#"{"agent": "a", "t": 0.1}"#] {
//!     let fed = agents.feed_line(line).expect("a valid line").expect("not blank");
//!     assert!(fed.ticked.is_some(), "{} ticked", fed.agent);
//! }
//! assert_eq!(agents.len(), 2);
//! ```
//!
//! # What is not here
//!
//! The modules behind these names (the language, the tables, resolution,
//! the compiled conditions, the writers' pieces) are the `internals`
//! feature's, for the `appraise` crate and its tests: public there, with
//! no semver promise. See `ARCHITECTURE.md` for the codemap.

// Without `internals` the engine's modules are private: what the façade
// does not reach is unused there, and what is `pub` in them is the
// internals' surface, not dead code of the embedder's build.
#![cfg_attr(not(feature = "internals"), allow(dead_code, unreachable_pub, unused_imports))]

/// The engine's modules: public with `internals`, private without.
macro_rules! internal_modules {
    ($($name:ident),* $(,)?) => {
        $(
            #[cfg(feature = "internals")]
            pub mod $name;
            #[cfg(not(feature = "internals"))]
            mod $name;
        )*
    };
}

internal_modules!(
    agents, clock, config, crowd, diag, engine, files, hash, input, model, output, profile, replay, resolve, source,
    syntax, tables, vocab,
);

pub use agents::{AgentKey, Agents, Fed, KeyError, Refused};
pub use config::{ConfigError, MaxGap, Rate, SessionConfig, TickRate};
pub use crowd::{Crowd, Options as CrowdOptions};
pub use diag::render::human as render;
pub use diag::{Code, Diagnostic, Severity};
pub use engine::{Action, Event, Tick, Ticked};
pub use input::FrameError;
pub use input::admit::Raw;
pub use model::{EmotionId, Model, MotiveId};
pub use output::tick::{TickWriter, TraceKind};
pub use output::xml::Dialect;
pub use profile::{Loaded, ProfileSource, load};
pub use replay::Session;
pub use source::SourceMap;
