//! Helpers shared by the integration tests.
#![allow(dead_code)]
#![allow(clippy::unwrap_used)] // test helpers may panic

pub(crate) mod harness;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use appraise::diag::render;
use appraise::profile::{self, Loaded, ProfileSource};

/// The embedded default profile with the files of an overlay fixture
/// replacing (or adding to) its own. An overlay is a text file made of
/// sections, each starting with a line `=== path` (or `=== delete path`);
/// lines before the first section describe the fixture.
pub(crate) fn overlay(text: &str) -> ProfileSource {
    overlay_on(ProfileSource::embedded(), text)
}

/// The paper's profile with an overlay fixture's files (see [`overlay`]).
pub(crate) fn paper_overlay(text: &str) -> ProfileSource {
    overlay_on(paper(), text)
}

fn overlay_on(base: ProfileSource, text: &str) -> ProfileSource {
    let mut source = base;
    let mut current: Option<(String, String)> = None;
    for line in text.split_inclusive('\n') {
        if let Some(rest) = line.strip_prefix("=== ") {
            if let Some((path, body)) = current.take() {
                source = source.with_file(&path, &body);
            }
            let rest = rest.trim();
            if let Some(path) = rest.strip_prefix("delete ") {
                source.files.retain(|(p, _)| p != path.trim());
            } else {
                current = Some((rest.to_string(), String::new()));
            }
        } else if let Some((_, body)) = current.as_mut() {
            body.push_str(line);
        }
    }
    match current {
        Some((path, body)) => source.with_file(&path, &body),
        None => source,
    }
}

/// Load a source and render every diagnostic as a user would see it.
pub(crate) fn rendered(loaded: &Loaded) -> String {
    let mut out = String::new();
    for d in &loaded.diagnostics {
        out.push_str(&render::human(d, &loaded.sources));
        out.push('\n');
    }
    let (e, w) = loaded.counts();
    out.push_str(&format!(
        "{e} errors, {w} warnings, model: {}\n",
        if loaded.model.is_some() { "built" } else { "none" }
    ));
    out
}

/// Load an overlay and render its diagnostics.
pub(crate) fn check_overlay(text: &str) -> String {
    rendered(&profile::load(overlay(text)))
}

/// The repository root.
pub(crate) fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh temporary directory, removed when dropped (also on failure).
pub(crate) fn tempdir() -> tempfile::TempDir {
    tempfile::Builder::new().prefix("appraise-test-").tempdir().unwrap()
}

/// The paper's profile (`profiles/paper/`): Table I and Algorithms 1 and 2
/// with the published values, for the tests that hold the engine to them.
pub(crate) fn paper() -> ProfileSource {
    ProfileSource::from_dir(&root().join("profiles/paper"))
}

/// A copy of the shipped (default) profile in a fresh temporary directory;
/// the profile is the directory itself.
pub(crate) fn profile_copy() -> tempfile::TempDir {
    copy_of(root())
}

/// A copy of the paper's profile in a fresh temporary directory.
pub(crate) fn paper_copy() -> tempfile::TempDir {
    copy_of(&root().join("profiles/paper"))
}

fn copy_of(from: &Path) -> tempfile::TempDir {
    let dir = tempdir();
    for folder in ["motives", "emotions", "behaviours"] {
        std::fs::create_dir_all(dir.path().join(folder)).unwrap();
        for entry in std::fs::read_dir(from.join(folder)).unwrap() {
            let p = entry.unwrap().path();
            std::fs::copy(&p, dir.path().join(folder).join(p.file_name().unwrap())).unwrap();
        }
    }
    dir
}

/// Replace `from` by `to` in a file (which must contain it).
pub(crate) fn edit(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{} has no `{from}`", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

/// Replace every `from` by `to` in a file (which must contain it).
pub(crate) fn edit_all(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{} has no `{from}`", path.display());
    std::fs::write(path, text.replace(from, to)).unwrap();
}

/// What a run of the binary did.
pub(crate) struct Out {
    /// Exit status (`None` if killed by a signal).
    pub code: Option<i32>,
    /// Standard output, lossily decoded.
    pub stdout: String,
    /// Standard error, lossily decoded.
    pub stderr: String,
}

impl Out {
    /// The whole run as text for a snapshot: exit status, stdout, stderr,
    /// with each `(path, label)` replaced by its label (temporary
    /// directories differ from run to run) and the repository root by
    /// `[ROOT]`.
    pub(crate) fn shown(&self, paths: &[(&Path, &str)]) -> String {
        let mut text = format!(
            "exit: {}\n--- stdout\n{}--- stderr\n{}",
            self.code.map_or("signal".to_string(), |c| c.to_string()),
            self.stdout,
            self.stderr
        );
        let mut all: Vec<(String, &str)> = paths.iter().map(|(p, l)| (p.display().to_string(), *l)).collect();
        all.push((root().display().to_string(), "[ROOT]"));
        // Longest first, so that a path inside another is replaced whole.
        all.sort_by_key(|(p, _)| std::cmp::Reverse(p.len()));
        for (p, label) in all {
            text = text.replace(&p, label);
        }
        text
    }
}

/// Run the binary in `cwd`, feeding `stdin` (written from a thread, so a
/// large input cannot deadlock against a full stdout pipe).
pub(crate) fn appraise_in(cwd: &Path, args: &[&str], stdin: Option<&[u8]>) -> Out {
    let mut child = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(args)
        .current_dir(cwd)
        .stdin(if stdin.is_some() { Stdio::piped() } else { Stdio::null() })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let writer = stdin.map(|input| {
        let mut pipe = child.stdin.take().unwrap();
        let input = input.to_vec();
        std::thread::spawn(move || {
            let _ = pipe.write_all(&input);
        })
    });
    let out = child.wait_with_output().unwrap();
    if let Some(w) = writer {
        w.join().unwrap();
    }
    Out {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

impl Out {
    /// (exit status, or -1 if killed; stdout; stderr).
    pub(crate) fn parts(self) -> (i32, String, String) {
        (self.code.unwrap_or(-1), self.stdout, self.stderr)
    }
}

/// Run the binary in the repository root.
pub(crate) fn appraise(args: &[&str]) -> Out {
    appraise_in(root(), args, None)
}

/// Run the binary in the repository root with `input` on stdin.
pub(crate) fn appraise_stdin(args: &[&str], input: &[u8]) -> Out {
    appraise_in(root(), args, Some(input))
}

/// A path as a `&str` argument.
pub(crate) fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `dir/rel` as an owned path.
pub(crate) fn join(dir: &Path, rel: &str) -> PathBuf {
    dir.join(rel)
}

/// Lines numbered from 1, as `Crowd::feed` takes them.
pub(crate) fn numbered(lines: &[String]) -> Vec<(u64, String)> {
    lines
        .iter()
        .enumerate()
        .map(|(i, l)| (i as u64 + 1, l.clone()))
        .collect()
}

/// A JSON array of strings (`null` or anything else panics: a test helper).
pub(crate) fn strings(value: &serde_json::Value) -> Vec<String> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect()
}
