//! Output formats: the JSON Lines trace, the fixed-precision digest used by
//! snapshots. Only this module knows how ticks look on the wire.

pub mod diagnostics;
pub mod json;
pub mod trace;
pub mod xml;
