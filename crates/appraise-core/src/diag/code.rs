//! Stable diagnostic codes.
//!
//! Codes never change meaning once released; retired codes are not reused.
//! `E0xxx` are errors, `W0xxx` warnings. The first digit after the letter
//! groups them: 0 files and syntax, 1 motives, 2 emotion tables, 3
//! behaviours, 4 frames, scenarios and fit files, 9 resource limits.

use super::Severity;

macro_rules! codes {
    ($($(#[$doc:meta])* $name:ident = $code:literal,)*) => {
        /// A stable diagnostic code.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Code {
            $($(#[$doc])* $name,)*
        }

        impl Code {
            /// The code as printed, e.g. `"E0100"`.
            pub fn as_str(self) -> &'static str {
                match self { $(Code::$name => $code,)* }
            }

            /// Every code, for documentation and tests.
            pub const ALL: &'static [Code] = &[$(Code::$name,)*];

            /// The page `check --explain` prints: what the code means, an
            /// example and the fix. Every code has one (the build fails
            /// without it): `src/diag/pages/CODE.md`.
            pub fn explanation(self) -> &'static str {
                match self { $(Code::$name => include_str!(concat!("pages/", $code, ".md")),)* }
            }
        }
    };
}

codes! {
    /// A file or a profile folder could not be read.
    Io = "E0001",
    /// A `.motive` file does not parse.
    Syntax = "E0002",
    /// A TOML file does not parse or does not fit the table's schema.
    Toml = "E0003",
    /// A profile folder has no files.
    MissingFolder = "E0004",
    /// A name does not refer to anything declared.
    UnknownName = "E0100",
    /// A motive has a property the language does not know.
    UnknownProperty = "E0101",
    /// Something is defined twice.
    Duplicate = "E0102",
    /// The hierarchy names a motive that is not defined.
    NotDefined = "E0103",
    /// A motive is defined but not placed in the hierarchy.
    NotPlaced = "E0104",
    /// The profile has no hierarchy (a second one is a duplicate, E0102).
    Hierarchy = "E0105",
    /// A required property is missing.
    MissingProperty = "E0106",
    /// A name that is not valid for what it names.
    InvalidName = "E0107",
    /// Thresholds in the wrong order (min >= max).
    ThresholdOrder = "E0110",
    /// A value outside its allowed range.
    OutOfRange = "E0111",
    /// Two properties that exclude each other.
    Conflict = "E0112",
    /// A comparison between values of different types.
    TypeMismatch = "E0120",
    /// A number with the wrong unit.
    UnitMismatch = "E0121",
    /// An own-state atom (`satisfied`, `abandoned`) outside `release`.
    StateAtom = "E0122",
    /// A number whose unit is unknown, spaced off or missing.
    UnitSyntax = "E0123",
    /// A step with a sign that works against its name.
    StepSign = "W0113",
    /// An intensity outside [0, 1].
    Intensity = "E0200",
    /// An emotion angle outside [0, 360).
    Angle = "E0201",
    /// A malformed zone table.
    Zones = "E0202",
    /// A channel configuration problem (type, values, roles).
    Channel = "E0203",
    /// A symbol of a stimulus channel without an intensity (taken as 0).
    MissingIntensity = "W0204",
    /// A malformed behaviour or candidate.
    Behaviour = "E0300",
    /// An emotion that no behaviour covers.
    NoBehaviour = "W0301",
    /// Emotion words outside Russell's 28 without a declared vocabulary.
    Vocabulary = "W0302",
    /// A percept frame that cannot be used.
    Frame = "E0400",
    /// A scenario that cannot be used.
    Scenario = "E0401",
    /// A fit file that cannot be used.
    Fit = "E0402",
    /// A resource limit was exceeded (size, nesting, count).
    Limit = "E0900",
}

impl Code {
    /// The severity a diagnostic with this code has.
    pub fn severity(self) -> Severity {
        if self.as_str().starts_with('W') {
            Severity::Warning
        } else {
            Severity::Error
        }
    }

    /// Whether the problem stops a file from being read or parsed at all:
    /// such problems are listed first, before what they may cause.
    pub fn is_root_cause(self) -> bool {
        matches!(self, Code::Io | Code::Syntax | Code::Toml | Code::MissingFolder)
    }

    /// The code written as in output (`E0100`), case-insensitively.
    pub fn parse(s: &str) -> Option<Code> {
        Code::ALL.iter().copied().find(|c| c.as_str().eq_ignore_ascii_case(s))
    }
}
