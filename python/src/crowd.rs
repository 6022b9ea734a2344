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

use crate::agent::{self, Done, Frame, Given, Settings};
use crate::convert::{self, Source, Value};
use crate::errors;
use crate::profile::Profile;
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
    fn agents(&self) -> MutexGuard<'_, Agents> {
        self.agents.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl Crowd {
    /// No agents yet, on `profile` (the embedded default when None).
    /// `key` is the agent key of a frame (`run --agent-key`), `seed` the
    /// base seed; `rate`, `max_gap`, `dialect` and `pretty` as for `Agent`.
    #[new]
    #[pyo3(signature = (profile=None, seed=0, *, key="agent", rate=DEFAULT_RATE_HZ, max_gap=None, dialect="bml", pretty=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        profile: Option<Py<Profile>>,
        seed: u64,
        key: &str,
        rate: f64,
        max_gap: Option<f64>,
        dialect: &str,
        pretty: bool,
    ) -> PyResult<Crowd> {
        let settings = Settings::new(rate, max_gap, dialect, pretty)?;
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
    fn agents_alive(&self) -> Vec<String> {
        self.agents().live.keys().cloned().collect()
    }

    fn __len__(&self) -> usize {
        self.agents().live.len()
    }

    /// Tick the agent a frame names (a dict or a JSON line); the frame
    /// `{"agent": ID, "end": True}` ends that agent and returns None. A
    /// bad frame raises `FrameError` and changes nothing.
    fn feed(&self, py: Python<'_>, frame: &Bound<'_, PyAny>) -> PyResult<Option<Py<Tick>>> {
        let given = Given::of(py, frame)?;
        let done = self
            .agents()
            .feed(given.frame())
            .map_err(|e| errors::frame_error(py, &e, None, None))?;
        done.map(|(r, agent)| Py::new(py, Tick::new(Arc::clone(&self.model), r, agent)))
            .transpose()
    }

    /// Tick a whole stream of many agents (a path, or an iterable of dicts
    /// and JSON lines), in Rust with the GIL released; bad lines as
    /// `Agent.run` treats them.
    #[pyo3(signature = (source, *, strict=false))]
    fn run(&self, py: Python<'_>, source: &Bound<'_, PyAny>, strict: bool) -> PyResult<Vec<Py<Tick>>> {
        let source = Source::of(source)?;
        let outcome = py.detach(|| {
            let mut agents = self.agents();
            agent::run_source(&source, strict, |frame| agents.feed(frame))
        });
        agent::finish(py, &self.model, &source, outcome)
    }

    fn __repr__(&self) -> String {
        format!("<Crowd of {} agents>", self.agents().live.len())
    }
}
