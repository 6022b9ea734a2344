//! Many agents on one model, by id: the one agent map every many-agent
//! door shares (`run --agents` through [`Crowd`](crate::Crowd), `serve`,
//! Python's `Crowd`). A line names its agent by a checked [`AgentKey`]; an
//! agent starts with its first line, with a seed of its own
//! ([`agent_seed`]), and ends with `"end": true`; each line returns its
//! agent's tick.

use std::borrow::Cow;
use std::collections::HashMap;
use std::fmt;
use std::sync::Arc;

use crate::config::SessionConfig;
use crate::engine::Ticked;
use crate::hash::fnv1a;
use crate::input::admit::Raw;
use crate::input::route::{check_id, route};
use crate::input::FrameError;
use crate::model::Model;
use crate::replay::Session;
use crate::vocab::TIME_KEY;

/// The key that ends an agent (`"end": true`), unless a channel has its name.
pub const END_KEY: &str = "end";

/// The key a line names its agent by: not empty, not `t`, not a channel of
/// the profile (its value would be a percept and an id at once).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AgentKey {
    key: String,
    /// `"end"`, or `None` when a channel of the profile is called so (then
    /// no line ends its agent).
    end: Option<&'static str>,
}

/// Why a key cannot name agents. `Empty` and `Time` read after the name of
/// the setting (`--agent-key must ...`); `Channel` is a sentence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KeyError {
    /// The empty key.
    Empty,
    /// `t`, the frames' time.
    Time,
    /// A channel of the profile.
    Channel(String),
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KeyError::Empty | KeyError::Time => write!(f, "must name a key other than `t`"),
            KeyError::Channel(key) => {
                write!(f, "`{key}` is a channel of the profile; name the agent key otherwise")
            }
        }
    }
}

impl std::error::Error for KeyError {}

impl AgentKey {
    /// `key`, checked against `model`.
    pub fn new(model: &Model, key: &str) -> Result<AgentKey, KeyError> {
        if key.is_empty() {
            return Err(KeyError::Empty);
        }
        if key == TIME_KEY {
            return Err(KeyError::Time);
        }
        if model.channel_by_name(key).is_some() {
            return Err(KeyError::Channel(key.to_string()));
        }
        Ok(AgentKey {
            key: key.to_string(),
            end: model.channel_by_name(END_KEY).is_none().then_some(END_KEY),
        })
    }

    /// The key.
    pub fn name(&self) -> &str {
        &self.key
    }

    /// The key that ends an agent, if any.
    pub fn end(&self) -> Option<&'static str> {
        self.end
    }

    /// The keys an agent's session passes over (they are no percepts).
    pub fn skipped(&self) -> Vec<String> {
        std::iter::once(self.key.clone())
            .chain(self.end.map(str::to_string))
            .collect()
    }
}

/// Which ids name agents, narrower than the default (any id of 1 to
/// [`MAX_AGENT_ID`](crate::input::route::MAX_AGENT_ID) bytes): at most `max_bytes` long, every character one
/// `allowed` takes (`serve` puts ids in URLs).
#[derive(Debug, Clone, Copy)]
pub struct IdRule {
    /// The longest id, in bytes.
    pub max_bytes: usize,
    /// Whether a character may be in an id.
    pub allowed: fn(char) -> bool,
    /// What the rule takes, for a refusal (`"letters, digits, `-` or `_`"`).
    pub says: &'static str,
}

impl IdRule {
    /// Whether `id` names an agent under this rule.
    pub fn check(&self, id: &str) -> Result<(), String> {
        if id.is_empty() || id.len() > self.max_bytes || !id.chars().all(self.allowed) {
            return Err(format!("bad agent id {id:?}: 1 to {} bytes of {}", self.max_bytes, self.says));
        }
        Ok(())
    }
}

/// How the agents of a stream are made: the key, the sessions' settings,
/// the id rule. [`Agents`] and [`Crowd`](crate::Crowd) both make theirs
/// here, so an agent is the same whichever door it came through.
#[derive(Debug, Clone)]
pub struct Roster {
    key: AgentKey,
    config: SessionConfig,
    explain: bool,
    ids: Option<IdRule>,
    skipped: Vec<String>,
}

impl Roster {
    /// Agents named by `key`, their sessions set up by `config` (the seed
    /// is the base of each agent's own).
    pub fn new(key: AgentKey, config: SessionConfig) -> Roster {
        Roster {
            skipped: key.skipped(),
            key,
            config,
            explain: false,
            ids: None,
        }
    }

    /// Every session explaining its ticks.
    pub fn explaining(mut self, explain: bool) -> Roster {
        self.explain = explain;
        self
    }

    /// Ids checked by `rule`.
    pub fn with_ids(mut self, rule: IdRule) -> Roster {
        self.ids = Some(rule);
        self
    }

    /// The agent key.
    pub fn key(&self) -> &AgentKey {
        &self.key
    }

    /// Which agent `line` is for, and whether it ends it.
    pub fn route<'a>(&self, line: &'a str) -> Result<(Cow<'a, str>, bool), FrameError> {
        let r = route(line, self.key.name(), self.key.end())?;
        self.check(&r.agent)?;
        Ok((r.agent, r.end))
    }

    /// Whether `id` names an agent here.
    pub fn check(&self, id: &str) -> Result<(), FrameError> {
        match &self.ids {
            Some(rule) => rule
                .check(id)
                .map_err(|why| FrameError::new(Some(self.key.name().to_string()), why)),
            None => check_id(id, self.key.name()),
        }
    }

    /// A fresh session for agent `id`.
    pub fn session(&self, model: &Arc<Model>, id: &str) -> Session {
        let config = SessionConfig {
            seed: agent_seed(self.config.seed, id),
            ..self.config
        };
        let session = Session::new(model, config).skipping(&self.skipped);
        if self.explain { session.explaining() } else { session }
    }
}

/// The seed of one agent: the base seed mixed with its id (SplitMix64 of
/// the seed xor the id's FNV-1a hash), stable across runs and versions.
pub fn agent_seed(base: u64, id: &str) -> u64 {
    let mut z = (base ^ fnv1a(id.as_bytes())).wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A line or frame that was not used, and the agent it named (if it got
/// that far).
#[derive(Debug, Clone, PartialEq)]
pub struct Refused {
    /// The agent the line named.
    pub agent: Option<String>,
    /// What is wrong.
    pub error: FrameError,
}

/// What a line did: the agent it named, and its tick (none for a line
/// that ends the agent).
pub struct Fed<'a, 'l> {
    /// The agent.
    pub agent: Cow<'l, str>,
    /// The agent's tick on the line.
    pub ticked: Option<Ticked<'a>>,
}

/// The agents of a stream, by id.
pub struct Agents {
    model: Arc<Model>,
    roster: Roster,
    sessions: HashMap<String, Session>,
}

impl Agents {
    /// No agents yet.
    pub fn new(model: &Arc<Model>, key: AgentKey, config: SessionConfig) -> Agents {
        Agents::with_roster(model, Roster::new(key, config))
    }

    /// No agents yet, made as `roster` says.
    pub fn with_roster(model: &Arc<Model>, roster: Roster) -> Agents {
        Agents {
            model: Arc::clone(model),
            roster,
            sessions: HashMap::new(),
        }
    }

    /// How agents are made here.
    pub fn roster(&self) -> &Roster {
        &self.roster
    }

    /// Feed a line to the agent it names (started if new, ended by `end`).
    /// A blank line is `Ok(None)`; a bad one changes nothing.
    pub fn feed_line<'l>(&mut self, line: &'l str) -> Result<Option<Fed<'_, 'l>>, Refused> {
        if line.trim().is_empty() {
            return Ok(None);
        }
        let (agent, end) = self.roster.route(line).map_err(|error| Refused { agent: None, error })?;
        if end {
            self.sessions.remove(agent.as_ref());
            return Ok(Some(Fed { agent, ticked: None }));
        }
        match self.feed_with(&agent, |session| session.feed(line).map(|t| t.is_some())) {
            Ok(ticked) => {
                let ticked = ticked
                    .then(|| self.sessions.get(agent.as_ref()).map(Session::last_ticked))
                    .flatten();
                Ok(Some(Fed { agent, ticked }))
            }
            Err(error) => Err(Refused {
                agent: Some(agent.into_owned()),
                error,
            }),
        }
    }

    /// Feed agent `id` a frame given as `(key, value)` pairs (the agent key
    /// and `end` among them are passed over).
    pub fn feed_pairs<'a, K: AsRef<str>>(
        &mut self,
        id: &str,
        pairs: impl IntoIterator<Item = (K, Raw<'a>)>,
    ) -> Result<Ticked<'_>, Refused> {
        let refused = |error| Refused {
            agent: Some(id.to_string()),
            error,
        };
        self.roster.check(id).map_err(refused)?;
        self.feed_with(id, |session| session.feed_pairs(pairs).map(|_| ()))
            .map_err(refused)?;
        self.sessions.get(id).map(Session::last_ticked).ok_or_else(|| {
            refused(FrameError::new(None, "the agent's session is gone".to_string()))
        })
    }

    /// Feed agent `id`'s session (started if new) with `feed`. A refused
    /// frame changes nothing: an agent it would have started is not there
    /// after it.
    fn feed_with<T>(
        &mut self,
        id: &str,
        feed: impl FnOnce(&mut Session) -> Result<T, FrameError>,
    ) -> Result<T, FrameError> {
        let new = !self.sessions.contains_key(id);
        let fed = feed(self.session_for(id));
        if fed.is_err() && new {
            self.sessions.remove(id);
        }
        fed
    }

    /// End agent `id`; whether it was there.
    pub fn end(&mut self, id: &str) -> bool {
        self.sessions.remove(id).is_some()
    }

    /// The session of agent `id`, started if new.
    pub fn session_for(&mut self, id: &str) -> &mut Session {
        let Agents {
            model,
            roster,
            sessions,
        } = self;
        sessions
            .entry(id.to_string())
            .or_insert_with(|| roster.session(model, id))
    }

    /// The session of agent `id`, if it is alive.
    pub fn get(&self, id: &str) -> Option<&Session> {
        self.sessions.get(id)
    }

    /// The ids alive now, in no order.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.sessions.keys().map(String::as_str)
    }

    /// Agents alive now.
    pub fn len(&self) -> usize {
        self.sessions.len()
    }

    /// Whether no agent is alive.
    pub fn is_empty(&self) -> bool {
        self.sessions.is_empty()
    }

    /// Run every agent, and those to come, on a reloaded profile (each
    /// keeps its state as [`Session::swap_model`] carries it over).
    pub fn swap_model(&mut self, model: &Arc<Model>) {
        self.model = Arc::clone(model);
        for session in self.sessions.values_mut() {
            session.swap_model(Arc::clone(model));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{ProfileSource, load};

    fn model() -> Arc<Model> {
        load(ProfileSource::embedded()).model.unwrap()
    }

    #[test]
    fn a_key_that_is_time_empty_or_a_channel_is_refused() {
        let m = model();
        assert_eq!(AgentKey::new(&m, ""), Err(KeyError::Empty));
        assert_eq!(AgentKey::new(&m, "t"), Err(KeyError::Time));
        assert_eq!(
            AgentKey::new(&m, "human_present"),
            Err(KeyError::Channel("human_present".into()))
        );
        assert_eq!(AgentKey::new(&m, "agent").unwrap().skipped(), ["agent", "end"]);
    }

    #[test]
    fn each_agent_is_its_own_session_and_ends_on_end() {
        let m = model();
        let mut agents = Agents::new(&m, AgentKey::new(&m, "agent").unwrap(), SessionConfig::seeded(3));
        let skipped = ["agent".to_string(), "end".to_string()];
        let mut alone = Session::new(&m, SessionConfig::seeded(agent_seed(3, "a"))).skipping(&skipped);
        let a = |t: u32| format!(r#"{{"agent":"a","t":{t},"human_present":true,"distance":1.0}}"#);
        for t in 0..20 {
            let line = a(t);
            let fed = agents.feed_line(&line).unwrap().unwrap();
            assert_eq!(fed.agent, "a");
            assert!(fed.ticked.is_some());
            agents.feed_line(&format!(r#"{{"agent":"b","t":{t}}}"#)).unwrap();
            alone.feed(&a(t)).unwrap();
        }
        // Agent a ran as if alone, b beside it.
        let mine = agents.get("a").unwrap().last();
        assert_eq!(format!("{mine:?}"), format!("{:?}", alone.last()));
        assert_eq!(agents.len(), 2);
        let fed = agents.feed_line(r#"{"agent":"a","end":true}"#).unwrap().unwrap();
        assert!(fed.ticked.is_none());
        assert_eq!(agents.len(), 1);
        let Err(bad) = agents.feed_line(r#"{"agent":"b","t":30,"human_present":3}"#) else {
            panic!("a bad value is refused")
        };
        assert_eq!(bad.agent.as_deref(), Some("b"));
        // A refused first line starts no agent.
        assert!(agents.feed_line(r#"{"agent":"c","t":0,"human_present":3}"#).is_err());
        assert_eq!(agents.len(), 1);
        assert!(agents.get("c").is_none());
        assert!(matches!(agents.feed_line(r#"{"t":1}"#), Err(Refused { agent: None, .. })));
    }
}
