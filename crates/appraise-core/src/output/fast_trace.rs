//! The JSON trace line, written fast: every name is escaped and quoted once
//! per model, each line is assembled from those pieces and the numbers.
//!
//! [`super::trace::TraceLine`] stays the one definition of a trace line
//! (plot and explain read it, the dashboard and `--why` write it); this is
//! an equivalent writer for the hot path of `run --trace` without `--why`.
//! A test writes every tick of the shipped recordings both ways and
//! compares the bytes, so the two cannot drift. Numbers go through
//! serde_json one by one, so they are formatted exactly as serde writes them
//! (non-finite as `null`). It is about twice as fast as serde's derive:
//! escaping the same sixty names on every line was a third of the run.

use std::io::{self, Write};

use crate::engine::{ArousalEvent, Engagement, Tick};
use crate::model::{EmotionSpace, Model};

/// The pieces of a model's trace lines.
#[derive(Debug, Clone)]
pub struct FastTrace {
    /// Per motive: `"Name":{"state":"` (a `,` before all but the first).
    motive_open: Vec<Vec<u8>>,
    /// Per motive: `"Name"` (for `winner`).
    motive_name: Vec<Vec<u8>>,
    /// Per zone: `"name"`.
    zone: Vec<Vec<u8>>,
    /// Per emotion id (neutral last): `"name"`.
    emotion: Vec<Vec<u8>>,
    /// How many motives, zones and emotions the model had.
    shape: (usize, usize, usize),
    /// The emotion space, for each line's blend.
    space: EmotionSpace,
}

fn quoted(s: &str) -> Vec<u8> {
    let mut v = Vec::with_capacity(s.len() + 2);
    // Writing a `&str` into a Vec cannot fail.
    let _ = serde_json::to_writer(&mut v, s);
    v
}

impl FastTrace {
    /// The pieces of a model.
    pub fn new(model: &Model) -> Self {
        let motive_open = model
            .motives
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let mut v = if i == 0 { Vec::new() } else { b",".to_vec() };
                v.extend(quoted(&m.name));
                v.extend_from_slice(b":{\"state\":\"");
                v
            })
            .collect();
        FastTrace {
            motive_open,
            motive_name: model.motives.iter().map(|m| quoted(&m.name)).collect(),
            zone: model.arousal.zones.iter().map(|z| quoted(&z.name)).collect(),
            emotion: model.space.names().map(quoted).collect(),
            shape: (model.motives.len(), model.arousal.zones.len(), model.space.len()),
            space: model.space.clone(),
        }
    }

    /// Whether these pieces were made for this model's layout.
    pub fn fits(&self, model: &Model) -> bool {
        self.shape == (model.motives.len(), model.arousal.zones.len(), model.space.len())
    }

    /// Write one trace line (with its newline) into `out`: the same bytes
    /// as [`super::trace::write_full`] without `why`.
    pub fn write(
        &self,
        out: &mut Vec<u8>,
        t: &Tick,
        action: Option<&str>,
        resync: bool,
        agent: Option<&str>,
    ) -> io::Result<()> {
        out.push(b'{');
        if let Some(a) = agent {
            out.extend_from_slice(b"\"agent\":");
            serde_json::to_writer(&mut *out, a).map_err(io::Error::other)?;
            out.push(b',');
        }
        write!(out, "\"tick\":{},\"t\":", t.tick)?;
        number(out, t.t)?;
        out.extend_from_slice(b",\"winner\":");
        match t.winner.and_then(|w| self.motive_name.get(w.index())) {
            Some(name) => out.extend_from_slice(name),
            None => out.extend_from_slice(b"null"),
        }
        out.extend_from_slice(b",\"motives\":{");
        for (open, r) in self.motive_open.iter().zip(&t.motives) {
            out.extend_from_slice(open);
            out.extend_from_slice(Engagement::of(r.engaged).as_str().as_bytes());
            out.extend_from_slice(b"\",\"satisfaction\":");
            match r.satisfaction {
                Some(s) => number(out, s)?,
                None => out.extend_from_slice(b"null"),
            }
            out.extend_from_slice(if r.active {
                b",\"active\":true" as &[u8]
            } else {
                b",\"active\":false"
            });
            out.extend_from_slice(if r.inhibited {
                b",\"inhibited\":true,\"event\":\"" as &[u8]
            } else {
                b",\"inhibited\":false,\"event\":\""
            });
            out.extend_from_slice(r.event.as_str().as_bytes());
            out.extend_from_slice(b"\"}");
        }
        out.extend_from_slice(b"},\"stimulus\":");
        number(out, t.stimulus)?;
        out.extend_from_slice(b",\"zone\":");
        out.extend_from_slice(self.zone.get(t.zone.index()).map_or(b"\"\"" as &[u8], Vec::as_slice));
        out.extend_from_slice(b",\"intensity\":");
        number(out, t.intensity)?;
        out.extend_from_slice(b",\"arousal\":");
        number(out, t.arousal)?;
        out.extend_from_slice(match t.arousal_event {
            ArousalEvent::Set => b",\"arousal_event\":\"set\",\"valence\":" as &[u8],
            ArousalEvent::Decayed => b",\"arousal_event\":\"decayed\",\"valence\":",
        });
        number(out, t.valence)?;
        out.extend_from_slice(b",\"angle_deg\":");
        let angle = t.emotion.angle_deg();
        number(out, angle)?;
        out.extend_from_slice(b",\"radius\":");
        number(out, t.emotion.radius())?;
        out.extend_from_slice(b",\"emotion\":");
        self.emotion_name(out, t.emotion.emotion.index());
        out.extend_from_slice(b",\"blend\":{");
        for (i, (id, w)) in self.space.blend_at(angle).iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            self.emotion_name(out, id.index());
            out.push(b':');
            number(out, *w)?;
        }
        out.push(b'}');
        if let Some(m) = &t.mood {
            out.extend_from_slice(b",\"mood\":{\"valence\":");
            number(out, m.valence)?;
            out.extend_from_slice(b",\"arousal\":");
            number(out, m.arousal)?;
            out.extend_from_slice(b",\"word\":");
            self.emotion_name(out, m.emotion.index());
            out.push(b'}');
        }
        out.extend_from_slice(b",\"action\":");
        match action {
            Some(a) => serde_json::to_writer(&mut *out, a).map_err(io::Error::other)?,
            None => out.extend_from_slice(b"null"),
        }
        if resync {
            out.extend_from_slice(b",\"resync\":true");
        }
        out.extend_from_slice(b"}\n");
        Ok(())
    }

    fn emotion_name(&self, out: &mut Vec<u8>, id: usize) {
        // An id past the words is neutral, as `EmotionSpace::name` says.
        match self.emotion.get(id).or_else(|| self.emotion.last()) {
            Some(name) => out.extend_from_slice(name),
            None => out.extend_from_slice(b"\"neutral\""),
        }
    }
}

/// A number as serde_json writes it (`null` when not finite).
fn number(out: &mut Vec<u8>, x: f64) -> io::Result<()> {
    serde_json::to_writer(&mut *out, &x).map_err(io::Error::other)
}
