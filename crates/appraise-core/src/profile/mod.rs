//! Finding, reading and loading a profile.
//!
//! A profile is a directory with `motives/`, `emotions/` and `behaviours/`.
//! [`ProfileSource`] reads one (from disk or the copy embedded in the
//! binary); [`load`] parses every file separately and resolves the whole,
//! collecting every diagnostic. `check`, `run` and every other command share
//! this one path, so what `check` accepts is exactly what `run` runs.

pub mod embedded;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::files::{self, MAX_FILE_BYTES};
use crate::model::Model;
use crate::resolve::{self, Folder};
use crate::source::{SourceFile, SourceMap};

pub use crate::resolve::Folder as ProfileFolder;

/// Where a profile came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A directory on disk.
    Dir(PathBuf),
    /// The default ROBIN profile compiled into the binary.
    Embedded,
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::Dir(p) if p == Path::new(".") => write!(f, "the profile in the current directory"),
            Origin::Dir(p) => write!(f, "the profile in `{}`", p.display()),
            Origin::Embedded => write!(f, "the embedded default profile (ROBIN)"),
        }
    }
}

/// The raw files of a profile, paths relative to its root.
#[derive(Debug, Clone)]
pub struct ProfileSource {
    /// Where it came from.
    pub origin: Origin,
    /// `(relative path, text)`, sorted by path.
    pub files: Vec<(String, String)>,
    /// Problems met while reading (missing folders, unreadable files).
    pub problems: Vec<Diagnostic>,
    /// Folders that could not be read: nothing in them is reported missing.
    pub unreadable: Vec<Folder>,
}

impl ProfileSource {
    /// The default profile embedded in the binary.
    pub fn embedded() -> Self {
        let files = embedded::FILES
            .iter()
            .map(|(p, t)| (p.to_string(), t.to_string()))
            .collect();
        ProfileSource {
            origin: Origin::Embedded,
            files,
            problems: Vec::new(),
            unreadable: Vec::new(),
        }
    }

    /// This profile with one file replaced, or added in its folder's order
    /// (for tests, fuzzing and tools that try an edit before writing it).
    pub fn with_file(mut self, path: &str, text: &str) -> Self {
        match self.files.iter_mut().find(|(p, _)| p == path) {
            Some((_, t)) => *t = text.to_string(),
            None => {
                self.files.push((path.to_string(), text.to_string()));
                let rank = |p: &str| Folder::of(p).map_or(Folder::ALL.len(), |f| f as usize);
                self.files.sort_by(|a, b| (rank(&a.0), &a.0).cmp(&(rank(&b.0), &b.0)));
            }
        }
        self
    }

    /// Read a profile directory. Unreadable files become diagnostics; the
    /// rest is still read.
    pub fn from_dir(root: &Path) -> Self {
        let mut files = Vec::new();
        let mut problems = Vec::new();
        let mut unreadable = Vec::new();
        // Files are read only from inside the profile's folder or their
        // own (`motives/`, which may be a link to a shared folder), links
        // followed: a link to `/proc/self/environ` would have its text
        // quoted back in a diagnostic. (A folder that cannot be resolved
        // cannot be listed either: that is reported below.)
        let real_root = files::real_path(root);
        for f in Folder::ALL {
            let (folder, ext) = (f.name(), f.ext());
            let dir = root.join(folder);
            let mut paths = match files::list(&dir, ext) {
                Ok(p) => p,
                Err(e) => {
                    problems.push(
                        Diagnostic::new(Code::Io, format!("cannot read folder `{}`: {e}", dir.display())).help(
                            format!(
                                "a profile needs `motives/`, `emotions/` and `behaviours/`; `{}` has no usable `{folder}/`",
                                root.display()
                            ),
                        ),
                    );
                    unreadable.push(f);
                    continue;
                }
            };
            if paths.is_empty() {
                problems.push(Diagnostic::new(
                    Code::MissingFolder,
                    format!("folder `{}` has no `.{ext}` files", dir.display()),
                ));
                // Everything it should declare is missing: one report is enough.
                unreadable.push(f);
            }
            if paths.len() > MAX_FILES_PER_FOLDER {
                problems.push(
                    Diagnostic::new(
                        Code::Limit,
                        format!(
                            "folder `{folder}/` has {} files, more than {MAX_FILES_PER_FOLDER}",
                            paths.len()
                        ),
                    )
                    .help("a profile's folders hold its own files; move other data elsewhere"),
                );
                paths.truncate(MAX_FILES_PER_FOLDER);
            }
            let real_dir = files::real_path(&dir);
            for path in paths {
                let rel = format!(
                    "{folder}/{}",
                    path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default()
                );
                // A file that cannot be read may declare anything: its
                // folder counts as broken, so nothing is reported missing.
                match files::read_text_within(&[&real_root, &real_dir], &path, MAX_FILE_BYTES as u64) {
                    Ok(text) => files.push((rel, text)),
                    Err(e) => {
                        let (code, help) = match e {
                            files::ReadError::TooLarge(..) => {
                                (Code::Limit, "a profile's files are UTF-8 text of at most 1 MiB")
                            }
                            files::ReadError::Outside(_) => {
                                (Code::Io, "copy the file into the profile instead of linking to it")
                            }
                            _ => (Code::Io, "a profile's files are UTF-8 text of at most 1 MiB"),
                        };
                        problems
                            .push(Diagnostic::new(code, format!("cannot read `{}`: {e}", path.display())).help(help));
                        unreadable.push(f);
                    }
                }
            }
        }
        ProfileSource {
            origin: Origin::Dir(root.to_path_buf()),
            files,
            problems,
            unreadable,
        }
    }

    /// Choose the profile: the given directory; else the current
    /// directory if it has `motives/`; else the embedded default.
    pub fn resolve(dir: Option<&Path>) -> Self {
        match dir {
            Some(d) => Self::from_dir(d),
            None if files::is_dir(Path::new("motives")) => Self::from_dir(Path::new(".")),
            None => Self::embedded(),
        }
    }
}

/// Most files read from one folder of a profile.
pub const MAX_FILES_PER_FOLDER: usize = 256;

/// A loaded profile: its sources, the model if it is clean, and every
/// diagnostic (warnings too), sorted by position.
#[derive(Debug)]
pub struct Loaded {
    /// Where it came from.
    pub origin: Origin,
    /// All files, for rendering diagnostics.
    pub sources: SourceMap,
    /// The model, when there is no error (shared: a model serves any number of agents).
    pub model: Option<Arc<Model>>,
    /// Everything found.
    pub diagnostics: Vec<Diagnostic>,
}

impl Loaded {
    /// Number of errors and warnings.
    pub fn counts(&self) -> (usize, usize) {
        crate::diag::counts(&self.diagnostics)
    }
}

/// Parse, resolve and check a whole profile.
pub fn load(source: ProfileSource) -> Loaded {
    let mut sources = SourceMap::default();
    let mut diags = Diagnostics::default();
    for p in source.problems {
        diags.push(p);
    }
    // Paths as the user can open them from the current directory.
    let root = match &source.origin {
        Origin::Dir(d) if d != Path::new(".") => Some(d.clone()),
        _ => None,
    };
    let fingerprint = fingerprint(&source.files);
    let files: Vec<_> = source
        .files
        .into_iter()
        .filter_map(|(path, text)| {
            let folder = Folder::of(&path)?;
            let shown = root
                .as_ref()
                .map_or(path.clone(), |r| r.join(&path).display().to_string());
            Some((sources.add(SourceFile::new(shown, text)), folder))
        })
        .collect();
    let model = resolve::profile(&sources, &files, &source.unreadable, &mut diags);
    let model = if diags.has_errors() {
        None
    } else {
        model.map(|m| Arc::new(Model { fingerprint, ..m }))
    };
    Loaded {
        origin: source.origin,
        sources,
        model,
        diagnostics: diags.into_sorted(),
    }
}

/// FNV-1a over the files' relative paths and texts: the same profile gives
/// the same value wherever it is read from.
fn fingerprint(files: &[(String, String)]) -> u64 {
    files.iter().fold(crate::hash::FNV_OFFSET, |h, (path, text)| {
        crate::hash::fold(h, path.bytes().chain([0]).chain(text.bytes()).chain([0]))
    })
}
