//! `appraise.Tick`: what one tick did, as one line of `appraise run
//! --trace` shows it (`to_dict()` is that line) with its action's XML.

use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use appraise_core::engine::Tick as Report;
use appraise_core::model::Model;
use appraise_core::output::{trace, xml};

/// How a session's actions are written.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Actions {
    pub(crate) dialect: xml::Dialect,
    pub(crate) pretty: bool,
}

/// A tick as kept for Python: the report, and what the trace line and
/// the action need besides it.
pub(crate) struct Record {
    report: Report,
    resync: bool,
    action: Option<String>,
}

impl Record {
    /// Keep a tick just run: a copy of its report and its action's XML.
    pub(crate) fn of(model: &Model, report: &Report, resync: bool, actions: Actions, agent: Option<&str>) -> Record {
        let action = report.action.as_ref().map(|a| {
            let mut xml = Vec::new();
            // Writing into memory fails only on a profile the loader refused.
            let _ = xml::write_action_for(&mut xml, model, report, a, actions.dialect, actions.pretty, agent);
            String::from_utf8(xml).unwrap_or_default().trim_end().to_string()
        });
        Record {
            report: report.clone(),
            resync,
            action,
        }
    }
}

/// One tick: the emotion, (valence, arousal), the winning motive, every
/// motive, the zone, and the action emitted (its XML in `actions`).
/// `to_dict()` is the tick's line of `appraise run --trace`, key for key.
#[pyclass(frozen, module = "appraise")]
pub struct Tick {
    model: Arc<Model>,
    record: Record,
    agent: Option<Arc<str>>,
}

impl Tick {
    pub(crate) fn new(model: Arc<Model>, record: Record, agent: Option<Arc<str>>) -> Tick {
        Tick { model, record, agent }
    }

    fn report(&self) -> &Report {
        &self.record.report
    }

    /// The trace line, as `run --trace` writes it.
    fn line(&self) -> String {
        let id = self.report().action.as_ref().map(xml::action_id);
        let mut out = Vec::with_capacity(1024);
        // Into memory: cannot fail.
        let _ = trace::write_full(
            &mut out,
            &self.model,
            self.report(),
            id.as_deref(),
            self.record.resync,
            self.agent.as_deref(),
            None,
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

    /// The angle of (V, A), degrees.
    #[getter]
    fn angle(&self) -> f64 {
        self.report().emotion.angle_deg()
    }

    /// The radius of (V, A).
    #[getter]
    fn radius(&self) -> f64 {
        self.report().emotion.radius()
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
    /// `inhibited`, `event`.
    #[getter]
    fn motives<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self
            .to_dict(py)?
            .get_item("motives")?
            .unwrap_or_else(|| py.None().into_bound(py)))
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

    /// The tick's trace line as a dict: what `appraise run --trace` writes
    /// for it, key for key and number for number.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let json = py.import("json")?;
        Ok(json.call_method1("loads", (self.line(),))?.cast_into::<PyDict>()?)
    }

    /// The tick's trace line, JSON without its newline.
    fn to_json(&self) -> String {
        let mut line = self.line();
        line.truncate(line.trim_end().len());
        line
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
