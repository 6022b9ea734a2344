//! Explanations in sentences a person can read.

use super::build::{Cause, Explanation};
use crate::engine::Event;

/// The sentences of one moment: the emotion, the winner and what moved
/// its S, what set arousal, what moved valence, the action, and the other
/// motives that changed.
pub fn sentences(e: &Explanation) -> Vec<String> {
    let mut out = vec![emotion(e)];
    if let Some(m) = &e.mood {
        out.push(mood(m));
    }
    out.push(winner(e));
    out.push(arousal(e));
    out.push(valence(e));
    out.push(action(e));
    for m in &e.motives {
        let is_winner = e.winner.as_ref().is_some_and(|w| w.name == m.name);
        let verb = match m.event {
            Event::Engaged => "engaged",
            Event::Released => "was released",
            Event::Completed => "was satisfied and let go",
            Event::Blocked => "would have engaged, but is already satisfied for this partner",
            _ => continue,
        };
        if is_winner {
            continue;
        }
        let because = m.cause.as_ref().map(|c| format!(": {}", cause(c))).unwrap_or_default();
        out.push(format!("{} {verb}{because}.", m.name));
    }
    out
}

/// The mood, its side since when, and how that time was spent: "The mood
/// is negative ... since 61.00 s: in those 58.00 s the robot was mostly
/// tense (41.0 s), while SelfPreservation won (52.0 s), in the intimate
/// zone (55.0 s)."
fn mood(m: &super::build::MoodNow) -> String {
    let s = &m.since;
    let head = format!(
        "The mood is {} ((V, A) = ({}, {}), at {}'s point)",
        s.side,
        num(m.valence),
        num(m.arousal),
        m.word
    );
    let span = s.last_t - s.since;
    if span <= 0.0 {
        return format!("{head}, since this tick.");
    }
    let top = |list: &[(String, f64)]| {
        list.iter()
            .take(2)
            .map(|(n, t)| format!("{n} ({t:.1} s)"))
            .collect::<Vec<_>>()
            .join(" and ")
    };
    let winner = match s.winners.first() {
        Some((w, t)) if w == "nothing" => format!("no motive winning ({t:.1} s)"),
        Some((w, t)) => format!("{w} winning ({t:.1} s)"),
        None => "no motive winning".to_string(),
    };
    let zone = s
        .zones
        .first()
        .map(|(z, t)| format!(", in the {z} zone ({t:.1} s)"))
        .unwrap_or_default();
    format!(
        "{head}, and has been since {:.2} s: in those {span:.2} s the robot was mostly {}, with {winner}{zone}.",
        s.since,
        top(&s.emotions)
    )
}

fn emotion(e: &Explanation) -> String {
    let point = format!(
        "(V, A) = ({}, {}) lies at {:.2}° and radius {:.2}",
        num(e.valence),
        num(e.arousal),
        e.angle_deg,
        e.radius
    );
    let since = if e.emotion_since < e.t {
        format!(" It has been {} since {:.2} s.", e.emotion, e.emotion_since)
    } else {
        format!(" It became {} at this tick.", e.emotion)
    };
    if e.emotion == "neutral" {
        return format!(
            "At {:.2} s (tick {}) the robot is neutral: {point}, inside the neutral radius {}.{since}",
            e.t, e.tick, e.neutral_radius
        );
    }
    let sector = e
        .sector
        .map(|[lo, hi]| format!(", in {}'s sector [{lo:.2}°, {hi:.2}°)", e.emotion))
        .unwrap_or_default();
    let blend: Vec<String> = e.blend.iter().map(|(w, x)| format!("{w} {x:.2}")).collect();
    format!(
        "At {:.2} s (tick {}) the robot is {}: {point}{sector}; the blend is {}.{since}",
        e.t,
        e.tick,
        e.emotion,
        blend.join(", ")
    )
}

fn winner(e: &Explanation) -> String {
    let Some(w) = &e.winner else {
        return "No motive is active, so nothing wins and valence moves toward 0.".to_string();
    };
    let since = if w.since < e.t {
        format!("since {:.2} s", w.since)
    } else {
        "from this tick".to_string()
    };
    let s = w.satisfaction.map_or_else(|| "-".to_string(), num);
    let mut text = format!(
        "{} wins ({since}): it is the highest active motive, with S = {s} between min {} and max {}.",
        w.name,
        bound(w.min),
        bound(w.max)
    );
    let moved = match (w.s_before, w.satisfaction) {
        (Some(a), Some(b)) if b > a => format!("S rose by {} from {}", num(b - a), num(a)),
        (Some(a), Some(b)) if b < a => format!("S fell by {} from {}", num(a - b), num(a)),
        (Some(_), Some(_)) => "S stayed".to_string(),
        _ => format!("it engaged with S = {s}"),
    };
    match (&w.cause, w.event) {
        (Some(c), Event::Engaged) => text.push_str(&format!(" It engaged at this tick: {}.", cause(c))),
        (Some(c), Event::Steady) => {
            text.push_str(&format!(" {moved}: neither it nor its opposite held ({}).", cause(c)))
        }
        (Some(c), _) => text.push_str(&format!(" {moved} because {}.", cause(c))),
        (None, _) => text.push_str(&format!(" {moved}.")),
    }
    text
}

/// "`looking == forward` (satisfying) does not hold (looking = away)".
fn cause(c: &Cause) -> String {
    let values: Vec<String> = c
        .percepts
        .iter()
        .map(|(n, v)| match v {
            Some(v) => format!("{n} = {v}"),
            None => format!("{n} not perceived"),
        })
        .collect();
    let values = if values.is_empty() {
        String::new()
    } else {
        format!(" ({})", values.join(", "))
    };
    format!(
        "its {} condition `{}` {}{values}",
        c.property,
        c.condition,
        if c.holds { "holds" } else { "does not hold" }
    )
}

fn arousal(e: &Explanation) -> String {
    let a = &e.arousal_cause;
    let zone = match a.form.as_str() {
        "zones" => format!(
            "I = {} × s + {} × {} in the {} zone",
            num(a.stimulus_weight),
            num(a.zone_weight),
            num(a.zone_intensity),
            a.zone
        ),
        _ => format!("I is the weighted sum in the {} zone", a.zone),
    };
    let source = match &a.source {
        // With `combine = "max"` s is the strongest percept's intensity;
        // with sum or mean it is a combination, led by that percept.
        Some(s) if (s.intensity - a.stimulus).abs() < 1e-12 => format!(
            "s = {} comes from {} = {} (intensity {})",
            num(a.stimulus),
            s.channel,
            s.value,
            num(s.intensity)
        ),
        Some(s) => format!(
            "s = {} combines the stimulus percepts, the strongest {} = {} (intensity {})",
            num(a.stimulus),
            s.channel,
            s.value,
            num(s.intensity)
        ),
        None => "no stimulus percept was recognised, so s = 0".to_string(),
    };
    if a.event == "set" {
        let why = if a.decay_when == "zero" {
            format!("I = {} is not zero", num(a.intensity))
        } else {
            format!("I changed from {} to {}", num(a.previous_intensity), num(a.intensity))
        };
        let raw = a.weight * a.intensity;
        let set = if (raw - a.value).abs() < 1e-9 {
            format!("Arousal was set to {} = {} × I", num(a.value), num(a.weight))
        } else {
            format!(
                "Arousal was set to {} × I = {}, clamped to {}",
                num(a.weight),
                num(raw),
                num(a.value)
            )
        };
        format!("{set} because {why}: {zone}, and {source}.")
    } else {
        let why = if a.decay_when == "zero" {
            "I is zero".to_string()
        } else {
            format!("I stayed at {}", num(a.intensity))
        };
        let moved = if (a.before - a.value).abs() < 1e-12 {
            format!(
                "Arousal stays at {} (it decays {} and is clamped to [-1, 1])",
                num(a.value),
                a.decay
            )
        } else {
            format!(
                "Arousal decayed from {} to {} ({})",
                num(a.before),
                num(a.value),
                a.decay
            )
        };
        format!("{moved} because {why}: {zone}, and {source}.")
    }
}

fn valence(e: &Explanation) -> String {
    let v = &e.valence_cause;
    let toward = match &e.winner {
        Some(w) => format!("{}'s S {}", w.name, num(v.target)),
        None => "0".to_string(),
    };
    if (v.value - v.before).abs() < 1e-12 {
        format!(
            "Valence stays at {} (it moves toward {toward}, at most {} per tick).",
            num(v.value),
            num(v.weight)
        )
    } else {
        format!(
            "Valence moved from {} to {} toward {toward}, at most {} per tick.",
            num(v.before),
            num(v.value),
            num(v.weight)
        )
    }
}

fn action(e: &Explanation) -> String {
    let a = &e.action;
    let pair = match &e.winner {
        Some(w) => format!("{} under {}", e.emotion, w.name),
        None => format!("{} with no winner", e.emotion),
    };
    match a.reason.as_str() {
        "chosen" => {
            let whose = match a.pool.as_deref() {
                Some("motive") => "the winner's own for this emotion",
                Some("emotion") => "the emotion's general ones",
                _ => "neutral's, as the emotion has none",
            };
            let excluded = a
                .excluded
                .map(|x| format!(", leaving out #{x}, the previous action's"))
                .unwrap_or_default();
            format!(
                "Action {} was emitted: candidate #{} of {} for {pair} ({whose}), drawn by the seeded stream{excluded}.",
                a.id.as_deref().unwrap_or("?"),
                a.chosen.unwrap_or(0),
                a.candidates
            )
        }
        "already_acted" => {
            format!("No action: {pair} has already been handled (acted on, or found no behaviour to act with).")
        }
        "dwelling" => format!(
            "No action yet: {pair} has held {} of the {} ticks it must hold.",
            a.held, a.min_dwell
        ),
        "cooling_down" => format!(
            "No action: the last was {} s ago, and the cooldown is {} s.",
            a.since_last.map_or_else(|| "-".to_string(), num),
            num(a.cooldown)
        ),
        _ => format!("No action: no behaviour fits {pair}, nor neutral."),
    }
}

/// What changed between two moments.
pub fn changes(from: &Explanation, to: &Explanation) -> Vec<String> {
    let mut out = Vec::new();
    let span = format!("From {:.2} s to {:.2} s", from.t, to.t);
    if from.emotion == to.emotion {
        out.push(format!(
            "{span} the robot stayed {} ({:.2}° → {:.2}°); valence {} → {}, arousal {} → {}.",
            to.emotion,
            from.angle_deg,
            to.angle_deg,
            num(from.valence),
            num(to.valence),
            num(from.arousal),
            num(to.arousal)
        ));
    } else {
        out.push(format!(
            "{span} the emotion went from {} ({:.2}°) to {} ({:.2}°, since {:.2} s); valence {} → {}, arousal {} → {}.",
            from.emotion,
            from.angle_deg,
            to.emotion,
            to.angle_deg,
            to.emotion_since,
            num(from.valence),
            num(to.valence),
            num(from.arousal),
            num(to.arousal)
        ));
    }
    let name = |w: &Option<super::Winner>| w.as_ref().map_or("no motive".to_string(), |w| w.name.clone());
    let (a, b) = (name(&from.winner), name(&to.winner));
    if a == b {
        out.push(format!("The winner is still {b}."));
    } else {
        let since = to
            .winner
            .as_ref()
            .map(|w| format!(" (since {:.2} s)", w.since))
            .unwrap_or_default();
        out.push(format!("The winner changed from {a} to {b}{since}."));
    }
    for (m0, m1) in from.motives.iter().zip(&to.motives) {
        if m0.state != m1.state {
            out.push(format!(
                "{} went {} → {} at {:.2} s.",
                m1.name, m0.state, m1.state, m1.since
            ));
        } else if let (Some(s0), Some(s1)) = (m0.satisfaction, m1.satisfaction) {
            if (s1 - s0).abs() > 1e-9 {
                out.push(format!("{}'s S went {} → {}.", m1.name, num(s0), num(s1)));
            }
        }
    }
    let mut percepts = Vec::new();
    for (n, v1) in &to.percepts {
        match from.percepts.iter().find(|(m, _)| m == n) {
            Some((_, v0)) if v0 == v1 => {}
            Some((_, v0)) => percepts.push(format!("{n} {v0} → {v1}")),
            None => percepts.push(format!("{n} appeared ({v1})")),
        }
    }
    for (n, _) in &from.percepts {
        if !to.percepts.iter().any(|(m, _)| m == n) {
            percepts.push(format!("{n} is no longer perceived"));
        }
    }
    if percepts.is_empty() {
        out.push("The percepts are the same.".to_string());
    } else {
        out.push(format!("Percepts: {}.", percepts.join("; ")));
    }
    out
}

/// A number for people: at most 3 decimals, no trailing zeros.
fn num(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// A threshold: `none` for an unset (infinite) one.
fn bound(x: f64) -> String {
    if x.is_finite() { num(x) } else { "none".to_string() }
}
