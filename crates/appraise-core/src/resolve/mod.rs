//! Resolution and checking: from syntax trees and tables to a [`Model`].
//!
//! One pass per part of the profile (tables, hierarchy, motives,
//! behaviours), each resolving names to ids and checking values, all pushing
//! into one [`Diagnostics`] and carrying on after a problem so that a user
//! sees every problem at once. A part whose inputs are broken is skipped,
//! and names that might have been declared in a file that failed to parse are
//! not reported as unknown, so one mistake does not cascade.

mod arousal;
mod behaviours;
mod channels;
mod conditions;
mod emotions;
mod hierarchy;
mod mood;
mod motives;
mod names;
mod numbers;

use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::model::Model;
use crate::source::{FileId, SourceMap, Span};
use crate::syntax::{self, ast};
use crate::tables::{BehavioursFile, Broken, EmotionsFile, Spanned, span_of};

/// Shared state of one resolution: the sources (to point at earlier
/// definitions) and the diagnostics sink.
pub struct Cx<'a> {
    /// All files of the profile.
    pub sources: &'a SourceMap,
    /// Where problems go.
    pub diags: &'a mut Diagnostics,
}

impl Cx<'_> {
    /// Record a problem.
    pub fn report(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }
}

/// The three folders of a profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Folder {
    /// `motives/*.motive`.
    Motives,
    /// `emotions/*.toml`.
    Emotions,
    /// `behaviours/*.toml`.
    Behaviours,
}

impl Folder {
    /// All three, in load order.
    pub const ALL: [Folder; 3] = [Folder::Motives, Folder::Emotions, Folder::Behaviours];

    /// The folder's name.
    pub fn name(self) -> &'static str {
        match self {
            Folder::Motives => "motives",
            Folder::Emotions => "emotions",
            Folder::Behaviours => "behaviours",
        }
    }

    /// The extension of its files.
    pub fn ext(self) -> &'static str {
        match self {
            Folder::Motives => "motive",
            Folder::Emotions | Folder::Behaviours => "toml",
        }
    }

    /// The folder a profile-relative path (`motives/x.motive`) is in.
    pub fn of(path: &str) -> Option<Folder> {
        Folder::ALL
            .into_iter()
            .find(|f| path.strip_prefix(f.name()).is_some_and(|r| r.starts_with('/')))
    }
}

/// Parsed inputs of one folder, and what in them could not be read.
pub struct Parsed<T> {
    /// `(file, contents)` of the files that parsed, in whole or in part.
    pub files: Vec<(FileId, T)>,
    /// What failed to parse: names it declares may be missing, so they are
    /// not reported as unknown.
    pub broken: Broken,
}

impl<T> Default for Parsed<T> {
    fn default() -> Self {
        Parsed {
            files: Vec::new(),
            broken: Broken::default(),
        }
    }
}

/// Resolve a whole profile: every part is checked whatever happened to the
/// others (each works with what did resolve), and a model comes out only if
/// every part resolved; the caller still checks `diags` for errors.
/// `unreadable` folders count as broken, so nothing they might have
/// declared is reported missing.
pub fn profile(
    sources: &SourceMap,
    files: &[(FileId, Folder)],
    unreadable: &[Folder],
    diags: &mut Diagnostics,
) -> Option<Model> {
    let mut motive_files: Parsed<ast::MotiveFile> = Parsed::default();
    let mut emotion_files: Parsed<EmotionsFile> = Parsed::default();
    let mut behaviour_files: Parsed<BehavioursFile> = Parsed::default();
    for folder in unreadable {
        match folder {
            Folder::Motives => motive_files.broken = Broken::all(),
            Folder::Emotions => emotion_files.broken = Broken::all(),
            Folder::Behaviours => behaviour_files.broken = Broken::all(),
        }
    }
    for &(id, folder) in files {
        let Some(file) = sources.get(id) else {
            continue;
        };
        match folder {
            Folder::Motives => {
                let parse = syntax::parse(id, &file.text);
                collect(id, parse, &mut motive_files, diags);
            }
            Folder::Emotions => collect(id, crate::tables::read(id, &file.text), &mut emotion_files, diags),
            Folder::Behaviours => collect(id, crate::tables::read(id, &file.text), &mut behaviour_files, diags),
        }
    }
    let mut cx = Cx { sources, diags };
    let tables = emotions::resolve(&mut cx, &emotion_files);
    let mood = mood::resolve(&mut cx, &emotion_files);
    let order = hierarchy::resolve(&mut cx, &motive_files);
    let motives = motives::resolve(&mut cx, &tables, &order);
    let behaviours = behaviours::resolve(&mut cx, &behaviour_files, &tables, &order, &mood);
    let (motives, program, holds) = motives?;
    Some(Model {
        channels: tables.channels,
        motives,
        groups: order.groups,
        program,
        holds,
        space: tables.space.filter(|_| tables.space_valid)?,
        arousal: tables.arousal?,
        valence: tables.valence?,
        mood: mood.mood,
        behaviours: behaviours?,
        fingerprint: 0,
    })
}

/// Keep what a file yielded, report its problems, note what it lost.
fn collect<T>(
    id: FileId,
    (value, problems, broken): (Option<T>, Vec<Diagnostic>, Broken),
    into: &mut Parsed<T>,
    diags: &mut Diagnostics,
) {
    for d in problems {
        diags.push(if d.span.is_some() { d } else { d.at(Span::new(id, 0, 0)) });
    }
    if let Some(v) = value {
        into.files.push((id, v));
    }
    into.broken.extend(broken);
}

/// A "defined twice" diagnostic pointing at the first definition.
pub fn duplicate(what: &str, name: &str, again: Span, first: Span) -> Diagnostic {
    Diagnostic::new(Code::Duplicate, format!("{what} `{name}` is defined twice"))
        .at(again)
        .label("defined again here")
        .also(first, "first defined here")
        .help("remove or rename one of them")
}

/// What a table missing from every file of its folder is.
pub enum Needed {
    /// An error, with this help.
    Required(&'static str),
    /// Fine: defaults apply.
    Optional,
}

/// A table that may appear in at most one file of a folder: the one found,
/// duplicates reported, and its absence reported if it is required.
pub fn single<'p, F, T>(
    cx: &mut Cx<'_>,
    parsed: &'p Parsed<F>,
    folder: &str,
    name: &str,
    get: impl Fn(&'p F) -> Option<&'p Spanned<T>>,
    needed: Needed,
) -> Option<(FileId, &'p Spanned<T>)> {
    let mut found: Option<(FileId, &Spanned<T>)> = None;
    for (file, f) in &parsed.files {
        let Some(t) = get(f) else { continue };
        match found {
            Some((first_file, first)) => {
                let d = duplicate(
                    "table",
                    &format!("[{name}]"),
                    span_of(*file, t),
                    span_of(first_file, first),
                );
                cx.report(d);
            }
            None => found = Some((*file, t)),
        }
    }
    if let (None, Needed::Required(help), false) = (found, needed, parsed.broken.section(name)) {
        cx.report(Diagnostic::new(Code::MissingProperty, format!("no `[{name}]` table in `{folder}/`")).help(help));
    }
    found
}
