//! The architecture as ARCHITECTURE.md states it, checked on the source
//! (in the spirit of rust-analyzer's tidy tests): which module may know
//! which outside thing, the layering of the top-level modules, file sizes,
//! and no pointer to a document outside the repository. A violation names
//! the file and line.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)] // tests may panic

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Every `.rs` file under `src/`, as (path relative to `src/`, text).
fn sources() -> Vec<(String, String)> {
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
    let src = Path::new(ROOT).join("src");
    let mut paths = Vec::new();
    walk(&src, &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let rel = p.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
            (rel, std::fs::read_to_string(&p).unwrap())
        })
        .collect()
}

/// The top-level module a file belongs to (`engine/motives.rs` -> `engine`).
fn module_of(rel: &str) -> &str {
    rel.split('/').next().unwrap().trim_end_matches(".rs")
}

/// Code lines (comments and the `#[cfg(test)]` tail dropped), numbered.
fn code_lines(text: &str) -> Vec<(usize, &str)> {
    let end = text.find("#[cfg(test)]").unwrap_or(text.len());
    text[..end]
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split("//").next().unwrap_or("")))
        .filter(|(_, l)| !l.trim().is_empty())
        .collect()
}

/// Whether `line` uses `token` as a whole path or macro (not inside a
/// longer name: `SourceFile::` is not `File::`).
fn uses(line: &str, token: &str) -> bool {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let ends_in_ident = token.chars().next_back().is_some_and(ident);
    line.match_indices(token).any(|(i, _)| {
        let before = line[..i].chars().next_back().is_some_and(ident);
        let after = ends_in_ident && line[i + token.len()..].chars().next().is_some_and(ident);
        !before && !after
    })
}

/// A rule: these tokens only in files whose path starts with one of these.
struct Only {
    what: &'static str,
    tokens: &'static [&'static str],
    allowed: &'static [&'static str],
}

const RULES: &[Only] = &[
    Only {
        what: "terminals and standard streams are known only to `cli`",
        tokens: &[
            "println!",
            "eprintln!",
            "print!",
            "eprint!",
            "stdout()",
            "stderr()",
            "stdin()",
            "IsTerminal",
            "\\x1b[",
        ],
        allowed: &["cli/", "main.rs"],
    },
    Only {
        what: "the file system is touched only by `files` (bounded reads) and `cli`",
        tokens: &["std::fs", "fs::", "File::", "OpenOptions"],
        allowed: &["cli/", "files.rs"],
    },
    Only {
        what: "threads are started only by `cli` (the watcher, the reader), `bench` (its workers), `crowd` (its agents' workers), `fit` (its evaluators) and `serve` (the HTTP runtime)",
        tokens: &[
            "std::thread",
            "thread::spawn",
            "thread::scope",
            "tokio::runtime",
            "spawn_blocking",
        ],
        allowed: &["cli/", "bench/", "crowd.rs", "fit/", "serve/"],
    },
    Only {
        what: "HTTP is known only to `serve`",
        tokens: &["axum", "tower_http", "hyper"],
        allowed: &["serve/"],
    },
    Only {
        what: "JSON is a wire format: only `output` writes it and `input` reads frames",
        tokens: &["serde_json"],
        allowed: &["output/", "input/"],
    },
    Only {
        what: "exit codes are known only to `cli`",
        tokens: &["ExitCode", "process::exit"],
        allowed: &["cli/", "main.rs"],
    },
    Only {
        what: "pest pairs never leave `syntax`",
        tokens: &["pest::", "pest_derive"],
        allowed: &["syntax/"],
    },
];

/// Tokens never to appear under these paths.
const NEVER: &[(&str, &[&str], &[&str])] = &[(
    "`model` and `engine` know neither the syntax nor the TOML schema nor the resolver",
    &["crate::syntax", "crate::tables", "crate::resolve"],
    &["model/", "engine/"],
)];

#[test]
fn each_outside_thing_is_known_where_the_architecture_says() {
    let mut violations = Vec::new();
    for (rel, text) in sources() {
        for (what, tokens, paths) in NEVER {
            if !paths.iter().any(|p| rel.starts_with(p)) {
                continue;
            }
            for (n, line) in code_lines(&text) {
                if let Some(t) = tokens.iter().find(|t| uses(line, t)) {
                    violations.push(format!("src/{rel}:{n}: `{t}`: {what}"));
                }
            }
        }
        for rule in RULES {
            if rule.allowed.iter().any(|a| rel.starts_with(a)) {
                continue;
            }
            for (n, line) in code_lines(&text) {
                if let Some(t) = rule.tokens.iter().find(|t| uses(line, t)) {
                    violations.push(format!("src/{rel}:{n}: `{t}`: {}", rule.what));
                }
            }
        }
    }
    assert!(violations.is_empty(), "\n{}\n", violations.join("\n"));
}

/// Top-level module -> the top-level modules it names (`crate::x`).
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let files = sources();
    let modules: BTreeSet<String> = files.iter().map(|(r, _)| module_of(r).to_string()).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (rel, text) in &files {
        let from = module_of(rel).to_string();
        let deps = graph.entry(from.clone()).or_default();
        for (_, line) in code_lines(text) {
            for (i, _) in line.match_indices("crate::") {
                let rest = &line[i + "crate::".len()..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                let braced = rest.starts_with('{');
                let names: Vec<String> = if braced {
                    rest[1..rest.find('}').unwrap_or(rest.len())]
                        .split(',')
                        .map(|s| s.trim().split("::").next().unwrap_or("").to_string())
                        .collect()
                } else {
                    vec![name]
                };
                for n in names {
                    if modules.contains(&n) && n != from {
                        deps.insert(n);
                    }
                }
            }
        }
    }
    graph.remove("lib");
    graph.remove("main");
    graph
}

#[test]
fn the_top_level_modules_form_no_cycle() {
    let graph = module_graph();
    // Depth-first search; a back edge is a cycle.
    fn visit<'g>(
        m: &'g str,
        graph: &'g BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<&'g str>,
        done: &mut BTreeSet<&'g str>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| *p == m) {
            let mut cycle: Vec<String> = path[i..].iter().map(|s| s.to_string()).collect();
            cycle.push(m.to_string());
            return Some(cycle);
        }
        if !done.insert(m) {
            return None;
        }
        path.push(m);
        for d in graph.get(m).into_iter().flatten() {
            if let Some(c) = visit(d, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        None
    }
    let mut done = BTreeSet::new();
    for m in graph.keys() {
        if let Some(cycle) = visit(m, &graph, &mut Vec::new(), &mut done) {
            panic!("import cycle between top-level modules: {}", cycle.join(" -> "));
        }
    }
}

#[test]
fn the_leaves_import_nothing_of_the_crate() {
    let graph = module_graph();
    for leaf in ["vocab", "source"] {
        assert!(graph[leaf].is_empty(), "`{leaf}` imports {:?}", graph[leaf]);
    }
    // The engine runs on the model alone (and the vocabulary).
    let engine: BTreeSet<&str> = graph["engine"].iter().map(String::as_str).collect();
    assert!(
        engine.is_subset(&BTreeSet::from(["model", "vocab"])),
        "engine imports {engine:?}"
    );
}

#[test]
fn no_source_file_is_over_500_lines_and_each_says_what_it_is() {
    for (rel, text) in sources() {
        let n = text.lines().count();
        assert!(n <= 500, "src/{rel} has {n} lines; split it (at most 500)");
        assert!(text.starts_with("//!"), "src/{rel} does not open with a `//!` doc");
    }
}

#[test]
fn nothing_points_at_documents_outside_the_repository() {
    let mut texts = sources();
    for f in ["README.md", "ARCHITECTURE.md", "grammar/motive.pest"] {
        texts.push((f.to_string(), std::fs::read_to_string(Path::new(ROOT).join(f)).unwrap()));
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
