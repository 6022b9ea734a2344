//! `appraise.Crowd`: many agents in one stream, as `appraise run --agents`
//! runs them: each frame names its agent (`"agent": "npc42"`), an agent
//! starts with its first frame (its seed mixed from the base seed and its
//! id) and ends with `{"agent": "npc42", "end": true}`.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};

use pyo3::prelude::*;

use appraise_core::agents::{AgentKey, KeyError, agent_seed};
use appraise_core::input::FrameError;
use appraise_core::input::route::{MAX_AGENT_ID, route};
use appraise_core::model::Model;
use appraise_core::replay::{DEFAULT_RATE_HZ, Session};
use pyo3::exceptions::PyValueError;

use crate::agent::{self, Frame, Given, Settings, seed_of};
use crate::columns;
use crate::convert::{self, Source, Value};
use crate::gil;
use crate::profile::Profile;
use crate::run::{self, Done};
use crate::tick::Tick;

/// The agents of a stream, by id.
struct Agents {
    /// The agent key of a frame.
    key: String,
    /// `end`, unless a channel has that name.
    end_key: Option<String>,
    /// The keys each session passes over.
    skip: Vec<String>,
    seed: u64,
    settings: Settings,
    model: Arc<Model>,
    live: HashMap<String, (Arc<str>, Session)>,
}

impl Agents {
    /// Route a frame to its agent and tick it there; an `end` frame ends
    /// the agent (no tick).
    fn feed(&mut self, frame: Frame<'_>) -> Result<Done, FrameError> {
        let (id, end) = match frame {
            Frame::Line(line) if line.trim().is_empty() => return Ok(None),
            Frame::Line(line) => {
                let r = route(line, &self.key, self.end_key.as_deref())?;
                (r.agent.into_owned(), r.end)
            }
            Frame::Pairs(pairs) => self.route_pairs(pairs)?,
        };
        if end {
            self.live.remove(&id);
            return Ok(None);
        }
        let (name, session) = match self.live.get_mut(&id) {
            Some(live) => live,
            None => {
                let session = self
                    .settings
                    .session(&self.model, agent_seed(self.seed, &id))
                    .skipping(&self.skip);
                self.live.entry(id.clone()).or_insert((Arc::from(id.as_str()), session))
            }
        };
        let record = frame.feed(session, self.settings.actions, Some(name))?;
        Ok(record.map(|r| (r, Some(Arc::clone(name)))))
    }

    /// The agent and `end` of a dict, as `route` reads a line's.
    fn route_pairs(&self, pairs: &[(String, Value)]) -> Result<(String, bool), FrameError> {
        let field = |m: String| FrameError::new(Some(self.key.clone()), m);
        let end = match self.end_key.as_deref().and_then(|k| convert::get(pairs, k)) {
            None | Some(Value::Bool(false)) => false,
            Some(Value::Bool(true)) => true,
            Some(_) => {
                return Err(FrameError::new(
                    self.end_key.clone(),
                    "`end` is true or false".to_string(),
                ));
            }
        };
        match convert::get(pairs, &self.key) {
            Some(Value::Str(id)) if !id.is_empty() && id.len() <= MAX_AGENT_ID => Ok((id.clone(), end)),
            Some(Value::Str(_)) => Err(field(format!("an agent id is 1 to {MAX_AGENT_ID} bytes"))),
            Some(_) => Err(field("an agent id is a string".to_string())),
            None => Err(field(format!(
                "no `{}`: in a stream of many agents every frame names its agent",
                self.key
            ))),
        }
    }
}

/// Many agents on one profile, each frame routed by its agent key, as
/// `appraise run --agents` runs them: each agent's ticks are the ticks it
/// would get replayed alone (with the seed `run --agents` gives it), and
/// a tick's `to_dict()` is its line of that run's trace.
#[pyclass(frozen, module = "appraise")]
pub struct Crowd {
    model: Arc<Model>,
    agents: Mutex<Agents>,
}

impl Crowd {
    /// The agents, waited for without the GIL while a run holds them.
    fn agents(&self, py: Python<'_>) -> MutexGuard<'_, Agents> {
        gil::lock(py, &self.agents)
    }
}

#[pymethods]
impl Crowd {
    /// No agents yet, on `profile` (the embedded default when None).
    /// `key` is the agent key of a frame (`run --agent-key`), `seed` the
    /// base seed; `rate`, `max_gap`, `dialect` and `pretty` as for `Agent`.
    #[new]
    #[pyo3(signature = (profile=None, seed=0, *, key="agent", rate=DEFAULT_RATE_HZ, max_gap=None, dialect="bml", pretty=false), text_signature = "(profile=None, seed=0, *, key='agent', rate=10.0, max_gap=None, dialect='bml', pretty=False)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        profile: Option<Py<Profile>>,
        #[pyo3(from_py_with = seed_of)] seed: u64,
        key: &str,
        rate: f64,
        max_gap: Option<f64>,
        dialect: &str,
        pretty: bool,
    ) -> PyResult<Crowd> {
        let settings = Settings::new(rate, max_gap, dialect, pretty, false)?;
        let model = match profile {
            Some(p) => Arc::clone(&p.get().model),
            None => Profile::new(py, None)?.model,
        };
        // Checked as `run --agents` checks it: not empty, not `t`, not a
        // channel (then `end` is no percept, unless a channel is so called).
        let key = AgentKey::new(&model, key).map_err(|e| match e {
            KeyError::Channel(_) => PyValueError::new_err(e.to_string()),
            e => PyValueError::new_err(format!("key {e}")),
        })?;
        Ok(Crowd {
            agents: Mutex::new(Agents {
                key: key.name().to_string(),
                end_key: key.end().map(str::to_string),
                skip: key.skipped(),
                seed,
                settings,
                model: Arc::clone(&model),
                live: HashMap::new(),
            }),
            model,
        })
    }

    /// The ids of the agents alive now, in no particular order.
    #[getter]
    fn agents_alive(&self, py: Python<'_>) -> Vec<String> {
        self.agents(py).live.keys().cloned().collect()
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.agents(py).live.len()
    }

    /// Tick the agent a frame names (a dict or a JSON line); the frame
    /// `{"agent": ID, "end": True}` ends that agent and returns None. None
    /// too for a blank line or a frame the clock passes over, as
    /// `Agent.feed`. A refused frame raises `FrameError` and changes
    /// nothing.
    fn feed(&self, py: Python<'_>, frame: &Bound<'_, PyAny>) -> PyResult<Option<Py<Tick>>> {
        let given = Given::of(py, frame)?;
        let done = self.agents(py).feed(given.frame());
        agent::fed(py, &self.model, done)
    }

    /// Tick a whole stream of many agents (a path, or an iterable of dicts
    /// and JSON lines), in Rust with the GIL released; bad lines, Ctrl-C
    /// and `columns` as `Agent.run` treats them.
    #[pyo3(signature = (source, *, strict=false, columns=false))]
    fn run(&self, py: Python<'_>, source: &Bound<'_, PyAny>, strict: bool, columns: bool) -> PyResult<Py<PyAny>> {
        let source = Source::of(source)?;
        let mut outcome = py.detach(|| {
            let mut agents = self.agents.lock().unwrap_or_else(|e| e.into_inner());
            run::run_source(&source, strict, |frame| agents.feed(frame))
        });
        if columns {
            let records = std::mem::take(&mut outcome.ticks);
            run::finish(py, &self.model, &source, outcome)?;
            return columns::of_records(py, &self.model, records.iter().map(|(r, a)| (r, a.as_deref())));
        }
        Ok(run::finish(py, &self.model, &source, outcome)?
            .into_pyobject(py)?
            .into_any()
            .unbind())
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!("<Crowd of {} agents>", self.agents(py).live.len())
    }
}
