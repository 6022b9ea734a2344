//! ROS time from `/clock`, for `use_sim_time`: the tick loop's clock moves
//! as the simulator's (or a bag's) clock does, and stops while it stops.
//! Before the first `/clock` message, time stands still (ROS time zero,
//! as rclcpp's). A `/clock` that goes back (a bag looped) holds the clock
//! where it was: the loop's instants only go forward.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::host::Clock;

/// The simulated clock, fed by the node and read by the tick loop.
#[derive(Debug)]
pub struct SimClock {
    /// The instant the loop sees at the first `/clock`.
    origin: Instant,
    /// (the first /clock in ns, the latest in ns).
    state: Mutex<Option<(i64, i64)>>,
}

impl SimClock {
    /// A clock that stands until the first `/clock`.
    pub fn new() -> Arc<SimClock> {
        Arc::new(SimClock {
            origin: crate::host::Wall.now(),
            state: Mutex::new(None),
        })
    }

    /// A `/clock` message (ns of ROS time).
    pub fn set(&self, ns: i64) {
        let mut s = self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        *s = match *s {
            None => Some((ns, ns)),
            Some((first, latest)) => Some((first, latest.max(ns))),
        };
    }

    /// ROS time now, in ns (0 before the first `/clock`).
    pub fn ros_ns(&self) -> i64 {
        let s = self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        s.map_or(0, |(_, latest)| latest)
    }
}

impl Clock for SimClock {
    fn now(&self) -> Instant {
        let s = self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let since = s.map_or(0, |(first, latest)| latest.saturating_sub(first));
        self.origin + Duration::from_nanos(u64::try_from(since).unwrap_or(0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_moves_with_clock_messages_only() {
        let c = SimClock::new();
        let t0 = c.now();
        std::thread::sleep(Duration::from_millis(5));
        assert_eq!(c.now(), t0, "time moved before any /clock");
        c.set(1_000_000_000_000);
        assert_eq!(c.now(), t0);
        c.set(1_000_500_000_000);
        assert_eq!(c.now() - t0, Duration::from_millis(500));
        assert_eq!(c.ros_ns(), 1_000_500_000_000);
        c.set(1_000_100_000_000);
        assert_eq!(
            c.now() - t0,
            Duration::from_millis(500),
            "a clock that went back moved the loop back"
        );
    }
}
