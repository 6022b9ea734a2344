//! A tick as the package keeps it: a copy of the engine's report, its
//! action's XML and, from a session that explains, why. `Tick` shows it
//! to Python; a pickle carries it between processes.

use std::sync::Arc;

use appraise_core::engine::{Slot, Tick as Report, Why};
use appraise_core::output::xml;
use appraise_core::replay::{Session, Ticked};

/// How a session's actions are written.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Actions {
    pub(crate) dialect: xml::Dialect,
    pub(crate) pretty: bool,
}

/// A tick as kept for Python: the report, and what the trace line and
/// the action need besides it.
pub(crate) struct Record {
    pub(crate) report: Report,
    pub(crate) resync: bool,
    pub(crate) action: Option<String>,
    /// The explanation and the percepts it speaks of, from a session
    /// that explains (`why=True`).
    pub(crate) why: Option<Box<(Why, Vec<Slot>)>>,
}

impl Record {
    /// Keep the tick `session` just ran: a copy of its report, its
    /// action's XML and, when the session explains, why.
    pub(crate) fn of(session: &Session, actions: Actions, agent: Option<&str>) -> Record {
        Record::of_ticked(session.last_ticked(), actions, agent)
    }

    /// Keep a tick as handed out by a session (`--tick-rate` mode).
    pub(crate) fn of_ticked(ticked: Ticked<'_>, actions: Actions, agent: Option<&str>) -> Record {
        let model = ticked.model;
        let resync = ticked.resync;
        let report = ticked.tick;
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
            why: ticked.why.map(|w| Box::new((w.clone(), ticked.percepts.to_vec()))),
        }
    }
}

/// What a frame of a run gave: a tick (and its agent, in a crowd), or
/// nothing (a blank line, a frame passed over, an agent's end).
pub(crate) type Done = Option<(Record, Option<Arc<str>>)>;
