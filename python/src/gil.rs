//! Sharing the interpreter while the engine works: an agent's lock is
//! waited for without the GIL, a long stretch of work with the GIL lets
//! other threads in, and a long run without it looks at Python's signals
//! (Ctrl-C) now and then.

use std::sync::{Mutex, MutexGuard, TryLockError};

use pyo3::prelude::*;

/// Items handled between two chances for other threads (building ticks,
/// converting frames) and the size of an `iter_run` chunk.
pub(crate) const CHUNK: usize = 1 << 14;

/// Lines a run goes through between two looks at Python's signals: a few
/// milliseconds, even on a loaded machine.
pub(crate) const SIGNALS_EVERY: usize = 1 << 12;

/// Lock `m`, waiting for it (when another thread is running the agent)
/// with the GIL released, so that the wait freezes no other Python thread.
pub(crate) fn lock<'a, T: Send>(py: Python<'_>, m: &'a Mutex<T>) -> MutexGuard<'a, T> {
    loop {
        match m.try_lock() {
            Ok(guard) => return guard,
            // A panic cannot leave the state half-changed: a poisoned lock
            // still holds a whole one.
            Err(TryLockError::Poisoned(e)) => return e.into_inner(),
            // Wait until it is free, then take it with the GIL (another
            // thread may be quicker: then wait again).
            Err(TryLockError::WouldBlock) => py.detach(|| drop(m.lock())),
        }
    }
}

/// Let Python in during a long stretch with the GIL: raise a pending
/// signal's exception (Ctrl-C), and let other threads run.
pub(crate) fn breathe(py: Python<'_>) -> PyResult<()> {
    py.check_signals()?;
    py.detach(|| ());
    Ok(())
}

/// From code running without the GIL: the exception of a pending signal
/// (Ctrl-C's `KeyboardInterrupt`), if any.
pub(crate) fn interrupted() -> Option<PyErr> {
    Python::attach(|py| py.check_signals().err())
}
