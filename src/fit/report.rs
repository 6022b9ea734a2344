//! What a fit did, as data: the parameters before and after, each
//! scenario's expectations before and after, on the fitted and the
//! held-out scenarios, and the search's own figures. `fit` prints it as a
//! table or (`--json`) as one object; it holds nothing that depends on the
//! machine (no times, no thread count), so a seed gives the same report.

use serde::Serialize;

use super::{Evaluation, Outcome, Problem};
use crate::source::SourceMap;

/// The report of a fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The search's seed.
    pub seed: u64,
    /// Candidates per generation.
    pub population: usize,
    /// Evaluations run.
    pub evaluations: u64,
    /// Generations run.
    pub generations: u64,
    /// Why it stopped.
    pub stopped: String,
    /// The objective (failed expectations + mean distance) before and after.
    pub objective: [f64; 2],
    /// Every parameter.
    pub params: Vec<ParamRow>,
    /// The scenarios fitted on.
    pub fitted: SetReport,
    /// The held-out scenarios, if any.
    pub holdout: Option<SetReport>,
}

/// One parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamRow {
    /// Its name.
    pub name: String,
    /// The profile file it is written in.
    pub file: String,
    /// The line, from 1.
    pub line: usize,
    /// Bounds.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// As written in the profile fitted.
    pub written: f64,
    /// Where the search started.
    pub before: f64,
    /// As tuned.
    pub after: f64,
}

/// A set of scenarios before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SetReport {
    /// Expectations met before.
    pub passed_before: usize,
    /// Expectations met after.
    pub passed_after: usize,
    /// Expectations.
    pub total: usize,
    /// Per scenario.
    pub scenarios: Vec<ScenarioRow>,
}

/// One scenario before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioRow {
    /// Its name.
    pub name: String,
    /// Met before.
    pub passed_before: usize,
    /// Met after.
    pub passed_after: usize,
    /// Its expectations.
    pub expectations: Vec<ExpectRow>,
}

/// One expectation before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExpectRow {
    /// Where it is written (`file:line`).
    pub at: String,
    /// Met before.
    pub before: bool,
    /// Met after.
    pub after: bool,
    /// What was seen after, when not met.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

/// The report of a search on a problem; `sources` holds the scenario files.
pub fn build(problem: &Problem, outcome: &Outcome, seed: u64, population: usize, sources: &SourceMap) -> Report {
    let params = problem
        .params()
        .iter()
        .zip(outcome.before.iter().zip(&outcome.after))
        .map(|(b, (before, after))| {
            let (file, text) = problem
                .base
                .files
                .get(b.param.file)
                .map_or(("", ""), |(p, t)| (p.as_str(), t.as_str()));
            let line = text.get(..b.param.range.start).map_or(0, |t| t.matches('\n').count()) + 1;
            ParamRow {
                name: b.param.name.clone(),
                file: file.to_string(),
                line,
                min: b.min,
                max: b.max,
                written: b.param.value,
                before: *before,
                after: *after,
            }
        })
        .collect();
    let set = |holdout: bool| {
        let before = problem.evaluate(&outcome.before, holdout);
        let after = problem.evaluate(&outcome.after, holdout);
        compare(&before, &after, sources)
    };
    Report {
        seed,
        population,
        evaluations: outcome.evaluations,
        generations: outcome.generations,
        stopped: outcome.stopped.as_str().to_string(),
        objective: [outcome.value_before, outcome.value_after],
        params,
        fitted: set(false),
        holdout: problem.has_holdout().then(|| set(true)),
    }
}

fn compare(before: &Evaluation, after: &Evaluation, sources: &SourceMap) -> SetReport {
    let passed = |e: &Evaluation| e.total - e.failed;
    let mut scenarios = Vec::new();
    for (i, s) in after.scenarios.iter().enumerate() {
        let was = before.scenarios.get(i);
        let expectations: Vec<ExpectRow> = s
            .expectations
            .iter()
            .enumerate()
            .map(|(j, e)| ExpectRow {
                at: sources.locate(e.span),
                before: was.and_then(|w| w.expectations.get(j)).is_some_and(|x| x.passed),
                after: e.passed,
                failure: e.message.clone(),
            })
            .collect();
        scenarios.push(ScenarioRow {
            name: s.name.clone(),
            passed_before: expectations.iter().filter(|e| e.before).count(),
            passed_after: expectations.iter().filter(|e| e.after).count(),
            expectations,
        });
    }
    SetReport {
        passed_before: passed(before),
        passed_after: passed(after),
        total: after.total,
        scenarios,
    }
}
