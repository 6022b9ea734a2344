//! A frame's keys, by what they mean (the time, a channel, a key passed
//! over), looked up by length: shared by the serde decoder (`frames.rs`)
//! and the plain-frame path (`plain.rs`).

use super::scan;
use crate::model::ChannelId;

/// What a key of a frame is.
#[derive(Clone, Copy)]
pub(super) enum Field {
    Time,
    Channel(ChannelId),
    Skipped,
}

/// The keys of a frame by length: a few names share a length, so a key is
/// found with one length test and a comparison or two, cheaper than hashing
/// it (keys are looked up once per field of every frame).
#[derive(Default)]
pub(super) struct Keys {
    /// Every key: its bytes, its meaning, and whether it may be expected
    /// by the scanner (no quote, backslash or control character).
    entries: Vec<(Box<[u8]>, Field, bool)>,
    /// Entries by key length.
    by_len: Vec<Vec<u32>>,
}

impl Keys {
    /// Add a key unless it is already there (the first meaning wins).
    pub(super) fn insert(&mut self, key: &str, field: Field) {
        if self.find(key).is_some() {
            return;
        }
        if self.by_len.len() <= key.len() {
            self.by_len.resize_with(key.len() + 1, Vec::new);
        }
        if let Some(same_length) = self.by_len.get_mut(key.len()) {
            same_length.push(self.entries.len() as u32);
            let plain = !key.bytes().any(|b| b == b'"' || b == b'\\' || b < 0x20);
            self.entries.push((key.as_bytes().into(), field, plain));
        }
    }

    /// The entry of a key.
    pub(super) fn find(&self, key: &str) -> Option<u32> {
        let same_length = self.by_len.get(key.len())?;
        same_length.iter().copied().find(|&i| {
            self.entries
                .get(i as usize)
                .is_some_and(|(k, _, _)| scan::same(k, key.as_bytes()))
        })
    }

    pub(super) fn field(&self, entry: u32) -> Option<Field> {
        self.entries.get(entry as usize).map(|(_, f, _)| *f)
    }

    pub(super) fn get(&self, key: &str) -> Option<Field> {
        self.field(self.find(key)?)
    }

    /// The bytes of an entry the scanner may expect.
    pub(super) fn expectable(&self, entry: u32) -> Option<&[u8]> {
        match self.entries.get(entry as usize)? {
            (k, _, true) => Some(k),
            _ => None,
        }
    }
}
