//! Pickling a `Tick` (multiprocessing over recordings): a tick travels as
//! its profile's place (a directory, or the embedded default) and its
//! numbers; in the other process the profile is loaded once and shared by
//! every tick unpickled from it. A profile that changed in between (other
//! motives or words) is refused rather than misread.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyTuple;

use appraise_core::engine::{Action, ArousalEvent, Event, MoodReport, MotiveReport, Tick as Report};
use appraise_core::model::mood::MoodClass;
use appraise_core::model::{ChannelId, Classification, EmotionId, Model, MotiveId, ZoneId};

use crate::places::place_of;
use crate::profile::Profile;
use crate::record::Record;

/// Version of the pickled form.
const FORM: u32 = 1;

/// The names a tick's numbers refer to: the same in both processes, or
/// the tick would be misread.
fn names(model: &Model) -> (Vec<String>, Vec<String>, Vec<String>, usize) {
    (
        model.motives().iter().map(|m| m.name.clone()).collect(),
        model.space().names().map(str::to_string).collect(),
        model.arousal().zones.iter().map(|z| z.name.clone()).collect(),
        model.channels().len(),
    )
}

fn event_index(e: Event) -> usize {
    Event::ALL.iter().position(|x| *x == e).unwrap_or(0)
}

/// A tick (its model, its record, its agent) as the arguments of the
/// module's `_tick`, which [`unpickle`] reads.
pub(crate) fn reduce<'py>(
    py: Python<'py>,
    model: &Model,
    record: &Record,
    agent: Option<&str>,
) -> PyResult<Bound<'py, PyTuple>> {
    if record.why.is_some() {
        return Err(PyTypeError::new_err(
            "a Tick with its explanation (why=True) does not pickle: hand `tick.to_dict()` between processes",
        ));
    }
    let Some(place) = place_of(py, model) else {
        return Err(PyTypeError::new_err(
            "this Tick's profile is gone: hand `tick.to_dict()` instead",
        ));
    };
    let r = &record.report;
    let motives: Vec<(bool, Option<f64>, bool, bool, usize)> = r
        .motives
        .iter()
        .map(|m| (m.engaged, m.satisfaction, m.active, m.inhibited, event_index(m.event)))
        .collect();
    let c = &r.emotion;
    let numbers = (
        (r.tick, r.t, r.dt, r.stimulus, r.intensity, r.arousal, r.valence),
        motives,
        (r.winner.map(|m| m.0), r.stimulus_source.map(|c| c.0), r.zone.0),
        matches!(r.arousal_event, ArousalEvent::Set),
        (c.emotion.0, c.sector.0, c.valence, c.arousal),
        r.action
            .map(|a| (a.seq, a.candidate, a.emotion.0, a.motive.map(|m| m.0))),
        r.mood.map(|m| {
            (
                m.valence,
                m.arousal,
                m.emotion.0,
                m.class.map(|k| matches!(k, MoodClass::Positive)),
            )
        }),
    );
    let args = (
        FORM,
        place,
        names(model),
        numbers,
        record.resync,
        record.action.clone(),
        agent.map(str::to_string),
    );
    let unpickle = py.import("appraise._appraise")?.getattr("_tick")?;
    PyTuple::new(py, [unpickle, args.into_pyobject(py)?.into_any()])
}

/// Models loaded to unpickle ticks, by place.
static LOADED: PyOnceLock<Mutex<HashMap<Option<PathBuf>, Arc<Model>>>> = PyOnceLock::new();

fn model_at(py: Python<'_>, place: Option<PathBuf>) -> PyResult<Arc<Model>> {
    let loaded = LOADED.get_or_init(py, || Mutex::new(HashMap::new()));
    if let Some(m) = loaded.lock().ok().and_then(|l| l.get(&place).cloned()) {
        return Ok(m);
    }
    let model = Arc::clone(&Profile::new(py, place.clone())?.model);
    if let Ok(mut l) = loaded.lock() {
        l.insert(place, Arc::clone(&model));
    }
    Ok(model)
}

pub(crate) type Numbers = (
    (u64, f64, f64, f64, f64, f64, f64),
    Vec<(bool, Option<f64>, bool, bool, usize)>,
    (Option<u16>, Option<u16>, u8),
    bool,
    (u16, u16, f64, f64),
    Option<(u64, u32, u16, Option<u16>)>,
    Option<(f64, f64, u16, Option<bool>)>,
);

pub(crate) type Names = (Vec<String>, Vec<String>, Vec<String>, usize);

/// A pickled tick's model and record, back (`Tick.__reduce__`'s other
/// half): `kept` is its resync and its action's XML.
pub(crate) fn unpickle(
    py: Python<'_>,
    form: u32,
    place: Option<PathBuf>,
    names_then: Names,
    numbers: Numbers,
    kept: (bool, Option<String>),
) -> PyResult<(Arc<Model>, Record)> {
    let (resync, action) = kept;
    if form != FORM {
        return Err(PyValueError::new_err(format!(
            "a Tick pickled in form {form}; this package reads form {FORM}"
        )));
    }
    let model = model_at(py, place.clone())?;
    if names(&model) != names_then {
        let shown = place.map_or_else(
            || "the embedded default profile".to_string(),
            |p| format!("`{}`", p.display()),
        );
        return Err(PyValueError::new_err(format!(
            "the profile {shown} is not the one this Tick was made on (its motives, words or zones changed)"
        )));
    }
    let (
        (tick, t, dt, stimulus, intensity, arousal, valence),
        motives,
        (winner, source, zone),
        set,
        emotion,
        act,
        mood,
    ) = numbers;
    let report = Report {
        tick,
        t,
        dt,
        motives: motives
            .into_iter()
            .map(|(engaged, satisfaction, active, inhibited, event)| MotiveReport {
                engaged,
                satisfaction,
                active,
                inhibited,
                event: Event::ALL.get(event).copied().unwrap_or(Event::None),
            })
            .collect(),
        winner: winner.map(MotiveId),
        stimulus,
        stimulus_source: source.map(ChannelId),
        zone: ZoneId(zone),
        intensity,
        arousal_event: if set { ArousalEvent::Set } else { ArousalEvent::Decayed },
        arousal,
        valence,
        emotion: Classification {
            emotion: EmotionId(emotion.0),
            sector: EmotionId(emotion.1),
            valence: emotion.2,
            arousal: emotion.3,
        },
        action: act.map(|(seq, candidate, emotion, motive)| Action {
            seq,
            candidate,
            emotion: EmotionId(emotion),
            motive: motive.map(MotiveId),
        }),
        mood: mood.map(|(valence, arousal, emotion, class)| MoodReport {
            valence,
            arousal,
            emotion: EmotionId(emotion),
            class: class.map(|p| if p { MoodClass::Positive } else { MoodClass::Negative }),
        }),
    };
    let record = Record {
        report,
        resync,
        action,
        why: None,
    };
    Ok((model, record))
}
