//! Reading a TOML file so that one bad entry hides nothing else.
//!
//! serde stops at the first problem, and `deny_unknown_fields` makes a
//! misspelt key fail the whole file. So the file is parsed once into a
//! spanned document (with the TOML parser's own recovery, which reports
//! every syntax error), then deserialized; on an error, the smallest entry
//! containing it (a key and its value, or an array element) is reported and
//! removed, and deserialization is tried again. What remains is a value with
//! every good entry, plus the list of what was removed ([`Broken`]), so the
//! resolver can keep quiet about names that a removed entry may have
//! declared.

use serde::de::{DeserializeOwned, IntoDeserializer};
use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};

/// Most entries removed from one file before giving up on it.
const MAX_REMOVALS: usize = 256;

/// What was removed from a file, as key paths (array elements add no key).
/// The empty path means "the whole file".
#[derive(Clone, Debug, Default)]
pub struct Broken {
    paths: Vec<Vec<String>>,
}

impl Broken {
    /// Everything is broken: the file could not be read at all.
    pub fn all() -> Self {
        Broken {
            paths: vec![Vec::new()],
        }
    }

    /// Whether nothing was removed.
    pub fn is_empty(&self) -> bool {
        self.paths.is_empty()
    }

    /// Add what another file lost.
    pub fn extend(&mut self, other: Broken) {
        self.paths.extend(other.paths);
    }

    /// Whether a whole file was lost.
    pub fn whole(&self) -> bool {
        self.paths.iter().any(Vec::is_empty)
    }

    /// Note that the part at `path` was lost.
    pub fn push(&mut self, path: Vec<String>) {
        self.paths.push(path);
    }

    /// Whether anything under the top-level key `section` was removed.
    pub fn section(&self, section: &str) -> bool {
        self.paths.iter().any(|p| p.first().is_none_or(|k| k == section))
    }

    /// Whether the entry `name` of the table `section` (or the whole
    /// table) was removed: a name it declares may be missing.
    pub fn entry(&self, section: &str, name: &str) -> bool {
        self.paths.iter().any(|p| match p.as_slice() {
            [] => true,
            [s] => s == section,
            [s, n, ..] => s == section && n == name,
        })
    }
}

/// Deserialize `text` as far as it goes: the value (absent only if the
/// file could not be parsed or no removal helped), the diagnostics, and
/// what had to be removed.
pub fn read<T: DeserializeOwned>(file: FileId, text: &str) -> (Option<T>, Vec<Diagnostic>, Broken) {
    let mut diags = Vec::new();
    if let Err(d) = crate::files::check_size(text) {
        return (None, vec![d.at(Span::new(file, 0, 0))], Broken::all());
    }
    let (doc, errors) = DeTable::parse_recoverable(text);
    if let Some(first) = errors.first() {
        diags.push(first_syntax_error(file, text, first, errors.len() - 1));
        return (None, diags, Broken::all());
    }
    let span = doc.span();
    let mut root = Spanned::new(span, DeValue::Table(doc.into_inner()));
    let mut broken = Broken::default();
    // Keys removed from each table (`*` for an unknown one): a "missing
    // field" there is that key, misspelt or with a bad value, and was
    // reported already.
    let mut removed_keys: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for _ in 0..MAX_REMOVALS {
        let attempt = T::deserialize(root.clone().into_deserializer());
        let e = match attempt {
            Ok(v) => return (Some(v), diags, broken),
            Err(e) => e,
        };
        let Some(at) = e.span() else {
            push_once(&mut diags, diagnostic(file, &e));
            return (None, diags, Broken::all());
        };
        // A misspelt key with a close match is read as the key it was
        // meant to be (and reported): what it holds is still checked.
        if let Some(meant) = meant_key(&e) {
            if rename_deepest(&mut root, &at, &meant) {
                push_once(&mut diags, diagnostic(file, &e));
                continue;
            }
        }
        let Some(removed) = remove_deepest(&mut root, &at) else {
            push_once(&mut diags, diagnostic(file, &e));
            return (None, diags, Broken::all());
        };
        let missing = e
            .message()
            .strip_prefix("missing field `")
            .and_then(|r| r.split('`').next());
        let follow_on = missing.is_some_and(|field| {
            removed_keys
                .iter()
                .any(|(table, key)| *table == removed.span && (key == field || key == "*"))
        });
        if !follow_on {
            push_once(&mut diags, diagnostic(file, &e));
        }
        if let Some(key) = &removed.key {
            let key = if e.message().starts_with("unknown field") {
                "*"
            } else {
                key.as_str()
            };
            removed_keys.push((removed.parent.clone(), key.to_string()));
        }
        broken.paths.push(removed.path);
    }
    (None, diags, Broken::all())
}

/// Add `d` unless the same diagnostic (message and place) is there: a
/// misspelt key read as the key it meant can fail again at the same spot.
fn push_once(diags: &mut Vec<Diagnostic>, d: Diagnostic) {
    if !diags.contains(&d) {
        diags.push(d);
    }
}

/// The key an "unknown field" error's key was probably meant to be.
fn meant_key(e: &toml::de::Error) -> Option<String> {
    let message = e.message();
    if !message.starts_with("unknown field") {
        return None;
    }
    let (_, _, unknown) = split_expected(message);
    let (name, expected) = unknown?;
    crate::diag::suggest::closest(&name, expected.iter().map(String::as_str)).map(str::to_string)
}

/// Rename the key whose span contains `at` to `to`, unless its table has
/// that key already. Whether it did.
fn rename_deepest(root: &mut Spanned<DeValue<'_>>, at: &std::ops::Range<usize>, to: &str) -> bool {
    let mut best: Option<(usize, Vec<Step>)> = None;
    find(root, at, &mut Vec::new(), &mut best);
    let Some((_, steps)) = best else { return false };
    let Some((Step::Key(key), init)) = steps.split_last() else {
        return false;
    };
    let mut parent = &mut *root;
    for step in init {
        let next = match (parent.get_mut(), step) {
            (DeValue::Table(t), Step::Key(k)) => t.get_mut(k.as_str()),
            (DeValue::Array(a), Step::Index(i)) => a.get_mut(*i),
            _ => None,
        };
        let Some(next) = next else { return false };
        parent = next;
    }
    let DeValue::Table(t) = parent.get_mut() else {
        return false;
    };
    if t.contains_key(to) {
        return false;
    }
    let Some((k, v)) = t.remove_entry(key.as_str()) else {
        return false;
    };
    t.insert(Spanned::new(k.span(), std::borrow::Cow::Owned(to.to_string())), v);
    true
}

/// What [`remove_deepest`] took out.
struct Removed {
    /// Keys from the root to it.
    path: Vec<String>,
    /// Its own span.
    span: std::ops::Range<usize>,
    /// The span of the table or array it was in.
    parent: std::ops::Range<usize>,
    /// Its key, if it was a key and value.
    key: Option<String>,
}

/// Remove the deepest entry whose key or value span contains `at`.
/// Container spans in a TOML document cover only their headers, so every
/// branch is searched, not just those whose span contains `at`.
fn remove_deepest(root: &mut Spanned<DeValue<'_>>, at: &std::ops::Range<usize>) -> Option<Removed> {
    let mut best: Option<(usize, Vec<Step>)> = None;
    let mut path = Vec::new();
    find(root, at, &mut path, &mut best);
    let (_, steps) = best?;
    take(root, &steps)
}

/// One step down a document: a table key or an array index.
#[derive(Clone)]
enum Step {
    Key(String),
    Index(usize),
}

fn contains(outer: &std::ops::Range<usize>, inner: &std::ops::Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end
}

fn find(
    v: &Spanned<DeValue<'_>>,
    at: &std::ops::Range<usize>,
    path: &mut Vec<Step>,
    best: &mut Option<(usize, Vec<Step>)>,
) {
    let consider = |hit: bool, path: &Vec<Step>, best: &mut Option<(usize, Vec<Step>)>| {
        if hit && best.as_ref().is_none_or(|(d, _)| path.len() > *d) {
            *best = Some((path.len(), path.clone()));
        }
    };
    match v.get_ref() {
        DeValue::Table(t) => {
            for (k, child) in t.iter() {
                path.push(Step::Key(k.get_ref().to_string()));
                consider(contains(&k.span(), at) || contains(&child.span(), at), path, best);
                find(child, at, path, best);
                path.pop();
            }
        }
        DeValue::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                path.push(Step::Index(i));
                consider(contains(&child.span(), at), path, best);
                find(child, at, path, best);
                path.pop();
            }
        }
        _ => {}
    }
}

/// Remove the entry at the end of `steps`.
fn take(root: &mut Spanned<DeValue<'_>>, steps: &[Step]) -> Option<Removed> {
    let (last, init) = steps.split_last()?;
    let mut parent = root;
    for step in init {
        parent = match (parent.get_mut(), step) {
            (DeValue::Table(t), Step::Key(k)) => t.get_mut(k.as_str())?,
            (DeValue::Array(a), Step::Index(i)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    let parent_span = parent.span();
    let span = match (parent.get_mut(), last) {
        (DeValue::Table(t), Step::Key(k)) => t.remove(k.as_str())?.span(),
        (DeValue::Array(a), Step::Index(i)) => {
            let mut kept = DeArray::new();
            let mut span = None;
            for (j, item) in a.iter().enumerate() {
                if j == *i {
                    span = Some(item.span());
                } else {
                    kept.push(item.clone());
                }
            }
            *a = kept;
            span?
        }
        _ => return None,
    };
    let path = steps
        .iter()
        .filter_map(|s| match s {
            Step::Key(k) => Some(k.clone()),
            Step::Index(_) => None,
        })
        .collect();
    let key = match last {
        Step::Key(k) => Some(k.clone()),
        Step::Index(_) => None,
    };
    Some(Removed {
        path,
        span,
        parent: parent_span,
        key,
    })
}

/// A TOML or schema error as a diagnostic, with "did you mean" for unknown
/// keys and values (serde lists what it expected).
fn diagnostic(file: FileId, e: &toml::de::Error) -> Diagnostic {
    let message = e.message().trim().replace('\n', " ");
    let span = e.span().map(|r| Span::new(file, r.start, r.end));
    let (message, help, unknown) = split_expected(&message);
    let mut d = Diagnostic::new(Code::Toml, lowercase_first(&message));
    if let Some(s) = span {
        d = d.at(s).label("here");
        if let Some((name, expected)) = &unknown {
            d = d.did_you_mean(s, name, expected.iter().map(String::as_str));
        }
    }
    match help {
        Some(h) => d.or_help(h),
        None => d,
    }
}

/// The first syntax error of a file, alone: after one, the parser's
/// recovery rarely finds its feet again, so the errors after it mostly
/// follow from it (one unescaped quote in a speech string made 197).
/// `more`: how many came after it.
fn first_syntax_error(file: FileId, text: &str, e: &toml::de::Error, more: usize) -> Diagnostic {
    let mut d = diagnostic(file, e);
    let quote = e.span().is_some_and(|at| after_a_closing_quote(text, at.start));
    if quote {
        d = d.help(
            "a string ended here, before its text did: a `\"` inside a string is written `\\\"`, \
             or the whole string in single quotes ('say \"hi\"')",
        );
    }
    if more > 0 {
        let rest = format!(
            "{more} more syntax error{} after this one in the file are not shown: they usually follow from it",
            if more == 1 { "" } else { "s" }
        );
        d.help = Some(match d.help.take() {
            Some(h) => format!("{h}; {rest}"),
            None => rest,
        });
    }
    d
}

/// Whether `at` is a word right after a `"` that ended a string early
/// (`"You are "too" close"`): the mark of a quote left unescaped.
fn after_a_closing_quote(text: &str, at: usize) -> bool {
    let before = text.get(..at).unwrap_or_default();
    let after = text.get(at..).unwrap_or_default();
    before.ends_with('"') && after.chars().next().is_some_and(char::is_alphanumeric)
}

/// A misspelt key or value and what serde expected instead.
type Unknown = (String, Vec<String>);

/// serde's "unknown field `x`, expected one of `a`, `b`" as the message
/// "unknown field `x`", the help "expected one of ...", and the name with
/// its candidates.
fn split_expected(message: &str) -> (String, Option<String>, Option<Unknown>) {
    let Some((head, tail)) = message.split_once(", expected ") else {
        return (message.to_string(), None, None);
    };
    let name = head
        .split('`')
        .nth(1)
        .filter(|_| head.starts_with("unknown field") || head.starts_with("unknown variant"));
    let Some(name) = name else {
        return (message.to_string(), None, None);
    };
    let expected: Vec<String> = tail.split('`').skip(1).step_by(2).map(str::to_string).collect();
    let help = format!("expected {tail}");
    (head.to_string(), Some(help), Some((name.to_string(), expected)))
}

fn lowercase_first(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_lowercase().chain(c).collect(),
        None => String::new(),
    }
}
