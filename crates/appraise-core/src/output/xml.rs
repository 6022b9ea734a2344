//! XML actions for a dialog system: BML 1.0 with embedded EmotionML 1.0,
//! or the ROBIN dialect of the paper. Written as events through quick-xml's
//! writer (which indents and escapes text), each start tag built in one
//! reused buffer, every value that comes from the profile escaped by
//! quick-xml's `escape` (this module's constants, ids and numbers have
//! nothing to escape);
//! speech text cannot hold control characters (the checker refuses them),
//! so every document is well-formed. One document per line unless
//! pretty-printed.
//!
//! Building tags in place instead of through quick-xml's element builder
//! matters on a replay: the builder grows a buffer per attribute and the
//! numbers were formatted through `format!`, about 35,000 instructions an
//! action, against a few thousand now. The events, and so the bytes, are
//! the same.

use std::io::{self, Write};

use quick_xml::Writer;
use quick_xml::escape::escape;
use quick_xml::events::{BytesEnd, BytesStart, BytesText, Event};

use crate::engine::{Action, Tick};
use crate::model::{Candidate, Model};

/// BML 1.0 namespace.
pub const BML_NS: &str = "http://www.bml-initiative.org/bml/bml-1.0";
/// EmotionML 1.0 namespace.
pub const EMOTIONML_NS: &str = "http://www.w3.org/2009/10/emotionml";
/// The W3C dimension vocabulary that has `valence` and `arousal`.
pub const DIMENSION_SET: &str = "http://www.w3.org/TR/emotion-voc/xml#fsre-dimensions";
/// Namespace of appraise's own `<info>` content.
pub const APPRAISE_NS: &str = "urn:appraise";

/// Which XML the actions are written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dialect {
    /// BML 1.0 block with an EmotionML emotion.
    Bml,
    /// `<behaviour>` as the paper's dialog system received it.
    Robin,
}

/// The id of an action: `a{seq}`.
pub fn action_id(action: &Action) -> String {
    action.id()
}

/// Write one action document followed by a newline.
pub fn write_action(
    out: &mut impl Write,
    model: &Model,
    tick: &Tick,
    action: &Action,
    dialect: Dialect,
    pretty: bool,
) -> io::Result<()> {
    write_action_for(out, model, tick, action, dialect, pretty, None)
}

/// [`write_action`] for one of many agents: BML's `characterId` (the
/// ROBIN dialect's `agent`) is the agent's id instead of the profile's
/// character.
pub fn write_action_for(
    out: &mut impl Write,
    model: &Model,
    tick: &Tick,
    action: &Action,
    dialect: Dialect,
    pretty: bool,
    agent: Option<&str>,
) -> io::Result<()> {
    let Some(candidate) = model.behaviours.candidates.get(action.candidate as usize) else {
        return Ok(());
    };
    let mut buf = Vec::with_capacity(1024);
    {
        let mut doc = Doc {
            w: if pretty {
                Writer::new_with_indent(&mut buf, b' ', 2)
            } else {
                Writer::new(&mut buf)
            },
            tag: String::with_capacity(256),
            name_len: 0,
        };
        match dialect {
            Dialect::Bml => bml(&mut doc, model, tick, action, candidate, agent)?,
            Dialect::Robin => robin(&mut doc, model, tick, action, candidate, agent)?,
        }
    }
    buf.push(b'\n');
    out.write_all(&buf)
}

/// A document being written: quick-xml's writer, and the start tag being
/// built.
struct Doc<W: Write> {
    w: Writer<W>,
    tag: String,
    name_len: usize,
}

impl<W: Write> Doc<W> {
    /// Begin a start tag.
    fn tag(&mut self, name: &str) -> &mut Self {
        self.tag.clear();
        self.tag.push_str(name);
        self.name_len = name.len();
        self
    }

    /// An attribute, its value escaped as quick-xml escapes it.
    fn attr(&mut self, key: &str, value: &str) -> &mut Self {
        self.key(key);
        self.tag.push_str(&escape(value));
        self.tag.push('"');
        self
    }

    /// A number attribute ([`push_num`]).
    fn num(&mut self, key: &str, x: f64) -> &mut Self {
        self.key(key);
        push_num(&mut self.tag, x);
        self.tag.push('"');
        self
    }

    /// An attribute whose value is one of this module's constants, which
    /// have nothing to escape (a test checks them).
    fn constant(&mut self, key: &str, value: &'static str) -> &mut Self {
        self.key(key);
        self.tag.push_str(value);
        self.tag.push('"');
        self
    }

    /// An id attribute: [`Action::id`] and a suffix (nothing to escape),
    /// written without a `String` of its own.
    fn id(&mut self, key: &str, action: &Action, suffix: &str) -> &mut Self {
        self.key(key);
        self.tag.push(Action::ID_PREFIX);
        push_u64(&mut self.tag, action.seq);
        self.tag.push_str(suffix);
        self.tag.push('"');
        self
    }

    fn key(&mut self, key: &str) {
        self.tag.push(' ');
        self.tag.push_str(key);
        self.tag.push_str("=\"");
    }

    /// Write the tag as a start tag.
    fn start(&mut self) -> io::Result<()> {
        let start = BytesStart::from_content(self.tag.as_str(), self.name_len);
        self.w.write_event(Event::Start(start))
    }

    /// Write the tag as an empty element.
    fn empty(&mut self) -> io::Result<()> {
        let start = BytesStart::from_content(self.tag.as_str(), self.name_len);
        self.w.write_event(Event::Empty(start))
    }

    /// The end tag of an element.
    fn end(&mut self, name: &str) -> io::Result<()> {
        self.w.write_event(Event::End(BytesEnd::new(name)))
    }

    /// The tag as an element holding only text.
    fn text(&mut self, name: &str, text: &str) -> io::Result<()> {
        self.start()?;
        self.w.write_event(Event::Text(BytesText::new(text)))?;
        self.end(name)
    }
}

/// A number for an attribute: at most 4 decimals, no trailing zeros, as
/// `format!("{x:.4}")` trimmed ([`num_by_format`]). When x·10⁴ is small
/// enough to be within 2⁻²⁴ of its true value and clear of a rounding
/// tie, its nearest integer is the correctly rounded one and is written
/// directly; any other goes through the formatter.
fn push_num(out: &mut String, x: f64) {
    let scaled = x * 1e4;
    let rounded = scaled.round();
    if !(scaled.abs() < 1e9 && (scaled - rounded).abs() < 0.5 - 1e-6) {
        out.push_str(&num_by_format(x));
        return;
    }
    let units = rounded.abs() as u64;
    if rounded < 0.0 {
        out.push('-');
    }
    push_u64(out, units / 10_000);
    let mut fraction = units % 10_000;
    if fraction != 0 {
        out.push('.');
        let mut width = 4;
        while fraction % 10 == 0 {
            fraction /= 10;
            width -= 1;
        }
        let mut digits = [b'0'; 4];
        for d in digits.iter_mut().take(width).rev() {
            *d = b'0' + (fraction % 10) as u8;
            fraction /= 10;
        }
        out.extend(digits.iter().take(width).map(|&d| char::from(d)));
    }
}

/// Decimal digits of an integer, without the formatter's machinery.
fn push_u64(out: &mut String, mut n: u64) {
    let mut digits = [0u8; 20];
    let mut at = digits.len();
    loop {
        at -= 1;
        if let Some(d) = digits.get_mut(at) {
            *d = b'0' + (n % 10) as u8;
        }
        n /= 10;
        if n == 0 || at == 0 {
            break;
        }
    }
    out.extend(digits.iter().skip(at).map(|&d| char::from(d)));
}

/// [`push_num`] by the formatter: the definition.
fn num_by_format(x: f64) -> String {
    let s = format!("{:.4}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

fn bml<W: Write>(
    doc: &mut Doc<W>,
    model: &Model,
    tick: &Tick,
    action: &Action,
    c: &Candidate,
    agent: Option<&str>,
) -> io::Result<()> {
    doc.tag("bml")
        .constant("xmlns", BML_NS)
        .id("id", action, "")
        .attr("characterId", agent.unwrap_or(model.behaviours.character_id.as_str()))
        .constant("composition", "REPLACE")
        .start()?;
    if let Some(text) = &c.speech {
        doc.tag("speech").id("id", action, "-speech").start()?;
        doc.tag("text").text("text", text)?;
        doc.end("speech")?;
    }
    // Gesture and face start with the speech so they stay in step.
    let start = |doc: &mut Doc<W>| {
        if c.speech.is_some() {
            doc.id("start", action, "-speech:start");
        }
    };
    if let Some(g) = c.gesture.and_then(|g| model.behaviours.gestures.get(g.index())) {
        doc.tag("gesture")
            .id("id", action, "-gesture")
            .attr("lexeme", &g.lexeme);
        if let Some(mode) = &g.mode {
            doc.attr("mode", mode);
        }
        start(doc);
        doc.empty()?;
    }
    if let Some((f, amount)) = c
        .face
        .and_then(|(f, a)| model.behaviours.faces.get(f.index()).map(|f| (f, a)))
    {
        doc.tag("faceLexeme")
            .id("id", action, "-face")
            .attr("lexeme", &f.lexeme)
            .num("amount", amount);
        start(doc);
        doc.empty()?;
    }
    emotion(doc, model, tick, action)?;
    doc.end("bml")
}

/// The EmotionML `<emotion>`: category (none for neutral), valence and
/// arousal rescaled from [-1, 1] to [0, 1], the winning motive in `<info>`.
fn emotion<W: Write>(doc: &mut Doc<W>, model: &Model, tick: &Tick, action: &Action) -> io::Result<()> {
    let is_word = action.emotion != model.space.neutral();
    doc.tag("emotion")
        .constant("xmlns", EMOTIONML_NS)
        .constant("version", "1.0");
    if is_word {
        doc.attr("category-set", &model.space.vocabulary);
    }
    doc.constant("dimension-set", DIMENSION_SET).start()?;
    if is_word {
        doc.tag("category")
            .attr("name", model.space.name(action.emotion))
            .empty()?;
    }
    doc.tag("dimension")
        .constant("name", "valence")
        .num("value", (tick.valence + 1.0) / 2.0)
        .empty()?;
    doc.tag("dimension")
        .constant("name", "arousal")
        .num("value", (tick.arousal + 1.0) / 2.0)
        .empty()?;
    if let Some(m) = action.motive.and_then(|m| model.motives.get(m.index())) {
        doc.tag("info").start()?;
        doc.tag("motive")
            .constant("xmlns", APPRAISE_NS)
            .text("motive", &m.name)?;
        doc.end("info")?;
    }
    doc.end("emotion")
}

fn robin<W: Write>(
    doc: &mut Doc<W>,
    model: &Model,
    tick: &Tick,
    action: &Action,
    c: &Candidate,
    agent: Option<&str>,
) -> io::Result<()> {
    doc.tag("behaviour").id("id", action, "");
    if let Some(agent) = agent {
        doc.attr("agent", agent);
    }
    doc.num("t", tick.t);
    // No winner, no `motive` attribute (as BML has no `<info>` then).
    if let Some(m) = action.motive.and_then(|m| model.motives.get(m.index())) {
        doc.attr("motive", &m.name);
    }
    doc.attr("emotion", model.space.name(action.emotion))
        .num("valence", tick.valence)
        .num("arousal", tick.arousal)
        .start()?;
    if let Some(g) = c.gesture.and_then(|g| model.behaviours.gestures.get(g.index())) {
        doc.tag("gesture").attr("name", &g.name).empty()?;
    }
    if let Some((f, amount)) = c
        .face
        .and_then(|(f, a)| model.behaviours.faces.get(f.index()).map(|f| (f, a)))
    {
        doc.tag("face")
            .attr("expression", &f.name)
            .num("amount", amount)
            .empty()?;
    }
    if let Some(text) = &c.speech {
        doc.tag("speech").text("speech", text)?;
    }
    doc.end("behaviour")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The constants written without escaping have nothing to escape.
    #[test]
    fn constants_need_no_escaping() {
        for c in [
            BML_NS,
            EMOTIONML_NS,
            DIMENSION_SET,
            APPRAISE_NS,
            "REPLACE",
            "1.0",
            "valence",
            "arousal",
        ] {
            assert_eq!(escape(c), c);
        }
        let mut n = String::new();
        for x in [0, 7, 10, 99, 1234567890, u64::MAX] {
            n.clear();
            push_u64(&mut n, x);
            assert_eq!(n, x.to_string());
        }
    }

    /// Numbers written directly are those the formatter writes: at ties
    /// and near them, at every scale, signed, and not finite.
    #[test]
    fn numbers_are_written_as_the_formatter_writes_them() {
        let mut values = vec![
            0.0,
            -0.0,
            0.35,
            0.125,
            0.5,
            1.0,
            -1.0,
            0.00005,
            -0.00005,
            0.00015,
            0.12345,
            2.5e-5,
            1e-9,
            -1e-9,
            99999.99995,
            1e5,
            123456.789,
            1e12,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
        ];
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
            let scale = [1.0, 10.0, 1e-3, 1e4, 1e6][(state % 5) as usize];
            values.push((unit * 2.0 - 1.0) * scale);
            // Four-decimal ties and their neighbours.
            let tie = ((state >> 20) % 2_000_000) as f64 / 1e4 + 0.00005;
            values.extend([tie, -tie, tie.next_up(), tie.next_down()]);
        }
        for x in values {
            let mut direct = String::new();
            push_num(&mut direct, x);
            assert_eq!(direct, num_by_format(x), "{x:e}");
        }
    }
}
