//! The run loop `Agent.run` and `Crowd.run` share: a recording (a file,
//! or frames taken out of Python) ticked with the GIL released, looking
//! at Python's signals now and then, and its outcome handed to Python: the
//! ticks (built a chunk at a time), a `FrameWarning` per skipped line, the
//! error that stopped it.

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyList;

use appraise_core::input::{FrameError, LineReader};
use appraise_core::model::Model;
use appraise_core::replay::{Session, ahead};

use crate::convert::{Item, Source};
use crate::errors;
use crate::gil::{self, CHUNK};
use crate::settings::Frame;
use crate::tick::{Actions, Record, Tick};

pub(crate) use crate::record::Done;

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
    /// The recording could not be opened or read: why, and what was done.
    pub(crate) io: Option<(std::io::Error, &'static str)>,
    /// A signal's exception (Ctrl-C) that stopped the run.
    pub(crate) interrupted: Option<PyErr>,
    /// Lines (or frames) gone through.
    lines: usize,
}

impl Outcome {
    /// Keep what a line of a run gave: a tick, nothing, or a bad line
    /// (kept as skipped, or as the end of a strict run). False when the
    /// run stops: a strict run's bad line, or a signal.
    pub(crate) fn keep(&mut self, strict: bool, given: Result<Done, Bad>) -> bool {
        match given {
            Ok(Some(t)) => self.ticks.push(t),
            Ok(None) => {}
            Err(b) if strict => {
                self.stopped = Some(b);
                return false;
            }
            Err(b) => self.skipped.push(b),
        }
        self.look_at_signals()
    }

    /// Every `SIGNALS_EVERY` lines, whether a signal came (then the run stops).
    fn look_at_signals(&mut self) -> bool {
        self.lines += 1;
        if self.lines % gil::SIGNALS_EVERY == 0 {
            self.interrupted = gil::interrupted();
        }
        self.interrupted.is_none()
    }
}

/// Open a recording: a directory is refused before it is read.
pub(crate) fn open(path: &Path) -> Result<File, (std::io::Error, &'static str)> {
    if path.is_dir() {
        let e = std::io::Error::new(std::io::ErrorKind::IsADirectory, "a directory, not a file of frames");
        return Err((e, "is"));
    }
    File::open(path).map_err(|e| (e, "cannot open"))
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
            let file = match open(path) {
                Ok(f) => f,
                Err(e) => {
                    out.io = Some(e);
                    return out;
                }
            };
            let mut lines = LineReader::new(BufReader::with_capacity(1 << 16, file));
            run_lines(&mut lines, usize::MAX, strict, &mut step, &mut out);
        }
        Source::Items(items) => {
            for (n, item) in (1..).zip(items) {
                let given = match item {
                    Item::Line(l) => step(Frame::Line(l)),
                    Item::Pairs(Ok(p)) => step(Frame::Pairs(p)),
                    Item::Pairs(Err(e)) => Err(e.clone()),
                };
                if !out.keep(strict, given.map_err(|e| Bad::Frame(n, e))) {
                    break;
                }
            }
        }
    }
    out
}

/// The lines of a recording, read as a run reads them.
pub(crate) type Lines = LineReader<BufReader<File>>;

/// Run up to `limit` lines of `lines` through `step`, into `out`. True
/// when the recording ended or the run stopped; false when there may be
/// more.
pub(crate) fn run_lines(
    lines: &mut Lines,
    limit: usize,
    strict: bool,
    mut step: impl FnMut(Frame<'_>) -> Result<Done, FrameError>,
    out: &mut Outcome,
) -> bool {
    for _ in 0..limit {
        let given = match lines.next_line() {
            Ok(Some((n, Ok(text)))) => step(Frame::Line(text)).map_err(|e| Bad::Frame(n, e)),
            Ok(Some((n, Err(e)))) => Err(Bad::Text(n, e.to_string())),
            Ok(None) => return true,
            Err(e) => {
                out.io = Some((e, "cannot read"));
                return true;
            }
        };
        if !out.keep(strict, given) {
            return true;
        }
    }
    false
}

/// [`run_source`] on a recording file for one agent, with its lines read
/// and decoded on a second core (the core's `replay::ahead`, as `appraise
/// run` on a file does): the same admission and tick of each line, so the
/// same ticks.
pub(crate) fn run_path_ahead(path: &Path, strict: bool, session: &mut Session, actions: Actions) -> Outcome {
    let mut out = Outcome::default();
    let file = match open(path) {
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
                out.io = Some((e, "cannot read"));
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
                        Ok(_) => Ok(Some((Record::of(session, actions, None), None))),
                        Err(e) if e.quiet => Ok(None),
                        Err(e) => Err(Bad::Frame(*n, e)),
                    }
                }
            };
            if !out.keep(strict, given) {
                return out;
            }
        }
        // The decoder may have ended: then the batch is dropped.
        let _ = ahead.recycle.try_send(batch);
    }
    out
}

/// Whether a second core can decode ahead.
pub(crate) fn two_cores() -> bool {
    std::thread::available_parallelism().is_ok_and(|n| n.get() > 1)
}

/// The `OSError` of a recording that cannot be read, as `run` words it,
/// with its errno and path (`FileNotFoundError`, `IsADirectoryError`, ...:
/// Python picks the class from the errno).
fn os_error(py: Python<'_>, e: &std::io::Error, what: &str, path: &Path) -> PyErr {
    let errno = e.raw_os_error().or_else(|| {
        let name = match e.kind() {
            std::io::ErrorKind::IsADirectory => "EISDIR",
            _ => return None,
        };
        py.import("errno").ok()?.getattr(name).ok()?.extract().ok()
    });
    // The OS's words without Rust's "(os error 2)": the errno says it.
    let words = e.to_string();
    let words = words.split(" (os error").next().unwrap_or_default();
    let mut strerror = match what {
        "is" => format!("the recording is {words}"),
        _ => format!("{what} the recording: {words}"),
    };
    if path.to_str().is_some_and(|p| p.trim_start().starts_with('{')) {
        strerror.push_str(" (a str is a path: feed a JSON line with `feed(line)`, or run a list of lines)");
    }
    match errno {
        Some(n) => PyOSError::new_err((n, strerror, path.display().to_string())),
        None => PyOSError::new_err(format!("{strerror}: {}", path.display())),
    }
}

/// Why building ticks stopped, and the ticks built before.
type Stopped = (PyErr, Vec<Py<Tick>>);

/// Tick objects from records, a chunk at a time with a chance for other
/// threads (and a look at signals) between two chunks. On a signal, its
/// exception and the ticks built before it.
fn ticks_of(
    py: Python<'_>,
    model: &Arc<Model>,
    records: Vec<(Record, Option<Arc<str>>)>,
) -> Result<Vec<Py<Tick>>, Stopped> {
    let mut ticks = Vec::with_capacity(records.len());
    for (i, (record, agent)) in records.into_iter().enumerate() {
        if i % CHUNK == CHUNK - 1 {
            if let Err(e) = gil::breathe(py) {
                return Err((e, ticks));
            }
        }
        match Py::new(py, Tick::new(Arc::clone(model), record, agent)) {
            Ok(t) => ticks.push(t),
            Err(e) => return Err((e, ticks)),
        }
    }
    Ok(ticks)
}

/// An exception carrying the ticks made before it in `.ticks`.
fn with_ticks(py: Python<'_>, err: PyErr, ticks: Vec<Py<Tick>>) -> PyErr {
    if let Ok(list) = PyList::new(py, ticks) {
        let _ = err.value(py).setattr("ticks", list);
    }
    err
}

/// A run's outcome in Python: its ticks, a `FrameWarning` per skipped
/// line, and the error that stopped it: a strict run's `FrameError`, or a
/// signal's (Ctrl-C), carrying the ticks made before it in `.ticks`.
pub(crate) fn finish(py: Python<'_>, model: &Arc<Model>, source: &Source, outcome: Outcome) -> PyResult<Vec<Py<Tick>>> {
    let path: Option<PathBuf> = match source {
        Source::Path(p) => Some(p.clone()),
        Source::Items(_) => None,
    };
    if let (Some((e, what)), Some(path)) = (&outcome.io, &path) {
        return Err(os_error(py, e, what, path));
    }
    let file = path.as_ref().map(|p| p.display().to_string());
    let file = file.as_deref();
    for b in &outcome.skipped {
        let text = match b {
            Bad::Frame(n, e) => format!("{}: {e}", errors::place(file, *n, e.column)),
            Bad::Text(n, e) => format!("{}: {e}", errors::place(file, *n, None)),
        };
        errors::warn(py, &text)?;
    }
    let ticks = match ticks_of(py, model, outcome.ticks) {
        Ok(ticks) => ticks,
        Err((e, ticks)) => return Err(with_ticks(py, e, ticks)),
    };
    if let Some(e) = outcome.interrupted {
        return Err(with_ticks(py, e, ticks));
    }
    match outcome.stopped {
        None => Ok(ticks),
        Some(b) => {
            let err = match b {
                Bad::Frame(n, e) => errors::frame_error(py, &e, file, Some(n)),
                Bad::Text(n, e) => errors::line_error(py, e, file, n),
            };
            Err(with_ticks(py, err, ticks))
        }
    }
}
