//! A server left running bounds its connections (`serve::limits`): a
//! request head or body that trickles in, a kept-alive connection left
//! idle and a client that never reads are closed when their time runs
//! out; one connection over a cap (all, per client address, event
//! streams) is answered 503; a half-closed client gets its answer; a
//! flood from one address leaves others answered; a token or a cap that
//! cannot work is refused at start-up; hostile bytes get no 5xx. Over
//! real TCP on loopback (other clients from 127.0.0.2), each wait bounded.
#![cfg(feature = "serve")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpStream};
use std::sync::Arc;
use std::time::{Duration, Instant};

use appraise::output::xml::Dialect;
use appraise::profile::{self, ProfileSource};
use appraise::serve::{Access, Limits, Registry, Server};

fn server(limits: Limits) -> Server {
    server_with(limits, Access::default())
}

fn server_with(limits: Limits, access: Access) -> Server {
    let model = profile::load(ProfileSource::embedded()).model.unwrap();
    let registry = Arc::new(Registry::hosting(
        &model,
        "test",
        Dialect::Bml,
        appraise::config::Rate::default(),
        10,
    ));
    Server::start_with("127.0.0.1:0".parse().unwrap(), registry, access, 2, limits).unwrap()
}

thread_local! {
    /// The runtime that dials from a chosen address (std cannot bind a
    /// client socket before connecting).
    static DIALER: tokio::runtime::Runtime =
        tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
}

/// A connection to `s` from the loopback address `from` (another client,
/// as the server counts them), with a receive buffer of `rcvbuf` bytes
/// when given.
fn dial(s: &Server, from: [u8; 4], rcvbuf: Option<u32>) -> std::io::Result<TcpStream> {
    let to = s.addr();
    let c = DIALER.with(|rt| {
        rt.block_on(async {
            let socket = tokio::net::TcpSocket::new_v4()?;
            if let Some(n) = rcvbuf {
                socket.set_recv_buffer_size(n)?;
            }
            socket.bind(SocketAddr::from((from, 0)))?;
            tokio::time::timeout(Duration::from_secs(5), socket.connect(to))
                .await
                .map_err(|_| std::io::Error::from(std::io::ErrorKind::TimedOut))??
                .into_std()
        })
    })?;
    c.set_nonblocking(false)?;
    c.set_read_timeout(Some(Duration::from_secs(10)))?;
    c.set_write_timeout(Some(Duration::from_secs(10)))?;
    Ok(c)
}

/// What the server sends until it closes (or resets) the connection; a
/// connection still open after the read timeout panics.
fn until_ended(c: &mut TcpStream) -> String {
    let mut got = Vec::new();
    let mut buf = [0u8; 16384];
    loop {
        match c.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => break,
            Err(e) => panic!(
                "the server kept the connection open ({e}); it sent {} bytes: {:?}",
                got.len(),
                String::from_utf8_lossy(&got[..got.len().min(300)])
            ),
        }
    }
    String::from_utf8_lossy(&got).into_owned()
}

/// One request (`Connection: close` added) on a connection of its own from
/// 127.0.0.1: the status and the body.
fn ask(s: &Server, method: &str, path: &str, body: &str, token: Option<&str>) -> (u16, String) {
    let mut c = connect(s);
    let auth = token
        .map(|t| format!("Authorization: Bearer {t}\r\n"))
        .unwrap_or_default();
    write!(
        c,
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n{auth}Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let got = until_ended(&mut c);
    let status = got.get(9..12).and_then(|s| s.parse().ok()).unwrap_or(0);
    let body = got
        .split_once("\r\n\r\n")
        .map(|(_, b)| b.to_string())
        .unwrap_or_default();
    (status, body)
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

/// The status of an answer's first line.
fn status_of(got: &str) -> u16 {
    got.get(9..12).and_then(|s| s.parse().ok()).unwrap_or(0)
}

/// The short limits of most tests below.
fn quick() -> Limits {
    Limits {
        header_timeout: Duration::from_millis(500),
        body_timeout: Duration::from_millis(500),
        write_timeout: Duration::from_millis(500),
        ..Limits::default()
    }
}

const HEAD: &str = "Host: 127.0.0.1\r\nContent-Type: application/json\r\n";

/// N1: a request body has a deadline, as its head has. A POST that sends
/// its head and then nothing, or trickles a chunk at a time, is answered
/// 408 and closed (before, it held its connection for good).
#[test]
fn a_silent_or_trickling_body_is_answered_408_and_closed() {
    let s = server(quick());
    let started = Instant::now();
    let mut silent = connect(&s);
    write!(silent, "POST /api/agents HTTP/1.1\r\n{HEAD}Content-Length: 100\r\n\r\n").unwrap();
    let got = until_ended(&mut silent);
    assert_eq!(status_of(&got), 408, "{got:?}");
    assert!(got.contains("did not arrive within 0.5 s"), "{got:?}");
    assert!(started.elapsed() < Duration::from_secs(5));
    // A chunked body of one byte every 100 ms: never done in time.
    let mut trickle = connect(&s);
    write!(
        trickle,
        "POST /api/agents HTTP/1.1\r\n{HEAD}Transfer-Encoding: chunked\r\n\r\n"
    )
    .unwrap();
    let mut writer = trickle.try_clone().unwrap();
    let feeder = std::thread::spawn(move || {
        for _ in 0..50 {
            if writer.write_all(b"1\r\n \r\n").is_err() {
                return;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    });
    let got = until_ended(&mut trickle);
    assert_eq!(status_of(&got), 408, "{got:?}");
    feeder.join().unwrap();
    // A body that comes in time is served.
    assert_eq!(ask(&s, "POST", "/api/agents", r#"{"id": "a"}"#, None).0, 201);
}

/// N2: a client that never reads its answers is closed once the server
/// could write nothing to it for the write timeout (before, it held its
/// connection for good, and 512 of them held the server). Meanwhile other
/// clients are served.
#[test]
fn a_client_that_never_reads_is_closed_when_its_writes_stall() {
    let s = server(Limits {
        header_timeout: Duration::from_secs(30),
        ..quick()
    });
    let mut deaf = dial(&s, [127, 0, 0, 1], Some(4096)).unwrap();
    let requests = "GET /app.js HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".repeat(400);
    let mut writer = deaf.try_clone().unwrap();
    let sender = std::thread::spawn(move || {
        let _ = writer.write_all(requests.as_bytes());
    });
    std::thread::sleep(Duration::from_millis(1500));
    assert_eq!(ask(&s, "GET", "/api/agents", "", None).0, 200);
    deaf.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let got = until_ended(&mut deaf);
    let answered = got.matches("HTTP/1.1 200").count();
    assert!(
        answered < 400,
        "all {answered} answers were written: the client was not closed"
    );
    sender.join().unwrap();
}

/// N3: event streams have a cap of their own (`max_streams`): one stream
/// more is answered 503 while API calls are still served, and a stream
/// that ends gives its slot back (before, streams took every connection,
/// and writers got 503).
#[test]
fn event_streams_have_a_cap_of_their_own() {
    let s = server(Limits {
        max_connections: 8,
        max_streams: 2,
        ..quick()
    });
    assert_eq!(ask(&s, "POST", "/api/agents", r#"{"id": "s"}"#, None).0, 201);
    let open_stream = |path: &str| {
        let mut c = connect(&s);
        write!(c, "GET /api/agents/s/{path} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n").unwrap();
        let mut head = String::new();
        let mut reader = BufReader::new(c.try_clone().unwrap());
        while !head.ends_with("\r\n\r\n") {
            if reader.read_line(&mut head).unwrap() == 0 {
                break;
            }
        }
        (c, head)
    };
    let (first, head) = open_stream("live");
    assert_eq!(status_of(&head), 200, "{head}");
    let (_second, head) = open_stream("events");
    assert_eq!(status_of(&head), 200, "{head}");
    let (mut third, head) = open_stream("live");
    assert_eq!(status_of(&head), 503, "{head}");
    assert!(head.contains("connection: close"), "{head}");
    // Closed after it: a client retrying in a loop holds nothing idle.
    until_ended(&mut third);
    let (status, body) = ask(&s, "POST", "/api/agents/s/frames", r#"{"t": 0}"#, None);
    assert_eq!(status, 200, "{body}");
    drop(first);
    let mut reopened = false;
    for _ in 0..50 {
        std::thread::sleep(Duration::from_millis(50));
        if status_of(&open_stream("live").1) == 200 {
            reopened = true;
            break;
        }
    }
    assert!(reopened, "a closed stream kept its slot");
}

/// N3: one client address cannot take every connection: its connection
/// over `max_per_client` is answered 503, while another address is served.
#[test]
fn one_client_address_cannot_take_every_connection() {
    let s = server(Limits {
        header_timeout: Duration::from_secs(30),
        max_connections: 8,
        max_per_client: 3,
        ..quick()
    });
    let mut held: Vec<TcpStream> = (0..3).map(|_| dial(&s, [127, 0, 0, 2], None).unwrap()).collect();
    for c in &mut held {
        c.write_all(b"GET /api/agents HTTP/1.1\r\n").unwrap();
    }
    std::thread::sleep(Duration::from_millis(200));
    let mut fourth = dial(&s, [127, 0, 0, 2], None).unwrap();
    fourth
        .write_all(b"GET /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
        .unwrap();
    let got = until_ended(&mut fourth);
    assert_eq!(status_of(&got), 503, "{got:?}");
    assert_eq!(
        ask(&s, "GET", "/api/agents", "", None).0,
        200,
        "another address is served"
    );
}

/// N3: a client's event streams count against the streams' cap, not its
/// address's: with more streams open than its address may hold
/// connections, its API calls are still served (the review's stream
/// flood, from the writer's own address).
#[test]
fn a_clients_streams_leave_its_api_calls_served() {
    let s = server(Limits {
        max_connections: 16,
        max_streams: 6,
        max_per_client: 3,
        ..quick()
    });
    assert_eq!(ask(&s, "POST", "/api/agents", r#"{"id": "s"}"#, None).0, 201);
    let mut streams = Vec::new();
    for n in 0..6 {
        let mut c = dial(&s, [127, 0, 0, 2], None).unwrap();
        c.write_all(b"GET /api/agents/s/live HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
            .unwrap();
        let mut head = [0u8; 12];
        c.read_exact(&mut head).unwrap();
        assert_eq!(status_of(&String::from_utf8_lossy(&head)), 200, "stream {n}");
        streams.push(c);
    }
    let mut writer = dial(&s, [127, 0, 0, 2], None).unwrap();
    write!(
        writer,
        "POST /api/agents/s/frames HTTP/1.1\r\n{HEAD}Content-Length: 8\r\nConnection: close\r\n\r\n{{\"t\": 0}}"
    )
    .unwrap();
    let got = until_ended(&mut writer);
    assert_eq!(status_of(&got), 200, "{got:?}");
}

/// N4: a client that half-closes after its request (`nc -N`) gets every
/// answer, and the agent ticked exactly the frames it was answered for
/// (before, most such requests were applied without an answer).
#[test]
fn a_half_closed_client_gets_every_answer() {
    let s = server(quick());
    assert_eq!(ask(&s, "POST", "/api/agents", r#"{"id": "hc"}"#, None).0, 201);
    let body = "{}\n".repeat(50);
    let rounds = 40;
    for round in 0..rounds {
        let mut c = connect(&s);
        write!(
            c,
            "POST /api/agents/hc/frames HTTP/1.1\r\n{HEAD}Content-Length: {}\r\n\r\n{body}",
            body.len()
        )
        .unwrap();
        c.shutdown(Shutdown::Write).unwrap();
        let got = until_ended(&mut c);
        assert_eq!(status_of(&got), 200, "round {round}: {got:?}");
    }
    let (_, board) = ask(&s, "GET", "/api/agents/hc", "", None);
    let board: serde_json::Value = serde_json::from_str(&board).unwrap();
    assert_eq!(board["ticks"], rounds * 50, "{board}");
}

/// A server within `limits` whose changes need `token`, hosting agent `h`.
fn with_agent_h(limits: Limits, token: &str) -> Arc<Server> {
    let access = Access {
        token: Some(token.to_string()),
        ..Access::default()
    };
    let s = Arc::new(server_with(limits, access));
    assert_eq!(ask(&s, "POST", "/api/agents", r#"{"id": "h"}"#, Some(token)).0, 201);
    s
}

/// Feed agent `h` a frame every 100 ms until `until`, each answered 200
/// within a second: the frames sent, and the slowest answer.
fn feed_until(s: &Server, token: &str, until: Instant) -> (u64, Duration) {
    let mut sent = 0;
    let mut slowest = Duration::ZERO;
    while Instant::now() < until {
        let asked = Instant::now();
        let (status, body) = ask(
            s,
            "POST",
            "/api/agents/h/frames",
            &format!(r#"{{"t": {sent}}}"#),
            Some(token),
        );
        let took = asked.elapsed();
        assert_eq!(status, 200, "frame {sent} during the flood: {body}");
        assert!(took < Duration::from_secs(1), "frame {sent} took {took:?}");
        slowest = slowest.max(took);
        sent += 1;
        std::thread::sleep(Duration::from_millis(100));
    }
    (sent, slowest)
}

/// N1–N3 together: while one address floods the server with every kind of
/// held connection the review found (a slowloris that reconnects, bodies
/// that never come, clients that never read, event streams), a client with
/// the token at another address gets every answer within a second, and
/// every frame it was answered for is ticked once.
#[test]
fn a_flood_from_one_address_leaves_others_answered_within_a_second() {
    let token = "flood-test-token-0123456789";
    let s = with_agent_h(
        Limits {
            header_timeout: Duration::from_secs(1),
            body_timeout: Duration::from_secs(1),
            write_timeout: Duration::from_secs(1),
            max_connections: 48,
            max_streams: 12,
            max_per_client: 16,
        },
        token,
    );
    let until = Instant::now() + Duration::from_secs(4);
    let kinds: [(&str, Option<u32>); 4] = [
        ("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n", None),
        (
            "POST /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nAuthorization: Bearer flood-test-token-0123456789\r\nContent-Length: 100\r\n\r\n",
            None,
        ),
        ("GET /app.js HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", Some(4096)),
        ("GET /api/agents/h/live HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", None),
    ];
    let floods: Vec<_> = kinds
        .into_iter()
        .enumerate()
        .map(|(kind, (opening, rcvbuf))| {
            let s = Arc::clone(&s);
            std::thread::spawn(move || {
                let mut open: Vec<TcpStream> = Vec::new();
                let mut connects = 0u32;
                while Instant::now() < until {
                    // Each connection: topped up to 24 (more than the
                    // address may hold), a slowloris line or a probe
                    // written, and replaced when the server closed it.
                    while open.len() < 24 {
                        let Ok(mut c) = dial(&s, [127, 0, 0, 2], rcvbuf) else {
                            break;
                        };
                        connects += 1;
                        let opening = if kind == 2 {
                            opening.repeat(200)
                        } else {
                            opening.to_string()
                        };
                        c.set_write_timeout(Some(Duration::from_millis(50))).unwrap();
                        let _ = c.write_all(opening.as_bytes());
                        open.push(c);
                    }
                    open.retain_mut(|c| match kind {
                        0 => c.write_all(b"X-Slow: 1\r\n").is_ok(),
                        2 => c.write_all(b"\r\n").is_ok(),
                        _ => {
                            c.set_nonblocking(true).unwrap();
                            let mut buf = [0u8; 4096];
                            let alive = match c.read(&mut buf) {
                                Ok(0) => false,
                                Ok(_) => true,
                                Err(e) => e.kind() == std::io::ErrorKind::WouldBlock,
                            };
                            c.set_nonblocking(false).unwrap();
                            alive
                        }
                    });
                    std::thread::sleep(Duration::from_millis(100));
                }
                connects
            })
        })
        .collect();
    let (sent, slowest) = feed_until(&s, token, until);
    let connects: u32 = floods.into_iter().map(|f| f.join().unwrap()).sum();
    assert!(connects > 100, "the flood made only {connects} connections");
    let (_, board) = ask(&s, "GET", "/api/agents/h", "", None);
    let board: serde_json::Value = serde_json::from_str(&board).unwrap();
    assert_eq!(board["ticks"], sent, "{board}");
    eprintln!("{sent} frames answered during a flood of {connects} connections; slowest {slowest:?}");
}

/// A flood from the healthy client's own address (the review's scripts
/// run on one machine): slowloris heads and idle connections hold every
/// connection 127.0.0.1 may open, yet a request that shows the token is
/// served within a second, throughout (its head is read to look for the
/// token, then it is served from a small reserve); one without the token
/// is answered 503 meanwhile.
#[test]
fn a_flood_from_the_clients_own_address_leaves_the_token_answered() {
    let token = "same-address-token-0123456789";
    let s = with_agent_h(
        Limits {
            header_timeout: Duration::from_secs(2),
            body_timeout: Duration::from_secs(2),
            write_timeout: Duration::from_secs(2),
            max_connections: 32,
            max_streams: 8,
            max_per_client: 8,
        },
        token,
    );
    let until = Instant::now() + Duration::from_secs(4);
    let flood = {
        let s = Arc::clone(&s);
        std::thread::spawn(move || {
            let mut open: Vec<TcpStream> = Vec::new();
            let mut connects = 0u32;
            while Instant::now() < until {
                // Topped up to more than the address may hold: a slowloris
                // head, a line every 100 ms, replaced when closed.
                while open.len() < 24 {
                    let Ok(mut c) = dial(&s, [127, 0, 0, 1], None) else {
                        break;
                    };
                    connects += 1;
                    c.set_write_timeout(Some(Duration::from_millis(50))).unwrap();
                    let _ = c.write_all(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n");
                    open.push(c);
                }
                open.retain_mut(|c| c.write_all(b"X-Slow: 1\r\n").is_ok());
                std::thread::sleep(Duration::from_millis(100));
            }
            connects
        })
    };
    std::thread::sleep(Duration::from_millis(300));
    let (refused, _) = ask(&s, "GET", "/api/agents", "", None);
    assert_eq!(refused, 503, "the flood fills the address's connections");
    let (sent, _) = feed_until(&s, token, until);
    let connects = flood.join().unwrap();
    assert!(connects > 24, "the flood made only {connects} connections");
    let (_, board) = ask(&s, "GET", "/api/agents/h", "", Some(token));
    let board: serde_json::Value = serde_json::from_str(&board).unwrap();
    assert_eq!(board["ticks"], sent, "{board}");
}

/// N11: a request needs exactly one `Host` that names the server: none, or
/// two (in either order), is 400; a foreign name is 403, also as the
/// authority of an absolute-form target; IP addresses, `localhost` and the
/// names allowed (`--allow-host`, any case, a final dot) are served.
#[test]
fn a_request_names_the_server_in_one_host() {
    let s = server_with(
        quick(),
        Access {
            hosts: vec!["robot.example".to_string()],
            ..Access::default()
        },
    );
    let port = s.addr().port();
    let raw = |head: &str| {
        let mut c = connect(&s);
        write!(c, "{head}Connection: close\r\n\r\n").unwrap();
        status_of(&until_ended(&mut c))
    };
    assert_eq!(raw("GET /api/agents HTTP/1.1\r\n"), 400);
    assert_eq!(
        raw("POST /api/agents HTTP/1.0\r\nContent-Type: application/json\r\nContent-Length: 0\r\n"),
        400
    );
    assert_eq!(
        raw("GET /api/agents HTTP/1.1\r\nHost: evil.example\r\nHost: 127.0.0.1\r\n"),
        400
    );
    assert_eq!(
        raw("GET /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\nHost: evil.example\r\n"),
        400
    );
    assert_eq!(
        raw("GET http://evil.example/api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\n"),
        403
    );
    for foreign in [
        "evil.example",
        "127.0.0.1.nip.io",
        "127.0.0.1:99999",
        "robot.example.evil",
        "",
    ] {
        assert_eq!(
            raw(&format!("GET /api/agents HTTP/1.1\r\nHost: {foreign}\r\n")),
            403,
            "{foreign}"
        );
    }
    for own in [
        format!("127.0.0.1:{port}"),
        format!("[::1]:{port}"),
        "localhost".to_string(),
        format!("ROBOT.example.:{port}"),
        "10.1.2.3".to_string(),
    ] {
        assert_eq!(
            raw(&format!("GET /api/agents HTTP/1.1\r\nHost: {own}\r\n")),
            200,
            "{own}"
        );
    }
}

/// `appraise serve` with `extra`, its stderr until `until` is said (or
/// it exits): the lines and the exit status (`None` while it runs; it is
/// then ended).
fn start(shell: Option<&str>, extra: &[&str], env: &[(&str, &str)], until: &str) -> (String, Option<i32>) {
    let bin = env!("CARGO_BIN_EXE_appraise");
    let mut command = match shell {
        Some(prefix) => {
            let mut c = std::process::Command::new("sh");
            c.arg("-c")
                .arg(format!("{prefix} && exec \"$0\" serve \"$@\""))
                .arg(bin);
            c
        }
        None => {
            let mut c = std::process::Command::new(bin);
            c.arg("serve");
            c
        }
    };
    command
        .args(extra)
        .env_remove("APPRAISE_TOKEN")
        .envs(env.iter().copied())
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    let mut child = command.spawn().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let mut said = String::new();
    let deadline = Instant::now() + Duration::from_secs(20);
    while let Ok(line) = rx.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
        said.push_str(&line);
        said.push('\n');
        if line.contains(until) {
            break;
        }
    }
    let code = match child.try_wait().unwrap() {
        Some(status) => status.code(),
        None => {
            std::thread::sleep(Duration::from_millis(100));
            match child.try_wait().unwrap() {
                Some(status) => status.code(),
                None => {
                    let _ = child.kill();
                    let _ = child.wait();
                    None
                }
            }
        }
    };
    (said, code)
}

/// N5, N9: an empty `--token` or `APPRAISE_TOKEN` is an error (before, it
/// turned the token off, even over a set `APPRAISE_TOKEN`), and so is a
/// token a header cannot carry as typed; start-up says whether changes
/// need the token.
#[test]
fn the_token_means_what_it_says_at_start_up() {
    let good = ("APPRAISE_TOKEN", "0123456789abcdef0123");
    let (said, code) = start(None, &["127.0.0.1:0", "--token", ""], &[good], "error");
    assert_eq!(code, Some(2), "{said}");
    assert!(said.contains("--token is empty"), "{said}");
    let (said, code) = start(None, &["127.0.0.1:0"], &[("APPRAISE_TOKEN", "")], "error");
    assert_eq!(code, Some(2), "{said}");
    assert!(said.contains("APPRAISE_TOKEN is empty"), "{said}");
    for bad in [
        "éééééééééééééééé",
        "ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ",
        "0123456789 abcdef",
        "0123456789abcde",
    ] {
        let (said, code) = start(None, &["127.0.0.1:0", "--token", bad], &[], "error");
        assert_eq!(code, Some(2), "{bad}: {said}");
        assert!(said.contains("visible ASCII"), "{said}");
    }
    let (said, code) = start(None, &["127.0.0.1:0"], &[good], "token");
    assert_eq!(code, None, "{said}");
    assert!(said.contains("changing agents needs the token"), "{said}");
    let (said, code) = start(None, &["127.0.0.1:0"], &[], "token");
    assert_eq!(code, None, "{said}");
    assert!(said.contains("no token: any client"), "{said}");
}

/// A profile with a channel called `agent` cannot be served: the
/// many-agent stream names its agents by that key (`run --agents`
/// refuses the same key).
#[test]
fn a_profile_whose_channel_is_the_agent_key_is_refused() {
    let dir = common::profile_copy();
    let percepts = dir.path().join("emotions/percepts.toml");
    let text = std::fs::read_to_string(&percepts).unwrap();
    std::fs::write(&percepts, format!("{text}\n[channels.agent]\ntype = \"bool\"\n")).unwrap();
    let profile = dir.path().to_str().unwrap();
    let (said, code) = start(None, &["127.0.0.1:0", "--profile", profile], &[], "error");
    assert_eq!(code, Some(1), "{said}");
    assert!(said.contains("`agent` is a channel of the profile"), "{said}");
}

/// N6: serving an address other machines can reach without a token needs
/// `--no-token-on-network`; refused before anything is bound.
#[test]
fn a_network_bind_without_a_token_needs_a_flag() {
    // An address this machine does not have first: should the check be
    // missing, it fails to bind instead of listening on every interface.
    for addr in ["192.0.2.1:0", "0.0.0.0:0", "[::]:0"] {
        let (said, code) = start(None, &[addr], &[], "error");
        assert_eq!(code, Some(2), "{addr}: {said}");
        assert!(said.contains("--no-token-on-network"), "{addr}: {said}");
    }
    let (said, code) = start(None, &["127.0.0.1:0", "--allow-host", "bad name"], &[], "error");
    assert_eq!(code, Some(2), "{said}");
    assert!(said.contains("is not a host name"), "{said}");
}

/// N10: a `--max-connections` above what the process may open is refused,
/// and the default is lowered to fit, so that a full server answers 503
/// instead of failing to accept (before, clients timed out).
#[test]
fn the_connection_cap_fits_the_file_limit() {
    let (said, code) = start(
        Some("ulimit -n 128"),
        &["127.0.0.1:0", "--max-connections", "512"],
        &[],
        "error",
    );
    assert_eq!(code, Some(2), "{said}");
    assert!(
        said.contains("--max-connections 512 is more than this process may open"),
        "{said}"
    );
    // The default cap, lowered: 60 idle connections fill it, the next is told.
    let bin = env!("CARGO_BIN_EXE_appraise");
    let mut child = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -n 128 && exec \"$0\" serve 127.0.0.1:0")
        .arg(bin)
        .env_remove("APPRAISE_TOKEN")
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut said = String::new();
    let addr = loop {
        let Some(Ok(line)) = lines.next() else {
            panic!("no address: {said}")
        };
        said.push_str(&line);
        if let Some(rest) = line.strip_prefix("HTTP API and dashboard at http://") {
            break rest.trim().to_string();
        }
    };
    assert!(said.contains("warning: at most"), "{said}");
    let idle: Vec<TcpStream> = (0..60).map(|_| TcpStream::connect(&addr).unwrap()).collect();
    std::thread::sleep(Duration::from_millis(300));
    let mut probe = TcpStream::connect(&addr).unwrap();
    probe.set_read_timeout(Some(Duration::from_secs(3))).unwrap();
    let _ = probe.write_all(b"GET /api/agents HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    let mut got = Vec::new();
    let read = probe.read_to_end(&mut got);
    drop(idle);
    let _ = child.kill();
    let _ = child.wait();
    let got = String::from_utf8_lossy(&got);
    assert!(read.is_ok() && status_of(&got) == 503, "{read:?} {got:?}");
}

/// N12: the book's chapter on the server says what it does: every flag of
/// `serve --help` is named, each bound is the one the server uses, and
/// nothing says the limits are still missing; the README's short part
/// gives the same figures.
#[test]
fn the_docs_state_the_servers_limits() {
    use appraise::serve::limits::{BODY_TIMEOUT, HEADER_TIMEOUT, MAX_CONNECTIONS, MAX_PER_CLIENT, WRITE_TIMEOUT};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let page = std::fs::read_to_string(root.join("docs/src/http.md")).unwrap();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let help = common::appraise(&["serve", "--help"]).stdout;
    // The flags a line of the options starts with (`-h, --help`, `--seed <N>`).
    let flags: Vec<&str> = help
        .lines()
        .filter(|l| l.trim_start().starts_with('-'))
        .filter_map(|l| {
            l.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
                .find(|w| w.starts_with("--"))
        })
        .filter(|w| !matches!(*w, "--help" | "--version" | "--color"))
        .collect();
    assert!(flags.contains(&"--max-per-client"), "{help}");
    for flag in flags {
        assert!(
            page.contains(&format!("`{flag}")),
            "docs/src/http.md does not name {flag}"
        );
    }
    for (row, bound) in [
        ("| a request's head", HEADER_TIMEOUT),
        ("| a request's body", BODY_TIMEOUT),
        ("| a write the client takes nothing of", WRITE_TIMEOUT),
    ] {
        let line = page
            .lines()
            .find(|l| l.starts_with(row))
            .unwrap_or_else(|| panic!("no row {row}"));
        assert!(line.contains(&format!("| {} s |", bound.as_secs())), "{line}");
    }
    for (flag, n) in [
        ("--max-connections", MAX_CONNECTIONS),
        ("--max-per-client", MAX_PER_CLIENT),
    ] {
        assert!(page.contains(&format!("`{flag}` ({n})")), "{flag}");
        assert!(readme.contains(&format!("`{flag}` ({n})")), "README: {flag}");
    }
    let seconds = format!(
        "({}, {}, {} s)",
        HEADER_TIMEOUT.as_secs(),
        BODY_TIMEOUT.as_secs(),
        WRITE_TIMEOUT.as_secs()
    );
    assert!(readme.contains(&seconds), "README: {seconds}");
    for doc in [&page, &readme] {
        assert!(!doc.contains("Not yet"), "a doc says a limit is missing");
    }
}

/// A small fixed-seed generator (xorshift64*): the fuzz below is the same
/// sequence on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn pick<'a>(&mut self, from: &[&'a str]) -> &'a str {
        from[self.below(from.len())]
    }
}

/// One hostile request (or several, pipelined) of the review's fuzzer's
/// shapes: mutated request lines, headers, chunked bodies, pipelining and
/// JSON bodies per route, then a few bytes flipped.
fn hostile(rng: &mut Rng) -> Vec<u8> {
    const METHODS: &[&str] = &[
        "GET", "POST", "DELETE", "HEAD", "PUT", "OPTIONS", "G\0T", "get", "PO ST", "",
    ];
    const PATHS: &[&str] = &[
        "/",
        "/app.js",
        "/api/profile",
        "/api/agents",
        "/api/agents/a",
        "/api/agents/a/frames",
        "/api/frames",
        "/api/agents/a/live",
        "/api/agents/a/events",
        "/api/agents/../frames",
        "/api/agents/%2e%2e",
        "/api/agents/a%00",
        "*",
        "http://evil.example/api/agents",
        "/api/agents/\u{ff}",
        "//",
        "/api/agents/a/frames?x=1",
    ];
    const VERSIONS: &[&str] = &[
        "HTTP/1.1",
        "HTTP/1.0",
        "HTTP/2.0",
        "HTTP/0.9",
        "HTTP/1.10",
        "",
        "HTTP/1.1 x",
    ];
    const BODIES: &[&str] = &[
        r#"{"id": "a", "seed": 7}"#,
        r#"{"id": 1}"#,
        r#"{"id": "..", "seed": -1}"#,
        r#"{"seed": 1e400}"#,
        r#"{"t": 0.1, "distance": 1.5}"#,
        r#"{"t": NaN}"#,
        r#"{"t": 1e308, "face": "yes"}"#,
        "{}\n{}\n{\"t\": -0}",
        r#"{"agent": "b", "t": 1}"#,
        r#"{"agent": "c", "end": true}"#,
        r#"{"agent": ".", "t": 1}"#,
        "[[[[[[[[[[",
        "{\"t\": 1, \"t\": 2}",
        "\u{feff}{}",
        "\"\\ud800\"",
        "{\"id\": \"a\"",
        "null",
        "",
    ];
    const HEADERS: &[&str] = &[
        "Content-Type: application/json",
        "Content-Type: text/plain",
        "Content-Length: -1",
        "Content-Length: 18446744073709551616",
        "Content-Length: 1e3",
        "Content-Length: +5",
        "Content-Length: 3, 3",
        "Transfer-Encoding: chunked",
        "Transfer-Encoding: gzip",
        "Transfer-Encoding: chunked, identity",
        "Expect: 100-continue",
        "Upgrade: h2c",
        "Connection: Upgrade",
        "Origin: http://evil.example",
        "Origin: null",
        "Host: evil.example",
        "Host: 127.0.0.1",
        "X-Folded: a\r\n b",
        "Bad Name: x",
        "X-Nul: a\0b",
        "Authorization: Bearer nope",
        "Connection: close",
    ];
    let mut out = Vec::new();
    let requests = if rng.below(8) == 0 { 2 + rng.below(12) } else { 1 };
    for _ in 0..requests {
        let method = rng.pick(METHODS);
        let path = rng.pick(PATHS);
        let version = rng.pick(VERSIONS);
        out.extend_from_slice(format!("{method} {path} {version}\r\n").as_bytes());
        if rng.below(10) != 0 {
            out.extend_from_slice(b"Host: 127.0.0.1\r\n");
        }
        if rng.below(2) == 0 {
            out.extend_from_slice(b"Content-Type: application/json\r\n");
        }
        for _ in 0..rng.below(4) {
            out.extend_from_slice(rng.pick(HEADERS).as_bytes());
            out.extend_from_slice(b"\r\n");
        }
        if rng.below(30) == 0 {
            out.extend_from_slice(format!("X-Big: {}\r\n", "x".repeat(rng.below(100_000))).as_bytes());
        }
        let body = rng.pick(BODIES).repeat(1 + rng.below(4));
        match rng.below(3) {
            0 => out.extend_from_slice(format!("Content-Length: {}\r\n\r\n{body}", body.len()).as_bytes()),
            1 => {
                out.extend_from_slice(b"Transfer-Encoding: chunked\r\n\r\n");
                for piece in body.as_bytes().chunks(1 + rng.below(8)) {
                    let size = match rng.below(12) {
                        0 => "zz".to_string(),
                        1 => "ffffffffffffffffff".to_string(),
                        2 => format!("{:x};ext={}", piece.len(), "e".repeat(rng.below(200))),
                        _ => format!("{:x}", piece.len()),
                    };
                    out.extend_from_slice(size.as_bytes());
                    out.extend_from_slice(b"\r\n");
                    out.extend_from_slice(piece);
                    if rng.below(15) != 0 {
                        out.extend_from_slice(b"\r\n");
                    }
                }
                if rng.below(10) != 0 {
                    out.extend_from_slice(b"0\r\n");
                    if rng.below(5) == 0 {
                        out.extend_from_slice(b"X-Trailer: DELETE /api/agents/good HTTP/1.1\r\n");
                    }
                    out.extend_from_slice(b"\r\n");
                }
            }
            _ => out.extend_from_slice(b"\r\n"),
        }
    }
    for _ in 0..rng.below(3) {
        if !out.is_empty() {
            let at = rng.below(out.len());
            out[at] = rng.next() as u8;
        }
    }
    out
}

/// Item 8: hostile bytes of the review's fuzzer's shapes, from two
/// threads for a few seconds with a fixed seed: no answer is a 5xx, every
/// connection is answered or closed within 5 s (none hangs), the server is
/// alive after, and an agent fed good frames meanwhile ticked each once.
#[test]
fn hostile_requests_get_no_5xx_and_no_hang() {
    let s = Arc::new(server(Limits {
        header_timeout: Duration::from_secs(1),
        body_timeout: Duration::from_secs(1),
        write_timeout: Duration::from_secs(1),
        max_connections: 256,
        max_per_client: 256,
        ..Limits::default()
    }));
    assert_eq!(ask(&s, "POST", "/api/agents", r#"{"id": "good"}"#, None).0, 201);
    let until = Instant::now() + Duration::from_secs(4);
    let workers: Vec<_> = (0..2u64)
        .map(|worker| {
            let s = Arc::clone(&s);
            std::thread::spawn(move || {
                let mut rng = Rng(0x9E37_79B9_7F4A_7C15 ^ (worker + 1));
                let (mut sent, mut fed) = (0u32, 0u32);
                while Instant::now() < until && sent < 3000 {
                    let request = hostile(&mut rng);
                    let mut c = connect(&s);
                    c.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
                    c.set_write_timeout(Some(Duration::from_secs(2))).unwrap();
                    let _ = c.write_all(&request);
                    let _ = c.shutdown(Shutdown::Write);
                    let got = until_ended(&mut c);
                    for answer in got.match_indices("HTTP/1.1 ").map(|(at, _)| &got[at..]) {
                        let status = status_of(answer);
                        assert!(
                            !(500..600).contains(&status),
                            "{status} for {:?}",
                            String::from_utf8_lossy(&request[..request.len().min(400)])
                        );
                    }
                    sent += 1;
                    if sent % 10 == 0 {
                        let (status, body) = ask(&s, "POST", "/api/agents/good/frames", "{}", None);
                        assert_eq!(status, 200, "{body}");
                        fed += 1;
                    }
                }
                (sent, fed)
            })
        })
        .collect();
    let (mut sent, mut fed) = (0, 0);
    for w in workers {
        let (a, b) = w.join().unwrap();
        sent += a;
        fed += b;
    }
    assert!(sent > 200, "only {sent} hostile requests in the time");
    let (status, board) = ask(&s, "GET", "/api/agents/good", "", None);
    assert_eq!(status, 200, "{board}");
    let board: serde_json::Value = serde_json::from_str(&board).unwrap();
    assert_eq!(board["ticks"], fed, "{board}");
    eprintln!("{sent} hostile requests, {fed} good frames");
}
