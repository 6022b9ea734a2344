//! Evaluating compiled conditions: postfix programs over a bit stack.
//!
//! A condition with a truth table (see `model::cond`) is a lookup in this
//! tick's atom mask, computed once for all motives by [`atoms`]. Any other
//! runs its program: booleans pushed and popped on a `u64` used as a stack
//! (depth is bounded at compile time), so it needs no allocation and no
//! name lookup. A program runs all of its ops, without short-circuit, and
//! a condition with hold timers (`... for 2s`) is evaluated on every tick
//! (see `engine::motives`): the timers must see every frame to know how long
//! something has held.

use crate::model::atoms::compare;
use crate::model::cond::{ABANDONED_BIT, SATISFIED_BIT, postfix};
use crate::model::{ChannelId, Cond, Op, Program, ZoneId};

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

pub use crate::hash::fnv1a;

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

/// Evaluate a condition by running its program. `holds` is the agent's
/// hold-timer state: the time each hold started to be true, `+inf` while
/// false.
pub fn eval(program: &Program, cond: Cond, env: &Env<'_>, own: Own, holds: &mut [f64]) -> bool {
    let ops = program.ops(cond);
    // Most conditions are one test (`human_present`, `looking == forward`).
    if let [leaf] = ops {
        return leaf_value(*leaf, env, &own);
    }
    postfix(
        ops,
        |leaf| leaf_value(leaf, env, &own),
        |id, secs, now_true| hold(holds.get_mut(id.index()), now_true, env.t, secs),
    )
}

/// This tick's atom mask: bit i is the value of the program's atom i (see
/// [`Program::atoms`]). Atoms are pure tests of the frame, the zone and the
/// previous tick's active motives, so one mask serves every motive. It is
/// read through the program's [`AtomPlan`](crate::model::atoms::AtomPlan): each slot once, and a lookup.
#[inline(always)]
pub fn atoms(program: &Program, env: &Env<'_>) -> u64 {
    let plan = &program.plan;
    let mut mask = plan.zones.get(usize::from(env.zone.0)).copied().unwrap_or(0);
    for ch in &plan.channels {
        mask |= match env.slots.get(ch.channel.index()).copied().unwrap_or_default() {
            Slot::Absent | Slot::Bool(false) => 0,
            Slot::Bool(true) => ch.on_true,
            Slot::Symbol(i) => ch.on_symbol.get(usize::from(i)).copied().unwrap_or(ch.present),
            Slot::Number(x) => ch.numbers.iter().fold(ch.present, |mask, &(bit, op, v)| {
                mask | u64::from(compare(x, op, v)).checked_shl(u32::from(bit)).unwrap_or(0)
            }),
            Slot::Id(_) => ch.present,
        };
    }
    for &(bit, m) in &plan.active {
        mask |= u64::from(m.0 < 64 && (env.prev_active >> m.0) & 1 == 1)
            .checked_shl(u32::from(bit))
            .unwrap_or(0);
    }
    mask
}

/// The atom mask with a motive's own bits (`satisfied`, `abandoned`).
#[inline]
pub fn with_own(mask: u64, own: Own) -> u64 {
    mask | u64::from(own.s >= own.max) << SATISFIED_BIT | u64::from(own.s <= own.min) << ABANDONED_BIT
}

/// Evaluate a condition: by its truth table over `mask` (this tick's atoms
/// with the motive's own bits) when it has one, then through its hold timer
/// if it is held as a whole; else by its program.
#[inline(always)]
pub fn eval_masked(program: &Program, cond: &Cond, mask: u64, env: &Env<'_>, own: Own, holds: &mut [f64]) -> bool {
    match (&cond.table, cond.held_by) {
        (Some(table), None) => table.eval(mask),
        (Some(table), Some(at)) => match program.ops.get(at as usize) {
            Some(Op::Hold(id, secs)) => hold(holds.get_mut(id.index()), table.eval(mask), env.t, *secs),
            _ => false,
        },
        (None, _) => eval(program, *cond, env, own, holds),
    }
}

/// A hold timer's step: whether `now_true` has held for `secs` by `t`.
#[inline(always)]
pub fn hold(slot: Option<&mut f64>, now_true: bool, t: f64, secs: f64) -> bool {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::MotiveId;
    use crate::vocab::CmpOp;

    /// Tabled conditions give what their programs give, on every frame of
    /// a small exhaustive set, with the motive's own S on either side of
    /// its thresholds.
    #[test]
    fn tables_agree_with_programs() {
        let (a, b, n) = (ChannelId(0), ChannelId(1), ChannelId(2));
        let programs: &[&[Op]] = &[
            &[Op::Bool(a)],
            &[Op::Bool(a), Op::Bool(b), Op::Not, Op::And],
            &[
                Op::Present(a),
                Op::Number(n, CmpOp::Lt, 0.5),
                Op::Or,
                Op::Bool(b),
                Op::And,
            ],
            &[Op::Satisfied, Op::Abandoned, Op::Or, Op::Bool(a), Op::Not, Op::Or],
            &[Op::Const(true), Op::Bool(b), Op::And, Op::Const(false), Op::Or],
            &[
                Op::Zone(CmpOp::Eq, ZoneId(0)),
                Op::Active(MotiveId(1)),
                Op::Not,
                Op::And,
            ],
            &[Op::InSet(n, 0b101), Op::Bool(a), Op::Bool(a), Op::And, Op::Or],
        ];
        let mut program = Program::default();
        let conds: Vec<Cond> = programs.iter().map(|ops| program.push(ops)).collect();
        assert!(conds.iter().all(|c| c.table.is_some()), "all of these are tabled");
        let values = [
            Slot::Absent,
            Slot::Bool(false),
            Slot::Bool(true),
            Slot::Number(0.2),
            Slot::Number(0.9),
            Slot::Symbol(0),
            Slot::Symbol(1),
            Slot::Symbol(2),
            Slot::Symbol(70),
            Slot::Id(7),
        ];
        let mut checked = 0;
        for &x in &values {
            for &y in &values {
                for &z in &values {
                    for (zone, prev_active) in [(ZoneId(0), 0b10), (ZoneId(1), 0)] {
                        let slots = [x, y, z];
                        let env = Env {
                            slots: &slots,
                            zone,
                            t: 0.0,
                            prev_active,
                        };
                        for s in [f64::NAN, -0.9, 0.0, 0.95] {
                            let own = Own { s, max: 0.9, min: -0.8 };
                            let mask = with_own(atoms(&program, &env), own);
                            for &c in &conds {
                                let by_program = eval(
                                    &program,
                                    Cond {
                                        table: None,
                                        held_by: None,
                                        ..c
                                    },
                                    &env,
                                    own,
                                    &mut [],
                                );
                                assert_eq!(eval_masked(&program, &c, mask, &env, own, &mut []), by_program);
                                checked += 1;
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(checked, values.len().pow(3) * 2 * 4 * programs.len());
    }

    /// A condition held as a whole (`not human_present for 3s`) reads its
    /// table, then its timer, as its program would, through a run of frames
    /// that hold and break.
    #[test]
    fn held_conditions_agree_with_programs() {
        let a = ChannelId(0);
        let mut program = Program::default();
        let held = program.push(&[Op::Bool(a), Op::Not, Op::Hold(crate::model::HoldId(0), 0.25)]);
        assert!(held.table.is_some() && held.held_by.is_some());
        let mut by_table = [f64::INFINITY];
        let mut by_program = [f64::INFINITY];
        let mut held_ticks = 0;
        for k in 0..400u32 {
            let slots = [Slot::Bool(k * 7919 % 23 < 5)];
            let env = Env {
                slots: &slots,
                zone: ZoneId(0),
                t: f64::from(k) * 0.05,
                prev_active: 0,
            };
            let own = Own {
                s: f64::NAN,
                max: 0.9,
                min: -0.8,
            };
            let mask = with_own(atoms(&program, &env), own);
            let fast = eval_masked(&program, &held, mask, &env, own, &mut by_table);
            let slow = eval(
                &program,
                Cond {
                    table: None,
                    held_by: None,
                    ..held
                },
                &env,
                own,
                &mut by_program,
            );
            assert_eq!((fast, by_table), (slow, by_program), "frame {k}");
            held_ticks += u32::from(fast);
        }
        assert!(
            held_ticks > 10 && held_ticks < 390,
            "the timer both held and broke: {held_ticks}"
        );
    }

    /// A condition with more distinct tests than a table holds runs as a
    /// program, and so does one with a timer that is not around the whole.
    #[test]
    fn wide_and_timed_conditions_run_as_programs() {
        let mut program = Program::default();
        let wide: Vec<Op> = (0..7)
            .flat_map(|i| [Op::Bool(ChannelId(i))])
            .chain(std::iter::repeat_n(Op::And, 6))
            .collect();
        assert!(program.push(&wide).table.is_none());
        let hold = |i| Op::Hold(crate::model::HoldId(i), 2.0);
        let two_timers = [
            Op::Bool(ChannelId(0)),
            hold(0),
            Op::Bool(ChannelId(1)),
            hold(1),
            Op::And,
        ];
        assert!(program.push(&two_timers).table.is_none());
        let timer_inside = [Op::Bool(ChannelId(0)), hold(2), Op::Not];
        assert!(program.push(&timer_inside).table.is_none());
    }
}
