//! The hierarchy: every defined motive placed exactly once, in priority order.

use super::names::Names;
use super::{Cx, Parsed, duplicate};
use crate::diag::{Code, Diagnostic};
use crate::model::{Group, MotiveId};
use crate::syntax::ast::{Entry, MotiveDecl, MotiveFile};
use crate::tables::Broken;

/// Largest number of motives (the engine keeps their activity in 64 bits).
pub(super) const MAX_MOTIVES: usize = 64;

/// The motives in priority order.
pub(super) struct Order<'a> {
    /// Declarations, highest priority first.
    pub motives: Vec<&'a MotiveDecl>,
    /// Motive names -> priority.
    pub names: Names,
    /// The groups.
    pub groups: Vec<Group>,
    /// The innermost group of each motive.
    pub group_of: Vec<Option<usize>>,
    /// Whether every motive name was read (else unknown motives may be
    /// false alarms: a broken file may have defined them).
    pub complete: bool,
    /// Every defined motive, placed or not: a name defined but not placed is
    /// reported once, as not placed, and not again wherever it is used.
    pub defined: Names,
    /// Motives defined but not in the order (all of them if there is no
    /// hierarchy): still checked, never run.
    pub unplaced: Vec<&'a MotiveDecl>,
    /// Whether exactly one hierarchy placed the motives.
    pub placed: bool,
    /// What of the motive files could not be parsed (`["motive", NAME]`: a
    /// motive whose body is broken, so its missing properties are not
    /// reported).
    pub broken: Broken,
}

/// Check definitions against the hierarchy and order the motives. With no
/// hierarchy (or several) the order is empty or the first one's, and the
/// motives are still all checked.
pub(super) fn resolve<'a>(cx: &mut Cx<'_>, parsed: &'a Parsed<MotiveFile>) -> Order<'a> {
    let complete = !parsed.broken.whole();
    let mut defined = Names::default();
    let mut decls: Vec<&MotiveDecl> = Vec::new();
    for (_, file) in &parsed.files {
        for m in &file.motives {
            if defined.define(cx, "motive", &m.name.name, m.name.span).is_some() {
                decls.push(m);
            }
        }
    }
    let mut walk = Walk::new(parsed, complete);
    let mut hierarchies = parsed.files.iter().flat_map(|(_, f)| &f.hierarchies);
    let Some(first) = hierarchies.next() else {
        if complete && !parsed.broken.section("hierarchy") {
            cx.report(Diagnostic::new(Code::Hierarchy, "the profile has no `hierarchy`").help(
                "add `motives/hierarchy.motive` with `hierarchy { ... }` listing every motive, highest priority first",
            ));
        }
        walk.order.unplaced = decls;
        walk.order.defined = defined;
        return walk.order;
    };
    let mut several = false;
    for again in hierarchies {
        let d = duplicate("block", "hierarchy", again.span, first.span)
            .help("a profile has one `hierarchy`; merge the two blocks into one");
        cx.report(d);
        several = true;
        // Its names are checked too (on a scratch walk: it places nothing).
        let mut other = Walk::new(parsed, complete);
        other.entries(cx, &again.entries, None, &defined, &decls);
    }
    walk.entries(cx, &first.entries, None, &defined, &decls);
    for m in &decls {
        let placed = walk.order.names.get(&m.name.name).is_some() || walk.taken.get(&m.name.name).is_some();
        if placed {
            continue;
        }
        walk.order.unplaced.push(m);
        // With two hierarchies, a motive missing from the first may be in
        // the other: only the duplicate is reported. A motive that a
        // misspelt entry was meant to place is that entry's consequence.
        if !several && !walk.misspelt.contains(&m.name.name) && !parsed.broken.section("hierarchy") {
            cx.report(
                Diagnostic::new(
                    Code::NotPlaced,
                    format!("motive `{}` is not placed in the hierarchy", m.name.name),
                )
                .at(m.name.span)
                .label("defined here")
                .help(format!(
                    "add `{}` to `hierarchy {{ ... }}` at its priority",
                    m.name.name
                )),
            );
        }
    }
    walk.order.defined = defined;
    if walk.order.motives.len() > MAX_MOTIVES {
        cx.report(Diagnostic::new(Code::Limit, format!("more than {MAX_MOTIVES} motives")).at(first.span));
        return walk.order;
    }
    walk.order.placed = !several;
    walk.order
}

struct Walk<'a> {
    order: Order<'a>,
    /// Group names (and motives already placed), to catch clashes.
    taken: Names,
    /// Whether every motive file parsed.
    complete: bool,
    /// Motives that entries naming no motive look like misspellings of.
    misspelt: Vec<String>,
    /// What of the motive files could not be parsed.
    broken: &'a Broken,
}

impl<'a> Walk<'a> {
    /// A walk that has placed nothing yet.
    fn new(parsed: &'a Parsed<MotiveFile>, complete: bool) -> Self {
        Walk {
            order: Order {
                motives: Vec::new(),
                names: Names::default(),
                groups: Vec::new(),
                group_of: Vec::new(),
                complete,
                defined: Names::default(),
                unplaced: Vec::new(),
                placed: false,
                broken: parsed.broken.clone(),
            },
            taken: Names::default(),
            complete,
            misspelt: Vec::new(),
            broken: &parsed.broken,
        }
    }

    fn entries(
        &mut self,
        cx: &mut Cx<'_>,
        entries: &[Entry],
        group: Option<usize>,
        defined: &Names,
        decls: &[&'a MotiveDecl],
    ) {
        for e in entries {
            match e {
                Entry::Motive(id) => match defined.get(&id.name) {
                    Some(i) => {
                        if self
                            .order
                            .names
                            .define(cx, "hierarchy entry", &id.name, id.span)
                            .is_some()
                        {
                            if let Some(d) = decls.get(i) {
                                self.order.motives.push(d);
                                self.order.group_of.push(group);
                            }
                        }
                    }
                    None if !self.complete || self.broken.entry("motive", &id.name) => {}
                    None => {
                        let meant = crate::diag::suggest::closest(&id.name, defined.iter());
                        self.misspelt.extend(meant.map(str::to_string));
                        cx.report(
                            Diagnostic::new(
                                Code::NotDefined,
                                format!("motive `{}` is in the hierarchy but not defined", id.name),
                            )
                            .at(id.span)
                            .label("no such motive")
                            .did_you_mean(id.span, &id.name, defined.iter())
                            .or_help(format!("define it in `motives/`, e.g. `motive {} {{ ... }}`", id.name)),
                        );
                    }
                },
                Entry::Group(id, inner) => {
                    if defined.get(&id.name).is_some() {
                        cx.report(
                            Diagnostic::new(Code::Duplicate, format!("group `{}` has the name of a motive", id.name))
                                .at(id.span)
                                .help("give the group a name of its own"),
                        );
                    }
                    if self.taken.define(cx, "group", &id.name, id.span).is_none() {
                        continue;
                    }
                    let index = self.order.groups.len();
                    let first = MotiveId(self.order.motives.len() as u16);
                    self.order.groups.push(Group {
                        name: id.name.clone(),
                        first,
                        len: 0,
                    });
                    self.entries(cx, inner, Some(index), defined, decls);
                    let len = self.order.motives.len() - first.index();
                    if let Some(g) = self.order.groups.get_mut(index) {
                        g.len = len;
                    }
                }
            }
        }
    }
}
