//! The numbers of a profile that can be tuned, where each is written, and
//! a profile with new values written in their place.
//!
//! A parameter is named as a person would say it: `Interact.pos_step` for a
//! motive's number (`initial`, `max`, `min`, `pos_step`, `neg_step`,
//! `pos_rate`, `neg_rate`, `on_satisfy`, `on_dissatisfy`), and a dotted
//! path for a TOML number: `arousal.step`, `valence.weight`,
//! `arousal.zones.intimate.zone_weight` (an array of tables is indexed by
//! its entries' `name`), `channels.hand_gesture.intensity.wave_one_hand`.
//! A duration written as a string (`mood.pull = "30s"`, a channel's `hold`)
//! is tuned in the unit written.
//! Only numbers that are written can be tuned: each has the byte range of
//! its literal, and a tuned profile is the original text with those ranges
//! replaced, so comments and layout stay.

use toml::de::{DeTable, DeValue};

use crate::profile::ProfileSource;
use crate::source::FileId;
use crate::syntax::{self, ast};

/// One tunable number of a profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Its name (`Interact.pos_step`, `arousal.step`).
    pub name: String,
    /// The file, by index into the profile's files.
    pub file: usize,
    /// The byte range of the number's literal.
    pub range: std::ops::Range<usize>,
    /// Its value as written.
    pub value: f64,
    /// Whether it must stay an integer (a TOML integer).
    pub integer: bool,
}

/// Every tunable number of a profile, in file order. Files that do not
/// parse contribute nothing (`check` reports them).
pub fn catalogue(source: &ProfileSource) -> Vec<Param> {
    let mut out = Vec::new();
    for (i, (path, text)) in source.files.iter().enumerate() {
        if path.ends_with(".motive") {
            motive_numbers(i, text, &mut out);
        } else if path.ends_with(".toml") {
            if let Ok(table) = DeTable::parse(text) {
                table_numbers(i, "", table.get_ref(), &mut out);
            }
        }
    }
    out
}

fn motive_numbers(file: usize, text: &str, out: &mut Vec<Param>) {
    let (Some(tree), _, _) = syntax::parse(FileId(0), text) else {
        return;
    };
    for m in &tree.motives {
        for p in &m.properties {
            let span = match &p.value {
                ast::Value::Number(_, s) | ast::Value::Set(_, s) => *s,
                // A rate's span holds its `/s`: the number is what comes before.
                ast::Value::Rate(_, s) => *s,
                _ => continue,
            };
            let (start, end) = (span.start as usize, span.end as usize);
            let Some(literal) = text.get(start..end) else { continue };
            let number = literal.split('/').next().unwrap_or(literal).trim_end();
            let Ok(value) = number.parse::<f64>() else { continue };
            out.push(Param {
                name: format!("{}.{}", m.name.name, p.key.name),
                file,
                range: start..start + number.len(),
                value,
                integer: false,
            });
        }
    }
}

fn table_numbers(file: usize, prefix: &str, table: &DeTable<'_>, out: &mut Vec<Param>) {
    for (key, value) in table.iter() {
        let path = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        value_numbers(file, &path, value, out);
    }
}

fn value_numbers(file: usize, path: &str, value: &toml::Spanned<DeValue<'_>>, out: &mut Vec<Param>) {
    let span = value.span();
    let (literal, integer) = match value.get_ref() {
        DeValue::Integer(i) if i.radix() == 10 => (i.as_str(), true),
        DeValue::Float(f) => (f.as_str(), false),
        DeValue::Table(t) => return table_numbers(file, path, t, out),
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                // Tables in an array are named by their `name`, else numbered.
                let name = match item.get_ref() {
                    DeValue::Table(t) => t
                        .iter()
                        .find(|(k, _)| k.get_ref() == "name")
                        .and_then(|(_, v)| v.get_ref().as_str().map(str::to_string)),
                    _ => None,
                };
                let key = name.unwrap_or_else(|| i.to_string());
                value_numbers(file, &format!("{path}.{key}"), item, out);
            }
            return;
        }
        DeValue::String(text) => return duration_number(file, path, text, span, out),
        _ => return,
    };
    let Ok(value) = literal.replace('_', "").parse::<f64>() else {
        return;
    };
    out.push(Param {
        name: path.to_string(),
        file,
        range: span,
        value,
        integer,
    });
}

/// A duration written as a string (`pull = "30s"`, `hold = "500ms"`): its
/// number is tunable in the unit written. Only a plain one-line string
/// whose text is the number and the unit (its span is the text and two
/// quotes), so the number's place in the file is known.
fn duration_number(file: usize, path: &str, text: &str, span: std::ops::Range<usize>, out: &mut Vec<Param>) {
    let Some(number) = ["ms", "min", "s"].into_iter().find_map(|u| text.strip_suffix(u)) else {
        return;
    };
    let plain = !number.is_empty() && number.bytes().all(|b| b.is_ascii_digit() || b == b'.');
    let (Ok(value), true, true) = (number.parse::<f64>(), plain, span.len() == text.len() + 2) else {
        return;
    };
    let start = span.start + 1;
    out.push(Param {
        name: path.to_string(),
        file,
        range: start..start + number.len(),
        value,
        integer: false,
    });
}

/// The profile with each parameter's literal replaced by its new value.
pub fn apply(source: &ProfileSource, params: &[Param], values: &[f64]) -> ProfileSource {
    let mut out = source.clone();
    for (i, (_, text)) in out.files.iter_mut().enumerate() {
        let mut edits: Vec<(&Param, f64)> = params
            .iter()
            .zip(values)
            .filter(|(p, _)| p.file == i)
            .map(|(p, v)| (p, *v))
            .collect();
        if edits.is_empty() {
            continue;
        }
        // From the end, so the earlier ranges stay where they are.
        edits.sort_by_key(|(p, _)| std::cmp::Reverse(p.range.start));
        for (p, v) in edits {
            if text.get(p.range.clone()).is_some() {
                text.replace_range(p.range.clone(), &literal(v, p.integer));
            }
        }
    }
    out
}

/// A value as it is written into a profile: an integer, or a decimal with
/// at most [`SIGNIFICANT`] significant digits and no exponent.
pub fn literal(x: f64, integer: bool) -> String {
    if integer {
        return format!("{}", x.round() as i64);
    }
    let text = format!("{:.*}", decimals(x), x);
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    let text = if text == "-0" { "0".to_string() } else { text };
    // A float stays a float in TOML (`1` would be an integer).
    if text.contains('.') { text } else { format!("{text}.0") }
}

/// The value a parameter takes once written: what the tuned profile holds.
pub fn rounded(x: f64, integer: bool) -> f64 {
    literal(x, integer).parse().unwrap_or(x)
}

/// [`rounded`], kept within `[min, max]` where the rounding would leave
/// it: one unit of the last written digit inward (bounds closer than that
/// keep the plain rounding).
pub fn rounded_within(x: f64, min: f64, max: f64, integer: bool) -> f64 {
    let r = rounded(x, integer);
    if (min..=max).contains(&r) {
        return r;
    }
    let unit = if integer {
        1.0
    } else {
        10f64.powi(-(decimals(r) as i32))
    };
    let inward = if r < min {
        rounded(r + unit, integer)
    } else {
        rounded(r - unit, integer)
    };
    if (min..=max).contains(&inward) { inward } else { r }
}

/// Significant digits of a tuned value.
pub const SIGNIFICANT: i32 = 3;

fn decimals(x: f64) -> usize {
    if x == 0.0 || !x.is_finite() {
        return 1;
    }
    let magnitude = x.abs().log10().floor() as i32;
    (SIGNIFICANT - 1 - magnitude).clamp(0, 12) as usize
}
