//! `appraise check`: load and check a profile, print every diagnostic.

use std::io::Write as _;

use super::{ProfileArg, Status, io_status, load_profile, print_human};
use crate::diag::Code;
use crate::profile::Loaded;

/// Arguments of `check`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// The profile directory to check (as --profile DIR).
    #[arg(value_name = "DIR", conflicts_with = "profile")]
    dir: Option<std::path::PathBuf>,
    #[command(flatten)]
    profile: ProfileArg,
    /// How to print diagnostics: `human` on stderr, or `json` on stdout
    /// (one object per line).
    #[arg(long, value_enum, default_value_t = Format::Human)]
    format: Format,
    /// The same as `--format json`, spelt as the other commands spell it.
    #[arg(long, conflicts_with = "format")]
    json: bool,
    /// Fail on warnings too.
    #[arg(long)]
    deny_warnings: bool,
    /// Print the page of a diagnostic code (what it means, an example, the
    /// fix) instead of checking, e.g. `--explain E0100`.
    #[arg(long, value_name = "CODE")]
    explain: Option<String>,
}

/// Diagnostic output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    Human,
    Json,
}

/// Run `check`.
pub(super) fn run(args: &Args) -> Status {
    if let Some(code) = &args.explain {
        return explain(code);
    }
    let loaded = match load_profile(args.dir.as_deref().or(args.profile.profile.as_deref())) {
        Ok(l) => l,
        Err(s) => return s,
    };
    match if args.json { Format::Json } else { args.format } {
        Format::Human => print_human(&loaded),
        Format::Json => {
            let mut out = std::io::stdout().lock();
            for d in &loaded.diagnostics {
                let _ = writeln!(out, "{}", crate::output::diagnostics::line(d, &loaded.sources));
            }
        }
    }
    let (errors, warnings) = loaded.counts();
    if let Some(s) = io_status(&loaded) {
        return s;
    }
    if errors > 0 || (args.deny_warnings && warnings > 0) {
        let w = if warnings > 0 {
            format!(", {warnings} warning{}", plural(warnings))
        } else {
            String::new()
        };
        eprintln!("check failed: {errors} error{}{w}", plural(errors));
        return Status::Failure;
    }
    eprintln!("{}", summary(&loaded));
    Status::Ok
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// `ok: 6 motives, 28 emotions, 11 channels, 118 behaviours`.
fn summary(loaded: &Loaded) -> String {
    let Some(m) = &loaded.model else {
        return "ok".to_string();
    };
    let (_, warnings) = loaded.counts();
    let w = if warnings > 0 {
        format!(" ({warnings} warning{})", plural(warnings))
    } else {
        String::new()
    };
    format!(
        "ok: {} motives, {} emotions, {} channels, {} behaviours{w}",
        m.motives().len(),
        m.space().words(),
        m.channels().len(),
        m.behaviours().candidates.len()
    )
}

/// `check --explain CODE`.
fn explain(code: &str) -> Status {
    match Code::parse(code) {
        Some(c) => {
            print!("{}", c.explanation());
            Status::Ok
        }
        None => {
            let all: Vec<&str> = Code::ALL.iter().map(|c| c.as_str()).collect();
            eprintln!(
                "error: `{code}` is not a diagnostic code; the codes are {}",
                all.join(", ")
            );
            Status::Usage
        }
    }
}
