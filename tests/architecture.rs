//! The architecture as ARCHITECTURE.md states it, checked on the source
//! (in the spirit of rust-analyzer's tidy tests, but on the parsed Rust,
//! not its text): which module may know which outside thing, the layering
//! of the modules, the core's independence and crate budget, file sizes,
//! and no pointer to a document outside the repository. Items under
//! `#[cfg(test)]` are skipped, exactly those. A violation names the file
//! and line; `each_rule_catches_a_planted_violation` shows every rule
//! failing before the real tree is held to it.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use syn::spanned::Spanned;
use syn::visit::{self, Visit};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Which crate of the workspace a file is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Krate {
    /// `crates/appraise-core`: the engine an embedder takes alone.
    Core,
    /// The root crate: the CLI, the tools and the hosts.
    App,
    /// `python/`: the PyO3 module, a host over the core alone.
    Py,
}

impl Krate {
    fn dir(self) -> &'static str {
        match self {
            Krate::Core => "crates/appraise-core/src",
            Krate::App => "src",
            Krate::Py => "python/src",
        }
    }
}

/// A source file: its crate, its path inside the crate's `src/`, its text.
struct Source {
    krate: Krate,
    rel: String,
    text: String,
}

/// Every `.rs` file of the workspace's three crates.
fn sources() -> Vec<Source> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut all = Vec::new();
    for krate in [Krate::Core, Krate::App, Krate::Py] {
        let src = Path::new(ROOT).join(krate.dir());
        let mut paths = Vec::new();
        walk(&src, &mut paths);
        paths.sort();
        for p in paths {
            let rel = p.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
            all.push(Source {
                krate,
                rel,
                text: std::fs::read_to_string(&p).unwrap(),
            });
        }
    }
    // A `#[cfg(test)] mod tests;` is a test item like an inline one: its
    // file (and whatever is under it) is skipped too.
    let tests: Vec<(Krate, String)> = all
        .iter()
        .flat_map(|s| {
            test_module_files(&s.rel, &s.text)
                .into_iter()
                .map(move |f| (s.krate, f))
        })
        .collect();
    all.retain(|s| {
        !tests.iter().any(|(k, f)| {
            let under = format!("{}/", f.trim_end_matches(".rs"));
            *k == s.krate && (s.rel == *f || s.rel.starts_with(&under))
        })
    });
    all
}

/// The files of the out-of-line `#[cfg(test)]` modules a file declares
/// (`mod tests;` in `a/mod.rs` or `a.rs`: `a/tests.rs`), by their path in
/// the crate's `src/`.
fn test_module_files(rel: &str, text: &str) -> Vec<String> {
    let Ok(file) = syn::parse_file(text) else {
        return Vec::new();
    };
    // `a/mod.rs`, `lib.rs` and `main.rs` declare their children beside
    // them; `a.rs` in `a/`.
    let (parent, name) = rel.rsplit_once('/').map_or(("", rel), |(p, n)| (p, n));
    let dir = match name {
        "mod.rs" | "lib.rs" | "main.rs" if parent.is_empty() => String::new(),
        "mod.rs" | "lib.rs" | "main.rs" => format!("{parent}/"),
        _ => format!("{}/", rel.trim_end_matches(".rs")),
    };
    file.items
        .iter()
        .filter_map(|item| match item {
            syn::Item::Mod(m) if m.content.is_none() && is_cfg_test(&m.attrs) => Some(format!("{dir}{}.rs", m.ident)),
            _ => None,
        })
        .collect()
}

/// One thing a file names, where: a path (imports resolved to their full
/// path), a macro (`println!`), a method (`.exists()`) or an escape in a
/// string literal.
#[derive(Debug, Clone)]
struct Named {
    what: String,
    line: usize,
}

/// What a parsed file names outside its `#[cfg(test)]` items.
#[derive(Default)]
struct Names {
    /// The last segment (or rename) of each `use` -> its full path.
    aliases: BTreeMap<String, String>,
    /// Module path of the file, for `super::` (`["engine", "motives"]`).
    module: Vec<String>,
    found: Vec<Named>,
}

fn is_cfg_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg")
            && a.meta
                .require_list()
                .is_ok_and(|l| l.tokens.to_string().trim() == "test")
    })
}

impl Names {
    fn line(span: proc_macro2::Span) -> usize {
        span.start().line
    }

    /// `super::x` and `self::x` as `crate::…`; a first segment imported by
    /// a `use` as the path it names.
    fn absolute(&self, segments: &[String]) -> String {
        let mut out: Vec<String> = Vec::new();
        let mut rest = segments;
        match segments.first().map(String::as_str) {
            Some("super") => {
                let mut base = self.module.clone();
                while rest.first().is_some_and(|s| s == "super") {
                    base.pop();
                    rest = &rest[1..];
                }
                out.push("crate".into());
                out.extend(base);
            }
            Some("self") => {
                out.push("crate".into());
                out.extend(self.module.iter().cloned());
                rest = &rest[1..];
            }
            Some(first) => {
                if let Some(full) = self.aliases.get(first) {
                    out.extend(full.split("::").map(String::from));
                    rest = &rest[1..];
                }
            }
            None => {}
        }
        out.extend(rest.iter().cloned());
        out.join("::")
    }

    fn push(&mut self, what: String, span: proc_macro2::Span) {
        self.found.push(Named {
            what,
            line: Self::line(span),
        });
    }

    /// Flatten a `use` tree into full paths, recording each as named.
    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                let name = n.ident.to_string();
                let mut full = prefix.clone();
                if name != "self" {
                    full.push(name.clone());
                }
                let alias = if name == "self" {
                    prefix.last().cloned().unwrap_or_default()
                } else {
                    name
                };
                self.record_use(full, alias, n.span());
            }
            syn::UseTree::Rename(r) => {
                let mut full = prefix.clone();
                if r.ident != "self" {
                    full.push(r.ident.to_string());
                }
                self.record_use(full, r.rename.to_string(), r.span());
            }
            syn::UseTree::Glob(g) => {
                let full = self.absolute(prefix);
                self.push(full, g.span());
            }
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t);
                }
            }
        }
    }

    fn record_use(&mut self, full: Vec<String>, alias: String, span: proc_macro2::Span) {
        let full = self.absolute(&full);
        self.aliases.insert(alias, full.clone());
        self.push(full, span);
    }
}

impl<'ast> Visit<'ast> for Names {
    fn visit_item(&mut self, item: &'ast syn::Item) {
        let attrs = match item {
            syn::Item::Mod(m) => &m.attrs,
            syn::Item::Fn(f) => &f.attrs,
            syn::Item::Impl(i) => &i.attrs,
            syn::Item::Use(u) => &u.attrs,
            syn::Item::Struct(s) => &s.attrs,
            syn::Item::Enum(e) => &e.attrs,
            syn::Item::Const(c) => &c.attrs,
            syn::Item::Static(s) => &s.attrs,
            syn::Item::Trait(t) => &t.attrs,
            syn::Item::Macro(m) => &m.attrs,
            _ => return visit::visit_item(self, item),
        };
        if is_cfg_test(attrs) {
            return;
        }
        if let syn::Item::Use(u) = item {
            let mut prefix = Vec::new();
            if u.leading_colon.is_some() {
                prefix.push(String::new());
            }
            return self.use_tree(&mut prefix, &u.tree);
        }
        visit::visit_item(self, item);
    }

    fn visit_impl_item(&mut self, item: &'ast syn::ImplItem) {
        if let syn::ImplItem::Fn(f) = item {
            if is_cfg_test(&f.attrs) {
                return;
            }
        }
        visit::visit_impl_item(self, item);
    }

    fn visit_path(&mut self, path: &'ast syn::Path) {
        let segments: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
        if segments.len() > 1 || self.aliases.contains_key(&segments[0]) {
            let full = self.absolute(&segments);
            self.push(full, path.span());
        }
        visit::visit_path(self, path);
    }

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        if let Some(last) = mac.path.segments.last() {
            self.push(format!("{}!", last.ident), mac.path.span());
        }
        // Arguments of format-like macros are expressions: look inside.
        // Any other body (`macro_rules!`, `thread_local!`) is read as
        // tokens: its paths, macro calls, method calls and literals.
        match mac.parse_body_with(syn::punctuated::Punctuated::<syn::Expr, syn::Token![,]>::parse_terminated) {
            Ok(args) => {
                for e in &args {
                    self.visit_expr(e);
                }
            }
            Err(_) => self.tokens(mac.tokens.clone()),
        }
        visit::visit_macro(self, mac);
    }

    fn visit_expr_method_call(&mut self, call: &'ast syn::ExprMethodCall) {
        self.push(format!(".{}()", call.method), call.method.span());
        visit::visit_expr_method_call(self, call);
    }

    fn visit_lit_str(&mut self, lit: &'ast syn::LitStr) {
        self.literal(&lit.value(), lit.span());
    }

    fn visit_lit_byte_str(&mut self, lit: &'ast syn::LitByteStr) {
        self.literal(&String::from_utf8_lossy(&lit.value()), lit.span());
    }

    // Doc comments are prose (their examples show JSON lines).
    fn visit_attribute(&mut self, attr: &'ast syn::Attribute) {
        if !attr.path().is_ident("doc") {
            visit::visit_attribute(self, attr);
        }
    }
}

/// A string literal that writes JSON by hand: an object's opening with a
/// quoted key (`{"t": `, `{{\"agent\":`).
const JSON_TEXT: &str = "JSON written as text";

impl Names {
    /// What a string literal names: an escape sequence, JSON as text.
    fn literal(&mut self, value: &str, span: proc_macro2::Span) {
        if value.contains('\x1b') {
            self.push("\"\\x1b\"".into(), span);
        }
        let opens_object = value.match_indices('{').any(|(i, _)| {
            let rest = value[i..].trim_start_matches('{').trim_start();
            rest.starts_with('"')
                && rest[1..]
                    .find('"')
                    .is_some_and(|q| rest[1 + q + 1..].trim_start().starts_with(':'))
        });
        if opens_object {
            self.push(JSON_TEXT.into(), span);
        }
    }

    /// The paths (`a::b::c`), macro calls, method calls and string
    /// literals of a token stream that does not parse as expressions.
    fn tokens(&mut self, stream: proc_macro2::TokenStream) {
        use proc_macro2::TokenTree;
        let tokens: Vec<TokenTree> = stream.into_iter().collect();
        let mut i = 0;
        while i < tokens.len() {
            match &tokens[i] {
                TokenTree::Group(g) => self.tokens(g.stream()),
                TokenTree::Ident(first) => {
                    let mut segments = vec![first.to_string()];
                    let mut j = i + 1;
                    while let (Some(TokenTree::Punct(a)), Some(TokenTree::Punct(b)), Some(TokenTree::Ident(next))) =
                        (tokens.get(j), tokens.get(j + 1), tokens.get(j + 2))
                    {
                        if a.as_char() != ':' || b.as_char() != ':' {
                            break;
                        }
                        segments.push(next.to_string());
                        j += 3;
                    }
                    let dotted = i > 0 && matches!(&tokens[i - 1], TokenTree::Punct(p) if p.as_char() == '.');
                    match tokens.get(j) {
                        Some(TokenTree::Punct(p)) if p.as_char() == '!' => {
                            let last = segments.last().cloned().unwrap_or_default();
                            self.push(format!("{last}!"), first.span());
                        }
                        Some(TokenTree::Group(g)) if dotted && g.delimiter() == proc_macro2::Delimiter::Parenthesis => {
                            self.push(format!(".{first}()"), first.span());
                        }
                        _ => {}
                    }
                    if segments.len() > 1 || self.aliases.contains_key(&segments[0]) {
                        let full = self.absolute(&segments);
                        self.push(full, first.span());
                    }
                    i = j;
                    continue;
                }
                TokenTree::Literal(l) => match syn::parse_str::<syn::Lit>(&l.to_string()) {
                    Ok(syn::Lit::Str(s)) => self.literal(&s.value(), l.span()),
                    Ok(syn::Lit::ByteStr(s)) => self.literal(&String::from_utf8_lossy(&s.value()), l.span()),
                    _ => {}
                },
                TokenTree::Punct(_) => {}
            }
            i += 1;
        }
    }
}

/// Everything a file names outside its `#[cfg(test)]` items.
fn names_in(rel: &str, text: &str) -> Result<Vec<Named>, String> {
    let file = syn::parse_file(text).map_err(|e| format!("{rel}: {e}"))?;
    let mut module: Vec<String> = rel.trim_end_matches(".rs").split('/').map(String::from).collect();
    if module.last().is_some_and(|m| m == "mod" || m == "lib" || m == "main") {
        module.pop();
    }
    let mut names = Names {
        module,
        ..Names::default()
    };
    names.visit_file(&file);
    Ok(names.found)
}

/// Whether a named thing is `pattern`: a path that starts with the
/// pattern's segments, or the macro, method or literal itself.
fn matches(named: &str, pattern: &str) -> bool {
    named == pattern || named.starts_with(&format!("{pattern}::"))
}

/// A rule: what it says, the named things it forbids, and where (crate,
/// path prefix) they are allowed anyway.
struct Only {
    what: &'static str,
    names: &'static [&'static str],
    allowed: &'static [(Krate, &'static str)],
}

const STD_STREAMS: &[&str] = &[
    "println!",
    "eprintln!",
    "print!",
    "eprint!",
    "dbg!",
    "std::io::stdout",
    "std::io::stderr",
    "std::io::stdin",
    "std::io::IsTerminal",
    "\"\\x1b\"",
];

const RULES: &[Only] = &[
    Only {
        what: "terminals and standard streams are known only to `cli`",
        names: STD_STREAMS,
        allowed: &[(Krate::App, "cli/"), (Krate::App, "main.rs")],
    },
    Only {
        what: "the file system is touched only by the core's `files` (bounded reads), `cli` and Python's run loop (`run.rs`: the recording a path names)",
        names: &[
            "std::fs",
            ".exists()",
            ".is_dir()",
            ".is_file()",
            ".metadata()",
            ".symlink_metadata()",
            ".read_dir()",
            ".canonicalize()",
            ".try_exists()",
        ],
        allowed: &[(Krate::Core, "files.rs"), (Krate::App, "cli/"), (Krate::Py, "run.rs")],
    },
    Only {
        what: "the clock is read only by `host` (the replaceable clock), `cli`, `bench` (it measures) and Python's `Agent` (its wall-clock mode, `clock=\"wall\"`)",
        names: &[
            "std::time::Instant::now",
            "std::time::SystemTime",
            "std::time::UNIX_EPOCH",
            "tokio::time::Instant::now",
        ],
        allowed: &[
            (Krate::App, "host.rs"),
            (Krate::App, "cli/"),
            (Krate::App, "bench/"),
            (Krate::Py, "agent.rs"),
        ],
    },
    Only {
        what: "threads are started only by `cli` (the watcher, the reader), `bench` (its workers), `crowd` (its agents' workers), `replay::ahead` (decoding a recording ahead), `fit` (its evaluators), `serve` (the HTTP runtime), the language server's transport (its reader and writer) and Python's run loop (whether a second core decodes ahead)",
        names: &["std::thread", "tokio::runtime", "tokio::task::spawn_blocking"],
        allowed: &[
            (Krate::App, "cli/"),
            (Krate::App, "bench/"),
            (Krate::Core, "crowd.rs"),
            (Krate::Core, "replay/ahead.rs"),
            (Krate::App, "fit/"),
            (Krate::App, "serve/"),
            (Krate::App, "lsp/transport.rs"),
            (Krate::Py, "run.rs"),
        ],
    },
    Only {
        what: "HTTP is known only to `serve`",
        names: &["axum", "tower_http", "hyper", "hyper_util", "http_body_util"],
        allowed: &[(Krate::App, "serve/")],
    },
    Only {
        what: "JSON is a wire format: the core's `output` writes it and `input` reads frames; `report/` writes the CLI's reports, `serve/json.rs` the dashboard's and the API's, `serve/request.rs` reads the API's request bodies, `lsp/transport.rs` frames JSON-RPC",
        names: &["serde_json"],
        allowed: &[
            (Krate::Core, "output/"),
            (Krate::Core, "input/"),
            (Krate::App, "report/"),
            (Krate::App, "serve/json.rs"),
            (Krate::App, "serve/request.rs"),
            (Krate::App, "lsp/transport.rs"),
        ],
    },
    Only {
        what: "XML is a wire format: quick-xml is known only to the core's `output` (actions) and `report/` (the CLI's JUnit)",
        names: &["quick_xml"],
        allowed: &[(Krate::Core, "output/"), (Krate::App, "report/")],
    },
    Only {
        what: "JSON is written by serde_json, not as text (the RIHS01 type-hash text of `ros/typehash.rs` is rosidl's exact spacing, documented in ARCHITECTURE.md; the fast trace writer is held to serde's bytes by tests/fast_trace.rs; a full server's 503 is one constant, written before a request is read; the CLI's messages show people a frame)",
        names: &[JSON_TEXT],
        allowed: &[
            (Krate::App, "ros/typehash.rs"),
            (Krate::Core, "output/fast_trace.rs"),
            (Krate::App, "serve/reserve.rs"),
            (Krate::App, "cli/"),
        ],
    },
    Only {
        what: "exit codes are known only to `cli`",
        names: &["std::process::ExitCode", "std::process::exit"],
        allowed: &[(Krate::App, "cli/"), (Krate::App, "main.rs")],
    },
    Only {
        what: "pest pairs never leave `syntax`",
        names: &["pest", "pest_derive"],
        allowed: &[(Krate::Core, "syntax/")],
    },
    Only {
        what: "the language server's transport is known only to `lsp` and `cli`",
        names: &["lsp_server"],
        allowed: &[(Krate::App, "lsp/"), (Krate::App, "cli/lsp.rs")],
    },
    Only {
        what: "zenoh is known only to the zenoh backend of `ros` (behind the transport seam)",
        names: &["zenoh"],
        allowed: &[(Krate::App, "ros/node.rs")],
    },
    Only {
        what: "DDS (ros2-client, RustDDS) is known only to the DDS backend of `ros` (`ros/dds/`, behind the transport seam)",
        names: &["ros2_client", "rustdds"],
        allowed: &[(Krate::App, "ros/dds")],
    },
    Only {
        what: "the core names nothing of the tools and hosts around it (the crate boundary holds it; this says so where a path could)",
        names: &[
            "appraise",
            "crate::cli",
            "crate::serve",
            "crate::lsp",
            "crate::ros",
            "crate::fit",
            "crate::plot",
        ],
        allowed: &[(Krate::App, "")],
    },
];

/// Places: a crate and a path prefix inside its `src/`.
type Places = &'static [(Krate, &'static str)];

/// Paths never to be named under these places.
const NEVER: &[(&str, &[&str], Places)] = &[(
    "`model` and `engine` know neither the syntax nor the TOML schema nor the resolver",
    &["crate::syntax", "crate::tables", "crate::resolve"],
    &[(Krate::Core, "model/"), (Krate::Core, "engine/")],
)];

fn under(krate: Krate, rel: &str, places: &[(Krate, &str)]) -> bool {
    places.iter().any(|(k, p)| *k == krate && rel.starts_with(p))
}

/// The violations of the rules above in these files.
fn violations_of_rules(files: &[Source]) -> Vec<String> {
    let mut out = Vec::new();
    for f in files {
        let names = match names_in(&f.rel, &f.text) {
            Ok(n) => n,
            Err(e) => {
                out.push(format!("cannot parse {e}"));
                continue;
            }
        };
        let place = format!("{}/{}", f.krate.dir(), f.rel);
        for n in &names {
            for rule in RULES {
                if !under(f.krate, &f.rel, rule.allowed) && rule.names.iter().any(|p| matches(&n.what, p)) {
                    out.push(format!("{place}:{}: `{}`: {}", n.line, n.what, rule.what));
                }
            }
            for (what, paths, places) in NEVER {
                if under(f.krate, &f.rel, places) && paths.iter().any(|p| matches(&n.what, p)) {
                    out.push(format!("{place}:{}: `{}`: {what}", n.line, n.what));
                }
            }
        }
    }
    out
}

/// (crate, top-level module) -> the top-level modules of the same crate it
/// names through `crate::` (imports, paths and `super::` included).
fn module_graph(files: &[Source]) -> BTreeMap<(Krate, String), BTreeSet<String>> {
    let top = |rel: &str| rel.split('/').next().unwrap().trim_end_matches(".rs").to_string();
    let modules: BTreeSet<(Krate, String)> = files.iter().map(|f| (f.krate, top(&f.rel))).collect();
    let mut graph: BTreeMap<(Krate, String), BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let from = top(&f.rel);
        let deps = graph.entry((f.krate, from.clone())).or_default();
        for n in names_in(&f.rel, &f.text).unwrap_or_default() {
            let Some(rest) = n.what.strip_prefix("crate::") else {
                continue;
            };
            let to = rest.split("::").next().unwrap_or("").to_string();
            if to != from && modules.contains(&(f.krate, to.clone())) {
                deps.insert(to);
            }
        }
    }
    for root in ["lib", "main"] {
        graph.remove(&(Krate::Core, root.to_string()));
        graph.remove(&(Krate::App, root.to_string()));
    }
    graph
}

/// An import cycle between the top-level modules of one crate, if any.
fn cycle(graph: &BTreeMap<(Krate, String), BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &(Krate, String),
        graph: &BTreeMap<(Krate, String), BTreeSet<String>>,
        path: &mut Vec<(Krate, String)>,
        done: &mut BTreeSet<(Krate, String)>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == node) {
            let mut c: Vec<String> = path[i..].iter().map(|(_, m)| m.clone()).collect();
            c.push(node.1.clone());
            return Some(c);
        }
        if !done.insert(node.clone()) {
            return None;
        }
        path.push(node.clone());
        for d in graph.get(node).into_iter().flatten() {
            if let Some(c) = visit(&(node.0, d.clone()), graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        None
    }
    let mut done = BTreeSet::new();
    graph.keys().find_map(|m| visit(m, graph, &mut Vec::new(), &mut done))
}

/// A file's module path in its crate (`engine/mod.rs` -> `engine`).
fn module_of(rel: &str) -> String {
    let m = rel.trim_end_matches(".rs").replace('/', "::");
    let m = m.strip_suffix("::mod").unwrap_or(&m).to_string();
    if m == "lib" || m == "main" { String::new() } else { m }
}

/// (crate, file's module) -> the modules of other files it names, leaving
/// out a file's own ancestors and descendants (a parent declares and
/// re-exports its children; a child reads its parent through `super`).
fn file_graph(files: &[Source]) -> BTreeMap<(Krate, String), BTreeSet<String>> {
    let modules: BTreeSet<(Krate, String)> = files.iter().map(|f| (f.krate, module_of(&f.rel))).collect();
    let related = |a: &str, b: &str| {
        a.is_empty() || b.is_empty() || a.starts_with(&format!("{b}::")) || b.starts_with(&format!("{a}::"))
    };
    let mut graph: BTreeMap<(Krate, String), BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let from = module_of(&f.rel);
        let deps = graph.entry((f.krate, from.clone())).or_default();
        for n in names_in(&f.rel, &f.text).unwrap_or_default() {
            let Some(rest) = n.what.strip_prefix("crate::") else {
                continue;
            };
            let segments: Vec<&str> = rest.split("::").collect();
            let to = (1..=segments.len())
                .rev()
                .map(|k| segments[..k].join("::"))
                .find(|m| modules.contains(&(f.krate, m.clone())));
            if let Some(to) = to.filter(|to| *to != from && !related(&from, to)) {
                deps.insert(to);
            }
        }
    }
    graph
}

/// Files over 500 lines, or without a `//!` opening.
fn violations_of_shape(files: &[Source]) -> Vec<String> {
    let mut out = Vec::new();
    for f in files {
        let n = f.text.lines().count();
        if n > 500 {
            out.push(format!(
                "{}/{} has {n} lines; split it (at most 500)",
                f.krate.dir(),
                f.rel
            ));
        }
        if !f.text.starts_with("//!") {
            out.push(format!("{}/{} does not open with a `//!` doc", f.krate.dir(), f.rel));
        }
    }
    out
}

/// Files that are wiring: flags mapped to the host's parts, no loop of
/// their own, so no function in them is over [`WIRING_FN_LINES`] lines.
const WIRING: &[(Krate, &str)] = &[(Krate::App, "cli/run.rs"), (Krate::App, "cli/ros/")];
const WIRING_FN_LINES: usize = 80;

/// Every function (free or in an `impl`) of a file: its name, first line
/// and number of lines.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    struct Fns(Vec<(String, usize, usize)>);
    impl Fns {
        fn add(&mut self, name: &syn::Ident, sig: &syn::Signature, block: &syn::Block) {
            let start = sig.fn_token.span.start().line;
            let end = block.brace_token.span.close().end().line;
            self.0.push((name.to_string(), start, end + 1 - start));
        }
    }
    impl<'ast> Visit<'ast> for Fns {
        fn visit_trait_item_fn(&mut self, f: &'ast syn::TraitItemFn) {
            if let Some(block) = &f.default {
                self.add(&f.sig.ident, &f.sig, block);
            }
            visit::visit_trait_item_fn(self, f);
        }
        fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
            self.add(&f.sig.ident, &f.sig, &f.block);
            visit::visit_item_fn(self, f);
        }
        fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
            self.add(&f.sig.ident, &f.sig, &f.block);
            visit::visit_impl_item_fn(self, f);
        }
    }
    let Ok(file) = syn::parse_file(text) else {
        return Vec::new();
    };
    let mut fns = Fns(Vec::new());
    fns.visit_file(&file);
    fns.0
}

/// The longest a function may be anywhere.
const FN_LINES: usize = 100;

/// The functions over [`FN_LINES`] that are still to be split: a list that
/// only shrinks (one that is no longer long must leave it).
const LONG_FNS: &[(&str, &str)] = &[
    ("crates/appraise-core/src/engine/motives.rs", "step"),
    ("crates/appraise-core/src/resolve/arousal.rs", "model"),
    ("src/cli/fit.rs", "run"),
    ("src/cli/test.rs", "one"),
    ("src/explain/build.rs", "explanation"),
    ("src/fit/spec.rs", "load"),
    ("src/plot/disk.rs", "circumplex"),
    ("src/ros/map.rs", "load"),
    ("src/scenario/expectations.rs", "expect"),
    ("src/scenario/resolve.rs", "timeline"),
    ("python/src/columns.rs", "of_records"),
    ("src/ros/dds/params.rs", "serve"),
];

/// Functions over the wiring limit in wiring files, over [`FN_LINES`]
/// elsewhere (unless listed in [`LONG_FNS`]), and listed ones that are no
/// longer long.
fn violations_of_wiring(files: &[Source]) -> Vec<String> {
    let mut out = Vec::new();
    let mut listed_long = BTreeSet::new();
    for f in files {
        let place = format!("{}/{}", f.krate.dir(), f.rel);
        let wiring = under(f.krate, &f.rel, WIRING);
        for (name, start, n) in functions(&f.text) {
            if wiring && n > WIRING_FN_LINES {
                out.push(format!(
                    "{place}:{start}: fn `{name}` has {n} lines; a wiring file's functions have at most {WIRING_FN_LINES}"
                ));
            } else if n > FN_LINES {
                if LONG_FNS.contains(&(place.as_str(), name.as_str())) {
                    listed_long.insert((place.clone(), name.clone()));
                } else {
                    out.push(format!(
                        "{place}:{start}: fn `{name}` has {n} lines; split it (at most {FN_LINES})"
                    ));
                }
            }
        }
    }
    for (place, name) in LONG_FNS {
        let here = files.iter().any(|f| format!("{}/{}", f.krate.dir(), f.rel) == *place);
        if here && !listed_long.contains(&(place.to_string(), name.to_string())) {
            out.push(format!(
                "{place}: fn `{name}` is no longer over {FN_LINES} lines (or gone): take it off LONG_FNS"
            ));
        }
    }
    out
}

/// Imports left out of the cycle checks, each a pair that cannot be
/// parted: Python's `Agent` hands out the iterator `Run` (`iter_run`),
/// which drives that agent (PyO3 keeps a class's methods in one block).
const CYCLE_EDGES: &[(Krate, &str, &str)] = &[(Krate::Py, "stream", "agent")];

/// Every violation of every rule in these files.
fn all_violations(files: &[Source]) -> Vec<String> {
    let mut out = violations_of_rules(files);
    out.extend(violations_of_shape(files));
    out.extend(violations_of_wiring(files));
    let allowed = |mut graph: BTreeMap<(Krate, String), BTreeSet<String>>| {
        for (krate, from, to) in CYCLE_EDGES {
            if let Some(deps) = graph.get_mut(&(*krate, from.to_string())) {
                deps.remove(*to);
            }
        }
        graph
    };
    if let Some(c) = cycle(&allowed(module_graph(files))) {
        out.push(format!("import cycle between top-level modules: {}", c.join(" -> ")));
    }
    if let Some(c) = cycle(&allowed(file_graph(files))) {
        out.push(format!("import cycle between files: {}", c.join(" -> ")));
    }
    out
}

/// An out-of-line `#[cfg(test)]` module is skipped as an inline one is,
/// and only that: a plain `mod` stays checked.
#[test]
fn out_of_line_test_modules_are_test_items() {
    let text = "//! x\n#[cfg(test)]\nmod tests;\nmod wire;\n";
    assert_eq!(test_module_files("cli/drive/mod.rs", text), ["cli/drive/tests.rs"]);
    assert_eq!(test_module_files("cli/run.rs", text), ["cli/run/tests.rs"]);
    assert_eq!(test_module_files("lib.rs", text), ["tests.rs"]);
    assert_eq!(test_module_files("cli/xmod.rs", text), ["cli/xmod/tests.rs"]);
    assert!(test_module_files("cli/run.rs", "//! x\nmod tests;\n").is_empty());
    assert!(
        sources().iter().all(|s| s.rel != "cli/drive/tests.rs"),
        "cli/drive/tests.rs is a #[cfg(test)] module"
    );
    assert!(sources().iter().any(|s| s.rel == "cli/drive/lines.rs"));
}

#[test]
fn the_tree_holds_every_rule() {
    let violations = all_violations(&sources());
    assert!(violations.is_empty(), "\n{}\n", violations.join("\n"));
}

/// A small tree that keeps every rule, to plant one violation into.
fn clean_tree() -> Vec<Source> {
    let file = |krate, rel: &str, text: &str| Source {
        krate,
        rel: rel.into(),
        text: text.into(),
    };
    vec![
        file(
            Krate::Core,
            "engine/mod.rs",
            "//! The tick.\nuse crate::model::Model;\npub fn tick(_: &Model) {}\n",
        ),
        file(Krate::Core, "model/mod.rs", "//! The model.\npub struct Model;\n"),
        file(
            Krate::Core,
            "files.rs",
            "//! Reads.\npub fn read() { let _ = std::fs::read(\"x\"); }\n",
        ),
        file(
            Krate::App,
            "cli/mod.rs",
            "//! The CLI.\npub fn main() { println!(\"hi\"); }\n",
        ),
    ]
}

#[test]
fn each_rule_catches_a_planted_violation() {
    assert_eq!(
        all_violations(&clean_tree()),
        Vec::<String>::new(),
        "the clean tree is clean"
    );
    let plants: &[(&str, Krate, &str, &str, &str)] = &[
        (
            "std::fs in the engine",
            Krate::Core,
            "engine/read.rs",
            "//! x\nfn f() { let _ = std::fs::read_to_string(\"p\"); }\n",
            "engine/read.rs:2: `std::fs::read_to_string`: the file system",
        ),
        (
            "an imported File in the engine",
            Krate::Core,
            "engine/read.rs",
            "//! x\nuse std::fs::File;\nfn f() { let _ = File::open(\"p\"); }\n",
            "engine/read.rs:2: `std::fs::File`: the file system",
        ),
        (
            "a Path query in the profile",
            Krate::Core,
            "profile/mod.rs",
            "//! x\nfn f(p: &std::path::Path) -> bool { p.is_dir() }\n",
            "profile/mod.rs:2: `.is_dir()`: the file system",
        ),
        (
            "Instant::now() in the model",
            Krate::Core,
            "model/clock.rs",
            "//! x\nuse std::time::Instant;\nfn f() { let _ = Instant::now(); }\n",
            "model/clock.rs:3: `std::time::Instant::now`: the clock",
        ),
        (
            "println! in the engine",
            Krate::Core,
            "engine/say.rs",
            "//! x\nfn f() { println!(\"{}\", 1); }\n",
            "engine/say.rs:2: `println!`: terminals",
        ),
        (
            "stderr through an imported io in serve",
            Krate::App,
            "serve/x.rs",
            "//! x\nuse std::io::{self, Write};\nfn f() { let _ = writeln!(io::stderr(), \"x\"); }\n",
            "serve/x.rs:3: `std::io::stderr`: terminals",
        ),
        (
            "std::fs after a #[cfg(test)] module in an engine file",
            Krate::Core,
            "engine/late.rs",
            "//! x\n#[cfg(test)]\nmod tests {\n    fn t() { let _ = std::fs::read(\"p\"); }\n}\nfn f() { let _ = std::fs::read(\"q\"); }\n",
            "engine/late.rs:6: `std::fs::read`: the file system",
        ),
        (
            "an engine use of the CLI",
            Krate::Core,
            "engine/cli.rs",
            "//! x\nuse crate::cli::run;\n",
            "engine/cli.rs:2: `crate::cli::run`: the core names nothing",
        ),
        (
            "the core naming the app crate",
            Krate::Core,
            "engine/app.rs",
            "//! x\nfn f() { appraise::cli::main(); }\n",
            "engine/app.rs:2: `appraise::cli::main`: the core names nothing",
        ),
        (
            "the engine reaching the resolver through super",
            Krate::Core,
            "engine/deep.rs",
            "//! x\nuse super::super::resolve::Folder;\n",
            "engine/deep.rs:2: `crate::resolve::Folder`: `model` and `engine` know neither",
        ),
        (
            "serde_json in the engine",
            Krate::Core,
            "engine/json.rs",
            "//! x\nfn f() -> String { serde_json::to_string(&1).unwrap() }\n",
            "engine/json.rs:2: `serde_json::to_string`: JSON is a wire format",
        ),
        (
            "an escape sequence outside the CLI",
            Krate::App,
            "explain/x.rs",
            "//! x\nconst RED: &str = \"\\x1b[31m\";\n",
            "explain/x.rs:2: `\"\\x1b\"`: terminals",
        ),
        (
            "a file over 500 lines",
            Krate::Core,
            "engine/long.rs",
            &format!("//! x\n{}", "fn f() {}\n".repeat(500)),
            "engine/long.rs has 501 lines",
        ),
        (
            "a long function in cli/run.rs",
            Krate::App,
            "cli/run.rs",
            &format!("//! x\nfn run() {{\n{}}}\n", "    let _ = 1;\n".repeat(80)),
            "cli/run.rs:2: fn `run` has 82 lines",
        ),
        (
            "a file without a //! doc",
            Krate::Core,
            "engine/bare.rs",
            "fn f() {}\n",
            "engine/bare.rs does not open with a `//!` doc",
        ),
        (
            "std::fs in Python's crate outside Agent.run",
            Krate::Py,
            "tick.rs",
            "//! x\nfn f() { let _ = std::fs::read(\"p\"); }\n",
            "python/src/tick.rs:2: `std::fs::read`: the file system",
        ),
        (
            "println! in Python's crate",
            Krate::Py,
            "agent.rs",
            "//! x\nfn f() { println!(\"x\"); }\n",
            "python/src/agent.rs:2: `println!`: terminals",
        ),
        (
            "std::fs inside a macro_rules! body",
            Krate::Core,
            "engine/mac.rs",
            "//! x\nmacro_rules! read { ($p:expr) => { std::fs::read($p) }; }\n",
            "engine/mac.rs:2: `std::fs::read`: the file system",
        ),
        (
            "a method call on the file system inside a macro_rules! body",
            Krate::Core,
            "model/mac.rs",
            "//! x\nmacro_rules! there { ($p:expr) => { $p.exists() }; }\n",
            "model/mac.rs:2: `.exists()`: the file system",
        ),
        (
            "quick_xml outside output",
            Krate::Core,
            "engine/xml.rs",
            "//! x\nuse quick_xml::Writer;\n",
            "engine/xml.rs:2: `quick_xml::Writer`: XML is a wire format",
        ),
        (
            "JSON written as text",
            Krate::App,
            "serve/reply.rs",
            "//! x\nfn f(id: &str) -> String { format!(\"{{\\\"agent\\\": \\\"{id}\\\"}}\") }\n",
            "serve/reply.rs:2: `JSON written as text`",
        ),
        (
            "JSON written as a byte string",
            Krate::Core,
            "engine/bytes.rs",
            "//! x\nconst BODY: &[u8] = b\"{\\\"error\\\": 1}\";\n",
            "engine/bytes.rs:2: `JSON written as text`",
        ),
        (
            "a listed long function that is long no more",
            Krate::App,
            "cli/fit.rs",
            "//! x\nfn run() {}\n",
            "src/cli/fit.rs: fn `run` is no longer over 100 lines",
        ),
        (
            "a file-level cycle inside one module",
            Krate::Core,
            "engine/a.rs",
            "//! x\nuse super::b::B;\npub struct A;\n",
            "import cycle between files: engine::a -> engine::b -> engine::a",
        ),
        (
            "a function over 100 lines",
            Krate::App,
            "explain/long.rs",
            &format!("//! x\nfn long() {{\n{}}}\n", "    let _ = 1;\n".repeat(100)),
            "explain/long.rs:2: fn `long` has 102 lines; split it (at most 100)",
        ),
        (
            "an import cycle (model -> engine -> model)",
            Krate::Core,
            "model/back.rs",
            "//! x\nuse crate::engine::tick;\n",
            "import cycle between top-level modules: engine -> model -> engine",
        ),
    ];
    for (name, krate, rel, text, expected) in plants {
        let mut tree = clean_tree();
        // The other half of the planted file cycle.
        tree.push(Source {
            krate: Krate::Core,
            rel: "engine/b.rs".into(),
            text: "//! y\nuse super::a::A;\npub struct B;\n".into(),
        });
        tree.push(Source {
            krate: *krate,
            rel: (*rel).into(),
            text: (*text).into(),
        });
        let found = all_violations(&tree);
        assert!(
            found.iter().any(|v| v.contains(expected)),
            "planted {name}: expected a violation containing {expected:?}, got {found:#?}"
        );
    }
}

#[test]
fn the_leaves_import_nothing_of_the_crate() {
    let graph = module_graph(&sources());
    let deps = |m: &str| graph.get(&(Krate::Core, m.to_string())).cloned().unwrap_or_default();
    for leaf in ["vocab", "source", "hash"] {
        assert!(deps(leaf).is_empty(), "`{leaf}` imports {:?}", deps(leaf));
    }
    // The engine runs on the model alone (and the leaves).
    let engine = deps("engine");
    assert!(
        engine.iter().all(|m| ["model", "vocab", "hash"].contains(&m.as_str())),
        "engine imports {engine:?}"
    );
}

/// `cargo tree -p appraise-core -e normal`: the crates an embedder builds.
#[test]
fn the_core_stays_within_its_crate_budget() {
    let out = std::process::Command::new(env!("CARGO"))
        .args([
            "tree",
            "-p",
            "appraise-core",
            "-e",
            "normal",
            "--prefix",
            "none",
            "--offline",
            "--locked",
        ])
        .current_dir(ROOT)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let crates: BTreeSet<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .collect();
    assert!(
        crates.len() <= 50,
        "appraise-core pulls {} crates (at most 50): {crates:?}",
        crates.len()
    );
    for heavy in [
        "clap",
        "axum",
        "tokio",
        "lsp-types",
        "plotters",
        "notify",
        "zenoh",
        "nalgebra",
    ] {
        assert!(!crates.contains(heavy), "appraise-core depends on {heavy}");
    }
}

#[test]
fn nothing_points_at_documents_outside_the_repository() {
    let mut texts: Vec<(String, String)> = sources()
        .into_iter()
        .map(|f| (format!("{}/{}", f.krate.dir(), f.rel), f.text))
        .collect();
    for f in [
        "README.md",
        "ARCHITECTURE.md",
        "crates/appraise-core/grammar/motive.pest",
    ] {
        texts.push((f.to_string(), std::fs::read_to_string(Path::new(ROOT).join(f)).unwrap()));
    }
    // The book's chapters too.
    for entry in std::fs::read_dir(Path::new(ROOT).join("docs/src")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            let rel = path.strip_prefix(ROOT).unwrap().display().to_string();
            texts.push((rel, std::fs::read_to_string(&path).unwrap()));
        }
    }
    for (rel, text) in texts {
        for (n, line) in text.lines().enumerate() {
            assert!(
                !line.contains("SPEC"),
                "{rel}:{}: mentions SPEC, which is not part of the repository",
                n + 1
            );
        }
    }
}

/// The paths in the first column of ARCHITECTURE.md's codemap that do not
/// exist under `root`, and the module folders (a folder of `.rs` files
/// right under a crate's `src/`) that have no row: the document and the
/// tree change together.
fn codemap_problems(doc: &str, root: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    let mut rows = BTreeSet::new();
    for (n, line) in doc.lines().enumerate() {
        let Some(cell) = line.strip_prefix("| `").and_then(|l| l.split(" |").next()) else {
            continue;
        };
        let cell = format!("`{cell}");
        for path in cell.split('`').skip(1).step_by(2).flat_map(str::split_whitespace) {
            if !root.join(path).exists() {
                problems.push(format!("ARCHITECTURE.md:{}: `{path}` does not exist", n + 1));
            }
            rows.insert(path.trim_end_matches('/').to_string());
        }
    }
    for src in ["src", "crates/appraise-core/src", "python/src"] {
        let Ok(entries) = std::fs::read_dir(root.join(src)) else {
            continue;
        };
        for entry in entries.flatten() {
            let dir = entry.path();
            let has_rust = std::fs::read_dir(&dir)
                .map(|d| d.flatten().any(|f| f.path().extension().is_some_and(|e| e == "rs")))
                .unwrap_or(false);
            let rel = format!("{src}/{}", entry.file_name().to_string_lossy());
            if dir.is_dir() && has_rust && !rows.contains(&rel) {
                problems.push(format!(
                    "ARCHITECTURE.md: the module folder `{rel}/` has no row in the codemap"
                ));
            }
        }
    }
    problems
}

#[test]
fn the_codemap_names_what_exists_and_every_module_folder() {
    let doc = std::fs::read_to_string(Path::new(ROOT).join("ARCHITECTURE.md")).unwrap();
    assert_eq!(codemap_problems(&doc, Path::new(ROOT)), Vec::<String>::new());
    // A stale path and a missing row are caught.
    let stale = doc.replace("| `src/host.rs` |", "| `src/hosts.rs` |");
    assert!(
        codemap_problems(&stale, Path::new(ROOT))
            .iter()
            .any(|p| p.contains("`src/hosts.rs` does not exist")),
        "a stale path passes"
    );
    let rowless = doc.replace("| `src/plot/` |", "| plots |");
    assert!(
        codemap_problems(&rowless, Path::new(ROOT))
            .iter()
            .any(|p| p.contains("`src/plot/` has no row")),
        "a module folder without a row passes"
    );
}
