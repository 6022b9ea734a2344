//! `appraise check`: load and check a profile, print every diagnostic.

use std::io::Write as _;

use super::{ProfileArg, Status, io_status, load_profile, print_human};
use crate::profile::Loaded;

/// Arguments of `check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    profile: ProfileArg,
    /// How to print diagnostics: `human` on stderr, or `json` on stdout
    /// (one object per line).
    #[arg(long, value_enum, default_value_t = Format::Human)]
    format: Format,
    /// Fail on warnings too.
    #[arg(long)]
    deny_warnings: bool,
}

/// Diagnostic output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    Human,
    Json,
}

/// Run `check`.
pub fn run(args: &Args) -> Status {
    let loaded = match load_profile(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    match args.format {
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
        m.motives.len(),
        m.space.words(),
        m.channels.len(),
        m.behaviours.candidates.len()
    )
}
