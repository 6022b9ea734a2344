//! `appraise lsp`'s transport never trusts the client: bad JSON in a good
//! frame gets -32700 and the next request its answer; a body that is not a
//! message gets -32600, with its odd id echoed; a declared length over the
//! limit is refused unread, said on stderr, with exit 2 and no panic; after
//! `shutdown` a request gets an error and `exit` ends with 0. Over the real
//! binary's stdio, and in process for generated streams.
#![cfg(feature = "lsp")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use std::io::{Cursor, Write};
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};

use proptest::prelude::*;
use serde_json::{Value, json};

const BIN: &str = env!("CARGO_BIN_EXE_appraise");

fn frame(body: &[u8]) -> Vec<u8> {
    let mut out = format!("Content-Length: {}\r\n\r\n", body.len()).into_bytes();
    out.extend_from_slice(body);
    out
}

fn request(id: Value, method: &str, params: Value) -> Vec<u8> {
    frame(
        json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params})
            .to_string()
            .as_bytes(),
    )
}

fn notification(method: &str) -> Vec<u8> {
    frame(json!({"jsonrpc": "2.0", "method": method}).to_string().as_bytes())
}

/// The framed messages of an output stream.
fn answers(mut bytes: &[u8]) -> Vec<Value> {
    let mut out = Vec::new();
    while let Some(start) = bytes.windows(4).position(|w| w == b"\r\n\r\n") {
        let header = std::str::from_utf8(&bytes[..start]).unwrap();
        let len: usize = header.trim().strip_prefix("Content-Length: ").unwrap().parse().unwrap();
        let body = &bytes[start + 4..start + 4 + len];
        out.push(serde_json::from_slice(body).unwrap());
        bytes = &bytes[start + 4 + len..];
    }
    out
}

/// Run the binary on this input; (exit status, answers, stderr).
fn lsp(input: &[u8]) -> (Option<i32>, Vec<Value>, String) {
    let mut child = Command::new(BIN)
        .arg("lsp")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    // A refused stream may be closed before all of it is written.
    let _ = stdin.write_all(input);
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        answers(&out.stdout),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn initialize() -> Vec<u8> {
    request(json!(0), "initialize", json!({"capabilities": {}}))
}

fn by_id<'a>(answers: &'a [Value], id: &Value) -> &'a Value {
    answers
        .iter()
        .find(|a| &a["id"] == id)
        .unwrap_or_else(|| panic!("no answer for id {id}: {answers:#?}"))
}

#[test]
fn bad_messages_get_answers_and_the_server_goes_on() {
    let mut input = initialize();
    input.extend(frame(b"{\"jsonrpc\":\"2.0\",\"id\":1,\"meth"));
    input.extend(request(
        json!(2),
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": "file:///nowhere/a.motive"}}),
    ));
    input.extend(frame(b"{}"));
    input.extend(frame(b"[{\"jsonrpc\":\"2.0\",\"id\":3,\"method\":\"shutdown\"}]"));
    input.extend(frame(b"\xff\xfe not UTF-8"));
    input.extend(frame(br#"{"jsonrpc":"2.0","id":4,"method":"x","params":"\ud83d"}"#));
    input.extend(request(json!(1.5), "textDocument/hover", json!({})));
    input.extend(request(json!(2147483648_u64), "textDocument/hover", json!({})));
    input.extend(request(Value::Null, "textDocument/hover", json!({})));
    input.extend(request(json!("s"), "no/such/method", json!({})));
    input.extend(request(json!(5), "shutdown", Value::Null));
    input.extend(request(json!(6), "textDocument/hover", json!({})));
    input.extend(notification("exit"));
    let (status, answers, stderr) = lsp(&input);
    assert_eq!(status, Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let code = |a: &Value| a["error"]["code"].as_i64();
    let errors: Vec<(Value, Option<i64>)> = answers
        .iter()
        .filter(|a| a.get("error").is_some())
        .map(|a| (a["id"].clone(), code(a)))
        .collect();
    assert_eq!(
        errors,
        [
            (Value::Null, Some(-32700)),
            (Value::Null, Some(-32600)),
            (Value::Null, Some(-32600)),
            (Value::Null, Some(-32700)),
            (Value::Null, Some(-32700)),
            (json!(1.5), Some(-32600)),
            (json!(2147483648_u64), Some(-32600)),
            (Value::Null, Some(-32600)),
            (json!("s"), Some(-32601)),
            (json!(6), Some(-32600)),
        ],
        "{answers:#?}"
    );
    // The request after the broken one was answered, and so was shutdown.
    assert!(by_id(&answers, &json!(2)).get("error").is_none());
    assert_eq!(by_id(&answers, &json!(5))["result"], Value::Null);
}

#[test]
fn exit_without_shutdown_is_status_1() {
    let mut input = initialize();
    input.extend(notification("exit"));
    assert_eq!(lsp(&input).0, Some(1));
}

#[test]
fn a_length_over_the_limit_is_refused_unread_with_a_reason() {
    for length in ["18446744073709551615", "2000000000", "99999999999999999999999"] {
        let mut input = initialize();
        input.extend(format!("Content-Length: {length}\r\n\r\n{{}}").as_bytes());
        let (status, answers, stderr) = lsp(&input);
        assert_eq!(status, Some(2), "{length}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(stderr.contains("the connection broke"), "{length}: {stderr}");
        assert!(by_id(&answers, &json!(0)).get("result").is_some());
    }
}

#[test]
fn headers_ended_by_lf_alone_are_read() {
    let body = json!({"jsonrpc": "2.0", "id": 0, "method": "initialize", "params": {"capabilities": {}}}).to_string();
    let mut input = format!("Content-Length: {}\n\n{body}", body.len()).into_bytes();
    input.extend(request(json!(1), "shutdown", Value::Null));
    input.extend(notification("exit"));
    let (status, answers, _) = lsp(&input);
    assert_eq!(status, Some(0));
    assert_eq!(answers.len(), 2);
}

/// A `Write` the test can read back after the server is done.
#[derive(Clone, Default)]
struct Shared(Arc<Mutex<Vec<u8>>>);

impl Write for Shared {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// One piece of a generated stream: a good request, or something broken.
fn piece() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        any::<i32>().prop_map(|id| request(json!(id), "textDocument/hover", json!({}))),
        prop::collection::vec(any::<u8>(), 0..40).prop_map(|b| frame(&b)),
        "[a-z{}\\[\\]\":,0-9 ]{0,30}".prop_map(|s| frame(s.as_bytes())),
        prop_oneof![
            Just(json!(1.5)),
            Just(Value::Null),
            Just(json!(-2147483649_i64)),
            Just(json!([1])),
            Just(json!({}))
        ]
        .prop_map(|id| request(id, "textDocument/hover", json!({}))),
        Just(b"{\"jsonrpc\":\"2.0\",\"method\":\"initialized\"}".to_vec()).prop_map(|b| frame(&b)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Whatever well-framed garbage comes between, a request sent last is
    /// answered, and every error answer is a JSON-RPC error.
    #[test]
    fn the_last_request_is_answered_whatever_came_before(pieces in prop::collection::vec(piece(), 0..12)) {
        let mut input = initialize();
        for p in &pieces {
            input.extend(p);
        }
        input.extend(request(json!("last"), "shutdown", Value::Null));
        input.extend(notification("exit"));
        let out = Shared::default();
        let (conn, transport) = appraise::lsp::transport::connect(Cursor::new(input), out.clone());
        let served = appraise::lsp::serve(conn);
        prop_assert_eq!(transport.join(), None);
        prop_assert_eq!(served, Ok(()));
        let answers = answers(&out.0.lock().unwrap());
        prop_assert!(answers.iter().any(|a| a["id"] == json!("last") && a["result"].is_null()));
        for a in &answers {
            prop_assert_eq!(&a["jsonrpc"], "2.0");
            prop_assert!(a.get("result").is_some() || a["error"]["code"].is_i64());
        }
    }
}
