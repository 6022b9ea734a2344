//! Scoring a model on annotated scenarios: per expectation, met or not and
//! how far; overall, the failures counted plus the mean distance (below 1),
//! so fewer failures always win and, among equals, the nearer run.

use std::sync::Arc;

use crate::model::Model;
use crate::scenario::{self, Scenario, expect};
use crate::source::Span;

/// How a model does on a set of scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Failed expectations + mean distance (in [0, 1)); lower is better.
    pub value: f64,
    /// Failed expectations.
    pub failed: usize,
    /// All expectations.
    pub total: usize,
    /// Per scenario.
    pub scenarios: Vec<ScenarioScore>,
    /// Why the model could not be used, if it could not.
    pub unusable: Option<String>,
}

/// One scenario's expectations.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioScore {
    /// Its name.
    pub name: String,
    /// Its expectations, in the file's order.
    pub expectations: Vec<ExpectScore>,
}

/// One expectation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectScore {
    /// Where it is written.
    pub span: Span,
    /// Whether it is met.
    pub passed: bool,
    /// What was seen instead, when not.
    pub message: Option<String>,
    /// How far the run is from it, in [0, 1].
    pub distance: f64,
}

impl Evaluation {
    /// The worst score: a candidate whose profile does not load.
    pub fn unusable(scenarios: &[Scenario], why: String) -> Evaluation {
        let total = scenarios.iter().map(|s| s.expects.len()).sum();
        Evaluation {
            value: total as f64 + 1.0,
            failed: total,
            total,
            scenarios: Vec::new(),
            unusable: Some(why),
        }
    }
}

/// Run every scenario on a model and score it.
pub fn evaluate(model: &Arc<Model>, scenarios: &[Scenario]) -> Evaluation {
    let mut out = Vec::with_capacity(scenarios.len());
    let (mut failed, mut total, mut distance) = (0usize, 0usize, 0.0f64);
    for s in scenarios {
        let (ticks, _) = scenario::ticks(model, s);
        let expectations: Vec<ExpectScore> = s
            .expects
            .iter()
            .map(|e| {
                let failure = expect::check_one(model, e, &ticks);
                let d = if failure.is_some() {
                    expect::distance(model, e, &ticks).max(1e-6)
                } else {
                    0.0
                };
                ExpectScore {
                    span: e.span,
                    passed: failure.is_none(),
                    message: failure.map(|f| f.message),
                    distance: d,
                }
            })
            .collect();
        failed += expectations.iter().filter(|e| !e.passed).count();
        total += expectations.len();
        distance += expectations.iter().map(|e| e.distance).sum::<f64>();
        out.push(ScenarioScore {
            name: s.name.clone(),
            expectations,
        });
    }
    let mean = if total > 0 { distance / total as f64 } else { 0.0 };
    Evaluation {
        value: failed as f64 + mean.min(0.999),
        failed,
        total,
        scenarios: out,
        unusable: None,
    }
}

/// Whether two models have the same names in the same places, so that
/// scenarios resolved against one run on the other.
pub fn same_layout(a: &Model, b: &Model) -> bool {
    let motives = |m: &Model| m.motives.iter().map(|x| x.name.clone()).collect::<Vec<_>>();
    let channels = |m: &Model| {
        m.channels
            .iter()
            .map(|c| (c.name.clone(), c.kind.clone()))
            .collect::<Vec<_>>()
    };
    motives(a) == motives(b)
        && channels(a) == channels(b)
        && a.space.names().eq(b.space.names())
        && a.behaviours.gestures.len() == b.behaviours.gestures.len()
        && a.arousal.zones.len() == b.arousal.zones.len()
}
