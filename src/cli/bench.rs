//! `appraise bench`: engine throughput on this machine.

use super::{ProfileArg, Status, load_model, print_human};
use crate::bench;
use crate::diag::render;
use crate::report::json as report;

/// Arguments of `bench`.
#[derive(Debug, clap::Args)]
pub(super) struct Args {
    #[command(flatten)]
    profile: ProfileArg,
    /// Independent agents (each with its own state, one shared profile).
    #[arg(long, default_value_t = 10_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    agents: u64,
    /// Ticks per agent.
    #[arg(long, default_value_t = 1_000, allow_negative_numbers = true, value_parser = super::at_least_one)]
    ticks: u64,
    /// Worker threads (agents are split between them).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=1024))]
    threads: u64,
    /// Base seed of the agents' behaviour choices.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = super::seed)]
    seed: u64,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Run `bench`.
pub(super) fn run(args: &Args) -> Status {
    let (loaded, model) = match load_model(args.profile.profile.as_deref()) {
        Ok(l) => l,
        Err(s) => return s,
    };
    let model = &model;
    if loaded.counts().1 > 0 {
        print_human(&loaded);
    }
    let frames = match bench::workload(model) {
        Ok(f) => f,
        Err((diags, sources)) => {
            eprintln!("error: the bench workload needs the default profile's channels:");
            for d in &diags {
                eprintln!("{}", render::human(d, &sources));
            }
            return Status::Failure;
        }
    };
    let (agents, threads) = (args.agents as usize, args.threads as usize);
    let r = bench::run(model, &frames, agents, args.ticks, threads, args.seed);
    if args.json {
        println!(
            "{}",
            report::bench(&report::BenchFigures {
                agents: r.agents,
                ticks: r.ticks,
                threads: r.threads,
                agent_ticks: r.agent_ticks(),
                seconds: r.seconds,
                agent_ticks_per_s: r.agent_ticks_per_s(),
                ns_per_agent_tick: r.ns_per_agent_tick(),
                bytes_per_agent: r.bytes_per_agent,
                actions: r.actions,
            })
        );
    } else {
        println!(
            "{} agents x {} ticks = {:.3e} agent-ticks in {:.3} s on {} thread{}",
            r.agents,
            r.ticks,
            r.agent_ticks(),
            r.seconds,
            r.threads,
            if r.threads == 1 { "" } else { "s" }
        );
        println!(
            "{:.2} M agent-ticks/s, {:.1} ns per agent-tick, {} bytes per agent, {} actions",
            r.agent_ticks_per_s() / 1e6,
            r.ns_per_agent_tick(),
            r.bytes_per_agent,
            r.actions
        );
    }
    Status::Ok
}
