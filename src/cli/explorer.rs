//! No subcommand: open the explorer (or, built without the `gui` feature, print the help).

use super::args::ExplorerArgs;
use metamer::core::error::Error;

/// No subcommand: the explorer (or, built without it, the help).
#[cfg(feature = "gui")]
pub(super) fn explorer(args: &ExplorerArgs) -> Result<(), Error> {
    use super::args::View;
    use metamer::app::state::session::Tab;
    let tab = args.view.map(|v| match v {
        View::Explore => Tab::Explore,
        View::Slices => Tab::Slices,
        View::Compare => Tab::Compare,
        View::Mismatch => Tab::Mismatch,
        View::Body => Tab::Body,
        View::ErrorMap => Tab::ErrorMap,
        View::Xy => Tab::Chromaticity,
        View::Ab => Tab::AB,
    });
    if args.screenshot.is_some() {
        // A screenshot run has no one to read the explorer's error notice: a bad session or
        // image must fail the command, not save a picture of the built-in chart.
        use metamer::core::image::spectral_cube::{is_spectral_path, SpectralCube};
        use metamer::core::image::LinearImage;
        let check = |path: &std::path::Path| -> Result<(), Error> {
            if is_spectral_path(path) {
                SpectralCube::open(path).map(|_| ())
            } else {
                LinearImage::load(path).map(|_| ()).map_err(Error::from)
            }
        };
        if let Some(path) = &args.session {
            let file = metamer::app::state::session_file::load(path).map_err(Error::BadArgument)?;
            if let Some(image) = &file.image {
                check(image)?;
            }
        }
        if let Some(image) = &args.image {
            check(image)?;
        }
    }
    let start = metamer::app::StartOptions {
        image: args.image.clone(),
        pick: args.pick,
        region: args.region,
        tab,
        screenshot: args.screenshot.clone(),
        frame_stats: args.frame_stats,
        session: args.session.clone(),
        body_centre: args.body_centre,
    };
    metamer::app::run(start)
        .map_err(|e| Error::BadArgument(format!("the explorer could not start: {e}")))
}

#[cfg(not(feature = "gui"))]
pub(super) fn explorer(args: &ExplorerArgs) -> Result<(), Error> {
    if args.image.is_some() || args.screenshot.is_some() || args.session.is_some() {
        return Err(Error::BadArgument(
            "this build has no explorer (built without the `gui` feature)".into(),
        ));
    }
    print_help();
    Ok(())
}

/// Prints the top-level help.
#[cfg(not(feature = "gui"))]
pub(super) fn print_help() {
    use clap::CommandFactory;
    let _ = super::args::Cli::command().print_help();
}
