//! `appraise test`: run scenarios, check their expectations, compare their
//! outcome with the golden files beside them.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::{ProfileArg, Status, load_model};
use crate::diag::render;
use crate::model::Model;
use crate::profile::Origin;
use crate::scenario::{self, golden};
use crate::source::SourceMap;

/// Arguments of `test`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario files or folders (default: the profile's `tests/scenarios/`).
    #[arg(value_name = "PATHS")]
    paths: Vec<PathBuf>,
    #[command(flatten)]
    profile: ProfileArg,
    /// Accept this run's outcomes: write them as the new golden files.
    #[arg(long)]
    bless: bool,
}

/// Run `test`.
pub fn run(args: &Args) -> Status {
    let (loaded, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let model = &model;
    let roots = if args.paths.is_empty() {
        let base = match &loaded.origin {
            Origin::Dir(d) => d.clone(),
            Origin::Embedded => PathBuf::from("."),
        };
        vec![base.join("tests").join("scenarios")]
    } else {
        args.paths.clone()
    };
    let mut files = Vec::new();
    for root in &roots {
        if let Err(e) = collect(root, &mut files) {
            eprintln!("error: cannot read `{}`: {e}", root.display());
            return Status::Usage;
        }
    }
    if files.is_empty() {
        eprintln!(
            "error: no scenarios (`*.toml`) in {}",
            roots
                .iter()
                .map(|r| format!("`{}`", r.display()))
                .collect::<Vec<_>>()
                .join(", ")
        );
        return Status::Usage;
    }
    let colour = std::io::stdout().is_terminal();
    let (mut passed, mut failed) = (0usize, 0usize);
    for file in &files {
        if one(model, file, args.bless, colour) {
            passed += 1;
        } else {
            failed += 1;
        }
    }
    println!("{passed} passed, {failed} failed");
    if failed > 0 { Status::Failure } else { Status::Ok }
}

/// Scenario files under a path (a file, or a folder searched recursively),
/// sorted.
fn collect(path: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    if path.is_file() {
        out.push(path.to_path_buf());
        return Ok(());
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(path)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            collect(&p, out)?;
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
    Ok(())
}

/// Run one scenario and report; true if it passed.
fn one(model: &Arc<Model>, path: &Path, bless: bool, colour: bool) -> bool {
    let mut sources = SourceMap::default();
    let scenario = match scenario::load(path, model, &mut sources) {
        Ok(s) => s,
        Err(diags) => {
            println!("FAIL {}: the scenario does not load", path.display());
            for d in &diags {
                println!("{}", render::human(d, &sources));
            }
            return false;
        }
    };
    let outcome = scenario::run(model, &scenario);
    let mut ok = true;
    let mut report = Vec::new();
    for (line, e) in &outcome.bad_lines {
        report.push(format!("  recording line {line}: {e}"));
        ok = false;
    }
    for f in &outcome.failures {
        report.push(format!("  expectation at {}: {}", sources.locate(f.span), f.message));
        ok = false;
    }
    let golden_path = golden::path_for(path);
    let committed = std::fs::read_to_string(&golden_path).ok();
    let matches = committed.as_deref() == Some(outcome.golden.as_str());
    if bless && !matches {
        match std::fs::write(&golden_path, &outcome.golden) {
            Ok(()) => report.push(format!("  blessed: wrote {}", golden_path.display())),
            Err(e) => {
                report.push(format!("  cannot write {}: {e}", golden_path.display()));
                ok = false;
            }
        }
    } else if let Some(committed) = &committed {
        if !matches {
            report.push(format!(
                "  the outcome differs from {} (accept it with --bless):",
                golden_path.display()
            ));
            report.push(golden::diff(committed, &outcome.golden, &scenario.name, colour));
            ok = false;
        }
    } else {
        report.push(format!(
            "  no golden file {}; run with --bless to write it",
            golden_path.display()
        ));
        ok = false;
    }
    let ticks = outcome.ticks.len();
    println!("{} {} ({ticks} ticks)", if ok { "ok  " } else { "FAIL" }, scenario.name);
    for line in report {
        println!("{line}");
    }
    ok
}
