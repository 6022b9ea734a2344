//! The command line: one module per subcommand, clap derive, doc comments
//! as help. Only this module knows terminals, stdout/stderr and exit codes.

// A closed pipe (`appraise explain … | head`) must not panic, as std's
// print macros do: these shadow them in every command (textual scope wins
// over the prelude) and drop what cannot be written, so the command goes
// on to the status it would have had.
macro_rules! println {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}
macro_rules! print {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}
macro_rules! eprintln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
macro_rules! eprint {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

mod agents;
mod bench;
mod check;
mod classify;
mod color;
mod drive;
mod explain;
#[cfg(feature = "fit")]
mod fit;
mod fmt;
mod init;
mod inputs;
mod live;
#[cfg(feature = "lsp")]
mod lsp;
#[cfg(feature = "plot")]
mod plot;
mod rescue;
#[cfg(feature = "ros2")]
mod ros;
mod run;
mod schema;
#[cfg(feature = "serve")]
mod serve;
mod shell;
mod summary;
mod test;
mod watch;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};

use crate::diag::{Code, render};
use crate::model::Model;
use crate::profile::{self, Loaded, ProfileSource};

/// appraise: emotion appraisal for social robots (ROBIN circumplex model).
///
/// Motives are written in `.motive` files, the emotion space and behaviours
/// in TOML; appraise checks them, runs them on percept frames and emits XML
/// actions for a dialog system.
#[derive(Debug, Parser)]
#[command(name = "appraise", version, propagate_version = true)]
pub(crate) struct Cli {
    #[command(subcommand)]
    command: Command,
    /// When to colour the output: `auto` (at a terminal, unless NO_COLOR
    /// is set), `always` or `never`.
    #[arg(long, global = true, value_enum, default_value_t, value_name = "WHEN")]
    color: color::ColorArg,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate a profile: every file, every problem, positioned.
    #[command(
        after_help = "Exit status: 0 the profile is clean (warnings are allowed unless --deny-warnings), 1 it has errors, 2 a usage error or a profile that cannot be read."
    )]
    Check(check::Args),
    /// Replay percept frames (JSON Lines): actions on stdout, trace on request.
    #[command(
        after_help = "Exit status: 0 the stream was replayed (bad frames are reported on stderr and skipped), 1 a bad frame under --strict or a profile with errors, 2 a usage or I/O error, 130 a second SIGINT or SIGTERM (the first ends the run cleanly)."
    )]
    Run(run::Args),
    /// Run scenarios: check expectations, compare with golden outcomes.
    #[command(
        after_help = "Exit status: 0 every scenario passed, 1 a scenario failed or did not load (or a profile with errors), 2 a usage or I/O error."
    )]
    Test(test::Args),
    /// Plot a trace: the circumplex trajectory and time series (SVG or PNG).
    #[command(
        after_help = "Exit status: 0 the picture was written, 1 the trace does not fit the profile or a profile with errors, 2 a usage or I/O error."
    )]
    #[cfg(feature = "plot")]
    Plot(plot::Args),
    /// Plot a trace (not in this build: it needs the `plot` feature).
    #[cfg(not(feature = "plot"))]
    Plot(Missing),
    /// Measure engine throughput: many agents, one shared profile.
    #[command(after_help = "Exit status: 0 measured, 1 a profile with errors, 2 a usage error.")]
    Bench(bench::Args),
    /// Run as a ROS 2 node beside a robot (DDS or rmw_zenoh): REP-155 percepts in,
    /// expression, actions and trace out.
    #[cfg(feature = "ros2")]
    #[command(
        after_help = "Exit status: 0 the run ended (a signal, or --duration), 1 a profile or mapping with errors, 2 a usage error or a session that cannot be opened, 130 a second SIGINT or SIGTERM."
    )]
    Ros(ros::Args),
    /// Run as a ROS 2 node (not in this build: it needs the `ros2` feature).
    #[cfg(not(feature = "ros2"))]
    Ros(Missing),
    /// Serve many agents over HTTP on one profile, with the live dashboard.
    #[cfg(feature = "serve")]
    #[command(
        after_help = "Exit status: 0 stopped by a signal, 1 a profile with errors, 2 a usage error or an address that cannot be bound, 130 a second SIGINT or SIGTERM."
    )]
    Serve(serve::Args),
    /// Serve many agents over HTTP (not in this build: it needs the `serve` feature).
    #[cfg(not(feature = "serve"))]
    Serve(Missing),
    /// Lay `.motive` files out the canonical way (in place, or --check).
    #[command(
        after_help = "Exit status: 0 every file is formatted (or was), 1 a file with syntax errors, or under --check a file to format, 2 a usage or I/O error."
    )]
    Fmt(fmt::Args),
    /// A language server for `.motive` files and the profile's tables, on
    /// stdio (for editors: diagnostics as you type, hover, completion,
    /// definitions, references, rename, outline, formatting).
    #[cfg(feature = "lsp")]
    #[command(
        after_help = "Exit status: 0 the editor shut the server down (or closed the stream), 1 the session ended out of order (`exit` before `shutdown`, or the stream before `initialize`), 2 the connection broke (a frame that cannot be read, or a message over the size limit)."
    )]
    Lsp,
    /// A language server for editors (not in this build: it needs the `lsp` feature).
    #[cfg(not(feature = "lsp"))]
    Lsp(Missing),
    /// Write a new profile to edit: the default one, with a starter scenario.
    #[command(after_help = "Exit status: 0 written, 2 a usage or I/O error (such as a folder that is not empty).")]
    Init(init::Args),
    /// Print the JSON Schema of the profile's percept frames.
    #[command(after_help = "Exit status: 0 printed, 1 a profile with errors, 2 a usage error.")]
    Schema(schema::Args),
    /// Print a shell's completion script (bash, zsh, fish, elvish, powershell).
    #[command(after_help = "Exit status: 0 printed, 2 a usage error.")]
    Completions(shell::CompletionArgs),
    /// Print the man page (roff): `appraise man > appraise.1`.
    #[command(after_help = "Exit status: 0 printed, 2 a usage error.")]
    Man,
    /// Why the robot feels what it feels at a moment: the emotion and its
    /// angle, the winning motive and the condition that moved it, what set
    /// arousal, the action; with --since, what changed.
    #[command(
        after_help = "Exit status: 0 explained, 1 the input cannot be explained (a trace without `why`, no tick at that moment, another profile's trace), 2 a usage or I/O error."
    )]
    Explain(explain::Args),
    /// Tune a profile's numbers to annotated scenarios (CMA-ES): a tuned
    /// copy with the values edited in place, and a report before and after.
    #[command(
        after_help = "Exit status: 0 every fitted expectation is met, 1 some are not (the best found is still reported and written), or the fit file or a scenario has errors, 2 a usage or I/O error, 130 a second SIGINT or SIGTERM (the first stops after the generation running and writes the best)."
    )]
    #[cfg(feature = "fit")]
    Fit(fit::Args),
    /// Tune a profile's numbers (not in this build: it needs the `fit` feature).
    #[cfg(not(feature = "fit"))]
    Fit(Missing),
    /// Classify a point of the circumplex: emotion, angle, radius, blend.
    #[command(
        allow_negative_numbers = true,
        after_help = "Exit status: 0 classified, 1 a profile with errors, 2 a usage error (such as a value outside [-1, 1])."
    )]
    Classify(classify::Args),
}

/// The flag SIGINT and SIGTERM set, for a command to end cleanly (outputs
/// flushed, the summary printed, `fit`'s best written). A second signal
/// ends the process with status 130, so a run blocked on a stdout nobody
/// reads can always be stopped; what was computed is flushed first
/// ([`rescue::save_all`]: files at once, a pipe if it takes it within
/// [`rescue::GRACE`]). If a handler cannot be installed the default (an
/// abrupt end) stays.
pub(crate) fn stop_on_signal() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::Relaxed) {
            rescue::save_all();
            std::process::exit(130);
        }
    });
    stop
}

/// How a command ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Success.
    Ok = 0,
    /// Invalid config, bad input under `--strict`, failed test.
    Failure = 1,
    /// Usage or I/O error.
    Usage = 2,
}

impl From<Status> for ExitCode {
    fn from(s: Status) -> ExitCode {
        ExitCode::from(s as u8)
    }
}

/// Parse the arguments and run the command.
pub fn main() -> ExitCode {
    use clap::{CommandFactory, FromArgMatches};
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    // Read before parsing, so that clap's own errors follow it too.
    let choice = color::from_args(&args);
    choice.choice().write_global();
    let clap_choice = match choice {
        color::ColorArg::Auto => clap::ColorChoice::Auto,
        color::ColorArg::Always => clap::ColorChoice::Always,
        color::ColorArg::Never => clap::ColorChoice::Never,
    };
    let matches = Cli::command().color(clap_choice).get_matches_from(args);
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let status = match cli.command {
        Command::Check(args) => check::run(&args),
        Command::Classify(args) => classify::run(&args),
        Command::Explain(args) => explain::run(&args),
        #[cfg(feature = "fit")]
        Command::Fit(args) => fit::run(&args),
        #[cfg(not(feature = "fit"))]
        Command::Fit(_) => missing("fit", "fit"),
        Command::Run(args) => run::run(&args),
        Command::Test(args) => test::run(&args),
        #[cfg(feature = "plot")]
        Command::Plot(args) => plot::run(&args),
        #[cfg(not(feature = "plot"))]
        Command::Plot(_) => missing("plot", "plot"),
        Command::Bench(args) => bench::run(&args),
        Command::Init(args) => init::run(&args),
        Command::Fmt(args) => fmt::run(&args),
        #[cfg(feature = "lsp")]
        Command::Lsp => lsp::run(),
        #[cfg(not(feature = "lsp"))]
        Command::Lsp(_) => missing("lsp", "lsp"),
        Command::Schema(args) => schema::run(&args),
        Command::Completions(args) => shell::completions(&args),
        Command::Man => shell::man(),
        #[cfg(feature = "ros2")]
        Command::Ros(args) => ros::run(args),
        #[cfg(not(feature = "ros2"))]
        Command::Ros(_) => missing("ros", "ros2"),
        #[cfg(feature = "serve")]
        Command::Serve(args) => serve::run(&args),
        #[cfg(not(feature = "serve"))]
        Command::Serve(_) => missing("serve", "serve"),
    };
    status.into()
}

/// The arguments of a command this build leaves out: taken as they come,
/// so that the answer names the feature instead of the first flag.
#[derive(Debug, clap::Args)]
#[allow(dead_code)] // only the cfg-selected variants hold one
struct Missing {
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
    args: Vec<String>,
}

/// A command left out of this build: say which feature brings it.
#[allow(dead_code)] // called only when a feature is off
fn missing(command: &str, feature: &str) -> Status {
    eprintln!(
        "error: `appraise {command}` is not in this build: it needs the `{feature}` feature\n\n  \
         cargo install appraise --features {feature}"
    );
    Status::Usage
}

/// Choose and load the profile, saying on stderr which one is used. A
/// `--profile` that is not a directory is a usage error.
pub(crate) fn load_profile(dir: Option<&Path>) -> Result<Loaded, Status> {
    load_profile_saying(dir, true)
}

/// [`load_profile`], saying which profile only if `say` (`-q` does not).
fn load_profile_saying(dir: Option<&Path>, say: bool) -> Result<Loaded, Status> {
    if let Some(d) = dir {
        if !d.is_dir() {
            eprintln!("error: profile `{}` is not a directory", d.display());
            return Err(Status::Usage);
        }
    }
    let source = ProfileSource::resolve(dir);
    if say {
        eprintln!("using {}", source.origin);
    }
    Ok(profile::load(source))
}

/// Load a profile that must be clean: print its diagnostics and fail if
/// not; else the loaded profile and its model.
pub(crate) fn load_model(dir: Option<&Path>) -> Result<(Loaded, Arc<Model>), Status> {
    load_model_saying(dir, true)
}

/// [`load_model`], saying which profile only if `say` (`-q` does not;
/// a profile with errors is reported all the same).
pub(crate) fn load_model_saying(dir: Option<&Path>, say: bool) -> Result<(Loaded, Arc<Model>), Status> {
    let loaded = load_profile_saying(dir, say)?;
    match loaded.model.clone() {
        Some(model) => {
            let (_, warnings) = loaded.counts();
            // A warning is the check's to show; a command that runs the
            // profile says there is one, so that it is not missed.
            if warnings > 0 {
                let (s, them) = if warnings == 1 { ("", "it") } else { ("s", "them") };
                let check = match dir {
                    Some(d) => format!("appraise check --profile {}", d.display()),
                    None => "appraise check".to_string(),
                };
                eprintln!("warning: the profile has {warnings} warning{s}: `{check}` shows {them}");
            }
            Ok((loaded, model))
        }
        None => {
            print_human(&loaded);
            Err(io_status(&loaded).unwrap_or(Status::Failure))
        }
    }
}

/// Usage status if the profile could not even be read.
fn io_status(loaded: &Loaded) -> Option<Status> {
    loaded
        .diagnostics
        .iter()
        .any(|d| d.code == Code::Io)
        .then_some(Status::Usage)
}

/// Print every diagnostic, rustc style, on stderr (coloured where it
/// takes colour).
pub(crate) fn print_human(loaded: &Loaded) {
    color::eprint_diagnostics(&human(loaded));
}

/// Every diagnostic, rustc style, each followed by a blank line.
pub(crate) fn human(loaded: &Loaded) -> String {
    loaded
        .diagnostics
        .iter()
        .map(|d| format!("{}\n", render::human(d, &loaded.sources)))
        .collect()
}

/// `--rate HZ` of `explain` and `serve`: checked as `run` checks it.
pub(crate) fn frame_rate(hz: f64) -> Result<crate::config::Rate, Status> {
    crate::config::Rate::new(hz).map_err(|e| {
        eprintln!("error: --rate {e}");
        Status::Usage
    })
}

/// `--seed N`: a whole number from 0 up, said so of `-1` or `1.5` (clap's
/// own words are "invalid digit found in string").
pub(crate) fn seed(text: &str) -> Result<u64, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("a seed is a whole number from 0 to {}", u64::MAX))
}

/// A count that must be at least 1 (`bench --ticks`).
pub(crate) fn at_least_one(text: &str) -> Result<u64, String> {
    match text.trim().parse::<u64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err("a whole number of at least 1".to_string()),
    }
}

/// `--profile DIR`, shared by the commands that load one.
#[derive(Debug, clap::Args)]
pub(crate) struct ProfileArg {
    /// Profile directory (default: the current directory if it has
    /// `motives/`, else the embedded ROBIN profile).
    #[arg(long, value_name = "DIR")]
    pub profile: Option<PathBuf>,
}
