//! Python values into frame values: a dict's items as the `(key, value)`
//! pairs of the core's pair decoder, and the inputs of a run (a path, or
//! lines and dicts) into owned items that the engine can run on with the
//! GIL released.

use std::borrow::Cow;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyMapping, PyString, PyTuple};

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
    /// channel takes). Anything else is taken by what it is, not by its
    /// type's name: a NumPy scalar or 0-d array by its dtype's kind (`b` a
    /// boolean, `i`/`u`/`f` a number, as NumPy 1 and 2 both say), pandas'
    /// `NA` and `NaT` as null, and any other number through `__index__` or
    /// `__float__`.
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
            number(v)
        } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
            Value::Other("an array")
        } else if v.is_instance_of::<PyDict>() {
            Value::Other("an object")
        } else {
            Value::foreign(v)
        }
    }

    /// A value of another library: an array scalar, a missing value, or
    /// anything that says it is a number.
    fn foreign(v: &Bound<'_, PyAny>) -> Value {
        if is_missing(v) {
            return Value::Null;
        }
        if let Some(kind) = dtype_kind(v) {
            // A 0-d array is its value; an array of more is an array.
            if v.getattr("ndim").and_then(|n| n.extract::<u64>()).unwrap_or(0) > 0 {
                return Value::Other("an array");
            }
            return match kind {
                'b' => v
                    .is_truthy()
                    .map_or(Value::Other("a boolean that has no truth value"), Value::Bool),
                'i' | 'u' | 'f' => number(v),
                _ => Value::Other("a value of another type"),
            };
        }
        if v.hasattr("__index__").unwrap_or(false) || v.hasattr("__float__").unwrap_or(false) {
            return number(v);
        }
        Value::Other("a value of another type")
    }
}

/// A number: an int, a float, or anything with `__index__` or `__float__`;
/// an int too large for a float is an infinite number.
fn number(v: &Bound<'_, PyAny>) -> Value {
    if let Ok(x) = v.extract::<f64>() {
        return Value::Number(x);
    }
    // `__index__` alone (an int-like without `__float__`).
    match v.call_method0("__index__").and_then(|i| i.extract::<f64>()) {
        Ok(x) => Value::Number(x),
        Err(_) if v.hasattr("__index__").unwrap_or(false) => Value::Number(f64::INFINITY),
        Err(_) => Value::Other("a value of another type"),
    }
}

/// The kind letter of a value's `dtype` (NumPy's scalars and arrays, and
/// what follows their protocol): `b`, `i`, `u`, `f`, ...
fn dtype_kind(v: &Bound<'_, PyAny>) -> Option<char> {
    let kind = v.getattr("dtype").ok()?.getattr("kind").ok()?;
    kind.cast::<PyString>().ok()?.to_cow().ok()?.chars().next()
}

/// Whether `v` is pandas' missing value (`pd.NA`, `pd.NaT`), when pandas
/// is loaded: a value that means "not known", as null does.
fn is_missing(v: &Bound<'_, PyAny>) -> bool {
    let py = v.py();
    let Ok(modules) = py.import("sys").and_then(|s| s.getattr("modules")) else {
        return false;
    };
    let Ok(Some(pandas)) = modules.cast::<PyDict>().map(|m| m.get_item("pandas").ok().flatten()) else {
        return false;
    };
    ["NA", "NaT"]
        .iter()
        .any(|name| pandas.getattr(*name).is_ok_and(|m| m.is(v)))
}

/// A frame's pairs, or why they could not be taken.
pub(crate) type Pairs = Result<Vec<(String, Value)>, FrameError>;

/// A frame's items as frame pairs: a dict's, or any other mapping's (a
/// `MappingProxyType`, a pandas row's `to_dict()`); a key that is not a
/// string is refused. None when `obj` is no mapping.
pub(crate) fn frame_pairs(obj: &Bound<'_, PyAny>) -> PyResult<Option<Pairs>> {
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(Some(pairs(d.iter().map(Ok), d.len())));
    }
    if let Ok(m) = obj.cast::<PyMapping>() {
        let items = m.items()?;
        let n = items.len();
        return Ok(Some(pairs(
            items
                .iter()
                .map(|kv| kv.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()),
            n,
        )));
    }
    Ok(None)
}

/// Items as frame pairs; a key that is not a string is refused.
fn pairs<'py>(
    items: impl Iterator<Item = PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)>>,
    len: usize,
) -> Result<Vec<(String, Value)>, FrameError> {
    let mut out = Vec::with_capacity(len);
    for item in items {
        let (k, v) = item.map_err(|e| FrameError::new(None, format!("a frame's item could not be read: {e}")))?;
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

impl Item {
    /// An item of a run's input: a mapping, or a JSON line.
    pub(crate) fn of(item: &Bound<'_, PyAny>) -> PyResult<Item> {
        if let Some(pairs) = frame_pairs(item)? {
            Ok(Item::Pairs(pairs))
        } else if let Ok(s) = item.cast::<PyString>() {
            Ok(Item::Line(s.to_cow()?.into_owned()))
        } else {
            let shown = item
                .get_type()
                .name()
                .map_or_else(|_| "?".to_string(), |n| n.to_string());
            Err(PyTypeError::new_err(format!(
                "a run takes JSON lines (str) or frames (dict), not {shown}"
            )))
        }
    }
}

/// What a run reads: a path (str or os.PathLike), or an iterable of JSON
/// lines (str) and dicts, taken out of Python before the engine runs.
pub(crate) enum Source {
    Path(std::path::PathBuf),
    Items(Vec<Item>),
}

impl Source {
    /// The path `obj` is (a str or an os.PathLike), if it is one; a
    /// mapping or a table is refused, as `of` refuses them.
    pub(crate) fn path_of(obj: &Bound<'_, PyAny>) -> PyResult<Option<std::path::PathBuf>> {
        if obj.is_instance_of::<PyString>() || obj.hasattr("__fspath__")? {
            return Ok(Some(obj.extract()?));
        }
        Source::refuse_one_frame(obj)?;
        Ok(None)
    }

    /// A mapping or a table given as a recording: refused with what to
    /// write instead.
    fn refuse_one_frame(obj: &Bound<'_, PyAny>) -> PyResult<()> {
        if obj.cast::<PyDict>().is_ok() || obj.cast::<PyMapping>().is_ok() {
            return Err(PyTypeError::new_err(
                "a run takes a recording (a path, or an iterable of frames), not one frame: \
                 feed a single frame with `feed(frame)`, or run a list of them, `run([frame, ...])`",
            ));
        }
        if obj.hasattr("columns")? && obj.hasattr("to_dict")? {
            return Err(PyTypeError::new_err(
                "a run takes a recording (a path, or an iterable of frames), not a table: \
                 run its rows as frames, `run(df.to_dict(\"records\"))`",
            ));
        }
        Ok(())
    }

    /// Read `obj` as a run's input. A mapping (one frame) and a table
    /// (a DataFrame) are refused with what to write instead: iterating
    /// them would read their keys or column names as JSON lines.
    pub(crate) fn of(obj: &Bound<'_, PyAny>) -> PyResult<Source> {
        let py = obj.py();
        if let Some(path) = Source::path_of(obj)? {
            return Ok(Source::Path(path));
        }
        let mut items = Vec::new();
        for item in obj.try_iter()? {
            items.push(Item::of(&item?)?);
            if items.len() % crate::gil::CHUNK == 0 {
                crate::gil::breathe(py)?;
            }
        }
        Ok(Source::Items(items))
    }
}
