//! `appraise.Agent`: one agent on a profile, fed frame by frame (`feed`)
//! or a whole recording at once (`run`, in Rust with the GIL released),
//! ticking as `appraise run` ticks. And the settings and the run loop it
//! shares with `appraise.Crowd`.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard};

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use appraise_core::clock::DEFAULT_MAX_GAP;
use appraise_core::config::{ConfigError, MaxGap, Rate, SessionConfig};
use appraise_core::input::{FrameError, LineReader};
use appraise_core::model::Model;
use appraise_core::output::xml::Dialect;
use appraise_core::replay::{DEFAULT_RATE_HZ, Session, ahead};

use crate::convert::{self, Item, Source, Value};
use crate::errors::{self, FrameWarning};
use crate::profile::Profile;
use crate::tick::{Actions, Record, Tick};

/// The settings `Agent` and `Crowd` share, checked as `run` checks its
/// options.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings {
    pub(crate) rate: Rate,
    pub(crate) max_gap: MaxGap,
    pub(crate) actions: Actions,
}

impl Settings {
    pub(crate) fn new(rate: f64, max_gap: Option<f64>, dialect: &str, pretty: bool) -> PyResult<Settings> {
        // The core's checks and words, after the argument's name.
        let refused = |name: &str, e: ConfigError| PyValueError::new_err(format!("{name} {e}"));
        let rate = Rate::new(rate).map_err(|e| refused("rate", e))?;
        let max_gap = MaxGap::new(max_gap.unwrap_or(DEFAULT_MAX_GAP)).map_err(|e| refused("max_gap", e))?;
        let dialect = dialect.parse::<Dialect>().map_err(|e| refused("dialect", e))?;
        Ok(Settings {
            rate,
            max_gap,
            actions: Actions { dialect, pretty },
        })
    }

    /// A fresh session on `model` with these settings.
    pub(crate) fn session(&self, model: &Arc<Model>, seed: u64) -> Session {
        Session::new(
            model,
            SessionConfig {
                rate: self.rate,
                max_gap: self.max_gap,
                seed,
            },
        )
    }
}

/// One frame as handed to a session.
pub(crate) enum Frame<'a> {
    Line(&'a str),
    Pairs(&'a [(String, Value)]),
}

impl Frame<'_> {
    /// Tick `session` on this frame: `Ok(None)` for a blank line or a
    /// frame the clock passes over without a word (as `run` does), an
    /// error for a refused frame (the session is as it was).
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
            Ok(true) => {
                let resync = session.last_ticked().resync;
                Ok(Some(Record::of(
                    session.model(),
                    session.last(),
                    resync,
                    actions,
                    agent,
                )))
            }
            Ok(false) => Ok(None),
            Err(e) if e.quiet => Ok(None),
            Err(e) => Err(e),
        }
    }
}

/// A frame given to `feed`: a dict, or a JSON line.
pub(crate) enum Given {
    Line(String),
    Pairs(Vec<(String, Value)>),
}

impl Given {
    pub(crate) fn of(py: Python<'_>, frame: &Bound<'_, PyAny>) -> PyResult<Given> {
        if let Ok(d) = frame.cast::<PyDict>() {
            convert::pairs(d)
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

/// What a frame of a run gave: a tick (and its agent, in a crowd), or
/// nothing (a blank line, a frame passed over, an agent's end).
pub(crate) type Done = Option<(Record, Option<Arc<str>>)>;

/// A bad line of a run: its number and why.
pub(crate) enum Bad {
    Frame(u64, FrameError),
    Text(u64, String),
}

/// What a run did, before it is handed to Python.
#[derive(Default)]
pub(crate) struct Outcome {
    pub(crate) ticks: Vec<(Record, Option<Arc<str>>)>,
    /// Lines skipped (a run that is not strict).
    pub(crate) skipped: Vec<Bad>,
    /// The line that stopped a strict run.
    pub(crate) stopped: Option<Bad>,
    /// The recording could not be read.
    pub(crate) io: Option<std::io::Error>,
}

/// Keep what a line of a run gave: a tick, nothing, or a bad line (kept
/// as skipped, or as the end of a strict run). False when the run stops.
fn keep(out: &mut Outcome, strict: bool, given: Result<Done, Bad>) -> bool {
    match given {
        Ok(Some(t)) => out.ticks.push(t),
        Ok(None) => {}
        Err(b) if strict => {
            out.stopped = Some(b);
            return false;
        }
        Err(b) => out.skipped.push(b),
    }
    true
}

/// Run every frame of `source` through `step` (a line's number and its
/// frame), keeping the ticks; a bad line is skipped, or ends a strict
/// run. Runs without the GIL.
pub(crate) fn run_source(
    source: &Source,
    strict: bool,
    mut step: impl FnMut(Frame<'_>) -> Result<Done, FrameError>,
) -> Outcome {
    let mut out = Outcome::default();
    match source {
        Source::Path(path) => {
            let file = match File::open(path) {
                Ok(f) => f,
                Err(e) => {
                    out.io = Some(e);
                    return out;
                }
            };
            let mut lines = LineReader::new(BufReader::with_capacity(1 << 16, file));
            loop {
                let given = match lines.next_line() {
                    Ok(Some((n, Ok(text)))) => step(Frame::Line(text)).map_err(|e| Bad::Frame(n, e)),
                    Ok(Some((n, Err(e)))) => Err(Bad::Text(n, e.to_string())),
                    Ok(None) => break,
                    Err(e) => {
                        out.io = Some(e);
                        break;
                    }
                };
                if !keep(&mut out, strict, given) {
                    break;
                }
            }
        }
        Source::Items(items) => {
            for (n, item) in (1..).zip(items) {
                let given = match item {
                    Item::Line(l) => step(Frame::Line(l)),
                    Item::Pairs(Ok(p)) => step(Frame::Pairs(p)),
                    Item::Pairs(Err(e)) => Err(e.clone()),
                };
                if !keep(&mut out, strict, given.map_err(|e| Bad::Frame(n, e))) {
                    break;
                }
            }
        }
    }
    out
}

/// [`run_source`] on a recording file for one agent, with its lines read
/// and decoded on a second core (the core's `replay::ahead`, as `appraise
/// run` on a file does): the same admission and tick of each line, so the
/// same ticks.
fn run_path_ahead(path: &Path, strict: bool, session: &mut Session, actions: Actions) -> Outcome {
    let mut out = Outcome::default();
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) => {
            out.io = Some(e);
            return out;
        }
    };
    let lines = LineReader::new(BufReader::with_capacity(1 << 16, file));
    let channels = session.model().channels().len();
    let ahead = ahead::spawn(lines, session.decoder(), channels);
    for msg in ahead.batches.iter() {
        let batch = match msg {
            ahead::Msg::Batch(batch) => batch,
            ahead::Msg::End(None) => break,
            ahead::Msg::End(Some(e)) => {
                out.io = Some(e);
                break;
            }
        };
        for (n, decoded) in &batch.lines {
            let given = match decoded {
                ahead::Decoded::Blank => Ok(None),
                ahead::Decoded::BadLine(e) => Err(Bad::Text(*n, e.to_string())),
                ahead::Decoded::BadFrame(e) if e.quiet => Ok(None),
                ahead::Decoded::BadFrame(e) => Err(Bad::Frame(*n, (**e).clone())),
                ahead::Decoded::Frame { stamp, slots } => {
                    match session.feed_decoded(*stamp, batch.frame(*slots, channels)) {
                        Ok(_) => {
                            let resync = session.last_ticked().resync;
                            Ok(Some((
                                Record::of(session.model(), session.last(), resync, actions, None),
                                None,
                            )))
                        }
                        Err(e) if e.quiet => Ok(None),
                        Err(e) => Err(Bad::Frame(*n, e)),
                    }
                }
            };
            if !keep(&mut out, strict, given) {
                return out;
            }
        }
        // The decoder may have ended: then the batch is dropped.
        let _ = ahead.recycle.try_send(batch);
    }
    out
}

/// Whether a second core can decode ahead.
fn two_cores() -> bool {
    std::thread::available_parallelism().is_ok_and(|n| n.get() > 1)
}

/// A run's outcome in Python: its ticks, a `FrameWarning` per skipped
/// line, and the error that stopped it (a strict run's `FrameError`
/// carries the ticks before it in `.ticks`).
pub(crate) fn finish(py: Python<'_>, model: &Arc<Model>, source: &Source, outcome: Outcome) -> PyResult<Vec<Py<Tick>>> {
    let file = match source {
        Source::Path(p) => Some(p.display().to_string()),
        Source::Items(_) => None,
    };
    let file = file.as_deref();
    if let Some(e) = outcome.io {
        return Err(e.into());
    }
    let warnings = py.import("warnings")?;
    let category = py.get_type::<FrameWarning>();
    for b in &outcome.skipped {
        let text = match b {
            Bad::Frame(n, e) => format!("{}: {e}", errors::place(file, *n, e.column)),
            Bad::Text(n, e) => format!("{}: {e}", errors::place(file, *n, None)),
        };
        warnings.call_method1("warn", (text, &category, 2))?;
    }
    let ticks = outcome
        .ticks
        .into_iter()
        .map(|(record, agent)| Py::new(py, Tick::new(Arc::clone(model), record, agent)))
        .collect::<PyResult<Vec<_>>>()?;
    match outcome.stopped {
        None => Ok(ticks),
        Some(b) => {
            let err = match b {
                Bad::Frame(n, e) => errors::frame_error(py, &e, file, Some(n)),
                Bad::Text(n, e) => errors::line_error(py, e, file, n),
            };
            let _ = err.value(py).setattr("ticks", PyList::new(py, ticks)?);
            Err(err)
        }
    }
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
    session: Mutex<Session>,
}

impl Agent {
    fn session(&self) -> MutexGuard<'_, Session> {
        // A panic cannot leave a session half-ticked: a poisoned lock is
        // still a whole session.
        self.session.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl Agent {
    /// A fresh agent on `profile` (the embedded default when None).
    /// `seed` sets its behaviour choices; `rate` is the frame rate of
    /// frames without `t` (Hz); `max_gap` the largest accepted jump of `t`
    /// (seconds, as `run --max-gap`); `dialect` the actions' XML, `"bml"`
    /// or `"robin"`, indented when `pretty`.
    #[new]
    #[pyo3(signature = (profile=None, seed=0, *, rate=DEFAULT_RATE_HZ, max_gap=None, dialect="bml", pretty=false))]
    fn new(
        py: Python<'_>,
        profile: Option<Py<Profile>>,
        seed: u64,
        rate: f64,
        max_gap: Option<f64>,
        dialect: &str,
        pretty: bool,
    ) -> PyResult<Agent> {
        let settings = Settings::new(rate, max_gap, dialect, pretty)?;
        let profile = match profile {
            Some(p) => p,
            None => Py::new(py, Profile::new(py, None)?)?,
        };
        let model = Arc::clone(&profile.get().model);
        Ok(Agent {
            session: Mutex::new(settings.session(&model, seed)),
            profile,
            model,
            settings,
        })
    }

    /// The profile this agent runs on.
    #[getter]
    fn profile(&self, py: Python<'_>) -> Py<Profile> {
        self.profile.clone_ref(py)
    }

    /// Tick on one frame, a dict (`{"t": 0.1, "human_present": True}`) or
    /// a JSON line, as `appraise run` ticks on one line. Returns the tick,
    /// or None for a blank line or a frame passed over without a word. A
    /// bad frame raises `FrameError` and changes nothing.
    fn feed(&self, py: Python<'_>, frame: &Bound<'_, PyAny>) -> PyResult<Option<Py<Tick>>> {
        let given = Given::of(py, frame)?;
        let record = given
            .frame()
            .feed(&mut self.session(), self.settings.actions, None)
            .map_err(|e| errors::frame_error(py, &e, None, None))?;
        record
            .map(|r| Py::new(py, Tick::new(Arc::clone(&self.model), r, None)))
            .transpose()
    }

    /// Tick on a whole recording: a path to a JSON Lines file (str or
    /// os.PathLike), or an iterable of frames (dicts or JSON lines). The
    /// loop runs in Rust with the GIL released. A bad line is skipped with
    /// a `FrameWarning` worded as `run` reports it; with `strict=True` it
    /// raises `FrameError` (`.line`, and the ticks before it in `.ticks`).
    #[pyo3(signature = (source, *, strict=false))]
    fn run(&self, py: Python<'_>, source: &Bound<'_, PyAny>, strict: bool) -> PyResult<Vec<Py<Tick>>> {
        let source = Source::of(source)?;
        let actions = self.settings.actions;
        let outcome = py.detach(|| {
            let mut session = self.session();
            match &source {
                Source::Path(path) if two_cores() => run_path_ahead(path, strict, &mut session, actions),
                _ => run_source(&source, strict, |frame| {
                    Ok(frame.feed(&mut session, actions, None)?.map(|r| (r, None)))
                }),
            }
        });
        finish(py, &self.model, &source, outcome)
    }

    fn __repr__(&self) -> String {
        let s = self.session();
        let t = s.last();
        format!(
            "<Agent at tick {} t={}: {}>",
            t.tick,
            t.t,
            self.model.space().name(t.emotion.emotion)
        )
    }
}
