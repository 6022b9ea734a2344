//! Reading files from disk, bounded: the only place outside `cli` that
//! touches the file system (profile folders, scenario files, recordings).
//! Every read stops one byte past its size limit, whatever the file
//! claims to be (a pseudo-file's metadata says 0 bytes).

use std::fmt;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

use crate::diag::{Code, Diagnostic};

/// Largest file of any kind accepted (a `.motive` file, a table, a
/// scenario), in bytes.
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// Why a file could not be read.
#[derive(Debug)]
pub enum ReadError {
    /// Larger than the limit: (its size, or `limit + 1` for a stream
    /// stopped there, the limit).
    TooLarge(u64, u64),
    /// Not UTF-8 from this byte on.
    NotUtf8(usize),
    /// Not a regular file (a FIFO, a device, a folder): never opened, so
    /// a FIFO without a writer cannot hang the reader.
    NotAFile,
    /// A link that leads out of the folder the file must be in (to
    /// `/proc/self/environ`, a device, a file elsewhere): never read, so
    /// that what it points at cannot be quoted back.
    Outside(PathBuf),
    /// The operating system said no.
    Io(io::Error),
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            // A stream stopped one byte past the limit: its size is unknown.
            ReadError::TooLarge(size, limit) if *size == limit.saturating_add(1) => {
                write!(f, "more than the limit of {limit} bytes")
            }
            ReadError::TooLarge(size, limit) => write!(f, "{size} bytes is more than the limit of {limit}"),
            ReadError::NotUtf8(at) => write!(f, "not UTF-8 (byte {at})"),
            ReadError::NotAFile => f.write_str("not a regular file"),
            ReadError::Outside(to) => write!(
                f,
                "it leads out of the profile's folder (to `{}`), and a profile's files are read only from inside it",
                to.display()
            ),
            ReadError::Io(e) => write!(f, "{e}"),
        }
    }
}

/// Refuse a text longer than [`MAX_FILE_BYTES`] (for texts that did not come
/// through [`read_text`]: the embedded profile, overlays, fuzz input).
pub fn check_size(text: &str) -> Result<(), Diagnostic> {
    if text.len() <= MAX_FILE_BYTES {
        return Ok(());
    }
    Err(Diagnostic::new(
        Code::Limit,
        format!("file is {} bytes, more than the limit of {MAX_FILE_BYTES}", text.len()),
    )
    .help("split it into smaller files"))
}

/// Read a UTF-8 file of at most `limit` bytes; a larger one is refused
/// (a regular file by its size, unread; anything else after `limit + 1`
/// bytes).
pub fn read_text(path: &Path, limit: u64) -> Result<String, ReadError> {
    // Following symbolic links: a dangling one is an error here, by name.
    if !std::fs::metadata(path).map_err(ReadError::Io)?.is_file() {
        return Err(ReadError::NotAFile);
    }
    let file = std::fs::File::open(path).map_err(ReadError::Io)?;
    let claimed = file.metadata().map_err(ReadError::Io)?.len();
    if claimed > limit {
        return Err(ReadError::TooLarge(claimed, limit));
    }
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    let read = bytes.len() as u64;
    if read > limit {
        return Err(ReadError::TooLarge(read, limit));
    }
    String::from_utf8(bytes).map_err(|e| ReadError::NotUtf8(e.utf8_error().valid_up_to()))
}

/// [`read_text`] of a file that must be, once its links are followed,
/// inside one of the folders `inside` (already canonical).
pub fn read_text_within(inside: &[&Path], path: &Path, limit: u64) -> Result<String, ReadError> {
    let real = std::fs::canonicalize(path).map_err(ReadError::Io)?;
    if !inside.iter().any(|folder| real.starts_with(folder)) {
        return Err(ReadError::Outside(real));
    }
    read_text(&real, limit)
}

/// `path` with its links followed and made absolute (as given when it
/// cannot be: a missing folder is reported by the reader that lists it).
pub fn real_path(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Whether `path` is a directory (following symbolic links).
pub fn is_dir(path: &Path) -> bool {
    path.is_dir()
}

/// Whether `path` is a regular file (following symbolic links).
pub fn is_file(path: &Path) -> bool {
    path.is_file()
}

/// The entries of a folder with this extension, sorted by path: every
/// one but folders, so that one that cannot be read (a dangling symbolic
/// link, a FIFO) is named by [`read_text`] instead of left out unseen.
pub fn list(dir: &Path, ext: &str) -> io::Result<Vec<PathBuf>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| !p.is_dir() && p.extension().is_some_and(|x| x == ext))
        .collect();
    paths.sort();
    Ok(paths)
}
