//! The `appraise` command line; everything lives in the library, behind
//! [`appraise::main`].

fn main() -> std::process::ExitCode {
    appraise::main()
}
