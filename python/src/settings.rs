//! What `appraise.Agent` and `appraise.Crowd` share: the settings, checked
//! by the core's constructors (`rate`, `max_gap`, `dialect`, `tick_rate`,
//! in the core's words after the argument's name) and a seed, and a frame
//! as handed to a session (a dict or a JSON line) with what feeding it came
//! to in Python.

use std::sync::Arc;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyString;

use appraise_core::clock::DEFAULT_MAX_GAP;
use appraise_core::config::{ConfigError, MaxGap, Rate, SessionConfig, TickRate};
use appraise_core::input::FrameError;
use appraise_core::model::Model;
use appraise_core::output::xml::Dialect;
use appraise_core::replay::Session;

use crate::convert::{self, Value};
use crate::errors;
use crate::record::Done;
use crate::tick::{Actions, Record, Tick};

/// The settings `Agent` and `Crowd` share, checked as `run` checks its
/// options.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings {
    pub(crate) rate: Rate,
    pub(crate) max_gap: MaxGap,
    pub(crate) actions: Actions,
    /// Whether each tick carries its explanation (`run --why`).
    pub(crate) why: bool,
    /// Ticks a second on held percepts (`run --tick-rate`), or one tick
    /// a frame.
    pub(crate) tick_rate: Option<TickRate>,
    /// Where a frame's time comes from (`run --clock`).
    pub(crate) clock: ClockKind,
}

/// A setting refused by the core's check, said after the argument's name.
fn refused(name: &str, e: ConfigError) -> PyErr {
    PyValueError::new_err(format!("{name} {e}"))
}

impl Settings {
    pub(crate) fn new(rate: f64, max_gap: Option<f64>, dialect: &str, pretty: bool, why: bool) -> PyResult<Settings> {
        // The core's checks and words, after the argument's name.
        let rate = Rate::new(rate).map_err(|e| refused("rate", e))?;
        let max_gap = MaxGap::new(max_gap.unwrap_or(DEFAULT_MAX_GAP)).map_err(|e| refused("max_gap", e))?;
        let dialect = dialect.parse::<Dialect>().map_err(|e| refused("dialect", e))?;
        Ok(Settings {
            rate,
            max_gap,
            actions: Actions { dialect, pretty },
            why,
            tick_rate: None,
            clock: ClockKind::Frames,
        })
    }

    /// These settings in a live mode: `tick_rate` ticks a second (checked
    /// as `run --tick-rate`), time from `clock`.
    pub(crate) fn live(mut self, tick_rate: Option<f64>, clock: &str) -> PyResult<Settings> {
        self.tick_rate = tick_rate
            .map(TickRate::new)
            .transpose()
            .map_err(|e| refused("tick_rate", e))?;
        self.clock = ClockKind::of(clock)?;
        Ok(self)
    }

    /// A fresh session on `model` with these settings.
    pub(crate) fn session(&self, model: &Arc<Model>, seed: u64) -> Session {
        // At a tick rate, ticks come at that rate (as `run --tick-rate`).
        let config = SessionConfig {
            rate: self.tick_rate.map_or(self.rate, Rate::from),
            max_gap: self.max_gap,
            seed,
        };
        let session = Session::new(model, config);
        if self.why { session.explaining() } else { session }
    }

    pub(crate) fn dialect(&self) -> &'static str {
        match self.actions.dialect {
            Dialect::Bml => "bml",
            Dialect::Robin => "robin",
        }
    }
}

/// A seed from Python: an int in [0, 2**64), refused by name otherwise.
pub(crate) fn seed_of(seed: &Bound<'_, PyAny>) -> PyResult<u64> {
    seed.extract::<u64>().map_err(|_| {
        let shown = seed.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
        let words = format!("seed must be an int in [0, 2**64), not {shown}");
        if seed.hasattr("__index__").unwrap_or(false) {
            pyo3::exceptions::PyOverflowError::new_err(words)
        } else {
            PyTypeError::new_err(words)
        }
    })
}

/// One frame as handed to a session.
pub(crate) enum Frame<'a> {
    Line(&'a str),
    Pairs(&'a [(String, Value)]),
}

impl Frame<'_> {
    /// Tick `session` on this frame: `Ok(None)` for a blank line or a
    /// frame the clock passes over without a word (as `run` does), an
    /// error for a refused frame (the session is as it was) or for the
    /// first frame of a run the clock passes over (`passed_over`).
    pub(crate) fn feed(
        &self,
        session: &mut Session,
        actions: Actions,
        agent: Option<&str>,
    ) -> Result<Option<Record>, FrameError> {
        let ticked = match self {
            Frame::Line(line) => session.feed(line).map(|t| t.is_some()),
            Frame::Pairs(pairs) => session
                .feed_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.raw())))
                .map(|_| true),
        };
        match ticked {
            Ok(true) => Ok(Some(Record::of(session, actions, agent))),
            Ok(false) => Ok(None),
            Err(e) if e.quiet => Ok(None),
            Err(e) => Err(e),
        }
    }
}

/// A frame given to `feed`: a dict (or any mapping), or a JSON line.
pub(crate) enum Given {
    Line(String),
    Pairs(Vec<(String, Value)>),
}

impl Given {
    pub(crate) fn of(py: Python<'_>, frame: &Bound<'_, PyAny>) -> PyResult<Given> {
        if let Some(pairs) = convert::frame_pairs(frame)? {
            pairs
                .map(Given::Pairs)
                .map_err(|e| errors::frame_error(py, &e, None, None))
        } else if let Ok(s) = frame.cast::<PyString>() {
            Ok(Given::Line(s.to_cow()?.into_owned()))
        } else {
            Err(PyTypeError::new_err("a frame is a dict or a JSON line (str)"))
        }
    }

    pub(crate) fn frame(&self) -> Frame<'_> {
        match self {
            Given::Line(l) => Frame::Line(l),
            Given::Pairs(p) => Frame::Pairs(p),
        }
    }
}

/// What a fed frame came to, in Python: its tick; None for a blank line
/// or a frame the clock passed over (the first of a run with a
/// `FrameWarning`, as `run` reports it); a `FrameError` for a refused
/// frame, which changed nothing.
pub(crate) fn fed(py: Python<'_>, model: &Arc<Model>, done: Result<Done, FrameError>) -> PyResult<Option<Py<Tick>>> {
    match done {
        Ok(Some((r, agent))) => Ok(Some(Py::new(py, Tick::new(Arc::clone(model), r, agent))?)),
        Ok(None) => Ok(None),
        Err(e) if e.passed_over => {
            errors::warn(py, &e.to_string())?;
            Ok(None)
        }
        Err(e) => Err(errors::frame_error(py, &e, None, None)),
    }
}

/// Where a frame's time comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ClockKind {
    /// The frame's `t` (or its place in the stream).
    Frames,
    /// The wall clock, from when the agent started.
    Wall,
}

impl ClockKind {
    pub(crate) fn of(name: &str) -> PyResult<ClockKind> {
        match name {
            "frames" => Ok(ClockKind::Frames),
            "wall" => Ok(ClockKind::Wall),
            other => Err(PyValueError::new_err(format!(
                "clock is \"frames\" (a frame's `t`) or \"wall\" (the wall clock), not {other:?}"
            ))),
        }
    }

    pub(crate) fn name(self) -> &'static str {
        match self {
            ClockKind::Frames => "frames",
            ClockKind::Wall => "wall",
        }
    }
}
