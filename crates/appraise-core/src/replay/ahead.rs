//! Decoding ahead: a recording's lines read and decoded on a second core
//! while the loop ticks and writes (`run` on a file, the Python package's
//! `Agent.run` on a path).
//!
//! Reading and JSON decoding are half the cost of a replay, and they depend
//! on nothing the engine does, so a thread does them in batches: each line
//! becomes a [`Decoded`] (a frame's stamp and slots, a blank, or why it was
//! bad) in line order. The loop then admits, ticks and writes exactly as it
//! would have on the line itself (`Session::feed_decoded`), so the output is
//! the same bytes. Batches go back to the decoder for reuse, so the steady
//! state allocates nothing; the channels are bounded, so a slow writer
//! holds the reader back instead of growing memory.

use std::io::{self, BufRead};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

use crate::engine::{Frame, Slot};
use crate::input::{Decoder, FrameError, LineError, LineReader};

/// Lines per batch: large enough that the channel costs nothing per line,
/// small enough that the first ticks come at once.
const BATCH: usize = 1024;

/// Batches in flight between the two threads.
const IN_FLIGHT: usize = 4;

/// One line, decoded.
pub enum Decoded {
    /// A blank line: no frame.
    Blank,
    /// A frame: its `t` if it gave one, and its slots from this index of
    /// the batch's slots.
    Frame {
        /// The frame's `t`, if it gave one.
        stamp: Option<f64>,
        /// Where its slots start in [`Batch::slots`].
        slots: usize,
    },
    /// The line could not be read as text.
    BadLine(LineError),
    /// The line is not a frame of the profile (boxed: a batch entry stays
    /// small, and bad lines are rare).
    BadFrame(Box<FrameError>),
}

/// Decoded lines, in order, with their line numbers.
#[derive(Default)]
pub struct Batch {
    /// `(line number, what it was)`.
    pub lines: Vec<(u64, Decoded)>,
    /// The frames' slots, one frame after another.
    pub slots: Vec<Slot>,
}

impl Batch {
    /// The slots of a decoded frame.
    pub fn frame(&self, start: usize, channels: usize) -> &[Slot] {
        self.slots.get(start..start + channels).unwrap_or(&[])
    }
}

/// What the decoding thread sends.
pub enum Msg {
    /// The next lines.
    Batch(Batch),
    /// The end of the input, or why reading stopped.
    End(Option<io::Error>),
}

/// The loop's end of a decoding thread.
pub struct Ahead {
    /// Batches in line order, then one `End`.
    pub batches: Receiver<Msg>,
    /// Where used batches go back.
    pub recycle: SyncSender<Batch>,
}

/// Start decoding `lines` with `decoder` on a thread of its own. The thread
/// ends at the end of the input, or when the loop drops its [`Ahead`].
pub fn spawn<R: BufRead + Send + 'static>(mut lines: LineReader<R>, decoder: Decoder, channels: usize) -> Ahead {
    let (tx, batches) = sync_channel(IN_FLIGHT);
    let (recycle, used) = sync_channel::<Batch>(IN_FLIGHT + 1);
    std::thread::spawn(move || {
        let mut frame = Frame {
            t: 0.0,
            slots: vec![Slot::Absent; channels],
        };
        loop {
            let mut batch = used.try_recv().unwrap_or_default();
            batch.lines.clear();
            batch.slots.clear();
            let mut end = None;
            while batch.lines.len() < BATCH {
                match lines.next_line() {
                    Ok(Some((n, line))) => batch
                        .lines
                        .push((n, decode(&decoder, line, &mut frame, &mut batch.slots))),
                    Ok(None) => {
                        end = Some(None);
                        break;
                    }
                    Err(e) => {
                        end = Some(Some(e));
                        break;
                    }
                }
            }
            if !batch.lines.is_empty() && tx.send(Msg::Batch(batch)).is_err() {
                return;
            }
            if let Some(e) = end {
                let _ = tx.send(Msg::End(e));
                return;
            }
        }
    });
    Ahead { batches, recycle }
}

/// One line, as `Session::feed` would take it apart.
fn decode(decoder: &Decoder, line: Result<&str, LineError>, frame: &mut Frame, slots: &mut Vec<Slot>) -> Decoded {
    let text = match line {
        Ok(text) => text,
        Err(e) => return Decoded::BadLine(e),
    };
    if text.trim().is_empty() {
        return Decoded::Blank;
    }
    match decoder.decode(text, frame) {
        Ok(stamp) => {
            let start = slots.len();
            slots.extend_from_slice(&frame.slots);
            Decoded::Frame { stamp, slots: start }
        }
        Err(e) => Decoded::BadFrame(Box::new(e)),
    }
}
