//! `--realtime`: pacing a recording at the speed it was recorded.

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// `--realtime`: ticks leave no earlier than their `t` after the first
/// one's, so a recording plays at the pace it was recorded.
pub(crate) struct Pace {
    /// The first tick's time and when it left; reset on a new clock.
    origin: Option<(f64, Instant)>,
    stop: Arc<AtomicBool>,
}

/// Longest sleep before the stop flag is looked at again.
const PACE_SLICE: Duration = Duration::from_millis(20);

impl Pace {
    /// Pacing that a signal (`stop`) interrupts.
    pub(crate) fn new(stop: Arc<AtomicBool>) -> Pace {
        Pace { origin: None, stop }
    }

    /// Sleep until the tick at `t` is due; `meanwhile` runs between naps.
    pub(super) fn wait(&mut self, t: f64, resync: bool, mut meanwhile: impl FnMut()) -> io::Result<()> {
        if resync {
            self.origin = None;
        }
        let (t0, started) = *self.origin.get_or_insert((t, Instant::now()));
        // The clock policy bounds `t`, so the offset is a sane duration.
        let Ok(offset) = Duration::try_from_secs_f64((t - t0).max(0.0)) else {
            return Ok(());
        };
        let due = started + offset;
        loop {
            let now = Instant::now();
            if now >= due {
                return Ok(());
            }
            if self.stop.load(Ordering::Relaxed) {
                return Err(io::Error::from(io::ErrorKind::Interrupted));
            }
            meanwhile();
            std::thread::sleep((due - now).min(PACE_SLICE));
        }
    }
}
