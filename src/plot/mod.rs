//! `appraise plot`: the emotional trajectory of a run, from its trace.
//!
//! The top of the picture is the circumplex disk (the 28 sectors labelled,
//! the neutral circle) with the (valence, arousal) trajectory coloured by
//! time (with a colour bar) and the switches of the winning motive marked;
//! below it, arousal, valence and the winning motive's satisfaction with its
//! thresholds over time. The font is bundled (`assets/fonts/DejaVuSans.ttf`),
//! so no system font or fontconfig is needed, for SVG or PNG. The picture is
//! rendered into memory; `cli` writes it.

mod disk;
mod series;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::model::Model;
use crate::output::trace;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// One tick of a trace, as much as the plot needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Time.
    pub t: f64,
    /// Valence.
    pub valence: f64,
    /// Arousal.
    pub arousal: f64,
    /// The winning motive.
    pub winner: Option<String>,
    /// Its satisfaction.
    pub satisfaction: Option<f64>,
    /// The mood's (valence, arousal), in a profile with one.
    pub mood: Option<(f64, f64)>,
}

/// A trace read back: its points, and the names it uses.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Every tick.
    pub points: Vec<Point>,
    /// The motives of the trace, in the order of its lines.
    pub motives: Vec<String>,
    /// Every emotion word the trace visits or blends.
    pub emotions: std::collections::BTreeSet<String>,
}

/// Why a trace cannot be plotted.
#[derive(Debug, Clone, PartialEq)]
pub enum TraceError {
    /// It is a `--trace-format text` trace.
    TextFormat,
    /// A line is not a trace line.
    Line(usize, String),
    /// No ticks at all.
    Empty,
    /// Several agents' ticks, none named: what to pass.
    Agents(String),
}

impl std::fmt::Display for TraceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TraceError::TextFormat => write!(
                f,
                "this is a `--trace-format text` trace, for reading; plot needs the JSON trace (`appraise run --trace FILE`)"
            ),
            TraceError::Line(n, e) => write!(f, "line {n} is not a trace line: {e}"),
            TraceError::Empty => write!(f, "the trace has no ticks"),
            TraceError::Agents(why) => f.write_str(why),
        }
    }
}

/// Read a trace (JSON Lines from `appraise run --trace`).
pub fn read_trace(text: &str, agent: Option<&str>) -> Result<Trace, TraceError> {
    let mut out = Trace::default();
    let mut agents = trace::AgentFilter::new(agent);
    for (i, text) in text.lines().enumerate() {
        if text.trim().is_empty() {
            continue;
        }
        let line = match trace::read_line(text) {
            Ok(l) => l,
            Err(_) if trace::is_text_line(text) => return Err(TraceError::TextFormat),
            Err(e) => return Err(TraceError::Line(i + 1, e.to_string())),
        };
        if !agents.keep(line.agent.as_deref()).map_err(TraceError::Agents)? {
            continue;
        }
        if out.motives.is_empty() {
            out.motives = line.motives.0.iter().map(|(n, _)| n.clone()).collect();
        }
        out.emotions.insert(line.emotion.to_string());
        out.emotions.extend(line.blend.0.iter().map(|(n, _)| n.clone()));
        let winner = line.winner.map(|w| w.into_owned());
        let satisfaction = winner
            .as_ref()
            .and_then(|w| line.motives.0.iter().find(|(n, _)| n == w))
            .and_then(|(_, m)| m.satisfaction);
        out.points.push(Point {
            t: line.t,
            valence: line.valence,
            arousal: line.arousal,
            winner,
            satisfaction,
            mood: line.mood.as_ref().map(|m| (m.valence, m.arousal)),
        });
    }
    if out.points.is_empty() {
        return Err(TraceError::Empty);
    }
    Ok(out)
}

/// How the trace differs from the profile it is drawn with: motives or
/// emotion words of one that the other lacks. `None` when they fit.
pub fn mismatch(trace: &Trace, model: &Model) -> Option<String> {
    let motives: Vec<&str> = model.motives().iter().map(|m| m.name.as_str()).collect();
    let mut problems = Vec::new();
    let missing: Vec<&str> = trace
        .motives
        .iter()
        .map(String::as_str)
        .filter(|m| !motives.contains(m))
        .collect();
    if !missing.is_empty() {
        problems.push(format!("its motives {} are not in the profile", quoted(&missing)));
    }
    let extra: Vec<&str> = motives
        .iter()
        .copied()
        .filter(|m| !trace.motives.iter().any(|t| t == m))
        .collect();
    if !extra.is_empty() {
        problems.push(format!("the profile's motives {} are not in the trace", quoted(&extra)));
    }
    let words: Vec<&str> = trace
        .emotions
        .iter()
        .map(String::as_str)
        .filter(|w| model.space().id(w).is_none())
        .collect();
    if !words.is_empty() {
        problems.push(format!("its emotion words {} are not in the profile", quoted(&words)));
    }
    (!problems.is_empty()).then(|| problems.join("; "))
}

fn quoted(names: &[&str]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// The picture's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics.
    Svg,
    /// A PNG image.
    Png,
}

impl Format {
    /// The format of a file name's extension (`.svg`, `.PNG`, ...).
    pub fn of(path: &std::path::Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "svg" => Some(Format::Svg),
            "png" => Some(Format::Png),
            _ => None,
        }
    }
}

/// What the figure looks like.
#[derive(Debug, Clone)]
pub struct Figure {
    /// The title (none: no title line).
    pub title: Option<String>,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Default for Figure {
    fn default() -> Self {
        Figure {
            title: None,
            width: 900,
            height: 1500,
        }
    }
}

/// Smallest and largest figure sides accepted, in pixels.
pub const SIZES: std::ops::RangeInclusive<u32> = 300..=8000;

/// Sizes in pixels at the scale a figure is drawn at: a PNG is drawn at
/// twice its size and averaged down, which anti-aliases its lines (the
/// bitmap backend draws them hard-edged; its text is smooth already).
#[derive(Debug, Clone, Copy)]
pub struct Px {
    /// Device pixels per figure pixel.
    scale: u32,
    /// The trajectory's and the curves' width, in figure pixels.
    line: u32,
}

impl Px {
    /// `n` figure pixels.
    fn n(self, n: u32) -> u32 {
        n * self.scale
    }

    /// `n` figure pixels, signed.
    fn i(self, n: i32) -> i32 {
        n * self.scale as i32
    }

    /// A font of `size` figure pixels.
    fn font(self, size: u32) -> f64 {
        f64::from(size * self.scale)
    }

    /// The lines' width.
    fn line(self) -> u32 {
        self.line * self.scale
    }
}

/// How much larger a PNG is drawn than it is written.
const SUPERSAMPLE: u32 = 2;

/// Draw the plot into memory: the bytes of the SVG or PNG file.
pub fn render(points: &[Point], model: &Model, format: Format, figure: &Figure) -> Result<Vec<u8>, String> {
    register_font("sans-serif", FontStyle::Normal, FONT).map_err(|_| "the bundled font does not load".to_string())?;
    let size = (figure.width, figure.height);
    match format {
        Format::Svg => {
            let mut svg = String::new();
            let px = Px { scale: 1, line: 2 };
            draw(
                SVGBackend::with_string(&mut svg, size).into_drawing_area(),
                points,
                model,
                figure,
                px,
            )?;
            Ok(svg.into_bytes())
        }
        Format::Png => {
            let k = SUPERSAMPLE;
            let (w, h) = (figure.width * k, figure.height * k);
            let mut big = vec![0u8; w as usize * h as usize * 3];
            // The bitmap backend draws wide lines as quads that spike across
            // the picture on steep segments: lines stay one figure pixel
            // wide (two at the drawing scale, one smooth one written).
            let px = Px { scale: k, line: 1 };
            draw(
                BitMapBackend::with_buffer(&mut big, (w, h)).into_drawing_area(),
                points,
                model,
                figure,
                px,
            )?;
            let rgb = downsample(&big, w as usize, h as usize, k as usize);
            let mut png = Vec::new();
            image::codecs::png::PngEncoder::new(&mut png)
                .write_image(&rgb, figure.width, figure.height, image::ColorType::Rgb8)
                .map_err(err)?;
            Ok(png)
        }
    }
}

/// An RGB picture `k` times smaller, each pixel the mean of its k×k block.
fn downsample(big: &[u8], w: usize, h: usize, k: usize) -> Vec<u8> {
    let (sw, sh) = (w / k, h / k);
    let mut out = vec![0u8; sw * sh * 3];
    for (i, px) in out.chunks_exact_mut(3).enumerate() {
        let (x, y) = (i % sw, i / sw);
        let mut sum = [0u32; 3];
        for dy in 0..k {
            let row = (y * k + dy) * w;
            for dx in 0..k {
                let at = (row + x * k + dx) * 3;
                if let Some(rgb) = big.get(at..at + 3) {
                    for (s, v) in sum.iter_mut().zip(rgb) {
                        *s += u32::from(*v);
                    }
                }
            }
        }
        let n = (k * k) as u32;
        for (o, s) in px.iter_mut().zip(sum) {
            *o = ((s + n / 2) / n) as u8;
        }
    }
    out
}

use image::ImageEncoder as _;

type Area<DB> = DrawingArea<DB, Shift>;

fn err<E: std::fmt::Display>(e: E) -> String {
    format!("drawing failed: {e}")
}

/// Tick labels without a negative zero.
fn tick_label(x: &f64) -> String {
    let s = format!("{x:.1}");
    if s == "-0.0" { "0.0".to_string() } else { s }
}

fn draw<DB: DrawingBackend>(
    root: Area<DB>,
    points: &[Point],
    model: &Model,
    figure: &Figure,
    px: Px,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = match &figure.title {
        Some(t) => root.titled(t, ("sans-serif", px.font(22))).map_err(err)?,
        None => root,
    };
    let (_, h) = root.dim_in_pixel();
    let (top, bottom) = root.split_vertically(h * 59 / 100);
    disk::circumplex(&top, points, model, px)?;
    series::panels(&bottom, points, model, px)?;
    root.present().map_err(err)
}
