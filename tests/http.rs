//! `appraise serve` as a process on loopback: the Python client of
//! `examples/` drives 1,000 agents, then a malformed request gets a 400
//! naming its line and field while the other agents are left as they were.
#![cfg(feature = "serve")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use serde_json::Value;

/// A server on a free port, and its address.
struct Served {
    child: Child,
    addr: String,
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve(extra: &[&str]) -> Served {
    let mut child = Command::new(env!("CARGO_BIN_EXE_appraise"))
        .args(["serve", "127.0.0.1:0"])
        .args(extra)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let addr = loop {
        let line = rx
            .recv_timeout(Duration::from_secs(20))
            .expect("the server announces its address");
        if let Some(rest) = line.strip_prefix("HTTP API and dashboard at http://") {
            break rest.trim().to_string();
        }
    };
    Served { child, addr }
}

/// One request on its own connection (a test's client: the server side is
/// hyper's), the status and the body.
fn request(addr: &str, method: &str, path: &str, body: &str) -> (u16, String) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nhost: {addr}\r\ncontent-type: application/json\r\ncontent-length: {}\r\nconnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut reply = String::new();
    s.read_to_string(&mut reply).unwrap();
    let status = reply.split(' ').nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    let body = reply.split_once("\r\n\r\n").map_or("", |(_, b)| b).to_string();
    (status, body)
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

#[test]
fn a_python_client_drives_a_thousand_agents_and_a_bad_frame_disturbs_none() {
    let server = serve(&["--max-agents", "1000"]);
    let client = Command::new("python3")
        .arg(common::root().join("examples/client.py"))
        .args([
            "--url",
            &format!("http://{}", server.addr),
            "--agents",
            "1000",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        client.status.success(),
        "the client failed: {}",
        String::from_utf8_lossy(&client.stderr)
    );
    let summary = json(String::from_utf8_lossy(&client.stdout).trim());
    assert_eq!(summary["agents"], 1000);
    assert!(summary["frames"].as_u64().unwrap() > 50_000, "{summary}");
    assert!(summary["actions"].as_u64().unwrap() > 1000, "{summary}");

    let (status, body) = request(&server.addr, "GET", "/api/agents", "");
    assert_eq!(status, 200);
    assert_eq!(json(&body)["agents"].as_array().unwrap().len(), 1000);
    // The server is full: one more is refused, with the reason.
    let (status, body) = request(&server.addr, "POST", "/api/agents", "{}");
    assert_eq!(status, 429, "{body}");

    let before: Vec<String> = (1..5)
        .map(|n| request(&server.addr, "GET", &format!("/api/agents/npc-{n}"), "").1)
        .collect();
    let (_, board) = request(&server.addr, "GET", "/api/agents/npc-0", "");
    let t = json(&board)["tick"]["t"].as_f64().unwrap();
    let bad = format!(
        "{{\"t\": {}, \"human_present\": true}}\n{{\"t\": {}, \"distance\": \"near\"}}\n",
        t + 0.1,
        t + 0.2
    );
    let (status, body) = request(&server.addr, "POST", "/api/agents/npc-0/frames", &bad);
    assert_eq!(status, 400, "{body}");
    let e = json(&body);
    assert_eq!(
        (e["line"].as_u64(), e["field"].as_str()),
        (Some(2), Some("distance")),
        "{body}"
    );
    let after: Vec<String> = (1..5)
        .map(|n| request(&server.addr, "GET", &format!("/api/agents/npc-{n}"), "").1)
        .collect();
    assert_eq!(before, after, "a bad request for npc-0 changed another agent");
    // And npc-0 goes on: the line before the bad one was applied.
    let next = format!("{{\"t\": {}}}", t + 0.3);
    let (status, body) = request(&server.addr, "POST", "/api/agents/npc-0/frames", &next);
    assert_eq!(status, 200, "{body}");
}

#[test]
fn usage_errors_of_serving() {
    let busy = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = busy.local_addr().unwrap().port().to_string();
    let runs = [
        common::appraise(&["serve", "nowhere:port"]),
        common::appraise(&["serve", "--max-agents", "0"]),
        common::appraise(&["serve", &port]),
        common::appraise(&["serve", "--allow-origin", "localhost:3000"]),
        common::appraise(&["run", "examples/nobody.jsonl", "--serve", "127.0.0.1:99999"]),
        common::appraise(&["run", "examples/nobody.jsonl", "--realtime", "--clock", "wall"]),
    ];
    let shown: Vec<String> = runs.iter().map(|r| r.shown(&[])).collect();
    assert!(runs.iter().all(|r| r.code == Some(2)), "{shown:#?}");
    let text = shown.join("\n").replace(&port, "[PORT]");
    // The resolver's own words for a name that does not resolve vary
    // between machines: only our part of that message is compared.
    let text: String = text
        .lines()
        .map(|l| match l.find("(HOST:PORT or a port): ") {
            Some(i) => format!("{}(HOST:PORT or a port): [RESOLVER]", &l[..i]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    insta::assert_snapshot!(text);
}
