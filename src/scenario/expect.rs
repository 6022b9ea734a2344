//! Expectations and their checking against the ticks of a run.

use crate::engine::Tick;
use crate::model::{EmotionId, Model, MotiveId};
use crate::source::Span;

/// One `[[expect]]`.
#[derive(Debug, Clone)]
pub struct Expect {
    /// Where it was written.
    pub span: Span,
    /// `at`, or the start of the range.
    pub from: f64,
    /// The end of the range; `None` for `at`.
    pub to: Option<f64>,
    /// The share of the window's ticks at which each check must hold
    /// (1: every tick).
    pub share: f64,
    /// What must hold.
    pub checks: Vec<Check>,
}

/// One thing an expectation checks.
#[derive(Debug, Clone)]
pub enum Check {
    /// The winner (or none) at every tick of the window.
    Winner(Option<MotiveId>),
    /// The emotion is one of these at every tick of the window.
    Emotion(Vec<EmotionId>),
    /// A motive's state at every tick of the window.
    Motive {
        /// Which motive.
        id: MotiveId,
        /// Engaged (true) or idle (false).
        engaged: Option<bool>,
        /// Active or not.
        active: Option<bool>,
        /// S within `[lo, hi]`.
        satisfaction: Option<(f64, f64)>,
    },
    /// Some action in the window matches.
    Action(ActionCheck),
}

/// What an expected action must have.
#[derive(Debug, Clone)]
pub struct ActionCheck {
    /// Emotion.
    pub emotion: Option<EmotionId>,
    /// Winning motive (inner `None`: no winner).
    pub motive: Option<Option<MotiveId>>,
    /// Substring of the speech.
    pub speech: Option<String>,
    /// Gesture index.
    pub gesture: Option<usize>,
}

/// A failed expectation: when, and what was seen.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Where the expectation was written.
    pub span: Span,
    /// Time of the offending tick (or of the window).
    pub t: f64,
    /// What was expected and what was seen.
    pub message: String,
}

/// Check every expectation against the ticks of a run.
pub fn check(model: &Model, expects: &[Expect], ticks: &[Tick]) -> Vec<Failure> {
    expects.iter().filter_map(|e| check_one(model, e, ticks)).collect()
}

/// How far a run is from meeting one expectation, in [0, 1]: 0 when it is
/// met, else the mean over the window's ticks (the `share` of them that
/// are nearest) of how far each check is (an emotion: the angle to the
/// nearest acceptable sector over 180°; a satisfaction range: the distance
/// to it over 2; anything else: 0 or 1). It gives a search a slope where
/// the count of failures is flat.
pub fn distance(model: &Model, e: &Expect, ticks: &[Tick]) -> f64 {
    let w = window(e, ticks);
    if w.is_empty() {
        return 1.0;
    }
    let mut total = 0.0;
    for c in &e.checks {
        total += match c {
            Check::Action(a) => {
                let hit = w
                    .iter()
                    .any(|t| t.action.as_ref().is_some_and(|x| action_matches(model, a, x)));
                if hit { 0.0 } else { 1.0 }
            }
            // Every tick: summed in the window's order, which keeps every
            // fit on such expectations (lively's) the same to the bit.
            c if e.share >= 1.0 => w.iter().map(|t| tick_distance(model, c, t)).sum::<f64>() / w.len() as f64,
            c => {
                let mut each: Vec<f64> = w.iter().map(|t| tick_distance(model, c, t)).collect();
                each.sort_by(f64::total_cmp);
                let counted = needed(e.share, each.len());
                each.iter().take(counted).sum::<f64>() / counted.max(1) as f64
            }
        };
    }
    (total / e.checks.len().max(1) as f64).clamp(0.0, 1.0)
}

fn tick_distance(model: &Model, c: &Check, t: &Tick) -> f64 {
    if tick_check(model, c, t).is_none() {
        return 0.0;
    }
    match c {
        Check::Emotion(set) => {
            let space = &model.space();
            let neutral = space.neutral();
            let angular = set
                .iter()
                .filter(|&&e| e != neutral)
                .filter_map(|&e| {
                    let lo = space.lower_edge(e)?;
                    let next = crate::model::EmotionId(((e.index() + 1) % space.words().max(1)) as u16);
                    let hi = space.lower_edge(next)?;
                    Some(outside_arc(t.emotion.angle_deg(), lo, hi) / 180.0)
                })
                .fold(f64::INFINITY, f64::min);
            // A word is reached by turning (and growing out of neutral),
            // neutral by shrinking the radius.
            let grow = if t.emotion.emotion == neutral {
                (space.neutral_radius() - t.emotion.radius()).max(0.0) / space.neutral_radius().max(1e-9) * 0.25
            } else {
                0.0
            };
            let to_word = angular + grow;
            let to_neutral = if set.contains(&neutral) {
                (t.emotion.radius() - space.neutral_radius()).max(0.0)
            } else {
                f64::INFINITY
            };
            to_word.min(to_neutral).clamp(1e-6, 1.0)
        }
        Check::Motive {
            id,
            satisfaction: Some((lo, hi)),
            engaged: None,
            active: None,
        } => match t.motives.get(id.index()).and_then(|r| r.satisfaction) {
            Some(s) => ((lo - s).max(s - hi).max(0.0) / 2.0).clamp(1e-6, 1.0),
            None => 1.0,
        },
        _ => 1.0,
    }
}

/// How safely a run meets one expectation, in [0, 1]: for each emotion
/// check, the mean over the window of how deep inside the acceptable
/// sectors (neighbours merged) the angle lies, over 20° (1 from 20° on);
/// 0 if the expectation fails; 1 for checks without a geometry. A search
/// that keeps going once everything is met moves toward the middle of
/// what is acceptable, which carries over to sessions it has not seen.
pub fn margin(model: &Model, e: &Expect, ticks: &[Tick]) -> f64 {
    let w = window(e, ticks);
    if w.is_empty() || check_one(model, e, ticks).is_some() {
        return 0.0;
    }
    let mut total = 0.0;
    let mut counted = 0usize;
    for c in &e.checks {
        if let Check::Emotion(set) = c {
            let mut each: Vec<f64> = w.iter().map(|t| (depth(model, set, t) / 20.0).min(1.0)).collect();
            if e.share < 1.0 {
                // The deepest ticks first: a share of the window is what must hold.
                each.sort_by(|a, b| b.total_cmp(a));
            }
            let k = needed(e.share, each.len());
            total += each.iter().take(k).sum::<f64>() / k.max(1) as f64;
            counted += 1;
        }
    }
    if counted == 0 { 1.0 } else { total / counted as f64 }
}

/// Degrees from a tick's angle to the nearest edge of the acceptable
/// sectors around it (0 if its word is not acceptable; 180 if all are).
fn depth(model: &Model, set: &[EmotionId], t: &Tick) -> f64 {
    let space = &model.space();
    let n = space.words();
    if !set.contains(&t.emotion.emotion) || t.emotion.emotion == space.neutral() || n == 0 {
        return if set.contains(&t.emotion.emotion) { 20.0 } else { 0.0 };
    }
    let id = |i: usize| EmotionId((i % n) as u16);
    let i = t.emotion.emotion.index();
    let (mut up, mut down) = (i, i);
    for _ in 0..n {
        if !set.contains(&id(up + 1)) {
            break;
        }
        up += 1;
    }
    for _ in 0..n {
        if !set.contains(&id(down + n - 1)) {
            break;
        }
        down += n - 1;
    }
    if up - i + 1 >= n {
        return 180.0;
    }
    let a = t.emotion.angle_deg();
    let upper = space.lower_edge(id(up + 1)).unwrap_or(a);
    let lower = space.lower_edge(id(down)).unwrap_or(a);
    (upper - a).rem_euclid(360.0).min((a - lower).rem_euclid(360.0))
}

/// Degrees from `angle` to the arc [lo, hi) going counter-clockwise from lo
/// (0 inside).
fn outside_arc(angle: f64, lo: f64, hi: f64) -> f64 {
    let width = (hi - lo).rem_euclid(360.0);
    let from_lo = (angle - lo).rem_euclid(360.0);
    if from_lo < width {
        0.0
    } else {
        (from_lo - width).min(360.0 - from_lo)
    }
}

const EPS: f64 = 1e-9;

/// How many of `n` ticks a check must hold at, for a share of them (at
/// least one).
fn needed(share: f64, n: usize) -> usize {
    let k = (share * n as f64 - EPS).ceil();
    if k < 1.0 { 1 } else { (k as usize).min(n) }
}

fn window<'a>(e: &Expect, ticks: &'a [Tick]) -> &'a [Tick] {
    let start = ticks.partition_point(|t| t.t < e.from - EPS);
    let end = match e.to {
        Some(to) => ticks.partition_point(|t| t.t <= to + EPS),
        None => (start + 1).min(ticks.len()),
    };
    ticks.get(start..end.max(start)).unwrap_or(&[])
}

/// Check one expectation: the first failure found, if any.
pub fn check_one(model: &Model, e: &Expect, ticks: &[Tick]) -> Option<Failure> {
    let w = window(e, ticks);
    let when = match e.to {
        Some(to) => format!("from {} s to {to} s", e.from),
        None => format!("at {} s", e.from),
    };
    if w.is_empty() {
        return Some(Failure {
            span: e.span,
            t: e.from,
            message: format!(
                "no tick {when} (the run ends at {:.2} s)",
                ticks.last().map_or(0.0, |t| t.t)
            ),
        });
    }
    for c in &e.checks {
        if let Check::Action(a) = c {
            if !w
                .iter()
                .any(|t| t.action.as_ref().is_some_and(|x| action_matches(model, a, x)))
            {
                let seen: Vec<String> = w
                    .iter()
                    .filter_map(|t| t.action.as_ref().map(|x| describe_action(model, x)))
                    .collect();
                let seen = if seen.is_empty() {
                    "no action".to_string()
                } else {
                    seen.join("; ")
                };
                return Some(Failure {
                    span: e.span,
                    t: e.from,
                    message: format!("expected an action {} {when}, saw {seen}", describe_check(model, a)),
                });
            }
            continue;
        }
        if e.share >= 1.0 {
            for t in w {
                if let Some(message) = tick_check(model, c, t) {
                    return Some(Failure {
                        span: e.span,
                        t: t.t,
                        message: format!("at {:.2} s: {message}", t.t),
                    });
                }
            }
            continue;
        }
        let missed: Vec<(f64, String)> = w
            .iter()
            .filter_map(|t| tick_check(model, c, t).map(|m| (t.t, m)))
            .collect();
        let held = w.len() - missed.len();
        if held < needed(e.share, w.len()) {
            let (t, first) = missed.first().cloned().unwrap_or_default();
            return Some(Failure {
                span: e.span,
                t,
                message: format!(
                    "{when}: it holds at {held} of {} ticks ({:.0} %), expected at least {:.0} %; first at {t:.2} s: {first}",
                    w.len(),
                    100.0 * held as f64 / w.len() as f64,
                    100.0 * e.share
                ),
            });
        }
    }
    None
}

fn motive_name(model: &Model, m: Option<MotiveId>) -> String {
    m.and_then(|m| model.motives().get(m.index()))
        .map_or_else(|| "none".to_string(), |m| format!("`{}`", m.name))
}

fn tick_check(model: &Model, c: &Check, t: &Tick) -> Option<String> {
    match c {
        Check::Winner(want) => (t.winner != *want).then(|| {
            format!(
                "the winner is {}, expected {}",
                motive_name(model, t.winner),
                motive_name(model, *want)
            )
        }),
        Check::Emotion(set) => (!set.contains(&t.emotion.emotion)).then(|| {
            let names: Vec<String> = set.iter().map(|e| format!("`{}`", model.space().name(*e))).collect();
            format!(
                "the emotion is `{}`, expected {}",
                model.space().name(t.emotion.emotion),
                names.join(" or ")
            )
        }),
        Check::Motive {
            id,
            engaged,
            active,
            satisfaction,
        } => {
            let r = t.motives.get(id.index())?;
            let name = motive_name(model, Some(*id));
            if let Some(want) = engaged {
                if r.engaged != *want {
                    return Some(format!("{name} is {}, expected {}", state(r.engaged), state(*want)));
                }
            }
            if let Some(want) = active {
                if r.active != *want {
                    return Some(format!(
                        "{name} is {}active, expected it {}active",
                        if r.active { "" } else { "not " },
                        if *want { "" } else { "not " }
                    ));
                }
            }
            if let Some((lo, hi)) = satisfaction {
                match r.satisfaction {
                    Some(s) if s >= lo - EPS && s <= hi + EPS => {}
                    Some(s) => {
                        return Some(format!("{name} has S = {s:.4}, expected within [{lo}, {hi}]"));
                    }
                    None => {
                        return Some(format!("{name} is idle (no S), expected S within [{lo}, {hi}]"));
                    }
                }
            }
            None
        }
        Check::Action(_) => None,
    }
}

fn state(engaged: bool) -> &'static str {
    crate::engine::Engagement::of(engaged).as_str()
}

fn action_matches(model: &Model, a: &ActionCheck, x: &crate::engine::Action) -> bool {
    let c = model.behaviours().candidates.get(x.candidate as usize);
    a.emotion.is_none_or(|e| e == x.emotion)
        && a.motive.is_none_or(|m| m == x.motive)
        && a.gesture
            .is_none_or(|g| c.and_then(|c| c.gesture).map(|id| id.index()) == Some(g))
        && a.speech.as_ref().is_none_or(|s| {
            c.and_then(|c| c.speech.as_ref())
                .is_some_and(|sp| sp.contains(s.as_str()))
        })
}

fn describe_check(model: &Model, a: &ActionCheck) -> String {
    let mut parts = Vec::new();
    if let Some(e) = a.emotion {
        parts.push(format!("emotion `{}`", model.space().name(e)));
    }
    if let Some(m) = a.motive {
        parts.push(format!("motive {}", motive_name(model, m)));
    }
    if let Some(g) = a.gesture.and_then(|g| model.behaviours().gestures.get(g)) {
        parts.push(format!("gesture `{}`", g.name));
    }
    if let Some(s) = &a.speech {
        parts.push(format!("speech with \"{s}\""));
    }
    if parts.is_empty() {
        "(any)".to_string()
    } else {
        format!("with {}", parts.join(", "))
    }
}

fn describe_action(model: &Model, x: &crate::engine::Action) -> String {
    let speech = model
        .behaviours()
        .candidates
        .get(x.candidate as usize)
        .and_then(|c| c.speech.as_deref())
        .unwrap_or("");
    format!(
        "a{} {} under {} \"{speech}\"",
        x.seq,
        model.space().name(x.emotion),
        motive_name(model, x.motive)
    )
}
