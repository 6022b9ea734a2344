//! Compiled conditions: postfix programs over a bit stack.
//!
//! A condition compiles to a slice of [`Op`]s in one shared [`Program`];
//! `engine::cond` evaluates them.

use super::{ChannelId, HoldId, MotiveId, ZoneId};
use crate::vocab::CmpOp;

/// Deepest bit stack a condition may need.
pub const MAX_STACK: usize = 64;

/// One postfix instruction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    /// Push a constant.
    Const(bool),
    /// Push a bool channel (absent = false).
    Bool(ChannelId),
    /// Push whether a channel is perceived (not absent).
    Present(ChannelId),
    /// Push whether a symbol channel's value is in the set (bit i = symbol i).
    InSet(ChannelId, u64),
    /// Push `channel OP value` for a number channel (absent = false).
    Number(ChannelId, CmpOp, f64),
    /// Push `zone OP z`, zones ordered nearest first.
    Zone(CmpOp, ZoneId),
    /// Push whether the motive's own S >= max.
    Satisfied,
    /// Push whether the motive's own S <= min.
    Abandoned,
    /// Push whether a motive was active at the end of the previous tick.
    Active(MotiveId),
    /// Negate the top.
    Not,
    /// Pop two, push their conjunction.
    And,
    /// Pop two, push their disjunction.
    Or,
    /// Pop one; push whether it has been true without a break for at least
    /// this many seconds (by frame time), using one timer slot.
    Hold(HoldId, f64),
}

/// A compiled condition: a range of the shared program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Cond {
    /// First op.
    pub start: u32,
    /// Number of ops.
    pub len: u32,
    /// Whether it uses hold timers: such a condition must run every tick;
    /// any other may be skipped when its value is not needed.
    pub has_holds: bool,
}

/// All compiled conditions of a model.
#[derive(Debug, Clone, Default)]
pub struct Program {
    /// The ops, condition after condition.
    pub ops: Vec<Op>,
}

impl Program {
    /// Append a condition's ops and return its handle.
    pub fn push(&mut self, ops: &[Op]) -> Cond {
        let start = self.ops.len() as u32;
        self.ops.extend_from_slice(ops);
        Cond {
            start,
            len: ops.len() as u32,
            has_holds: ops.iter().any(|op| matches!(op, Op::Hold(..))),
        }
    }

    /// The ops of a condition.
    pub fn ops(&self, cond: Cond) -> &[Op] {
        let start = cond.start as usize;
        self.ops.get(start..start + cond.len as usize).unwrap_or(&[])
    }
}
