//! Evaluating compiled conditions: postfix programs over a bit stack.
//!
//! Evaluation pushes and pops booleans on a `u64` used as a stack (depth is
//! bounded at compile time), so it needs no allocation and no name lookup.
//! An evaluated condition runs all of its ops, without short-circuit, and
//! a condition with hold timers (`... for 2s`) is evaluated on every tick
//! (see `engine::motives`): the timers must see every frame to know how long
//! something has held.

use crate::model::{ChannelId, Cond, Op, Program, ZoneId};
use crate::vocab::CmpOp;

/// What a condition can see while it is evaluated. Values are passed in as
/// plain slices so the engine owns the frame layout.
pub struct Env<'a> {
    /// The frame's slots, by channel.
    pub slots: &'a [Slot],
    /// The person's zone this tick.
    pub zone: ZoneId,
    /// Frame time in seconds.
    pub t: f64,
    /// Bit i: motive i was active at the end of the previous tick.
    pub prev_active: u64,
}

/// The value of one channel in a frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Slot {
    /// Not perceived.
    #[default]
    Absent,
    /// A bool value.
    Bool(bool),
    /// A number.
    Number(f64),
    /// A symbol, by index into the channel's values.
    Symbol(u8),
    /// An id, as a stable 64-bit hash of its text ([`Slot::id`]).
    Id(u64),
}

impl Slot {
    /// The slot of an id's text: FNV-1a, 64 bit, stable across runs and
    /// versions (unlike std's hasher), so ids hash alike everywhere.
    pub fn id(text: &str) -> Slot {
        Slot::Id(fnv1a(text.as_bytes()))
    }
}

/// FNV-1a, 64 bit.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(FNV_OFFSET, |h, &b| (h ^ u64::from(b)).wrapping_mul(FNV_PRIME))
}

/// FNV-1a's offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a's prime.
pub const FNV_PRIME: u64 = 0x0100_0000_01b3;

/// The motive whose condition is being evaluated: its S and thresholds.
#[derive(Debug, Clone, Copy)]
pub struct Own {
    /// Current S (NaN when idle).
    pub s: f64,
    /// S_max.
    pub max: f64,
    /// S_min.
    pub min: f64,
}

/// Evaluate a condition. `holds` is the agent's hold-timer state: the time
/// each hold started to be true, `+inf` while false.
pub fn eval(program: &Program, cond: Cond, env: &Env<'_>, own: Own, holds: &mut [f64]) -> bool {
    let ops = program.ops(cond);
    // Most conditions are one test (`human_present`, `looking == forward`).
    if let [leaf] = ops {
        return leaf_value(*leaf, env, &own);
    }
    let mut stack: u64 = 0;
    for op in ops {
        match *op {
            Op::Not => stack ^= 1,
            // Bit 0 is the top. `and`: drop the top (>> 1) and clear the
            // new top unless the old top was set (`stack | !1` keeps every
            // bit above 0 and bit 0 = old top).
            Op::And => stack = (stack >> 1) & (stack | !1),
            // `or`: drop the top and set the new top if the old top was set.
            Op::Or => stack = (stack >> 1) | (stack & 1),
            Op::Hold(id, secs) => {
                let top = stack & 1 == 1;
                let held = hold(holds.get_mut(id.index()), top, env.t, secs);
                stack = (stack & !1) | u64::from(held);
            }
            leaf => stack = (stack << 1) | u64::from(leaf_value(leaf, env, &own)),
        }
    }
    stack & 1 == 1
}

fn hold(slot: Option<&mut f64>, now_true: bool, t: f64, secs: f64) -> bool {
    let Some(since) = slot else { return false };
    if !now_true {
        *since = f64::INFINITY;
        return false;
    }
    if *since == f64::INFINITY {
        *since = t;
    }
    t - *since >= secs - 1e-9
}

#[inline(always)]
fn leaf_value(op: Op, env: &Env<'_>, own: &Own) -> bool {
    let slot = |c: ChannelId| env.slots.get(c.index()).copied().unwrap_or_default();
    match op {
        Op::Const(b) => b,
        Op::Bool(c) => matches!(slot(c), Slot::Bool(true)),
        Op::Present(c) => !matches!(slot(c), Slot::Absent | Slot::Bool(false)),
        Op::InSet(c, mask) => match slot(c) {
            Slot::Symbol(i) => mask.checked_shr(u32::from(i)).is_some_and(|m| m & 1 == 1),
            _ => false,
        },
        Op::Number(c, cmp, v) => match slot(c) {
            Slot::Number(x) => compare(x, cmp, v),
            _ => false,
        },
        Op::Zone(cmp, z) => compare(f64::from(env.zone.0), cmp, f64::from(z.0)),
        Op::Satisfied => own.s >= own.max,
        Op::Abandoned => own.s <= own.min,
        Op::Active(m) => m.0 < 64 && (env.prev_active >> m.0) & 1 == 1,
        Op::Not | Op::And | Op::Or | Op::Hold(..) => false,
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
