//! The headless commands. Each one parses its flags into core [`Settings`], calls the core, and
//! prints; there is no logic here that the explorer does not share.
//!
//! Errors are handled once, in [`main`]: one line on stderr and a non-zero exit (2 for a bad
//! command line, 1 for bad input), never a panic and never a half-written output.

use clap::{Args, Parser, Subcommand, ValueEnum};
use metamer::core::error::Error;
use metamer::core::image::linear::LinearImage;
use metamer::core::metamers::envelope::{envelope, Envelope, EnvelopeStatus};
use metamer::core::methods::{Frame, Method, Preparation, METHODS};
use metamer::core::solve::constraint::CONSTRAINT_FORMS;
use metamer::core::solve::control::Control;
use metamer::core::solve::cycle::{ChannelOrder, Solution};
use metamer::core::solve::reconstruct::{reconstruct, Settings, Setup, SOLVERS};
use metamer::core::spectra::basis::BASES;
use metamer::core::spectra::builtin::{ILLUMINANTS, REFLECTANCES, RESPONSES};
use metamer::core::spectra::grid::WavelengthGrid;
use metamer::core::spectra::space::Target;
use metamer::core::spectra::srgb::{EncodedSrgb, LinearSrgb};
use rayon::prelude::*;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Reconstruct light spectra from RGB colours with the paper's iterative per-channel method.
#[derive(Debug, Parser)]
#[command(name = "metamer", version, about, long_about = None, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub explorer: ExplorerArgs,
}

/// With no subcommand: open the explorer.
#[derive(Debug, Args)]
pub struct ExplorerArgs {
    /// An image to open (PNG, JPEG, TIFF, OpenEXR, HDR) instead of the built-in scene.
    #[arg(value_name = "IMAGE")]
    pub image: Option<PathBuf>,
    /// Render a few frames once everything is computed, save the window as this PNG, and quit.
    #[arg(long, value_name = "FILE")]
    pub screenshot: Option<PathBuf>,
    /// Pick this pixel at start.
    #[arg(long, value_name = "X,Y")]
    pub pick: Option<String>,
    /// Solve this region at start.
    #[arg(long, value_name = "X,Y,W,H")]
    pub region: Option<String>,
    /// The view to start on: explore, slices, compare, mismatch, xy or ab.
    #[arg(long, value_name = "VIEW")]
    pub view: Option<String>,
    /// Open a saved session (JSON): its image, settings, view, selection and A.
    #[arg(long, value_name = "FILE.json", conflicts_with_all = ["image", "pick", "region"])]
    pub session: Option<PathBuf>,
    /// Print how long the UI thread spent per frame (median, p95, max) when the window closes.
    #[arg(long)]
    pub frame_stats: bool,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Reconstruct a spectrum for one colour (--rgb) or for every row of a CSV (--rgb-file).
    Reconstruct(Box<ReconstructArgs>),
    /// List the built-in response curves, bases, constraints, illuminants and solvers.
    Curves,
    /// Measure error against run time for every method (report.csv, report.md, error_vs_time_*.svg)
    /// and run the stress suite (stress.csv, stress.md), writing into DIR.
    Report {
        /// The folder to write into.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Also measure the distinct colours of this image (at most 2000 of them).
        #[arg(long, value_name = "FILE")]
        image: Option<PathBuf>,
        /// Only these methods, comma-separated (default: all; `metamer curves` lists them).
        #[arg(long, value_name = "LIST", value_delimiter = ',')]
        methods: Option<Vec<String>>,
        /// Which parts to run.
        #[arg(long, value_enum, default_value_t = Suite::All)]
        suite: Suite,
    },
    /// Monochromatic slices of a whole image, one greyscale PNG per wavelength (slice_<λ>nm.png).
    Slices(Box<SlicesArgs>),
    /// The spectral cube of a whole image (.exr: spectral OpenEXR, .hdr: ENVI with .raw), or the
    /// spectra of a pixel or region (.csv, with --pixel or --region).
    Cube(Box<CubeArgs>),
    /// The metamer envelope of one colour: the lowest and highest value at each wavelength over
    /// every spectrum with that colour under the constraints (linear programmes, exact).
    Envelope(Box<EnvelopeArgs>),
    /// Render the built-in scene from its spectra: writes spectra.csv, layout.csv and chart.exr to DIR.
    Scene {
        /// The folder to write into (assets/scene in a checkout).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

/// The flags of `envelope`.
#[derive(Debug, Args)]
pub struct EnvelopeArgs {
    /// The colour, one comma-separated value per channel, in the response space.
    #[arg(long, value_name = "R,G,B", allow_hyphen_values = true)]
    pub rgb: String,
    /// The problem (only the response, constraints, mode and grid matter here).
    #[command(flatten)]
    pub solve: SolverFlags,
    /// Bound the mean over windows of this width, nm, centred on each wavelength, instead of
    /// single samples (under a box alone single samples can reach the box almost everywhere).
    #[arg(long, value_name = "NM", allow_hyphen_values = true)]
    pub band: Option<f64>,
    /// What the --rgb numbers are: a target in the response space, or an sRGB pixel to map into it.
    #[arg(long, value_enum, default_value_t = RgbSpace::Target)]
    pub rgb_space: RgbSpace,
    /// The output format: json, or csv (wavelength_nm,lower,upper; empty where unbounded; the header alone when infeasible).
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
}

/// The flags of `slices`.
#[derive(Debug, Args)]
pub struct SlicesArgs {
    /// The image (PNG, JPEG, TIFF: sRGB-encoded; EXR, HDR: linear).
    #[arg(long, value_name = "FILE")]
    pub image: PathBuf,
    /// The wavelengths, nm, comma-separated.
    #[arg(long, value_name = "NM,NM,...", value_delimiter = ',', default_values_t = vec![450.0, 550.0, 650.0])]
    pub wavelengths: Vec<f64>,
    /// The folder to write into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Bits per sample of the PNGs: 8 or 16.
    #[arg(long, value_name = "BITS", default_value_t = 16)]
    pub bits: u32,
    /// The value written as full scale (default: the 99th percentile of the slice values).
    #[arg(long, value_name = "W", allow_hyphen_values = true)]
    pub white: Option<f32>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// The problem and the solver.
    #[command(flatten)]
    pub solve: SolverFlags,
}

/// The flags of `cube`.
#[derive(Debug, Args)]
pub struct CubeArgs {
    /// The image (PNG, JPEG, TIFF: sRGB-encoded; EXR, HDR: linear).
    #[arg(long, value_name = "FILE")]
    pub image: PathBuf,
    /// The output: FILE.exr (spectral OpenEXR), FILE.hdr (ENVI, data in FILE.raw) or FILE.csv
    /// (with --pixel or --region).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Only this pixel, to a CSV.
    #[arg(long, value_name = "X,Y", conflicts_with = "region")]
    pub pixel: Option<String>,
    /// Only this rectangle, to a CSV with one column per pixel.
    #[arg(long, value_name = "X,Y,W,H")]
    pub region: Option<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// The problem and the solver.
    #[command(flatten)]
    pub solve: SolverFlags,
}

/// Output formats of `reconstruct`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// One JSON object per colour (one per line with --rgb-file).
    Json,
    /// `wavelength_nm` then one column per colour.
    Csv,
}

/// What the numbers of `--rgb` / `--rgb-file` are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RgbSpace {
    /// Already a target in the space of the response curves (one value per channel).
    Target,
    /// Linear sRGB, mapped into the response space by the stated matrix (see `src/core/spectra/space.rs`).
    LinearSrgb,
    /// sRGB-encoded (0–1, as in an 8-bit file divided by 255): decoded, then as linear-srgb.
    Srgb,
}

/// The flags that choose the problem and the solver, shared by `reconstruct`, `slices`, `cube`.
#[derive(Debug, Args)]
pub struct SolverFlags {
    /// Response curves: a built-in name (see `metamer curves`) or a CSV file.
    #[arg(long, value_name = "NAME|FILE.csv", default_value = "srgb")]
    pub response: String,
    /// Basis functions: response, phosphors, glassner, gaussian:C/W,…, least-slope:L or a CSV file.
    #[arg(long, value_name = "NAME|FILE.csv", default_value = "response")]
    pub basis: String,
    /// A constraint; repeat to chain them in order (none, nonneg, box:LO,HI, slope:D, smooth:S, band:LO,HI).
    #[arg(long = "constraint", value_name = "SPEC", default_values_t = vec!["nonneg".to_string()])]
    pub constraints: Vec<String>,
    /// emission, or reflectance:ILLUMINANT (d65, a, e, f2, f7, f11 or a CSV file).
    #[arg(long, value_name = "MODE", default_value = "emission")]
    pub mode: String,
    /// Absolute tolerance on ‖target − achieved‖.
    #[arg(long, value_name = "E", allow_hyphen_values = true)]
    pub eps: Option<f64>,
    /// Relative tolerance on ‖target − achieved‖ / ‖target‖ (default 1e-6 when --eps is not given).
    #[arg(long, value_name = "E", allow_hyphen_values = true)]
    pub rel_eps: Option<f64>,
    /// The most correction steps (one step corrects one channel).
    #[arg(long, value_name = "N", default_value_t = 100_000)]
    pub max_steps: usize,
    /// The solver (see `metamer curves`).
    #[arg(long, value_name = "NAME", default_value = "cycle")]
    pub solver: String,
    /// The channel order: cyclic (the paper's) or largest-residual.
    #[arg(long, value_name = "ORDER", default_value = "cyclic")]
    pub order: String,
    /// The wavelength grid START,END,STEP in nm.
    #[arg(long, value_name = "START,END,STEP", default_value = "380,780,5")]
    pub grid: String,
}

/// The flags of `reconstruct`.
#[derive(Debug, Args)]
pub struct ReconstructArgs {
    /// The target, one comma-separated value per channel, in the response space (e.g. 0.2,0.4,0.1).
    #[arg(
        long,
        value_name = "R,G,B",
        allow_hyphen_values = true,
        required_unless_present = "rgb_file",
        conflicts_with = "rgb_file"
    )]
    pub rgb: Option<String>,
    /// A CSV of targets, one `r,g,b` row each (optional header line, `#` comments); solved in parallel.
    #[arg(long, value_name = "FILE")]
    pub rgb_file: Option<PathBuf>,
    /// The problem and the solver.
    #[command(flatten)]
    pub solve: SolverFlags,
    /// What the --rgb numbers are: a target in the response space, or an sRGB pixel to map into it.
    #[arg(long, value_enum, default_value_t = RgbSpace::Target)]
    pub rgb_space: RgbSpace,
    /// The output format.
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
    /// A reference method instead of the solver (see `metamer curves`; the explorer's Compare
    /// view runs the same). It works in its own frame, reflectance under D65 with linear-sRGB
    /// curves, so the flags that choose another problem are refused with it; --rel-eps applies to
    /// iterative methods, each keeps its own iteration cap.
    #[arg(
        long,
        value_name = "NAME",
        conflicts_with_all = ["response", "basis", "constraints", "mode", "solver", "order", "grid", "eps", "max_steps"]
    )]
    pub method: Option<String>,
}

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
    let result = match cli.command {
        None => match &cli.explorer.image {
            // A word that is neither a subcommand nor a file is most likely a mistyped subcommand.
            Some(path) if !path.exists() => Err(Error::BadArgument(format!(
                "`{}` is neither a subcommand (reconstruct, slices, cube, curves, scene, report) nor an image file",
                path.display()
            ))),
            _ => explorer(&cli.explorer),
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
        Some(Command::Slices(args)) => run_slices(&args),
        Some(Command::Cube(args)) => run_cube(&args),
        Some(Command::Envelope(args)) => run_envelope(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("metamer: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Whole numbers separated by commas, exactly `n` of them.
fn parse_numbers(flag: &str, text: &str, n: usize) -> Result<Vec<usize>, Error> {
    let v: Vec<usize> = text
        .split(',')
        .map(|p| p.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            Error::BadArgument(format!(
                "--{flag} `{text}`: expected {n} whole numbers separated by commas"
            ))
        })?;
    if v.len() != n {
        return Err(Error::BadArgument(format!(
            "--{flag} `{text}`: expected {n} numbers, found {}",
            v.len()
        )));
    }
    Ok(v)
}

/// No subcommand: the explorer (or, built without it, the help).
#[cfg(feature = "gui")]
fn explorer(args: &ExplorerArgs) -> Result<(), Error> {
    use metamer::app::session::Tab;
    let pick = args
        .pick
        .as_deref()
        .map(|p| parse_numbers("pick", p, 2))
        .transpose()?;
    let region = args
        .region
        .as_deref()
        .map(|r| parse_numbers("region", r, 4))
        .transpose()?;
    let tab = match args.view.as_deref() {
        None => None,
        Some("explore") => Some(Tab::Explore),
        Some("slices") => Some(Tab::Slices),
        Some("compare") => Some(Tab::Compare),
        Some("mismatch") => Some(Tab::Mismatch),
        Some("xy") => Some(Tab::Chromaticity),
        Some("ab") => Some(Tab::AB),
        Some(v) => {
            return Err(Error::UnknownName {
                kind: "view",
                name: v.into(),
                valid: "explore, slices, compare, mismatch, xy, ab".into(),
            })
        }
    };
    let start = metamer::app::StartOptions {
        image: args.image.clone(),
        pick: pick.map(|p| (p[0], p[1])),
        region: region.map(|r| metamer::core::image::region::PixelRect {
            x: r[0],
            y: r[1],
            width: r[2],
            height: r[3],
        }),
        tab,
        screenshot: args.screenshot.clone(),
        frame_stats: args.frame_stats,
        session: args.session.clone(),
    };
    metamer::app::run(start)
        .map_err(|e| Error::BadArgument(format!("the explorer could not start: {e}")))
}

#[cfg(not(feature = "gui"))]
fn explorer(args: &ExplorerArgs) -> Result<(), Error> {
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
pub fn print_help() {
    use clap::CommandFactory;
    let _ = Cli::command().print_help();
}

fn run_reconstruct(args: &ReconstructArgs) -> Result<(), Error> {
    if let Some(name) = &args.method {
        return run_method(args, name);
    }
    let settings = settings_from(&args.solve)?;
    let setup = settings.prepare()?;
    let targets: Vec<Target> = match (&args.rgb, &args.rgb_file) {
        (Some(rgb), _) => vec![parse_target(rgb, &setup, args.rgb_space, None)?],
        (None, Some(path)) => read_targets(path, &setup, args.rgb_space)?,
        (None, None) => return Err(Error::BadArgument("give --rgb or --rgb-file".into())),
    };
    // All rows are solved before anything is printed, so a failure leaves no partial output.
    let solutions = targets
        .par_iter()
        .map(|t| reconstruct(t, &setup))
        .collect::<Result<Vec<_>, _>>()?;
    let text = match args.format {
        Format::Json => solutions
            .iter()
            .map(|s| solution_json(s, &setup).to_string() + "\n")
            .collect::<String>(),
        Format::Csv => {
            let spectra: Vec<&[f64]> = solutions.iter().map(|s| s.values.as_slice()).collect();
            spectra_csv(&spectra, &setup.settings.grid)
        }
    };
    write_stdout(&text)
}

/// `envelope`: the bounds of the metamer set, printed whole once computed.
fn run_envelope(args: &EnvelopeArgs) -> Result<(), Error> {
    let setup = settings_from(&args.solve)?.prepare()?;
    let target = parse_target(&args.rgb, &setup, args.rgb_space, None)?;
    let e = envelope(&setup.system, &target, args.band)?;
    let text = match args.format {
        Format::Json => envelope_json(&e, &target, &setup).to_string() + "\n",
        Format::Csv => {
            let cell = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
            // Infeasible: the header alone (an empty cell means unbounded, not "no spectrum").
            let mut out = String::from("wavelength_nm,lower,upper\n");
            let rows = if e.status == EnvelopeStatus::Infeasible {
                0
            } else {
                e.wavelengths_nm.len()
            };
            for (i, nm) in e.wavelengths_nm.iter().take(rows).enumerate() {
                let (lo, hi) = (e.lower.get(i).copied(), e.upper.get(i).copied());
                out += &format!("{nm},{},{}\n", cell(lo.flatten()), cell(hi.flatten()));
            }
            out
        }
    };
    if e.status == EnvelopeStatus::Infeasible {
        eprintln!("{}", infeasible_reason(&e, &setup));
    }
    write_stdout(&text)
}

/// Why there are no bounds, in one line.
fn infeasible_reason(e: &Envelope, setup: &Setup) -> String {
    match e.region.empty_at() {
        Some(i) => format!(
            "infeasible: the constraints {} leave no value at {} nm",
            setup.system.constraint.specs().join(" "),
            e.wavelengths_nm[i]
        ),
        None => format!(
            "infeasible: no spectrum under {} has this colour",
            setup.system.constraint.specs().join(" ")
        ),
    }
}

/// The envelope as the JSON of the command-line contract; no bounds at all when infeasible.
fn envelope_json(e: &Envelope, target: &Target, setup: &Setup) -> serde_json::Value {
    let infeasible = e.status == EnvelopeStatus::Infeasible;
    json!({
        "wavelengths_nm": e.wavelengths_nm,
        "lower": (!infeasible).then_some(&e.lower),
        "upper": (!infeasible).then_some(&e.upper),
        "status": e.status.name(),
        "reason": infeasible.then(|| infeasible_reason(e, setup)),
        "window_nm": e.window_nm,
        "samples_at_constraint_limits": (!infeasible).then(|| e.at_region_limits()),
        "programmes_at_reduced_accuracy": e.reduced_accuracy,
        "target": target.0,
        "elapsed_s": e.elapsed.as_secs_f64(),
        "settings": {
            "response": setup.settings.response,
            "constraints": setup.system.constraint.specs(),
            "mode": setup.settings.mode,
            "grid": setup.settings.grid,
        },
    })
}

fn write_stdout(text: &str) -> Result<(), Error> {
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .map_err(|e| Error::BadArgument(format!("cannot write the output: {e}")))
}

/// `reconstruct --method NAME`: a reference method on the targets, in its frame.
fn run_method(args: &ReconstructArgs, name: &str) -> Result<(), Error> {
    use metamer::core::methods::frame::{MODE, RESPONSE};
    let mut method = Method::parse(name)?;
    if let (Some(rel), Some(acc)) = (args.solve.rel_eps, method.accuracy()) {
        method = method.with_accuracy(metamer::core::methods::Accuracy::new(
            rel,
            acc.max_iterations,
        )?);
    }
    // The frame's response space, for reading the targets as the solver's path does.
    let setup = Settings {
        response: RESPONSE.into(),
        mode: MODE.into(),
        ..Settings::default()
    }
    .prepare()?;
    let targets: Vec<Target> = match (&args.rgb, &args.rgb_file) {
        (Some(rgb), _) => vec![parse_target(rgb, &setup, args.rgb_space, None)?],
        (None, Some(path)) => read_targets(path, &setup, args.rgb_space)?,
        (None, None) => return Err(Error::BadArgument("give --rgb or --rgb-file".into())),
    };
    // The same space the targets were read in.
    let frame = Frame {
        space: setup.space.clone(),
    };
    let prepared = method.prepare(
        &frame,
        &Preparation {
            cache_dir: Preparation::default_cache_dir(),
            ..Preparation::default()
        },
    )?;
    let results = targets
        .par_iter()
        .map(|t| {
            let started = std::time::Instant::now();
            let r = prepared.recover(t)?;
            Ok((t, r, started.elapsed().as_secs_f64()))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let text = match args.format {
        Format::Json => results
            .iter()
            .map(|(t, r, secs)| {
                let achieved = frame.colour_of(&r.values);
                json!({
                    "method": method.name(),
                    "settings": method.settings(),
                    "frame": format!("{MODE}, {RESPONSE}"),
                    "wavelengths_nm": frame.grid().wavelengths_nm(),
                    "values": r.values,
                    "target": t.0,
                    "achieved": achieved.0,
                    "residual": t.distance(&metamer::core::spectra::space::Achieved(achieved.0.clone())),
                    "de2000": frame.delta_e(t, &r.values),
                    "iterations": r.iterations,
                    "converged": r.converged,
                    "elapsed_s": secs,
                })
                .to_string()
                    + "\n"
            })
            .collect::<String>(),
        Format::Csv => {
            let spectra: Vec<&[f64]> = results
                .iter()
                .map(|(_, r, _)| r.values.as_slice())
                .collect();
            spectra_csv(&spectra, frame.grid())
        }
    };
    write_stdout(&text)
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

/// The cancel flag of the whole-image commands, set by Ctrl-C (SIGINT): the work stops at its next
/// check, the temporaries are removed, and the command ends with `metamer: cancelled`.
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
fn with_progress<T>(quiet: bool, what: &str, work: impl FnOnce(&Control) -> T) -> T {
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

/// Loads an image for a headless command, as one-line errors.
fn load_image(path: &std::path::Path) -> Result<LinearImage, Error> {
    LinearImage::load(path).map_err(|e| Error::BadArgument(e.to_string()))
}

/// The line about pixels that could not be targets, if any.
fn invalid_note(counts: &[usize; 5], first: &[(usize, usize)]) -> Option<String> {
    (counts[4] > 0).then(|| {
        let at: Vec<String> = first.iter().map(|(x, y)| format!("({x}, {y})")).collect();
        format!(
            "{} pixel(s) hold NaN or ±∞ and were written as 0; first at {}",
            counts[4],
            at.join(", ")
        )
    })
}

/// The one-line summary of a whole-image run on stderr.
fn summary(counts: &[usize; 5], colours: usize, elapsed: std::time::Duration) -> String {
    format!(
        "{} pixels, {colours} colours solved in {:.2} s: {} converged, {} step cap, {} stalled, {} infeasible, {} invalid",
        counts.iter().sum::<usize>(),
        elapsed.as_secs_f64(),
        counts[0],
        counts[1],
        counts[2],
        counts[3],
        counts[4]
    )
}

/// `metamer slices`.
fn run_slices(args: &SlicesArgs) -> Result<(), Error> {
    use metamer::core::export::slice_png::{check_wavelengths, write_slice_pngs, Depth};
    let setup = settings_from(&args.solve)?.prepare()?;
    let depth = Depth::parse(args.bits)?;
    check_wavelengths(&setup, &args.wavelengths)?;
    let started = std::time::Instant::now();
    let image = load_image(&args.image)?;
    let done = with_progress(args.quiet, "slices", |control| {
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
    if !args.quiet {
        eprintln!("{}", summary(&done.counts, done.colours, started.elapsed()));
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
fn run_cube(args: &CubeArgs) -> Result<(), Error> {
    use metamer::core::export::cube_export::{export_cube, region_spectra, write_spectra_csv};
    use metamer::core::export::cube_file::CubeFormat;
    use metamer::core::image::region::PixelRect;
    let setup = settings_from(&args.solve)?.prepare()?;
    let rect = match (&args.pixel, &args.region) {
        (Some(p), _) => {
            let v = parse_numbers("--pixel", p, 2)?;
            Some(PixelRect {
                x: v[0],
                y: v[1],
                width: 1,
                height: 1,
            })
        }
        (None, Some(r)) => {
            let v = parse_numbers("--region", r, 4)?;
            Some(PixelRect {
                x: v[0],
                y: v[1],
                width: v[2],
                height: v[3],
            })
        }
        (None, None) => None,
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
    let image = load_image(&args.image)?;
    if let Some(rect) = rect {
        let (columns, invalid) = with_progress(args.quiet, "cube", |control| {
            region_spectra(&setup, &image, rect, control)
        })?;
        if invalid > 0 {
            eprintln!("metamer: {invalid} pixel(s) hold NaN or ±∞ and were left out");
        }
        write_spectra_csv(&args.out, &setup.settings.grid.wavelengths_nm(), &columns)?;
    } else {
        let done = with_progress(args.quiet, "cube", |control| {
            export_cube(&setup, &image, &args.out, control)
        })?;
        if !args.quiet {
            eprintln!(
                "{}",
                summary(&done.counts, done.colours_solved, started.elapsed())
            );
        }
        if let Some(note) = invalid_note(&done.counts, &done.invalid_pixels) {
            eprintln!("metamer: {note}");
        }
    }
    println!("{}", args.out.display());
    Ok(())
}

/// The core settings named by the flags.
fn settings_from(args: &SolverFlags) -> Result<Settings, Error> {
    let rel_eps = match (args.eps, args.rel_eps) {
        (None, None) => Settings::default().rel_eps,
        (_, rel) => rel,
    };
    ChannelOrder::parse(&args.order)?;
    Ok(Settings {
        response: args.response.clone(),
        basis: args.basis.clone(),
        constraints: args.constraints.clone(),
        mode: args.mode.clone(),
        eps: args.eps,
        rel_eps,
        max_steps: args.max_steps,
        order: args.order.clone(),
        solver: args.solver.clone(),
        grid: parse_grid(&args.grid)?,
    })
}

fn parse_grid(spec: &str) -> Result<WavelengthGrid, Error> {
    let parts: Vec<f64> = spec
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| Error::BadGrid(format!("`{spec}` is not START,END,STEP in nm")))?;
    match parts.as_slice() {
        [start, end, step] => WavelengthGrid::from_range(*start, *end, *step),
        _ => Err(Error::BadGrid(format!(
            "`{spec}` is not START,END,STEP in nm"
        ))),
    }
}

/// A target from `a,b,c`: finite numbers, one per channel (or three for an sRGB pixel, then mapped).
fn parse_target(
    text: &str,
    setup: &Setup,
    space: RgbSpace,
    line: Option<usize>,
) -> Result<Target, Error> {
    let channels = match space {
        RgbSpace::Target => setup.space.channels(),
        RgbSpace::LinearSrgb | RgbSpace::Srgb => 3,
    };
    let at = line.map_or(String::new(), |l| format!("line {l}: "));
    let values: Vec<f64> = text
        .split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .map_err(|_| Error::BadArgument(format!("{at}`{}` is not a number", p.trim())))
        })
        .collect::<Result<_, _>>()?;
    if values.len() != channels {
        return Err(Error::Mismatch {
            what: format!("{at}target components (one per response channel)"),
            expected: channels,
            found: values.len(),
        });
    }
    let given = Target(values);
    given
        .validate()
        .map_err(|e| Error::BadArgument(format!("{at}{e}")))?;
    let rgb = |v: &[f64]| [v[0], v[1], v[2]];
    Ok(match space {
        RgbSpace::Target => given,
        RgbSpace::LinearSrgb => setup
            .space
            .target_from_linear_srgb(LinearSrgb(rgb(&given.0))),
        RgbSpace::Srgb => setup
            .space
            .target_from_linear_srgb(EncodedSrgb(rgb(&given.0)).to_linear()),
    })
}

/// Every target of a CSV file, with the file and line named in any error.
fn read_targets(path: &PathBuf, setup: &Setup, space: RgbSpace) -> Result<Vec<Target>, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::BadArgument(format!("{}: cannot read: {e}", path.display())))?;
    let mut targets = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let is_header = line_no == 1
            && trimmed
                .split(',')
                .all(|c| c.trim().chars().next().is_some_and(char::is_alphabetic));
        if is_header {
            continue;
        }
        let t = parse_target(trimmed, setup, space, Some(line_no))
            .map_err(|e| Error::BadArgument(format!("{}: {e}", path.display())))?;
        targets.push(t);
    }
    if targets.is_empty() {
        return Err(Error::BadArgument(format!(
            "{}: no target rows",
            path.display()
        )));
    }
    Ok(targets)
}

/// The JSON object of DESIGN.md's contract for one solution.
fn solution_json(s: &Solution, setup: &Setup) -> serde_json::Value {
    let space = &setup.space;
    let norm = s.target.norm();
    let de = (space.channels() == 3).then(|| space.delta_e(&s.target.0, &s.achieved.0));
    json!({
        "wavelengths_nm": setup.settings.grid.wavelengths_nm(),
        "values": s.values,
        "target": s.target.0,
        "achieved": s.achieved.0,
        "residual": s.residual,
        "relative_residual": if norm > 0.0 { s.residual / norm } else { s.residual },
        "de2000": de,
        "steps": s.steps,
        "status": s.status.name(),
        "nearest_reachable": s.reachability.as_ref().map(|r| r.nearest.clone()),
        "distance_to_reachable": s.reachability.as_ref().map(|r| r.distance),
        "distance_lower_bound": s.reachability.as_ref().map(|r| r.distance_lower_bound),
        "elapsed_s": s.elapsed.as_secs_f64(),
        "settings": setup.settings,
        "notes": notes(setup),
    })
}

/// What the user should know about how the settings were read (e.g. curves resampled).
fn notes(setup: &Setup) -> Vec<String> {
    let grid = &setup.settings.grid;
    let mut notes = Vec::new();
    for (what, curves) in [
        ("response curves", &setup.space.raw),
        ("basis", &setup.system.basis),
    ] {
        if curves.resampled {
            notes.push(format!(
                "{what} `{}` resampled onto {}–{} nm at {} nm (linear, zero outside their range)",
                curves.name,
                grid.start_nm(),
                grid.end_nm(),
                grid.step_nm()
            ));
        }
    }
    if !setup.space.mapping.is_exact() {
        notes.push(format!(
            "pixels map into `{}` by least squares (fit residual {:.1e})",
            setup.settings.response, setup.space.mapping.fit_residual
        ));
    }
    notes
}

/// `wavelength_nm` then one column per solution.
fn spectra_csv(spectra: &[&[f64]], grid: &WavelengthGrid) -> String {
    let mut out = String::from("wavelength_nm");
    for i in 0..spectra.len() {
        if spectra.len() == 1 {
            out.push_str(",value");
        } else {
            out.push_str(&format!(",row{}", i + 1));
        }
    }
    out.push('\n');
    for (i, nm) in grid.wavelengths_nm().into_iter().enumerate() {
        out.push_str(&nm.to_string());
        for s in spectra {
            out.push(',');
            out.push_str(&s[i].to_string());
        }
        out.push('\n');
    }
    out
}

/// The command line as typed, for the record in report.md: `metamer` and the arguments, each
/// quoted where it holds a space or a quote.
fn command_line(args: &[String]) -> String {
    let quote = |a: &String| {
        if a.contains([' ', '"', '\'']) {
            format!("'{}'", a.replace('\'', "'\\''"))
        } else {
            a.clone()
        }
    };
    std::iter::once("metamer".to_string())
        .chain(args.iter().skip(1).map(quote))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The parts of `metamer report`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Suite {
    /// The methods' error against time and the stress suite.
    All,
    /// Only the methods' error against time.
    Methods,
    /// Only the stress suite.
    Stress,
}

/// Writes `text` to `dir/name` through a temporary file, so a file is whole or absent.
fn write_whole(dir: &std::path::Path, name: &str, text: &str) -> Result<(), Error> {
    let fail = |e: std::io::Error| Error::BadArgument(format!("{}: {name}: {e}", dir.display()));
    let tmp = dir.join(format!(".{name}.tmp"));
    std::fs::write(&tmp, text).map_err(fail)?;
    std::fs::rename(&tmp, dir.join(name)).map_err(fail)
}

/// `metamer report`: the methods' error against time and the stress suite, with progress on stderr.
fn write_report(
    dir: &std::path::Path,
    image: Option<&std::path::Path>,
    methods: Option<&[String]>,
    suite: Suite,
    command: &str,
) -> Result<(), Error> {
    // Everything that can be refused is checked before anything runs or is written.
    let methods = match methods {
        Some(names) => names
            .iter()
            .map(|n| Method::parse(n))
            .collect::<Result<Vec<_>, _>>()?,
        None => Method::all(),
    };
    let image = image
        .map(|p| LinearImage::load(p).map_err(|e| Error::BadArgument(e.to_string())))
        .transpose()?;
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::BadArgument(format!("{}: cannot create: {e}", dir.display())))?;
    if suite != Suite::Stress {
        write_method_report(dir, image.as_ref(), &methods, command)?;
    }
    if suite != Suite::Methods {
        write_stress_report(dir)?;
    }
    Ok(())
}

/// report.csv, report.md and the error-against-time plots.
fn write_method_report(
    dir: &std::path::Path,
    image: Option<&LinearImage>,
    methods: &[Method],
    command: &str,
) -> Result<(), Error> {
    use metamer::core::report::error_plot::{svg, ErrorAxis};
    use metamer::core::report::method_report::{run, test_sets, to_csv, to_markdown};
    let frame = Frame::new()?;
    let sets = test_sets(&frame, image)?;
    let bar = indicatif::ProgressBar::new(0).with_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    // A table being generated shows its own fraction in the message.
    let table_progress =
        |f: f64| bar.set_message(format!("generating the Jakob table: {:.0} %", 100.0 * f));
    let how = Preparation {
        cache_dir: Preparation::default_cache_dir(),
        progress: &table_progress,
        ..Preparation::default()
    };
    let entries = run(&frame, &sets, methods, &how, &mut |done, total, what| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        bar.set_message(what.to_string());
    })?;
    bar.finish_and_clear();
    let command = command.to_string();
    write_whole(dir, "report.csv", &to_csv(&entries))?;
    write_whole(dir, "report.md", &to_markdown(&entries, &sets, &command))?;
    for set in &sets {
        let title = format!(
            "Error against run time: {} ({} colours)",
            set.name,
            set.targets.len()
        );
        write_whole(
            dir,
            &format!("error_vs_time_{}.svg", set.name),
            &svg(&entries, &set.name, ErrorAxis::DeltaE, &title),
        )?;
        if set.truth.is_some() {
            let title = format!("Spectral error against run time: {}", set.name);
            write_whole(
                dir,
                &format!("rmse_vs_time_{}.svg", set.name),
                &svg(&entries, &set.name, ErrorAxis::Rmse, &title),
            )?;
        }
    }
    eprintln!(
        "methods: {} rows in {}",
        entries.len(),
        dir.join("report.csv").display()
    );
    Ok(())
}

/// stress.csv and stress.md, with a progress line on stderr.
fn write_stress_report(dir: &std::path::Path) -> Result<(), Error> {
    use metamer::core::report::stress_report::{run_suite, summary_markdown, to_csv};
    let progress = |done: usize, total: usize| {
        eprint!("\rstress suite: {done}/{total} cases");
        if done == total {
            eprintln!();
        }
    };
    let runs = run_suite(&progress)?;
    let summary = summary_markdown(&runs);
    let md = format!(
        "# Stress suite\n\nMade by `metamer report --out DIR`; one row per case and solver in stress.csv.\n\n{summary}\n## Refused inputs\n\n{}",
        metamer::core::report::stress_report::refused_markdown()
    );
    write_whole(dir, "stress.csv", &to_csv(&runs))?;
    write_whole(dir, "stress.md", &md)?;
    print!("{summary}");
    Ok(())
}

/// `metamer scene`: the built-in scene's spectra, layout and image, each written whole or not at all.
fn write_scene(dir: &std::path::Path) -> Result<(), Error> {
    use metamer::core::image::scene::{generate_patches, render, to_csv};
    let patches = generate_patches();
    let image = render(&patches)?;
    let (spectra, layout) = to_csv(&patches);
    let fail =
        |what: &str, e: String| Error::BadArgument(format!("{}: {what}: {e}", dir.display()));
    std::fs::create_dir_all(dir).map_err(|e| fail("cannot create", e.to_string()))?;
    let flat: Vec<f32> = image.linear_pixels().flatten().collect();
    let buffer = image::Rgb32FImage::from_raw(image.width as u32, image.height as u32, flat)
        .ok_or_else(|| fail("image", "size mismatch".into()))?;
    // Each file goes to a temporary name first and is renamed into place once complete.
    let tmp_exr = dir.join(".chart.tmp.exr");
    buffer
        .save(&tmp_exr)
        .map_err(|e| fail("cannot write chart.exr", e.to_string()))?;
    for (name, text) in [("spectra.csv", &spectra), ("layout.csv", &layout)] {
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, text).map_err(|e| fail(name, e.to_string()))?;
        std::fs::rename(&tmp, dir.join(name)).map_err(|e| fail(name, e.to_string()))?;
    }
    std::fs::rename(&tmp_exr, dir.join("chart.exr"))
        .map_err(|e| fail("chart.exr", e.to_string()))?;
    eprintln!(
        "wrote {} patches, {}×{} pixels, to {}",
        patches.len(),
        image.width,
        image.height,
        dir.display()
    );
    Ok(())
}

/// `metamer curves`: everything that can be named on the command line.
fn curves() -> Result<(), Error> {
    let mut out = String::new();
    let mut section = |title: &str, rows: &[(&str, &str)]| {
        out.push_str(title);
        out.push('\n');
        for (name, what) in rows {
            out.push_str(&format!("  {name:<18} {what}\n"));
        }
        out.push('\n');
    };
    section("response curves (--response):", RESPONSES);
    section("bases (--basis):", BASES);
    section("constraints (--constraint, repeatable):", CONSTRAINT_FORMS);
    section("illuminants (--mode reflectance:NAME):", ILLUMINANTS);
    section("reflectance sets:", REFLECTANCES);
    section("solvers (--solver):", SOLVERS);
    section("reference methods (metamer report --methods):", METHODS);
    section(
        "channel orders (--order):",
        &[
            ("cyclic", "0, 1, …, N−1, 0, … (the paper's R, G, B, …)"),
            (
                "largest-residual",
                "the channel with the largest |error| first",
            ),
        ],
    );
    print!("{out}");
    Ok(())
}
