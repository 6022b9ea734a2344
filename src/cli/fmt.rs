//! `appraise fmt [PATHS] [--check]`: lay `.motive` files out the one
//! canonical way (see `syntax::format`), in place, or with `--check` show
//! the diff and fail.

use std::path::{Path, PathBuf};

use super::Status;
use crate::diag::render;
use crate::files::{self, MAX_FILE_BYTES};
use crate::profile::ProfileFolder;
use crate::scenario::golden;
use crate::source::{SourceFile, SourceMap};
use crate::syntax::format;

/// Arguments of `fmt`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// `.motive` files, or folders of them (default: the `motives/` folder
    /// of the profile, `--profile DIR` or the current directory); `-`
    /// formats standard input to standard output (for editors).
    #[arg(value_name = "PATHS")]
    paths: Vec<PathBuf>,
    /// The profile whose motives to format, when no path is given.
    #[arg(long, value_name = "DIR")]
    profile: Option<PathBuf>,
    /// Change nothing: print the diff of every file not laid out the
    /// canonical way, and exit 1 if there is one.
    #[arg(long)]
    check: bool,
}

/// Run `fmt`.
pub(super) fn run(args: &Args) -> Status {
    if args.paths.len() == 1 && args.paths.iter().all(|p| p.as_os_str() == "-") {
        return stdin(args.check);
    }
    let roots: Vec<PathBuf> = if args.paths.is_empty() {
        let base = args.profile.clone().unwrap_or_else(|| PathBuf::from("."));
        let motives = base.join(ProfileFolder::Motives.name());
        if !motives.is_dir() {
            eprintln!(
                "error: `{}` has no `motives/` folder: give the files or folders to format",
                base.display()
            );
            return Status::Usage;
        }
        vec![motives]
    } else {
        args.paths.clone()
    };
    let mut paths = Vec::new();
    for root in &roots {
        if root.is_dir() {
            match files::list(root, "motive") {
                Ok(found) => paths.extend(found),
                Err(e) => {
                    eprintln!("error: cannot read `{}`: {e}", root.display());
                    return Status::Usage;
                }
            }
        } else {
            paths.push(root.clone());
        }
    }
    let (mut changed, mut broken) = (0, 0);
    for path in &paths {
        match one(path, args.check) {
            Ok(true) => changed += 1,
            Ok(false) => {}
            Err(Problem::Syntax) => broken += 1,
            Err(Problem::Io) => return Status::Usage,
        }
    }
    let unchanged = paths.len() - changed - broken;
    let verb = if args.check { "to format" } else { "formatted" };
    let places: Vec<String> = roots.iter().map(|r| format!("`{}`", r.display())).collect();
    eprintln!(
        "{changed} {verb}, {unchanged} already formatted, {broken} with syntax errors (left alone), in {}",
        places.join(", ")
    );
    if broken > 0 || (args.check && changed > 0) {
        Status::Failure
    } else {
        Status::Ok
    }
}

/// `fmt -`: standard input formatted to standard output (the input as it
/// was if it does not parse, so an editor loses nothing); under --check
/// only the status.
fn stdin(check: bool) -> Status {
    use std::io::Read;
    let mut text = String::new();
    let limit = MAX_FILE_BYTES as u64 + 1;
    if let Err(e) = std::io::stdin().lock().take(limit).read_to_string(&mut text) {
        eprintln!("error: reading standard input: {e}");
        return Status::Usage;
    }
    if text.len() > MAX_FILE_BYTES {
        eprintln!("error: standard input is larger than {MAX_FILE_BYTES} bytes");
        return Status::Usage;
    }
    match format::format(&text) {
        Ok(formatted) if check => {
            if formatted == text {
                Status::Ok
            } else {
                Status::Failure
            }
        }
        Ok(formatted) => {
            print!("{formatted}");
            Status::Ok
        }
        Err(d) => {
            let mut sources = SourceMap::default();
            sources.add(SourceFile::new("<stdin>", text.as_str()));
            eprintln!("{}", render::human(&d, &sources));
            if !check {
                print!("{text}");
            }
            Status::Failure
        }
    }
}

enum Problem {
    Syntax,
    Io,
}

/// Format one file; whether it changed (or, under `--check`, would).
fn one(path: &Path, check: bool) -> Result<bool, Problem> {
    let shown = path.display().to_string();
    let text = files::read_text(path, MAX_FILE_BYTES as u64).map_err(|e| {
        eprintln!("error: cannot read `{shown}`: {e}");
        Problem::Io
    })?;
    let formatted = match format::format(&text) {
        Ok(f) => f,
        Err(d) => {
            let mut sources = SourceMap::default();
            sources.add(SourceFile::new(shown.as_str(), text.as_str()));
            eprintln!("{}", render::human(&d, &sources));
            return Err(Problem::Syntax);
        }
    };
    if formatted == text {
        return Ok(false);
    }
    if check {
        for line in golden::unified(&text, &formatted, &shown, &format!("{shown} (formatted)")) {
            println!("{}", line.text);
        }
    } else if let Err(e) = std::fs::write(path, &formatted) {
        eprintln!("error: cannot write `{shown}`: {e}");
        return Err(Problem::Io);
    } else {
        eprintln!("formatted {shown}");
    }
    Ok(true)
}
