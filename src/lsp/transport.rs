//! The language server's transport: JSON-RPC messages framed by
//! `Content-Length` headers, read from a stream that is never trusted.
//!
//! lsp-server's own reader allocates whatever length a client declares
//! (`Content-Length: 18446744073709551615` panics it, two gigabytes are
//! zero-filled before a byte arrives) and ends the connection, silently, on
//! the first message it cannot parse. This reader keeps lsp-server's types
//! and its channels (so the server loop is the same) but:
//!
//! - refuses a declared length over [`MAX_MESSAGE_BYTES`] without
//!   allocating it, says so on stderr (through the caller) and ends the
//!   connection as failed: the stream cannot be resynchronised;
//! - reads a body only as it arrives, so a large but allowed length costs
//!   the bytes actually sent;
//! - answers a body that is not JSON (invalid UTF-8, a lone surrogate,
//!   truncated) with -32700 and one that is not a message (`{}`, a batch,
//!   an id that is neither an integer nor a string) with -32600, echoing
//!   the id when there is one, and goes on reading;
//! - accepts header lines ended by LF alone, as well as CRLF.

use std::io::{self, BufRead, Read, Write};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread;

use crossbeam_channel::{Receiver, Sender};
use lsp_server::{Connection, Message};
use serde_json::Value;

/// Largest message body accepted: a profile file is at most 1 MiB, and a
/// whole document in JSON with every byte escaped is six times that.
pub const MAX_MESSAGE_BYTES: u64 = 64 << 20;
/// Largest header line accepted.
const MAX_HEADER_LINE: u64 = 4096;

/// JSON-RPC's "parse error": the body is not JSON.
const PARSE_ERROR: i64 = -32700;
/// JSON-RPC's "invalid request": JSON, but not a message.
const INVALID_REQUEST: i64 = -32600;

/// One read from the stream.
#[derive(Debug)]
pub enum Frame {
    /// A message body, as sent.
    Body(Vec<u8>),
    /// The stream ended between two messages.
    End,
    /// The stream cannot be read on: what went wrong.
    Broken(String),
}

/// Read one framed message body, bounded.
pub fn read_frame(input: &mut impl BufRead) -> Frame {
    let mut length: Option<u64> = None;
    let mut line = Vec::new();
    let mut first = true;
    loop {
        line.clear();
        match input.by_ref().take(MAX_HEADER_LINE).read_until(b'\n', &mut line) {
            Ok(0) if first => return Frame::End,
            Ok(0) => return Frame::Broken("the stream ended inside a header".into()),
            Ok(_) if !line.ends_with(b"\n") => {
                return Frame::Broken(format!("a header line longer than {MAX_HEADER_LINE} bytes"));
            }
            Ok(_) => {}
            Err(e) => return Frame::Broken(format!("reading a header: {e}")),
        }
        first = false;
        let text = String::from_utf8_lossy(&line);
        let text = text.trim_end_matches(['\r', '\n']);
        if text.is_empty() {
            break;
        }
        let Some((name, value)) = text.split_once(':') else {
            return Frame::Broken(format!("`{}` is not a header (`Name: value`)", shorten(text)));
        };
        if name.trim().eq_ignore_ascii_case("content-length") {
            match value.trim().parse::<u64>() {
                Ok(n) => length = Some(n),
                Err(_) => {
                    return Frame::Broken(format!("Content-Length `{}` is not a length", shorten(value.trim())));
                }
            }
        }
    }
    let Some(length) = length else {
        return Frame::Broken("a message without Content-Length".into());
    };
    if length > MAX_MESSAGE_BYTES {
        return Frame::Broken(format!(
            "a message of {length} bytes is more than the limit of {MAX_MESSAGE_BYTES}; refused unread"
        ));
    }
    let mut body = Vec::new();
    match input.by_ref().take(length).read_to_end(&mut body) {
        Ok(n) if n as u64 == length => Frame::Body(body),
        Ok(n) => Frame::Broken(format!("the stream ended {n} bytes into a message of {length}")),
        Err(e) => Frame::Broken(format!("reading a message: {e}")),
    }
}

fn shorten(text: &str) -> String {
    let mut s: String = text.chars().take(60).collect();
    if s.len() < text.len() {
        s.push('…');
    }
    s
}

/// What a body is: a message for the server, or the error answer to send
/// back at once (its JSON).
pub fn classify(body: &[u8]) -> Result<Message, String> {
    let value: Value = match serde_json::from_slice(body) {
        Ok(v) => v,
        Err(e) => return Err(error_answer(&Value::Null, PARSE_ERROR, &format!("not JSON: {e}"))),
    };
    let Value::Object(fields) = &value else {
        let what = if value.is_array() {
            "a batch (an array)"
        } else {
            "not an object"
        };
        return Err(error_answer(
            &Value::Null,
            INVALID_REQUEST,
            &format!("{what}: one message per frame"),
        ));
    };
    let id = fields.get("id");
    let id_ok = |id: &Value| id.is_string() || id.as_i64().is_some_and(|n| i32::try_from(n).is_ok());
    match (fields.get("method"), id) {
        (Some(Value::String(_)), Some(id)) if !id_ok(id) => {
            return Err(error_answer(
                id,
                INVALID_REQUEST,
                "the id must be a string or an integer of 32 bits",
            ));
        }
        (Some(Value::String(_)), _) => {}
        (Some(_), _) => {
            return Err(error_answer(
                id.unwrap_or(&Value::Null),
                INVALID_REQUEST,
                "`method` must be a string",
            ));
        }
        // A response to a request of ours (the server sends none): ignored.
        (None, Some(_)) if fields.contains_key("result") || fields.contains_key("error") => {}
        (None, _) => {
            return Err(error_answer(
                id.unwrap_or(&Value::Null),
                INVALID_REQUEST,
                "neither a request, a notification nor a response",
            ));
        }
    }
    let params_ok = fields
        .get("params")
        .is_none_or(|p| p.is_object() || p.is_array() || p.is_null());
    if !params_ok {
        return Err(error_answer(
            id.unwrap_or(&Value::Null),
            INVALID_REQUEST,
            "`params` must be an object or an array",
        ));
    }
    serde_json::from_value(value.clone())
        .map_err(|e| error_answer(id.unwrap_or(&Value::Null), INVALID_REQUEST, &e.to_string()))
}

/// A JSON-RPC error response, as text.
fn error_answer(id: &Value, code: i64, message: &str) -> String {
    serde_json::json!({"jsonrpc": "2.0", "id": id, "error": {"code": code, "message": message}}).to_string()
}

/// Write one framed JSON text.
fn write_framed(out: &mut impl Write, text: &str) -> io::Result<()> {
    write!(out, "Content-Length: {}\r\n\r\n{text}", text.len())?;
    out.flush()
}

/// The threads behind a [`Connection`] made by [`connect`].
pub struct Transport {
    reader: thread::JoinHandle<Option<String>>,
    writer: thread::JoinHandle<()>,
}

impl Transport {
    /// Wait for both threads; why the stream broke, if it did.
    pub fn join(self) -> Option<String> {
        let broken = self.reader.join().unwrap_or_else(|_| Some("the reader failed".into()));
        let _ = self.writer.join();
        broken
    }
}

/// A connection over a byte stream in and out: a reader thread that
/// frames and checks messages, a writer thread that frames the server's.
pub fn connect<R, W>(input: R, output: W) -> (Connection, Transport)
where
    R: BufRead + Send + 'static,
    W: Write + Send + 'static,
{
    let output = Arc::new(Mutex::new(output));
    let (to_server, from_client): (Sender<Message>, Receiver<Message>) = crossbeam_channel::bounded(0);
    let (to_client, from_server): (Sender<Message>, Receiver<Message>) = crossbeam_channel::unbounded();
    let out = Arc::clone(&output);
    let reader = thread::spawn(move || read_all(input, &to_server, &out));
    let writer = thread::spawn(move || {
        for msg in from_server {
            let mut out = output.lock().unwrap_or_else(PoisonError::into_inner);
            if msg.write(&mut *out).is_err() {
                return;
            }
        }
    });
    let conn = Connection {
        sender: to_client,
        receiver: from_client,
    };
    (conn, Transport { reader, writer })
}

/// The reader's loop: messages to the server, error answers straight out;
/// why it stopped, if the stream broke.
fn read_all<R: BufRead, W: Write>(mut input: R, server: &Sender<Message>, out: &Mutex<W>) -> Option<String> {
    loop {
        match read_frame(&mut input) {
            Frame::End => return None,
            Frame::Broken(why) => return Some(why),
            Frame::Body(body) => match classify(&body) {
                Ok(msg) => {
                    // Nothing is read after `exit`: the editor may keep the
                    // stream open, and the reader must not wait on it.
                    let exit = matches!(&msg, Message::Notification(n) if n.method == "exit");
                    if server.send(msg).is_err() || exit {
                        return None;
                    }
                }
                Err(answer) => {
                    let mut out = out.lock().unwrap_or_else(PoisonError::into_inner);
                    if write_framed(&mut *out, &answer).is_err() {
                        return None;
                    }
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::panic)]
    use super::*;

    fn frames(bytes: &[u8]) -> Vec<String> {
        let mut input = bytes;
        let mut out = Vec::new();
        loop {
            match read_frame(&mut input) {
                Frame::Body(b) => out.push(String::from_utf8_lossy(&b).into_owned()),
                Frame::End => return out,
                Frame::Broken(why) => {
                    out.push(format!("broken: {why}"));
                    return out;
                }
            }
        }
    }

    #[test]
    fn frames_are_read_with_crlf_or_lf_and_lengths_are_bounded() {
        assert_eq!(
            frames(b"Content-Length: 2\r\n\r\n{}Content-Length: 2\n\n[]"),
            ["{}", "[]"]
        );
        let huge = frames(b"Content-Length: 18446744073709551615\r\n\r\n");
        assert!(huge[0].contains("more than the limit"), "{huge:?}");
        let short = frames(b"Content-Length: 2000000000\r\n\r\n{}");
        assert!(short[0].contains("more than the limit"), "{short:?}");
        assert!(frames(b"Content-Length: 9\r\n\r\n{}")[0].contains("ended 2 bytes into"));
        assert!(frames(b"garbage\r\n\r\n")[0].contains("not a header"));
        assert!(frames(b"Content-Type: x\r\n\r\n{}")[0].contains("without Content-Length"));
    }

    #[test]
    fn bodies_that_are_not_messages_get_their_answer() {
        let code = |body: &str| {
            let answer: Value = serde_json::from_str(&classify(body.as_bytes()).unwrap_err()).unwrap();
            (answer["id"].clone(), answer["error"]["code"].as_i64().unwrap())
        };
        assert_eq!(code("{\"jsonrpc\":\"2.0\",\"id\":1,"), (Value::Null, PARSE_ERROR));
        assert_eq!(code("\"\\ud83d\""), (Value::Null, PARSE_ERROR));
        assert_eq!(code("{}"), (Value::Null, INVALID_REQUEST));
        assert_eq!(code("[{\"id\":1}]"), (Value::Null, INVALID_REQUEST));
        let odd = r#"{"jsonrpc":"2.0","id":1.5,"method":"textDocument/hover"}"#;
        assert_eq!(code(odd), (serde_json::json!(1.5), INVALID_REQUEST));
        let big = r#"{"jsonrpc":"2.0","id":2147483648,"method":"x"}"#;
        assert_eq!(code(big), (serde_json::json!(2147483648_u64), INVALID_REQUEST));
        let null = r#"{"jsonrpc":"2.0","id":null,"method":"x"}"#;
        assert_eq!(code(null), (Value::Null, INVALID_REQUEST));
        assert!(classify(br#"{"jsonrpc":"2.0","id":7,"method":"shutdown"}"#).is_ok());
        assert!(classify(br#"{"jsonrpc":"2.0","method":"exit"}"#).is_ok());
    }
}
