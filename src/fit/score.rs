//! Scoring a model on annotated scenarios: per expectation, met or not,
//! how far when not and how safely when met; overall, the failures counted
//! plus a fraction below 1 (from the mean distance while some fail, from
//! the mean shortfall of margin once none does), so fewer failures always
//! win, among equals the nearer run, and once all are met the one deeper
//! inside what is acceptable.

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
    /// How safely it is met, in [0, 1] (0 when not met).
    pub margin: f64,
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
    let (mut failed, mut total, mut distance, mut margin) = (0usize, 0usize, 0.0f64, 0.0f64);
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
                    margin: if failure.is_none() {
                        expect::margin(model, e, &ticks)
                    } else {
                        0.0
                    },
                    message: failure.map(|f| f.message),
                    distance: d,
                }
            })
            .collect();
        failed += expectations.iter().filter(|e| !e.passed).count();
        total += expectations.len();
        distance += expectations.iter().map(|e| e.distance).sum::<f64>();
        margin += expectations.iter().map(|e| e.margin).sum::<f64>();
        out.push(ScenarioScore {
            name: s.name.clone(),
            expectations,
        });
    }
    let mean = |x: f64| if total > 0 { x / total as f64 } else { 0.0 };
    // While some fail, the slope is their distance; once none does, the
    // margin (a run that meets everything ranks above any that does not).
    let fraction = if failed > 0 {
        0.5 + 0.5 * mean(distance)
    } else {
        0.5 * (1.0 - mean(margin))
    };
    Evaluation {
        value: failed as f64 + fraction.clamp(0.0, 0.999),
        failed,
        total,
        scenarios: out,
        unusable: None,
    }
}

/// Whether two models have the same names in the same places, so that
/// scenarios resolved against one run on the other.
pub fn same_layout(a: &Model, b: &Model) -> bool {
    let motives = |m: &Model| m.motives().iter().map(|x| x.name.clone()).collect::<Vec<_>>();
    let channels = |m: &Model| {
        m.channels()
            .iter()
            .map(|c| (c.name.clone(), c.kind.clone()))
            .collect::<Vec<_>>()
    };
    motives(a) == motives(b)
        && channels(a) == channels(b)
        && a.space().names().eq(b.space().names())
        && a.behaviours().gestures.len() == b.behaviours().gestures.len()
        && a.arousal().zones.len() == b.arousal().zones.len()
}
