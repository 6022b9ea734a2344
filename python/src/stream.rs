//! `Agent.iter_run`: a recording ticked a chunk at a time, for one that
//! does not fit in memory as ticks. Each chunk (16,384 lines or frames)
//! runs with the GIL released, as `run` does; its ticks are handed out
//! one by one, its bad lines warned about when it is read, and a strict
//! run's bad line raises after the ticks before it.

use std::collections::VecDeque;
use std::io::BufReader;
use std::path::PathBuf;
use std::sync::Mutex;

use pyo3::prelude::*;
use pyo3::types::{PyIterator, PyList};

use appraise_core::input::LineReader;

use crate::agent::Agent;
use crate::convert::{Item, Source};
use crate::gil::{self, CHUNK};
use crate::run::{self, Bad, Lines, Outcome, finish};
use crate::tick::Tick;

/// Where the frames come from.
enum Input {
    /// A recording file, being read.
    File(PathBuf, Box<Lines>),
    /// An iterable of frames, and the number of the next.
    Items(Py<PyIterator>, u64),
    /// Read to its end (or stopped).
    Done,
}

/// What is left to hand out.
struct State {
    input: Input,
    ready: VecDeque<Py<Tick>>,
    /// The error to raise once the ticks before it are handed out.
    error: Option<PyErr>,
}

/// A run in progress (`Agent.iter_run`): iterate it for the ticks.
#[pyclass(module = "appraise")]
pub struct Run {
    agent: Py<Agent>,
    strict: bool,
    state: Mutex<State>,
}

impl Run {
    pub(crate) fn new(py: Python<'_>, agent: Py<Agent>, source: &Bound<'_, PyAny>, strict: bool) -> PyResult<Run> {
        let input = match Source::path_of(source)? {
            Some(path) => match run::open(&path) {
                Ok(file) => Input::File(path, Box::new(LineReader::new(BufReader::with_capacity(1 << 16, file)))),
                Err(e) => {
                    let mut outcome = Outcome::default();
                    outcome.io = Some(e);
                    let model = agent.get().model_arc();
                    return Err(finish(py, &model, &Source::Path(path), outcome)
                        .err()
                        .unwrap_or_else(|| pyo3::exceptions::PyOSError::new_err("cannot open the recording")));
                }
            },
            None => Input::Items(source.try_iter()?.unbind(), 1),
        };
        Ok(Run {
            agent,
            strict,
            state: Mutex::new(State {
                input,
                ready: VecDeque::new(),
                error: None,
            }),
        })
    }

    /// Run the next chunk: its ticks made ready, its error kept.
    fn chunk(&self, py: Python<'_>, state: &mut State) -> PyResult<()> {
        let agent = self.agent.get();
        let model = agent.model_arc();
        let strict = self.strict;
        let (outcome, source, ended) = match &mut state.input {
            Input::Done => return Ok(()),
            Input::File(path, lines) => {
                let lines = &mut **lines;
                let mut ended = false;
                let out = py.detach(|| {
                    agent.with_session(|session, actions| {
                        let mut out = Outcome::default();
                        ended = run::run_lines(
                            lines,
                            CHUNK,
                            strict,
                            |frame| Ok(frame.feed(session, actions, None)?.map(|r| (r, None))),
                            &mut out,
                        );
                        out
                    })
                });
                (out, Source::Path(path.clone()), ended)
            }
            Input::Items(iter, next) => {
                let mut items = Vec::with_capacity(CHUNK);
                let iter = iter.bind(py);
                for item in iter.clone().take(CHUNK) {
                    items.push(Item::of(&item?)?);
                }
                let ended = items.len() < CHUNK;
                let first = *next;
                *next += items.len() as u64;
                let out = py.detach(|| {
                    agent.with_session(|session, actions| {
                        let mut out = Outcome::default();
                        for (n, item) in (first..).zip(&items) {
                            let given = match item {
                                Item::Line(l) => crate::agent::Frame::Line(l).feed(session, actions, None),
                                Item::Pairs(Ok(p)) => crate::agent::Frame::Pairs(p).feed(session, actions, None),
                                Item::Pairs(Err(e)) => Err(e.clone()),
                            };
                            let given = given.map(|r| r.map(|r| (r, None))).map_err(|e| Bad::Frame(n, e));
                            if !out.keep(strict, given) {
                                return out;
                            }
                        }
                        out
                    })
                });
                (out, Source::Items(Vec::new()), ended)
            }
        };
        let stops = outcome.stopped.is_some() || outcome.io.is_some() || outcome.interrupted.is_some();
        if ended || stops {
            state.input = Input::Done;
        }
        match finish(py, &model, &source, outcome) {
            Ok(ticks) => state.ready.extend(ticks),
            Err(e) => {
                // The ticks before the error are handed out first.
                if let Ok(ticks) = e.value(py).getattr("ticks") {
                    if let Ok(list) = ticks.cast::<PyList>() {
                        state.ready.extend(
                            list.iter()
                                .filter_map(|t| t.cast_into::<Tick>().ok().map(Bound::unbind)),
                        );
                    }
                    let _ = e.value(py).setattr("ticks", PyList::empty(py));
                }
                state.input = Input::Done;
                state.error = Some(e);
            }
        }
        Ok(())
    }
}

#[pymethods]
impl Run {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__(&self, py: Python<'_>) -> PyResult<Option<Py<Tick>>> {
        let mut state = gil::lock(py, &self.state);
        loop {
            if let Some(t) = state.ready.pop_front() {
                return Ok(Some(t));
            }
            if let Some(e) = state.error.take() {
                return Err(e);
            }
            if matches!(state.input, Input::Done) {
                return Ok(None);
            }
            self.chunk(py, &mut state)?;
        }
    }
}
