//! Recovery after a syntax error: which stretch of text to blank out so
//! that the rest of the file can be parsed and checked.
//!
//! Inside a block the stretch is the property holding the error, from its
//! key to the next line that starts a property, closes the block or opens
//! another; outside a block it runs to the next `motive` or `hierarchy`.
//! Braces must balance within the stretch, else recovery gives up (the
//! rest of the file would be misread).

use std::ops::Range;

/// The byte range to blank for an error at `at`, and what is lost: the
/// path `["motive", NAME]` for a motive's property, the empty path (the
/// file's names may be incomplete) otherwise.
pub fn region(text: &str, at: usize) -> Option<(Range<usize>, Vec<String>)> {
    let starts: Vec<&str> = crate::vocab::line_starts().collect();
    let lines = line_starts(text);
    let line_of = |pos: usize| lines.partition_point(|&s| s <= pos).saturating_sub(1);
    let error_line = line_of(at.min(text.len()));
    let (depth, block) = depth_at(text, lines.get(error_line).copied().unwrap_or(0));
    let first_word = |i: usize| {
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
    let (from, lost) = if depth == 0 {
        (error_line, Vec::new())
    } else {
        // Back to the line that starts the property (an error at a closing
        // brace belongs to the property before it).
        // An error at the very start of a line that opens a property (or
        // closes the block) is the previous property cut short.
        let line_start = lines.get(error_line).copied().unwrap_or(0);
        let at_first_word = text.get(line_start..at).is_some_and(|s| s.trim().is_empty());
        let opens = {
            let line = first_word(error_line);
            starts_with_word(&line, &starts) || line.starts_with('}')
        };
        let mut from = if at_first_word && opens {
            error_line.saturating_sub(1)
        } else {
            error_line
        };
        while from > 0 {
            let line = first_word(from);
            if starts_with_word(&line, &starts) && !line.starts_with('}') {
                break;
            }
            if line.contains('{') && !starts_with_word(&line, &starts) {
                // The block's own header: the property starts after it.
                from += 1;
                break;
            }
            from -= 1;
        }
        let lost = match block {
            Some(name) => vec!["motive".to_string(), name],
            None => Vec::new(),
        };
        (from, lost)
    };
    let stops: &[&str] = if depth == 0 { &["motive", "hierarchy"] } else { &starts };
    let mut to = from + 1;
    while to < lines.len() {
        let line = first_word(to);
        if starts_with_word(&line, stops) || (depth > 0 && line.starts_with('}')) {
            break;
        }
        to += 1;
    }
    let start = lines.get(from).copied()?;
    let end = lines.get(to).copied().unwrap_or(text.len());
    let stretch = text.get(start..end)?;
    let balance = braces(stretch);
    (balance == 0 && end > start).then_some((start..end, lost))
}

/// `text` with the bytes of `range` made blanks (line breaks kept, so that
/// every later position is where it was).
pub fn blank(text: &str, range: Range<usize>) -> String {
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
        assert_eq!(lost, ["motive", "A"]);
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
        assert!(lost.is_empty());
    }

    #[test]
    fn blanking_keeps_every_offset() {
        assert_eq!(blank("ab\ncdé\n", 1..6), "a \n    \n");
    }
}
