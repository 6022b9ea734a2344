//! Positions between the protocol and the text: LSP counts columns in
//! UTF-16 code units unless the client negotiates UTF-8; the loader counts
//! bytes. Every conversion clamps, so no position a client sends can index
//! outside a text.

use lsp_types::{Position, Range};

/// How columns are counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// UTF-16 code units (the protocol's default).
    Utf16,
    /// Bytes.
    Utf8,
}

/// The byte offset of a position (the end of the line if the column is
/// past it, the end of the text if the line is).
pub fn offset(text: &str, pos: Position, enc: Encoding) -> usize {
    let mut start = 0;
    for _ in 0..pos.line {
        match text.get(start..).and_then(|rest| rest.find('\n')) {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    let line = text.get(start..).unwrap_or("");
    let line = line.split('\n').next().unwrap_or("");
    let line = line.strip_suffix('\r').unwrap_or(line);
    let mut units = 0u32;
    for (i, c) in line.char_indices() {
        if units >= pos.character {
            return start + i;
        }
        units += match enc {
            Encoding::Utf16 => c.len_utf16() as u32,
            Encoding::Utf8 => c.len_utf8() as u32,
        };
    }
    start + line.len()
}

/// The position of a byte offset (clamped to the text, moved back to a
/// character boundary).
pub fn position(text: &str, offset: usize, enc: Encoding) -> Position {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = text.get(..offset).unwrap_or("");
    let line = before.matches('\n').count() as u32;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let col = before.get(line_start..).unwrap_or("");
    let character = match enc {
        Encoding::Utf16 => col.chars().map(|c| c.len_utf16() as u32).sum(),
        Encoding::Utf8 => col.len() as u32,
    };
    Position { line, character }
}

/// The range of a byte range.
pub fn range(text: &str, start: usize, end: usize, enc: Encoding) -> Range {
    Range {
        start: position(text, start, enc),
        end: position(text, end.max(start), enc),
    }
}

/// The word (a name: letters, digits, `_`) around a byte offset, and where.
pub fn word_at(text: &str, offset: usize) -> Option<(usize, usize, &str)> {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let offset = offset.min(text.len());
    let before = text.get(..offset)?;
    // A word in a comment (`//` in a motive, `#` in a table) names nothing.
    let line = before.rsplit('\n').next().unwrap_or("");
    if in_comment(line) {
        return None;
    }
    let start = before
        .char_indices()
        .rev()
        .find(|(_, c)| !ident(*c))
        .map_or(0, |(i, c)| i + c.len_utf8());
    let end = text
        .get(offset..)?
        .find(|c: char| !ident(c))
        .map_or(text.len(), |i| offset + i);
    let word = text.get(start..end)?;
    (!word.is_empty() && !word.starts_with(|c: char| c.is_ascii_digit())).then_some((start, end, word))
}

/// Whether the end of this line's start is inside a comment: a `//` or a
/// `#` outside double quotes before it.
fn in_comment(line: &str) -> bool {
    let mut quoted = false;
    let mut prev = '\0';
    for c in line.chars() {
        match c {
            '"' if prev != '\\' => quoted = !quoted,
            '#' if !quoted => return true,
            '/' if !quoted && prev == '/' => return true,
            _ => {}
        }
        prev = c;
    }
    false
}

/// Every place `name` is written as a whole word in `text`, outside
/// comments (`//` and `#` in TOML, by `comment`).
pub fn occurrences(text: &str, name: &str, comment: &str) -> Vec<(usize, usize)> {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = Vec::new();
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        let code = line.find(comment).map_or(line, |i| line.get(..i).unwrap_or(line));
        for (i, _) in code.match_indices(name) {
            let before = code.get(..i).and_then(|s| s.chars().next_back());
            let after = code.get(i + name.len()..).and_then(|s| s.chars().next());
            if !before.is_some_and(ident) && !after.is_some_and(ident) {
                out.push((line_start + i, line_start + i + name.len()));
            }
        }
        line_start += line.len();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_and_utf8_columns() {
        let text = "a\n// é😀x\nlast";
        let x = text.find('x').unwrap_or(0);
        let p16 = position(text, x, Encoding::Utf16);
        let p8 = position(text, x, Encoding::Utf8);
        assert_eq!((p16.line, p16.character), (1, 6));
        assert_eq!((p8.line, p8.character), (1, 9));
        assert_eq!(offset(text, p16, Encoding::Utf16), x);
        assert_eq!(offset(text, p8, Encoding::Utf8), x);
        // Past the end of a line, of the text, inside a surrogate pair.
        assert_eq!(offset(text, Position::new(0, 99), Encoding::Utf16), 1);
        assert_eq!(offset(text, Position::new(99, 0), Encoding::Utf16), text.len());
        let inside = offset(text, Position::new(1, 5), Encoding::Utf16);
        assert!(text.is_char_boundary(inside));
        assert_eq!(position(text, 9999, Encoding::Utf8).line, 2);
    }

    #[test]
    fn words_and_occurrences() {
        let text = "looking == forward // looking\nlooking_at";
        assert_eq!(word_at(text, 3), Some((0, 7, "looking")));
        assert_eq!(word_at(text, 8), None);
        // Not in a comment, of either kind; a `#` in a string is no comment.
        assert_eq!(word_at("x // Interact", 11), None);
        assert_eq!(word_at("a = 1 # Interact", 12), None);
        assert_eq!(word_at("s = \"#\" Interact", 12), Some((8, 16, "Interact")));
        assert_eq!(occurrences(text, "looking", "//"), vec![(0, 7)]);
    }
}
