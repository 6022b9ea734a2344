//! `appraise.Tick`: what one tick did, as one line of `appraise run
//! --trace` shows it (`to_dict()` is that line, built straight from the
//! tick) with its action's XML.

use std::borrow::Cow;
use std::sync::Arc;

use pyo3::basic::CompareOp;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;

use appraise_core::engine::{ArousalEvent, Tick as Report};
use appraise_core::model::Model;
use appraise_core::output::trace::{self, Written};
use appraise_core::output::why::WhyView;
use appraise_core::output::xml;

use crate::pyvalue;

pub(crate) use crate::record::{Actions, Record};

/// One tick: the emotion, (valence, arousal), the winning motive, every
/// motive, the zone, and the action emitted (its XML in `actions`).
/// `to_dict()` is the tick's line of `appraise run --trace`, key for key;
/// each key is also an attribute of the same value.
#[pyclass(frozen, module = "appraise")]
pub struct Tick {
    model: Arc<Model>,
    record: Record,
    agent: Option<Arc<str>>,
    /// `motives`, built on first use.
    motives: PyOnceLock<Py<PyAny>>,
}

impl Tick {
    pub(crate) fn new(model: Arc<Model>, record: Record, agent: Option<Arc<str>>) -> Tick {
        Tick {
            model,
            record,
            agent,
            motives: PyOnceLock::new(),
        }
    }

    pub(crate) fn model(&self) -> &Model {
        &self.model
    }

    pub(crate) fn record(&self) -> &Record {
        &self.record
    }

    pub(crate) fn agent_id(&self) -> Option<&str> {
        self.agent.as_deref()
    }

    fn report(&self) -> &Report {
        &self.record.report
    }

    /// The trace line, as `run --trace` (`--why`) writes it, for `f`.
    fn with_line<T>(&self, f: impl FnOnce(&Written<'_>) -> T) -> T {
        let id = self.report().action.as_ref().map(xml::action_id);
        let line = Written {
            agent: self.agent.as_deref().map(Cow::Borrowed),
            why: self
                .record
                .why
                .as_deref()
                .map(|(why, percepts)| WhyView::new(&self.model, self.report(), why, percepts)),
            ..trace::line(&self.model, self.report(), id.as_deref(), self.record.resync)
        };
        f(&line)
    }

    /// The trace line's text (with its newline).
    fn line(&self) -> String {
        let id = self.report().action.as_ref().map(xml::action_id);
        let mut out = Vec::with_capacity(1024);
        let why = self.record.why.as_deref().map(|(w, p)| (w, p.as_slice()));
        // Into memory: cannot fail.
        let _ = trace::write_full(
            &mut out,
            &self.model,
            self.report(),
            id.as_deref(),
            self.record.resync,
            self.agent.as_deref(),
            why,
        );
        String::from_utf8(out).unwrap_or_default()
    }
}

#[pymethods]
impl Tick {
    /// The tick's number in its session, from 0.
    #[getter]
    fn tick(&self) -> u64 {
        self.report().tick
    }

    /// The frame's time, seconds.
    #[getter]
    fn t(&self) -> f64 {
        self.report().t
    }

    /// Seconds since the previous tick (0 on the first).
    #[getter]
    fn dt(&self) -> f64 {
        self.report().dt
    }

    /// The emotion word where (valence, arousal) falls.
    #[getter]
    fn emotion(&self) -> &str {
        self.model.space().name(self.report().emotion.emotion)
    }

    /// Valence V in [-1, 1].
    #[getter]
    fn valence(&self) -> f64 {
        self.report().valence
    }

    /// Arousal A in [-1, 1].
    #[getter]
    fn arousal(&self) -> f64 {
        self.report().arousal
    }

    /// Whether arousal was set from the intensity (`set`) or decayed.
    #[getter]
    fn arousal_event(&self) -> &'static str {
        match self.report().arousal_event {
            ArousalEvent::Set => "set",
            ArousalEvent::Decayed => "decayed",
        }
    }

    /// The angle of (V, A), degrees (the trace's `angle_deg`).
    #[getter]
    fn angle_deg(&self) -> f64 {
        self.report().emotion.angle_deg()
    }

    /// The angle of (V, A), degrees: `angle_deg`.
    #[getter]
    fn angle(&self) -> f64 {
        self.angle_deg()
    }

    /// The radius of (V, A).
    #[getter]
    fn radius(&self) -> f64 {
        self.report().emotion.radius()
    }

    /// The two emotion words around (V, A) and their weights.
    #[getter]
    fn blend<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (id, w) in self.model.space().blend(&self.report().emotion) {
            d.set_item(self.model.space().name(id), w)?;
        }
        Ok(d)
    }

    /// The winning motive (the highest active one), or None.
    #[getter]
    fn winner(&self) -> Option<&str> {
        let m = self.report().winner?;
        self.model.motives().get(m.index()).map(|m| m.name.as_str())
    }

    /// The person's proxemic zone.
    #[getter]
    fn zone(&self) -> &str {
        let z = self.report().zone;
        self.model
            .arousal()
            .zones
            .get(z.index())
            .map_or("", |z| z.name.as_str())
    }

    /// The overall intensity I.
    #[getter]
    fn intensity(&self) -> f64 {
        self.report().intensity
    }

    /// The combined stimulus intensity s.
    #[getter]
    fn stimulus(&self) -> f64 {
        self.report().stimulus
    }

    /// Every motive by name, in priority order, as the trace has it:
    /// `state` (idle, engaged), `satisfaction` (None while idle), `active`,
    /// `inhibited`, `event`. Built once, on first use.
    #[getter]
    fn motives<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.motives.get_or_try_init(py, || {
            self.with_line(|l| pyvalue::to_python(py, &l.motives).map(Bound::unbind))
        })?;
        Ok(m.bind(py).clone())
    }

    /// The mood after this tick, in a profile with one: `{"valence": v,
    /// "arousal": a, "word": w}` as the trace has it; None without a mood.
    #[getter]
    fn mood<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(m) = self.report().mood else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("valence", m.valence)?;
        d.set_item("arousal", m.arousal)?;
        d.set_item("word", self.model.space().name(m.emotion))?;
        Ok(Some(d))
    }

    /// The id of the action emitted at this tick (`a3`), or None.
    #[getter]
    fn action(&self) -> Option<String> {
        self.report().action.as_ref().map(xml::action_id)
    }

    /// The XML documents of this tick's actions (none or one), in the
    /// agent's dialect.
    #[getter]
    fn actions(&self) -> Vec<String> {
        self.record.action.iter().cloned().collect()
    }

    /// The agent, for a tick of a `Crowd`; None for an `Agent`'s.
    #[getter]
    fn agent(&self) -> Option<&str> {
        self.agent.as_deref()
    }

    /// Whether the clock resynchronised on this tick's frame.
    #[getter]
    fn resync(&self) -> bool {
        self.record.resync
    }

    /// Why the tick came out as it did, as `run --why` writes it in the
    /// trace (an agent made with `why=True`); None otherwise.
    #[getter]
    fn why<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.with_line(|l| l.why.as_ref().map(|w| pyvalue::to_python(py, w)).transpose())
    }

    /// The tick's trace line as a dict: what `appraise run --trace` writes
    /// for it, key for key and number for number (`json.loads` of
    /// `to_json()`), built without a round trip through JSON.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.with_line(|l| pyvalue::to_python(py, l))
    }

    /// The tick's trace line, JSON without its newline.
    fn to_json(&self) -> String {
        let mut line = self.line();
        line.truncate(line.trim_end().len());
        line
    }

    /// Two ticks are equal when their trace lines and actions are: the
    /// same tick of the same replay, whichever agent object ran it.
    fn __richcmp__(&self, other: &Bound<'_, PyAny>, op: CompareOp) -> Py<PyAny> {
        let py = other.py();
        let Ok(other) = other.cast::<Tick>() else {
            return py.NotImplemented();
        };
        let other = other.get();
        let same = self.record.action == other.record.action && self.line() == other.line();
        let answer = match op {
            CompareOp::Eq => same,
            CompareOp::Ne => !same,
            _ => return py.NotImplemented(),
        };
        pyo3::types::PyBool::new(py, answer).to_owned().into_any().unbind()
    }

    /// A tick pickles as its profile's place and its numbers (see
    /// `pickle.rs`): multiprocessing over recordings.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        crate::pickle::reduce(py, &self.model, self.record(), self.agent_id())
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.line().hash(&mut h);
        h.finish()
    }

    fn __repr__(&self) -> String {
        let r = self.report();
        let who = self.agent.as_deref().map(|a| format!("{a} ")).unwrap_or_default();
        format!(
            "<Tick {who}{} t={} {} V={:+.3} A={:+.3} winner={}>",
            r.tick,
            r.t,
            self.emotion(),
            r.valence,
            r.arousal,
            self.winner().unwrap_or("none")
        )
    }
}

/// A pickled tick, back (`Tick.__reduce__`'s other half; the numbers are
/// read by `pickle.rs`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn _tick(
    py: Python<'_>,
    form: u32,
    place: Option<std::path::PathBuf>,
    names_then: crate::pickle::Names,
    numbers: crate::pickle::Numbers,
    resync: bool,
    action: Option<String>,
    agent: Option<String>,
) -> PyResult<Tick> {
    let (model, record) = crate::pickle::unpickle(py, form, place, names_then, numbers, (resync, action))?;
    Ok(Tick::new(model, record, agent.map(Arc::from)))
}
