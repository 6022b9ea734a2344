//! Colour: `--color auto|always|never` for every command (auto: at a
//! terminal, unless `NO_COLOR` is set), for clap's own help and errors and
//! for ours. Diagnostics are rendered as plain text by the core and styled
//! here, line by line, rustc's way; anstream strips the styles where they
//! do not belong, so the text is the same bytes without them.

use std::io::{self, Write};

use anstyle::{AnsiColor, Style};

/// `--color` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub(super) enum ColorArg {
    /// At a terminal, unless `NO_COLOR` is set.
    #[default]
    Auto,
    /// Always, even into a pipe or a file.
    Always,
    /// Never.
    Never,
}

impl ColorArg {
    /// clap's and anstream's name for it.
    pub(super) fn choice(self) -> anstream::ColorChoice {
        match self {
            ColorArg::Auto => anstream::ColorChoice::Auto,
            ColorArg::Always => anstream::ColorChoice::Always,
            ColorArg::Never => anstream::ColorChoice::Never,
        }
    }
}

/// The `--color` given on the command line, read before clap parses it (so
/// that clap's own errors are coloured, or not, as asked).
pub(super) fn from_args(args: &[std::ffi::OsString]) -> ColorArg {
    let mut choice = ColorArg::Auto;
    let mut next_is_value = false;
    for a in args.iter().filter_map(|a| a.to_str()) {
        let value = if next_is_value {
            next_is_value = false;
            Some(a)
        } else if a == "--color" {
            next_is_value = true;
            None
        } else {
            a.strip_prefix("--color=")
        };
        match value {
            Some("always") => choice = ColorArg::Always,
            Some("never") => choice = ColorArg::Never,
            Some(_) => choice = ColorArg::Auto,
            None => {}
        }
        if a == "--" {
            break;
        }
    }
    choice
}

/// Whether styles reach stdout (for diffs written by `test`).
pub(super) fn on_stdout() -> bool {
    anstream::AutoStream::choice(&io::stdout()) != anstream::ColorChoice::Never
}

const ERROR: Style = Style::new().bold().fg_color(Some(anstyle::Color::Ansi(AnsiColor::Red)));
const WARNING: Style = Style::new()
    .bold()
    .fg_color(Some(anstyle::Color::Ansi(AnsiColor::Yellow)));
const NOTE: Style = Style::new()
    .bold()
    .fg_color(Some(anstyle::Color::Ansi(AnsiColor::Cyan)));
const GUTTER: Style = Style::new()
    .bold()
    .fg_color(Some(anstyle::Color::Ansi(AnsiColor::Blue)));
const BOLD: Style = Style::new().bold();

/// Write rendered diagnostics to stderr, styled where stderr takes styles.
pub(super) fn eprint_diagnostics(text: &str) {
    let mut err = anstream::stderr().lock();
    let mut mark = ERROR;
    for line in text.split_inclusive('\n') {
        let _ = write!(err, "{}", styled(line, &mut mark));
    }
}

/// One line of a rendered diagnostic, styled: the heading by severity, the
/// gutter and arrows in blue, the marks in the heading's colour, `help`
/// in cyan. `mark` carries the heading's style to the lines below it.
fn styled(line: &str, mark: &mut Style) -> String {
    let body = line.trim_end_matches('\n');
    let end = &line[body.len()..];
    for (word, style) in [("error", ERROR), ("warning", WARNING)] {
        if let Some(rest) = body.strip_prefix(word) {
            if let Some(close) = rest.find("]: ").filter(|_| rest.starts_with('[')) {
                *mark = style;
                let (code, message) = rest.split_at(close + 1);
                return format!("{style}{word}{code}{style:#}{BOLD}{message}{BOLD:#}{end}");
            }
        }
    }
    // `   --> file:1:2`, `   ::: file`, ` 5 | source`, `   | ^^^ label`, `   = help: …`
    let indent = body.len() - body.trim_start().len();
    let (lead, rest) = body.split_at(indent);
    if let Some(path) = rest.strip_prefix("--> ").or_else(|| rest.strip_prefix("::: ")) {
        let arrow = &rest[..3];
        return format!("{lead}{GUTTER}{arrow}{GUTTER:#} {path}{end}");
    }
    if let Some(help) = rest.strip_prefix("= help:") {
        return format!("{lead}{GUTTER}={GUTTER:#} {NOTE}help{NOTE:#}:{help}{end}");
    }
    // A gutter: an optional line number, then `|`.
    let number_end = rest.find(|c: char| !c.is_ascii_digit()).unwrap_or(rest.len());
    let after = &rest[number_end..];
    let bar = if number_end > 0 { " |" } else { "|" };
    if let Some(source) = after.strip_prefix(bar) {
        let gutter = &body[..indent + number_end + bar.len()];
        let marks = source.trim_start();
        let is_marks = marks.starts_with('^') || marks.starts_with('-');
        if number_end == 0 && is_marks {
            let at = source.len() - marks.len();
            let (pad, marks) = source.split_at(at);
            let n = marks.find(|c: char| c != '^' && c != '-').unwrap_or(marks.len());
            let (underline, label) = marks.split_at(n);
            let style = if underline.starts_with('^') { *mark } else { GUTTER };
            return format!("{GUTTER}{gutter}{GUTTER:#}{pad}{style}{underline}{label}{style:#}{end}");
        }
        return format!("{GUTTER}{gutter}{GUTTER:#}{source}{end}");
    }
    line.to_string()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// Styling only adds escapes: stripped, each line is what it was.
    #[test]
    fn styles_strip_back_to_the_plain_text() {
        let plain = "error[E0100]: unknown channel `lookng`\n  --> motives/interact.motive:5:17\n   |\n 5 |     satisfying  lookng == forward\n   |                 ^^^^^^ not a declared channel\n   |\n   = help: did you mean `looking`?\nwarning[E0300]: x\n   ::: a.toml:1:1\n";
        let mut mark = ERROR;
        let styled: String = plain.split_inclusive('\n').map(|l| styled(l, &mut mark)).collect();
        assert_ne!(styled, plain);
        let mut stripped = Vec::new();
        let mut w = anstream::StripStream::new(&mut stripped);
        write!(w, "{styled}").unwrap();
        assert_eq!(String::from_utf8(stripped).unwrap(), plain);
    }
}
