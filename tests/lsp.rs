//! `appraise lsp` end to end: the binary driven over stdio with framed
//! JSON-RPC, as an editor drives it, on a copy of the default profile.
#![cfg(feature = "lsp")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use serde_json::{Value, json};

struct Client {
    child: Child,
    stdin: ChildStdin,
    messages: mpsc::Receiver<Value>,
    next_id: u64,
}

fn read_message(out: &mut BufReader<ChildStdout>) -> Option<Value> {
    let mut length = 0usize;
    loop {
        let mut line = String::new();
        if out.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(n) = line.strip_prefix("Content-Length: ") {
            length = n.parse().ok()?;
        }
    }
    let mut body = vec![0; length];
    out.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_appraise"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let (tx, messages) = mpsc::channel();
        std::thread::spawn(move || {
            while let Some(m) = read_message(&mut stdout) {
                if tx.send(m).is_err() {
                    return;
                }
            }
        });
        Client {
            child,
            stdin,
            messages,
            next_id: 1,
        }
    }

    fn send(&mut self, v: &Value) {
        let body = v.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(&json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// A request's result (or error), other messages set aside.
    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(&json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        loop {
            let m = self.messages.recv_timeout(Duration::from_secs(20)).expect("a response");
            if m["id"] == json!(id) {
                return if m.get("error").is_some() {
                    json!({"error": m["error"]})
                } else {
                    m["result"].clone()
                };
            }
        }
    }

    /// The next diagnostics published for a file.
    fn diagnostics(&mut self, uri: &str) -> Vec<Value> {
        loop {
            let m = self
                .messages
                .recv_timeout(Duration::from_secs(20))
                .expect("diagnostics");
            if m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri {
                return m["params"]["diagnostics"].as_array().unwrap().clone();
            }
        }
    }
}

fn uri(path: &std::path::Path) -> String {
    format!("file://{}", path.display())
}

fn at(line: u64, character: u64) -> Value {
    json!({"line": line, "character": character})
}

#[test]
fn an_editor_session() {
    let dir = common::paper_copy();
    let root = dir.path().canonicalize().unwrap();
    let interact_path = root.join("motives/interact.motive");
    let interact = uri(&interact_path);
    let hierarchy = uri(&root.join("motives/hierarchy.motive"));
    let original = std::fs::read_to_string(&interact_path).unwrap();

    let mut c = Client::start();
    let init = c.request(
        "initialize",
        json!({"capabilities": {"general": {"positionEncodings": ["utf-16"]}}}),
    );
    assert_eq!(init["capabilities"]["positionEncoding"], "utf-16");
    assert_eq!(init["serverInfo"]["name"], "appraise");
    c.notify("initialized", json!({}));

    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": interact, "languageId": "motive", "version": 1, "text": original}}),
    );
    assert_eq!(
        c.diagnostics(&interact),
        Vec::<Value>::new(),
        "the shipped motive is clean"
    );

    // Misspell `looking`: underlined at once, with the did-you-mean and a fix.
    let broken = original.replace("looking == forward", "lookin == forward");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": interact, "version": 2}, "contentChanges": [{"text": broken}]}),
    );
    let d = c.diagnostics(&interact);
    assert_eq!(d.len(), 1, "{d:#?}");
    let line = broken.lines().position(|l| l.contains("lookin ==")).unwrap() as u64;
    let col = broken.lines().nth(line as usize).unwrap().find("lookin").unwrap() as u64;
    assert_eq!(d[0]["range"], json!({"start": at(line, col), "end": at(line, col + 6)}));
    assert!(
        d[0]["message"].as_str().unwrap().contains("looking"),
        "{}",
        d[0]["message"]
    );
    assert_eq!(d[0]["source"], "appraise");
    let actions = c.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": interact}, "range": d[0]["range"], "context": {"diagnostics": [d[0]]}}),
    );
    assert_eq!(actions[0]["title"], "replace `lookin` with `looking`");
    assert_eq!(actions[0]["edit"]["changes"][&interact][0]["newText"], "looking");

    // And back: clean again.
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": interact, "version": 3}, "contentChanges": [{"text": original}]}),
    );
    assert_eq!(c.diagnostics(&interact), Vec::<Value>::new());

    // An edit in a table re-checks the motives that use it: without the
    // symbol `forward`, interact.motive's condition is wrong.
    let percepts_path = root.join("emotions/percepts.toml");
    let percepts = uri(&percepts_path);
    let table = std::fs::read_to_string(&percepts_path).unwrap();
    let edited = table.replace(
        r#"values = ["forward", "away", "down", "back"]"#,
        r#"values = ["ahead", "away", "down", "back"]"#,
    );
    assert_ne!(edited, table);
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": percepts, "languageId": "toml", "version": 1, "text": edited}}),
    );
    let d = loop {
        let d = c.diagnostics(&interact);
        if !d.is_empty() {
            break d;
        }
    };
    assert!(d[0]["message"].as_str().unwrap().contains("forward"), "{d:#?}");
    c.notify("textDocument/didClose", json!({"textDocument": {"uri": percepts}}));
    let d = loop {
        let d = c.diagnostics(&interact);
        if d.is_empty() {
            break d;
        }
    };
    assert!(d.is_empty());

    // Hover: a channel, a property, a motive.
    let line = original.lines().position(|l| l.contains("looking ==")).unwrap() as u64;
    let col = original.lines().nth(line as usize).unwrap().find("looking").unwrap() as u64;
    let hover = c.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": interact}, "position": at(line, col + 2)}),
    );
    let shown = hover["contents"]["value"].as_str().unwrap();
    assert!(
        shown.contains("**channel looking**: symbol") && shown.contains("`forward`"),
        "{shown}"
    );
    let hover = c.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": interact}, "position": at(line, 5)}),
    );
    assert!(
        hover["contents"]["value"]
            .as_str()
            .unwrap()
            .starts_with("**satisfying**"),
        "{hover}"
    );
    let name_line = original.lines().position(|l| l.starts_with("motive Interact")).unwrap() as u64;
    let hover = c.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": interact}, "position": at(name_line, 9)}),
    );
    assert!(
        hover["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("**motive Interact** — priority 5 of 6, in group `Social`"),
        "{hover}"
    );

    // Completion after `looking == `: the channel's symbols.
    let typed = original.replace("looking == forward", "looking == ");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": interact, "version": 4}, "contentChanges": [{"text": typed}]}),
    );
    let end = typed.lines().nth(line as usize).unwrap().len() as u64;
    let items = c.request(
        "textDocument/completion",
        json!({"textDocument": {"uri": interact}, "position": at(line, end)}),
    );
    let labels: Vec<&str> = items
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["forward", "away", "down", "back"]);
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": interact, "version": 5}, "contentChanges": [{"text": original}]}),
    );

    // Go to the definition of `Interact` from the hierarchy.
    let h_text = std::fs::read_to_string(root.join("motives/hierarchy.motive")).unwrap();
    let h_line = h_text.lines().position(|l| l.contains("Interact")).unwrap() as u64;
    let h_col = h_text.lines().nth(h_line as usize).unwrap().find("Interact").unwrap() as u64;
    let def = c.request(
        "textDocument/definition",
        json!({"textDocument": {"uri": hierarchy}, "position": at(h_line, h_col + 1)}),
    );
    assert_eq!(def["uri"], interact);
    assert_eq!(def["range"]["start"], at(name_line, 7));

    // References and rename across files.
    let refs = c.request(
        "textDocument/references",
        json!({"textDocument": {"uri": hierarchy}, "position": at(h_line, h_col), "context": {"includeDeclaration": true}}),
    );
    let files: Vec<&str> = refs
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["uri"].as_str().unwrap())
        .collect();
    assert!(
        files.contains(&interact.as_str()) && files.contains(&hierarchy.as_str()),
        "{files:?}"
    );
    let edit = c.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": hierarchy}, "position": at(h_line, h_col), "newName": "Converse"}),
    );
    let changed: Vec<&String> = edit["changes"].as_object().unwrap().keys().collect();
    assert!(
        changed.iter().any(|u| u.ends_with("motives/interact.motive")),
        "{changed:?}"
    );
    assert!(
        changed.iter().any(|u| u.ends_with("motives/hierarchy.motive")),
        "{changed:?}"
    );
    let tables: Vec<&&String> = changed.iter().filter(|u| u.ends_with(".toml")).collect();
    assert_eq!(
        tables.len(),
        1,
        "only the behaviour table that names the motive: {changed:?}"
    );
    assert!(tables[0].ends_with("behaviours/motives.toml"), "{tables:?}");
    let toml_text = std::fs::read_to_string(root.join("behaviours/motives.toml")).unwrap();
    for e in edit["changes"][tables[0].as_str()].as_array().unwrap() {
        assert_eq!(e["newText"], "Converse");
        let line = toml_text
            .lines()
            .nth(e["range"]["start"]["line"].as_u64().unwrap() as usize)
            .unwrap();
        assert_eq!(
            line.trim(),
            r#"motive = "Interact""#,
            "a rename edits only motive = \"…\" lines"
        );
    }
    let refused = c.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": hierarchy}, "position": at(h_line, h_col), "newName": "Greeting"}),
    );
    assert!(
        refused["error"]["message"].as_str().unwrap().contains("taken"),
        "{refused}"
    );

    // The outline and formatting.
    let symbols = c.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": interact}}),
    );
    assert_eq!(symbols[0]["name"], "Interact");
    assert_eq!(symbols[0]["children"].as_array().unwrap().len(), 7);
    let mangled = original.replace("    satisfying  looking == forward", "satisfying     looking==forward");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": interact, "version": 6}, "contentChanges": [{"text": mangled}]}),
    );
    let edits = c.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": interact}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(edits[0]["newText"], original.as_str());

    // Anything else is an error answer, not the end of the server.
    let unknown = c.request("workspace/frobnicate", json!({}));
    assert!(unknown["error"]["message"].as_str().unwrap().contains("not supported"));
    let bad = c.request("textDocument/hover", json!({"nonsense": true}));
    assert!(bad["error"].is_object());
    let hover = c.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": interact}, "position": at(9999, 9999)}),
    );
    assert!(hover.is_null(), "past the end there is nothing to show: {hover}");

    let shutdown = c.request("shutdown", Value::Null);
    assert!(shutdown.is_null());
    c.notify("exit", Value::Null);
    drop(c.stdin);
    let status = c.child.wait().unwrap();
    assert!(status.success(), "{status}");
}

/// A quick fix in a TOML table replaces the name inside the quotes (the
/// range `check --format json` gives), so the file stays valid TOML.
#[test]
fn a_quick_fix_in_a_table_keeps_the_quotes() {
    let dir = common::profile_copy();
    let root = dir.path().canonicalize().unwrap();
    let path = root.join("emotions/percepts.toml");
    let percepts = uri(&path);
    let table = std::fs::read_to_string(&path).unwrap();
    let broken = table.replacen(r#"type = "symbol""#, r#"type = "symbl""#, 1);
    let mut c = Client::start();
    c.request("initialize", json!({"capabilities": {}}));
    c.notify("initialized", json!({}));
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": percepts, "languageId": "toml", "version": 1, "text": broken}}),
    );
    let d = c.diagnostics(&percepts);
    assert!(!d.is_empty(), "the misspelt type is reported");
    let actions = c.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": percepts}, "range": d[0]["range"], "context": {"diagnostics": [d[0]]}}),
    );
    let edit = &actions[0]["edit"]["changes"][&percepts][0];
    assert_eq!(edit["newText"], "symbol", "{actions:#}");
    // Apply the edit (UTF-16 positions on an ASCII line are byte columns).
    let line = edit["range"]["start"]["line"].as_u64().unwrap() as usize;
    let (from, to) = (
        edit["range"]["start"]["character"].as_u64().unwrap() as usize,
        edit["range"]["end"]["character"].as_u64().unwrap() as usize,
    );
    let text = broken.lines().nth(line).unwrap();
    let fixed = format!("{}symbol{}", &text[..from], &text[to..]);
    assert_eq!(fixed, r#"type = "symbol""#);
    let shutdown = c.request("shutdown", Value::Null);
    assert!(shutdown.is_null());
    c.notify("exit", Value::Null);
}

/// The mood's file, new in an editor (not yet saved): its problems are
/// reported in it as you type, and a behaviour's misspelt mood gets a
/// quick fix.
#[test]
fn the_moods_file_is_checked_as_you_type() {
    let dir = common::profile_copy();
    let root = dir.path().canonicalize().unwrap();
    let mood = uri(&root.join("emotions/mood.toml"));
    let moods = uri(&root.join("behaviours/moods.toml"));
    let mut c = Client::start();
    c.request("initialize", json!({"capabilities": {}}));
    c.notify("initialized", json!({}));
    let text = "[mood]\npull = \"30 s\"\nhalf_life = \"2min\"\n";
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": mood, "languageId": "toml", "version": 1, "text": text}}),
    );
    let d = c.diagnostics(&mood);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0]["code"], "E0123");
    assert_eq!(d[0]["range"]["start"], json!({"line": 1, "character": 7}));
    let behaviour = "[[behaviour]]\nemotion = \"happy\"\nmood = \"negativ\"\ncandidates = [{ speech = \"Hm.\" }]\n";
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": moods, "languageId": "toml", "version": 1, "text": behaviour}}),
    );
    let d = c.diagnostics(&moods);
    let unknown = d
        .iter()
        .find(|d| d["code"] == "E0100")
        .unwrap_or_else(|| panic!("{d:#?}"));
    let actions = c.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": moods}, "range": unknown["range"], "context": {"diagnostics": [unknown]}}),
    );
    assert_eq!(
        actions[0]["edit"]["changes"][&moods][0]["newText"], "negative",
        "{actions:#}"
    );
    c.request("shutdown", Value::Null);
    c.notify("exit", Value::Null);
}

/// Renaming a motive renames it in the profile's scenarios too (`winner`,
/// `motive`, inline or not), and nothing in comments; a word in a comment
/// names nothing to rename or hover.
#[test]
fn a_rename_reaches_the_scenarios_and_leaves_comments_alone() {
    let dir = common::profile_copy();
    let root = dir.path().canonicalize().unwrap();
    std::fs::create_dir_all(root.join("tests/scenarios")).unwrap();
    let scenario = root.join("tests/scenarios/s.toml");
    let text = "# Interact wins here\n[[expect]]\nat = 1.0\nwinner = \"Interact\"\naction = { emotion = \"happy\", motive = \"Interact\" }\nspeech = \"Interact\"\n";
    std::fs::write(&scenario, text).unwrap();
    let interact = root.join("motives/interact.motive");
    let motive_text = std::fs::read_to_string(&interact).unwrap();
    let mut c = Client::start();
    c.request("initialize", json!({"capabilities": {}}));
    c.notify("initialized", json!({}));
    let motive_uri = uri(&interact);
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": motive_uri, "languageId": "motive", "version": 1, "text": motive_text}}),
    );
    let (line, col) = motive_text
        .lines()
        .enumerate()
        .find_map(|(i, l)| l.find("motive Interact").map(|c| (i as u64, c as u64 + 8)))
        .unwrap();
    let edit = c.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": motive_uri}, "position": at(line, col), "newName": "Engage"}),
    );
    let edits = edit["changes"][uri(&scenario)]
        .as_array()
        .unwrap_or_else(|| panic!("{edit:#}"));
    let lines: Vec<u64> = edits
        .iter()
        .map(|e| e["range"]["start"]["line"].as_u64().unwrap())
        .collect();
    assert_eq!(
        lines,
        [3, 4],
        "winner and the action's motive, not the comment or the speech: {edits:#?}"
    );
    // A word in a comment is no name.
    let comment = "// Interact is the conversation\n";
    let with_comment = format!("{comment}{motive_text}");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": motive_uri, "version": 2}, "contentChanges": [{"text": with_comment}]}),
    );
    let hover = c.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": motive_uri}, "position": at(0, 5)}),
    );
    assert!(hover.is_null(), "a hover in a comment: {hover}");
    c.request("shutdown", Value::Null);
    c.notify("exit", Value::Null);
}

/// The answers an editor gets, pinned whole (one snapshot, the temporary
/// profile's path written `<root>`): initialize's capabilities, hover,
/// completion, definition, references, outline, formatting, a quick fix
/// and a rename, on the paper's `interact.motive`.
#[test]
fn the_answers_are_pinned_whole() {
    let dir = common::paper_copy();
    let root = dir.path().canonicalize().unwrap();
    let interact = uri(&root.join("motives/interact.motive"));
    let text = std::fs::read_to_string(root.join("motives/interact.motive")).unwrap();
    let place = |needle: &str, offset: u64| {
        let line = text.lines().position(|l| l.contains(needle)).unwrap();
        let col = text.lines().nth(line).unwrap().find(needle).unwrap() as u64;
        at(line as u64, col + offset)
    };
    let doc = json!({"uri": interact});
    let mut c = Client::start();
    let mut answers = serde_json::Map::new();
    let init = c.request("initialize", json!({"capabilities": {}}));
    answers.insert("initialize".into(), init);
    c.notify("initialized", json!({}));
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": interact, "languageId": "motive", "version": 1, "text": text}}),
    );
    assert_eq!(c.diagnostics(&interact), Vec::<Value>::new());
    let on = |p: Value| json!({"textDocument": doc, "position": p});
    let asks = [
        ("hover", "textDocument/hover", on(place("human_present", 2))),
        ("completion", "textDocument/completion", on(place("forward", 0))),
        ("definition", "textDocument/definition", on(place("looking", 1))),
        (
            "references",
            "textDocument/references",
            json!({"textDocument": doc, "position": place("looking", 1), "context": {"includeDeclaration": true}}),
        ),
        (
            "documentSymbol",
            "textDocument/documentSymbol",
            json!({"textDocument": doc}),
        ),
        (
            "formatting",
            "textDocument/formatting",
            json!({"textDocument": doc, "options": {"tabSize": 4, "insertSpaces": true}}),
        ),
        (
            "rename",
            "textDocument/rename",
            json!({"textDocument": doc, "position": place("motive Interact", 8), "newName": "Converse"}),
        ),
    ];
    for (name, method, params) in asks {
        answers.insert(name.into(), c.request(method, params));
    }
    // A misspelling's diagnostic and its quick fix.
    let broken = text.replace("looking == forward", "lookin == forward");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": interact, "version": 2}, "contentChanges": [{"text": broken}]}),
    );
    let d = c.diagnostics(&interact);
    answers.insert("publishDiagnostics".into(), json!(d));
    let fix = c.request(
        "textDocument/codeAction",
        json!({"textDocument": doc, "range": d[0]["range"], "context": {"diagnostics": [d[0]]}}),
    );
    answers.insert("codeAction".into(), fix);
    let _ = c.request("shutdown", Value::Null);
    c.notify("exit", Value::Null);
    let _ = c.child.wait();
    let pinned = serde_json::to_string_pretty(&Value::Object(answers))
        .unwrap()
        .replace(&format!("file://{}", root.display()), "file://<root>");
    insta::assert_snapshot!("lsp_answers", pinned);
}
