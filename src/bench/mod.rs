//! `appraise bench`: many independent agents, one shared compiled profile,
//! realistic synthetic frames.
//!
//! The workload (`workload.toml`, a scenario) is one minute of situations:
//! nobody there, an approach, a greeting, a lively conversation, lost
//! engagement, a person too close, a command, a new partner. Agent `i`
//! starts at its own offset in the loop, so at every tick the agents are in
//! different situations; each agent gets its own monotonic clock.

use std::sync::Arc;
use std::time::Instant;

use crate::diag::Diagnostic;
use crate::engine::{self, Agent, Frame, Tick};
use crate::model::Model;
use crate::scenario::{self, Input};
use crate::source::SourceMap;

const WORKLOAD: &str = include_str!("workload.toml");

/// What a bench run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Agents driven.
    pub agents: usize,
    /// Ticks per agent.
    pub ticks: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the ticking, in seconds.
    pub seconds: f64,
    /// Actions emitted in all.
    pub actions: u64,
    /// Bytes of state per agent (inline and heap).
    pub bytes_per_agent: usize,
}

impl Report {
    /// Agent-ticks run.
    pub fn agent_ticks(&self) -> f64 {
        self.agents as f64 * self.ticks as f64
    }

    /// Throughput.
    pub fn agent_ticks_per_s(&self) -> f64 {
        self.agent_ticks() / self.seconds.max(1e-12)
    }

    /// Time per agent-tick.
    pub fn ns_per_agent_tick(&self) -> f64 {
        self.seconds * 1e9 / self.agent_ticks().max(1.0)
    }
}

/// The workload's frames for a model (it needs the default profile's channel
/// names); on a mismatch, the diagnostics and their sources.
pub fn workload(model: &Model) -> Result<Vec<Frame>, (Vec<Diagnostic>, SourceMap)> {
    let mut sources = SourceMap::default();
    match scenario::load_text("bench workload".as_ref(), WORKLOAD.to_string(), model, &mut sources) {
        Ok(s) => match s.input {
            Input::Timeline(frames) if !frames.is_empty() => Ok(frames),
            _ => Err((Vec::new(), sources)),
        },
        Err(d) => Err((d, sources)),
    }
}

/// Drive `agents` agents for `ticks` ticks each over the frames, on
/// `threads` threads (agents split evenly).
pub fn run(model: &Arc<Model>, frames: &[Frame], agents: usize, ticks: u64, threads: usize, seed: u64) -> Report {
    let threads = threads.clamp(1, agents.max(1));
    let mut population: Vec<Agent> = (0..agents)
        .map(|i| Agent::with_seed(model, seed.wrapping_add(i as u64)))
        .collect();
    let bytes_per_agent = population.first().map_or(0, Agent::footprint);
    let chunk = agents.div_ceil(threads).max(1);
    let start = Instant::now();
    let actions: u64 = std::thread::scope(|scope| {
        let workers: Vec<_> = population
            .chunks_mut(chunk)
            .enumerate()
            .map(|(c, group)| scope.spawn(move || drive(model, frames, group, c * chunk, ticks)))
            .collect();
        workers.into_iter().map(|w| w.join().unwrap_or(0)).sum()
    });
    let seconds = start.elapsed().as_secs_f64();
    Report {
        agents,
        ticks,
        threads,
        seconds,
        actions,
        bytes_per_agent,
    }
}

/// The frame stride between neighbouring agents (a prime).
const STRIDE: usize = 7919;

/// One worker: ticks outer, agents inner, one reused report.
fn drive(model: &Model, frames: &[Frame], group: &mut [Agent], first: usize, ticks: u64) -> u64 {
    let mut report = Tick::new(model);
    let mut actions = 0;
    let len = frames.len().max(1);
    // A fixed stride spreads the agents over the whole loop: agent `first +
    // i` is at frame `((first + i) * STRIDE + tick) % len`, stepped here
    // without a division per agent (the harness's cost is not the tick's).
    let stride = STRIDE % len;
    for tick in 0..ticks {
        let t = tick as f64 * 0.1;
        let mut at = (first * STRIDE + tick as usize) % len;
        for agent in group.iter_mut() {
            if let Some(frame) = frames.get(at) {
                engine::tick_at(model, agent, &frame.slots, t, &mut report);
                actions += u64::from(report.action.is_some());
            }
            at += stride;
            if at >= len {
                at -= len;
            }
        }
    }
    actions
}
