//! Syntax of `.motive` files: the pest grammar and its lowering into [`ast`].
//!
//! pest pairs never leave this module. A file either parses into an
//! [`ast::MotiveFile`] or yields one positioned [`Diagnostic`]; other files
//! are parsed independently, so one broken file hides nothing else.

pub mod ast;
mod display;
pub mod format;
mod limits;
mod lower;
mod recover;

pub use display::show_file;
pub use limits::MAX_NESTING;

use pest::Parser as _;
use pest::error::{ErrorVariant, InputLocation};

use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};
use crate::tables::Broken;

mod grammar {
    //! The parser pest derives from `grammar/motive.pest`.
    #![allow(missing_docs)]

    #[derive(pest_derive::Parser)]
    #[grammar = "../grammar/motive.pest"]
    pub(super) struct MotiveParser;
}

use grammar::{MotiveParser, Rule};

/// Parse one `.motive` file as far as it goes: the tree (absent only if
/// nothing could be recovered), every problem, and what was lost.
///
/// pest stops at the first syntax error, so recovery is done here: the
/// property (or, outside a block, everything up to the next `motive` or
/// `hierarchy`) that holds the error is blanked out, offsets kept, and the
/// file is parsed again, up to [`MAX_RECOVERIES`] times. The motives whose
/// bodies lost a property are named in the returned [`Broken`] so that the
/// checker does not report the property missing.
pub fn parse(file: FileId, text: &str) -> (Option<ast::MotiveFile>, Vec<Diagnostic>, Broken) {
    if let Err(d) = limits::check(file, text) {
        return (None, vec![d], Broken::all());
    }
    let mut work = std::borrow::Cow::Borrowed(text);
    let mut errors: Vec<Diagnostic> = Vec::new();
    let mut broken = Broken::default();
    for _ in 0..MAX_RECOVERIES {
        let d = match parse_strict(file, &work) {
            Ok((tree, problems)) => {
                errors.extend(problems);
                return (Some(tree), errors, broken);
            }
            Err(d) => d,
        };
        let at = d.span.map_or(0, |s| s.start as usize);
        // The same error again: blanking did not reach it; stop here.
        if errors.last().is_some_and(|e| e.span == d.span) {
            return (None, errors, Broken::all());
        }
        errors.push(d);
        // A file that ends inside a block: close it (positions before the
        // end stay where they are) and check what it holds.
        if at >= work.len() {
            let (open, block) = recover::open_at_end(&work);
            if open > 0 && open <= limits::MAX_NESTING {
                broken.push(match block {
                    Some(name) => vec!["motive".to_string(), name],
                    None => vec!["hierarchy".to_string()],
                });
                let mut closed = work.into_owned();
                closed.push_str(&"\n}".repeat(open));
                work = std::borrow::Cow::Owned(closed);
                continue;
            }
        }
        let Some((range, lost)) = recover::region(&work, at) else {
            return (None, errors, Broken::all());
        };
        for path in lost {
            broken.push(path);
        }
        work = std::borrow::Cow::Owned(recover::blank(&work, range));
    }
    (None, errors, Broken::all())
}

/// Most syntax errors recovered from in one file.
pub const MAX_RECOVERIES: usize = 32;

/// Parse one `.motive` file; the first syntax error stops it. Also returns
/// the problems that did not stop it (units written wrongly).
pub fn parse_strict(file: FileId, text: &str) -> Result<(ast::MotiveFile, Vec<Diagnostic>), Diagnostic> {
    // Detailed errors (the real position, the expected tokens) cost time on
    // every parse; the common, clean parse goes without, and a failed one is
    // parsed again with them. The switch is global to pest: detailed parses
    // take turns, and a clean parse that overlaps one is merely slower.
    let mut pairs = match MotiveParser::parse(Rule::file, text) {
        Ok(p) => p,
        Err(_) => {
            static DETAIL: std::sync::Mutex<()> = std::sync::Mutex::new(());
            let _turn = DETAIL.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            pest::set_error_detail(true);
            let detailed = MotiveParser::parse(Rule::file, text);
            pest::set_error_detail(false);
            return Err(match detailed {
                Err(e) => syntax_error(file, text, &e),
                Ok(_) => Diagnostic::new(Code::Syntax, "internal: the file parses only with error details")
                    .at(Span::new(file, 0, 0)),
            });
        }
    };
    let root = pairs
        .next()
        .ok_or_else(|| Diagnostic::new(Code::Syntax, "empty parse"))?;
    lower::file(file, root)
}

/// Turn a pest error into a diagnostic at the furthest position reached, with
/// the expected tokens named the way a person would.
fn syntax_error(file: FileId, text: &str, e: &pest::error::Error<Rule>) -> Diagnostic {
    let pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((a, _)) => a,
    };
    let mut expected: Vec<&str> = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } => positives
            .iter()
            .map(|r| describe(*r))
            .filter(|d| !d.is_empty())
            .collect(),
        ErrorVariant::CustomError { .. } => Vec::new(),
    };
    if let Some(attempts) = e.parse_attempts() {
        for token in attempts.expected_tokens() {
            let lit = literal(&token.to_string());
            if !lit.is_empty() {
                expected.push(lit);
            }
        }
    }
    expected.sort_unstable();
    expected.dedup();
    // `x in [a, b]`: pest stops at `in`; the mistake is the bracket.
    let pos = match text.get(pos..) {
        Some(r) if r.starts_with("in") && r.get(2..).is_some_and(|r| r.trim_start().starts_with('[')) => {
            pos + 2 + r.get(2..).map_or(0, |r| r.len() - r.trim_start().len())
        }
        _ => pos,
    };
    // A letter outside ASCII where the parse stopped furthest (`motive
    // Fröhlich`): pest backs out to the start of the block, so point at the
    // letter itself and say what a name may hold.
    let furthest = e.parse_attempts().map_or(pos, |a| a.max_position.max(pos));
    if let Some(c) = text
        .get(furthest..)
        .and_then(|r| r.chars().next())
        .filter(|c| !c.is_ascii() && c.is_alphanumeric())
    {
        return Diagnostic::new(Code::Syntax, format!("`{c}` cannot be part of a name"))
            .at(Span::new(file, furthest, furthest + c.len_utf8()))
            .label("not an ASCII letter")
            .help("names (motives, channels, symbols) are ASCII letters, digits and `_`, starting with a letter: spell this one in ASCII");
    }
    let rest = text.get(pos..).unwrap_or("");
    let (found_len, help) = match habit(rest) {
        Some((len, help)) => (len, help),
        None => (
            token_len(rest),
            "see the language reference in README.md (\"The motive language\")",
        ),
    };
    let found = match rest.get(..found_len) {
        Some("") | None => "end of file".to_string(),
        Some(t) => format!("`{t}`"),
    };
    let message = match expected.as_slice() {
        [] => format!("unexpected {found}"),
        [one] => format!("expected {one}, found {found}"),
        many => format!("expected one of {}, found {found}", many.join(", ")),
    };
    Diagnostic::new(Code::Syntax, message)
        .at(Span::new(file, pos, pos + found_len))
        .label("unexpected here")
        .help(help)
}

/// Habits from other languages, recognised where the parse stopped: the
/// length of the token and a one-line help.
fn habit(rest: &str) -> Option<(usize, &'static str)> {
    let table: [(&str, &str); 9] = [
        ("&&", "write `and`: conditions use words, `human_present and face`"),
        ("||", "write `or`: conditions use words, `face or skeleton`"),
        ("!=", "`!=` compares a channel with a value: `looking != forward`"),
        ("!", "write `not`: `not human_present`"),
        ("==", "`==` compares a channel with a value: `looking == forward`"),
        ("=", "compare with `==`: `looking == forward`"),
        ("#", "comments start with `//`"),
        (
            "[",
            "sets are written with braces: `hand_gesture in {wave_one_hand, wave_both_hands}`",
        ),
        ("\"", "symbols are written without quotes: `looking == forward`"),
    ];
    if rest.starts_with('\'') {
        return Some((1, "symbols are written without quotes: `looking == forward`"));
    }
    table
        .iter()
        .find(|(token, _)| rest.starts_with(token))
        .map(|(token, help)| (token.len(), *help))
}

/// Length in bytes of the token starting `rest`: a word, or one character.
fn token_len(rest: &str) -> usize {
    let word: usize = rest
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.')
        .map(char::len_utf8)
        .sum();
    if word > 0 {
        word
    } else {
        rest.chars()
            .next()
            .map_or(0, |c| if c == '\n' { 0 } else { c.len_utf8() })
    }
}

/// Leak-free static names for the literal tokens pest reports.
fn literal(token: &str) -> &'static str {
    match token {
        "{" => "`{`",
        "}" => "`}`",
        "(" => "`(`",
        ")" => "`)`",
        "," => "`,`",
        "/" => "`/`",
        _ => "",
    }
}

/// Readable names for grammar rules in "expected ..." messages.
fn describe(rule: Rule) -> &'static str {
    match rule {
        Rule::EOI => "end of file",
        Rule::motive | Rule::kw_motive_word => "`motive`",
        Rule::hierarchy | Rule::kw_hierarchy_word => "`hierarchy`",
        Rule::kw_and_word => "`and`",
        Rule::kw_or_word => "`or`",
        Rule::kw_for_word => "`for`",
        Rule::kw_in_word => "`in`",
        Rule::kw_set_word => "`set`",
        Rule::kw_per_word => "`per`",
        Rule::once_property | Rule::type_property | Rule::kw_once_word | Rule::kw_type_word => "a property",
        Rule::property | Rule::unknown_property => "a property",
        Rule::cond_key | Rule::number_key | Rule::rate_key | Rule::set_key => "a property",
        Rule::condition | Rule::or_expr | Rule::and_expr | Rule::unary | Rule::held => "a condition",
        Rule::comparison | Rule::membership => "a condition",
        Rule::cmp_op => "a comparison operator",
        Rule::kw_not => "`not`",
        Rule::quantity | Rule::number => "a number",
        Rule::rate => "a rate like `0.1/s`",
        Rule::unit => "a unit (`m`, `s`, `ms`)",
        Rule::name | Rule::ident | Rule::motive_ref => "a name",
        Rule::group => "a group",
        _ => "",
    }
}
