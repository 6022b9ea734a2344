//! The `appraise._appraise` extension module: the appraise engine
//! (`appraise-core`) for Python. `appraise/__init__.py` re-exports it and
//! `appraise/__init__.pyi` types it.
//!
//! The bindings are thin on purpose: a frame goes through the core's own
//! decoder (a JSON line) or its pair decoder (a dict), the same session and
//! clock as `appraise run`, and a tick's trace line is written by the
//! core's trace writer, so Python sees what the command line prints. Whole
//! recordings run in Rust with the GIL released ([`agent::Agent::run`]).

mod agent;
mod columns;
mod convert;
mod crowd;
mod diagnostic;
mod errors;
mod gil;
mod live;
mod pickle;
mod places;
mod profile;
mod pyvalue;
mod record;
mod run;
mod settings;
mod stream;
mod tick;

use pyo3::prelude::*;

/// The appraise engine: profiles, agents, ticks and diagnostics.
#[pymodule]
fn _appraise(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<profile::Profile>()?;
    m.add_class::<diagnostic::Diagnostic>()?;
    m.add_class::<agent::Agent>()?;
    m.add_class::<crowd::Crowd>()?;
    m.add_class::<tick::Tick>()?;
    m.add_class::<stream::Run>()?;
    m.add("AppraiseError", py.get_type::<errors::AppraiseError>())?;
    m.add("ProfileError", py.get_type::<errors::ProfileError>())?;
    m.add("FrameError", py.get_type::<errors::FrameError>())?;
    m.add("FrameWarning", py.get_type::<errors::FrameWarning>())?;
    m.add_function(wrap_pyfunction!(profile::check, m)?)?;
    m.add_function(wrap_pyfunction!(profile::classify, m)?)?;
    m.add_function(wrap_pyfunction!(columns::to_columns, m)?)?;
    m.add_function(wrap_pyfunction!(columns::to_pandas, m)?)?;
    m.add_function(wrap_pyfunction!(tick::_tick, m)?)?;
    // A `FrameError` made by hand has the attributes the engine's have.
    let frame_error = py.get_type::<errors::FrameError>();
    for (name, value) in [("field", py.None()), ("line", py.None()), ("column", py.None())] {
        frame_error.setattr(name, value)?;
    }
    frame_error.setattr("message", "")?;
    Ok(())
}
