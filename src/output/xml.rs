//! XML actions for a dialog system: BML 1.0 with embedded EmotionML 1.0,
//! or the ROBIN dialect of the paper. Written with quick-xml's writer, so
//! text and attribute values are always escaped; speech text cannot hold
//! control characters (the checker refuses them), so every document is
//! well-formed. One document per line unless pretty-printed.

use std::io::{self, Write};

use quick_xml::Writer;
use quick_xml::events::BytesText;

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
    let mut buf = Vec::with_capacity(512);
    {
        let mut w = if pretty {
            Writer::new_with_indent(&mut buf, b' ', 2)
        } else {
            Writer::new(&mut buf)
        };
        match dialect {
            Dialect::Bml => bml(&mut w, model, tick, action, candidate, agent)?,
            Dialect::Robin => robin(&mut w, model, tick, action, candidate, agent)?,
        }
    }
    buf.push(b'\n');
    out.write_all(&buf)
}

/// A number for an attribute: at most 4 decimals, no trailing zeros.
fn num(x: f64) -> String {
    let s = format!("{:.4}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

fn bml<W: Write>(
    w: &mut Writer<W>,
    model: &Model,
    tick: &Tick,
    action: &Action,
    c: &Candidate,
    agent: Option<&str>,
) -> io::Result<()> {
    let id = action_id(action);
    let speech_id = format!("{id}-speech");
    let sync = format!("{speech_id}:start");
    w.create_element("bml")
        .with_attribute(("xmlns", BML_NS))
        .with_attribute(("id", id.as_str()))
        .with_attribute(("characterId", agent.unwrap_or(model.behaviours.character_id.as_str())))
        .with_attribute(("composition", "REPLACE"))
        .write_inner_content(|w| {
            if let Some(text) = &c.speech {
                w.create_element("speech")
                    .with_attribute(("id", speech_id.as_str()))
                    .write_inner_content(|w| {
                        w.create_element("text")
                            .write_text_content(BytesText::new(text))
                            .map(|_| ())
                    })?;
            }
            // Gesture and face start with the speech so they stay in step.
            let start = c.speech.as_ref().map(|_| ("start", sync.as_str()));
            if let Some(g) = c.gesture.and_then(|g| model.behaviours.gestures.get(g.index())) {
                let gid = format!("{id}-gesture");
                let mut e = w
                    .create_element("gesture")
                    .with_attribute(("id", gid.as_str()))
                    .with_attribute(("lexeme", g.lexeme.as_str()));
                if let Some(mode) = &g.mode {
                    e = e.with_attribute(("mode", mode.as_str()));
                }
                e.with_attributes(start).write_empty()?;
            }
            if let Some((f, amount)) = c
                .face
                .and_then(|(f, a)| model.behaviours.faces.get(f.index()).map(|f| (f, a)))
            {
                let fid = format!("{id}-face");
                let amount = num(amount);
                w.create_element("faceLexeme")
                    .with_attribute(("id", fid.as_str()))
                    .with_attribute(("lexeme", f.lexeme.as_str()))
                    .with_attribute(("amount", amount.as_str()))
                    .with_attributes(start)
                    .write_empty()?;
            }
            emotion(w, model, tick, action)
        })?;
    Ok(())
}

/// The EmotionML `<emotion>`: category (none for neutral), valence and
/// arousal rescaled from [-1, 1] to [0, 1], the winning motive in `<info>`.
fn emotion<W: Write>(w: &mut Writer<W>, model: &Model, tick: &Tick, action: &Action) -> io::Result<()> {
    let valence = num((tick.valence + 1.0) / 2.0);
    let arousal = num((tick.arousal + 1.0) / 2.0);
    let is_word = action.emotion != model.space.neutral();
    let mut e = w
        .create_element("emotion")
        .with_attribute(("xmlns", EMOTIONML_NS))
        .with_attribute(("version", "1.0"));
    if is_word {
        e = e.with_attribute(("category-set", model.space.vocabulary.as_str()));
    }
    e.with_attribute(("dimension-set", DIMENSION_SET))
        .write_inner_content(|w| {
            if is_word {
                w.create_element("category")
                    .with_attribute(("name", model.space.name(action.emotion)))
                    .write_empty()?;
            }
            w.create_element("dimension")
                .with_attribute(("name", "valence"))
                .with_attribute(("value", valence.as_str()))
                .write_empty()?;
            w.create_element("dimension")
                .with_attribute(("name", "arousal"))
                .with_attribute(("value", arousal.as_str()))
                .write_empty()?;
            if let Some(m) = action.motive.and_then(|m| model.motives.get(m.index())) {
                w.create_element("info").write_inner_content(|w| {
                    w.create_element("motive")
                        .with_attribute(("xmlns", APPRAISE_NS))
                        .write_text_content(BytesText::new(&m.name))
                        .map(|_| ())
                })?;
            }
            Ok(())
        })?;
    Ok(())
}

fn robin<W: Write>(
    w: &mut Writer<W>,
    model: &Model,
    tick: &Tick,
    action: &Action,
    c: &Candidate,
    agent: Option<&str>,
) -> io::Result<()> {
    let id = action_id(action);
    let t = num(tick.t);
    let motive = action.motive.and_then(|m| model.motives.get(m.index()));
    let valence = num(tick.valence);
    let arousal = num(tick.arousal);
    let mut b = w.create_element("behaviour").with_attribute(("id", id.as_str()));
    if let Some(agent) = agent {
        b = b.with_attribute(("agent", agent));
    }
    let mut b = b.with_attribute(("t", t.as_str()));
    // No winner, no `motive` attribute (as BML has no `<info>` then).
    if let Some(m) = motive {
        b = b.with_attribute(("motive", m.name.as_str()));
    }
    b.with_attribute(("emotion", model.space.name(action.emotion)))
        .with_attribute(("valence", valence.as_str()))
        .with_attribute(("arousal", arousal.as_str()))
        .write_inner_content(|w| {
            if let Some(g) = c.gesture.and_then(|g| model.behaviours.gestures.get(g.index())) {
                w.create_element("gesture")
                    .with_attribute(("name", g.name.as_str()))
                    .write_empty()?;
            }
            if let Some((f, amount)) = c
                .face
                .and_then(|(f, a)| model.behaviours.faces.get(f.index()).map(|f| (f, a)))
            {
                let amount = num(amount);
                w.create_element("face")
                    .with_attribute(("expression", f.name.as_str()))
                    .with_attribute(("amount", amount.as_str()))
                    .write_empty()?;
            }
            if let Some(text) = &c.speech {
                w.create_element("speech").write_text_content(BytesText::new(text))?;
            }
            Ok(())
        })?;
    Ok(())
}
