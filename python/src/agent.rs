//! `appraise.Agent`: one agent on a profile, fed frame by frame (`feed`)
//! or a whole recording at once (`run`, in Rust with the GIL released),
//! ticking as `appraise run` ticks. And the settings and the frame it
//! shares with `appraise.Crowd`.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use appraise_core::config::TickRate;
use appraise_core::model::Model;
use appraise_core::replay::{DEFAULT_RATE_HZ, Session};

use crate::columns;
use crate::convert::Source;
use crate::errors;
use crate::gil;
use crate::live;
use crate::profile::Profile;
use crate::run::{Outcome, finish, run_path_ahead, run_source, two_cores};
use crate::settings::ClockKind;
use crate::stream::Run;
use crate::tick::{Actions, Record, Tick};

pub(crate) use crate::settings::{Frame, Given, Settings, fed, seed_of};

/// An agent's session, whether it has ticked yet, and when it started
/// (the wall clock's zero).
pub(crate) struct Live {
    session: Session,
    ticked: bool,
    started: Instant,
}

/// One agent: its own state (motives, arousal, valence, clock, seed) on a
/// shared profile. `feed` ticks one frame as one line of `appraise run`;
/// `run` ticks a whole recording. Same profile, frames and seed: the same
/// ticks as the command line, number for number.
#[pyclass(frozen, module = "appraise")]
pub struct Agent {
    profile: Py<Profile>,
    model: Arc<Model>,
    settings: Settings,
    seed: u64,
    live: Mutex<Live>,
}

impl Agent {
    pub(crate) fn model_arc(&self) -> Arc<Model> {
        Arc::clone(&self.model)
    }

    /// Run `f` on the agent's session, from code without the GIL.
    pub(crate) fn with_session(&self, f: impl FnOnce(&mut Session, Actions) -> Outcome) -> Outcome {
        let mut live = self.live.lock().unwrap_or_else(|e| e.into_inner());
        let out = f(&mut live.session, self.settings.actions);
        live.ticked |= !out.ticks.is_empty();
        out
    }

    fn live(&self, py: Python<'_>) -> std::sync::MutexGuard<'_, Live> {
        gil::lock(py, &self.live)
    }

    /// Refused unless the agent ticks at a fixed rate.
    fn at_tick_rate(&self) -> PyResult<()> {
        match self.settings.tick_rate {
            Some(_) => Ok(()),
            None => Err(PyValueError::new_err(
                "this agent ticks once a frame: `update`, `advance` and `finish` need Agent(tick_rate=HZ)",
            )),
        }
    }

    /// Tick objects of the records of a live call (at most the core's
    /// `MAX_CATCH_UP` at once).
    fn ticks_of(&self, py: Python<'_>, records: Vec<Record>) -> PyResult<Vec<Py<Tick>>> {
        records
            .into_iter()
            .map(|r| Py::new(py, Tick::new(Arc::clone(&self.model), r, None)))
            .collect()
    }

    /// The last tick, rebuilt from the session (None before the first).
    fn last_tick(&self, py: Python<'_>) -> Option<Record> {
        let live = self.live(py);
        live.ticked
            .then(|| Record::of(&live.session, self.settings.actions, None))
    }
}

#[pymethods]
impl Agent {
    /// A fresh agent on `profile` (the embedded default when None).
    /// `seed` sets its behaviour choices; `rate` is the frame rate of
    /// frames without `t` (Hz, 10 by default); `max_gap` the largest
    /// accepted jump of `t` (seconds, 30 by default); `dialect` the
    /// actions' XML, `"bml"` or `"robin"`, indented when `pretty`; with
    /// `why` each tick carries its explanation (`Tick.why`, as `run --why`).
    /// The live modes: with `tick_rate` (Hz) the agent ticks at that rate
    /// on held percepts, each frame an update (`update`, `advance`,
    /// `finish`; `run --tick-rate`); with `clock="wall"` a frame's time is
    /// the wall clock since the agent started, not its `t` (`run --clock
    /// wall`).
    #[new]
    #[pyo3(signature = (profile=None, seed=0, *, rate=DEFAULT_RATE_HZ, max_gap=None, dialect="bml", pretty=false, why=false, tick_rate=None, clock="frames"), text_signature = "(profile=None, seed=0, *, rate=10.0, max_gap=None, dialect='bml', pretty=False, why=False, tick_rate=None, clock='frames')")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        profile: Option<Py<Profile>>,
        #[pyo3(from_py_with = seed_of)] seed: u64,
        rate: f64,
        max_gap: Option<f64>,
        dialect: &str,
        pretty: bool,
        why: bool,
        tick_rate: Option<f64>,
        clock: &str,
    ) -> PyResult<Agent> {
        let settings = Settings::new(rate, max_gap, dialect, pretty, why)?.live(tick_rate, clock)?;
        let profile = match profile {
            Some(p) => p,
            None => Py::new(py, Profile::new(py, None)?)?,
        };
        let model = Arc::clone(&profile.get().model);
        Ok(Agent {
            live: Mutex::new(Live {
                session: settings.session(&model, seed),
                ticked: false,
                started: Instant::now(),
            }),
            profile,
            model,
            settings,
            seed,
        })
    }

    /// The profile this agent runs on.
    #[getter]
    fn profile(&self, py: Python<'_>) -> Py<Profile> {
        self.profile.clone_ref(py)
    }

    /// The seed of its behaviour choices.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The frame rate of frames without `t`, Hz.
    #[getter]
    fn rate(&self) -> f64 {
        self.settings.rate.hz()
    }

    /// The largest accepted jump of `t`, seconds.
    #[getter]
    fn max_gap(&self) -> f64 {
        self.settings.max_gap.seconds()
    }

    /// The actions' XML dialect, `"bml"` or `"robin"`.
    #[getter]
    fn dialect(&self) -> &'static str {
        self.settings.dialect()
    }

    /// Whether the actions' XML is indented.
    #[getter]
    fn pretty(&self) -> bool {
        self.settings.actions.pretty
    }

    /// Whether each tick carries its explanation.
    #[getter]
    fn why(&self) -> bool {
        self.settings.why
    }

    /// Ticks a second on held percepts, or None (a tick a frame).
    #[getter]
    fn tick_rate(&self) -> Option<f64> {
        self.settings.tick_rate.map(TickRate::hz)
    }

    /// Where a frame's time comes from: `"frames"` or `"wall"`.
    #[getter]
    fn clock(&self) -> &'static str {
        self.settings.clock.name()
    }

    /// At a tick rate: merge a frame (a mapping or a JSON line) into the
    /// held percepts at its `t` (or the wall clock's now); the ticks due
    /// before it run first and are returned. A refused frame raises
    /// `FrameError` and changes nothing.
    fn update(&self, py: Python<'_>, frame: &Bound<'_, PyAny>) -> PyResult<Vec<Py<Tick>>> {
        self.at_tick_rate()?;
        let given = Given::of(py, frame)?;
        let done = {
            let mut live = self.live(py);
            let now = (self.settings.clock == ClockKind::Wall).then(|| live::since(live.started));
            let done = live::update(&mut live.session, &given.frame(), now, self.settings.actions);
            live.ticked |= done.as_ref().is_ok_and(|t| !t.is_empty());
            done
        };
        match done {
            Ok(records) => self.ticks_of(py, records),
            Err(e) if e.passed_over => {
                errors::warn(py, &e.to_string())?;
                Ok(Vec::new())
            }
            Err(e) => Err(errors::frame_error(py, &e, None, None)),
        }
    }

    /// At a tick rate: run the ticks due up to engine time `now` (seconds;
    /// by default the wall clock's now, with `clock="wall"`), and return
    /// them: a robot ticks on, perceiving or not.
    #[pyo3(signature = (now=None))]
    fn advance(&self, py: Python<'_>, now: Option<f64>) -> PyResult<Vec<Py<Tick>>> {
        self.at_tick_rate()?;
        let records = {
            let mut live = self.live(py);
            let now = match (now, self.settings.clock) {
                (Some(now), _) => now,
                (None, ClockKind::Wall) => live::since(live.started),
                (None, ClockKind::Frames) => {
                    return Err(PyValueError::new_err(
                        "advance(now) needs the engine time `now` (or an agent with clock=\"wall\")",
                    ));
                }
            };
            let records = live::advance(&mut live.session, Some(now), self.settings.actions);
            live.ticked |= !records.is_empty();
            records
        };
        self.ticks_of(py, records)
    }

    /// At a tick rate, at the end of a recording: one last tick if
    /// updates came after the last one, so that every update is seen.
    fn finish(&self, py: Python<'_>) -> PyResult<Vec<Py<Tick>>> {
        self.at_tick_rate()?;
        let records = {
            let mut live = self.live(py);
            let records = live::advance(&mut live.session, None, self.settings.actions);
            live.ticked |= !records.is_empty();
            records
        };
        self.ticks_of(py, records)
    }

    /// The last tick (its `resync` is False), without feeding the agent;
    /// None before the first.
    #[getter]
    fn last(&self, py: Python<'_>) -> PyResult<Option<Py<Tick>>> {
        self.last_tick(py)
            .map(|r| Py::new(py, Tick::new(Arc::clone(&self.model), r, None)))
            .transpose()
    }

    /// The mood after the last tick (`Tick.mood`), without feeding the
    /// agent; None before the first tick or without a mood.
    #[getter]
    fn mood<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match self.last(py)? {
            Some(t) => Ok(Some(t.bind(py).getattr("mood")?).filter(|m| !m.is_none())),
            None => Ok(None),
        }
    }

    /// Tick on one frame, a dict (`{"t": 0.1, "human_present": True}`),
    /// any other mapping, or a JSON line, as `appraise run` ticks on one
    /// line. Returns the tick, or None: for a blank line, and for a frame
    /// the clock passes over (its `t` off the timeline: earlier than the
    /// last, or past `max_gap`; the first of such a run also warns with a
    /// `FrameWarning`, and 3 in a row on a new clock resynchronise). A
    /// refused frame raises `FrameError` and changes nothing, the clock
    /// included.
    fn feed(&self, py: Python<'_>, frame: &Bound<'_, PyAny>) -> PyResult<Option<Py<Tick>>> {
        if self.settings.tick_rate.is_some() {
            return Err(PyValueError::new_err(
                "this agent ticks at a fixed rate (tick_rate): give it frames with `update(frame)`",
            ));
        }
        let given = Given::of(py, frame)?;
        let done = {
            let mut live = self.live(py);
            let done = match self.settings.clock {
                ClockKind::Frames => given.frame().feed(&mut live.session, self.settings.actions, None),
                ClockKind::Wall => {
                    let now = live::since(live.started);
                    live::feed_at(&mut live.session, &given.frame(), now, self.settings.actions)
                }
            };
            live.ticked |= matches!(done, Ok(Some(_)));
            done.map(|r| r.map(|r| (r, None)))
        };
        fed(py, &self.model, done)
    }

    /// Tick on a whole recording: a path to a JSON Lines file (str or
    /// os.PathLike), or an iterable of frames (dicts or JSON lines). The
    /// loop runs in Rust with the GIL released. A bad line is skipped with
    /// a `FrameWarning` worded as `run` reports it; with `strict=True` it
    /// raises `FrameError` (`.line`, and the ticks before it in `.ticks`).
    /// Ctrl-C stops it within a few milliseconds: the `KeyboardInterrupt`
    /// carries the ticks made in `.ticks`, and the agent is at the last.
    /// With `columns=True` it returns `to_columns` of the ticks, without
    /// making a Tick of each.
    #[pyo3(signature = (source, *, strict=false, columns=false))]
    fn run(&self, py: Python<'_>, source: &Bound<'_, PyAny>, strict: bool, columns: bool) -> PyResult<Py<PyAny>> {
        let source = Source::of(source)?;
        let actions = self.settings.actions;
        let (tick_rate, clock) = (self.settings.tick_rate, self.settings.clock);
        if tick_rate.is_some() && clock == ClockKind::Wall {
            return Err(PyValueError::new_err(
                "clock=\"wall\" with tick_rate ticks in real time: feed it with `update` as frames come, not with `run`",
            ));
        }
        let mut outcome = py.detach(|| {
            let mut live = self.live.lock().unwrap_or_else(|e| e.into_inner());
            let started = live.started;
            let session = &mut live.session;
            let out = match (&source, tick_rate, clock) {
                (Source::Path(path), None, ClockKind::Frames) if two_cores() => {
                    run_path_ahead(path, strict, session, actions)
                }
                (_, None, ClockKind::Frames) => run_source(&source, strict, |frame| {
                    Ok(frame.feed(session, actions, None)?.map(|r| (r, None)))
                }),
                (_, None, ClockKind::Wall) => run_source(&source, strict, |frame| {
                    Ok(live::feed_at(session, &frame, live::since(started), actions)?.map(|r| (r, None)))
                }),
                (_, Some(_), _) => {
                    // Updates give any number of ticks: kept in order here.
                    let mut held = Vec::new();
                    let mut out = run_source(&source, strict, |frame| {
                        held.extend(
                            live::update(session, &frame, None, actions)?
                                .into_iter()
                                .map(|r| (r, None)),
                        );
                        Ok(None)
                    });
                    if out.stopped.is_none() && out.io.is_none() && out.interrupted.is_none() {
                        held.extend(live::advance(session, None, actions).into_iter().map(|r| (r, None)));
                    }
                    out.ticks = held;
                    out
                }
            };
            live.ticked |= !out.ticks.is_empty();
            out
        });
        if columns {
            let records = std::mem::take(&mut outcome.ticks);
            finish(py, &self.model, &source, outcome)?;
            return columns::of_records(py, &self.model, records.iter().map(|(r, a)| (r, a.as_deref())));
        }
        Ok(finish(py, &self.model, &source, outcome)?
            .into_pyobject(py)?
            .into_any()
            .unbind())
    }

    /// Tick on a recording as `run` does, a chunk (16,384 frames) at a
    /// time: an iterator of the ticks, for a recording whose ticks do not
    /// fit in memory at once. Bad lines warn as each chunk is read; with
    /// `strict=True` the bad line raises after the ticks before it.
    #[pyo3(signature = (source, *, strict=false))]
    fn iter_run(slf: &Bound<'_, Self>, source: &Bound<'_, PyAny>, strict: bool) -> PyResult<Run> {
        Run::new(slf.py(), slf.clone().unbind(), source, strict)
    }

    /// Start the session over: the agent as it was made (same profile,
    /// seed and settings), its clock included.
    fn reset(&self, py: Python<'_>) {
        let fresh = self.settings.session(&self.model, self.seed);
        let mut live = self.live(py);
        live.session = fresh;
        live.ticked = false;
        live.started = Instant::now();
    }

    /// A copy of the agent as it is now, going on apart from it (a what-if
    /// branch): the same state, clock, seed and settings.
    fn copy(&self, py: Python<'_>) -> Agent {
        let live = self.live(py);
        Agent {
            profile: self.profile.clone_ref(py),
            model: Arc::clone(&self.model),
            settings: self.settings,
            seed: self.seed,
            live: Mutex::new(Live {
                session: live.session.clone(),
                ticked: live.ticked,
                started: live.started,
            }),
        }
    }

    /// An agent does not pickle (its profile does not travel): say what
    /// to do instead.
    fn __reduce__(&self) -> PyResult<()> {
        Err(PyTypeError::new_err(
            "an Agent does not pickle: make one in each process (same profile and seed: the same ticks), \
             or branch one here with `agent.copy()`",
        ))
    }

    fn __copy__(&self, py: Python<'_>) -> Agent {
        self.copy(py)
    }

    /// A deep copy is a copy: the profile is shared, as it is immutable.
    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> Agent {
        self.copy(py)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let live = self.live(py);
        let t = live.session.last();
        format!(
            "<Agent at tick {} t={}: {}>",
            t.tick,
            t.t,
            self.model.space().name(t.emotion.emotion)
        )
    }
}
