//! One instruction of a compiled condition: what a condition tests (the
//! atoms the tick's mask is made of) and how tests combine. A leaf of the
//! model: the programs (`cond.rs`) and the atom plan (`atoms.rs`) both
//! read it.

use super::{ChannelId, HoldId, MotiveId, ZoneId};
use crate::vocab::CmpOp;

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
