//! The token's way through a full server: a connection over a cap is
//! looked at for its request head (at once, then for [`PEEK_TIMEOUT`] in a
//! pool of its own, then, unfinished, for [`VET_TIMEOUT`] in the answers'
//! pool); one that shows the token is served from a small reserve, one
//! request only, so that floods from the client's own address cannot hold
//! it out. The rest get `503`, or are closed (a head that never ends).

use std::io;
use std::sync::Arc;
use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// How long a connection over a cap is first looked at for its request
/// head: a client sends it with its connection.
pub(super) const PEEK_TIMEOUT: Duration = Duration::from_millis(10);

/// How long a connection over a cap has to show the token (when the
/// server has one) before it is answered `503`.
pub(super) const VET_TIMEOUT: Duration = Duration::from_millis(200);

/// A connection over a cap on a server with a token: handed back with its
/// head and a place in the reserve if the head shows the token (to be
/// served), answered `503` if it shows a head without it, closed if it
/// shows none in time.
pub(super) async fn over_cap(
    stream: TcpStream,
    token: &str,
    (vetted, answering): (Arc<Semaphore>, Arc<Semaphore>),
    peek: OwnedSemaphorePermit,
) -> Option<(TcpStream, Vec<u8>, OwnedSemaphorePermit)> {
    let mut head = Vec::new();
    if tokio::time::timeout(PEEK_TIMEOUT, stream.readable()).await.is_ok() {
        let mut buf = [0u8; 4096];
        while head.len() < 16 * 1024 {
            match stream.try_read(&mut buf) {
                Ok(n) if n > 0 => head.extend_from_slice(buf.get(..n).unwrap_or_default()),
                _ => break,
            }
        }
    }
    drop(peek);
    let vetting = if ends_head(&head) {
        match shows_token(&head, token) {
            true => Vetted::Token(stream, head),
            false => Vetted::Not(stream),
        }
    } else {
        // Unfinished: a longer look, in the answers' pool (a slowloris's
        // head never ends, and it is closed without an answer).
        let answer = Arc::clone(&answering).try_acquire_owned().ok()?;
        let vetting = vet(stream, head, token).await;
        drop(answer);
        vetting
    };
    match vetting {
        Vetted::Token(stream, head) => match vetted.try_acquire_owned() {
            Ok(reserve) => return Some((stream, head, reserve)),
            Err(_) => {
                if let Ok(answer) = answering.try_acquire_owned() {
                    busy(stream).await;
                    drop(answer);
                }
            }
        },
        Vetted::Not(stream) => {
            if let Ok(answer) = answering.try_acquire_owned() {
                busy(stream).await;
                drop(answer);
            }
        }
        Vetted::Gone | Vetted::Unfinished => {}
    }
    None
}

/// The request head a connection has sent already, if it is whole and
/// shows the token (read without waiting).
pub(super) fn shown_at_once(stream: &TcpStream, token: &str) -> Option<Vec<u8>> {
    let mut buf = [0u8; 4096];
    let n = stream.try_read(&mut buf).ok()?;
    let head = buf.get(..n)?.to_vec();
    (ends_head(&head) && shows_token(&head, token)).then_some(head)
}

/// What a connection over a cap showed within [`VET_TIMEOUT`].
enum Vetted {
    /// A request head with the token, and its bytes (read, to be replayed).
    Token(TcpStream, Vec<u8>),
    /// A whole head without the token.
    Not(TcpStream),
    /// No whole head in time.
    Unfinished,
    /// The client went away.
    Gone,
}

/// Whether `head` holds a whole request head.
fn ends_head(head: &[u8]) -> bool {
    head.windows(4).any(|w| w == b"\r\n\r\n")
}

/// Read a connection's first request head (`head` holds what was read of
/// it already; for at most [`VET_TIMEOUT`], at most 16 KiB) and look for
/// `Authorization: Bearer <token>` in it.
async fn vet(mut stream: TcpStream, mut head: Vec<u8>, token: &str) -> Vetted {
    let read = tokio::time::timeout(VET_TIMEOUT, async {
        let mut buf = [0u8; 2048];
        while !ends_head(&head) && head.len() < 16 * 1024 {
            match stream.read(&mut buf).await {
                Ok(0) | Err(_) => return false,
                Ok(n) => head.extend_from_slice(buf.get(..n).unwrap_or_default()),
            }
        }
        true
    })
    .await;
    match read {
        Ok(true) if shows_token(&head, token) => Vetted::Token(stream, head),
        Err(_) => Vetted::Unfinished,
        Ok(false) => Vetted::Gone,
        _ => Vetted::Not(stream),
    }
}

/// Whether a request head carries `Authorization: Bearer <token>`
/// (compared in a time that depends only on the lengths).
fn shows_token(head: &[u8], token: &str) -> bool {
    let text = String::from_utf8_lossy(head);
    text.split("\r\n")
        .skip(1)
        .take_while(|line| !line.is_empty())
        .any(|line| {
            line.split_once(':').is_some_and(|(name, value)| {
                name.trim().eq_ignore_ascii_case("authorization")
                    && value
                        .trim()
                        .strip_prefix("Bearer ")
                        .is_some_and(|shown| super::gate::same(shown.as_bytes(), token.as_bytes()))
            })
        })
}

/// The answer to a connection over a cap.
const BUSY: &[u8] = b"HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/json\r\nconnection: close\r\nretry-after: 1\r\ncontent-length: 58\r\n\r\n{\"error\":\"too many connections are open: try again later\"}";

/// Answer a connection over the cap: the 503, then a clean close. What
/// the client sent is read and dropped for a moment first, so that the
/// close is not a reset that could cost the client the answer.
pub(super) async fn busy(mut stream: TcpStream) {
    let answer = async {
        stream.write_all(BUSY).await?;
        stream.shutdown().await?;
        let mut sink = [0u8; 1024];
        while stream.read(&mut sink).await? > 0 {}
        Ok::<_, io::Error>(())
    };
    let _ = tokio::time::timeout(Duration::from_secs(1), answer).await;
}
