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
use super::HoldId;

/// Deepest bit stack a condition may need.
pub const MAX_STACK: usize = 64;

pub use super::op::Op;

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

/// Most terms a [`Terms`] holds: two cover every condition that is one
/// `and` or one `or` of tests, and a few more, and are tested without a
/// branch.
pub const MAX_TERMS: usize = 2;

/// A [`Table`] as a sum of products over the atom mask: the condition holds
/// when some term's atoms have the term's values (`mask & care == want`),
/// or, for a table whose complement has fewer terms, when none does. Most
/// conditions are one term (`human_present and not skeleton`; `satisfied or
/// not human_present` is the negation of one), so a tick tests a masked
/// word or two instead of gathering each input bit into a table index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Terms {
    /// `(care, want)` pairs; the first `len` are used.
    terms: [(u64, u64); MAX_TERMS],
    /// How many terms are used.
    len: u8,
    /// Whether the value is the terms' negation.
    negated: bool,
}

impl Terms {
    /// The terms that always hold.
    pub const ALWAYS: Terms = Terms {
        terms: [(0, 0); MAX_TERMS],
        len: 1,
        negated: false,
    };

    /// A term that never holds (`mask & 0` is never 1): the filler of a
    /// table that is never true.
    const NEVER: (u64, u64) = (0, 1);

    /// The terms of the negation.
    pub fn complement(self) -> Terms {
        Terms {
            negated: !self.negated,
            ..self
        }
    }

    /// A table's terms, from whichever of it and its complement has fewer;
    /// None when both need more than [`MAX_TERMS`].
    pub fn of(table: Table) -> Option<Terms> {
        let plain = cover(table, false);
        let flipped = cover(table, true);
        let (terms, negated) = match (plain, flipped) {
            (Some(p), Some(f)) if f.len() < p.len() => (f, true),
            (Some(p), _) => (p, false),
            (None, Some(f)) => (f, true),
            (None, None) => return None,
        };
        // Unused places are never read but by `reads_own`; the first term
        // never holds for a table that is never true.
        let filler = terms.first().copied().unwrap_or(Self::NEVER);
        let mut out = Terms {
            terms: [filler; MAX_TERMS],
            len: terms.len() as u8,
            negated,
        };
        for (slot, term) in out.terms.iter_mut().zip(terms) {
            *slot = term;
        }
        Some(out)
    }

    /// Whether it reads the motive's own `satisfied` or `abandoned` bit.
    pub fn reads_own(&self) -> bool {
        let own = 1u64 << SATISFIED_BIT | 1u64 << ABANDONED_BIT;
        self.used().iter().any(|&(care, _)| care & own != 0)
    }

    fn used(&self) -> &[(u64, u64)] {
        self.terms.get(..usize::from(self.len)).unwrap_or(&self.terms)
    }

    /// The condition's value, given the atom mask of this tick (with the
    /// motive's own bits): what [`Table::eval`] gives.
    #[inline(always)]
    pub fn eval(&self, mask: u64) -> bool {
        let [(c0, w0), (c1, w1)] = self.terms;
        let hit = mask & c0 == w0 || (self.len > 1 && mask & c1 == w1);
        hit != self.negated
    }
}

/// A cover of a table's true assignments (of its false ones, `flip`) by
/// at most [`MAX_TERMS`] products of its inputs, as `(care, want)` masks
/// over the atom mask: the prime implicants, taken greedily by how many
/// uncovered assignments each covers. Exact: every product holds only on
/// assignments of the set, and every assignment of the set is covered.
fn cover(table: Table, flip: bool) -> Option<Vec<(u64, u64)>> {
    let arity = u32::from(table.arity);
    let inputs = table.inputs.get(..table.arity as usize)?;
    let value = |a: u64| ((table.bits >> a) & 1 == 1) != flip;
    let all = 1u64 << arity;
    let mut uncovered: Vec<u64> = (0..all).filter(|&a| value(a)).collect();
    // A product over the inputs: `care` bits fixed to `want`'s, the rest free.
    let fits = |care: u64, want: u64| (0..all).filter(|a| a & care == want).all(value);
    let mut implicants = Vec::new();
    for care in 0..all {
        for want in (0..all).filter(|w| w & !care == 0) {
            if fits(care, want) {
                implicants.push((care, want));
            }
        }
    }
    // Prime: no other implicant with a subset of its fixed inputs covers it.
    let prime = |&(care, want): &(u64, u64)| {
        !implicants
            .iter()
            .any(|&(c, w)| c != care && c & care == c && want & c == w)
    };
    let primes: Vec<(u64, u64)> = implicants.iter().copied().filter(prime).collect();
    let mut chosen = Vec::new();
    while !uncovered.is_empty() {
        let best = primes
            .iter()
            .max_by_key(|&&(c, w)| uncovered.iter().filter(|&&a| a & c == w).count())?;
        uncovered.retain(|&a| a & best.0 != best.1);
        chosen.push(*best);
        if chosen.len() > MAX_TERMS {
            return None;
        }
    }
    // From inputs to atom-mask bits.
    let spread = |bits: u64| {
        inputs
            .iter()
            .enumerate()
            .filter(|&(j, _)| bits >> j & 1 == 1)
            .fold(0u64, |m, (_, &bit)| m | 1u64.checked_shl(u32::from(bit)).unwrap_or(0))
    };
    Some(chosen.into_iter().map(|(c, w)| (spread(c), spread(w))).collect())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A table over `arity` inputs at scattered bits of the mask (the
    /// motive's own bits among them), with the given truth bits.
    fn table(bits: u64, arity: u8) -> Table {
        let places = [3, SATISFIED_BIT, 0, 17, ABANDONED_BIT, 40];
        let mut inputs = [ZERO_BIT; TABLE_ATOMS];
        for (slot, &bit) in inputs.iter_mut().zip(&places).take(usize::from(arity)) {
            *slot = bit;
        }
        Table { bits, inputs, arity }
    }

    /// Masks that set every assignment of the inputs, each with the other
    /// bits of the mask zero, one or noise.
    fn masks(t: &Table) -> Vec<u64> {
        let mut out = Vec::new();
        for assignment in 0..1u64 << t.arity {
            let inputs = t.inputs.iter().take(usize::from(t.arity)).enumerate();
            let set = inputs.fold(0u64, |m, (j, &bit)| m | ((assignment >> j) & 1) << bit);
            let used = t
                .inputs
                .iter()
                .take(usize::from(t.arity))
                .fold(0u64, |m, &b| m | 1 << b);
            for noise in [0, !0u64, 0x5a5a_5a5a_a5a5_a5a5, 0x0123_4567_89ab_cdef] {
                out.push(set | (noise & !used & !(1 << ZERO_BIT)));
            }
        }
        out
    }

    /// Terms mean what their table means, for every table of up to four
    /// inputs and a spread of tables of five and six, whenever they fit in
    /// two terms (every table of up to two inputs does).
    #[test]
    fn terms_agree_with_their_tables() {
        let mut tables = Vec::new();
        for arity in 0..=4u8 {
            for bits in 0..1u64 << (1u64 << arity) {
                tables.push(table(bits, arity));
            }
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..300 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            tables.push(table(state, 5 + (state >> 63) as u8));
        }
        let mut fitted = 0;
        for t in &tables {
            let Some(terms) = Terms::of(*t) else {
                assert!(t.arity > 2, "a table of {} inputs fits two terms: {t:?}", t.arity);
                continue;
            };
            fitted += 1;
            for mask in masks(t) {
                assert_eq!(terms.eval(mask), t.eval(mask), "{t:?} at {mask:#x}: {terms:?}");
            }
            let own = t.reads_own();
            assert_eq!(terms.reads_own() && own, terms.reads_own(), "{t:?}: {terms:?}");
            assert_eq!(terms.complement().eval(0), !terms.eval(0));
        }
        // And/or of any inputs is one term, or the negation of one.
        let and4 = table(1 << 15, 4);
        let or4 = table(!1u64 & 0xffff, 4);
        for t in [and4, or4] {
            let terms = Terms::of(t).unwrap();
            assert_eq!(terms.len, 1, "{t:?}: {terms:?}");
        }
        // Every table of up to two inputs fits (2 + 4 + 16 of them), and
        // some of three and four; most random tables of more need more terms.
        assert!(fitted > 2 + 4 + 16 + 256, "{fitted} of {} fit", tables.len());
    }
}
