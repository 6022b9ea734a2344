//! Ticks as columns, for pandas and NumPy: `to_columns(ticks)` (and
//! `run(..., columns=True)`) gives a dict of one column per key of the
//! trace line, flattened as `pandas.json_normalize` names them
//! (`motives.Greeting.satisfaction`, `mood.valence`), straight from the
//! ticks: numbers as NumPy arrays when NumPy is importable (else
//! `array.array`), words as lists of shared strings.

use std::collections::HashMap;

use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict, PyList, PyString};

use appraise_core::engine::{ArousalEvent, Engagement, Event};
use appraise_core::model::Model;
use appraise_core::output::xml;

use crate::gil::{self, CHUNK};
use crate::tick::{Record, Tick};

/// One column being filled.
enum Column<'py> {
    Float(Vec<f64>),
    Int(Vec<i64>),
    Bool(Vec<bool>),
    Word(Vec<Bound<'py, PyAny>>),
}

/// Strings made once and shared by every row that has them: the
/// profile's names by id, the engine's words, and any other by text.
struct Words<'py> {
    py: Python<'py>,
    emotions: Vec<Bound<'py, PyAny>>,
    motives: Vec<Bound<'py, PyAny>>,
    zones: Vec<Bound<'py, PyAny>>,
    events: Vec<Bound<'py, PyAny>>,
    made: HashMap<String, Bound<'py, PyString>>,
}

impl<'py> Words<'py> {
    fn new(py: Python<'py>, model: &Model) -> Self {
        let all = |names: &mut dyn Iterator<Item = &str>| names.map(|n| PyString::new(py, n).into_any()).collect();
        Words {
            py,
            emotions: all(&mut model.space().names()),
            motives: all(&mut model.motives().iter().map(|m| m.name.as_str())),
            zones: all(&mut model.arousal().zones.iter().map(|z| z.name.as_str())),
            events: all(&mut Event::ALL.iter().map(|e| e.as_str())),
            made: HashMap::new(),
        }
    }

    /// The word at `i` of a table, else made from `name`.
    fn at(&mut self, table: fn(&Self) -> &Vec<Bound<'py, PyAny>>, i: usize, name: &str) -> Bound<'py, PyAny> {
        match table(self).get(i) {
            Some(w) => w.clone(),
            None => self.get(name),
        }
    }

    fn event(&mut self, e: Event) -> Bound<'py, PyAny> {
        let i = Event::ALL.iter().position(|x| *x == e).unwrap_or(usize::MAX);
        self.at(|w| &w.events, i, e.as_str())
    }

    fn get(&mut self, s: &str) -> Bound<'py, PyAny> {
        if let Some(w) = self.made.get(s) {
            return w.clone().into_any();
        }
        let w = PyString::new(self.py, s);
        self.made.insert(s.to_string(), w.clone());
        w.into_any()
    }

    fn none(&self) -> Bound<'py, PyAny> {
        self.py.None().into_bound(self.py)
    }

    fn opt(&mut self, s: Option<&str>) -> Bound<'py, PyAny> {
        match s {
            Some(s) => self.get(s),
            None => self.none(),
        }
    }
}

/// The columns of `rows` (a tick's record and its agent), as a dict.
pub(crate) fn of_records<'a>(
    py: Python<'_>,
    model: &Model,
    rows: impl ExactSizeIterator<Item = (&'a Record, Option<&'a str>)>,
) -> PyResult<Py<PyAny>> {
    let n = rows.len();
    let motives = model.motives().len();
    let mut words = Words::new(py, model);
    let float = || Column::Float(Vec::with_capacity(n));
    let word = || Column::Word(Vec::with_capacity(n));
    let bool_ = || Column::Bool(Vec::with_capacity(n));
    let mut cols: Vec<(String, Column<'_>)> = vec![
        ("agent".into(), word()),
        ("tick".into(), Column::Int(Vec::with_capacity(n))),
        ("t".into(), float()),
        ("dt".into(), float()),
        ("winner".into(), word()),
        ("stimulus".into(), float()),
        ("zone".into(), word()),
        ("intensity".into(), float()),
        ("arousal".into(), float()),
        ("arousal_event".into(), word()),
        ("valence".into(), float()),
        ("angle_deg".into(), float()),
        ("radius".into(), float()),
        ("emotion".into(), word()),
        ("mood.valence".into(), float()),
        ("mood.arousal".into(), float()),
        ("mood.word".into(), word()),
        ("action".into(), word()),
        ("resync".into(), bool_()),
    ];
    const FIXED: usize = 19;
    for m in model.motives() {
        for (part, col) in [
            ("state", word()),
            ("satisfaction", float()),
            ("active", bool_()),
            ("inhibited", bool_()),
            ("event", word()),
        ] {
            cols.push((format!("motives.{}.{part}", m.name), col));
        }
    }
    // `blend.WORD`: the weight of each word in the ticks' blends (NaN
    // where a tick's blend has it not); only the words some blend has.
    let mut blend: Vec<Vec<f64>> = vec![Vec::new(); model.space().len()];
    let mut any_agent = false;
    let mut any_mood = false;
    for (row, (record, agent)) in rows.enumerate() {
        // A long table is made letting other threads (and Ctrl-C) in.
        if row % CHUNK == CHUNK - 1 {
            gil::breathe(py)?;
        }
        let r = &record.report;
        for (id, w) in model.space().blend(&r.emotion) {
            // (A word twice in one blend keeps its first weight.)
            if let Some(col) = blend.get_mut(id.index()).filter(|c| c.len() <= row) {
                col.resize(row, f64::NAN);
                col.push(w);
            }
        }
        any_agent |= agent.is_some();
        any_mood |= r.mood.is_some();
        let action = r.action.as_ref().map(xml::action_id);
        let mood = r.mood;
        let winner = match r.winner {
            Some(m) => words.at(|w| &w.motives, m.index(), ""),
            None => words.none(),
        };
        let zone = words.at(|w| &w.zones, r.zone.index(), "");
        let emotion = r.emotion.emotion;
        let emotion = words.at(|w| &w.emotions, emotion.index(), model.space().name(emotion));
        let mood_word = match mood {
            Some(m) => words.at(|w| &w.emotions, m.emotion.index(), model.space().name(m.emotion)),
            None => words.none(),
        };
        let event = match r.arousal_event {
            ArousalEvent::Set => "set",
            ArousalEvent::Decayed => "decayed",
        };
        let mut values = [
            Cell::Word(words.opt(agent)),
            Cell::Int(i64::try_from(r.tick).unwrap_or(i64::MAX)),
            Cell::Float(r.t),
            Cell::Float(r.dt),
            Cell::Word(winner),
            Cell::Float(r.stimulus),
            Cell::Word(zone),
            Cell::Float(r.intensity),
            Cell::Float(r.arousal),
            Cell::Word(words.get(event)),
            Cell::Float(r.valence),
            Cell::Float(r.emotion.angle_deg()),
            Cell::Float(r.emotion.radius()),
            Cell::Word(emotion),
            Cell::Float(mood.map_or(f64::NAN, |m| m.valence)),
            Cell::Float(mood.map_or(f64::NAN, |m| m.arousal)),
            Cell::Word(mood_word),
            Cell::Word(words.opt(action.as_deref())),
            Cell::Bool(record.resync),
        ]
        .into_iter();
        for (_, col) in cols.iter_mut().take(FIXED) {
            if let Some(v) = values.next() {
                col.push(v);
            }
        }
        for (i, m) in r.motives.iter().enumerate().take(motives) {
            let at = FIXED + 5 * i;
            let cells = [
                Cell::Word(words.get(Engagement::of(m.engaged).as_str())),
                Cell::Float(m.satisfaction.unwrap_or(f64::NAN)),
                Cell::Bool(m.active),
                Cell::Bool(m.inhibited),
                Cell::Word(words.event(m.event)),
            ];
            for (cell, (_, col)) in cells.into_iter().zip(cols.iter_mut().skip(at)) {
                col.push(cell);
            }
        }
    }
    let out = PyDict::new(py);
    let numpy = py.import("numpy").ok();
    for (name, col) in cols {
        // As in the trace: `agent` only in a crowd's, `mood` only with one.
        if (name == "agent" && !any_agent) || (name.starts_with("mood.") && !any_mood) {
            continue;
        }
        out.set_item(name, col.into_python(py, numpy.as_ref())?)?;
    }
    for (word, mut col) in model.space().names().zip(blend) {
        if !col.is_empty() {
            col.resize(n, f64::NAN);
            out.set_item(
                format!("blend.{word}"),
                Column::Float(col).into_python(py, numpy.as_ref())?,
            )?;
        }
    }
    Ok(out.into_any().unbind())
}

/// One value of a row.
enum Cell<'py> {
    Float(f64),
    Int(i64),
    Bool(bool),
    Word(Bound<'py, PyAny>),
}

impl<'py> Column<'py> {
    fn push(&mut self, cell: Cell<'py>) {
        match (self, cell) {
            (Column::Float(v), Cell::Float(x)) => v.push(x),
            (Column::Int(v), Cell::Int(x)) => v.push(x),
            (Column::Bool(v), Cell::Bool(x)) => v.push(x),
            (Column::Word(v), Cell::Word(x)) => v.push(x),
            // The table above gives each column one kind of cell.
            _ => {}
        }
    }

    /// The column in Python: a NumPy array of its numbers (an
    /// `array.array` without NumPy), a list of its words.
    fn into_python(self, py: Python<'py>, numpy: Option<&Bound<'py, PyModule>>) -> PyResult<Bound<'py, PyAny>> {
        let (bytes, dtype, code): (Vec<u8>, &str, &str) = match self {
            Column::Word(v) => return Ok(PyList::new(py, v)?.into_any()),
            Column::Bool(v) => match numpy {
                Some(_) => (v.iter().map(|&b| u8::from(b)).collect(), "bool", ""),
                None => return Ok(PyList::new(py, v)?.into_any()),
            },
            Column::Float(v) => (v.iter().flat_map(|x| x.to_ne_bytes()).collect(), "float64", "d"),
            Column::Int(v) => (v.iter().flat_map(|x| x.to_ne_bytes()).collect(), "int64", "q"),
        };
        let buffer = PyByteArray::new(py, &bytes);
        match numpy {
            Some(np) => np.call_method1("frombuffer", (buffer, dtype)),
            None => py.import("array")?.call_method1("array", (code, buffer)),
        }
    }
}

/// The ticks as columns (see the module's doc): every tick from one
/// profile.
#[pyfunction]
pub(crate) fn to_columns(py: Python<'_>, ticks: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    let mut held = Vec::new();
    for t in ticks.try_iter()? {
        held.push(t?.cast_into::<Tick>()?);
    }
    let Some(first) = held.first() else {
        return Ok(PyDict::new(py).into_any().unbind());
    };
    let model = first.get().model();
    for t in &held {
        if !std::ptr::eq(t.get().model(), model) {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "the ticks come from more than one profile: their columns would not agree",
            ));
        }
    }
    of_records(py, model, held.iter().map(|t| (t.get().record(), t.get().agent_id())))
}

/// The ticks as a pandas DataFrame of `to_columns(ticks)`.
#[pyfunction]
pub(crate) fn to_pandas(py: Python<'_>, ticks: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    let columns = to_columns(py, ticks)?;
    Ok(py.import("pandas")?.call_method1("DataFrame", (columns,))?.unbind())
}
