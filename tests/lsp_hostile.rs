//! Nothing a client sends stops `appraise lsp`: random documents, positions
//! past every end, parameters of the wrong shape and unknown methods all
//! get an answer, and the server still shuts down cleanly. In process,
//! over `lsp-server`'s in-memory connection.
#![cfg(feature = "lsp")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

mod common;

use std::time::Duration;

use lsp_server::{Connection, Message, Notification, Request, RequestId};
use proptest::prelude::*;
use serde_json::{Value, json};

fn start(encodings: &[&str]) -> (Connection, std::thread::JoinHandle<Result<(), String>>, Value) {
    let (server, client) = Connection::memory();
    let handle = std::thread::spawn(move || appraise::lsp::serve(server));
    let init = Request::new(
        RequestId::from(0),
        "initialize".into(),
        json!({"capabilities": {"general": {"positionEncodings": encodings}}}),
    );
    client.sender.send(Message::Request(init)).unwrap();
    let reply = loop {
        match client.receiver.recv_timeout(Duration::from_secs(10)).unwrap() {
            Message::Response(r) => break r.result.unwrap_or(Value::Null),
            _ => continue,
        }
    };
    client
        .sender
        .send(Message::Notification(Notification::new(
            "initialized".into(),
            json!({}),
        )))
        .unwrap();
    (client, handle, reply)
}

/// Send a request and wait for its response (notifications set aside).
fn ask(c: &Connection, id: i32, method: &str, params: Value) -> lsp_server::Response {
    c.sender
        .send(Message::Request(Request::new(
            RequestId::from(id),
            method.into(),
            params,
        )))
        .unwrap();
    loop {
        match c.receiver.recv_timeout(Duration::from_secs(10)).expect("an answer") {
            Message::Response(r) if r.id == RequestId::from(id) => return r,
            _ => continue,
        }
    }
}

fn stop(c: Connection, handle: std::thread::JoinHandle<Result<(), String>>) {
    let r = ask(&c, 999_999, "shutdown", Value::Null);
    assert!(r.error.is_none());
    c.sender
        .send(Message::Notification(Notification::new("exit".into(), Value::Null)))
        .unwrap();
    assert_eq!(handle.join().unwrap(), Ok(()));
}

#[test]
fn utf8_when_the_client_offers_it() {
    let (c, h, init) = start(&["utf-8", "utf-16"]);
    assert_eq!(init["capabilities"]["positionEncoding"], "utf-8");
    stop(c, h);
    let (c, h, init) = start(&[]);
    assert_eq!(init["capabilities"]["positionEncoding"], "utf-16");
    stop(c, h);
}

const METHODS: &[&str] = &[
    "textDocument/hover",
    "textDocument/completion",
    "textDocument/definition",
    "textDocument/references",
    "textDocument/rename",
    "textDocument/documentSymbol",
    "textDocument/formatting",
    "textDocument/codeAction",
    "workspace/symbol",
    "$/nonsense",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn any_request_gets_an_answer(
        text in "(motive|hierarchy|looking|==|\\{|\\}|\\(|\\)|in|é|😀|\n| |[a-z_]{1,8}|-?[0-9.]{1,4}|//){0,40}",
        requests in prop::collection::vec((0usize..10, 0u32..50, 0u32..200, any::<bool>(), "[A-Za-z_]{0,6}"), 1..12),
    ) {
        let dir = common::profile_copy();
        let root = dir.path().canonicalize().unwrap();
        let (c, h, _) = start(&["utf-16"]);
        let uri = format!("file://{}", root.join("motives/interact.motive").display());
        let open = json!({"textDocument": {"uri": uri, "languageId": "motive", "version": 1, "text": text}});
        c.sender.send(Message::Notification(Notification::new("textDocument/didOpen".into(), open))).unwrap();
        for (i, (m, line, character, well_formed, name)) in requests.into_iter().enumerate() {
            let position = json!({"line": line, "character": character});
            let params = if well_formed {
                json!({
                    "textDocument": {"uri": uri},
                    "position": position,
                    "range": {"start": position, "end": position},
                    "context": {"includeDeclaration": true, "diagnostics": [], "triggerKind": 1},
                    "newName": name,
                    "options": {"tabSize": 4, "insertSpaces": true},
                })
            } else {
                json!([name, line])
            };
            let method = METHODS[m];
            let r = ask(&c, i as i32 + 1, method, params);
            let code = r.error.as_ref().map(|e| e.code);
            if method.starts_with("textDocument/") && well_formed {
                // Answered; only a rename may be refused (a bad name, or no motive there).
                prop_assert!(code.is_none() || method.ends_with("rename"), "{method}: {:?}", r.error);
            } else {
                prop_assert!(code.is_some(), "{method} (well formed: {well_formed}): no error");
            }
        }
        stop(c, h);
    }
}
