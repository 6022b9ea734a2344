//! Output formats: the JSON Lines trace and the fixed-precision digest used
//! by snapshots, the XML actions, JSON diagnostics and reports. Only this
//! module knows how anything looks on the wire.

pub mod diagnostics;
pub mod fast_trace;
mod named;
pub mod schema;
pub mod tick;
pub mod trace;
pub mod why;
pub mod xml;
