//! Frame time that never freezes: which time stamps a session accepts, and
//! how it resynchronises when a source's clock jumps.
//!
//! The policy, as the README states it:
//!
//! - A time stamp must be finite and at most [`MAX_TIME`] seconds in size:
//!   anything else (`1e308`) is bad input, never a new clock.
//! - A stamp at or after the last accepted one, and at most `max_gap`
//!   seconds after it, is accepted.
//! - A stamp earlier than the last, or further ahead than `max_gap`, is
//!   skipped and reported, once per run. If [`RESYNC_AFTER`] stamps in a row
//!   agree with each other (each at or after the one before, within
//!   `max_gap`) but not with the old timeline, the source has a new clock:
//!   the last of them is accepted and the session resynchronises, placing
//!   it one frame period after the last accepted time. A stamp that fits
//!   the old timeline again ends the run (a frame stamped in milliseconds
//!   among frames in seconds loses only itself).
//!
//! The engine's time goes on from where it was, so `dt` is never negative:
//! engine time = stamp + offset, and a resynchronisation changes the offset.

/// Largest time stamp accepted, in seconds (about 3,000 years: Unix-epoch
/// seconds are fine, epoch milliseconds and `1e308` are not).
pub const MAX_TIME: f64 = 1e11;

/// Largest `--max-gap`, in seconds: one update may then run at most this
/// long a stretch of ticks.
pub const MAX_GAP_LIMIT: f64 = 3600.0;

/// Stamps in a row on a new timeline after which the clock resynchronises.
pub const RESYNC_AFTER: usize = 3;

/// Default largest forward jump between two frames, in seconds.
pub const DEFAULT_MAX_GAP: f64 = 30.0;

/// What became of a time stamp.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Accepted at this engine time; `resynced` if the clock was just
    /// resynchronised on it.
    Accept {
        /// The engine time.
        t: f64,
        /// Whether this stamp resynchronised the clock.
        resynced: bool,
    },
    /// Skipped: the first of a run (`report`: say so), or a later one.
    Skip {
        /// Whether this is the first skipped stamp of a run.
        report: bool,
        /// Why, for the report.
        why: String,
    },
    /// Not a time stamp at all.
    Absurd(String),
}

/// The time-stamp policy of one source.
#[derive(Debug, Clone)]
pub struct Clock {
    max_gap: f64,
    period: f64,
    /// The last accepted stamp, and its engine time.
    last: Option<(f64, f64)>,
    /// Engine time minus stamp.
    offset: f64,
    /// A run of skipped stamps that agree with each other.
    run: Vec<f64>,
}

impl Clock {
    /// A clock allowing jumps of up to `max_gap` seconds; `period` is the
    /// nominal frame period (where a resynchronised frame is placed).
    pub fn new(max_gap: f64, period: f64) -> Self {
        Clock {
            max_gap,
            period,
            last: None,
            offset: 0.0,
            run: Vec::with_capacity(RESYNC_AFTER),
        }
    }

    /// The engine time of the last accepted stamp.
    pub fn last(&self) -> Option<f64> {
        self.last.map(|(_, t)| t)
    }

    /// The last accepted stamp itself.
    pub fn last_stamp(&self) -> Option<f64> {
        self.last.map(|(s, _)| s)
    }

    /// Take a time from a monotonic clock: it cannot jump or go back, so
    /// it is accepted as it is (the engine time goes on from the last).
    pub fn monotonic(&mut self, now: f64) -> f64 {
        let t = self.last().map_or(now, |last| now.max(last));
        self.last = Some((t, t));
        self.run.clear();
        t
    }

    /// Judge a stamp.
    pub fn admit(&mut self, stamp: f64) -> Verdict {
        if !stamp.is_finite() || stamp.abs() > MAX_TIME {
            return Verdict::Absurd(format!(
                "time {} is not a plausible time stamp (at most {MAX_TIME:e} s)",
                short(stamp)
            ));
        }
        let Some((last, last_engine)) = self.last else {
            self.last = Some((stamp, stamp + self.offset));
            return Verdict::Accept {
                t: stamp + self.offset,
                resynced: false,
            };
        };
        let fits = |from: f64| stamp >= from && stamp - from <= self.max_gap;
        if fits(last) {
            self.run.clear();
            let t = stamp + self.offset;
            self.last = Some((stamp, t));
            return Verdict::Accept { t, resynced: false };
        }
        match self.run.last().copied() {
            Some(prev) if fits(prev) => {
                self.run.push(stamp);
                if self.run.len() >= RESYNC_AFTER {
                    self.run.clear();
                    self.offset = last_engine + self.period - stamp;
                    let t = stamp + self.offset;
                    self.last = Some((stamp, t));
                    return Verdict::Accept { t, resynced: true };
                }
                // Not reported again by `run` (the first of the run was),
                // but said to whoever asks (an HTTP client gets it).
                Verdict::Skip {
                    report: false,
                    why: format!(
                        "time {} agrees with the {} stamp(s) before it on a new clock; frame skipped ({} more in a row resynchronise the session)",
                        short(stamp),
                        self.run.len() - 1,
                        RESYNC_AFTER - self.run.len()
                    ),
                }
            }
            _ => {
                let first = self.run.is_empty();
                self.run.clear();
                self.run.push(stamp);
                let why = if stamp < last {
                    format!(
                        "time {} is earlier than the previous frame's {}",
                        short(stamp),
                        short(last)
                    )
                } else {
                    format!(
                        "time {} jumps {} s past the previous frame's {}, more than --max-gap {} s",
                        short(stamp),
                        short(stamp - last),
                        short(last),
                        short(self.max_gap)
                    )
                };
                Verdict::Skip {
                    report: first,
                    why: format!(
                        "{why}; frame skipped ({RESYNC_AFTER} in a row on a new clock resynchronise the session)"
                    ),
                }
            }
        }
    }
}

/// A number for a message: plain when short, in exponent form when not
/// (a 309-digit `1e308` helps nobody).
fn short(x: f64) -> String {
    if x.abs() >= 1e7 || (x != 0.0 && x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accepted(v: &Verdict) -> Option<f64> {
        match v {
            Verdict::Accept { t, .. } => Some(*t),
            _ => None,
        }
    }

    #[test]
    fn a_millisecond_stamp_loses_only_itself() {
        let mut c = Clock::new(30.0, 0.1);
        assert_eq!(accepted(&c.admit(100.0)), Some(100.0));
        assert!(matches!(c.admit(100_100.0), Verdict::Skip { report: true, .. }));
        assert_eq!(accepted(&c.admit(100.2)), Some(100.2));
        assert_eq!(accepted(&c.admit(100.3)), Some(100.3));
    }

    #[test]
    fn a_new_clock_is_adopted_after_three_agreeing_stamps() {
        let mut c = Clock::new(30.0, 0.1);
        c.admit(500.0);
        assert!(matches!(c.admit(1.0), Verdict::Skip { report: true, .. }));
        assert!(matches!(c.admit(1.1), Verdict::Skip { report: false, .. }));
        let v = c.admit(1.2);
        assert_eq!(
            v,
            Verdict::Accept {
                t: 500.1,
                resynced: true
            }
        );
        assert!((accepted(&c.admit(1.3)).unwrap_or(0.0) - 500.2).abs() < 1e-9);
    }

    #[test]
    fn unix_epoch_seconds_are_time_stamps() {
        let mut c = Clock::new(30.0, 0.1);
        assert_eq!(accepted(&c.admit(1.76e9)), Some(1.76e9));
    }

    #[test]
    fn a_monotonic_clock_is_never_held_back() {
        let mut c = Clock::new(30.0, 0.1);
        assert_eq!(c.monotonic(0.0), 0.0);
        // A minute of silence is no jump for a clock that cannot jump.
        assert_eq!(c.monotonic(60.0), 60.0);
    }

    #[test]
    fn absurd_stamps_are_bad_input() {
        let mut c = Clock::new(30.0, 0.1);
        c.admit(1.0);
        for x in [1e308, f64::NAN, -2e11, 1.7e12] {
            assert!(matches!(c.admit(x), Verdict::Absurd(_)), "{x}");
        }
        assert_eq!(accepted(&c.admit(1.1)), Some(1.1));
    }
}
