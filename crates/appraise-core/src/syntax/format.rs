//! `appraise fmt`: one canonical layout for `.motive` files.
//!
//! - A motive's properties one per line, indented 4, their values aligned
//!   in one column (as in the paper's Table I): the longest key plus two,
//!   at least 12.
//! - A condition's tokens one space apart, none inside parentheses and
//!   braces or before a comma (`hand_gesture in {wave_one_hand, nod}`).
//! - One hierarchy level per line (a group and its members on one line).
//! - Comments stay where they were: on their own line, or after the line
//!   they end (trailing comments of one block aligned); a property whose
//!   value holds a comment is kept as written.
//! - No blank lines inside a block; at most one between blocks.
//!
//! Only a file that parses is formatted; the tree gives the places, and the
//! text between them (whitespace and comments) is all that is rearranged,
//! so the formatted file means exactly what the original meant.

use super::ast::{Entry, MotiveDecl};
use crate::diag::{Code, Diagnostic};
use crate::source::FileId;

/// Least width of the key column.
const KEY_WIDTH: usize = 12;

/// The formatted text, or the syntax error that stops it. A file with
/// CRLF line ends keeps them.
pub fn format(text: &str) -> Result<String, Diagnostic> {
    super::limits::check(FileId(0), text)?;
    if text.contains("\r\n") {
        let lf = text.replace("\r\n", "\n");
        return format(&lf).map(|f| f.replace('\n', "\r\n"));
    }
    let (tree, _) = super::parse_strict(FileId(0), text)?;
    let mut blocks: Vec<(usize, usize, Block<'_>)> = Vec::new();
    for m in &tree.motives {
        blocks.push((m.span.start as usize, m.span.end as usize, Block::Motive(m)));
    }
    for h in &tree.hierarchies {
        let start = h.span.start as usize;
        let open = find_open(text, start);
        let end = matching_close(text, open).map_or(text.len(), |c| c + 1);
        blocks.push((start, end, Block::Hierarchy(&h.entries, open)));
    }
    blocks.sort_by_key(|b| b.0);
    let mut out = Out::default();
    let mut pos = 0;
    for (start, end, block) in blocks {
        out.gap(text.get(pos..start).unwrap_or(""), "", true);
        match block {
            Block::Motive(m) => motive(text, m, &mut out)?,
            Block::Hierarchy(entries, open) => hierarchy(text, entries, (start, open, end), &mut out)?,
        }
        pos = end;
    }
    out.gap(text.get(pos..).unwrap_or(""), "", true);
    let formatted = out.finish();
    same_meaning(text, &tree, &formatted)?;
    Ok(formatted)
}

/// The safety net: the formatted text parses to the same tree (spans
/// aside) and holds the same comments, or the file is left alone.
fn same_meaning(text: &str, tree: &super::ast::MotiveFile, formatted: &str) -> Result<(), Diagnostic> {
    let again = super::parse_strict(FileId(0), formatted).ok();
    let same_tree = again
        .as_ref()
        .is_some_and(|(again, _)| super::display::show_file(again) == super::display::show_file(tree));
    if same_tree && again.is_some_and(|(again, _)| comments(text, tree) == comments(formatted, &again)) {
        return Ok(());
    }
    Err(refusal(
        "the formatter cannot lay this file out without changing it; it is left as it is",
    ))
}

/// The comments of a file, sorted, as the grammar sees them: `//` to the
/// end of the line, except inside an unknown property's value (which the
/// grammar reads as text, braces and all, for the checker to report).
fn comments(text: &str, tree: &super::ast::MotiveFile) -> Vec<String> {
    let verbatim: Vec<(usize, usize)> = tree
        .motives
        .iter()
        .flat_map(|m| &m.properties)
        .filter(|p| matches!(p.value, super::ast::Value::Unknown))
        .map(|p| (p.key.span.end as usize, p.span.end as usize))
        .collect();
    let mut found = Vec::new();
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        let mut from = 0;
        while let Some(i) = line.get(from..).and_then(|l| l.find("//")).map(|i| from + i) {
            let at = line_start + i;
            match verbatim.iter().find(|(a, b)| (*a..*b).contains(&at)) {
                Some(&(_, b)) if b < line_start + line.len() => from = b - line_start,
                Some(_) => break,
                None => {
                    found.push(line.get(i..).unwrap_or("").trim_end().to_string());
                    break;
                }
            }
        }
        line_start += line.len();
    }
    found.sort();
    found
}

fn refusal(message: &str) -> Diagnostic {
    Diagnostic::new(Code::Syntax, message).help("please report the file; `appraise check` still reads it")
}

/// Where a value ends: after its last token before `to`, comments and
/// whitespace after it left out (they belong to the gap that follows).
fn code_end(text: &str, from: usize, to: usize) -> usize {
    let mut end = from;
    let mut line_start = from;
    for line in text.get(from..to).unwrap_or("").split_inclusive('\n') {
        let code = line.find("//").map_or(line, |i| line.get(..i).unwrap_or(line));
        if let Some(i) = code.rfind(|c: char| !c.is_whitespace()) {
            let c_len = code.get(i..).and_then(|r| r.chars().next()).map_or(1, char::len_utf8);
            end = line_start + i + c_len;
        }
        line_start += line.len();
    }
    end
}

enum Block<'a> {
    Motive(&'a MotiveDecl),
    Hierarchy(&'a [Entry], usize),
}

/// Lines being written: code with an optional trailing comment, so that
/// one block's trailing comments can be aligned.
#[derive(Default)]
struct Out {
    done: String,
    block: Vec<(String, Option<String>)>,
    /// A blank line is due before the next top-level line.
    blank: bool,
}

impl Out {
    fn line(&mut self, code: String) {
        self.block.push((code, None));
    }

    fn trailing(&mut self, comment: &str) {
        match self.block.last_mut() {
            Some((_, c @ None)) => *c = Some(comment.to_string()),
            Some((_, Some(c))) => {
                c.push(' ');
                c.push_str(comment);
            }
            None => self.block.push((comment.to_string(), None)),
        }
    }

    /// The whitespace and comments between two places: a comment on the
    /// line the previous place ended becomes its trailing comment, the
    /// others own lines at `indent`; blank lines only at the top level.
    fn gap(&mut self, gap: &str, indent: &str, top: bool) {
        let mut first = true;
        let mut newlines = 0;
        for segment in gap.split('\n') {
            let s = segment.trim();
            if !first {
                newlines += 1;
            }
            if let Some(at) = s.find("//") {
                let comment = s.get(at..).unwrap_or(s).trim_end();
                if first && !self.block.is_empty() {
                    self.trailing(comment);
                } else {
                    if top {
                        self.flush();
                        if newlines >= 2 && !self.done.is_empty() {
                            self.blank = true;
                        }
                    }
                    self.start_line();
                    self.line(format!("{indent}{comment}"));
                }
                newlines = 0;
            }
            first = false;
        }
        if top {
            self.flush();
            if newlines >= 2 && !self.done.is_empty() {
                self.blank = true;
            }
        }
    }

    /// Before a top-level line: the blank line that is due, if any.
    fn start_line(&mut self) {
        if self.blank && self.block.is_empty() {
            self.done.push('\n');
            self.blank = false;
        }
    }

    /// Write out the block, its trailing comments aligned.
    fn flush(&mut self) {
        let column = self
            .block
            .iter()
            .filter(|(_, c)| c.is_some())
            .map(|(code, _)| code.chars().count())
            .max()
            .map_or(0, |w| w + 2);
        for (code, comment) in self.block.drain(..) {
            match comment {
                Some(c) if code.is_empty() => self.done.push_str(&c),
                Some(c) => {
                    let pad = column.saturating_sub(code.chars().count());
                    self.done.push_str(&code);
                    self.done.push_str(&" ".repeat(pad));
                    self.done.push_str(&c);
                }
                None => self.done.push_str(&code),
            }
            self.done.push('\n');
        }
    }

    fn finish(mut self) -> String {
        self.flush();
        self.done
    }
}

fn motive(text: &str, m: &MotiveDecl, out: &mut Out) -> Result<(), Diagnostic> {
    out.start_line();
    let end = m.span.end as usize;
    let open = find_open(text, m.name.span.end as usize);
    if text.get(m.span.start as usize..open).is_some_and(|h| h.contains("//")) {
        return Err(refusal(
            "a comment inside `motive NAME {`: move it above the line, then format",
        ));
    }
    out.line(format!("motive {} {{", m.name.name));
    let width = m
        .properties
        .iter()
        .map(|p| p.key.name.chars().count() + 2)
        .max()
        .unwrap_or(0)
        .max(KEY_WIDTH);
    let close = end.saturating_sub(1);
    let mut pos = open + 1;
    for (i, p) in m.properties.iter().enumerate() {
        let start = p.span.start as usize;
        let next = m.properties.get(i + 1).map_or(close, |n| n.span.start as usize);
        let key_end = p.key.span.end as usize;
        // An unknown property's value is text to the grammar, `//` and
        // all: it ends where the tree says and is kept as written.
        let unknown = matches!(p.value, super::ast::Value::Unknown);
        let stop = if unknown {
            p.span.end as usize
        } else {
            code_end(text, key_end, next)
        };
        out.gap(text.get(pos..start).unwrap_or(""), "    ", false);
        let value = text.get(key_end..stop).unwrap_or("");
        let value = if unknown || value.contains("//") {
            kept(value, width + 4)
        } else {
            spaced(value, false)
        };
        // Padding by hand: `{:<width$}` has a limit (65,535) a key may pass.
        let pad = " ".repeat(width.saturating_sub(p.key.name.chars().count()));
        out.line(format!("    {}{pad}{value}", p.key.name));
        pos = stop;
    }
    out.gap(text.get(pos..close).unwrap_or(""), "    ", false);
    out.line("}".to_string());
    Ok(())
}

fn hierarchy(
    text: &str,
    entries: &[Entry],
    (start, open, end): (usize, usize, usize),
    out: &mut Out,
) -> Result<(), Diagnostic> {
    if text.get(start..open).is_some_and(|h| h.contains("//")) {
        return Err(refusal(
            "a comment inside `hierarchy {`: move it above the line, then format",
        ));
    }
    out.start_line();
    out.line("hierarchy {".to_string());
    let mut pos = open + 1;
    for e in entries {
        let (start, stop) = match e {
            Entry::Motive(id) => (id.span.start as usize, id.span.end as usize),
            Entry::Group(id, _) => {
                let brace = find_open(text, id.span.end as usize);
                let close = matching_close(text, brace).map_or(end.saturating_sub(1), |c| c + 1);
                (id.span.start as usize, close)
            }
        };
        out.gap(text.get(pos..start).unwrap_or(""), "    ", false);
        let entry = text.get(start..stop).unwrap_or("");
        let entry = if entry.contains("//") {
            kept(entry, 4)
        } else {
            spaced(entry, true)
        };
        out.line(format!("    {entry}"));
        pos = stop;
    }
    out.gap(text.get(pos..end.saturating_sub(1)).unwrap_or(""), "    ", false);
    out.line("}".to_string());
    Ok(())
}

/// A stretch holding a comment, as written: its lines trimmed, the later
/// ones indented to `column`.
fn kept(text: &str, column: usize) -> String {
    let pad = " ".repeat(column);
    let lines: Vec<&str> = text.trim().lines().map(str::trim).collect();
    lines.join(&format!("\n{pad}"))
}

/// Tokens one space apart; inside a condition, none after `(` and `{` or
/// before `)`, `}` and `,` (a hierarchy keeps the spaces by its braces).
fn spaced(text: &str, hierarchy: bool) -> String {
    let mut out = String::new();
    let mut last = "";
    for token in tokens(text) {
        let tight =
            !hierarchy && (matches!(last, "(" | "{") || matches!(token, ")" | "}")) || token == "," || last.is_empty();
        if !tight {
            out.push(' ');
        }
        out.push_str(token);
        last = token;
    }
    out
}

/// The tokens of a condition or a hierarchy entry: punctuation, the
/// comparison operators, and words (names, numbers with their units).
fn tokens(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes.get(i).copied().unwrap_or(b' ');
        let next = bytes.get(i + 1).copied();
        let len = match b {
            b' ' | b'\t' | b'\r' | b'\n' => {
                i += 1;
                continue;
            }
            b'(' | b')' | b'{' | b'}' | b',' => 1,
            b'<' | b'>' | b'=' | b'!' if next == Some(b'=') => 2,
            b'<' | b'>' | b'=' | b'!' => 1,
            _ => bytes
                .get(i..)
                .unwrap_or(&[])
                .iter()
                .position(|c| b" \t\r\n(){},<>=!".contains(c))
                .unwrap_or(bytes.len() - i),
        };
        if let Some(t) = text.get(i..i + len) {
            out.push(t);
        }
        i += len.max(1);
    }
    out
}

/// The first `{` at or after `from`, outside comments.
fn find_open(text: &str, from: usize) -> usize {
    let mut i = from;
    while let Some(rest) = text.get(i..) {
        if rest.starts_with("//") {
            i += rest.find('\n').unwrap_or(rest.len());
        } else if rest.starts_with('{') {
            return i;
        } else if let Some(c) = rest.chars().next() {
            i += c.len_utf8();
        } else {
            break;
        }
    }
    text.len()
}

/// The `}` closing the `{` at `open`, outside comments.
fn matching_close(text: &str, open: usize) -> Option<usize> {
    let mut depth = 0usize;
    let mut i = open;
    while let Some(rest) = text.get(i..) {
        let c = rest.chars().next()?;
        if rest.starts_with("//") {
            i += rest.find('\n').unwrap_or(rest.len());
            continue;
        }
        match c {
            '{' => depth += 1,
            '}' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return Some(i);
                }
            }
            _ => {}
        }
        i += c.len_utf8();
    }
    None
}

#[cfg(test)]
mod tests {
    use super::format;

    #[test]
    fn a_motive_and_a_hierarchy() {
        let text = "// head\n\n\nmotive  A   {   // the A\n  type event\n\n triggering   x==1 and ( y  or not z )\n  satisfying h in { a ,b }  // hi\n  dissatisfying q for 2s\n}\nhierarchy{A\n  G {B   C}   // g\n}\n";
        let want = "// head\n\nmotive A {                      // the A\n    type           event\n    triggering     x == 1 and (y or not z)\n    satisfying     h in {a, b}  // hi\n    dissatisfying  q for 2s\n}\nhierarchy {\n    A\n    G { B C }  // g\n}\n";
        let got = format(text).unwrap();
        assert_eq!(got, want, "\n{got}");
        assert_eq!(format(&got).unwrap(), got);
    }

    /// The places a first version got wrong: a condition wholly in
    /// parentheses, comments after an `and`, before the next property and
    /// in a header, CRLF, a file of comments, a motive with no properties.
    #[test]
    fn edges() {
        let ok = |text: &str, want: &str| {
            let got = format(text).unwrap_or_else(|d| panic!("{}: {text:?}", d.message));
            assert_eq!(got, want, "\n{got}");
            assert_eq!(format(&got).ok().as_deref(), Some(want));
        };
        ok(
            "motive A {\n triggering (a or b)\n}\n",
            "motive A {\n    triggering  (a or b)\n}\n",
        );
        ok(
            "motive A {\n triggering a and b // why\n // next\n\n type event\n}\n",
            "motive A {\n    triggering  a and b  // why\n    // next\n    type        event\n}\n",
        );
        ok(
            "motive A {\r\n  type event\r\n}\r\n",
            "motive A {\r\n    type        event\r\n}\r\n",
        );
        ok("// only\n\n\n// comments\n", "// only\n\n// comments\n");
        ok("motive A {}\n", "motive A {\n}\n");
        ok(
            "hierarchy {\n  A\n  G { B // b\n C }\n}\n",
            "hierarchy {\n    A\n    G { B // b\n    C }\n}\n",
        );
        for refused in ["motive A // c\n{\n type event\n}\n", "hierarchy // c\n{\n A\n}\n"] {
            assert!(format(refused).is_err(), "{refused:?}");
        }
    }

    /// No width limit (std's `{:<width$}` stops at 65,535), and `//` in an
    /// unknown property's braces is text, as the grammar reads it.
    #[test]
    fn any_key_length_and_slashes_where_the_grammar_has_no_comment() {
        let key = "k".repeat(70_000);
        let long = format(&format!("motive A {{\n  {key} 1\n}}\n")).unwrap();
        assert_eq!(long, format!("motive A {{\n    {key}  1\n}}\n"));
        assert_eq!(
            format("motive P{n{//}}").unwrap(),
            "motive P {\n    n           {//}\n}\n"
        );
        let once = format("motive P {\n n foo // bar\n max 0.9 // real\n}\n").unwrap();
        assert_eq!(format(&once).unwrap(), once);
    }
}
