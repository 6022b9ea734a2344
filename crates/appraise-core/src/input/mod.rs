//! Percept input: bounded line reading and JSON frame decoding.

pub mod admit;
pub mod frames;
mod keys;
pub mod lines;
mod pairs;
mod plain;
pub mod route;
mod scan;

pub use frames::{Decoder, FrameError};
pub use lines::{LineError, LineReader};
pub use route::{Route, route};
