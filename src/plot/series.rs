//! The time series under the disk: arousal, valence, and the winner's
//! satisfaction with its `max` and `min` thresholds (with a legend).

use plotters::prelude::*;

use super::{Area, Point, err, tick_label};
use crate::model::Model;

/// The three panels, one above the other.
pub fn panels<DB: DrawingBackend>(area: &Area<DB>, points: &[Point], model: &Model, line: u32) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let panels = area.split_evenly((3, 1));
    let t0 = points.first().map_or(0.0, |p| p.t);
    let t1 = points.last().map_or(1.0, |p| p.t).max(t0 + 1e-6);
    if let [a, v, s] = panels.as_slice() {
        let plain = |f: fn(&Point) -> f64| points.iter().map(move |p| (p.t, Some(f(p))));
        series_panel(a, "arousal", t0..t1, plain(|p| p.arousal), &[], line)?;
        series_panel(v, "valence", t0..t1, plain(|p| p.valence), &[], line)?;
        let thresholds = threshold_lines(points, model);
        series_panel(
            s,
            "winner's satisfaction (red: its max, blue: its min)",
            t0..t1,
            points.iter().map(|p| (p.t, p.satisfaction)),
            &thresholds,
            line,
        )?;
    }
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
                .and_then(|m| model.motives.get(m.index()))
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
    line: u32,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .caption(name, ("sans-serif", 15))
        .build_cartesian_2d(range, -1.05f64..1.05f64)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .label_style(("sans-serif", 12))
        .y_label_formatter(&tick_label)
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(err)?;
    for (line, colour) in extra {
        chart
            .draw_series(LineSeries::new(line.iter().copied(), colour.stroke_width(1)))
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
            .draw_series(LineSeries::new(run, RGBColor(30, 30, 30).stroke_width(line)))
            .map_err(err)?;
    }
    Ok(())
}
