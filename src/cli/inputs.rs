//! A command never destroys its own input. Before a command creates or
//! truncates an output, the output is looked up among the files the
//! command reads (its frames, trace, scenarios, recordings, fit file and
//! profile): the same file by device and inode, so that a hard link, a
//! symbolic link or another spelling of the path is caught too. A match
//! is refused, naming the flag and the input, with status 2, and nothing
//! is written.

use std::fs::Metadata;
use std::path::{Path, PathBuf};

use super::Status;
use crate::profile::{Origin, ProfileFolder};

/// How standard input is listed among the inputs.
const STDIN: &str = "<stdin>";

/// A file's identity: its device and inode (elsewhere, its canonical
/// path).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Identity(#[cfg(unix)] (u64, u64), #[cfg(not(unix))] PathBuf);

impl Identity {
    /// The identity of the file `path` names (through links), if it exists.
    fn of(path: &Path) -> Option<Identity> {
        std::fs::metadata(path)
            .ok()
            .and_then(|m| Identity::from_metadata(path, &m))
    }

    #[cfg(unix)]
    fn from_metadata(_: &Path, m: &Metadata) -> Option<Identity> {
        use std::os::unix::fs::MetadataExt;
        Some(Identity((m.dev(), m.ino())))
    }

    #[cfg(not(unix))]
    fn from_metadata(path: &Path, _: &Metadata) -> Option<Identity> {
        std::fs::canonicalize(path).ok().map(Identity)
    }
}

/// The files a command reads, each with what it is to the command.
#[derive(Debug, Default)]
pub(crate) struct Inputs {
    files: Vec<(Identity, PathBuf, String)>,
}

impl Inputs {
    /// Nothing read yet.
    pub(crate) fn new() -> Inputs {
        Inputs::default()
    }

    /// `path`, described as `what` (`the frames`), if it is a regular file
    /// (a device such as `/dev/null` is no one's input to destroy).
    pub(crate) fn add(&mut self, path: &Path, what: &str) {
        if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
            return;
        }
        if let Some(id) = Identity::of(path) {
            self.files.push((id, path.to_path_buf(), what.to_string()));
        }
    }

    /// Standard input, when it is a regular file (`< rec.jsonl`).
    pub(crate) fn add_stdin(&mut self, what: &str) {
        let stdin = Path::new("/dev/stdin");
        if std::fs::metadata(stdin).is_ok_and(|m| m.is_file()) {
            if let Some(id) = Identity::of(stdin) {
                self.files.push((id, PathBuf::from(STDIN), what.to_string()));
            }
        }
    }

    /// Every file in the folders of a profile read from disk.
    pub(crate) fn add_profile(&mut self, origin: &Origin) {
        let Origin::Dir(root) = origin else {
            return;
        };
        for folder in ProfileFolder::ALL {
            self.add_tree(&root.join(folder.name()), "a file of the profile", 0);
        }
    }

    /// Every file under `dir`, a few folders deep.
    pub(crate) fn add_tree(&mut self, dir: &Path, what: &str, depth: usize) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() && depth < 4 {
                self.add_tree(&path, what, depth + 1);
            } else if path.is_file() {
                self.add(&path, what);
            }
        }
    }

    /// The files listed, each with what it is.
    #[cfg_attr(not(feature = "fit"), allow(dead_code))] // only `fit --out` lists them
    pub(crate) fn listed(&self) -> impl Iterator<Item = (&Path, &str)> {
        self.files.iter().map(|(_, p, w)| (p.as_path(), w.as_str()))
    }

    /// The input that `output` is, and what it is, if it is one.
    pub(crate) fn holds(&self, output: &Path) -> Option<(&Path, &str)> {
        let id = Identity::of(output)?;
        let (_, path, what) = self.files.iter().find(|(i, ..)| *i == id)?;
        Some((path, what))
    }

    /// Whether `output` (written by `flag`) is one of the inputs; if it
    /// is, say so on stderr.
    pub(crate) fn refuse(&self, flag: &str, output: &Path) -> Result<(), Status> {
        self.refuse_saying(flag, output, "write to another file")
    }

    /// [`Inputs::refuse`] with its own help (how to write elsewhere).
    pub(crate) fn refuse_saying(&self, flag: &str, output: &Path, help: &str) -> Result<(), Status> {
        let Some((path, what)) = self.holds(output) else {
            return Ok(());
        };
        // Named as the output is, the input needs no second name.
        let named = if path == output || path == Path::new(STDIN) {
            String::new()
        } else {
            format!(", `{}` (the same file)", path.display())
        };
        eprintln!(
            "error: {flag} `{}` is {what}{named}: writing it would destroy it before it is read\n  \
             = help: {help}; `{}` is left as it was",
            output.display(),
            output.display(),
        );
        Err(Status::Usage)
    }

    /// Whether standard output, when it is a regular file, is one of the
    /// inputs (`run rec.jsonl >> rec.jsonl` would read its own output).
    pub(crate) fn refuse_stdout(&self) -> Result<(), Status> {
        let stdout = Path::new("/dev/stdout");
        if !std::fs::metadata(stdout).is_ok_and(|m| m.is_file()) {
            return Ok(());
        }
        let Some(id) = Identity::of(stdout) else {
            return Ok(());
        };
        match self.files.iter().find(|(i, ..)| *i == id) {
            Some((_, path, what)) => {
                eprintln!(
                    "error: standard output is {what}, `{}`: the command would read what it writes\n  \
                     = help: redirect the output to another file",
                    path.display()
                );
                Err(Status::Usage)
            }
            None => Ok(()),
        }
    }
}

/// Whether `a` and `b` name the same file or folder.
#[cfg_attr(not(feature = "fit"), allow(dead_code))] // only `fit --out` asks
pub(crate) fn same(a: &Path, b: &Path) -> bool {
    Identity::of(a).is_some_and(|x| Identity::of(b).is_some_and(|y| x == y))
}

/// Whether `path` (which may not exist yet) lies inside the folder `dir`
/// or is it: judged by the nearest part of it that exists, through links.
#[cfg_attr(not(feature = "fit"), allow(dead_code))] // only `fit --out` asks
pub(crate) fn inside(path: &Path, dir: &Path) -> bool {
    let Ok(dir) = std::fs::canonicalize(dir) else {
        return false;
    };
    path.ancestors()
        .find_map(|a| std::fs::canonicalize(if a.as_os_str().is_empty() { Path::new(".") } else { a }).ok())
        .is_some_and(|a| a.starts_with(&dir))
}
