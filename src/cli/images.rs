//! `metamer slices` and `metamer cube`: whole images, with a progress bar and Ctrl-C to cancel.

use super::args::{CubeArgs, SlicesArgs};
use super::output::quiet;
use super::reconstruct::{settings_from, FOR_IMAGES};
use metamer::core::error::Error;
use metamer::core::image::LinearImage;
use metamer::core::image::StatusCounts;
use metamer::core::solve::Control;

/// `metamer slices`.
pub(super) fn run_slices(args: &SlicesArgs) -> Result<(), Error> {
    use metamer::core::export::slice_png::{
        check_wavelengths, wavelength_notes, write_slice_pngs, Depth,
    };
    let setup = settings_from(&args.solve, FOR_IMAGES)?.prepare()?;
    let depth = Depth::parse(args.bits)?;
    check_wavelengths(&setup, &args.wavelengths)?;
    if !quiet() {
        for note in wavelength_notes(&setup.settings.grid, &args.wavelengths) {
            eprintln!("metamer: {note}");
        }
    }
    let started = std::time::Instant::now();
    let image = LinearImage::load(&args.image)?;
    if let Some(note) = image.input_note() {
        eprintln!("metamer: {note}");
    }
    let done = with_progress(quiet(), "slices", |control| {
        write_slice_pngs(
            &setup,
            &image,
            &args.wavelengths,
            &args.out,
            depth,
            args.white,
            control,
        )
    })?;
    if !quiet() {
        eprintln!(
            "{}",
            summary(
                &done.counts,
                &format!("{} distinct colours solved", done.colours),
                started.elapsed()
            )
        );
        eprintln!("white (full scale) = {}", done.white);
    }
    if let Some(note) = invalid_note(&done.counts, &done.invalid_pixels) {
        eprintln!("metamer: {note}");
    }
    for f in &done.files {
        println!("{}", f.display());
    }
    Ok(())
}

/// `metamer cube`.
pub(super) fn run_cube(args: &CubeArgs) -> Result<(), Error> {
    use metamer::core::export::cube_export::{export_cube, region_spectra, write_spectra_csv};
    use metamer::core::export::CubeFormat;
    use metamer::core::image::PixelRect;
    let setup = settings_from(&args.solve, FOR_IMAGES)?.prepare()?;
    let rect = match (args.pixel, args.region) {
        (Some((x, y)), _) => Some(PixelRect {
            x,
            y,
            width: 1,
            height: 1,
        }),
        (None, region) => region,
    };
    let is_csv = args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    match (rect.is_some(), is_csv) {
        (true, false) => {
            return Err(Error::BadArgument(format!(
                "{}: --pixel and --region write a .csv",
                args.out.display()
            )))
        }
        (false, true) => {
            return Err(Error::BadArgument(format!(
                "{}: a .csv holds the spectra of --pixel X,Y or --region X,Y,W,H",
                args.out.display()
            )))
        }
        (false, false) => {
            CubeFormat::from_path(&args.out)?;
        }
        (true, true) => {}
    }
    let started = std::time::Instant::now();
    let image = LinearImage::load(&args.image)?;
    if let Some(note) = image.input_note() {
        eprintln!("metamer: {note}");
    }
    if let Some(rect) = rect {
        let (columns, counts) = with_progress(quiet(), "cube", |control| {
            region_spectra(&setup, &image, rect, control)
        })?;
        write_spectra_csv(&args.out, &setup.settings.grid.wavelengths_nm(), &columns)?;
        if !quiet() {
            eprintln!(
                "{}",
                summary(&counts, "the region solved", started.elapsed())
            );
        }
        if counts.invalid > 0 {
            eprintln!(
                "metamer: {} pixel(s) hold NaN or ±∞ and were left out",
                counts.invalid
            );
        }
    } else {
        let done = with_progress(quiet(), "cube", |control| {
            export_cube(&setup, &image, &args.out, control)
        })?;
        if !quiet() {
            eprintln!(
                "{}",
                summary(
                    &done.counts,
                    &format!(
                        "{} colour solves (a cube is solved by blocks of 16 rows, so a colour in \
                         several blocks counts once per block; `slices` counts each colour once)",
                        done.colours_solved
                    ),
                    started.elapsed()
                )
            );
        }
        if let Some(note) = invalid_note(&done.counts, &done.invalid_pixels) {
            eprintln!("metamer: {note}");
        }
        let unsolved = done.counts.not_converged() - done.counts.invalid;
        if unsolved > 0 && !quiet() {
            eprintln!(
                "metamer: {unsolved} pixel(s) did not converge; {}",
                status_where(&args.out)
            );
        }
    }
    println!("{}", args.out.display());
    Ok(())
}

/// Where a cube keeps its per-pixel status, for the note that points a user to it.
fn status_where(out: &std::path::Path) -> String {
    use metamer::core::export::cube_file::{envi_status_path, CubeFormat};
    match CubeFormat::from_path(out) {
        Ok(CubeFormat::Envi) => format!(
            "their status codes and relative residuals are in {} (codes in its `status codes`)",
            envi_status_path(out).display()
        ),
        _ => "their status codes and relative residuals are the channels metamer.status and \
              metamer.relative_residual (codes in the attribute metamerStatusCodes)"
            .to_string(),
    }
}

/// A progress bar on stderr (hidden with `quiet` or when stderr is not a terminal), driven by a
/// fraction 0–1.
fn fraction_bar(quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    indicatif::ProgressBar::new(1000)
        .with_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {percent:>3} % {msg}",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        )
        .with_message(what.to_string())
}

/// The cancel flag of the whole-image commands, set by Ctrl-C (SIGINT) and by SIGTERM (what
/// `kill`, `timeout` and batch schedulers send; SIGHUP too, ctrlc's `termination` feature): the
/// work stops at its next check, the temporaries are removed, and the command ends with
/// `metamer: cancelled`.
fn interrupt_flag() -> &'static std::sync::atomic::AtomicBool {
    static FLAG: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    static HANDLER: std::sync::Once = std::sync::Once::new();
    HANDLER.call_once(|| {
        // (If a handler cannot be installed, Ctrl-C keeps its default: the process ends.)
        let _ = ctrlc::set_handler(|| FLAG.store(true, std::sync::atomic::Ordering::Relaxed));
    });
    &FLAG
}

/// Runs `work` with the Ctrl-C cancel flag and, unless `quiet`, a progress bar on stderr that is
/// cleared when it returns.
pub(super) fn with_progress<T>(quiet: bool, what: &str, work: impl FnOnce(&Control) -> T) -> T {
    let bar = fraction_bar(quiet, what);
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let control = Control {
        cancel: interrupt_flag(),
        progress: &progress,
    };
    let out = work(&control);
    bar.finish_and_clear();
    out
}

/// The line about pixels that could not be targets, if any.
fn invalid_note(counts: &StatusCounts, first: &[(usize, usize)]) -> Option<String> {
    (counts.invalid > 0).then(|| {
        let at: Vec<String> = first.iter().map(|(x, y)| format!("({x}, {y})")).collect();
        format!(
            "{} pixel(s) hold NaN or ±∞ and were written as 0; first at {}",
            counts.invalid,
            at.join(", ")
        )
    })
}

/// The one-line summary of a whole-image run on stderr.
fn summary(counts: &StatusCounts, solved: &str, elapsed: std::time::Duration) -> String {
    format!(
        "{} pixels, {solved} in {:.2} s: {}",
        counts.total(),
        elapsed.as_secs_f64(),
        counts.summary()
    )
}
