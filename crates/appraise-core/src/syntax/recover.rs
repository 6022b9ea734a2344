//! Recovery after a syntax error: which stretch of text to blank out so
//! that the rest of the file can be parsed and checked.
//!
//! Inside a block the stretch is the property holding the error, from its
//! key to the next line that starts a property, closes the block or opens
//! another; outside a block it runs to the next `motive` or `hierarchy`.
//! Braces must balance within the stretch, else recovery gives up (the
//! rest of the file would be misread).

use std::ops::Range;

/// The byte range to blank for an error at `at`, and what is lost: a path
/// `["motive", NAME]` for each motive whose body or header is in it,
/// `["hierarchy"]` if the hierarchy is.
pub(super) fn region(text: &str, at: usize) -> Option<(Range<usize>, Vec<Vec<String>>)> {
    let keys = crate::vocab::PROPERTY_KEYS;
    let headers = ["motive", "hierarchy"];
    let lines = line_starts(text);
    let line_of = |pos: usize| lines.partition_point(|&s| s <= pos).saturating_sub(1);
    let error_line = line_of(at.min(text.len()));
    let (depth, block) = depth_at(text, lines.get(error_line).copied().unwrap_or(0));
    let line_text = |i: usize| {
        let start = lines.get(i).copied().unwrap_or(text.len());
        let end = lines.get(i + 1).copied().unwrap_or(text.len());
        text.get(start..end).unwrap_or("").trim_start().to_string()
    };
    let starts_with_word = |line: &str, words: &[&str]| {
        words.iter().any(|w| {
            line.strip_prefix(w)
                .is_some_and(|r| !r.starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_'))
        })
    };
    let (from, to) = match (depth, &block) {
        // Outside a block: up to the next block.
        (0, _) => {
            let mut to = error_line + 1;
            while to < lines.len() && !starts_with_word(&line_text(to), &headers) {
                to += 1;
            }
            (error_line, to)
        }
        // Inside the hierarchy: the line alone (a group is one line).
        (_, None) => (error_line, error_line + 1),
        // Inside a motive: the property holding the error.
        (_, Some(_)) => {
            // An error at the very start of a line that opens a property (or
            // closes the block) is the previous property cut short.
            let line_start = lines.get(error_line).copied().unwrap_or(0);
            let at_first_word = text.get(line_start..at).is_some_and(|s| s.trim().is_empty());
            let opens = {
                let line = line_text(error_line);
                starts_with_word(&line, &keys) || line.starts_with('}')
            };
            let last = if at_first_word && opens {
                error_line.saturating_sub(1)
            } else {
                error_line
            };
            let mut from = last;
            // Back to the key line; never onto the block's header.
            loop {
                let line = line_text(from);
                if starts_with_word(&line, &keys) {
                    break;
                }
                if starts_with_word(&line, &headers) || line.contains('{') || from == 0 {
                    from += 1;
                    break;
                }
                from -= 1;
            }
            let mut to = from.max(last) + 1;
            while to < lines.len() {
                let line = line_text(to);
                if starts_with_word(&line, &keys) || starts_with_word(&line, &headers) || line.starts_with('}') {
                    break;
                }
                to += 1;
            }
            (from, to)
        }
    };
    let start = lines.get(from).copied()?;
    let end = lines.get(to).copied().unwrap_or(text.len());
    let stretch = text.get(start..end)?;
    if braces(stretch) != 0 || end <= start {
        return None;
    }
    let mut lost = Vec::new();
    match (depth, block) {
        (0, _) => {
            // Each block header in the stretch, spelt right or not:
            // `motive Name {`, `motiv Name {`, `hierarchy {`.
            for line in stretch.lines() {
                let words: Vec<&str> = line
                    .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .filter(|w| !w.is_empty())
                    .collect();
                match (words.as_slice(), line.contains('{')) {
                    ([_, name, ..], true) if !headers.contains(name) => {
                        lost.push(vec!["motive".to_string(), (*name).to_string()])
                    }
                    ([_], true) => lost.push(vec!["hierarchy".to_string()]),
                    _ => {}
                }
            }
        }
        (_, None) => lost.push(vec!["hierarchy".to_string()]),
        (_, Some(name)) => lost.push(vec!["motive".to_string(), name]),
    }
    Some((start..end, lost))
}

/// The blocks still open at the end of `text`: how many, and the motive
/// whose block it is (for a file cut short, recovered by closing them).
pub(super) fn open_at_end(text: &str) -> (usize, Option<String>) {
    let (depth, block) = depth_at(text, text.len());
    (usize::try_from(depth).unwrap_or(0), block)
}

/// `text` with the bytes of `range` made blanks (line breaks kept, so that
/// every later position is where it was).
pub(super) fn blank(text: &str, range: Range<usize>) -> String {
    text.char_indices()
        .map(|(i, c)| {
            if range.contains(&i) && c != '\n' {
                // A multi-byte character becomes as many blanks as its bytes.
                " ".repeat(c.len_utf8())
            } else {
                c.to_string()
            }
        })
        .collect()
}

fn line_starts(text: &str) -> Vec<usize> {
    std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect()
}

/// Brace depth at `pos` (comments skipped), and the name of the motive
/// whose block is open there, if any.
fn depth_at(text: &str, pos: usize) -> (i64, Option<String>) {
    let mut depth = 0i64;
    let mut block = None;
    let mut last_words: Vec<&str> = Vec::new();
    for line in text.get(..pos).unwrap_or("").split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or("");
        let mut word_start = None;
        for (i, c) in code.char_indices() {
            if c.is_ascii_alphanumeric() || c == '_' {
                word_start.get_or_insert(i);
                continue;
            }
            if let Some(s) = word_start.take() {
                last_words.push(code.get(s..i).unwrap_or(""));
            }
            match c {
                '{' => {
                    if depth == 0 {
                        block = match last_words.as_slice() {
                            [.., "motive", name] => Some((*name).to_string()),
                            _ => None,
                        };
                    }
                    depth += 1;
                }
                '}' => depth -= 1,
                _ => {}
            }
        }
        if let Some(s) = word_start.take() {
            last_words.push(code.get(s..).unwrap_or(""));
        }
        if last_words.len() > 4 {
            last_words.drain(..last_words.len() - 2);
        }
    }
    (depth, if depth > 0 { block } else { None })
}

/// Opening minus closing braces, comments skipped.
fn braces(text: &str) -> i64 {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .map(|l| l.matches('{').count() as i64 - l.matches('}').count() as i64)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_broken_property_is_cut_out_up_to_the_next_key() {
        let text = "motive A {\n    triggering x &&\n      y\n    max 0.5\n}\n";
        let at = text.find("&&").unwrap_or(0);
        let (range, lost) = region(text, at).unwrap_or_default();
        assert_eq!(text.get(range), Some("    triggering x &&\n      y\n"));
        assert_eq!(lost, [["motive", "A"]]);
    }

    #[test]
    fn an_error_at_a_closing_brace_belongs_to_the_property_before() {
        let text = "motive A {\n    triggering x and\n}\n";
        let at = text.rfind('}').unwrap_or(0);
        let (range, _) = region(text, at).unwrap_or_default();
        assert_eq!(text.get(range), Some("    triggering x and\n"));
    }

    #[test]
    fn outside_a_block_recovery_runs_to_the_next_motive() {
        let text = "motiv A {\n  max 1\n}\nmotive B {\n}\n";
        let (range, lost) = region(text, 0).unwrap_or_default();
        assert_eq!(text.get(range), Some("motiv A {\n  max 1\n}\n"));
        assert_eq!(lost, [["motive", "A"]]);
    }

    #[test]
    fn an_error_on_the_first_line_of_a_body_keeps_the_header() {
        let text = "motive A {\n    # note\n    max 1\n}\n";
        let at = text.find('#').unwrap_or(0);
        let (range, _) = region(text, at).unwrap_or_default();
        assert_eq!(text.get(range), Some("    # note\n"));
    }

    #[test]
    fn a_broken_hierarchy_line_is_cut_out_alone() {
        let text = "hierarchy {\n    A\n    G { B, C }\n    D\n}\n";
        let at = text.find(',').unwrap_or(0);
        let (range, lost) = region(text, at).unwrap_or_default();
        assert_eq!(text.get(range), Some("    G { B, C }\n"));
        assert_eq!(lost, [["hierarchy"]]);
    }

    #[test]
    fn blanking_keeps_every_offset() {
        assert_eq!(blank("ab\ncdé\n", 1..6), "a \n    \n");
    }
}
