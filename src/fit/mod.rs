//! `appraise fit`: tune chosen numbers of a profile to annotated scenarios.
//!
//! A candidate is a value per parameter ([`params`]), written into the
//! profile's text exactly as the tuned copy will hold it (rounded to three
//! significant digits), loaded through `profile::load` like any profile,
//! and scored on the scenarios ([`score`]): the number of failed
//! expectations plus a fraction below one that gives the search a slope
//! toward meeting them and, once met, toward meeting them with a margin. [`cmaes`] searches the unit cube of
//! the bounds; each generation's candidates are evaluated on as many
//! threads as asked, and the results come back by index, so the search is
//! the same for a seed whatever the threads.

pub mod cmaes;
pub mod params;
pub mod report;
pub mod score;
pub mod spec;

use std::sync::Arc;

use crate::diag::{Code, Diagnostic};
use crate::model::Model;
use crate::profile::{self, ProfileSource};
use crate::scenario::{self, Scenario};
use crate::source::SourceMap;

pub use score::{Evaluation, ExpectScore, ScenarioScore};
pub use spec::{Bounded, Spec};

/// What a fit works on: the profile's text, the parameters, the scenarios
/// resolved once against the profile as written.
pub struct Problem {
    base: ProfileSource,
    model: Arc<Model>,
    params: Vec<Bounded>,
    train: Vec<Scenario>,
    holdout: Vec<Scenario>,
}

/// The result of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Where the search started (the fit file's `start`, else as written).
    pub before: Vec<f64>,
    /// The best values found (as they are written into the tuned copy).
    pub after: Vec<f64>,
    /// The objective before and after.
    pub value_before: f64,
    /// The objective of `after`.
    pub value_after: f64,
    /// Evaluations run.
    pub evaluations: u64,
    /// Generations run.
    pub generations: u64,
    /// Why the search stopped.
    pub stopped: Stop,
}

/// Why a search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// Every expectation of the fitted scenarios is met, with full margin.
    AllMet,
    /// The budget of evaluations is spent.
    Budget,
    /// The step size shrank to nothing: the search has converged.
    Converged,
    /// Asked to stop (SIGINT): the best found so far.
    Interrupted,
}

impl Stop {
    /// In words.
    pub fn as_str(self) -> &'static str {
        match self {
            Stop::AllMet => "every expectation is met",
            Stop::Budget => "the budget of evaluations is spent",
            Stop::Interrupted => "interrupted: the best found so far",
            Stop::Converged => "the search converged",
        }
    }
}

impl Problem {
    /// The profile as written, its fit file resolved, its scenarios loaded
    /// (diagnostics point into `sources`).
    pub fn new(base: ProfileSource, spec: &Spec, sources: &mut SourceMap) -> Result<Problem, Vec<Diagnostic>> {
        let loaded = profile::load(base.clone());
        let Some(model) = loaded.model else {
            return Err(loaded.diagnostics);
        };
        let mut diags = Vec::new();
        let mut load = |paths: &[std::path::PathBuf]| -> Vec<Scenario> {
            paths
                .iter()
                .filter_map(|p| match scenario::load(p, &model, sources) {
                    Ok(s) => Some(s),
                    Err(d) => {
                        diags.extend(d);
                        None
                    }
                })
                .collect()
        };
        let train = load(&spec.scenarios);
        let holdout = load(&spec.holdout);
        if diags.is_empty() && train.iter().all(|s| s.expects.is_empty()) {
            diags.push(
                Diagnostic::new(
                    Code::Fit,
                    "the scenarios to fit on have no `[[expect]]`: there is nothing to fit",
                )
                .help("annotate them with expectations: `from`, `to` and `emotion`, `winner` or `motive`"),
            );
        }
        if !diags.is_empty() {
            return Err(diags);
        }
        Ok(Problem {
            base,
            model,
            params: spec.params.clone(),
            train,
            holdout,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &[Bounded] {
        &self.params
    }

    /// Where the search starts, as the values would be written.
    pub fn start(&self) -> Vec<f64> {
        self.params
            .iter()
            .map(|b| params::rounded_within(b.start, b.min, b.max, b.param.integer))
            .collect()
    }

    /// The profile with these values written in.
    pub fn source_with(&self, values: &[f64]) -> ProfileSource {
        let params: Vec<_> = self.params.iter().map(|b| b.param.clone()).collect();
        params::apply(&self.base, &params, values)
    }

    /// Values in the unit cube of the bounds, as they would be written.
    pub fn values_at(&self, unit: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(unit)
            .map(|(b, u)| {
                params::rounded_within(
                    b.min + u.clamp(0.0, 1.0) * (b.max - b.min),
                    b.min,
                    b.max,
                    b.param.integer,
                )
            })
            .collect()
    }

    /// Where values lie in the unit cube of the bounds.
    pub fn unit_of(&self, values: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(values)
            .map(|(b, v)| ((v - b.min) / (b.max - b.min)).clamp(0.0, 1.0))
            .collect()
    }

    /// Score values on the fitted scenarios (`holdout`: on the held-out ones).
    pub fn evaluate(&self, values: &[f64], holdout: bool) -> Evaluation {
        let scenarios = if holdout { &self.holdout } else { &self.train };
        let loaded = profile::load(self.source_with(values));
        match loaded.model {
            Some(model) if score::same_layout(&self.model, &model) => score::evaluate(&model, scenarios),
            Some(_) => Evaluation::unusable(scenarios, "the values change the profile's layout".to_string()),
            None => {
                let why = loaded
                    .diagnostics
                    .first()
                    .map_or_else(|| "the profile does not load".to_string(), |d| d.message.clone());
                Evaluation::unusable(scenarios, why)
            }
        }
    }

    /// Whether there are held-out scenarios.
    pub fn has_holdout(&self) -> bool {
        !self.holdout.is_empty()
    }
}

/// Search for the best values: CMA-ES from the start values, each
/// generation evaluated on `threads` threads; `progress` hears the
/// evaluations run and the best objective after each generation.
/// `progress` hears the evaluations so far and the best objective after
/// each generation, and says whether to go on (`false`: stop with the
/// best found so far).
pub fn search(problem: &Problem, spec: &Spec, threads: usize, mut progress: impl FnMut(u64, f64) -> bool) -> Outcome {
    let before = problem.start();
    let value_before = problem.evaluate(&before, false).value;
    let mut best = (value_before, before.clone());
    let mut es = cmaes::Cmaes::new(&problem.unit_of(&before), 0.3, spec.population, spec.seed);
    let mut evaluations = 1u64;
    let mut generations = 0u64;
    let stopped = loop {
        // Every expectation met, each as deep inside as counts.
        if best.0 <= 0.0 {
            break Stop::AllMet;
        }
        if evaluations >= spec.evaluations {
            break Stop::Budget;
        }
        if es.sigma() < 1e-7 {
            break Stop::Converged;
        }
        let candidates = es.ask();
        let scored = evaluate_all(problem, &candidates, threads);
        evaluations += candidates.len() as u64;
        generations += 1;
        let mut objective = Vec::with_capacity(scored.len());
        for (values, value, penalty) in scored {
            // The first of equals wins, so the order of evaluation does not matter.
            if value < best.0 {
                best = (value, values);
            }
            objective.push(value + penalty);
        }
        es.tell(&objective);
        if !progress(evaluations, best.0) {
            break Stop::Interrupted;
        }
    };
    Outcome {
        before,
        after: best.1,
        value_before,
        value_after: best.0,
        evaluations,
        generations,
        stopped,
    }
}

/// Evaluate candidates (unit-cube points) on `threads` threads: per
/// candidate, its values, its objective and its out-of-bounds penalty, in
/// the candidates' order.
fn evaluate_all(problem: &Problem, candidates: &[Vec<f64>], threads: usize) -> Vec<(Vec<f64>, f64, f64)> {
    let one = |x: &Vec<f64>| {
        let (inside, penalty) = cmaes::project(x);
        let values = problem.values_at(&inside);
        let value = problem.evaluate(&values, false).value;
        (values, value, penalty)
    };
    let threads = threads.clamp(1, candidates.len().max(1));
    if threads == 1 {
        return candidates.iter().map(one).collect();
    }
    let chunk = candidates.len().div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = candidates
            .chunks(chunk)
            .map(|part| s.spawn(move || part.iter().map(one).collect::<Vec<_>>()))
            .collect();
        let mut out = Vec::with_capacity(candidates.len());
        for (h, part) in handles.into_iter().zip(candidates.chunks(chunk)) {
            match h.join() {
                Ok(done) => out.extend(done),
                // A worker cannot panic on a candidate (nothing in `src`
                // does); if one did, its candidates count as the worst.
                Err(_) => out.extend(
                    part.iter()
                        .map(|x| (problem.values_at(&cmaes::project(x).0), f64::INFINITY, 0.0)),
                ),
            }
        }
        out
    })
}
