//! The fit file: what to tune, within which bounds, against which
//! scenarios; read with positioned diagnostics like every profile file.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::params::{self, Param};
use crate::diag::{Code, Diagnostic};
use crate::profile::ProfileSource;
use crate::source::{SourceFile, SourceMap, Span};
use crate::tables::{self, Spanned};

/// Most evaluations a fit may run.
pub const MAX_EVALUATIONS: u64 = 1_000_000;

/// Most parameters a fit may tune.
pub const MAX_PARAMS: usize = 64;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FitFile {
    /// Scenario files or folders the search is scored on.
    scenarios: Spanned<Vec<Spanned<String>>>,
    /// Scenario files or folders only reported, never searched on.
    #[serde(default)]
    holdout: Vec<Spanned<String>>,
    /// Seed of the search.
    seed: Option<Spanned<i64>>,
    /// Budget of evaluations.
    evaluations: Option<Spanned<i64>>,
    /// Candidates per generation.
    population: Option<Spanned<i64>>,
    /// The parameters.
    #[serde(default)]
    param: Vec<Spanned<ParamTable>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamTable {
    name: Spanned<String>,
    min: Spanned<f64>,
    max: Spanned<f64>,
    /// Where the search starts (default: the value written).
    start: Option<Spanned<f64>>,
}

/// A parameter to tune and its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounded {
    /// Where it is written in the profile.
    pub param: Param,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Where the search starts: the fit file's `start`, else the value
    /// written (clamped to the bounds).
    pub start: f64,
}

/// A resolved fit file.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The parameters, in the file's order.
    pub params: Vec<Bounded>,
    /// Scenario files to fit on.
    pub scenarios: Vec<PathBuf>,
    /// Scenario files held out.
    pub holdout: Vec<PathBuf>,
    /// Seed of the search.
    pub seed: u64,
    /// Budget of evaluations.
    pub evaluations: u64,
    /// Candidates per generation (`None`: from the number of parameters).
    pub population: Option<usize>,
}

/// Read a fit file against a profile's sources. The file is added to
/// `sources`; diagnostics point into it.
pub fn load(path: &Path, profile: &ProfileSource, sources: &mut SourceMap) -> Result<Spec, Vec<Diagnostic>> {
    let text = match crate::files::read_text(path, crate::files::MAX_FILE_BYTES as u64) {
        Ok(t) => t,
        Err(e) => {
            return Err(vec![Diagnostic::new(
                Code::Io,
                format!("cannot read fit file `{}`: {e}", path.display()),
            )]);
        }
    };
    let file = sources.add(SourceFile::new(path.display().to_string(), text));
    let text = sources.get(file).map_or("", |f| f.text.as_str());
    let (parsed, mut diags, _) = tables::read::<FitFile>(file, text);
    let Some(parsed) = parsed else {
        return Err(diags);
    };
    let span = |s: std::ops::Range<usize>| Span::new(file, s.start, s.end);
    let base = path.parent().unwrap_or(Path::new("."));
    let catalogue = params::catalogue(profile);
    let mut params = Vec::new();
    for p in &parsed.param {
        let t = p.get_ref();
        let name = t.name.get_ref();
        let at = span(t.name.span());
        // `FILE:NAME` picks one of several files that write the same path.
        let (file_part, bare) = match name.split_once(':') {
            Some((f, n)) => (Some(f), n),
            None => (None, name.as_str()),
        };
        let matches: Vec<&Param> = catalogue
            .iter()
            .filter(|c| c.name == bare)
            .filter(|c| file_part.is_none_or(|f| profile.files.get(c.file).is_some_and(|(p, _)| p == f)))
            .collect();
        if matches.len() > 1 {
            let files: Vec<String> = matches
                .iter()
                .filter_map(|c| profile.files.get(c.file).map(|(p, _)| format!("`{p}:{bare}`")))
                .collect();
            diags.push(
                Diagnostic::new(Code::Fit, format!("`{name}` is written in more than one place"))
                    .at(at)
                    .help(format!("name one: {}", files.join(", "))),
            );
            continue;
        }
        let Some(found) = matches.first().copied() else {
            diags.push(
                Diagnostic::new(Code::UnknownName, format!("no number `{name}` is written in the profile"))
                    .at(at)
                    .did_you_mean(at, bare, catalogue.iter().map(|c| c.name.as_str()))
                    .or_help(
                        "a parameter is `MOTIVE.property` (`Interact.pos_step`) or a table path (`arousal.step`, `arousal.zones.intimate.zone_weight`), and must be written in the profile to be tuned",
                    ),
            );
            continue;
        };
        if params
            .iter()
            .any(|b: &Bounded| b.param.file == found.file && b.param.range == found.range)
        {
            diags.push(Diagnostic::new(Code::Fit, format!("`{name}` is tuned twice")).at(at));
            continue;
        }
        let (min, max) = (*t.min.get_ref(), *t.max.get_ref());
        if !min.is_finite() || !max.is_finite() || min >= max {
            diags.push(
                Diagnostic::new(Code::Fit, format!("`min` must be below `max` ({min} >= {max})"))
                    .at(span(t.min.span().start..t.max.span().end)),
            );
            continue;
        }
        let start = match &t.start {
            Some(x) if !(min..=max).contains(x.get_ref()) => {
                diags.push(
                    Diagnostic::new(Code::Fit, format!("`start` {} is outside [{min}, {max}]", x.get_ref()))
                        .at(span(x.span())),
                );
                continue;
            }
            Some(x) => *x.get_ref(),
            None => found.value.clamp(min, max),
        };
        params.push(Bounded {
            param: found.clone(),
            min,
            max,
            start,
        });
    }
    if parsed.param.is_empty() {
        diags.push(
            Diagnostic::new(Code::Fit, "the fit file names no `[[param]]` to tune")
                .at(Span::new(file, 0, 0))
                .help("add `[[param]]` tables with `name`, `min` and `max`"),
        );
    }
    if params.len() > MAX_PARAMS {
        diags
            .push(Diagnostic::new(Code::Limit, format!("more than {MAX_PARAMS} parameters")).at(Span::new(file, 0, 0)));
    }
    // Each scenario, and whether it was named itself (not found in a folder).
    let paths = |list: &[Spanned<String>], diags: &mut Vec<Diagnostic>| -> Vec<(PathBuf, bool)> {
        let mut out = Vec::new();
        for entry in list {
            let path = base.join(entry.get_ref());
            let named = !crate::files::is_dir(&path);
            match scenario_files(&path) {
                Ok(found) if !found.is_empty() => out.extend(found.into_iter().map(|f| (f, named))),
                Ok(_) => diags.push(
                    Diagnostic::new(Code::Fit, format!("`{}` holds no scenario (`.toml`)", entry.get_ref()))
                        .at(span(entry.span())),
                ),
                Err(e) => diags.push(
                    Diagnostic::new(Code::Fit, format!("cannot read `{}`: {e}", entry.get_ref()))
                        .at(span(entry.span()))
                        .help("scenario paths are relative to the fit file"),
                ),
            }
        }
        out
    };
    let mut scenarios = paths(parsed.scenarios.get_ref(), &mut diags);
    let holdout: Vec<PathBuf> = paths(&parsed.holdout, &mut diags).into_iter().map(|(p, _)| p).collect();
    if parsed.scenarios.get_ref().is_empty() {
        diags.push(
            Diagnostic::new(Code::Fit, "`scenarios` is empty: the search needs something to fit")
                .at(span(parsed.scenarios.span())),
        );
    }
    // A scenario held out is not fitted on, though its folder is; one
    // named in both lists is a contradiction.
    if let Some((both, _)) = scenarios.iter().find(|(s, named)| *named && holdout.contains(s)) {
        diags.push(
            Diagnostic::new(
                Code::Fit,
                format!("`{}` is both fitted on and held out", both.display()),
            )
            .at(span(parsed.scenarios.span()))
            .help("a held-out scenario tells how the fit does on what it has not seen"),
        );
    }
    scenarios.retain(|(s, _)| !holdout.contains(s));
    let scenarios: Vec<PathBuf> = scenarios.into_iter().map(|(p, _)| p).collect();
    let count = |v: &Option<Spanned<i64>>, what: &str, default: u64, max: u64, diags: &mut Vec<Diagnostic>| match v {
        None => Some(default),
        Some(x) if *x.get_ref() >= 1 && (*x.get_ref() as u64) <= max => Some(*x.get_ref() as u64),
        Some(x) => {
            diags.push(Diagnostic::new(Code::Fit, format!("`{what}` must be between 1 and {max}")).at(span(x.span())));
            None
        }
    };
    let evaluations = count(&parsed.evaluations, "evaluations", 2000, MAX_EVALUATIONS, &mut diags);
    let population = count(&parsed.population, "population", 0, 1000, &mut diags).filter(|&p| p > 0);
    let seed = match &parsed.seed {
        None => 0,
        Some(s) => u64::try_from(*s.get_ref()).unwrap_or_else(|_| {
            diags.push(Diagnostic::new(Code::Fit, "the seed must be a non-negative integer").at(span(s.span())));
            0
        }),
    };
    if !diags.is_empty() {
        crate::diag::sort(&mut diags);
        return Err(diags);
    }
    Ok(Spec {
        params,
        scenarios,
        holdout,
        seed,
        evaluations: evaluations.unwrap_or(2000),
        population: population.map(|p| p as usize),
    })
}

/// A scenario file, or the `.toml` files of a folder, sorted.
fn scenario_files(path: &Path) -> std::io::Result<Vec<PathBuf>> {
    if crate::files::is_dir(path) {
        crate::files::list(path, "toml")
    } else if path.extension().is_some_and(|e| e == "toml") && crate::files::is_file(path) {
        Ok(vec![path.to_path_buf()])
    } else if path.extension().is_some_and(|e| e == "toml") {
        Err(std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"))
    } else {
        Err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            "not a `.toml` file or a folder",
        ))
    }
}
