//! The words and operators of the motive language that more than one layer
//! needs: the grammar (`grammar/motive.pest`, checked against these lists
//! by `tests/parse.rs`), the lowering, the checker and the engine. A leaf:
//! it imports nothing of the crate, so `model` and `engine` depend on it
//! rather than on the syntax (after jaq's `ops` module).

/// A comparison operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CmpOp {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `==`
    Eq,
    /// `!=`
    Ne,
}

impl CmpOp {
    /// The operator as written.
    pub fn as_str(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
            CmpOp::Eq => "==",
            CmpOp::Ne => "!=",
        }
    }
}

/// Units of measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// Metres.
    Metre,
    /// Seconds.
    Second,
    /// Milliseconds.
    Millisecond,
}

impl Unit {
    /// The unit as written.
    pub fn as_str(self) -> &'static str {
        match self {
            Unit::Metre => "m",
            Unit::Second => "s",
            Unit::Millisecond => "ms",
        }
    }
}

/// Every property a motive may have, in the order the README lists them.
pub const PROPERTY_KEYS: [&str; 15] = [
    "type",
    "triggering",
    "satisfying",
    "dissatisfying",
    "release",
    "initial",
    "max",
    "min",
    "pos_step",
    "neg_step",
    "pos_rate",
    "neg_rate",
    "on_satisfy",
    "on_dissatisfy",
    "once",
];

/// The operator words of conditions.
pub const OPERATOR_WORDS: [&str; 5] = ["and", "or", "not", "for", "in"];

/// Words the grammar reserves in conditions (its `keyword` rule): the
/// operators and the property keys, so that a condition cut short is not
/// completed by the next line's key.
pub fn grammar_keywords() -> impl Iterator<Item = &'static str> {
    OPERATOR_WORDS.into_iter().chain(PROPERTY_KEYS)
}

/// Names with a meaning of their own in conditions: the proxemic zone and
/// the motive's own state (in `release`).
pub const ATOMS: [&str; 3] = ["zone", "satisfied", "abandoned"];

/// The key of a frame's time stamp.
pub const TIME_KEY: &str = "t";

/// Whether a channel may not take this name: it would mean something else
/// in a condition or a frame.
pub fn is_reserved(name: &str) -> bool {
    grammar_keywords().chain(ATOMS).any(|w| w == name) || name == TIME_KEY
}

/// Words that start a line of their own in a `.motive` file: the property
/// keys and the block keywords (syntax recovery resumes at them).
pub fn line_starts() -> impl Iterator<Item = &'static str> {
    PROPERTY_KEYS.into_iter().chain(["motive", "hierarchy"])
}
