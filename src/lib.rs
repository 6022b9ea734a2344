//! appraise: a data-driven emotion-appraisal engine for social robots.
//!
//! The pipeline runs one way: [`syntax`] (the motive language) and [`tables`]
//! (TOML) feed [`model`], which resolves names into ids and compiles
//! conditions; [`profile`] loads a whole profile through them and collects
//! every diagnostic. See `ARCHITECTURE.md` for the codemap.

pub mod bench;
pub mod cli;
pub mod diag;
pub mod engine;
pub mod files;
pub mod fuzzing;
pub mod input;
pub mod model;
pub mod output;
pub mod plot;
pub mod profile;
pub mod replay;
pub mod resolve;
pub mod scenario;
pub mod source;
pub mod syntax;
pub mod tables;
pub mod vocab;
