//! The plain frame, scanned without serde: one flat JSON object whose keys
//! and strings have no escapes and whose values are `true`, `false`,
//! `null`, strings and non-negative numbers.
//!
//! Nearly every recorded frame is such an object, and scanning it directly
//! is several times cheaper than serde_json's general machinery. Anything
//! else (an escape, a nested value, a negative number, a syntax error) is
//! declined, and the caller decodes the line with serde, which then also
//! says what is wrong: this path never decides an error. Numbers parse with
//! the standard library's correctly rounded `f64` parser, which is what
//! serde_json's `float_roundtrip` gives, so either path yields the same
//! bits (`input::frames` tests compare them on generated lines).

/// A value of the plain frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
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
pub fn members<'a>(line: &'a str, mut each: impl FnMut(&'a str, Value<'a>) -> bool) -> bool {
    let mut s = Scanner { text: line, at: 0 };
    s.skip_ws();
    if !s.eat(b'{') {
        return false;
    }
    s.skip_ws();
    if !s.eat(b'}') {
        loop {
            let Some(key) = s.string() else { return false };
            s.skip_ws();
            if !s.eat(b':') {
                return false;
            }
            s.skip_ws();
            let Some(value) = s.value() else { return false };
            if !each(key, value) {
                return false;
            }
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

    /// A string without escapes or control characters (serde_json refuses
    /// the latter).
    fn string(&mut self) -> Option<&'a str> {
        if !self.eat(b'"') {
            return None;
        }
        let start = self.at;
        let rest = self.text.as_bytes().get(start..)?;
        let len = rest.iter().position(|&b| b == b'"' || b == b'\\' || b < 0x20)?;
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
    fn number(&mut self) -> Option<f64> {
        let start = self.at;
        if !self.eat(b'0') {
            self.digits()?;
        }
        if self.eat(b'.') {
            self.digits()?;
        }
        if self.eat(b'e') || self.eat(b'E') {
            let _ = self.eat(b'+') || self.eat(b'-');
            self.digits()?;
        }
        self.text.get(start..self.at)?.parse().ok()
    }

    /// One or more digits.
    fn digits(&mut self) -> Option<()> {
        let start = self.at;
        while matches!(self.peek(), Some(b'0'..=b'9')) {
            self.at += 1;
        }
        (self.at > start).then_some(())
    }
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
