//! `appraise.Crowd`: many agents in one stream, as `appraise run --agents`
//! runs them: each frame names its agent (`"agent": "npc42"`), an agent
//! starts with its first frame (its seed mixed from the base seed and its
//! id) and ends with `{"agent": "npc42", "end": true}`.

use std::sync::{Arc, Mutex, MutexGuard};

use pyo3::prelude::*;

use appraise_core::Ticked;
use appraise_core::agents::{AgentKey, Agents as CoreAgents, Fed, KeyError};
use appraise_core::config::SessionConfig;
use appraise_core::input::FrameError;
use appraise_core::model::Model;
use appraise_core::replay::DEFAULT_RATE_HZ;
use pyo3::exceptions::PyValueError;

use crate::agent::{self, Frame, Given, Settings, seed_of};
use crate::columns;
use crate::convert::{self, Source, Value};
use crate::gil;
use crate::profile::Profile;
use crate::run::{self, Done};
use crate::tick::{Actions, Record, Tick};

/// The agents of a stream: the core's one agent map (its key, `end` rule,
/// seeds and sessions), and how their ticks are kept for Python.
struct Agents {
    agents: CoreAgents,
    actions: Actions,
}

impl Agents {
    /// Route a frame to its agent and tick it there; an `end` frame ends
    /// the agent (no tick). A frame the clock passes over is no tick, as
    /// for `Agent.feed`.
    fn feed(&mut self, frame: Frame<'_>) -> Result<Done, FrameError> {
        let actions = self.actions;
        let kept = |ticked: Ticked<'_>, id: &str| {
            let name: Arc<str> = Arc::from(id);
            Some((Record::of_ticked(ticked, actions, Some(&name)), Some(name)))
        };
        let fed = match frame {
            Frame::Line(line) => match self.agents.feed_line(line) {
                Ok(Some(Fed { agent, ticked: Some(t) })) => Ok(kept(t, &agent)),
                Ok(_) => Ok(None),
                Err(refused) => Err(refused.error),
            },
            Frame::Pairs(pairs) => {
                let (id, end) = self.route_pairs(pairs)?;
                if end {
                    self.agents.end(&id);
                    return Ok(None);
                }
                match self
                    .agents
                    .feed_pairs(&id, pairs.iter().map(|(k, v)| (k.as_str(), v.raw())))
                {
                    Ok(t) => Ok(kept(t, &id)),
                    Err(refused) => Err(refused.error),
                }
            }
        };
        match fed {
            Err(e) if e.quiet => Ok(None),
            other => other,
        }
    }

    /// The agent and `end` of a dict, as the core's router reads a line's.
    fn route_pairs(&self, pairs: &[(String, Value)]) -> Result<(String, bool), FrameError> {
        let key = self.agents.roster().key();
        let field = |m: String| FrameError::new(Some(key.name().to_string()), m);
        let end = match key.end().and_then(|k| convert::get(pairs, k)) {
            None | Some(Value::Bool(false)) => false,
            Some(Value::Bool(true)) => true,
            Some(_) => {
                return Err(FrameError::new(
                    key.end().map(str::to_string),
                    "`end` is true or false".to_string(),
                ));
            }
        };
        match convert::get(pairs, key.name()) {
            Some(Value::Str(id)) => self.agents.roster().check(id).map(|()| (id.clone(), end)),
            Some(_) => Err(field("an agent id is a string".to_string())),
            None => Err(field(format!(
                "no `{}`: in a stream of many agents every frame names its agent",
                key.name()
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
        let config = SessionConfig {
            rate: settings.rate,
            max_gap: settings.max_gap,
            seed,
        };
        Ok(Crowd {
            agents: Mutex::new(Agents {
                agents: CoreAgents::new(&model, key, config),
                actions: settings.actions,
            }),
            model,
        })
    }

    /// The ids of the agents alive now, in no particular order.
    #[getter]
    fn agents_alive(&self, py: Python<'_>) -> Vec<String> {
        self.agents(py).agents.ids().map(str::to_string).collect()
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.agents(py).agents.len()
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
        format!("<Crowd of {} agents>", self.agents(py).agents.len())
    }
}
