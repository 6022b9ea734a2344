//! Every shell example of README.md and of the book (`docs/src/**/*.md`)
//! runs, and prints what the page shows.
//!
//! An example is a fenced `console` block. A line starting `$ ` is a
//! command; lines starting `> ` right after it continue it (the shell's
//! second prompt, for a here-document); the lines below it, up to the next
//! command, are what it prints: stdout and stderr as one stream, as a
//! terminal shows them. Two markers elide what is long or varies:
//!
//! - a line `...` stands for any number of lines (none included);
//! - `[..]` inside a line stands for any text within that line.
//!
//! A command must exit 0, unless it says otherwise in a comment the shell
//! ignores: `# exit 1` (followed by anything, e.g. `# exit 1: the golden
//! file differs`).
//!
//! The blocks of one page run in order, from one scratch folder made for
//! the page: it holds a symbolic link to every top-level entry of the
//! repository that git tracks, so a command sees the paths of the repository root
//! (`examples/`, `profiles/lively/`, the default profile), while what it
//! writes at the top (`my_robot/`, `trace.jsonl`) stays in the scratch
//! folder. `appraise` is the binary under test (first on `PATH`), and
//! `cargo run --release -- ARGS` runs it as `appraise ARGS` (the output of
//! cargo itself is not shown on the pages). `NO_COLOR` is set.
//!
//! A block that cannot run here (it needs a ROS 2 robot, a server left
//! running, a network) is marked on the line before its fence with
//! `<!-- docs-test: skip REASON -->`; the reason is required.
//!
//! `DOCS_BLESS=1 cargo test --test docs` writes what each command printed
//! in place of what its page shows, keeping a block's elisions: the lines
//! before its first `...` and after its last stay as many as they were (and
//! as they were, where they still match; a line shown by its start, ending
//! in `[..]`, keeps as long a start), the middle is one `...`.
// The pages show the default build (`fit` and `plot` among others) on a
// Unix shell (bash, symbolic links).
#![cfg(all(
    unix,
    feature = "fit",
    feature = "plot",
    feature = "serve",
    feature = "watch",
    feature = "lsp"
))]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The marker that keeps a block from running.
const SKIP: &str = "<!-- docs-test: skip";

/// One command of a page and the output it shows.
#[derive(Debug, Clone, PartialEq)]
struct Example {
    /// The command, continuation lines joined with newlines.
    command: String,
    /// The shown output, one entry per line.
    shown: Vec<String>,
    /// The 0-based line range of the shown output in the page.
    lines: std::ops::Range<usize>,
    /// The indentation of the block's fence, removed from its lines.
    indent: String,
}

/// The runnable examples of a page, in order, grouped by block; and the
/// reasons of the blocks that are skipped.
fn examples(page: &str) -> (Vec<Vec<Example>>, Vec<String>) {
    let lines: Vec<&str> = page.lines().collect();
    let (mut blocks, mut skipped) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < lines.len() {
        let indent_len = lines[i].len() - lines[i].trim_start().len();
        if lines[i].trim_start() != "```console" {
            i += 1;
            continue;
        }
        let indent = lines[i][..indent_len].to_string();
        let skip = i > 0 && lines[i - 1].trim_start().starts_with(SKIP);
        let end = (i + 1..lines.len())
            .find(|&j| lines[j].trim_start().starts_with("```"))
            .unwrap_or(lines.len());
        if skip {
            let reason = lines[i - 1].trim_start()[SKIP.len()..].trim_end_matches("-->").trim();
            skipped.push(reason.to_string());
        } else {
            blocks.push(block(&lines, i + 1..end, &indent));
        }
        i = end + 1;
    }
    (blocks, skipped)
}

/// The commands of one block (`body`: the line range inside its fences).
fn block(lines: &[&str], body: std::ops::Range<usize>, indent: &str) -> Vec<Example> {
    let mut out: Vec<Example> = Vec::new();
    let mut j = body.start;
    while j < body.end {
        let line = lines[j].strip_prefix(indent).unwrap_or(lines[j].trim_start());
        if let Some(command) = line.strip_prefix("$ ") {
            let mut command = command.to_string();
            j += 1;
            while j < body.end {
                let next = lines[j].strip_prefix(indent).unwrap_or(lines[j]);
                let Some(more) = next.strip_prefix("> ").or(if next == ">" { Some("") } else { None }) else {
                    break;
                };
                command.push('\n');
                command.push_str(more);
                j += 1;
            }
            let start = j;
            while j < body.end && !lines[j].strip_prefix(indent).unwrap_or(lines[j]).starts_with("$ ") {
                j += 1;
            }
            let shown = lines[start..j]
                .iter()
                .map(|l| l.strip_prefix(indent).unwrap_or(l).to_string())
                .collect();
            out.push(Example {
                command,
                shown,
                lines: start..j,
                indent: indent.to_string(),
            });
        } else {
            panic!(
                "line {}: a console block's first line is a `$ ` command, found `{line}`",
                j + 1
            );
        }
    }
    out
}

/// Does `line` match `pattern`, where `[..]` stands for any text?
fn line_matches(pattern: &str, line: &str) -> bool {
    let pieces: Vec<&str> = pattern.split("[..]").collect();
    if pieces.len() == 1 {
        return pattern == line;
    }
    let (first, last) = (pieces[0], pieces[pieces.len() - 1]);
    if !line.starts_with(first) || !line[first.len()..].ends_with(last) || line.len() < first.len() + last.len() {
        return false;
    }
    let mut rest = &line[first.len()..line.len() - last.len()];
    for piece in &pieces[1..pieces.len() - 1] {
        match rest.find(piece) {
            Some(at) => rest = &rest[at + piece.len()..],
            None => return false,
        }
    }
    true
}

/// Do the lines match the shown ones, where a line `...` stands for any
/// number of lines?
fn matches(shown: &[String], actual: &[String]) -> bool {
    match shown.split_first() {
        None => actual.is_empty(),
        Some((first, rest)) if first == "..." => (0..=actual.len()).any(|k| matches(rest, &actual[k..])),
        Some((first, rest)) => !actual.is_empty() && line_matches(first, &actual[0]) && matches(rest, &actual[1..]),
    }
}

/// What bless writes for a block that no longer matches: the actual lines,
/// with as many kept before the first `...` and after the last as the page
/// showed (each as the page had it where it still matches).
fn blessed(shown: &[String], actual: &[String]) -> Vec<String> {
    if matches(shown, actual) {
        return shown.to_vec();
    }
    let (Some(first), Some(last)) = (
        shown.iter().position(|l| l == "..."),
        shown.iter().rposition(|l| l == "..."),
    ) else {
        return actual.to_vec();
    };
    let (head, tail) = (&shown[..first], &shown[last + 1..]);
    if actual.len() <= head.len() + tail.len() {
        return actual.to_vec();
    }
    let keep = |pattern: &String, line: &String| {
        if line_matches(pattern, line) {
            pattern.clone()
        } else {
            shortened(pattern, line)
        }
    };
    let mut out: Vec<String> = head.iter().zip(actual).map(|(p, l)| keep(p, l)).collect();
    out.push("...".to_string());
    let from = actual.len() - tail.len();
    out.extend(tail.iter().zip(&actual[from..]).map(|(p, l)| keep(p, l)));
    out
}

/// A line that no longer matches a pattern ending in `[..]` (the page
/// showed only its start): as long a start of the new line, cut after a
/// `>` or a space, then `[..]`. Any other line whole.
fn shortened(pattern: &str, line: &str) -> String {
    let Some(prefix) = pattern.strip_suffix("[..]").filter(|p| !p.contains("[..]")) else {
        return line.to_string();
    };
    let mut end = prefix.len().min(line.len());
    while !line.is_char_boundary(end) {
        end -= 1;
    }
    let cut = line[..end].rfind(['>', ' ']).map_or(end, |at| at + 1);
    if cut >= line.len() {
        line.to_string()
    } else {
        format!("{}[..]", &line[..cut])
    }
}

/// The exit status a command says it ends with (`# exit N`), else 0.
fn expected_status(command: &str) -> i32 {
    command
        .split("# exit ")
        .nth(1)
        .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

/// A scratch folder that looks like the repository root: a link to each
/// of its top-level entries that git tracks (so that a `my_robot/` or a
/// `trace.jsonl` someone left at the root is neither seen nor written
/// through); without git, to each entry but `.git` and `target`.
fn scratch() -> tempfile::TempDir {
    let dir = common::tempdir();
    let tracked = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(common::root())
        .output()
        .ok()
        .filter(|out| out.status.success())
        .map(|out| {
            let mut names: Vec<String> = String::from_utf8_lossy(&out.stdout)
                .split('\0')
                .filter_map(|path| path.split('/').next())
                .filter(|name| !name.is_empty())
                .map(str::to_string)
                .collect();
            names.dedup();
            names
        });
    for entry in std::fs::read_dir(common::root()).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().into_owned();
        let wanted = match &tracked {
            Some(names) => names.contains(&name),
            None => name != ".git" && name != "target",
        };
        if wanted {
            std::os::unix::fs::symlink(entry.path(), dir.path().join(&name)).unwrap();
        }
    }
    dir
}

/// Run one command in `dir`: (exit status, its output lines).
fn run(command: &str, dir: &Path) -> (i32, Vec<String>) {
    let command = match command.strip_prefix("cargo run --release -- ") {
        Some(args) => format!("appraise {args}"),
        None => command.to_string(),
    };
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_appraise"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new("timeout")
        .args(["--kill-after=5", "300", "bash", "-c"])
        .arg(format!("{{\n{command}\n}} 2>&1"))
        .current_dir(dir)
        .env("PATH", path)
        .env("NO_COLOR", "1")
        .env_remove("CI")
        .env_remove("APPRAISE_TOKEN")
        .env_remove("RMW_IMPLEMENTATION")
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).replace(&dir.display().to_string(), ".");
    let lines = text.lines().map(|l| l.trim_end().to_string()).collect();
    (out.status.code().unwrap_or(-1), lines)
}

/// The pages: README.md and every Markdown file of the book's `src/`.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let mut out = vec![common::root().join("README.md")];
    walk(&common::root().join("docs/src"), &mut out);
    out.sort();
    out
}

/// Run every example of one page; the problems found, and the page as
/// bless would write it.
fn check_page(text: &str, name: &str) -> (Vec<String>, String, usize) {
    let (blocks, skipped) = examples(text);
    let mut problems: Vec<String> = skipped
        .iter()
        .filter(|r| r.is_empty())
        .map(|_| format!("{name}: a block is skipped without a reason"))
        .collect();
    let dir = scratch();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut count = 0;
    // Bottom up, so that a rewritten output moves no range still to come.
    let mut rewrites = Vec::new();
    for example in blocks.iter().flatten() {
        count += 1;
        let (status, actual) = run(&example.command, dir.path());
        let want = expected_status(&example.command);
        if status != want {
            problems.push(format!(
                "{name}:{}: `{}` exited {status}, not {want}\n{}",
                example.lines.start,
                example.command,
                actual.join("\n")
            ));
        }
        if !matches(&example.shown, &actual) {
            problems.push(format!(
                "{name}:{}: `{}` printed\n{}\n--- where the page shows\n{}",
                example.lines.start,
                example.command,
                actual.join("\n"),
                example.shown.join("\n")
            ));
            rewrites.push((example.clone(), blessed(&example.shown, &actual)));
        }
    }
    for (example, new) in rewrites.into_iter().rev() {
        let new = new.into_iter().map(|l| {
            if l.is_empty() {
                l
            } else {
                format!("{}{l}", example.indent)
            }
        });
        lines.splice(example.lines, new);
    }
    let mut page = lines.join("\n");
    page.push('\n');
    (problems, page, count)
}

#[test]
fn every_example_of_the_readme_and_the_book_prints_what_it_shows() {
    let bless = std::env::var_os("DOCS_BLESS").is_some();
    let (mut problems, mut count) = (Vec::new(), 0);
    for path in pages() {
        let name = path.strip_prefix(common::root()).unwrap().display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        let (found, page, n) = check_page(&text, &name);
        count += n;
        if bless && page != text {
            std::fs::write(&path, page).unwrap();
            eprintln!("blessed: {name}");
        } else {
            problems.extend(found);
        }
    }
    assert!(
        count >= 30,
        "only {count} examples were found: is the extraction broken?"
    );
    assert!(
        problems.is_empty(),
        "{} problems (DOCS_BLESS=1 cargo test --test docs writes the printed output in place):\n\n{}",
        problems.len(),
        problems.join("\n\n")
    );
}

/// Every relative link of a page (`](path)`, `](path#anchor)`) names a file
/// or folder that exists beside the page: mdBook does not check them.
#[test]
fn every_link_of_the_readme_and_the_book_leads_to_a_file() {
    let mut broken = Vec::new();
    for path in pages() {
        let text = std::fs::read_to_string(&path).unwrap();
        for (n, line) in text.lines().enumerate() {
            for piece in line.split("](").skip(1) {
                let target = piece.split(')').next().unwrap().split('#').next().unwrap();
                if target.is_empty() || target.contains("://") {
                    continue;
                }
                if !path.parent().unwrap().join(target).exists() {
                    let page = path.strip_prefix(common::root()).unwrap().display().to_string();
                    broken.push(format!("{page}:{}: {target}", n + 1));
                }
            }
        }
    }
    assert!(broken.is_empty(), "links to nothing:\n{}", broken.join("\n"));
}

/// The checker itself, on a page made for it: a changed output fails, the
/// elisions match what they stand for, a wrong status fails, and bless
/// writes what was printed, keeping the elisions.
#[test]
fn the_checker_fails_on_a_wrong_output_and_blesses_it() {
    let page = "text\n\n```console\n$ echo one; echo two; echo three # a comment\none\n...\nthree\n$ echo 'a long line' && false  # exit 1: false fails\na [..] line\n$ printf 'x\\ny\\n'\nx\nz\n```\n\n<!-- docs-test: skip it needs a robot -->\n```console\n$ robot\n```\n";
    let (problems, blessed_page, count) = check_page(page, "page.md");
    assert_eq!(count, 3);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(
        problems[0].contains("`printf 'x\\ny\\n'` printed\nx\ny\n--- where the page shows\nx\nz"),
        "{}",
        problems[0]
    );
    assert_eq!(blessed_page, page.replace("x\nz\n", "x\ny\n"));
    let (problems, again, _) = check_page(&blessed_page, "page.md");
    assert!(problems.is_empty(), "{problems:?}");
    assert_eq!(again, blessed_page);
    // A status other than the one the comment says is a problem too.
    let (problems, _, _) = check_page("```console\n$ false\n```\n", "page.md");
    assert!(problems[0].contains("exited 1, not 0"), "{problems:?}");
    // A skip needs its reason.
    let (problems, _, _) = check_page("<!-- docs-test: skip -->\n```console\n$ robot\n```\n", "page.md");
    assert!(problems[0].contains("without a reason"), "{problems:?}");
}

#[test]
fn bless_keeps_the_lines_around_an_elision() {
    let lines = |s: &str| s.lines().map(str::to_string).collect::<Vec<_>>();
    assert_eq!(blessed(&lines("a\n...\nz"), &lines("b\nc\nd\ny")), lines("b\n...\ny"));
    assert_eq!(
        blessed(&lines("a[..]\n...\nz"), &lines("ab\nc\nd\ny")),
        lines("a[..]\n...\ny")
    );
    assert_eq!(blessed(&lines("a\n...\nz"), &lines("b")), lines("b"));
    // A line whose start was shown keeps as long a start, cut after a tag.
    assert_eq!(
        blessed(&lines("<a><b>one</b>[..]\n...\nz"), &lines("<a><b>two</b><c/>\nc\ny")),
        lines("<a><b>two</b>[..]\n...\ny")
    );
    assert!(matches(&lines("...\n"), &[]));
    assert!(line_matches("a[..]b[..]c", "aXbYc"));
    assert!(!line_matches("a[..]b[..]c", "aXcYb"));
    assert!(!line_matches("ab[..]ba", "aba"));
}
