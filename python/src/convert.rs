//! Python values into frame values: a dict's items as the `(key, value)`
//! pairs of the core's pair decoder, and the inputs of a run (a path, or
//! lines and dicts) into owned items that the engine can run on with the
//! GIL released.

use std::borrow::Cow;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use appraise_core::input::FrameError;
use appraise_core::input::admit::Raw;

/// A frame value taken out of Python.
#[derive(Debug, Clone)]
pub(crate) enum Value {
    Null,
    Bool(bool),
    Number(f64),
    Str(String),
    /// Something no channel takes, named for the message.
    Other(&'static str),
}

impl Value {
    /// The value as the decoder takes it.
    pub(crate) fn raw(&self) -> Raw<'_> {
        match self {
            Value::Null => Raw::Null,
            Value::Bool(b) => Raw::Bool(*b),
            Value::Number(x) => Raw::Number(*x),
            Value::Str(s) => Raw::Str(s),
            Value::Other(what) => Raw::Other(what),
        }
    }

    /// A Python value as JSON would carry it: None, bool, int or float,
    /// str; a list or tuple is an array and a dict an object (which no
    /// channel takes). NumPy's scalars are numbers (`numpy.bool_` a
    /// boolean), as they are once written as JSON.
    fn of(v: &Bound<'_, PyAny>) -> Value {
        if v.is_none() {
            Value::Null
        } else if let Ok(b) = v.cast::<PyBool>() {
            Value::Bool(b.is_true())
        } else if let Ok(s) = v.cast::<PyString>() {
            match s.to_cow() {
                Ok(s) => Value::Str(s.into_owned()),
                Err(_) => Value::Other("a string that is not valid UTF-8"),
            }
        } else if v.is_instance_of::<PyInt>() || v.is_instance_of::<PyFloat>() {
            // An int too large for a float is an infinite number.
            Value::Number(v.extract::<f64>().unwrap_or(f64::INFINITY))
        } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
            Value::Other("an array")
        } else if v.is_instance_of::<PyDict>() {
            Value::Other("an object")
        } else if v.get_type().name().is_ok_and(|n| n == "bool_") {
            Value::Bool(v.is_truthy().unwrap_or(false))
        } else {
            match v.extract::<f64>() {
                Ok(x) => Value::Number(x),
                Err(_) => Value::Other("a value of another type"),
            }
        }
    }
}

/// A dict's items as frame pairs; a key that is not a string is refused.
pub(crate) fn pairs(dict: &Bound<'_, PyDict>) -> Result<Vec<(String, Value)>, FrameError> {
    let mut out = Vec::with_capacity(dict.len());
    for (k, v) in dict.iter() {
        let key = match k.cast::<PyString>().map(|s| s.to_cow()) {
            Ok(Ok(s)) => s.into_owned(),
            _ => {
                let shown = k
                    .repr()
                    .map_or_else(|_| Cow::Borrowed("?"), |r| Cow::Owned(r.to_string()));
                return Err(FrameError::new(None, format!("a key is a string, not {shown}")));
            }
        };
        out.push((key, Value::of(&v)));
    }
    Ok(out)
}

/// The value of `key` in a frame's pairs.
pub(crate) fn get<'a>(pairs: &'a [(String, Value)], key: &str) -> Option<&'a Value> {
    pairs.iter().find(|(k, _)| k == key).map(|(_, v)| v)
}

/// One item of a run's input.
pub(crate) enum Item {
    /// A JSON line.
    Line(String),
    /// A dict's pairs, or why they could not be taken.
    Pairs(Result<Vec<(String, Value)>, FrameError>),
}

/// What a run reads: a path (str or os.PathLike), or an iterable of JSON
/// lines (str) and dicts, taken out of Python before the engine runs.
pub(crate) enum Source {
    Path(std::path::PathBuf),
    Items(Vec<Item>),
}

impl Source {
    /// Read `obj` as a run's input.
    pub(crate) fn of(obj: &Bound<'_, PyAny>) -> PyResult<Source> {
        if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__")? {
            return Ok(Source::Path(obj.extract()?));
        }
        let mut items = Vec::new();
        for item in obj.try_iter()? {
            let item = item?;
            if let Ok(d) = item.cast::<PyDict>() {
                items.push(Item::Pairs(pairs(d)));
            } else if let Ok(s) = item.cast::<PyString>() {
                items.push(Item::Line(s.to_cow()?.into_owned()));
            } else {
                let shown = item
                    .get_type()
                    .name()
                    .map_or_else(|_| "?".to_string(), |n| n.to_string());
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "a run takes JSON lines (str) or frames (dict), not {shown}"
                )));
            }
        }
        Ok(Source::Items(items))
    }
}
