//! The arousal model (`[arousal]`): the form of the overall intensity, the
//! channels it reads, and the proxemic zones.

use super::Cx;
use super::numbers::{fraction, non_negative};
use super::names::{Names, is_ident};
use crate::diag::{Code, Diagnostic};
use crate::model::{Arousal, Channel, ChannelId, ChannelKind, Decay, DecayWhen, IntensityForm, Zone};
use crate::source::FileId;
use crate::tables::{self, ArousalKind, ArousalTable, Broken, Spanned};
use crate::vocab::Unit;

/// The arousal model (if it resolved), the zone names, and whether the
/// zones were read.
pub(super) fn model(
    cx: &mut Cx<'_>,
    file: FileId,
    a: &ArousalTable,
    channels: &[Channel],
    names: &Names,
    broken: &Broken,
) -> (Option<Arousal>, Names, bool) {
    let decay = match (&a.step, &a.rate) {
        (Some(step), None) => Some(Decay::PerTick(non_negative(cx, file, step, "arousal step"))),
        (None, Some(rate)) => Some(Decay::PerSecond(non_negative(cx, file, rate, "arousal rate"))),
        (Some(_), Some(rate)) => {
            cx.report(
                Diagnostic::new(Code::Conflict, "`[arousal]` has both `step` and `rate`")
                    .at(tables::span_of(file, rate))
                    .help("give `step` (a decay per tick, the paper's) or `rate` (a decay per second), not both"),
            );
            None
        }
        (None, None) => {
            cx.report(
                Diagnostic::new(Code::MissingProperty, "`[arousal]` says neither `step` nor `rate`")
                    .at(tables::span_of(file, &a.weight))
                    .help("add `step = 0.25` (a decay per tick, the paper's) or `rate = 2.5` (per second)"),
            );
            None
        }
    };
    let decay_when = match a.decay_when.as_ref().map(|d| *d.get_ref()) {
        Some(tables::DecayWhen::Zero) => DecayWhen::Zero,
        _ => DecayWhen::Unchanged,
    };
    let weight = non_negative(cx, file, &a.weight, "arousal weight");
    let epsilon = a
        .epsilon
        .as_ref()
        .map_or(1e-9, |e| non_negative(cx, file, e, "arousal epsilon"));
    let known = Known {
        channels,
        names,
        broken,
    };
    let distance = typed_channel(
        cx,
        file,
        &a.distance,
        &known,
        |k| {
            matches!(
                k,
                ChannelKind::Number {
                    unit: None | Some(Unit::Metre),
                    ..
                }
            )
        },
        "a number channel in metres",
    );
    let Some((zones, zone_names)) = zones(cx, file, a) else {
        return (None, Names::default(), false);
    };
    let form = match (a.model, &a.weighted) {
        (ArousalKind::Zones, _) => Some(IntensityForm::Zones),
        (ArousalKind::Weighted, Some(w)) => {
            let w = w.get_ref();
            let face = typed_channel(cx, file, &w.face, &known, |k| *k == ChannelKind::Bool, "a bool channel");
            let rf = fraction(cx, file, &w.rf, "weight `rf`");
            let pr = fraction(cx, file, &w.pr, "weight `pr`");
            let sm = fraction(cx, file, &w.sm, "weight `sm`");
            face.map(|face| IntensityForm::Weighted { face, rf, pr, sm })
        }
        (ArousalKind::Weighted, None) => {
            cx.report(
                Diagnostic::new(
                    Code::MissingProperty,
                    "arousal model `weighted` needs an `[arousal.weighted]` table",
                )
                .at(tables::span_of(file, &a.weight))
                .help("give `face`, `rf`, `pr` and `sm` in `[arousal.weighted]`"),
            );
            None
        }
    };
    let stimuli = channels
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            Some(crate::model::Stimulus {
                channel: ChannelId(i as u16),
                intensity: c.intensity.clone()?,
            })
        })
        .collect();
    let arousal = match (form, distance, decay) {
        (Some(form), Some(distance), Some(decay)) => Some(Arousal {
            form,
            combine: match a.combine {
                tables::Combine::Max => crate::model::Combine::Max,
                tables::Combine::Sum => crate::model::Combine::Sum,
                tables::Combine::Mean => crate::model::Combine::Mean,
            },
            decay,
            decay_when,
            weight,
            epsilon,
            distance,
            zones,
            stimuli,
        }),
        _ => None,
    };
    (arousal, zone_names, true)
}

fn zones(cx: &mut Cx<'_>, file: FileId, a: &ArousalTable) -> Option<(Vec<Zone>, Names)> {
    let mut names = Names::default();
    let mut out: Vec<Zone> = Vec::new();
    let count = a.zones.len();
    if count == 0 || count > 16 {
        cx.report(
            Diagnostic::new(
                Code::Zones,
                format!("the arousal model needs between 1 and 16 zones, not {count}"),
            )
            .at(tables::span_of(file, &a.weight))
            .help("declare `[[arousal.zones]]` tables, nearest first"),
        );
        return None;
    }
    for (i, z) in a.zones.iter().enumerate() {
        let zt = z.get_ref();
        let span = tables::span_of(file, &zt.name);
        let last = i + 1 == count;
        let below = match (&zt.below, last) {
            (Some(b), false) => {
                let prev = out.last().map_or(0.0, |z| z.below);
                if *b.get_ref() <= prev {
                    cx.report(
                        Diagnostic::new(
                            Code::Zones,
                            format!(
                                "zone `{}` ends at {} m, not beyond the zone before it ({prev} m)",
                                zt.name.get_ref(),
                                b.get_ref()
                            ),
                        )
                        .at(tables::span_of(file, b))
                        .help("zones go nearest first, each `below` larger than the last"),
                    );
                }
                *b.get_ref()
            }
            (None, true) => f64::INFINITY,
            (Some(b), true) => {
                cx.report(
                    Diagnostic::new(Code::Zones, format!("the last zone `{}` has an upper bound", zt.name.get_ref()))
                        .at(tables::span_of(file, b))
                        .help("the last zone reaches to infinity (and holds people whose distance is unknown): remove `below`"),
                );
                f64::INFINITY
            }
            (None, false) => {
                cx.report(
                    Diagnostic::new(
                        Code::Zones,
                        format!("zone `{}` has no upper bound `below`", zt.name.get_ref()),
                    )
                    .at(span)
                    .help("only the last zone may omit `below`"),
                );
                f64::INFINITY
            }
        };
        if !is_ident(zt.name.get_ref()) {
            cx.report(
                Diagnostic::new(
                    Code::InvalidName,
                    format!("`{}` cannot be a zone name", zt.name.get_ref()),
                )
                .at(span)
                .help("zone names are identifiers (letters, digits, `_`), used in conditions as `zone == NAME`"),
            );
        }
        names.define(cx, "zone", zt.name.get_ref(), span);
        out.push(Zone {
            name: zt.name.get_ref().clone(),
            below,
            stimulus_weight: fraction(cx, file, &zt.stimulus_weight, "stimulus weight"),
            zone_weight: fraction(cx, file, &zt.zone_weight, "zone weight"),
            zone_intensity: fraction(cx, file, &zt.zone_intensity, "zone intensity"),
        });
    }
    Some((out, names))
}

/// The channels as far as they resolved, for tables that name one.
struct Known<'a> {
    channels: &'a [Channel],
    names: &'a Names,
    broken: &'a Broken,
}

fn typed_channel(
    cx: &mut Cx<'_>,
    file: FileId,
    name: &Spanned<String>,
    known: &Known<'_>,
    ok: impl Fn(&ChannelKind) -> bool,
    wanted: &str,
) -> Option<ChannelId> {
    let Known {
        channels,
        names,
        broken,
    } = *known;
    let span = tables::span_of(file, name);
    match names.get(name.get_ref()) {
        Some(i) => {
            let kind = channels.get(i).map(|c| &c.kind);
            if kind.is_some_and(ok) {
                Some(ChannelId(i as u16))
            } else {
                cx.report(
                    Diagnostic::new(
                        Code::TypeMismatch,
                        format!("channel `{}` is not {wanted}", name.get_ref()),
                    )
                    .at(span)
                    .label(format!("is {}", kind.map_or("?", ChannelKind::type_name)))
                    .help(format!("name {wanted} declared in `emotions/percepts.toml`")),
                );
                None
            }
        }
        None if broken.entry("channels", name.get_ref()) => None,
        None => {
            cx.report(
                Diagnostic::new(Code::UnknownName, format!("unknown channel `{}`", name.get_ref()))
                    .at(span)
                    .label("not a declared channel")
                    .did_you_mean(span, name.get_ref(), names.iter()),
            );
            None
        }
    }
}
