//! The time series under the disk: which motive wins when (a band per
//! motive, named: the legend of the winners), arousal, valence, and the
//! winner's satisfaction with its `max` and `min` thresholds.

use plotters::prelude::*;

use super::{Area, Point, Px, err, tick_label};
use crate::model::Model;

/// The three panels, one above the other.
pub(super) fn panels<DB: DrawingBackend>(area: &Area<DB>, points: &[Point], model: &Model, px: Px) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let t0 = points.first().map_or(0.0, |p| p.t);
    let t1 = points.last().map_or(1.0, |p| p.t).max(t0 + 1e-6);
    let (_, h) = area.dim_in_pixel();
    let (band, rest) = area.split_vertically(h * 22 / 100);
    winners(&band, points, model, t0..t1, px)?;
    let panels = rest.split_evenly((3, 1));
    if let [a, v, s] = panels.as_slice() {
        let plain = |f: fn(&Point) -> f64| points.iter().map(move |p| (p.t, Some(f(p))));
        series_panel(a, "arousal", t0..t1, plain(|p| p.arousal), &[], px)?;
        series_panel(v, "valence", t0..t1, plain(|p| p.valence), &[], px)?;
        let thresholds = threshold_lines(points, model);
        series_panel(
            s,
            "winner's satisfaction (red: its max, blue: its min)",
            t0..t1,
            points.iter().map(|p| (p.t, p.satisfaction)),
            &thresholds,
            px,
        )?;
    }
    Ok(())
}

/// Room for the y labels, the same in every panel so that their time axes
/// line up: the longest motive name of the winners' band.
const LABELS: u32 = 140;

/// The motives in priority order, each a colour of its own.
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Which motive wins when: a row per motive that ever wins (in priority
/// order, named on the axis) with a bar for each stretch it won, and a
/// row `none` for the ticks nothing won.
fn winners<DB: DrawingBackend>(
    area: &Area<DB>,
    points: &[Point],
    model: &Model,
    range: std::ops::Range<f64>,
    px: Px,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let mut rows: Vec<&str> = model
        .motives()
        .iter()
        .map(|m| m.name.as_str())
        .filter(|name| points.iter().any(|p| p.winner.as_deref() == Some(*name)))
        .collect();
    if points.iter().any(|p| p.winner.is_none()) {
        rows.push("none");
    }
    let n = rows.len().max(1);
    let names = rows.clone();
    let mut chart = ChartBuilder::on(area)
        .margin(px.n(15))
        .x_label_area_size(px.n(25))
        .y_label_area_size(px.n(LABELS))
        .caption("which motive wins when", ("sans-serif", px.font(15)))
        .build_cartesian_2d(range.clone(), 0f64..n as f64)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(n * 2 + 1)
        .y_label_formatter(&move |y: &f64| {
            // A name at the middle of its row (rows top to bottom).
            let i = (n as f64 - y - 0.5).round();
            if ((n as f64 - y - 0.5) - i).abs() > 0.01 || i < 0.0 {
                return String::new();
            }
            names.get(i as usize).map_or(String::new(), |s| s.to_string())
        })
        .label_style(("sans-serif", px.font(12)))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(err)?;
    // Each stretch of one winner, from its first tick to the next tick's time.
    let mut bars = Vec::new();
    let mut i = 0;
    while let Some(p) = points.get(i) {
        let mut j = i + 1;
        while points.get(j).is_some_and(|q| q.winner == p.winner) {
            j += 1;
        }
        let end = points.get(j).map_or(range.end, |q| q.t);
        let name = p.winner.as_deref().unwrap_or("none");
        if let Some(row) = rows.iter().position(|r| *r == name) {
            let colour = match p.winner {
                Some(_) => COLOURS.get(row % COLOURS.len()).copied().unwrap_or(BLACK),
                None => RGBColor(190, 190, 190),
            };
            let top = n as f64 - row as f64 - 0.15;
            bars.push(Rectangle::new([(p.t, top), (end, top - 0.7)], colour.filled()));
        }
        i = j;
    }
    chart.draw_series(bars).map_err(err)?;
    Ok(())
}

/// The winning motive's max and min per tick, as runs of horizontal lines.
fn threshold_lines(points: &[Point], model: &Model) -> Vec<(Vec<(f64, f64)>, RGBColor)> {
    let mut out = Vec::new();
    for (pick, colour) in [(true, RGBColor(200, 60, 60)), (false, RGBColor(60, 60, 200))] {
        let mut run: Vec<(f64, f64)> = Vec::new();
        for p in points {
            let value = p
                .winner
                .as_deref()
                .and_then(|w| model.motive_by_name(w))
                .and_then(|m| model.motives().get(m.index()))
                .map(|m| if pick { m.max } else { m.min })
                .filter(|x| x.is_finite());
            match value {
                Some(x) => run.push((p.t, x)),
                None if !run.is_empty() => out.push((std::mem::take(&mut run), colour)),
                None => {}
            }
        }
        if !run.is_empty() {
            out.push((run, colour));
        }
    }
    out
}

fn series_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    name: &str,
    range: std::ops::Range<f64>,
    values: impl Iterator<Item = (f64, Option<f64>)>,
    extra: &[(Vec<(f64, f64)>, RGBColor)],
    px: Px,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .margin(px.n(15))
        .x_label_area_size(px.n(30))
        .y_label_area_size(px.n(LABELS))
        .caption(name, ("sans-serif", px.font(15)))
        .build_cartesian_2d(range, -1.05f64..1.05f64)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_labels(5)
        .label_style(("sans-serif", px.font(12)))
        .y_label_formatter(&tick_label)
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(err)?;
    for (line, colour) in extra {
        chart
            .draw_series(LineSeries::new(line.iter().copied(), colour.stroke_width(px.n(1))))
            .map_err(err)?;
    }
    // Gaps (no value) split the curve.
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (t, v) in values {
        match (v, runs.last_mut()) {
            (Some(v), Some(run)) => run.push((t, v)),
            (None, Some(run)) if !run.is_empty() => runs.push(Vec::new()),
            _ => {}
        }
    }
    for run in runs.into_iter().filter(|r| !r.is_empty()) {
        chart
            .draw_series(LineSeries::new(run, RGBColor(30, 30, 30).stroke_width(px.line())))
            .map_err(err)?;
    }
    Ok(())
}
