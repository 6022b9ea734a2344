//! Explaining a live agent as it ticks (the dashboard): the same
//! [`Since`] and the same sentences as `appraise explain`, the moment
//! followed from each tick without writing it out, and the last tick said
//! in sentences when a board is sent (at most about 33 times a second).

use super::{Moment, Since};
use crate::engine::{Engagement, Slot, Tick, Why};
use crate::model::Model;
use crate::output::trace;
use crate::replay::Ticked;

/// A live agent's explainer.
#[derive(Debug)]
pub struct Live {
    since: Since,
    threshold: f64,
    /// The last tick's explanation and percepts (copied, reused).
    why: Option<Why>,
    percepts: Vec<Slot>,
    /// The last tick's trace line with `why`, when one is said.
    line: Vec<u8>,
}

impl Live {
    /// An explainer for agents of `model`.
    pub fn new(model: &Model) -> Live {
        Live {
            since: Since::default(),
            threshold: model.mood().as_ref().map_or(0.1, |m| m.threshold),
            why: None,
            percepts: Vec::new(),
            line: Vec::new(),
        }
    }

    /// Follow a tick (of a session that explains; one that does not leaves
    /// nothing to say).
    pub fn follow(&mut self, done: &Ticked<'_>) {
        let (model, t) = (done.model, done.tick);
        let name = |m: crate::model::MotiveId| model.motives().get(m.index()).map(|m| m.name.as_str());
        self.since.follow_moment(
            Moment {
                t: t.t,
                winner: t.winner.and_then(name),
                emotion: model.space().name(t.emotion.emotion),
                zone: model
                    .arousal()
                    .zones
                    .get(t.zone.index())
                    .map_or("", |z| z.name.as_str()),
                mood: t.mood.map(|m| m.valence),
                motives: model
                    .motives()
                    .iter()
                    .zip(&t.motives)
                    .map(|(m, r)| (m.name.as_str(), Engagement::of(r.engaged).as_str())),
            },
            self.threshold,
        );
        match (done.why, self.why.as_mut()) {
            (Some(why), Some(kept)) => kept.clone_from(why),
            (Some(why), None) => self.why = Some(why.clone()),
            (None, _) => self.why = None,
        }
        self.percepts.clear();
        self.percepts.extend_from_slice(done.percepts);
    }

    /// The last tick followed (`tick`, as the board keeps it), in the
    /// sentences of `appraise explain`; none before a tick or without
    /// explanations.
    pub fn sentences(&mut self, model: &Model, tick: &Tick, resync: bool) -> Vec<String> {
        let Some(why) = &self.why else { return Vec::new() };
        self.line.clear();
        let id = tick.action.as_ref().map(|a| a.id());
        let written = trace::write_full(
            &mut self.line,
            model,
            tick,
            id.as_deref(),
            resync,
            None,
            Some((why, &self.percepts)),
        );
        let Ok(text) = written.map(|()| String::from_utf8_lossy(&self.line).into_owned()) else {
            return Vec::new();
        };
        match trace::read_line(&text) {
            Ok(line) => super::explained(model, &line, &self.since).map_or_else(|_| Vec::new(), |e| e.sentences),
            Err(_) => Vec::new(),
        }
    }
}
