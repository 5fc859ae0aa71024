//! `metamer`: with a subcommand, run it headless; with none, open the explorer on the built-in
//! scene (or on the image given). Built without the `gui` feature, no subcommand prints the help.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main(std::env::args().collect())
}
