//! The headless commands. Each one parses its flags into core [`Settings`], calls the core, and
//! prints; there is no logic here that the explorer does not share.
//!
//! Errors are handled once, in [`main`]: one line on stderr and a non-zero exit (2 for a bad
//! command line, 1 for bad input), never a panic and never a half-written output.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`args`] | the grammar: subcommands and flags as clap types, with parsers for pixels, rectangles, grids, views |
//! | [`reconstruct`] | `reconstruct`: one colour or a file of them, by the solver or a reference method |
//! | [`envelope`] | `envelope`: the bounds of the metamer set |
//! | [`images`] | `slices` and `cube`: whole images with progress and Ctrl-C |
//! | [`evaluate`] | `evaluate`: a spectral image as truth, scored per pixel and per method |
//! | [`report`] | `report`, `scene` and `curves` |
//! | [`output`] | standard output, CSV of spectra, files written whole |
//! | [`explorer`] | no subcommand: the explorer |

mod args;
mod envelope;
mod evaluate;
mod explorer;
mod images;
mod mismatch_body;
mod output;
mod reconstruct;
mod report;

use args::{Cli, Command};
use clap::Parser;
use envelope::run_envelope;
use images::{run_cube, run_slices};
use metamer::core::error::Error;
use reconstruct::run_reconstruct;
use report::{command_line, curves, write_report, write_scene};
use std::process::ExitCode;

/// Runs the command line; prints one line on stderr and returns a failure code on any error.
pub fn main(args: Vec<String>) -> ExitCode {
    let cli = match Cli::try_parse_from(&args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // clap's own text spans several lines; its first paragraph says what is wrong.
            let text = e.render().to_string();
            let first: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.is_empty() && !l.starts_with("Usage:"))
                .collect();
            eprintln!("metamer: {}", first.join(" ").trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    output::set_quiet(cli.quiet);
    if cli.command.is_some() && !cli.explorer.given().is_empty() {
        eprintln!(
            "metamer: {} open the explorer and go without a subcommand",
            cli.explorer.given().join(", ")
        );
        return ExitCode::from(2);
    }
    let result = match cli.command {
        None => match &cli.explorer.image {
            // A word that is neither a subcommand nor a file is most likely a mistyped subcommand.
            Some(path) if !path.exists() => Err(Error::BadArgument(format!(
                "`{}` is neither a subcommand ({}) nor an image file",
                path.display(),
                args::subcommand_names().join(", ")
            ))),
            _ => explorer::explorer(&cli.explorer),
        },
        Some(Command::Curves) => curves(),
        Some(Command::Scene { out }) => write_scene(&out),
        Some(Command::Report {
            out,
            image,
            methods,
            suite,
        }) => write_report(
            &out,
            image.as_deref(),
            methods.as_deref(),
            suite,
            &command_line(&args),
        ),
        Some(Command::Reconstruct(args)) => run_reconstruct(&args),
        Some(Command::Evaluate(args)) => evaluate::run_evaluate(&args),
        Some(Command::Slices(args)) => run_slices(&args),
        Some(Command::Cube(args)) => run_cube(&args),
        Some(Command::Envelope(args)) => run_envelope(&args),
        Some(Command::MismatchBody(args)) => mismatch_body::run_mismatch_body(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("metamer: {e}");
            ExitCode::FAILURE
        }
    }
}
