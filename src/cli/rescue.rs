//! What a second signal still saves. The first SIGINT/SIGTERM ends a
//! command cleanly; the second ends the process at once (status 130), so
//! that a run blocked on a stdout nobody reads can always be stopped. The
//! output a command has computed but not yet flushed must not die with
//! it: each output stream of a run is a [`Saved`] writer, its buffer
//! behind a lock of its own and listed here, and the second signal
//! flushes every listed one before the process ends. A file never blocks,
//! so files go first; a pipe may (nobody reads it), so it goes last and
//! is abandoned after [`GRACE`].

use std::fs::File;
use std::io::{self, Write};
use std::path::Path;
use std::sync::mpsc;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError, Weak};
use std::time::Duration;

use super::Status;

/// The buffer of an output stream; a live run flushes it every tick.
pub(crate) const BUFFER: usize = 1 << 16;

/// How long the second signal waits for the outputs to be flushed before
/// the process ends anyway (a pipe nobody reads never takes them).
pub(crate) const GRACE: Duration = Duration::from_millis(500);

/// A writer (with its buffer) that the signal's thread may flush too.
type Shared = Mutex<Box<dyn Write + Send>>;

/// Every [`Saved`] writer alive, and whether it may block.
static LISTED: Mutex<Vec<(Weak<Shared>, Blocks)>> = Mutex::new(Vec::new());

/// Whether flushing a writer can wait on someone else.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Blocks {
    /// A regular file: a write returns.
    Never,
    /// A pipe, a terminal or a socket: a reader that does not read holds
    /// the write.
    Maybe,
}

/// An output stream whose unflushed bytes a second signal still writes
/// out. Each call locks the buffer, so a flush from the signal's thread
/// falls between two whole writes: a trace line or an action document
/// is never cut.
pub(crate) struct Saved(Arc<Shared>);

impl Saved {
    /// `inner` (a buffered writer), listed for the second signal.
    pub(crate) fn new(inner: impl Write + Send + 'static, blocks: Blocks) -> Saved {
        let shared: Arc<Shared> = Arc::new(Mutex::new(Box::new(inner)));
        let mut listed = lock(&LISTED);
        listed.retain(|(w, _)| w.strong_count() > 0);
        listed.push((Arc::downgrade(&shared), blocks));
        Saved(shared)
    }

    /// A file output (`--trace FILE`), created and buffered; a file that
    /// cannot be created is said on stderr.
    pub(crate) fn create(path: &Path) -> Result<Saved, Status> {
        match File::create(path) {
            Ok(f) => Ok(Saved::new(
                Named::new(format!("`{}`", path.display()), io::BufWriter::with_capacity(BUFFER, f)),
                Blocks::Never,
            )),
            Err(e) => {
                eprintln!("error: cannot create `{}`: {e}", path.display());
                Err(Status::Usage)
            }
        }
    }

    /// Standard output with a buffer of `capacity` bytes: it never blocks
    /// when it is a regular file.
    pub(crate) fn stdout(capacity: usize) -> Saved {
        let blocks = if stdout_is_a_file() {
            Blocks::Never
        } else {
            Blocks::Maybe
        };
        Saved::new(
            Named::new(
                "stdout".to_string(),
                io::BufWriter::with_capacity(capacity, io::stdout()),
            ),
            blocks,
        )
    }
}

/// A writer whose errors name it (`` `/dev/full`: No space left on
/// device ``), of the same kind, so that a run's one error line says which
/// output failed.
struct Named<W> {
    name: String,
    inner: W,
}

impl<W: Write> Named<W> {
    fn new(name: String, inner: W) -> Self {
        Named { name, inner }
    }

    fn named<T>(&self, r: io::Result<T>) -> io::Result<T> {
        r.map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", self.name)))
    }
}

impl<W: Write> Write for Named<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = self.inner.write(buf);
        self.named(r)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        let r = self.inner.write_all(buf);
        self.named(r)
    }

    fn flush(&mut self) -> io::Result<()> {
        let r = self.inner.flush();
        self.named(r)
    }
}

impl Write for Saved {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        lock(&self.0).write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        lock(&self.0).write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        lock(&self.0).flush()
    }
}

/// A lock whose holder panicked still guards a usable buffer.
fn lock<T: ?Sized>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Whether standard output is a regular file (`> out.xml`).
fn stdout_is_a_file() -> bool {
    std::fs::metadata("/dev/stdout").is_ok_and(|m| m.is_file())
}

/// Flush every listed writer, those that never block first; give up on
/// the rest after [`GRACE`]. Called by the second signal, just before
/// the process ends.
pub(crate) fn save_all() {
    let mut writers: Vec<(Arc<Shared>, Blocks)> = lock(&LISTED)
        .iter()
        .filter_map(|(w, b)| w.upgrade().map(|w| (w, *b)))
        .collect();
    writers.sort_by_key(|(_, b)| *b);
    let (done, finished) = mpsc::channel();
    // On a thread of its own: a pipe nobody reads holds its flush (or the
    // loop's write, and with it the lock) for good.
    let flushing = std::thread::Builder::new().spawn(move || {
        for (w, _) in writers {
            // An error here has nobody left to tell.
            let _ = lock(&w).flush();
        }
        let _ = done.send(());
    });
    if flushing.is_ok() {
        let _ = finished.recv_timeout(GRACE);
    }
}
