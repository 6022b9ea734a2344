//! Reading JSON Lines with a bound on line length, so that a garbage stream
//! (a multi-megabyte line, no newline at all) cannot grow memory without
//! bound. An over-long line is reported and skipped; reading goes on.

use std::io::{self, BufRead};

/// Longest line accepted, in bytes.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// The UTF-8 byte-order mark, skipped at the start of a stream.
const BOM: &[u8] = b"\xef\xbb\xbf";

/// A line that could not be used as text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LineError {
    /// Longer than [`MAX_LINE_BYTES`]; the rest of it was skipped.
    TooLong(usize),
    /// Not valid UTF-8 at this byte offset.
    NotUtf8(usize),
}

impl std::fmt::Display for LineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LineError::TooLong(n) => write!(f, "line is longer than {n} bytes; skipped"),
            LineError::NotUtf8(at) => write!(f, "not valid UTF-8 (at byte {at})"),
        }
    }
}

/// Reads lines into one reused buffer.
pub struct LineReader<R> {
    inner: R,
    buf: Vec<u8>,
    line: u64,
    limit: usize,
}

impl<R: BufRead> LineReader<R> {
    /// Wrap a buffered reader.
    pub fn new(inner: R) -> Self {
        LineReader {
            inner,
            buf: Vec::with_capacity(4096),
            line: 0,
            limit: MAX_LINE_BYTES,
        }
    }

    /// Use another line-length limit (for tests).
    pub fn with_limit(mut self, limit: usize) -> Self {
        self.limit = limit;
        self
    }

    /// The next line without its line break: `Ok(None)` at the end of the
    /// stream, `Ok(Some((number, Ok(text))))` for a line, or a line error.
    pub fn next_line(&mut self) -> io::Result<Option<(u64, Result<&str, LineError>)>> {
        self.buf.clear();
        let mut too_long = false;
        let mut any = false;
        loop {
            let chunk = match self.inner.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if chunk.is_empty() {
                break;
            }
            any = true;
            let (take, done) = match memchr::memchr(b'\n', chunk) {
                Some(i) => (i, true),
                None => (chunk.len(), false),
            };
            if !too_long {
                let room = self.limit.saturating_sub(self.buf.len());
                if take > room {
                    too_long = true;
                    self.buf.clear();
                } else {
                    self.buf.extend_from_slice(chunk.get(..take).unwrap_or(&[]));
                }
            }
            self.inner.consume(if done { take + 1 } else { take });
            if done {
                break;
            }
        }
        if !any {
            return Ok(None);
        }
        self.line += 1;
        if too_long {
            return Ok(Some((self.line, Err(LineError::TooLong(self.limit)))));
        }
        if self.buf.last() == Some(&b'\r') {
            self.buf.pop();
        }
        // Files saved by some Windows tools start with a byte-order mark.
        if self.line == 1 && self.buf.starts_with(BOM) {
            self.buf.drain(..BOM.len());
        }
        let line = self.line;
        Ok(Some((
            line,
            std::str::from_utf8(&self.buf).map_err(|e| LineError::NotUtf8(e.valid_up_to())),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(input: &[u8], limit: usize) -> Vec<(u64, Result<String, LineError>)> {
        let mut r = LineReader::new(input).with_limit(limit);
        let mut out = Vec::new();
        while let Some((n, l)) = r.next_line().unwrap() {
            out.push((n, l.map(str::to_string)));
        }
        out
    }

    #[test]
    fn splits_bounds_and_flags_bad_bytes() {
        let got = all(b"a\r\nbbbbbbbbbb\n\xff\nlast", 5);
        assert_eq!(
            got,
            vec![
                (1, Ok("a".to_string())),
                (2, Err(LineError::TooLong(5))),
                (3, Err(LineError::NotUtf8(0))),
                (4, Ok("last".to_string())),
            ]
        );
        assert!(all(b"", 5).is_empty());
    }
}
