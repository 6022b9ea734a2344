//! `appraise schema`: the JSON Schema of the profile's percept frames.

use super::{ProfileArg, Status, load_model};
use crate::output::schema;

/// Arguments of `schema`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    #[command(flatten)]
    profile: ProfileArg,
}

/// Print the schema on stdout.
pub(super) fn run(args: &Args) -> Status {
    let (loaded, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    print!("{}", schema::frame(&model, &loaded.origin.to_string()));
    Status::Ok
}
