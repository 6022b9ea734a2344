//! Many agents in one stream (`run --agents`): each line names its agent
//! (`"agent": "npc42"`), every agent has its own session (state, clock and
//! seed) on the one shared model, appears with its first line and ends with
//! `{"agent": "npc42", "end": true}`.
//!
//! Lines are taken in batches. The reading thread routes each line to its
//! agent (reading only the agent key, [`crate::input::route`]); agents are
//! dealt to the worker threads in the order they first appear, and each
//! worker ticks its agents' lines in input order into buffers of its own.
//! The batch's output is then written in the order of the input lines,
//! whichever worker made it: the output is the same bytes for any number of
//! threads, and each agent's output is what it gets replayed alone.

use std::collections::HashMap;
use std::io::{self, Write};
use std::sync::Arc;

use crate::agents::{AgentKey, Roster};
use crate::config::SessionConfig;
use crate::input::FrameError;
use crate::model::Model;
use crate::output::tick::TickWriter;
use crate::output::xml::Dialect;
use crate::replay::Session;

/// How the agents run and what is written.
#[derive(Debug, Clone)]
pub struct Options {
    /// The agent key of a line.
    pub key: AgentKey,
    /// The sessions' settings; each agent's seed is `agent_seed` of its seed.
    pub session: SessionConfig,
    /// XML dialect of the actions.
    pub dialect: Dialect,
    /// Indent the XML.
    pub pretty: bool,
    /// Write the actions.
    pub actions: bool,
    /// Write the trace, and how.
    pub trace: Option<TraceKind>,
    /// Explain each tick in the JSON trace.
    pub why: bool,
    /// Worker threads (at least 1).
    pub threads: usize,
}

impl Options {
    /// Agents named by `key`, their sessions as `session` says: BML
    /// actions, no trace, one thread.
    pub fn new(key: AgentKey, session: SessionConfig) -> Options {
        Options {
            key,
            session,
            dialect: Dialect::Bml,
            pretty: false,
            actions: true,
            trace: None,
            why: false,
            threads: 1,
        }
    }
}

pub use crate::output::tick::TraceKind;

/// A line that was not used.
#[derive(Debug, Clone, PartialEq)]
pub struct Bad {
    /// Its number in the input, from 1.
    pub line: u64,
    /// Its agent, when it named one.
    pub agent: Option<String>,
    /// What is wrong.
    pub error: FrameError,
}

/// Counts over the whole stream.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Agents started.
    pub agents: u64,
    /// Agents ended by an `end` line.
    pub ended: u64,
    /// Ticks run.
    pub ticks: u64,
    /// Actions emitted.
    pub actions: u64,
}

pub use crate::agents::agent_seed;

struct Member {
    id: String,
    session: Session,
}

/// One worker: its agents and its output buffers for a batch.
struct Worker {
    /// How its ticks are written.
    writer: TickWriter,
    members: Vec<Option<Member>>,
    /// (batch position, member, ends the agent).
    items: Vec<(usize, usize, bool)>,
    actions: Vec<u8>,
    trace: Vec<u8>,
    /// (batch position, actions end, trace end, acted): each piece starts
    /// where the previous ended.
    pieces: Vec<(usize, usize, usize, bool)>,
    bad: Vec<(usize, FrameError)>,
}

/// The agents of a stream.
pub struct Crowd {
    model: Arc<Model>,
    /// How agents are made (key, settings, seeds): as [`crate::Agents`] makes them.
    roster: Roster,
    ids: HashMap<String, (usize, usize)>,
    workers: Vec<Worker>,
    next_worker: usize,
    stats: Stats,
    /// Stop at the first bad line: nothing after it is written or counted
    /// (another worker may have ticked past it; the run ends there).
    strict: bool,
    /// Under `strict`, the agents a batch started or ended, by position:
    /// those past the first bad line are not counted.
    changes: Vec<(usize, Change)>,
}

/// An agent a line started or ended.
enum Change {
    Started(String),
    Ended,
}

impl Crowd {
    /// No agents yet.
    pub fn new(model: &Arc<Model>, opts: Options) -> Self {
        let roster = Roster::new(opts.key.clone(), opts.session).explaining(opts.why);
        let workers = (0..opts.threads.max(1))
            .map(|_| Worker {
                writer: TickWriter::new(opts.actions.then_some((opts.dialect, opts.pretty)), opts.trace),
                members: Vec::new(),
                items: Vec::new(),
                actions: Vec::new(),
                trace: Vec::new(),
                pieces: Vec::new(),
                bad: Vec::new(),
            })
            .collect();
        Crowd {
            model: Arc::clone(model),
            roster,
            ids: HashMap::new(),
            workers,
            next_worker: 0,
            stats: Stats::default(),
            strict: false,
            changes: Vec::new(),
        }
    }

    /// Stop at the first bad line (`--strict`): a batch is written and
    /// counted up to it, and it is the one bad line returned.
    pub fn stopping_at_the_first_bad_line(mut self) -> Self {
        self.strict = true;
        self
    }

    /// Whether it stops at the first bad line.
    pub fn stops_at_the_first_bad_line(&self) -> bool {
        self.strict
    }

    /// Counts so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Run every agent, and those to come, on a reloaded profile: each
    /// keeps its state as [`Session::swap_model`] carries it over. The
    /// agent key and `end` stay what they were.
    pub fn swap_model(&mut self, model: &Arc<Model>) {
        self.model = Arc::clone(model);
        for w in &mut self.workers {
            for m in w.members.iter_mut().flatten() {
                m.session.swap_model(Arc::clone(model));
            }
        }
    }

    /// Agents alive now.
    pub fn alive(&self) -> usize {
        self.ids.len()
    }

    /// Run a batch of lines (`(number, text)`): write its actions and
    /// trace in the lines' order and return the lines not used.
    pub fn feed(
        &mut self,
        lines: &[(u64, String)],
        actions: &mut impl Write,
        trace: &mut impl Write,
    ) -> io::Result<Vec<Bad>> {
        let mut bad = Vec::new();
        for w in &mut self.workers {
            w.items.clear();
        }
        self.changes.clear();
        for (pos, (n, line)) in lines.iter().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let (agent, end) = match self.roster.route(line) {
                Ok(r) => r,
                Err(error) => {
                    bad.push(Bad {
                        line: *n,
                        agent: None,
                        error,
                    });
                    if self.strict {
                        break;
                    }
                    continue;
                }
            };
            let (worker, member) = match self.ids.get(agent.as_ref()) {
                Some(&slot) => slot,
                None if end => continue,
                None => {
                    if self.strict {
                        self.changes.push((pos, Change::Started(agent.to_string())));
                    }
                    self.start(&agent)
                }
            };
            if end {
                self.ids.remove(agent.as_ref());
                self.stats.ended += 1;
                if self.strict {
                    self.changes.push((pos, Change::Ended));
                }
            }
            if let Some(w) = self.workers.get_mut(worker) {
                w.items.push((pos, member, end));
            }
        }
        let strict = self.strict;
        if self.workers.len() == 1 {
            for w in &mut self.workers {
                w.run(lines, strict);
            }
        } else {
            std::thread::scope(|s| {
                for w in &mut self.workers {
                    s.spawn(move || w.run(lines, strict));
                }
            });
        }
        self.write(lines, actions, trace, &mut bad)?;
        bad.sort_by_key(|b| b.line);
        if strict {
            bad.truncate(1);
        }
        Ok(bad)
    }

    /// A new agent on the next worker in turn.
    fn start(&mut self, id: &str) -> (usize, usize) {
        let worker = self.next_worker;
        self.next_worker = (self.next_worker + 1) % self.workers.len().max(1);
        let session = self.roster.session(&self.model, id);
        let member = Member {
            id: id.to_string(),
            session,
        };
        let index = match self.workers.get_mut(worker) {
            Some(w) => {
                w.members.push(Some(member));
                w.members.len() - 1
            }
            None => 0,
        };
        self.ids.insert(id.to_string(), (worker, index));
        self.stats.agents += 1;
        (worker, index)
    }

    /// The workers' pieces, in the lines' order.
    fn write(
        &mut self,
        lines: &[(u64, String)],
        actions: &mut impl Write,
        trace: &mut impl Write,
        bad: &mut Vec<Bad>,
    ) -> io::Result<()> {
        // Under `strict`, output stops at the first bad line: a routing
        // error (routing stopped there) or a worker's (each stops at its
        // own first).
        let until = match self.strict {
            true => {
                let routed = bad.first().and_then(|b| lines.iter().position(|l| l.0 == b.line));
                let ticked = self.workers.iter().filter_map(|w| w.bad.first().map(|b| b.0)).min();
                routed.into_iter().chain(ticked).min().unwrap_or(usize::MAX)
            }
            false => usize::MAX,
        };
        // What lines past it started or ended is not counted.
        for (_, change) in self.changes.drain(..).filter(|(pos, _)| *pos >= until) {
            match change {
                Change::Started(id) => {
                    self.stats.agents = self.stats.agents.saturating_sub(1);
                    self.ids.remove(&id);
                }
                Change::Ended => self.stats.ended = self.stats.ended.saturating_sub(1),
            }
        }
        // Each worker's pieces are in line order: merge them.
        let mut heads = vec![0usize; self.workers.len()];
        let mut starts = vec![(0usize, 0usize); self.workers.len()];
        loop {
            let next = self
                .workers
                .iter()
                .enumerate()
                .filter_map(|(i, w)| {
                    w.pieces
                        .get(heads.get(i).copied().unwrap_or(usize::MAX))
                        .map(|p| (p.0, i))
                })
                .filter(|(pos, _)| *pos < until)
                .min();
            let Some((_, i)) = next else { break };
            let (Some(w), Some(head), Some(start)) = (self.workers.get(i), heads.get_mut(i), starts.get_mut(i)) else {
                break;
            };
            if let Some(&(_, a_end, t_end, acted)) = w.pieces.get(*head) {
                actions.write_all(w.actions.get(start.0..a_end).unwrap_or(&[]))?;
                trace.write_all(w.trace.get(start.1..t_end).unwrap_or(&[]))?;
                *start = (a_end, t_end);
                // Counted as written, so a summary counts what the output
                // has.
                self.stats.ticks += 1;
                self.stats.actions += u64::from(acted);
            }
            *head += 1;
        }
        for w in &mut self.workers {
            for (pos, error) in w.bad.drain(..) {
                let line = lines.get(pos).map_or(0, |l| l.0);
                let agent = w
                    .items
                    .iter()
                    .find(|it| it.0 == pos)
                    .and_then(|it| w.members.get(it.1))
                    .and_then(|m| m.as_ref().map(|m| m.id.clone()));
                bad.push(Bad { line, agent, error });
            }
            // Ended agents' sessions go once their lines are done.
            for &(_, member, end) in &w.items {
                if end {
                    if let Some(slot) = w.members.get_mut(member) {
                        *slot = None;
                    }
                }
            }
        }
        Ok(())
    }
}

impl Worker {
    /// Tick this worker's lines of a batch.
    fn run(&mut self, lines: &[(u64, String)], strict: bool) {
        self.actions.clear();
        self.trace.clear();
        self.pieces.clear();
        for &(pos, member, end) in &self.items {
            let (Some(Some(m)), Some((_, line))) = (self.members.get_mut(member), lines.get(pos)) else {
                continue;
            };
            if end {
                continue;
            }
            let done = match m.session.feed(line) {
                Ok(Some(done)) => done,
                Ok(None) => continue,
                Err(e) => {
                    self.bad.push((pos, e));
                    if strict {
                        break;
                    }
                    continue;
                }
            };
            let acted = done.tick.action.is_some();
            // Writing into memory cannot fail.
            let _ = self
                .writer
                .write(&done, Some(&m.id), &mut self.actions, &mut self.trace);
            self.pieces.push((pos, self.actions.len(), self.trace.len(), acted));
        }
    }
}
