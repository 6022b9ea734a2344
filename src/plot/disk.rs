//! The circumplex disk: sectors, words, the neutral circle, the trajectory
//! coloured by time with its colour bar, and the winner changes.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{Area, Point, Px, err, tick_label};
use crate::model::{EmotionId, Model};

/// Time colour: dark blue → green → yellow, like viridis.
pub(super) fn time_colour(f: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 4] = [
        (0.0, (68.0, 1.0, 84.0)),
        (0.35, (49.0, 104.0, 142.0)),
        (0.7, (53.0, 183.0, 121.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let f = f.clamp(0.0, 1.0);
    let i = STOPS.iter().position(|s| s.0 >= f).unwrap_or(STOPS.len() - 1).max(1);
    let (Some(a), Some(b)) = (STOPS.get(i - 1), STOPS.get(i)) else {
        return BLACK;
    };
    let u = if b.0 > a.0 { (f - a.0) / (b.0 - a.0) } else { 0.0 };
    let mix = |x: f64, y: f64| (x + (y - x) * u).round() as u8;
    RGBColor(mix(a.1.0, b.1.0), mix(a.1.1, b.1.1), mix(a.1.2, b.1.2))
}

/// The disk, the trajectory, the winner changes and the colour bar.
pub(super) fn circumplex<DB: DrawingBackend>(
    area: &Area<DB>,
    points: &[Point],
    model: &Model,
    px: Px,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    // Widen the x range by the area's aspect so that the disk is round.
    let (w, h) = area.dim_in_pixel();
    let (pw, ph) = (
        f64::from(w.saturating_sub(px.n(80))).max(1.0),
        f64::from(h.saturating_sub(px.n(70))).max(1.0),
    );
    // The point reaches sqrt(2) at the corners; the words sit beyond that.
    let reach = 1.75;
    let xr = reach * pw / ph;
    let mut chart = ChartBuilder::on(area)
        .margin(px.n(20))
        .x_label_area_size(px.n(30))
        .y_label_area_size(px.n(40))
        .build_cartesian_2d(-xr..xr, -reach..reach)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("valence")
        .y_desc("arousal")
        .label_style(("sans-serif", px.font(13)))
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .draw()
        .map_err(err)?;
    let grey = RGBColor(170, 170, 170);
    let circle = |r: f64| {
        (0..=180).map(move |i| {
            (
                r * (i as f64 * 2.0f64.to_radians()).cos(),
                r * (i as f64 * 2.0f64.to_radians()).sin(),
            )
        })
    };
    chart
        .draw_series(LineSeries::new(circle(1.0), grey.stroke_width(px.n(2))))
        .map_err(err)?;
    // Where (V, A) can go: the square [-1, 1]^2.
    chart
        .draw_series(LineSeries::new(
            [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0)],
            RGBColor(235, 235, 235),
        ))
        .map_err(err)?;
    let nr = model.space().neutral_radius();
    chart
        .draw_series(LineSeries::new(circle(nr), grey.stroke_width(px.n(1))))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Text::new(
            "neutral",
            (-0.07, -nr - 0.05),
            ("sans-serif", px.font(11)).into_font().color(&grey),
        )))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new([(-1.0, 0.0), (1.0, 0.0)], RGBColor(220, 220, 220)))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new([(0.0, -1.0), (0.0, 1.0)], RGBColor(220, 220, 220)))
        .map_err(err)?;
    for i in 0..model.space().words() {
        let id = EmotionId(i as u16);
        let Some(edge) = model.space().lower_edge(id) else {
            continue;
        };
        let e = edge.to_radians();
        chart
            .draw_series(LineSeries::new(
                [(nr * e.cos(), nr * e.sin()), (1.0 * e.cos(), 1.0 * e.sin())],
                RGBColor(200, 200, 200),
            ))
            .map_err(err)?;
    }
    // A label's height in arousal units: 1.3 lines of the font.
    let line_height = px.font(12) * 1.3 * (2.0 * reach / ph);
    for label in word_labels(model, line_height, reach - line_height) {
        if label.moved {
            let a = label.angle.to_radians();
            chart
                .draw_series(LineSeries::new(
                    [(a.cos(), a.sin()), (label.x, label.y)],
                    RGBColor(215, 215, 215),
                ))
                .map_err(err)?;
        }
        let h = if label.x >= 0.0 { HPos::Left } else { HPos::Right };
        let style = ("sans-serif", px.font(12))
            .into_font()
            .color(&RGBColor(60, 60, 60))
            .pos(Pos::new(h, VPos::Center));
        chart
            .draw_series(std::iter::once(Text::new(label.text, (label.x, label.y), style)))
            .map_err(err)?;
    }
    let (t0, t1) = (points.first().map_or(0.0, |p| p.t), points.last().map_or(1.0, |p| p.t));
    let span = (t1 - t0).max(1e-9);
    chart
        .draw_series(points.windows(2).filter_map(|w| match w {
            [a, b] => Some(PathElement::new(
                vec![(a.valence, a.arousal), (b.valence, b.arousal)],
                time_colour((b.t - t0) / span).stroke_width(px.line()),
            )),
            _ => None,
        }))
        .map_err(err)?;
    chart
        .draw_series(
            points
                .iter()
                .map(|p| Circle::new((p.valence, p.arousal), px.n(2), time_colour((p.t - t0) / span).filled())),
        )
        .map_err(err)?;
    mood_trail(&mut chart, points, px)?;
    winner_changes(&mut chart, points, span, px)?;
    colour_bar(area, t0, t1, px)?;
    Ok(())
}

/// A word's label on the disk.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Label {
    /// The word as shown (`at ease`).
    pub text: String,
    /// Its angle, degrees.
    pub angle: f64,
    /// Where the label is anchored: its left end right of the arousal
    /// axis, its right end left of it; vertically, its middle.
    pub x: f64,
    /// See `x`.
    pub y: f64,
    /// Whether it had to leave its angle (a leader line is drawn).
    pub moved: bool,
}

/// The words' labels, none overlapping another: each side of the arousal
/// axis is a column whose labels are at least `line` apart, each as near
/// its angle's height (at radius 1.1) as the others allow, within
/// `[-limit, limit]`; labels right of the axis start right of it and those
/// left of it end left of it, so the two columns cannot meet.
pub(super) fn word_labels(model: &Model, line: f64, limit: f64) -> Vec<Label> {
    let (mut right, mut left) = (Vec::new(), Vec::new());
    for i in 0..model.space().words() {
        let id = EmotionId(i as u16);
        let Some(angle) = model.space().angle(id) else { continue };
        let a = angle.to_radians();
        let (x, y) = (1.1 * a.cos(), 1.1 * a.sin());
        let (side, x) = if x >= 0.0 {
            (&mut right, x.max(0.04))
        } else {
            (&mut left, x.min(-0.04))
        };
        side.push(Label {
            text: model.space().name(id).replace('_', " "),
            angle,
            x,
            y,
            moved: false,
        });
    }
    let mut out = Vec::new();
    for mut column in [right, left] {
        // Top to bottom, each at least a line below the one above...
        column.sort_by(|a, b| b.y.total_cmp(&a.y));
        let wanted: Vec<f64> = column.iter().map(|l| l.y).collect();
        for i in 1..column.len() {
            let above = column.get(i - 1).map_or(f64::INFINITY, |l| l.y);
            if let Some(l) = column.get_mut(i) {
                l.y = l.y.min(above - line);
            }
        }
        // ...then up from the bottom edge, if the column ran past it.
        if column.last().is_some_and(|l| l.y < -limit) {
            if let Some(l) = column.last_mut() {
                l.y = -limit;
            }
            for i in (0..column.len().saturating_sub(1)).rev() {
                let below = column.get(i + 1).map_or(f64::NEG_INFINITY, |l| l.y);
                if let Some(l) = column.get_mut(i) {
                    l.y = l.y.max(below + line);
                }
            }
        }
        for (l, want) in column.iter_mut().zip(wanted) {
            l.moved = (l.y - want).abs() > line / 4.0;
        }
        out.extend(column);
    }
    out
}

/// The mood's trail (a profile with one), in a colour of its own with a
/// ring at its end, labelled `mood`.
fn mood_trail<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: &[Point],
    px: Px,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let trail: Vec<(f64, f64)> = points.iter().filter_map(|p| p.mood).collect();
    let Some(&end) = trail.last() else { return Ok(()) };
    let purple = RGBColor(122, 92, 194);
    chart
        .draw_series(LineSeries::new(trail, purple.stroke_width(px.n(3))))
        .map_err(err)?;
    chart
        .draw_series([Circle::new(end, px.n(6), purple.stroke_width(px.n(2)))])
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Text::new(
            "mood",
            (end.0 + 0.06, end.1 + 0.06),
            ("sans-serif", px.font(12)).into_font().color(&purple),
        )))
        .map_err(err)?;
    Ok(())
}

/// Mark where the winning motive changes: a ring, thinned so that rings
/// never pile up (at most one per twelfth of the session, none closer than
/// a quarter to another); the others get a small dot. Which motive won
/// when is the winners' band under the disk (names on the disk would
/// cover its words).
fn winner_changes<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: &[Point],
    span: f64,
    px: Px,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let mut last: Option<&Option<String>> = None;
    let mut labelled: Vec<(f64, f64, f64)> = Vec::new();
    for p in points {
        if last == Some(&p.winner) {
            continue;
        }
        last = Some(&p.winner);
        let (x, y) = (p.valence, p.arousal);
        let crowded = labelled
            .iter()
            .any(|&(t, lx, ly)| p.t - t < span / 12.0 || ((x - lx).powi(2) + (y - ly).powi(2)).sqrt() < 0.25);
        if crowded {
            chart
                .draw_series(std::iter::once(Circle::new((x, y), px.n(3), RED.filled())))
                .map_err(err)?;
            continue;
        }
        labelled.push((p.t, x, y));
        chart
            .draw_series(std::iter::once(Circle::new((x, y), px.n(6), RED.stroke_width(px.n(2)))))
            .map_err(err)?;
    }
    Ok(())
}

/// A horizontal bar of the time colours with the first and last times, in
/// the disk's upper right corner (outside the words and the axes).
fn colour_bar<DB: DrawingBackend>(area: &Area<DB>, t0: f64, t1: f64, px: Px) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (
        i32::try_from(w).unwrap_or(i32::MAX),
        i32::try_from(h).unwrap_or(i32::MAX),
    );
    let (bar_w, bar_h) = (px.i(160), px.i(10));
    let (x0, y0) = (w - bar_w - px.i(30), px.i(40).min(h / 4));
    for i in 0..bar_w {
        let c = time_colour(f64::from(i) / f64::from(bar_w - 1));
        area.draw(&Rectangle::new([(x0 + i, y0), (x0 + i + 1, y0 + bar_h)], c.filled()))
            .map_err(err)?;
    }
    let font = ("sans-serif", px.font(12)).into_font().color(&RGBColor(60, 60, 60));
    area.draw(&Text::new(
        format!("t = {t0:.1} s"),
        (x0, y0 + bar_h + px.i(4)),
        font.clone(),
    ))
    .map_err(err)?;
    let end = format!("{t1:.1} s");
    area.draw(&Text::new(
        end.clone(),
        (x0 + bar_w - px.i(7) * end.len() as i32, y0 + bar_h + px.i(4)),
        font.clone(),
    ))
    .map_err(err)?;
    area.draw(&Text::new("time".to_string(), (x0, y0 - px.i(16)), font))
        .map_err(err)?;
    Ok(())
}
