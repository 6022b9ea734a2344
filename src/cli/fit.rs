//! `appraise fit FIT.toml`: tune a profile's numbers to annotated
//! scenarios; write the tuned copy and report before and after.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::Instant;

use super::inputs::{self, Inputs};
use super::{Status, load_model};
use crate::diag::render;
use crate::fit::{self, Problem, report, spec};
use crate::profile::{Origin, ProfileSource};
use crate::scenario;
use crate::source::SourceMap;

/// Arguments of `fit`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// The fit file: the parameters and their bounds, the scenarios to fit
    /// on and to hold out, the seed and the budget.
    #[arg(value_name = "FIT.toml")]
    fit: PathBuf,
    #[command(flatten)]
    profile: super::ProfileArg,
    /// Write the tuned profile (every file of it, the tuned numbers edited
    /// in place) into this new or empty folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Let --out replace the profile files of a folder that is not empty.
    #[arg(long)]
    force: bool,
    /// Threads evaluating candidates (default: every core). The result is
    /// the same for any number.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Seed of the search (default: the fit file's `seed`, else 0).
    #[arg(long, allow_negative_numbers = true, value_parser = super::seed)]
    seed: Option<u64>,
    /// Budget of evaluations (default: the fit file's `evaluations`, else 2000).
    #[arg(long, value_name = "N")]
    evaluations: Option<u64>,
    /// Print the report as one JSON object instead of tables.
    #[arg(long)]
    json: bool,
}

/// Run `fit`.
pub(super) fn run(args: &Args) -> Status {
    let (loaded, _) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let source = match args.profile.profile.as_deref() {
        Some(d) => ProfileSource::from_dir(d),
        None => ProfileSource::resolve(None),
    };
    drop(loaded);
    let mut sources = SourceMap::default();
    let mut spec = match spec::load(&args.fit, &source, &mut sources) {
        Ok(s) => s,
        Err(diags) => return report_diagnostics(&diags, &sources),
    };
    if let Some(seed) = args.seed {
        spec.seed = seed;
    }
    if let Some(n) = args.evaluations {
        spec.evaluations = n.clamp(1, spec::MAX_EVALUATIONS);
    }
    if let Some(out) = &args.out {
        if let Err(s) = writable(out, args.force).and_then(|()| refuse_own_input(args, out, &source)) {
            return s;
        }
    }
    let problem = match Problem::new(source, &spec, &mut sources) {
        Ok(p) => p,
        Err(diags) => return report_diagnostics(&diags, &sources),
    };
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let population = fit::cmaes::population(spec.params.len(), spec.population);
    let started = Instant::now();
    let progress = !args.json && std::io::stderr().is_terminal();
    // SIGINT ends the search after the generation running: the best so
    // far is reported and written, as at the end of the budget.
    let stop = super::stop_on_signal();
    let outcome = fit::search(&problem, &spec, threads, |evals, best| {
        if progress {
            eprint!("\r{evals} evaluations, best {best:.4}   ");
        }
        !stop.load(Ordering::Relaxed)
    });
    let secs = started.elapsed().as_secs_f64();
    if progress {
        eprintln!();
    }
    eprintln!(
        "{} evaluations in {secs:.1} s on {threads} thread{} ({:.0} a minute)",
        outcome.evaluations,
        if threads == 1 { "" } else { "s" },
        outcome.evaluations as f64 / secs.max(1e-9) * 60.0
    );
    let report = report::build(&problem, &outcome, spec.seed, population, &sources);
    if args.json {
        println!("{}", crate::report::json::object(&report));
    } else {
        print!("{}", table(&report));
    }
    if let Some(out) = &args.out {
        let tuned = problem.source_with(&outcome.after);
        for (rel, text) in &tuned.files {
            let path = out.join(rel);
            let written = path
                .parent()
                .map_or(Ok(()), std::fs::create_dir_all)
                .and_then(|()| std::fs::write(&path, text));
            if let Err(e) = written {
                eprintln!("error: cannot write `{}`: {e}", path.display());
                return Status::Usage;
            }
        }
        // What `appraise test --profile OUT` needs: the scenarios and goldens.
        if let Some(tests) = profile_tests(args) {
            let mut copy = Copy {
                root: std::fs::canonicalize(&tests).unwrap_or_else(|_| tests.clone()),
                repointed: 0,
            };
            if let Err(e) = copy.tree(&tests, &out.join("tests")) {
                eprintln!("error: cannot copy `{}`: {e}", tests.display());
                return Status::Usage;
            }
            let repointed = match copy.repointed {
                0 => String::new(),
                1 => "1 scenario's `recording` rewritten to name the same file from there; ".to_string(),
                n => format!("{n} scenarios' `recording` rewritten to name the same files from there; "),
            };
            eprintln!(
                "copied `{}` ({repointed}its goldens are the original's: `appraise test --profile {} --bless` records the tuned ones)",
                tests.display(),
                out.display()
            );
        }
        eprintln!("wrote the tuned profile to `{}`", out.display());
    }
    let met = report.fitted.passed_after == report.fitted.total;
    if met { Status::Ok } else { Status::Failure }
}

/// `--out` may write over nothing the fit reads: not the profile tuned,
/// nor its files, the fit file or its scenarios (through a link), nor
/// inside its `tests/` (which is copied into it). Checked before the
/// search.
fn refuse_own_input(args: &Args, out: &Path, source: &ProfileSource) -> Result<(), Status> {
    let refuse = |why: String| {
        eprintln!(
            "error: --out `{}` {why}: writing there would destroy what the fit reads\n  = help: write the tuned profile into a new folder",
            out.display()
        );
        Err(Status::Usage)
    };
    if let Origin::Dir(root) = &source.origin {
        if inputs::same(out, root) {
            return refuse(format!("is the profile it tunes, `{}`", root.display()));
        }
    }
    let tests = profile_tests(args);
    if let Some(t) = tests.as_deref().filter(|t| inputs::inside(out, t)) {
        return refuse(format!("is inside `{}`, which is copied into it", t.display()));
    }
    let mut read = Inputs::new();
    read.add_profile(&source.origin);
    read.add(&args.fit, "the fit file");
    for (rel, _) in &source.files {
        read.refuse("--out", &out.join(rel))?;
    }
    if let Some(t) = &tests {
        read.add_tree(t, "a scenario of the profile (or its golden file or recording)", 0);
        let mut copied = Inputs::new();
        copied.add_tree(&out.join("tests"), "", 0);
        for (path, _) in copied.listed() {
            read.refuse("--out", path)?;
        }
    }
    Ok(())
}

/// The profile's own `tests/` folder, if it has one.
fn profile_tests(args: &Args) -> Option<PathBuf> {
    let root = args.profile.profile.clone().unwrap_or_else(|| PathBuf::from("."));
    let tests = root.join("tests");
    (tests.join("scenarios").is_dir() && root.join("motives").is_dir()).then_some(tests)
}

/// Copying the profile's `tests/` beside the tuned profile, so that
/// `appraise test --profile OUT` runs at once: a scenario's `recording`
/// outside the folder (`../../../../examples/x.jsonl`) is rewritten to
/// name the same file from the copy's place.
struct Copy {
    /// The folder copied, canonical: a recording inside it is copied too
    /// and keeps its relative path.
    root: PathBuf,
    /// Scenarios whose `recording` was rewritten.
    repointed: usize,
}

impl Copy {
    /// Copy a folder's files, recursively, into `to`.
    fn tree(&mut self, from: &Path, to: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(to)?;
        for entry in std::fs::read_dir(from)? {
            let path = entry?.path();
            let target = to.join(path.file_name().unwrap_or_default());
            if path.is_dir() {
                self.tree(&path, &target)?;
            } else if path.is_file() {
                match self.repointed(&path, &target) {
                    Some(text) => {
                        std::fs::write(&target, text)?;
                        self.repointed += 1;
                    }
                    None => {
                        std::fs::copy(&path, &target)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// A scenario's text with its `recording` named from `to`'s folder,
    /// if it replays a file outside the folder copied.
    fn repointed(&self, from: &Path, to: &Path) -> Option<String> {
        if from.extension().is_none_or(|x| x != "toml") {
            return None;
        }
        let text = std::fs::read_to_string(from).ok()?;
        let (span, recording) = scenario::recording_at(&text)?;
        let original = std::fs::canonicalize(scenario::recording_path(from, &recording)).ok()?;
        if original.starts_with(&self.root) {
            return None;
        }
        let base = std::fs::canonicalize(to.parent()?).ok()?;
        let named = relative(&base, &original);
        Some(format!(
            "{}{}{}",
            text.get(..span.start)?,
            toml_string(named.to_str()?),
            text.get(span.end..)?
        ))
    }
}

/// `target` named from the folder `base` (both canonical): `..` up to
/// their common ancestor, then down; `target` itself if they share none.
fn relative(base: &Path, target: &Path) -> PathBuf {
    let (b, t): (Vec<_>, Vec<_>) = (base.components().collect(), target.components().collect());
    let common = b.iter().zip(&t).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return target.to_path_buf();
    }
    let mut named: PathBuf = std::iter::repeat_n("..", b.len() - common).collect();
    named.extend(t.iter().skip(common));
    named
}

/// A TOML basic string holding `s`.
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn report_diagnostics(diags: &[crate::diag::Diagnostic], sources: &SourceMap) -> Status {
    for d in diags {
        eprintln!("{}", render::human(d, sources));
    }
    // A file that cannot be read is an I/O error; anything else is wrong input.
    if diags.iter().all(|d| d.code == crate::diag::Code::Io) {
        Status::Usage
    } else {
        Status::Failure
    }
}

/// Whether `--out` may be written: new or empty, or `--force`.
fn writable(out: &Path, force: bool) -> Result<(), Status> {
    match std::fs::read_dir(out).map(|mut e| e.next().is_some()) {
        Ok(true) if !force => {
            eprintln!(
                "error: `{}` is not empty: fit writes the tuned profile into a new or empty folder (--force replaces its profile files)",
                out.display()
            );
            Err(Status::Usage)
        }
        Ok(_) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => {
            eprintln!("error: cannot read `{}`: {e}", out.display());
            Err(Status::Usage)
        }
    }
}

/// The report as tables for people.
fn table(r: &report::Report) -> String {
    let mut out = format!(
        "CMA-ES, seed {}, population {}: {} evaluations in {} generations; {}\nobjective (failed expectations + a fraction below 1: the distance while any fails, the margin once none does): {:.4} -> {:.4}\n\n",
        r.seed, r.population, r.evaluations, r.generations, r.stopped, r.objective[0], r.objective[1]
    );
    let width = r.params.iter().map(|p| p.name.len()).max().unwrap_or(9).max(9);
    out.push_str(&format!(
        "{:<width$}  {:<36}  {:>15}  {:>9}  {:>9}  {:>9}\n",
        "parameter", "written at", "bounds", "written", "start", "after"
    ));
    for p in &r.params {
        let at = format!("{}:{}", p.file, p.line);
        let bounds = format!("[{}, {}]", p.min, p.max);
        out.push_str(&format!(
            "{:<width$}  {at:<36}  {bounds:>15}  {:>9}  {:>9}  {:>9}\n",
            p.name, p.written, p.before, p.after
        ));
    }
    let mut set = |name: &str, s: &report::SetReport| {
        out.push_str(&format!(
            "\n{name}: {}/{} expectations met before, {}/{} after\n",
            s.passed_before, s.total, s.passed_after, s.total
        ));
        for sc in &s.scenarios {
            let n = sc.expectations.len();
            out.push_str(&format!(
                "  {:<28} {}/{n} -> {}/{n}\n",
                sc.name, sc.passed_before, sc.passed_after
            ));
            for e in &sc.expectations {
                let mark = |ok: bool| if ok { "met" } else { "FAILED" };
                let failure = e.failure.as_deref().map(|f| format!(": {f}")).unwrap_or_default();
                out.push_str(&format!(
                    "    {:<6} -> {:<6} {}{failure}\n",
                    mark(e.before),
                    mark(e.after),
                    e.at
                ));
            }
        }
    };
    set("fitted", &r.fitted);
    if let Some(h) = &r.holdout {
        set("held out", h);
    }
    out
}
