//! The decoder's plain-frame path: a flat object scanned without serde
//! ([`scan`]) straight into the frame, as serde would decode it, or left to
//! serde (which then decides, errors included).
//!
//! The keys of a frame are looked up by length ([`Keys`]), and the keys of
//! the last plain frame are remembered in order: the lines of a recording
//! repeat them, so the scanner checks each against the one expected there
//! instead of scanning and looking it up.

use super::admit::{Raw, admit};
use super::frames::{Decoder, Scratch};
use super::keys::Field;
use super::scan::{self, Value};
use crate::engine::Frame;

/// An unknown key in `Scratch::order`.
const NO_ENTRY: u32 = u32::MAX;

/// Most members `Scratch::order` remembers.
const MAX_ORDER: usize = 256;

/// A plain frame being scanned into a frame.
struct PlainFrame<'d, 's, 'f> {
    decoder: &'d Decoder,
    scratch: &'s mut Scratch,
    frame: &'f mut Frame,
    t: Option<f64>,
}

impl<'a> scan::Members<'a> for PlainFrame<'_, '_, '_> {
    fn expected(&self, k: usize) -> Option<&[u8]> {
        self.decoder.keys.expectable(*self.scratch.order.get(k)?)
    }

    fn member(&mut self, k: usize, key: scan::Key<'a>, value: Value<'a>) -> bool {
        let keys = &self.decoder.keys;
        let entry = match key {
            scan::Key::Expected => self.scratch.order.get(k).copied(),
            scan::Key::Text(text) => {
                let entry = keys.find(text);
                let order = &mut self.scratch.order;
                // Recordings have a few dozen keys; a line of thousands
                // (one key passed over again and again) is not learnt.
                if order.len() <= k && k < MAX_ORDER {
                    order.resize(k + 1, NO_ENTRY);
                }
                if let Some(at) = order.get_mut(k) {
                    *at = entry.unwrap_or(NO_ENTRY);
                }
                entry
            }
        };
        let Some(field) = entry.and_then(|e| keys.field(e)) else {
            return false;
        };
        self.decoder
            .plain_member(field, value, self.scratch, self.frame, &mut self.t)
    }
}

impl Decoder {
    /// A plain frame ([`scan`]) decoded as serde would; `None` leaves the
    /// line to serde, which decides anything unusual, errors included.
    pub(super) fn decode_plain(&self, line: &str, frame: &mut Frame) -> Option<Option<f64>> {
        frame.clear();
        let mut s = self.scratch.borrow_mut();
        s.generation += 1;
        s.field = None;
        let mut plain = PlainFrame {
            decoder: self,
            scratch: &mut s,
            frame,
            t: None,
        };
        let ok = scan::visit(line, &mut plain);
        let t = plain.t;
        ok.then_some(t)
    }

    /// One member of a plain frame into the frame, as serde would take it;
    /// `false` leaves the line to serde.
    fn plain_member(
        &self,
        field: Field,
        value: Value<'_>,
        s: &mut Scratch,
        frame: &mut Frame,
        t: &mut Option<f64>,
    ) -> bool {
        match field {
            Field::Time => match value {
                Value::Number(x) if t.is_none() && x.is_finite() => {
                    *t = Some(x);
                    true
                }
                _ => false,
            },
            Field::Skipped => true,
            Field::Channel(c) => {
                let generation = s.generation;
                let (Some(seen), Some(ch)) = (s.seen.get_mut(c.index()), self.model.channel(c)) else {
                    return false;
                };
                if *seen == generation {
                    return false;
                }
                *seen = generation;
                let raw = match value {
                    Value::Null => Raw::Null,
                    Value::Bool(b) => Raw::Bool(b),
                    Value::Number(x) => Raw::Number(x),
                    Value::Str(v) => Raw::Str(v),
                };
                // The one check; what it refuses is declined, so serde
                // decodes the line and words the error.
                let Ok(slot) = admit(&ch.kind, raw) else {
                    return false;
                };
                frame.slots.get_mut(c.index()).map(|to| *to = slot).is_some()
            }
        }
    }
}
