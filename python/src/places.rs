//! Where each profile of this process was loaded from (a directory, or
//! the embedded default), for a tick pickled on it (`pickle.rs`): the
//! profile says it when it loads, the pickle asks.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, Weak};

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use appraise_core::model::Model;

/// Where each live model was loaded from (None: the embedded default).
type Places = Vec<(Weak<Model>, Option<PathBuf>)>;

static PLACES: PyOnceLock<Mutex<Places>> = PyOnceLock::new();

/// Remember where `model` was loaded from.
pub(crate) fn register(py: Python<'_>, model: &Arc<Model>, place: Option<PathBuf>) {
    let places = PLACES.get_or_init(py, || Mutex::new(Vec::new()));
    if let Ok(mut places) = places.lock() {
        places.retain(|(m, _)| m.strong_count() > 0);
        places.push((Arc::downgrade(model), place));
    }
}

/// Where `model` was loaded from, if this process loaded it.
pub(crate) fn place_of(py: Python<'_>, model: &Model) -> Option<Option<PathBuf>> {
    let places = PLACES.get(py)?.lock().ok()?;
    places
        .iter()
        .find(|(m, _)| std::ptr::eq(m.as_ptr(), model))
        .map(|(_, p)| p.clone())
}
