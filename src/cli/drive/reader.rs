//! The reader thread of a live stream: lines into a bounded channel, so
//! the loop keeps its tick rate and notices signals without waiting on a
//! blocking read.

use std::io::{self, BufRead};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::time::Instant;

use crate::host::Clock;
use crate::input::{LineError, LineReader};

/// One thing the reader thread saw.
pub(crate) enum Msg {
    /// A line, with its number and when it arrived (by the run's clock).
    Line(u64, Result<String, LineError>, Instant),
    /// The end of the stream, or why reading stopped.
    End(Option<io::Error>),
}

/// Lines waiting between the reader thread and the loop: enough to ride
/// out a burst, bounded so a fast producer cannot grow memory.
const QUEUE: usize = 4096;

/// Read a live stream on a thread of its own, each line stamped by
/// `clock` when it arrives.
pub(crate) fn spawn_reader(input: Box<dyn BufRead + Send>, clock: Arc<dyn Clock>) -> Receiver<Msg> {
    let (tx, rx): (SyncSender<Msg>, Receiver<Msg>) = sync_channel(QUEUE);
    std::thread::spawn(move || {
        let mut lines = LineReader::new(input);
        loop {
            match lines.next_line() {
                Ok(Some((n, line))) => {
                    let line = line.map(str::to_string);
                    if tx.send(Msg::Line(n, line, clock.now())).is_err() {
                        return;
                    }
                }
                Ok(None) => {
                    let _ = tx.send(Msg::End(None));
                    return;
                }
                Err(e) => {
                    let _ = tx.send(Msg::End(Some(e)));
                    return;
                }
            }
        }
    });
    rx
}
