//! `appraise completions SHELL` and `appraise man`: shell completions and
//! the man page, generated from the same clap definition as `--help`, so
//! they cannot fall behind the commands.

use std::io::Write;

use clap::CommandFactory;

use super::{Cli, Status};

/// Arguments of `completions`.
#[derive(Debug, clap::Args)]
pub(super) struct CompletionArgs {
    /// The shell: bash, zsh, fish, elvish or powershell.
    #[arg(value_enum, value_name = "SHELL")]
    shell: clap_complete::Shell,
}

/// Print the completion script of a shell.
pub(super) fn completions(args: &CompletionArgs) -> Status {
    let mut command = Cli::command();
    let mut out = Vec::new();
    clap_complete::generate(args.shell, &mut command, "appraise", &mut out);
    print(&out)
}

/// Print the man page (roff): `appraise man > appraise.1`.
pub(super) fn man() -> Status {
    let mut out = Vec::new();
    let command = Cli::command();
    if let Err(e) = clap_mangen::Man::new(command.clone()).render(&mut out) {
        eprintln!("error: {e}");
        return Status::Usage;
    }
    let _ = write!(
        out,
        ".SH \"EXIT STATUS\"\n\
         For every command: \\fB0\\fR success, \\fB1\\fR the input is wrong (a profile with \
         errors, a failed scenario, a bad frame under \\-\\-strict, a trace that does not fit the \
         profile), \\fB2\\fR a usage or I/O error (a bad option, a file or profile folder that cannot \
         be read), \\fB130\\fR a second SIGINT or SIGTERM, which ends a command at once when the \
         first could not end it cleanly (a stdout nobody reads). Each command's section says what its statuses mean.\n"
    );
    // One section per command, as `git help` pages have, with its options.
    for sub in command.get_subcommands().filter(|s| s.get_name() != "help") {
        let _ = writeln!(out, ".SH \"APPRAISE {}\"", sub.get_name().to_uppercase());
        let sub = sub.clone().bin_name(format!("appraise {}", sub.get_name()));
        let man = clap_mangen::Man::new(sub);
        let mut part = Vec::new();
        // The extra section is the command's `after_help`: its exit statuses.
        if man.render_synopsis_section(&mut part).is_ok()
            && man.render_description_section(&mut part).is_ok()
            && man.render_options_section(&mut part).is_ok()
            && man.render_extra_section(&mut part).is_ok()
        {
            // The sub-pages' own section headings become subsections.
            let text = String::from_utf8_lossy(&part).replace(".SH ", ".SS ");
            out.extend_from_slice(text.as_bytes());
        }
    }
    print(&out)
}

fn print(bytes: &[u8]) -> Status {
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(bytes).and_then(|()| stdout.flush()) {
        Ok(()) => Status::Ok,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Status::Ok,
        Err(e) => {
            eprintln!("error: writing output: {e}");
            Status::Usage
        }
    }
}
