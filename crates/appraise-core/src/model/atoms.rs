//! The atom mask as lookups: a program's atoms, specialised by channel.
//!
//! A tick needs the value of every atom (`human_present`,
//! `looking == forward`, `zone == intimate`, ...; see `model::cond`).
//! Testing them one by one dispatches on the kind of each test and reads
//! its channel's slot each time. [`AtomPlan`] turns them around at load
//! time: for every channel some atom reads, the atoms each kind of value
//! makes true (a symbol's mask is one lookup), and for every zone the mask
//! of the zone atoms it makes true. A tick then reads each slot once, with
//! a comparison only for `NUMBER OP VALUE` atoms.

use super::op::Op;
use super::{ChannelId, MotiveId};
use crate::vocab::CmpOp;

/// What the atoms of one channel are, by the value the channel has.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelAtoms {
    /// The channel.
    pub channel: ChannelId,
    /// Atoms true for any value but absent and `false` (`present`).
    pub present: u64,
    /// Atoms true for `true`: `present` and a bool channel's test.
    pub on_true: u64,
    /// Atoms true for symbol `i`, by `i`: `present` and set membership
    /// (a symbol past the end makes only `present` true).
    pub on_symbol: Vec<u64>,
    /// `channel OP value` atoms: (bit, OP, value), true for a number.
    pub numbers: Vec<(u8, CmpOp, f64)>,
}

/// A program's atoms as lookups (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct AtomPlan {
    /// Every channel some atom reads, in the order first read.
    pub channels: Vec<ChannelAtoms>,
    /// For each zone id, the zone atoms it makes true.
    pub zones: [u64; 256],
    /// `active MOTIVE` atoms: (bit, motive).
    pub active: Vec<(u8, MotiveId)>,
}

impl Default for AtomPlan {
    fn default() -> Self {
        AtomPlan {
            channels: Vec::new(),
            zones: [0; 256],
            active: Vec::new(),
        }
    }
}

impl AtomPlan {
    /// Add atom `i` (bit `i` of the mask).
    pub fn add(&mut self, i: usize, atom: Op) {
        let bit = 1u64.checked_shl(i as u32).unwrap_or(0);
        let channel = match atom {
            Op::Bool(c) | Op::Present(c) | Op::InSet(c, _) | Op::Number(c, ..) => Some(c),
            _ => None,
        };
        if let Some(c) = channel.filter(|c| !self.channels.iter().any(|e| e.channel == *c)) {
            self.channels.push(ChannelAtoms {
                channel: c,
                present: 0,
                on_true: 0,
                on_symbol: Vec::new(),
                numbers: Vec::new(),
            });
        }
        let entry = channel.and_then(|c| self.channels.iter_mut().find(|e| e.channel == c));
        match (atom, entry) {
            (Op::Bool(_), Some(e)) => e.on_true |= bit,
            (Op::Present(_), Some(e)) => {
                e.present |= bit;
                e.on_true |= bit;
                e.on_symbol.iter_mut().for_each(|mask| *mask |= bit);
            }
            (Op::InSet(_, set), Some(e)) => {
                let len = (u64::BITS - set.leading_zeros()) as usize;
                if e.on_symbol.len() < len {
                    e.on_symbol.resize(len, e.present);
                }
                for (s, mask) in e.on_symbol.iter_mut().enumerate() {
                    if set >> s & 1 == 1 {
                        *mask |= bit;
                    }
                }
            }
            (Op::Number(_, op, v), Some(e)) => e.numbers.push((i as u8, op, v)),
            (Op::Zone(op, z), _) => {
                for (zone, mask) in self.zones.iter_mut().enumerate() {
                    if compare(zone as f64, op, f64::from(z.0)) {
                        *mask |= bit;
                    }
                }
            }
            (Op::Active(m), _) => self.active.push((i as u8, m)),
            // Not atoms (see `cond::Program::atoms`).
            _ => {}
        }
    }
}

/// `x OP v`.
pub fn compare(x: f64, op: CmpOp, v: f64) -> bool {
    match op {
        CmpOp::Lt => x < v,
        CmpOp::Le => x <= v,
        CmpOp::Gt => x > v,
        CmpOp::Ge => x >= v,
        CmpOp::Eq => x == v,
        CmpOp::Ne => x != v,
    }
}
