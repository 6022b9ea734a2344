//! Harnesses shared by the fuzz targets (`fuzz/`) and the regression tests
//! that replay their findings (`tests/hostile.rs`).
//!
//! Each takes arbitrary input, drives one front door of appraise with it,
//! and checks the invariants that must hold whatever the input. A violated
//! invariant is returned as an `Err` (the callers turn it into a failure),
//! so this module, like the rest of `src/`, does not panic.

use std::sync::{Arc, OnceLock};

use crate::diag::{Code, render};
use crate::engine::Tick;
use crate::input::LineReader;
use crate::model::Model;
use crate::output::trace;
use crate::profile::{self, Loaded, ProfileSource};
use crate::replay::Session;
use crate::scenario;
use crate::source::SourceMap;

/// The embedded default profile's model, built once per process.
pub fn default_model() -> Result<Arc<Model>, String> {
    static MODEL: OnceLock<Option<Arc<Model>>> = OnceLock::new();
    MODEL
        .get_or_init(|| profile::load(ProfileSource::embedded()).model)
        .clone()
        .ok_or_else(|| "the default profile does not load".to_string())
}

/// Codes whose diagnostics concern the profile as a whole and may have no
/// position.
const UNPOSITIONED: [Code; 5] = [
    Code::MissingProperty,
    Code::Hierarchy,
    Code::MissingFolder,
    Code::Io,
    Code::Limit,
];

/// Every error is positioned (or of a profile-wide kind) and renders.
fn diagnostics_sound(loaded: &Loaded) -> Result<(), String> {
    for d in &loaded.diagnostics {
        if d.is_error() && d.span.is_none() && !UNPOSITIONED.contains(&d.code) {
            return Err(format!("unpositioned error {}: {}", d.code.as_str(), d.message));
        }
        let _ = render::human(d, &loaded.sources);
        let _ = crate::output::diagnostics::line(d, &loaded.sources);
    }
    if loaded.model.is_some() == loaded.diagnostics.iter().any(|d| d.is_error()) {
        return Err("a model was built despite errors, or none without one".to_string());
    }
    Ok(())
}

/// Any text as `motives/interact.motive`.
pub fn check_motive_text(text: &str) -> Result<(), String> {
    diagnostics_sound(&profile::load(
        ProfileSource::embedded().with_file("motives/interact.motive", text),
    ))
}

/// Any text as one of the default profile's TOML files (chosen by `which`).
pub fn check_table_text(which: u8, text: &str) -> Result<(), String> {
    let tables: Vec<String> = ProfileSource::embedded()
        .files
        .into_iter()
        .map(|(p, _)| p)
        .filter(|p| p.ends_with(".toml"))
        .collect();
    let Some(path) = tables.get(usize::from(which) % tables.len().max(1)) else {
        return Ok(());
    };
    diagnostics_sound(&profile::load(ProfileSource::embedded().with_file(path, text)))
}

/// Any byte stream as percept frames, through the bounded line reader.
/// Every accepted tick must satisfy the engine's invariants and write a
/// trace line that is valid JSON.
pub fn replay_bytes(data: &[u8]) -> Result<(), String> {
    let model = default_model()?;
    let mut session = Session::new(&model, crate::config::SessionConfig::seeded(0));
    let mut lines = LineReader::new(data).with_limit(4096);
    let mut buf = Vec::new();
    while let Some((_, line)) = lines.next_line().map_err(|e| e.to_string())? {
        let Ok(text) = line else { continue };
        if let Ok(Some(t)) = session.feed(text).map(|t| t.map(|t| t.tick)) {
            tick_invariants(&model, t)?;
            buf.clear();
            trace::write_line(&mut buf, &model, t, None, false).map_err(|e| e.to_string())?;
            let text = std::str::from_utf8(&buf).map_err(|e| format!("trace line is not UTF-8: {e}"))?;
            trace::read_line(text.trim_end()).map_err(|e| format!("trace line does not read back: {e}"))?;
        }
    }
    Ok(())
}

/// What must hold after any tick: S, arousal and valence in [-1, 1], a
/// finite angle in [0, 360), blend weights summing to 1, the winner the
/// highest active motive, inhibition exactly below the first active one.
pub fn tick_invariants(model: &Model, t: &Tick) -> Result<(), String> {
    let unit = |x: f64| x.is_finite() && (-1.0..=1.0).contains(&x);
    if !unit(t.arousal) || !unit(t.valence) {
        return Err(format!(
            "arousal {} or valence {} outside [-1, 1]",
            t.arousal, t.valence
        ));
    }
    if !(t.emotion.angle_deg().is_finite() && (0.0..360.0).contains(&t.emotion.angle_deg())) {
        return Err(format!("angle {} outside [0, 360)", t.emotion.angle_deg()));
    }
    let [(_, a), (_, b)] = model.space().blend(&t.emotion);
    if !((a + b - 1.0).abs() < 1e-9 && (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b)) {
        return Err(format!("blend weights {a} and {b}"));
    }
    let mut first_active = None;
    for (i, r) in t.motives.iter().enumerate() {
        if let Some(s) = r.satisfaction {
            if !unit(s) {
                return Err(format!("motive {i}: S = {s} outside [-1, 1]"));
            }
        }
        if r.inhibited != first_active.is_some() {
            return Err(format!(
                "motive {i}: inhibited is {} with the first active motive at {first_active:?}",
                r.inhibited
            ));
        }
        if r.active && first_active.is_none() {
            first_active = Some(i);
        }
    }
    if t.winner.map(|w| w.index()) != first_active {
        return Err(format!(
            "winner {:?} is not the highest active motive {first_active:?}",
            t.winner
        ));
    }
    if t.motives.len() != model.motives().len() {
        return Err("report size differs from the model".to_string());
    }
    Ok(())
}

/// Any text as a scenario file: loads or is refused with positioned
/// diagnostics; runs if it loads and is not too long for a fuzz iteration.
pub fn check_scenario_text(text: &str) -> Result<(), String> {
    let model = default_model()?;
    let mut sources = SourceMap::default();
    match scenario::load_text("fuzz.toml".as_ref(), text.to_string(), &model, &mut sources) {
        Ok(s) => {
            let short = match &s.input {
                scenario::Input::Timeline(frames) => frames.len() <= 20_000,
                scenario::Input::Recording(_) => true,
            };
            if short {
                let outcome = scenario::run(&model, &s);
                for t in &outcome.ticks {
                    tick_invariants(&model, t)?;
                }
            }
            Ok(())
        }
        Err(diags) => {
            for d in &diags {
                if d.is_error() && d.span.is_none() && !UNPOSITIONED.contains(&d.code) && d.code != Code::Scenario {
                    return Err(format!("unpositioned error {}: {}", d.code.as_str(), d.message));
                }
                let _ = render::human(d, &sources);
            }
            Ok(())
        }
    }
}

/// `appraise fmt` on any text: it formats or refuses; what it formats
/// formats to itself again and parses to the same tree.
pub fn format_text(text: &str) -> Result<(), String> {
    use crate::source::FileId;
    use crate::syntax::{format, parse_strict, show_file};
    let Ok(once) = format::format(text) else { return Ok(()) };
    let twice = format::format(&once).map_err(|d| format!("the formatted text is refused: {}", d.message))?;
    if twice != once {
        return Err(format!("formatting is not idempotent:\n{once}\n---\n{twice}"));
    }
    let tree = |t: &str| parse_strict(FileId(0), t).map(|(f, _)| show_file(&f)).ok();
    if tree(text) != tree(&once) {
        return Err(format!("the formatted text parses to another tree:\n{once}"));
    }
    Ok(())
}

/// The language server on any byte stream, framing and JSON included: it
/// answers or refuses, never panics, and ends when the stream does.
#[cfg(feature = "lsp")]
pub fn lsp_stream(data: &[u8]) -> Result<(), String> {
    let (conn, transport) = crate::lsp::transport::connect(std::io::Cursor::new(data.to_vec()), std::io::sink());
    // `exit` before `shutdown` or a broken frame are answers, not failures.
    let _ = crate::lsp::serve(conn);
    let _ = transport.join();
    Ok(())
}
