//! `appraise classify V A`: where a point of the circumplex falls.

use super::{ProfileArg, Status, load_model};
use crate::report::json as report;

/// Arguments of `classify`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    /// Valence in [-1, 1].
    #[arg(allow_hyphen_values = true)]
    valence: f64,
    /// Arousal in [-1, 1].
    #[arg(allow_hyphen_values = true)]
    arousal: f64,
    #[command(flatten)]
    profile: ProfileArg,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Run `classify`.
pub(super) fn run(args: &Args) -> Status {
    let in_range = |x: f64| (-1.0..=1.0).contains(&x);
    if !in_range(args.valence) || !in_range(args.arousal) {
        eprintln!(
            "error: valence and arousal are in [-1, 1], not ({}, {})",
            args.valence, args.arousal
        );
        return Status::Usage;
    }
    let (_, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let model = &model;
    let space = &model.space();
    let c = space.classify(args.valence, args.arousal);
    let [(a, wa), (b, wb)] = space.blend(&c);
    if args.json {
        println!("{}", report::classification(space, args.valence, args.arousal, &c));
    } else {
        println!("emotion  {}", space.name(c.emotion));
        if c.radius() == 0.0 {
            println!("angle    none (the origin)");
        } else {
            println!("angle    {:.2}°", c.angle_deg());
        }
        println!("radius   {:.3}", c.radius());
        // Inside the neutral radius the feeling has no direction to blend.
        if c.emotion == space.neutral() {
            println!("blend    none (within the neutral radius)");
        } else {
            println!("blend    {:.2} {} / {:.2} {}", wa, space.name(a), wb, space.name(b));
        }
    }
    Status::Ok
}
