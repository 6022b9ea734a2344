//! `appraise init DIR`: a new profile to edit, copied from the embedded
//! default, with a starter scenario and its golden file, so that `check`
//! and `test` pass in it from the first minute.

use std::path::{Path, PathBuf};

use super::Status;
use crate::profile::embedded;

/// The starter scenario and its golden outcome, as the repository has them,
/// and the mood's file with its tables commented out (the profile stays the
/// default's until they are uncommented).
const STARTER: &[(&str, &str)] = &[
    ("emotions/mood.toml", include_str!("../../assets/init/mood.toml")),
    (
        "tests/scenarios/first_encounter.toml",
        include_str!("../../tests/scenarios/first_encounter.toml"),
    ),
    (
        "tests/scenarios/first_encounter.golden",
        include_str!("../../tests/scenarios/first_encounter.golden"),
    ),
];

/// Arguments of `init`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// The folder to create (or an empty one to fill).
    #[arg(value_name = "DIR")]
    dir: PathBuf,
}

/// Run `init`.
pub(super) fn run(args: &Args) -> Status {
    let dir = &args.dir;
    match std::fs::read_dir(dir).map(|mut entries| entries.next().is_some()) {
        Ok(true) => {
            eprintln!(
                "error: `{}` is not empty: init writes a new profile into a new or empty folder, and overwrites nothing",
                dir.display()
            );
            return Status::Usage;
        }
        Ok(false) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => {
            eprintln!("error: cannot read `{}`: {e}", dir.display());
            return Status::Usage;
        }
    }
    let files = embedded::FILES.iter().chain(STARTER);
    for (rel, text) in files.clone() {
        if let Err(e) = write(dir, rel, text) {
            eprintln!("error: cannot write `{}`: {e}", dir.join(rel).display());
            return Status::Usage;
        }
    }
    let count = files.count();
    eprintln!("wrote the default ROBIN profile to `{}` ({count} files)", dir.display());
    eprintln!(
        "next: `appraise check --profile {0}`, `appraise test --profile {0}`, then edit {0}/motives/",
        dir.display()
    );
    Status::Ok
}

fn write(dir: &Path, rel: &str, text: &str) -> std::io::Result<()> {
    let path = dir.join(rel);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    // `create_new`: a file that appeared since the folder was found empty
    // is not overwritten.
    let mut f = std::fs::OpenOptions::new().write(true).create_new(true).open(path)?;
    std::io::Write::write_all(&mut f, text.as_bytes())
}
