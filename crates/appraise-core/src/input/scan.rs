//! The plain frame, scanned without serde: one flat JSON object whose keys
//! and strings have no escapes and whose values are `true`, `false`,
//! `null`, strings and non-negative numbers.
//!
//! Nearly every recorded frame is such an object, and scanning it directly
//! is several times cheaper than serde_json's general machinery. Anything
//! else (an escape, a nested value, a negative number, a syntax error) is
//! declined, and the caller decodes the line with serde, which then also
//! says what is wrong: this path never decides an error. Numbers are
//! correctly rounded, as serde_json's `float_roundtrip` gives: short ones
//! by one exact division, any other by the standard library's parser, so
//! either path yields the same bits (`tests/decode.rs` compares them on
//! generated lines).

/// A value of the plain frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Value<'a> {
    /// `null`.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// A non-negative number.
    Number(f64),
    /// A string without escapes.
    Str(&'a str),
}

/// Hand each member of a plain frame to `each`, in order. Returns whether
/// the whole line was a plain frame and `each` took every member; on
/// `false` nothing is known about the line.
pub(super) fn members<'a>(line: &'a str, each: impl FnMut(&'a str, Value<'a>) -> bool) -> bool {
    struct ByText<F>(F);
    impl<'a, F: FnMut(&'a str, Value<'a>) -> bool> Members<'a> for ByText<F> {
        fn member(&mut self, _: usize, key: Key<'a>, value: Value<'a>) -> bool {
            match key {
                Key::Text(key) => (self.0)(key, value),
                // Never: this visitor expects no key.
                Key::Expected => false,
            }
        }
    }
    visit(line, &mut ByText(each))
}

/// A member's key: its text, or the key the visitor expected there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Key<'a> {
    /// The key at this place was [`Members::expected`]'s.
    Expected,
    /// Any other key.
    Text(&'a str),
}

/// What takes the members of a plain frame, and may know its keys before
/// they are read: the lines of a recording have the same keys in the same
/// order, so a key checked byte for byte against the expected one needs
/// neither a scan for its end nor a lookup.
pub(super) trait Members<'a> {
    /// The key likely at member `k`, without its quotes. It must have no
    /// quote, backslash or control character, as a scanned key has none.
    fn expected(&self, k: usize) -> Option<&[u8]> {
        let _ = k;
        None
    }

    /// Member `k`; `false` declines the line.
    fn member(&mut self, k: usize, key: Key<'a>, value: Value<'a>) -> bool;
}

/// [`members`] through a [`Members`] visitor.
pub(super) fn visit<'a>(line: &'a str, to: &mut impl Members<'a>) -> bool {
    let mut s = Scanner { text: line, at: 0 };
    s.skip_ws();
    if !s.eat(b'{') {
        return false;
    }
    s.skip_ws();
    if !s.eat(b'}') {
        let mut k = 0;
        loop {
            let key = match to.expected(k) {
                Some(expected) if s.quoted(expected) => Key::Expected,
                _ => match s.string() {
                    Some(text) => Key::Text(text),
                    None => return false,
                },
            };
            s.skip_ws();
            if !s.eat(b':') {
                return false;
            }
            s.skip_ws();
            let Some(value) = s.value() else { return false };
            if !to.member(k, key, value) {
                return false;
            }
            k += 1;
            s.skip_ws();
            if s.eat(b'}') {
                break;
            }
            if !s.eat(b',') {
                return false;
            }
            s.skip_ws();
        }
    }
    s.skip_ws();
    s.at == line.len()
}

/// Whether two byte strings are equal, compared a word at a time: the keys
/// and symbols of frames are short, and a call to `memcmp` costs more than
/// comparing them.
#[inline]
pub(super) fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let (mut x, mut y) = (a.chunks_exact(8), b.chunks_exact(8));
    let words = (&mut x).zip(&mut y).all(|(p, q)| word(p) == word(q));
    words && x.remainder().iter().zip(y.remainder()).all(|(p, q)| p == q)
}

/// Eight bytes as a word.
#[inline(always)]
fn word(bytes: &[u8]) -> u64 {
    let mut w = [0u8; 8];
    w.copy_from_slice(bytes.get(..8).unwrap_or(&[0; 8]));
    u64::from_le_bytes(w)
}

struct Scanner<'a> {
    text: &'a str,
    at: usize,
}

impl<'a> Scanner<'a> {
    fn peek(&self) -> Option<u8> {
        self.text.as_bytes().get(self.at).copied()
    }

    fn eat(&mut self, byte: u8) -> bool {
        let hit = self.peek() == Some(byte);
        self.at += usize::from(hit);
        hit
    }

    fn skip_ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.at += 1;
        }
    }

    /// Whether `"key"` comes next (a key without special bytes): if so,
    /// step over it.
    fn quoted(&mut self, key: &[u8]) -> bool {
        let rest = self.text.as_bytes().get(self.at..).unwrap_or(&[]);
        let hit = rest.first() == Some(&b'"')
            && rest.get(key.len() + 1) == Some(&b'"')
            && rest.get(1..key.len() + 1).is_some_and(|k| same(k, key));
        if hit {
            self.at += key.len() + 2;
        }
        hit
    }

    /// A string without escapes or control characters (serde_json refuses
    /// the latter).
    fn string(&mut self) -> Option<&'a str> {
        if !self.eat(b'"') {
            return None;
        }
        let start = self.at;
        let rest = self.text.as_bytes().get(start..)?;
        let len = string_end(rest)?;
        if rest.get(len) != Some(&b'"') {
            return None;
        }
        self.at = start + len + 1;
        // The quote is ASCII, so both ends fall on character boundaries.
        self.text.get(start..start + len)
    }

    fn value(&mut self) -> Option<Value<'a>> {
        match self.peek()? {
            b'"' => self.string().map(Value::Str),
            b't' => self.word("true", Value::Bool(true)),
            b'f' => self.word("false", Value::Bool(false)),
            b'n' => self.word("null", Value::Null),
            b'0'..=b'9' => self.number().map(Value::Number),
            _ => None,
        }
    }

    fn word(&mut self, word: &str, value: Value<'a>) -> Option<Value<'a>> {
        let rest = self.text.get(self.at..)?;
        rest.starts_with(word).then(|| {
            self.at += word.len();
            value
        })
    }

    /// A JSON number without a sign: `0` or a digit run not starting with
    /// 0, an optional fraction, an optional exponent.
    ///
    /// A number of at most 15 digits without an exponent is the integer of
    /// its digits divided by a power of ten, both exact in an `f64`, so the
    /// one correctly rounded division gives the correctly rounded value
    /// (Clinger's fast path); any other parses with the standard library.
    fn number(&mut self) -> Option<f64> {
        let start = self.at;
        let (mut mantissa, mut digits) = (0u64, 0u32);
        if !self.eat(b'0') {
            self.digits(&mut mantissa, &mut digits)?;
        }
        let mut fraction = 0;
        if self.eat(b'.') {
            let before = digits;
            self.digits(&mut mantissa, &mut digits)?;
            fraction = digits - before;
        }
        if self.eat(b'e') || self.eat(b'E') {
            let _ = self.eat(b'+') || self.eat(b'-');
            self.digits(&mut 0, &mut 0)?;
        } else if digits <= 15 {
            if let Some(&scale) = POWERS_OF_TEN.get(fraction as usize) {
                return Some(mantissa as f64 / scale);
            }
        }
        self.text.get(start..self.at)?.parse().ok()
    }

    /// One or more digits, accumulated into `mantissa` while it has at most
    /// 15 (`digits` counts them all; the mantissa is then not used).
    fn digits(&mut self, mantissa: &mut u64, digits: &mut u32) -> Option<()> {
        let start = self.at;
        while let Some(d @ b'0'..=b'9') = self.peek() {
            if *digits < 15 {
                *mantissa = *mantissa * 10 + u64::from(d - b'0');
            }
            *digits = digits.saturating_add(1);
            self.at += 1;
        }
        (self.at > start).then_some(())
    }
}

/// 10^0 to 10^15, each exact in an `f64`.
const POWERS_OF_TEN: [f64; 16] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
];

/// The first quote, backslash or control character: eight bytes at a
/// time (a string is most of a frame's bytes). For each word, a byte's top
/// bit flags a hit; the lowest flag of each test is exact (a borrow can only
/// flag bytes above a true hit), so the lowest flag of all is the first hit.
fn string_end(bytes: &[u8]) -> Option<usize> {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const TOPS: u64 = 0x8080_8080_8080_8080;
    const QUOTES: u64 = ONES * b'"' as u64;
    const BACKSLASHES: u64 = ONES * b'\\' as u64;
    let below = |w: u64, n: u8| w.wrapping_sub(ONES * u64::from(n)) & !w & TOPS;
    let mut chunks = bytes.chunks_exact(8);
    let mut at = 0;
    for chunk in &mut chunks {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let w = u64::from_le_bytes(word);
        let hits = below(w ^ QUOTES, 1) | below(w ^ BACKSLASHES, 1) | below(w, 0x20);
        if hits != 0 {
            return Some(at + (hits.trailing_zeros() / 8) as usize);
        }
        at += 8;
    }
    let rest = chunks.remainder();
    rest.iter()
        .position(|&b| b == b'"' || b == b'\\' || b < 0x20)
        .map(|i| at + i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(line: &str) -> Option<Vec<(String, Value<'_>)>> {
        let mut out = Vec::new();
        members(line, |k, v| {
            out.push((k.to_string(), v));
            true
        })
        .then_some(out)
    }

    #[test]
    fn plain_frames_are_scanned() {
        let got = all(r#" { "t": 1.5, "a": true, "b" :false,"c":null, "d": "wave", "e": 0, "f": 2.5e-3 } "#).unwrap();
        let want = [
            ("t", Value::Number(1.5)),
            ("a", Value::Bool(true)),
            ("b", Value::Bool(false)),
            ("c", Value::Null),
            ("d", Value::Str("wave")),
            ("e", Value::Number(0.0)),
            ("f", Value::Number(2.5e-3)),
        ];
        assert_eq!(got.len(), want.len());
        for ((k, v), (wk, wv)) in got.iter().zip(want) {
            assert_eq!((k.as_str(), *v), (wk, wv));
        }
        assert_eq!(all("{}").unwrap().len(), 0);
    }

    /// Eight bytes at a time finds what a byte at a time finds, on strings
    /// of every length with a special byte at every place, or none.
    #[test]
    fn string_ends_are_found_a_word_at_a_time() {
        let naive = |b: &[u8]| b.iter().position(|&b| b == b'"' || b == b'\\' || b < 0x20);
        let fillers: [u8; 6] = [b'a', b' ', b'~', 0x7f, 0x80, 0xff];
        let specials: [u8; 6] = [b'"', b'\\', 0x00, 0x1f, b'\n', 0x01];
        let mut checked = 0;
        for len in 0..40 {
            for &fill in &fillers {
                let mut bytes = vec![fill; len];
                assert_eq!(string_end(&bytes), naive(&bytes));
                for at in 0..len {
                    for &special in &specials {
                        bytes[at] = special;
                        // A second hit later must not move the first.
                        if at + 3 < len {
                            bytes[at + 3] = b'"';
                        }
                        assert_eq!(string_end(&bytes), naive(&bytes), "{bytes:?}");
                        bytes.fill(fill);
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 20_000);
    }

    #[test]
    fn anything_else_is_declined() {
        for line in [
            "",
            "[]",
            "{",
            r#"{"a": 1,}"#,
            r#"{"a": 01}"#,
            r#"{"a": 1.}"#,
            r#"{"a": .5}"#,
            r#"{"a": -1}"#,
            r#"{"a": +1}"#,
            r#"{"a": 1e}"#,
            r#"{"a": tru}"#,
            r#"{"a": truex}"#,
            r#"{"a\n": 1}"#,
            r#"{"a\"b": 1}"#,
            r#"{"a": "x\u0041"}"#,
            r#"{"a": [1]}"#,
            r#"{"a": {"b": 1}}"#,
            r#"{"a": 1} x"#,
            r#"{"a" 1}"#,
            "{\"a\": \"\u{1}\"}",
        ] {
            assert!(all(line).is_none(), "{line:?}");
        }
    }
}
