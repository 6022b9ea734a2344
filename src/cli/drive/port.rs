//! A port: channel values that come as messages, not lines (a ROS node's
//! subscriptions), and the loop that polls one on the wall clock.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use super::{Driver, Flow, Target};
use crate::cli::Status;
use crate::engine::Slot;
use crate::model::{ChannelId, Model};
use crate::replay::Ticked;

/// Where channel values come from when they do not come as lines (a ROS
/// node's subscriptions), and where each tick leaves by besides the run's
/// own outputs (its publishers).
pub(crate) trait Port {
    /// The values that came since the last call, in order.
    fn poll(&mut self) -> Vec<(ChannelId, Slot)>;
    /// A reloaded profile: `Ok` if the port follows it (both are then
    /// swapped in together), else why not (for the dashboard).
    fn reload(&mut self, model: &Arc<Model>) -> Result<(), String>;
    /// Send a tick out; the port reports its own failures.
    fn tick(&mut self, done: Ticked<'_>);
}

/// Longest sleep between two polls of a port.
const PORT_POLL: Duration = Duration::from_millis(5);

impl Driver<'_> {
    /// The loop over a port: poll, merge, tick on the wall clock, sleep
    /// until the next tick (at most [`PORT_POLL`]).
    pub(super) fn ported(&mut self, mut port: Box<dyn Port>, start: Instant) -> Status {
        loop {
            if self.stop.load(Ordering::Relaxed) {
                return self.end(Status::Ok, "stopped by a signal");
            }
            let now = super::lines::since(&*self.clock, start);
            if self.duration.is_some_and(|d| now >= d) {
                self.out.flush_live();
                return Status::Ok;
            }
            self.reload(Some(&mut *port), None);
            let values = port.poll();
            // The values' ticks, then those due by now, each counted,
            // written and published by the port.
            let Self { session, out, .. } = self;
            let mut ticked = |done: Ticked<'_>| {
                let r = out.tick(done);
                port.tick(done);
                r
            };
            let r = session.update_values(&values, now, &mut ticked).map(|refused| {
                for why in refused {
                    eprintln!("a value refused: {why}");
                }
            });
            let r = r.and_then(|()| session.advance_to(now, &mut ticked));
            if let Flow::Done(s) = self.written(r) {
                return s;
            }
            #[cfg(feature = "serve")]
            if let Some(l) = self.out.live.as_mut() {
                l.flush_if_due(self.clock.now());
            }
            let next = self.session.next_tick().map_or(PORT_POLL, |n| {
                Duration::from_secs_f64((n - super::lines::since(&*self.clock, start)).max(0.0))
            });
            std::thread::sleep(next.min(PORT_POLL));
        }
    }
}
