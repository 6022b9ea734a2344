//! `[mood]` and `[personality]` (by convention in `emotions/mood.toml`):
//! checked numbers with units, into a [`Mood`]. Without `[mood]` there is
//! no mood, and a `[personality]` alone is reported (it would set nothing).

use super::{Cx, Needed, Parsed, single};
use crate::diag::{Code, Diagnostic};
use crate::model::mood::{Mood, Personality};
use crate::source::FileId;
use crate::tables::{self, EmotionsFile, MoodTable, PersonalityTable, Spanned};

/// Longest pull or half-life: a day.
const MAX_SECONDS: f64 = 86_400.0;

/// What the mood tables resolve to.
pub(super) struct Resolved {
    /// The mood, when `[mood]` is there and sound.
    pub mood: Option<Mood>,
    /// Whether a `[mood]` table was written (sound or not, or lost to a
    /// TOML error): behaviours may then name a mood without being told
    /// there is none.
    pub written: bool,
}

/// Resolve `[mood]` and `[personality]` across the files of `emotions/`.
pub(super) fn resolve(cx: &mut Cx<'_>, parsed: &Parsed<EmotionsFile>) -> Resolved {
    let mood = single(cx, parsed, "emotions", "mood", |f| f.mood.as_ref(), Needed::Optional);
    let personality = single(
        cx,
        parsed,
        "emotions",
        "personality",
        |f| f.personality.as_ref(),
        Needed::Optional,
    );
    let written = mood.is_some() || parsed.broken.section("mood");
    let personality_written = personality.is_some() || parsed.broken.section("personality");
    let personality = personality.and_then(|(file, p)| {
        if !written {
            cx.report(
                Diagnostic::new(Code::MissingProperty, "a `[personality]` without a `[mood]`")
                    .at(tables::span_of(file, p))
                    .label("sets the baseline of a mood the profile does not have")
                    .help("add `[mood]` with `pull = \"30s\"` and `half_life = \"2min\"` beside it (see README, *Mood and personality*)"),
            );
        }
        personality_values(cx, file, p.get_ref())
    });
    let mood = mood.and_then(|(file, m)| mood_values(cx, file, m, personality, personality_written));
    Resolved { mood, written }
}

fn personality_values(cx: &mut Cx<'_>, file: FileId, p: &PersonalityTable) -> Option<Personality> {
    let mut ok = true;
    let mut trait_value = |v: &Spanned<f64>, name: &str| {
        let x = *v.get_ref();
        if (-1.0..=1.0).contains(&x) {
            x
        } else {
            ok = false;
            cx.report(
                Diagnostic::new(Code::OutOfRange, format!("{name} {x} is outside [-1, 1]"))
                    .at(tables::span_of(file, v))
                    .label("not in [-1, 1]")
                    .help("each Big Five trait is in [-1, 1]: -1 the least, 0 average, 1 the most"),
            );
            0.0
        }
    };
    let p = Personality {
        openness: trait_value(&p.openness, "openness"),
        conscientiousness: trait_value(&p.conscientiousness, "conscientiousness"),
        extraversion: trait_value(&p.extraversion, "extraversion"),
        agreeableness: trait_value(&p.agreeableness, "agreeableness"),
        neuroticism: trait_value(&p.neuroticism, "neuroticism"),
    };
    ok.then_some(p)
}

fn mood_values(
    cx: &mut Cx<'_>,
    file: FileId,
    m: &Spanned<MoodTable>,
    personality: Option<Personality>,
    personality_written: bool,
) -> Option<Mood> {
    let t = m.get_ref();
    let pull = duration(cx, file, &t.pull, "pull");
    let half_life = duration(cx, file, &t.half_life, "half_life");
    let mut in_range = |v: Option<&Spanned<f64>>, name: &str, default: f64, range: (f64, f64), open_low: bool| {
        let Some(v) = v else { return Some(default) };
        let x = *v.get_ref();
        let low_ok = if open_low { x > range.0 } else { x >= range.0 };
        if x.is_finite() && low_ok && x <= range.1 {
            return Some(x);
        }
        let bracket = if open_low { "(" } else { "[" };
        cx.report(
            Diagnostic::new(
                Code::OutOfRange,
                format!("`{name}` {x} is outside {bracket}{}, {}]", range.0, range.1),
            )
            .at(tables::span_of(file, v))
            .label(format!("not in {bracket}{}, {}]", range.0, range.1)),
        );
        None
    };
    let max_step = in_range(t.max_step.as_ref(), "max_step", 0.02, (0.0, 1.0), true);
    let threshold = in_range(t.threshold.as_ref(), "threshold", 0.1, (0.0, 1.0), false);
    let valence_bias = in_range(t.valence_bias.as_ref(), "valence_bias", 0.0, (-1.0, 1.0), false);
    let decay_bias = in_range(t.decay_bias.as_ref(), "decay_bias", 0.0, (-1.0, 1.0), false);
    let baseline = match (&t.baseline, personality) {
        (Some(b), _) if personality_written => {
            cx.report(
                Diagnostic::new(Code::Conflict, "the mood has a `baseline` and a `[personality]`")
                    .at(tables::span_of(file, b))
                    .label("the personality sets the baseline")
                    .help("remove `baseline`, or `[personality]` to set the baseline by hand"),
            );
            None
        }
        (Some(b), _) => {
            let b = b.get_ref();
            let v = in_range(Some(&b.valence), "baseline.valence", 0.0, (-1.0, 1.0), false);
            let a = in_range(Some(&b.arousal), "baseline.arousal", 0.0, (-1.0, 1.0), false);
            v.zip(a)
        }
        (None, Some(p)) => Some(p.baseline()),
        (None, None) => Some((0.0, 0.0)),
    };
    Some(Mood {
        personality,
        baseline: baseline?,
        pull: pull?,
        half_life: half_life?,
        max_step: max_step?,
        threshold: threshold?,
        valence_bias: valence_bias?,
        decay_bias: decay_bias?,
    })
}

/// `"30s"`, `"500ms"`, `"2min"`: a positive duration of at most a day.
fn duration(cx: &mut Cx<'_>, file: FileId, v: &Spanned<String>, name: &str) -> Option<f64> {
    let text = v.get_ref().trim();
    let parsed = [("ms", 1e-3), ("min", 60.0), ("s", 1.0)]
        .into_iter()
        .find_map(|(unit, scale)| text.strip_suffix(unit).map(|n| (n, scale)))
        .and_then(|(n, scale)| n.parse::<f64>().ok().map(|x| x * scale))
        .filter(|x| x.is_finite() && *x > 0.0 && *x <= MAX_SECONDS);
    if parsed.is_none() {
        cx.report(
            Diagnostic::new(Code::UnitSyntax, format!("`{name} = \"{text}\"` is not a duration"))
                .at(tables::span_of(file, v))
                .label("a number with `ms`, `s` or `min`")
                .help(format!(
                    "write a positive time of at most a day, e.g. `{name} = \"30s\"` or `{name} = \"2min\"`"
                )),
        );
    }
    parsed
}
