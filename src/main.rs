//! The `appraise` command line; everything lives in [`appraise::cli`].

fn main() -> std::process::ExitCode {
    appraise::main()
}
