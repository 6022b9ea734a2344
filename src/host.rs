//! What the hosts (`run`, `ros`, `appraise serve`) share that is not the
//! engine's: the clock. The core never reads one (frames carry their time);
//! a host reads it through a [`Clock`] it can replace, so a test drives
//! time by hand instead of sleeping. Only this module and the CLI read the
//! machine's clock (the architecture test holds it).

use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// Where a host takes "now" from.
pub trait Clock: Send + Sync + std::fmt::Debug {
    /// The current instant.
    fn now(&self) -> Instant;
}

/// The machine's monotonic clock.
#[derive(Debug, Default, Clone, Copy)]
pub struct Wall;

impl Clock for Wall {
    fn now(&self) -> Instant {
        Instant::now()
    }
}

/// A clock that moves only when told to (for tests).
#[derive(Debug)]
pub struct Manual(Mutex<Instant>);

impl Manual {
    /// A manual clock standing at the machine's now.
    pub fn new() -> Arc<Manual> {
        Arc::new(Manual(Mutex::new(Instant::now())))
    }

    /// Move the clock forward by `by`.
    pub fn advance(&self, by: Duration) {
        let mut now = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        *now += by;
    }
}

impl Clock for Manual {
    fn now(&self) -> Instant {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The machine's clock, shared.
pub fn wall() -> Arc<dyn Clock> {
    Arc::new(Wall)
}
