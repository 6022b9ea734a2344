//! `appraise.Profile`, `appraise.check` and `appraise.classify`: a profile
//! loaded and checked once, shared by any number of agents.

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;

use appraise_core::model::Model;
use appraise_core::profile::{self, Loaded, ProfileSource};

use crate::diagnostic::Diagnostic;
use crate::errors;

/// A profile, loaded and checked: the motives, tables and behaviours an
/// agent runs on. `Profile()` is the embedded default (the paper's ROBIN);
/// `Profile(path)` reads the profile directory at `path` (one with
/// `motives/`, `emotions/` and `behaviours/`). A profile with any error
/// raises `ProfileError`, whose `.diagnostics` say every problem at once;
/// its warnings are kept in `.warnings`.
#[pyclass(frozen, module = "appraise")]
pub struct Profile {
    pub(crate) model: Arc<Model>,
    origin: String,
    warnings: Vec<Py<Diagnostic>>,
}

/// Load a profile from `path`, or the embedded default.
fn load(path: Option<&PathBuf>) -> Loaded {
    let source = match path {
        Some(p) => ProfileSource::from_dir(p),
        None => ProfileSource::embedded(),
    };
    profile::load(source)
}

/// Every diagnostic of a loaded profile, as Python objects.
fn diagnostics(py: Python<'_>, loaded: &Loaded) -> PyResult<Vec<Py<Diagnostic>>> {
    loaded
        .diagnostics
        .iter()
        .map(|d| Py::new(py, Diagnostic::of(d, &loaded.sources)))
        .collect()
}

#[pymethods]
impl Profile {
    #[new]
    #[pyo3(signature = (path=None))]
    pub(crate) fn new(py: Python<'_>, path: Option<PathBuf>) -> PyResult<Profile> {
        let loaded = py.detach(|| load(path.as_ref()));
        let all = diagnostics(py, &loaded)?;
        match loaded.model.clone() {
            Some(model) => {
                // Where it came from, for a tick pickled on it.
                let place = path
                    .as_ref()
                    .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.clone()));
                crate::places::register(py, &model, place);
                Ok(Profile {
                    model,
                    origin: loaded.origin.to_string(),
                    warnings: all,
                })
            }
            None => {
                let (errors, warnings) = loaded.counts();
                let mut summary = format!(
                    "{} has {errors} error{} and {warnings} warning{}",
                    loaded.origin,
                    if errors == 1 { "" } else { "s" },
                    if warnings == 1 { "" } else { "s" }
                );
                for d in &loaded.diagnostics {
                    if d.is_error() {
                        summary.push_str("\n\n");
                        summary.push_str(appraise_core::diag::render::human(d, &loaded.sources).trim_end());
                    }
                }
                Err(errors::profile_error(py, summary, PyList::new(py, all)?))
            }
        }
    }

    /// Where the profile came from, in words (`the embedded default
    /// profile (ROBIN)`, ``the profile in `my_robot` ``).
    #[getter]
    fn origin(&self) -> &str {
        &self.origin
    }

    /// The profile's warnings (a profile with errors does not load).
    #[getter]
    fn warnings(&self, py: Python<'_>) -> Vec<Py<Diagnostic>> {
        self.warnings.iter().map(|d| d.clone_ref(py)).collect()
    }

    /// The percept channels, in the order of the tables.
    #[getter]
    fn channels(&self) -> Vec<String> {
        self.model.channels().iter().map(|c| c.name.clone()).collect()
    }

    /// The motives, in priority order (the hierarchy's).
    #[getter]
    fn motives(&self) -> Vec<String> {
        self.model.motives().iter().map(|m| m.name.clone()).collect()
    }

    /// The emotion words of the space, in angle order.
    #[getter]
    fn emotions(&self) -> Vec<String> {
        self.model.space().names().map(str::to_string).collect()
    }

    /// The emotion word at (valence, arousal), as `appraise classify` says.
    fn classify(&self, valence: f64, arousal: f64) -> PyResult<String> {
        word(&self.model, valence, arousal)
    }

    fn __repr__(&self) -> String {
        format!("<Profile: {}>", self.origin)
    }
}

/// The word at a point, refused outside [-1, 1]² as `classify` refuses it.
fn word(model: &Model, valence: f64, arousal: f64) -> PyResult<String> {
    let in_range = |x: f64| (-1.0..=1.0).contains(&x);
    if !in_range(valence) || !in_range(arousal) {
        return Err(PyValueError::new_err(format!(
            "valence and arousal are in [-1, 1], not ({valence}, {arousal})"
        )));
    }
    Ok(model
        .space()
        .name(model.space().classify(valence, arousal).emotion)
        .to_string())
}

/// Check the profile at `path` (the embedded default when None): every
/// diagnostic, errors and warnings, by position, as `appraise check
/// --json` reports them. An empty list means a clean profile.
#[pyfunction]
#[pyo3(signature = (path=None))]
pub(crate) fn check(py: Python<'_>, path: Option<PathBuf>) -> PyResult<Vec<Py<Diagnostic>>> {
    let loaded = py.detach(|| load(path.as_ref()));
    diagnostics(py, &loaded)
}

/// The emotion word of the embedded default profile at (valence,
/// arousal); `Profile.classify` for another profile.
#[pyfunction]
pub(crate) fn classify(py: Python<'_>, valence: f64, arousal: f64) -> PyResult<String> {
    // Loaded once: the embedded profile cannot change.
    static DEFAULT: OnceLock<Option<Arc<Model>>> = OnceLock::new();
    let model = DEFAULT.get_or_init(|| py.detach(|| load(None)).model);
    match model {
        Some(model) => word(model, valence, arousal),
        None => Profile::new(py, None).and_then(|p| word(&p.model, valence, arousal)),
    }
}
