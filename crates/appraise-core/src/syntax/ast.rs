//! The syntax tree of `.motive` files: plain data with spans, no pest types.

use crate::source::Span;
pub use crate::vocab::{CmpOp, Unit};

/// A name as written, with where.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    /// The text.
    pub name: String,
    /// Where it was written.
    pub span: Span,
}

/// Everything one `.motive` file declares.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct MotiveFile {
    /// Motive blocks, in order.
    pub motives: Vec<MotiveDecl>,
    /// Hierarchy blocks (a valid profile has exactly one across all files).
    pub hierarchies: Vec<HierarchyDecl>,
}

/// `motive Name { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct MotiveDecl {
    /// The motive's name.
    pub name: Ident,
    /// Its properties, in source order.
    pub properties: Vec<Property>,
    /// The whole block.
    pub span: Span,
}

/// One `key value` line.
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    /// The key as written.
    pub key: Ident,
    /// The value, shaped by the key.
    pub value: Value,
    /// The whole line.
    pub span: Span,
}

/// The value of a property.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A condition (`triggering`, `satisfying`, `dissatisfying`, `release`).
    Condition(Expr),
    /// A number (`initial`, `max`, `min`, `pos_step`, `neg_step`).
    Number(f64, Span),
    /// A rate per second (`pos_rate`, `neg_rate`).
    Rate(f64, Span),
    /// `set X` (`on_satisfy`, `on_dissatisfy`).
    Set(f64, Span),
    /// `once per CHANNEL`.
    OncePer(Ident),
    /// `type KIND`.
    Type(Ident),
    /// An unknown key; the rest of the line is kept only as its span.
    Unknown,
}

/// `hierarchy { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct HierarchyDecl {
    /// Entries, highest priority first.
    pub entries: Vec<Entry>,
    /// The keyword, for diagnostics about the block as a whole.
    pub span: Span,
}

/// A hierarchy entry.
#[derive(Clone, Debug, PartialEq)]
pub enum Entry {
    /// A motive, by name.
    Motive(Ident),
    /// A named group of entries.
    Group(Ident, Vec<Entry>),
}

/// A condition expression.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// What it covers.
    pub span: Span,
}

/// The kinds of condition expressions.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// All must hold.
    And(Vec<Expr>),
    /// At least one must hold.
    Or(Vec<Expr>),
    /// Negation.
    Not(Box<Expr>),
    /// The inner expression has held without a break for at least the duration.
    Hold(Box<Expr>, Quantity),
    /// `name OP operand`.
    Compare(Ident, CmpOp, Operand),
    /// `name in {a, b}`.
    In(Ident, Vec<Ident>),
    /// A bare name: a bool channel, a perceived channel, a motive, or an atom.
    Name(Ident),
}

/// The right-hand side of a comparison.
#[derive(Clone, Debug, PartialEq)]
pub enum Operand {
    /// A number, maybe with a unit.
    Quantity(Quantity),
    /// A symbol or zone name.
    Symbol(Ident),
}

/// A number with an optional unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Quantity {
    /// The number as written.
    pub value: f64,
    /// The unit, if any.
    pub unit: Option<Unit>,
    /// Whether a unit was written wrongly (unknown, or apart from the
    /// number); already reported, so checks of the unit keep quiet.
    pub bad_unit: bool,
    /// Where it was written.
    pub span: Span,
}

impl Quantity {
    /// The value in seconds, if it is a duration (`s`, `ms`, or no unit).
    pub fn seconds(&self) -> Option<f64> {
        match self.unit {
            Some(Unit::Second) | None => Some(self.value),
            Some(Unit::Millisecond) => Some(self.value / 1000.0),
            Some(Unit::Metre) => None,
        }
    }
}
