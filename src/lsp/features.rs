//! The answers: hover, completion, definition, references, rename, the
//! outline, formatting and quick fixes. Each loads the profile through
//! [`Server::load`] and reads the model and the sources `check` built.

use std::collections::HashMap;

use lsp_types::{
    CodeAction, CodeActionOrCommand, CodeActionParams, CompletionItem, CompletionItemKind, CompletionParams,
    CompletionResponse, DocumentFormattingParams, DocumentSymbol, DocumentSymbolParams, DocumentSymbolResponse,
    GotoDefinitionParams, GotoDefinitionResponse, Location, ReferenceParams, RenameParams, SymbolKind, TextEdit, Url,
    WorkspaceEdit,
};

use super::Server;
use super::hover::PROPERTIES;
use super::text::{self, Encoding};
use crate::model::ChannelKind;
use crate::profile::Loaded;
use crate::syntax::ast::Entry;
use crate::vocab;

/// Completions for the place: property keys at the start of a property,
/// a channel's symbols after `CHANNEL ==` or inside `in {`, motive names
/// in the hierarchy, else names a condition can use.
pub(super) fn completion(server: &Server, p: CompletionParams) -> Option<CompletionResponse> {
    let uri = &p.text_document_position.text_document.uri;
    let text = server.text(uri).unwrap_or_default();
    let at = text::offset(&text, p.text_document_position.position, server.encoding());
    let before = text.get(..at).unwrap_or("");
    let line = before.rsplit('\n').next().unwrap_or("");
    let model = server.model(uri);
    let model = model.as_deref();
    let item = |label: &str, kind, detail: Option<String>| CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail,
        ..CompletionItem::default()
    };
    let mut items = Vec::new();
    let in_hierarchy = before
        .rfind("hierarchy")
        .is_some_and(|h| before.rfind("motive ").is_none_or(|m| m < h));
    let words: Vec<&str> = line.split_whitespace().collect();
    let partial = !line.ends_with(char::is_whitespace);
    let typed = if partial {
        words.len().saturating_sub(1)
    } else {
        words.len()
    };
    if let Some(channel) = symbol_context(line) {
        if let Some(ChannelKind::Symbol(values)) = model
            .and_then(|m| m.channel_by_name(channel))
            .and_then(|c| model.and_then(|m| m.channel(c)))
            .map(|c| &c.kind)
        {
            for v in values {
                items.push(item(
                    v,
                    CompletionItemKind::ENUM_MEMBER,
                    Some(format!("{channel} value")),
                ));
            }
            return Some(CompletionResponse::Array(items));
        }
    }
    if in_hierarchy {
        for m in model.map(|m| m.motives()).unwrap_or_default() {
            items.push(item(&m.name, CompletionItemKind::CLASS, Some("motive".into())));
        }
    } else if typed == 0 {
        for (k, meaning) in PROPERTIES {
            items.push(item(k, CompletionItemKind::PROPERTY, Some((*meaning).to_string())));
        }
    } else {
        if let Some(m) = model {
            for c in m.channels() {
                items.push(item(
                    &c.name,
                    CompletionItemKind::FIELD,
                    Some(c.kind.type_name().into()),
                ));
            }
            for z in &m.arousal().zones {
                items.push(item(&z.name, CompletionItemKind::CONSTANT, Some("zone".into())));
            }
            for mo in m.motives() {
                items.push(item(&mo.name, CompletionItemKind::CLASS, Some("motive".into())));
            }
        }
        for w in vocab::ATOMS.iter().chain(&["and", "or", "not", "for", "in"]) {
            items.push(item(w, CompletionItemKind::KEYWORD, None));
        }
    }
    Some(CompletionResponse::Array(items))
}

/// `looking == ` or `hand_gesture in {wave, ` at the end of a line: the channel.
fn symbol_context(line: &str) -> Option<&str> {
    let trimmed = line.trim_end_matches(|c: char| c.is_ascii_alphanumeric() || c == '_');
    if let Some(open) = trimmed.rfind('{') {
        if !trimmed.get(open..)?.contains('}') {
            let head = trimmed.get(..open)?.trim_end();
            let head = head.strip_suffix("in")?.trim_end();
            return head.rsplit(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).next();
        }
    }
    let head = trimmed.trim_end();
    let head = head.strip_suffix("==").or_else(|| head.strip_suffix("!="))?.trim_end();
    head.rsplit(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .next()
        .filter(|w| !w.is_empty())
}

/// Where the name under the cursor is declared: a motive's `motive NAME`,
/// a channel's table in `emotions/`, a symbol's place in its channel's
/// `values`.
pub(super) fn definition(server: &Server, p: GotoDefinitionParams) -> Option<GotoDefinitionResponse> {
    let uri = &p.text_document_position_params.text_document.uri;
    let text = server.text(uri).unwrap_or_default();
    let at = text::offset(&text, p.text_document_position_params.position, server.encoding());
    let (_, _, word) = text::word_at(&text, at)?;
    let (_, loaded) = server.load(uri)?;
    declaration(&loaded, word, server.encoding()).map(GotoDefinitionResponse::Scalar)
}

fn location(path: &str, text: &str, start: usize, end: usize, enc: Encoding) -> Option<Location> {
    Some(Location {
        uri: Url::from_file_path(path).ok()?,
        range: text::range(text, start, end, enc),
    })
}

fn declaration(loaded: &Loaded, word: &str, enc: Encoding) -> Option<Location> {
    for (id, f) in loaded.sources.iter() {
        if f.path.ends_with(".motive") {
            let Some(tree) = crate::syntax::parse(id, &f.text).0 else {
                continue;
            };
            if let Some(m) = tree.motives.iter().find(|m| m.name.name == word) {
                return location(
                    &f.path,
                    &f.text,
                    m.name.span.start as usize,
                    m.name.span.end as usize,
                    enc,
                );
            }
        }
    }
    let channel_header = format!("[channels.{word}]");
    for (_, f) in loaded.sources.iter().filter(|(_, f)| f.path.ends_with(".toml")) {
        if let Some(i) = f.text.find(&channel_header) {
            let start = i + "[channels.".len();
            return location(&f.path, &f.text, start, start + word.len(), enc);
        }
    }
    // A symbol: quoted in a `values = [...]` line.
    let quoted = format!("\"{word}\"");
    for (_, f) in loaded.sources.iter().filter(|(_, f)| f.path.ends_with(".toml")) {
        let mut line_start = 0;
        for line in f.text.split_inclusive('\n') {
            if line.trim_start().starts_with("values") {
                if let Some(i) = line.find(&quoted) {
                    let start = line_start + i + 1;
                    return location(&f.path, &f.text, start, start + word.len(), enc);
                }
            }
            line_start += line.len();
        }
    }
    None
}

/// Every use of the name under the cursor in the profile's `.motive` files,
/// and its declaration if asked.
pub(super) fn references(server: &Server, p: ReferenceParams) -> Option<Vec<Location>> {
    let uri = &p.text_document_position.text_document.uri;
    let text = server.text(uri).unwrap_or_default();
    let at = text::offset(&text, p.text_document_position.position, server.encoding());
    let (_, _, word) = text::word_at(&text, at)?;
    let (_, loaded) = server.load(uri)?;
    let enc = server.encoding();
    let mut out = Vec::new();
    for (_, f) in loaded.sources.iter().filter(|(_, f)| f.path.ends_with(".motive")) {
        for (s, e) in text::occurrences(&f.text, word, "//") {
            out.extend(location(&f.path, &f.text, s, e, enc));
        }
    }
    if p.context.include_declaration {
        if let Some(d) = declaration(&loaded, word, enc) {
            if !out.contains(&d) {
                out.push(d);
            }
        }
    }
    Some(out)
}

/// Rename a motive everywhere it is written: its declaration, the
/// hierarchy, conditions, and the behaviour tables.
pub(super) fn rename(server: &Server, p: RenameParams) -> Result<WorkspaceEdit, String> {
    let uri = &p.text_document_position.text_document.uri;
    let text = server.text(uri).unwrap_or_default();
    let at = text::offset(&text, p.text_document_position.position, server.encoding());
    let (_, _, word) = text::word_at(&text, at).ok_or("no name here")?;
    let (root, loaded) = server.load(uri).ok_or("this file is not in a profile folder")?;
    let model = loaded
        .model
        .as_ref()
        .ok_or("the profile has errors: fix them before renaming")?;
    if model.motive_by_name(word).is_none() {
        return Err(format!("`{word}` is not a motive (only motives can be renamed)"));
    }
    let new = p.new_name.trim();
    let valid = new.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && new.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !vocab::is_reserved(new);
    if !valid {
        return Err(format!("`{new}` is not a name a motive can have"));
    }
    let symbol = model
        .channels()
        .iter()
        .any(|c| matches!(&c.kind, ChannelKind::Symbol(v) if v.iter().any(|x| x == new)));
    let taken = model.motive_by_name(new).is_some()
        || model.channel_by_name(new).is_some()
        || model.groups().iter().any(|g| g.name == new)
        || model.arousal().zones.iter().any(|z| z.name == new)
        || model.space().id(new).is_some()
        || symbol;
    if taken {
        return Err(format!(
            "`{new}` is taken (a motive, group, channel, symbol, zone or emotion word)"
        ));
    }
    let enc = server.encoding();
    let mut changes: HashMap<Url, Vec<TextEdit>> = HashMap::new();
    for (_, f) in loaded.sources.iter() {
        // In `.motive` files every use outside comments; in the behaviour
        // tables only `motive = "NAME"` (never speech text or keys).
        let places: Vec<(usize, usize)> = if f.path.ends_with(".motive") {
            text::occurrences(&f.text, word, "//")
        } else if f.path.contains("behaviours") {
            motive_values(&f.text, word)
        } else {
            Vec::new()
        };
        let edits: Vec<TextEdit> = places
            .into_iter()
            .map(|(s, e)| TextEdit {
                range: text::range(&f.text, s, e, enc),
                new_text: new.to_string(),
            })
            .collect();
        if let (false, Ok(u)) = (edits.is_empty(), Url::from_file_path(&f.path)) {
            changes.insert(u, edits);
        }
    }
    // The profile's scenarios name motives too (`winner = "…"`, `motive =
    // "…"`): as the editor has them, or as saved.
    for path in crate::files::list(&root.join("tests/scenarios"), "toml").unwrap_or_default() {
        let Ok(u) = Url::from_file_path(&path) else { continue };
        let text = match server.text(&u) {
            Some(t) => t,
            None => match crate::files::read_text(&path, crate::files::MAX_FILE_BYTES as u64) {
                Ok(t) => t,
                Err(_) => continue,
            },
        };
        let edits: Vec<TextEdit> = key_values(&text, &["winner", "motive"], word)
            .into_iter()
            .map(|(s, e)| TextEdit {
                range: text::range(&text, s, e, enc),
                new_text: new.to_string(),
            })
            .collect();
        if !edits.is_empty() {
            changes.insert(u, edits);
        }
    }
    Ok(WorkspaceEdit {
        changes: Some(changes),
        ..WorkspaceEdit::default()
    })
}

/// The places of `NAME` in `KEY = "NAME"` of a TOML text, for any of
/// `keys`, in a line of its own or an inline table (`{ motive = "NAME" }`);
/// never in a comment, a key or other text.
fn key_values(text: &str, keys: &[&str], name: &str) -> Vec<(usize, usize)> {
    let quoted = format!("\"{name}\"");
    let mut out = Vec::new();
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or("");
        let mut from = 0;
        while let Some(i) = code.get(from..).and_then(|rest| rest.find(&quoted)).map(|i| i + from) {
            let before = code.get(..i).unwrap_or("").trim_end();
            let keyed = before.strip_suffix('=').is_some_and(|b| {
                let b = b.trim_end();
                keys.iter().any(|k| {
                    b.strip_suffix(k).is_some_and(|p| {
                        p.is_empty() || p.ends_with(|c: char| c.is_whitespace() || c == '{' || c == ',')
                    })
                })
            });
            if keyed {
                out.push((line_start + i + 1, line_start + i + 1 + name.len()));
            }
            from = i + quoted.len();
        }
        line_start += line.len();
    }
    out
}

/// The places of `NAME` in `motive = "NAME"` lines of a behaviour table.
fn motive_values(text: &str, name: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut line_start = 0;
    let quoted = format!("\"{name}\"");
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix("motive") {
            if rest.trim_start().strip_prefix('=').is_some_and(|v| v.trim() == quoted) {
                if let Some(i) = line.find(&quoted) {
                    out.push((line_start + i + 1, line_start + i + 1 + name.len()));
                }
            }
        }
        line_start += line.len();
    }
    out
}

/// The outline of a `.motive` file: its motives with their properties,
/// and the hierarchy.
pub(super) fn symbols(server: &Server, p: DocumentSymbolParams) -> Option<DocumentSymbolResponse> {
    let text = server.text(&p.text_document.uri).unwrap_or_default();
    let tree = crate::syntax::parse(crate::source::FileId(0), &text).0?;
    let enc = server.encoding();
    let range = |s: crate::source::Span| text::range(&text, s.start as usize, s.end as usize, enc);
    #[allow(deprecated)] // `deprecated` is a required field of the type
    let symbol = |name: String, kind, full, selection, children: Vec<DocumentSymbol>| DocumentSymbol {
        name,
        detail: None,
        kind,
        tags: None,
        deprecated: None,
        range: full,
        selection_range: selection,
        children: (!children.is_empty()).then_some(children),
    };
    let mut out = Vec::new();
    for m in &tree.motives {
        let children = m
            .properties
            .iter()
            .map(|p| {
                symbol(
                    p.key.name.clone(),
                    SymbolKind::FIELD,
                    range(p.span),
                    range(p.key.span),
                    Vec::new(),
                )
            })
            .collect();
        out.push(symbol(
            m.name.name.clone(),
            SymbolKind::CLASS,
            range(m.span),
            range(m.name.span),
            children,
        ));
    }
    fn entries(
        list: &[Entry],
        make: &dyn Fn(&crate::syntax::ast::Ident, SymbolKind, Vec<DocumentSymbol>) -> DocumentSymbol,
    ) -> Vec<DocumentSymbol> {
        list.iter()
            .map(|e| match e {
                Entry::Motive(id) => make(id, SymbolKind::CLASS, Vec::new()),
                Entry::Group(id, inner) => make(id, SymbolKind::NAMESPACE, entries(inner, make)),
            })
            .collect()
    }
    for h in &tree.hierarchies {
        let make = |id: &crate::syntax::ast::Ident, kind, children| {
            symbol(id.name.clone(), kind, range(id.span), range(id.span), children)
        };
        let children = entries(&h.entries, &make);
        out.push(symbol(
            "hierarchy".into(),
            SymbolKind::NAMESPACE,
            range(h.span),
            range(h.span),
            children,
        ));
    }
    Some(DocumentSymbolResponse::Nested(out))
}

/// The whole document laid out by `appraise fmt` (nothing if it does not
/// parse, or is laid out already).
pub(super) fn format(server: &Server, p: DocumentFormattingParams) -> Option<Vec<TextEdit>> {
    let text = server.text(&p.text_document.uri).unwrap_or_default();
    if !p.text_document.uri.path().ends_with(".motive") {
        return None;
    }
    let formatted = crate::syntax::format::format(&text).ok()?;
    if formatted == text {
        return Some(Vec::new());
    }
    Some(vec![TextEdit {
        range: text::range(&text, 0, text.len(), server.encoding()),
        new_text: formatted,
    }])
}

/// A quick fix for every did-you-mean in the range asked about.
pub(super) fn code_actions(server: &Server, p: CodeActionParams) -> Option<Vec<CodeActionOrCommand>> {
    let uri = &p.text_document.uri;
    let (_, loaded) = server.load(uri)?;
    let enc = server.encoding();
    let mut out = Vec::new();
    for d in &loaded.diagnostics {
        for fix in &d.fixes {
            let Some(f) = loaded.sources.get(fix.span.file) else {
                continue;
            };
            let Ok(file_uri) = Url::from_file_path(&f.path) else {
                continue;
            };
            if &file_uri != uri {
                continue;
            }
            // The fix's own range (the name inside a TOML string's quotes),
            // as `check --format json` gives it, not the whole token.
            let exact = fix.range(&loaded.sources);
            let range = text::range(&f.text, exact.start as usize, exact.end as usize, enc);
            let overlaps = range.start <= p.range.end && p.range.start <= range.end;
            if !overlaps {
                continue;
            }
            let edit = TextEdit {
                range,
                new_text: fix.to.clone(),
            };
            let (_, diagnostic) = super::convert(d, &loaded.sources, enc);
            out.push(CodeActionOrCommand::CodeAction(CodeAction {
                title: format!("replace `{}` with `{}`", fix.from, fix.to),
                kind: Some(lsp_types::CodeActionKind::QUICKFIX),
                diagnostics: Some(vec![diagnostic]),
                edit: Some(WorkspaceEdit {
                    changes: Some(HashMap::from([(file_uri, vec![edit])])),
                    ..WorkspaceEdit::default()
                }),
                is_preferred: Some(true),
                ..CodeAction::default()
            }));
        }
    }
    Some(out)
}
