//! Running a scenario: every tick kept, the golden text built.

use std::sync::Arc;

use super::expect::{self, Failure};
use super::resolve::{Input, Scenario};
use crate::engine::Tick;
use crate::model::Model;
use crate::output::trace;
use crate::output::xml::{self, Dialect};
use crate::replay::Session;

/// What a scenario run produced.
#[derive(Debug)]
pub struct Outcome {
    /// Every tick.
    pub ticks: Vec<Tick>,
    /// Failed expectations.
    pub failures: Vec<Failure>,
    /// The outcome as text: digest lines, then the actions (BML).
    pub golden: String,
    /// Recording lines that were not valid frames: (line, error).
    pub bad_lines: Vec<(usize, String)>,
}

/// Run a scenario on a model.
pub fn run(model: &Arc<Model>, scenario: &Scenario) -> Outcome {
    let (ticks, bad_lines) = ticks(model, scenario);
    let failures = expect::check(model, &scenario.expects, &ticks);
    let golden = golden_text(model, scenario, &ticks);
    Outcome {
        ticks,
        failures,
        golden,
        bad_lines,
    }
}

/// Every tick of a scenario, and the recording lines that were not valid
/// frames: (line, error).
pub fn ticks(model: &Arc<Model>, scenario: &Scenario) -> (Vec<Tick>, Vec<(usize, String)>) {
    let mut session = Session::new(model, scenario.config());
    let mut ticks = Vec::new();
    let mut bad_lines = Vec::new();
    match &scenario.input {
        Input::Timeline(frames) => ticks.extend(frames.iter().map(|f| session.feed_frame(f).tick.clone())),
        Input::Recording(text) => {
            for (i, line) in text.strip_prefix('\u{feff}').unwrap_or(text).lines().enumerate() {
                match session.feed(line) {
                    Ok(Some(t)) => ticks.push(t.tick.clone()),
                    Ok(None) => {}
                    Err(e) => bad_lines.push((i + 1, e.to_string())),
                }
            }
        }
    }
    (ticks, bad_lines)
}

/// The golden text: a header, one digest line per tick, then each action as
/// a BML document.
pub fn golden_text(model: &Model, scenario: &Scenario, ticks: &[Tick]) -> String {
    let mut out = format!(
        "# appraise scenario `{}`, seed {}: {} ticks\n",
        scenario.name,
        scenario.seed,
        ticks.len()
    );
    out.push_str("# tick, t, arousal, valence, emotion, winner, engaged motives' S (~ inactive), !action\n");
    for t in ticks {
        let id = t.action.as_ref().map(xml::action_id);
        out.push_str(&trace::digest_line(model, t, id.as_deref()));
        out.push('\n');
    }
    out.push_str("# actions\n");
    let mut buf = Vec::new();
    for t in ticks {
        if let Some(a) = &t.action {
            let _ = xml::write_action(&mut buf, model, t, a, Dialect::Bml, false);
        }
    }
    out.push_str(&String::from_utf8_lossy(&buf));
    out
}
