//! `appraise plot TRACE --out FILE.svg|FILE.png`.

use std::path::PathBuf;

use super::inputs::Inputs;
use super::{ProfileArg, Status, load_model};
use crate::plot::{self, Figure, Format};

/// Arguments of `plot`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// A trace written by `appraise run --trace FILE` (the JSON format);
    /// `-`: standard input.
    #[arg(value_name = "TRACE")]
    trace: PathBuf,
    /// The picture to write: `.svg` or `.png`.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// The profile the trace was made with (for names and thresholds); a
    /// trace whose motives or emotion words differ from it is refused.
    #[command(flatten)]
    profile: ProfileArg,
    /// The title above the picture (default: the trace's file name;
    /// `--title ""` for none).
    #[arg(long, value_name = "TEXT")]
    title: Option<String>,
    /// The agent to draw, in a trace of many (`run --agents`).
    #[arg(long, value_name = "ID")]
    agent: Option<String>,
    /// Width and height in pixels, e.g. `1200x2000` (default 900x1500).
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    size: Option<(u32, u32)>,
}

/// `WxH`, each side within [`plot::SIZES`].
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or("write the size as WIDTHxHEIGHT, e.g. 1200x2000")?;
    let side = |x: &str| {
        x.trim()
            .parse::<u32>()
            .ok()
            .filter(|n| plot::SIZES.contains(n))
            .ok_or(format!(
                "`{x}` is not a side of {} to {} pixels",
                plot::SIZES.start(),
                plot::SIZES.end()
            ))
    };
    Ok((side(w)?, side(h)?))
}

/// Run `plot`.
pub(super) fn run(args: &Args) -> Status {
    let Some(format) = Format::of(&args.out) else {
        eprintln!("error: `{}`: the output must end in .svg or .png", args.out.display());
        return Status::Usage;
    };
    let stdin = args.trace.as_os_str() == "-";
    let read = if stdin {
        std::io::read_to_string(std::io::stdin())
    } else {
        std::fs::read_to_string(&args.trace)
    };
    let text = match read {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read `{}`: {e}", args.trace.display());
            return Status::Usage;
        }
    };
    let trace = match plot::read_trace(&text, args.agent.as_deref()) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: `{}`: {e}", args.trace.display());
            return Status::Failure;
        }
    };
    let (loaded, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let mut inputs = Inputs::new();
    inputs.add(&args.trace, "the trace it plots");
    inputs.add_profile(&loaded.origin);
    if let Err(s) = inputs.refuse("--out", &args.out) {
        return s;
    }
    if let Some(difference) = plot::mismatch(&trace, &model) {
        eprintln!(
            "error: `{}` was not made with this profile: {difference}",
            args.trace.display()
        );
        eprintln!("  = help: plot with the profile that ran it: `--profile DIR`");
        return Status::Failure;
    }
    let title = match &args.title {
        Some(t) if t.is_empty() => None,
        Some(t) => Some(t.clone()),
        None if stdin => None,
        None => args.trace.file_stem().map(|s| s.to_string_lossy().into_owned()),
    };
    let (width, height) = args.size.unwrap_or((Figure::default().width, Figure::default().height));
    let figure = Figure { title, width, height };
    let bytes = match plot::render(&trace.points, &model, format, &figure) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {e}");
            return Status::Failure;
        }
    };
    if let Err(e) = std::fs::write(&args.out, bytes) {
        eprintln!("error: cannot write `{}`: {e}", args.out.display());
        return Status::Usage;
    }
    eprintln!("wrote {} ({} ticks)", args.out.display(), trace.points.len());
    Status::Ok
}
