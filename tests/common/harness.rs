//! The runner of the tests that need a tool from outside the repository
//! (a browser and its driver, node modules, Neovim, Python's jsonschema).
//! libtest can only pass such a test when its tool is missing, and its
//! "skipped" went unseen behind an `ok`; here a test whose tool is missing is reported
//! `ignored`, with the reason, in the lines and the summary `cargo test`
//! prints. Under `CI` a missing tool fails the test instead: CI installs
//! every tool. The command line is libtest's, as far as these tests need
//! it: name filters, `--exact`, `--skip NAME`, `--list`, `--ignored`;
//! other flags (`--nocapture`, `--test-threads N`, …) are accepted and
//! change nothing (the tests run one after another, uncaptured).

use std::process::ExitCode;
use std::time::Instant;

/// One test: its name, what it needs (`Err`: why that is missing here),
/// and its body, which panics on failure.
pub(crate) struct Trial {
    pub name: &'static str,
    pub needs: fn() -> Result<(), String>,
    pub run: fn(),
}

/// What the command line asks.
#[derive(Default)]
struct Asked {
    filters: Vec<String>,
    skip: Vec<String>,
    exact: bool,
    list: bool,
    ignored_only: bool,
}

impl Asked {
    fn parse(args: impl Iterator<Item = String>) -> Asked {
        let mut asked = Asked::default();
        let mut args = args.skip(1);
        while let Some(a) = args.next() {
            match a.as_str() {
                "--exact" => asked.exact = true,
                "--list" => asked.list = true,
                "--ignored" => asked.ignored_only = true,
                "--skip" => asked.skip.extend(args.next()),
                // libtest's flags that take a value.
                "--test-threads" | "--color" | "--format" | "--logfile" | "-Z" | "--report-time" => {
                    let _ = args.next();
                }
                flag if flag.starts_with('-') => {}
                filter => asked.filters.push(filter.to_string()),
            }
        }
        asked
    }

    fn wants(&self, name: &str) -> bool {
        let hit = |f: &String| {
            if self.exact {
                name == f
            } else {
                name.contains(f.as_str())
            }
        };
        (self.filters.is_empty() || self.filters.iter().any(hit)) && !self.skip.iter().any(hit)
    }
}

/// Run the trials the command line names, libtest's way; the status is
/// a failure when one failed.
pub(crate) fn main(trials: &[Trial]) -> ExitCode {
    let asked = Asked::parse(std::env::args());
    let chosen: Vec<&Trial> = trials.iter().filter(|t| asked.wants(t.name)).collect();
    if asked.list {
        for t in &chosen {
            println!("{}: test", t.name);
        }
        return ExitCode::SUCCESS;
    }
    let ci = std::env::var_os("CI").is_some();
    let started = Instant::now();
    let (mut passed, mut failed, mut ignored) = (0, Vec::new(), 0);
    println!(
        "\nrunning {} test{}",
        chosen.len(),
        if chosen.len() == 1 { "" } else { "s" }
    );
    for t in &chosen {
        match (t.needs)() {
            Err(why) if ci => {
                println!("test {} ... FAILED", t.name);
                failed.push(format!("{}: {why} (CI is set, so the test must run)", t.name));
                continue;
            }
            Err(why) => {
                println!("test {} ... ignored, {why}", t.name);
                ignored += 1;
                continue;
            }
            Ok(()) if asked.ignored_only => continue,
            Ok(()) => {}
        }
        match std::panic::catch_unwind(t.run) {
            Ok(()) => {
                println!("test {} ... ok", t.name);
                passed += 1;
            }
            Err(_) => {
                println!("test {} ... FAILED", t.name);
                failed.push(format!("{}: panicked (its message is above)", t.name));
            }
        }
    }
    if !failed.is_empty() {
        println!("\nfailures:");
        for f in &failed {
            println!("    {f}");
        }
    }
    println!(
        "\ntest result: {}. {passed} passed; {} failed; {ignored} ignored; 0 measured; {} filtered out; finished in {:.2}s\n",
        if failed.is_empty() { "ok" } else { "FAILED" },
        failed.len(),
        trials.len() - chosen.len(),
        started.elapsed().as_secs_f64()
    );
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
