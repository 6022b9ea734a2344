//! Compiled conditions: postfix programs over a bit stack, and truth tables.
//!
//! A condition compiles to a slice of [`Op`]s in one shared [`Program`];
//! `engine::cond` evaluates them. At load time a condition without hold
//! timers over at most [`TABLE_ATOMS`] distinct tests is also compiled to a
//! [`Table`]: the program's value for each truth assignment of its tests.
//! The tests themselves (the program's *atoms*: `human_present`,
//! `looking == forward`, ...) are then evaluated once per tick and shared by
//! every motive, and such a condition costs a few shifts and one lookup.

use super::atoms::AtomPlan;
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
    /// The same condition as a truth table, when it has one. For a
    /// condition held as a whole (`X for 3s`), the table of `X`, and
    /// `held_by` is the index of its one `Hold` op, the last.
    pub table: Option<Table>,
    /// See `table`.
    pub held_by: Option<u32>,
}

/// Most distinct tests a [`Table`] covers (64 assignments fill a `u64`).
pub const TABLE_ATOMS: usize = 6;

/// Atoms a program may number: bits 0..=60 of an atom mask. Bit 61 is never
/// set (unused table inputs read it), 62 and 63 are the motive's own
/// `satisfied` and `abandoned`.
pub const MAX_ATOMS: usize = 61;
/// The atom bit that is always 0.
pub const ZERO_BIT: u8 = 61;
/// The atom bit of the evaluating motive's `satisfied`.
pub const SATISFIED_BIT: u8 = 62;
/// The atom bit of the evaluating motive's `abandoned`.
pub const ABANDONED_BIT: u8 = 63;

/// A condition's value for every truth assignment of its atoms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Table {
    /// Bit `i`: the value when atom `j` is bit `j` of `i`.
    pub bits: u64,
    /// Which bit of the atom mask is input `j` ([`ZERO_BIT`] when unused).
    pub inputs: [u8; TABLE_ATOMS],
    /// How many inputs are used.
    pub arity: u8,
}

impl Table {
    /// The table that always holds (no inputs).
    pub const ALWAYS: Table = Table {
        bits: 1,
        inputs: [ZERO_BIT; TABLE_ATOMS],
        arity: 0,
    };

    /// The table of the negation: the same inputs, every value flipped
    /// (the bits past `2^arity` are never read).
    pub fn complement(self) -> Table {
        Table {
            bits: !self.bits,
            ..self
        }
    }

    /// Whether it reads the motive's own `satisfied` or `abandoned` bit.
    pub fn reads_own(&self) -> bool {
        let used = self.inputs.get(..usize::from(self.arity)).unwrap_or(&self.inputs);
        used.iter().any(|&b| b == SATISFIED_BIT || b == ABANDONED_BIT)
    }

    /// The condition's value, given the atom mask of this tick (with the
    /// motive's own bits).
    #[inline(always)]
    pub fn eval(&self, mask: u64) -> bool {
        // Most conditions test one or two atoms: read just those.
        let used = self.inputs.get(..usize::from(self.arity)).unwrap_or(&self.inputs);
        let mut index = 0u32;
        for (j, &bit) in used.iter().enumerate() {
            index |= (((mask >> bit) & 1) as u32) << j;
        }
        (self.bits >> index) & 1 == 1
    }
}

/// All compiled conditions of a model.
#[derive(Debug, Clone, Default)]
pub struct Program {
    /// The ops, condition after condition.
    pub ops: Vec<Op>,
    /// The distinct tests of tabled conditions (no `satisfied`, `abandoned`
    /// or `Const`): atom `i` is bit `i` of the atom mask.
    pub atoms: Vec<Op>,
    /// The same atoms as lookups, kept up to date by [`Program::push`].
    pub plan: AtomPlan,
}

impl Program {
    /// Append a condition's ops and return its handle.
    pub fn push(&mut self, ops: &[Op]) -> Cond {
        let start = self.ops.len() as u32;
        let atoms_before = self.atoms.len();
        self.ops.extend_from_slice(ops);
        let holds = ops.iter().filter(|op| matches!(op, Op::Hold(..))).count();
        let (table, held_by) = match ops.split_last() {
            _ if holds == 0 => (self.table(ops), None),
            Some((Op::Hold(..), inner)) if holds == 1 => match self.table(inner) {
                Some(t) => (Some(t), Some(start + inner.len() as u32)),
                None => (None, None),
            },
            _ => (None, None),
        };
        for (i, &atom) in self.atoms.iter().enumerate().skip(atoms_before) {
            self.plan.add(i, atom);
        }
        Cond {
            start,
            len: ops.len() as u32,
            has_holds: holds > 0,
            table,
            held_by,
        }
    }

    /// The truth table of a hold-free condition, numbering its tests as
    /// atoms; None when it has too many tests (it then runs as a program,
    /// and the atoms stay as they were).
    fn table(&mut self, ops: &[Op]) -> Option<Table> {
        let before = self.atoms.len();
        let table = self.tabulate(ops);
        if table.is_none() {
            self.atoms.truncate(before);
        }
        table
    }

    fn tabulate(&mut self, ops: &[Op]) -> Option<Table> {
        let mut inputs = [ZERO_BIT; TABLE_ATOMS];
        let mut used = 0;
        for &op in ops.iter().filter(|op| is_test(op)) {
            if bit_of(&self.atoms, op).is_none() && self.atoms.len() < MAX_ATOMS {
                self.atoms.push(op);
            }
            let bit = bit_of(&self.atoms, op)?;
            if !inputs.get(..used).is_some_and(|u| u.contains(&bit)) {
                *inputs.get_mut(used)? = bit;
                used += 1;
            }
        }
        let input_of = |op| {
            let bit = bit_of(&self.atoms, op)?;
            inputs.get(..used)?.iter().position(|&i| i == bit)
        };
        let mut bits = 0u64;
        for assignment in 0..1u64 << used {
            let value = postfix(
                ops,
                |op| input_of(op).is_some_and(|j| (assignment >> j) & 1 == 1),
                |_, _, _| false,
            );
            bits |= u64::from(value) << assignment;
        }
        Some(Table {
            bits,
            inputs,
            arity: used as u8,
        })
    }

    /// The ops of a condition.
    pub fn ops(&self, cond: Cond) -> &[Op] {
        let start = cond.start as usize;
        self.ops.get(start..start + cond.len as usize).unwrap_or(&[])
    }
}

/// Whether an op is a test (a leaf whose value a table takes as an input).
fn is_test(op: &Op) -> bool {
    !matches!(op, Op::Const(_) | Op::Not | Op::And | Op::Or | Op::Hold(..))
}

/// The atom-mask bit of a test: the motive's own bits, or the atom's
/// number (None while it is not an atom).
fn bit_of(atoms: &[Op], op: Op) -> Option<u8> {
    match op {
        Op::Satisfied => Some(SATISFIED_BIT),
        Op::Abandoned => Some(ABANDONED_BIT),
        _ => atoms.iter().position(|a| *a == op).map(|i| i as u8),
    }
}

/// Run a postfix program over a bit stack: `leaf` gives each test's value
/// (and a `Const`'s), `hold(id, secs, now_true)` a hold timer's.
///
/// The stack is a `u64` with bit 0 on top; the compiler bounds its depth
/// to [`MAX_STACK`]. Every op runs (no short-circuit), so hold timers see
/// every evaluation.
#[inline]
pub fn postfix(ops: &[Op], mut leaf: impl FnMut(Op) -> bool, mut hold: impl FnMut(HoldId, f64, bool) -> bool) -> bool {
    let mut stack: u64 = 0;
    for op in ops {
        match *op {
            Op::Const(b) => stack = (stack << 1) | u64::from(b),
            Op::Not => stack ^= 1,
            // `and`: drop the top (>> 1) and clear the new top unless the
            // old top was set (`stack | !1` keeps every bit above 0 and bit
            // 0 = old top).
            Op::And => stack = (stack >> 1) & (stack | !1),
            // `or`: drop the top and set the new top if the old top was set.
            Op::Or => stack = (stack >> 1) | (stack & 1),
            Op::Hold(id, secs) => {
                let held = hold(id, secs, stack & 1 == 1);
                stack = (stack & !1) | u64::from(held);
            }
            test => stack = (stack << 1) | u64::from(leaf(test)),
        }
    }
    stack & 1 == 1
}
