//! `metamer`: with a subcommand, run it headless; with no arguments, print the help (the explorer
//! will open here once it exists).

mod cli;

fn main() -> std::process::ExitCode {
    cli::main(std::env::args().collect())
}
