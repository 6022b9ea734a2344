//! `appraise test`: run scenarios, check their expectations, compare their
//! outcome with the golden files beside them.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use super::inputs::Inputs;
use super::{ProfileArg, Status, load_model};
use crate::diag::render;
use crate::model::Model;
use crate::profile::Origin;
use crate::report::junit;
use crate::scenario::{self, golden};
use crate::source::SourceMap;

/// Arguments of `test`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// Scenario files or folders (default: the profile's
    /// `tests/scenarios/`); an argument that is not a file or folder is a
    /// name filter: only scenarios whose name contains it run.
    #[arg(value_name = "PATHS|NAMES")]
    paths: Vec<PathBuf>,
    #[command(flatten)]
    profile: ProfileArg,
    /// Accept this run's outcomes: write them as the new golden files, for
    /// the scenarios whose expectations hold (a failing one is left alone).
    #[arg(long)]
    bless: bool,
    /// Check the expectations only, not the golden files: how well a
    /// profile meets annotations written for another (e.g. the paper
    /// profile on the lively profile's scenarios).
    #[arg(long, conflicts_with = "bless")]
    no_golden: bool,
    /// For a golden file that differs, say only where the run first departs
    /// from it and how many lines differ, not the whole diff.
    #[arg(long, conflicts_with = "bless")]
    stat: bool,
    /// Also write the results as JUnit XML to FILE (for CI dashboards).
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
}

/// Run `test`.
pub(super) fn run(args: &Args) -> Status {
    let (loaded, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let model = &model;
    let (mut roots, filters): (Vec<PathBuf>, Vec<PathBuf>) = args.paths.iter().cloned().partition(|p| p.exists());
    let filters: Vec<String> = filters.iter().map(|p| p.display().to_string()).collect();
    if roots.is_empty() {
        let base = match &loaded.origin {
            Origin::Dir(d) => d.clone(),
            Origin::Embedded => PathBuf::from("."),
        };
        roots.push(base.join("tests").join("scenarios"));
    }
    if let Some(why) = roots.iter().find_map(|r| wrong_kind(r)) {
        eprintln!("error: {why}");
        return Status::Usage;
    }
    let mut files = Vec::new();
    for root in &roots {
        if let Err(e) = collect(root, &mut files) {
            eprintln!("error: cannot read `{}`: {e}", root.display());
            return Status::Usage;
        }
    }
    let name_of = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    files.retain(|f| filters.is_empty() || filters.iter().any(|n| name_of(f).contains(n.as_str())));
    if files.is_empty() {
        let places: Vec<String> = roots.iter().map(|r| format!("`{}`", r.display())).collect();
        let names = if filters.is_empty() {
            String::new()
        } else {
            format!(" whose name contains {}", filters.join(" or "))
        };
        eprintln!("error: no scenarios (`*.toml`){names} in {}", places.join(", "));
        return Status::Usage;
    }
    if let Err(s) = refuse_own_input(args, &loaded.origin, &files) {
        return s;
    }
    let colour = super::color::on_stdout();
    let mut cases = Vec::new();
    let mut blessed = Vec::new();
    // (met, all) over every scenario that loaded.
    let mut expectations = (0usize, 0usize);
    for file in &files {
        let started = Instant::now();
        let result = one(model, file, args, colour);
        expectations.0 += result.expectations.0;
        expectations.1 += result.expectations.1;
        if let Some(b) = result.blessed {
            blessed.push(b);
        }
        cases.push(junit::Case {
            name: name_of(file),
            file: file.display().to_string(),
            seconds: started.elapsed().as_secs_f64(),
            failures: result.failures,
        });
    }
    let failed = cases.iter().filter(|c| !c.failures.is_empty()).count();
    if args.bless {
        match blessed.as_slice() {
            [] if failed > 0 => println!("blessed nothing"),
            [] => println!("blessed nothing: every golden file already matched"),
            list => println!(
                "blessed {} golden file{}: {}",
                list.len(),
                plural(list.len()),
                list.join(", ")
            ),
        }
        if failed > 0 {
            println!("{failed} failing scenario{} left unblessed", plural(failed));
        }
    }
    if let Some(path) = &args.junit {
        let written = junit::document("appraise", &cases).and_then(|doc| std::fs::write(path, doc));
        if let Err(e) = written {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return Status::Usage;
        }
    }
    println!(
        "{} passed, {failed} failed; {} of {} expectations met",
        cases.len() - failed,
        expectations.0,
        expectations.1
    );
    if failed > 0 { Status::Failure } else { Status::Ok }
}

/// Neither a golden file `--bless` writes nor `--junit` may be a scenario
/// or a file of the profile (through a link): checked before any runs.
fn refuse_own_input(args: &Args, profile: &Origin, files: &[PathBuf]) -> Result<(), Status> {
    let mut inputs = Inputs::new();
    inputs.add_profile(profile);
    for f in files {
        inputs.add(f, "a scenario");
    }
    if let Some(junit) = &args.junit {
        inputs.refuse("--junit", junit)?;
    }
    if args.bless {
        for f in files {
            let help = "a golden file is a file of its own beside its scenario: remove the link and bless again";
            inputs.refuse_saying("--bless", &golden::path_for(f), help)?;
        }
    }
    Ok(())
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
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

/// Most diagnostics shown for one scenario that does not load.
const MAX_SHOWN: usize = 10;

/// A path named on the command line that is a file but no scenario: say
/// what it looks like instead, once, rather than a TOML error per line.
fn wrong_kind(path: &Path) -> Option<String> {
    if !path.is_file() || path.extension().is_some_and(|x| x == "toml") {
        return None;
    }
    let shown = path.display();
    Some(match path.extension().and_then(|x| x.to_str()) {
        Some("jsonl" | "json" | "ndjson") => format!(
            "`{shown}` is a recording of frames, not a scenario\n  = help: replay it with `appraise run {shown}`, or name it in a scenario's `recording = \"…\"` (see README, \"Scenarios\")"
        ),
        _ => format!(
            "`{shown}` is not a scenario (a `.toml` file)\n  = help: `appraise test` runs the scenarios of the profile's `tests/scenarios/`, or the `.toml` files and folders named (see README, \"Scenarios\")"
        ),
    })
}

/// What became of one scenario.
struct CaseResult {
    /// Why it failed; empty if it passed.
    failures: Vec<String>,
    /// What `--bless` wrote, as `NAME.golden (-a +b lines)`.
    blessed: Option<String>,
    /// Expectations (met, all).
    expectations: (usize, usize),
}

/// Run one scenario and report on stdout.
fn one(model: &Arc<Model>, path: &Path, args: &Args, colour: bool) -> CaseResult {
    let bless = args.bless;
    let mut sources = SourceMap::default();
    let scenario = match scenario::load(path, model, &mut sources) {
        Ok(s) => s,
        Err(diags) => {
            println!("FAIL {}: the scenario does not load", path.display());
            let rendered: Vec<String> = diags.iter().map(|d| render::human(d, &sources)).collect();
            // A file that is no scenario at all errs on every line: the
            // first few say what is wrong.
            for r in rendered.iter().take(MAX_SHOWN) {
                println!("{r}");
            }
            if rendered.len() > MAX_SHOWN {
                println!(
                    "... and {} more problems in {}\n",
                    rendered.len() - MAX_SHOWN,
                    path.display()
                );
            }
            return CaseResult {
                failures: rendered,
                blessed: None,
                expectations: (0, 0),
            };
        }
    };
    let outcome = scenario::run(model, &scenario);
    let mut failures = Vec::new();
    for (line, e) in &outcome.bad_lines {
        failures.push(format!("recording line {line}: {e}"));
    }
    for f in &outcome.failures {
        failures.push(format!("expectation at {}: {}", sources.locate(f.span), f.message));
    }
    let mut report: Vec<String> = failures.iter().map(|f| format!("  {f}")).collect();
    let mut blessed = None;
    let golden_path = golden::path_for(path);
    let committed = std::fs::read_to_string(&golden_path).ok();
    let diff = committed
        .as_deref()
        .filter(|c| *c != outcome.golden)
        .map(|c| golden::diff(c, &outcome.golden, &scenario.name));
    let matches = args.no_golden || (committed.is_some() && diff.is_none());
    match (bless, matches) {
        (_, true) => {}
        // The expectations are the independent check: a golden file is
        // never written for an outcome they reject.
        (true, false) if !failures.is_empty() => {
            report.push(format!(
                "  not blessed: its expectations fail, so {} is left as it was",
                golden_path.display()
            ));
        }
        (true, false) if is_the_recording(&golden_path, scenario.recording.as_deref()) => {
            let problem = format!(
                "not blessed: {} is the same file as the recording it replays",
                golden_path.display()
            );
            report.push(format!("  {problem}"));
            failures.push(problem);
        }
        (true, false) => match std::fs::write(&golden_path, &outcome.golden) {
            Ok(()) => {
                let (removed, added) = diff
                    .as_deref()
                    .map_or((0, outcome.golden.lines().count()), golden::counts);
                let what = format!("{} (-{removed} +{added} lines)", golden_path.display());
                report.push(format!("  blessed: wrote {what}"));
                blessed = Some(what);
            }
            Err(e) => {
                let problem = format!("cannot write {}: {e}", golden_path.display());
                report.push(format!("  {problem}"));
                failures.push(problem);
            }
        },
        (false, false) => match &diff {
            Some(diff) => {
                let problem = format!(
                    "the outcome differs from {} (accept it with --bless)",
                    golden_path.display()
                );
                report.push(format!("  {problem}:"));
                if let Some(first) = committed
                    .as_deref()
                    .and_then(|c| golden::first_divergence(c, &outcome.golden))
                {
                    report.push(format!("  {first}"));
                }
                if !args.stat {
                    report.extend(diff.iter().map(|l| paint(l, colour)));
                }
                failures.push(problem);
            }
            None => {
                let problem = format!("no golden file {}; run with --bless to write it", golden_path.display());
                report.push(format!("  {problem}"));
                failures.push(problem);
            }
        },
    }
    let ticks = outcome.ticks.len();
    let ok = failures.is_empty();
    println!("{} {} ({ticks} ticks)", if ok { "ok  " } else { "FAIL" }, scenario.name);
    for line in report {
        println!("{line}");
    }
    let all = scenario.expects.len();
    CaseResult {
        failures,
        blessed,
        expectations: (all - outcome.failures.len(), all),
    }
}

/// Whether a golden file is a scenario's recording (a link to it).
fn is_the_recording(golden: &Path, recording: Option<&Path>) -> bool {
    let mut inputs = Inputs::new();
    if let Some(r) = recording {
        inputs.add(r, "the recording it replays");
    }
    inputs.holds(golden).is_some()
}

/// A diff line, coloured on a terminal.
fn paint(line: &golden::Line, colour: bool) -> String {
    let code = match line.kind {
        golden::Kind::Removed => "31",
        golden::Kind::Added => "32",
        golden::Kind::Hunk => "36",
        golden::Kind::File | golden::Kind::Same => "",
    };
    if colour && !code.is_empty() {
        format!("\x1b[{code}m{}\x1b[0m", line.text)
    } else {
        line.text.clone()
    }
}
