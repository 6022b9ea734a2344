//! A server left running bounds its connections (`serve::limits`): a
//! request head that trickles in, and a kept-alive connection left idle,
//! are closed when the header timeout runs out; one connection over the
//! cap is answered 503. Over real TCP on loopback, each wait bounded.
#![cfg(feature = "serve")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::Arc;
use std::time::Duration;

use appraise::output::xml::Dialect;
use appraise::profile::{self, ProfileSource};
use appraise::serve::{Access, Limits, Registry, Server};

fn server(limits: Limits) -> Server {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let registry = Arc::new(Registry::hosting(&model, "test", Dialect::Bml, 10.0, 10));
    Server::start_with("127.0.0.1:0".parse().unwrap(), registry, Access::default(), 1, limits).unwrap()
}

fn connect(s: &Server) -> TcpStream {
    let c = TcpStream::connect(s.addr()).unwrap();
    // The bound on every wait below: far beyond the timeouts tested.
    c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    c
}

/// Everything the server sends until it closes the connection.
fn until_closed(c: &mut TcpStream) -> String {
    let mut got = Vec::new();
    match c.read_to_end(&mut got) {
        Ok(_) => String::from_utf8_lossy(&got).into_owned(),
        Err(e) => panic!(
            "the server kept the connection open ({e}); it sent {:?}",
            String::from_utf8_lossy(&got)
        ),
    }
}

#[test]
fn a_trickling_head_and_an_idle_connection_are_closed() {
    let s = server(Limits {
        header_timeout: Duration::from_millis(300),
        ..Limits::default()
    });
    // Half a head, never finished.
    let mut slow = connect(&s);
    slow.write_all(b"GET /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\n")
        .unwrap();
    let got = until_closed(&mut slow);
    assert!(got.is_empty() || got.starts_with("HTTP/1.1 408"), "{got:?}");
    // A whole request is answered, then the kept-alive connection idles out.
    let mut idle = connect(&s);
    idle.write_all(b"GET /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        .unwrap();
    let got = until_closed(&mut idle);
    assert!(got.starts_with("HTTP/1.1 200"), "{got:?}");
    assert!(got.contains(r#""agents":[]"#), "{got:?}");
}

#[test]
fn one_connection_over_the_cap_is_answered_503() {
    let s = server(Limits {
        header_timeout: Duration::from_secs(30),
        max_connections: 2,
        ..Limits::default()
    });
    let mut held = [connect(&s), connect(&s)];
    for c in &mut held {
        c.write_all(b"GET /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\n").unwrap();
    }
    // The two are being served (their heads are awaited), so a third is over.
    std::thread::sleep(Duration::from_millis(200));
    let mut third = connect(&s);
    let got = until_closed(&mut third);
    assert!(got.starts_with("HTTP/1.1 503"), "{got:?}");
    assert!(got.contains("too many connections"), "{got:?}");
    // One of the two finishes and closes: a new connection is served.
    held[0].write_all(b"Connection: close\r\n\r\n").unwrap();
    assert!(until_closed(&mut held[0]).starts_with("HTTP/1.1 200"));
    std::thread::sleep(Duration::from_millis(200));
    let mut next = connect(&s);
    next.write_all(b"GET /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
        .unwrap();
    assert!(until_closed(&mut next).starts_with("HTTP/1.1 200"));
}

#[test]
fn a_short_token_is_refused_at_start() {
    let out = common::appraise(&["serve", "127.0.0.1:0", "--token", "short"]);
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(out.stderr.contains("at least 16 characters"), "{}", out.stderr);
}

/// Idle and slow clients cannot hold a server: with every connection
/// taken by clients that send nothing or trickle their heads, a healthy
/// client is first told the server is full (503, at once), and is served
/// as soon as the header timeout has closed the others, within a bounded
/// number of tries. (Before the timeout and the cap, such clients held
/// their sockets for good, and enough of them denied everyone.)
#[test]
fn idle_and_slow_clients_cannot_hold_the_server() {
    let s = server(Limits {
        header_timeout: Duration::from_millis(400),
        max_connections: 8,
        ..Limits::default()
    });
    let mut idle: Vec<TcpStream> = (0..4).map(|_| connect(&s)).collect();
    let mut slow: Vec<TcpStream> = (0..4).map(|_| connect(&s)).collect();
    for c in &mut slow {
        c.write_all(b"GET /api/agents HTTP/1.1\r\n").unwrap();
    }
    std::thread::sleep(Duration::from_millis(100));
    let ask = || {
        let mut c = connect(&s);
        c.write_all(b"GET /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
            .unwrap();
        until_closed(&mut c)
    };
    assert!(ask().starts_with("HTTP/1.1 503"), "the server is full");
    let mut served = false;
    for _ in 0..50 {
        std::thread::sleep(Duration::from_millis(100));
        if ask().starts_with("HTTP/1.1 200") {
            served = true;
            break;
        }
    }
    assert!(served, "the idle and slow clients still hold every connection");
    // They were closed by the server.
    for c in idle.iter_mut().chain(slow.iter_mut()) {
        let got = until_closed(c);
        assert!(got.is_empty() || got.starts_with("HTTP/1.1 408"), "{got:?}");
    }
}
