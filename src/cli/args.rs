//! The command line's grammar: every subcommand and flag as clap types. Values with a syntax of
//! their own (pixels, rectangles, grids, views, channel orders, solvers) are parsed here, by clap's
//! `value_parser`, so a malformed one is refused with the flag's name before any work starts.

use clap::{Args, Parser, Subcommand, ValueEnum};
use metamer::core::image::PixelRect;
use metamer::core::names::Choice;
use metamer::core::solve::ChannelOrder;
use metamer::core::solve::SolverKind;
use metamer::core::spectra::WavelengthGrid;
use std::path::PathBuf;

/// Reconstruct light spectra from RGB colours with the paper's iterative per-channel method.
#[derive(Debug, Parser)]
// (Not `args_conflicts_with_subcommands`: with it a global flag before the subcommand, `metamer
// --quiet curves`, made the subcommand's name the explorer's IMAGE. The explorer's own flags with
// a subcommand are refused in `cli::main` instead, by `ExplorerArgs::given`.)
#[command(name = "metamer", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// No progress bars or progress lines and no summaries on stderr (errors, and what is wrong
    /// with the input, are still written): one flag for every command.
    #[arg(long, global = true)]
    pub quiet: bool,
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
    #[arg(long, value_name = "X,Y", value_parser = parse_pixel)]
    pub pick: Option<(usize, usize)>,
    /// Solve this region at start.
    #[arg(long, value_name = "X,Y,W,H", value_parser = parse_rect)]
    pub region: Option<PixelRect>,
    /// The view to start on.
    #[arg(long, value_enum, value_name = "VIEW")]
    pub view: Option<View>,
    /// Open a saved session (JSON): its image, settings, view, selection and A.
    #[arg(long, value_name = "FILE.json", conflicts_with_all = ["image", "pick", "region"])]
    pub session: Option<PathBuf>,
    /// Print how long the UI thread spent per frame (median, p95, max) when the window closes.
    #[arg(long)]
    pub frame_stats: bool,
    /// In the Body view, solve for the metamer at the centre of the first body shown (as a click
    /// there would), e.g. for a screenshot.
    #[arg(long)]
    pub body_centre: bool,
}

impl ExplorerArgs {
    /// The explorer's flags that were given, as typed (for the error when a subcommand is given too).
    pub fn given(&self) -> Vec<&'static str> {
        [
            (self.image.is_some(), "IMAGE"),
            (self.screenshot.is_some(), "--screenshot"),
            (self.pick.is_some(), "--pick"),
            (self.region.is_some(), "--region"),
            (self.view.is_some(), "--view"),
            (self.session.is_some(), "--session"),
            (self.frame_stats, "--frame-stats"),
            (self.body_centre, "--body-centre"),
        ]
        .into_iter()
        .filter_map(|(given, name)| given.then_some(name))
        .collect()
    }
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
    /// Score spectral recovery on a spectral image (.exr, .hdr or a folder of band images): every
    /// pixel's true spectrum rendered to its colour, recovered by the paper's method and each
    /// --method, and compared (evaluate.json, evaluate.csv, error maps, error_vs_time.svg in DIR).
    Evaluate(Box<EvaluateArgs>),
    /// Monochromatic slices of a whole image, one greyscale PNG per wavelength (slice_<λ>nm.png).
    Slices(Box<SlicesArgs>),
    /// The spectral cube of a whole image (.exr: spectral OpenEXR, .hdr: ENVI with .raw), or the
    /// spectra of a pixel or region (.csv, with --pixel or --region).
    Cube(Box<CubeArgs>),
    /// The metamer envelope of one colour: the lowest and highest value at each wavelength over
    /// every spectrum with that colour under the constraints (linear programmes, exact).
    Envelope(Box<EnvelopeArgs>),
    /// The metamer mismatch body of one colour: every colour that the spectra matching it take
    /// under a second viewing (another illuminant and/or response set), exact to a tolerance.
    MismatchBody(Box<MismatchBodyArgs>),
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

/// The flags of `mismatch-body`.
#[derive(Debug, Args)]
pub struct MismatchBodyArgs {
    /// The colour under the first viewing (the settings' response and mode), one value per channel.
    #[arg(long, value_name = "R,G,B", allow_hyphen_values = true)]
    pub rgb: String,
    /// The problem (only the response, constraints, mode and grid matter here).
    #[command(flatten)]
    pub solve: SolverFlags,
    /// What the --rgb numbers are: a target in the response space, or an sRGB pixel to map into it.
    #[arg(long, value_enum, default_value_t = RgbSpace::Target)]
    pub rgb_space: RgbSpace,
    /// The second viewing's illuminant (reflectance mode): a built-in name or a CSV file.
    #[arg(long, value_name = "NAME|FILE.csv")]
    pub second_illuminant: Option<String>,
    /// The second viewing's response set (default: the first's): a built-in name or a CSV file.
    #[arg(long, value_name = "NAME|FILE.csv")]
    pub second_response: Option<String>,
    /// The most support programmes (directions) to solve before stopping the refinement.
    #[arg(long, value_name = "N", default_value_t = metamer::core::metamers::body::DEFAULT_DIRECTIONS)]
    pub directions: usize,
    /// A facet is final when no metamer lies beyond it by more than this fraction of the body's size.
    #[arg(long, value_name = "T", allow_hyphen_values = true, default_value_t = metamer::core::metamers::body::DEFAULT_TOLERANCE)]
    pub tolerance: f64,
    /// A further viewing whose colour is fixed as well, e.g. the target under D65 *and* under A,
    /// seen under F11: its illuminant (reflectance mode), a built-in name or a CSV file. Repeat it
    /// once per --also-rgb, or leave it out to keep the settings' illuminant.
    #[arg(long, value_name = "NAME|FILE.csv")]
    pub also_illuminant: Vec<String>,
    /// A further viewing's response set (default: the first's). Repeat it once per --also-rgb, or
    /// leave it out.
    #[arg(long, value_name = "NAME|FILE.csv")]
    pub also_response: Vec<String>,
    /// The colour fixed under each further viewing, in that viewing's response space (repeatable;
    /// the k-th goes with the k-th --also-illuminant / --also-response).
    #[arg(long, value_name = "R,G,B", allow_hyphen_values = true)]
    pub also_rgb: Vec<String>,
    /// The object-colour solid of the second viewing instead (every colour any allowed spectrum has
    /// there, no colour fixed); --rgb is then only checked.
    #[arg(long)]
    pub solid: bool,
    /// The output: json (the contract's object), ply or obj (the mesh alone).
    #[arg(long, value_enum, default_value_t = MeshFormat::Json)]
    pub format: MeshFormat,
}

/// The output formats of `mismatch-body`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MeshFormat {
    /// The contract's JSON object (vertices, faces, spectra, volume, …).
    Json,
    /// An ASCII PLY mesh.
    Ply,
    /// A Wavefront OBJ mesh.
    Obj,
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
    /// The problem and the solver.
    #[command(flatten)]
    pub solve: SolverFlags,
}

/// The flags of `evaluate`.
#[derive(Debug, Args)]
pub struct EvaluateArgs {
    /// The spectral image: FILE.exr (spectral OpenEXR, Fichet et al. 2021), FILE.hdr (ENVI) or a
    /// folder of single-band images named …_<wavelength>.png (the CAVE layout).
    #[arg(long, value_name = "CUBE")]
    pub image: PathBuf,
    /// Reference methods to score beside the paper's, comma-separated or repeated (`metamer
    /// curves` lists them).
    #[arg(long = "method", value_name = "NAME", value_delimiter = ',')]
    pub methods: Vec<String>,
    /// The second light of the `de2000_second_light` column (a built-in illuminant or a CSV).
    #[arg(long, value_name = "NAME", default_value = "f11")]
    pub second_light: String,
    /// The wavelengths of a folder's band images, nm, one per band in name order (for names
    /// that number the bands, as CAVE's do).
    #[arg(
        long,
        value_name = "NM,NM,...",
        value_delimiter = ',',
        conflicts_with = "band_grid"
    )]
    pub band_wavelengths: Option<Vec<f64>>,
    /// The same as START,END,STEP (CAVE: 400,700,10).
    #[arg(long, value_name = "START,END,STEP", value_parser = parse_grid)]
    pub band_grid: Option<WavelengthGrid>,
    /// The folder to write into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The problem and the solver of the paper's method (defaults: reflectance:d65 and box:0,1
    /// for a reflectance cube, emission and nonneg for an emission cube).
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
    #[arg(long, value_name = "X,Y", conflicts_with = "region", value_parser = parse_pixel)]
    pub pixel: Option<(usize, usize)>,
    /// Only this rectangle, to a CSV with one column per pixel.
    #[arg(long, value_name = "X,Y,W,H", value_parser = parse_rect)]
    pub region: Option<PixelRect>,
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

impl RgbSpace {
    /// The core's name for the same choice.
    pub fn input(self) -> metamer::core::spectra::colour_input::ColourInput {
        use metamer::core::spectra::colour_input::ColourInput;
        match self {
            Self::Target => ColourInput::Target,
            Self::LinearSrgb => ColourInput::LinearSrgb,
            Self::Srgb => ColourInput::Srgb,
        }
    }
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
    /// A constraint; repeat to chain them in order (none, nonneg, box:LO,HI, slope:D, smooth:S,
    /// band:LO,HI). Default: nonneg for reconstruct and envelope, box:0,1 for slices and cube.
    #[arg(long = "constraint", value_name = "SPEC")]
    pub constraints: Vec<String>,
    /// emission, or reflectance:ILLUMINANT (d65, a, e, f2, f7, f11 or a CSV file). Default:
    /// emission for reconstruct and envelope, reflectance:d65 for slices and cube (a photo's
    /// pixels are surfaces under daylight, as in the explorer).
    #[arg(long, value_name = "MODE")]
    pub mode: Option<String>,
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
    #[arg(long, value_name = "NAME", default_value = "cycle", value_parser = parse_solver)]
    pub solver: SolverKind,
    /// The channel order: cyclic (the paper's) or largest-residual.
    #[arg(long, value_name = "ORDER", default_value = "cyclic", value_parser = parse_order)]
    pub order: ChannelOrder,
    /// The wavelength grid START,END,STEP in nm.
    #[arg(long, value_name = "START,END,STEP", default_value = "380,780,5", value_parser = parse_grid)]
    pub grid: WavelengthGrid,
    /// Use the basis's biorthogonal dual Base′ (∫Base′_j·c_i = δ_ij): each step zeroes its channel
    /// without disturbing the others, which cures a cycle that diverges (e.g. --basis glassner).
    #[arg(long)]
    pub dual_basis: bool,
    /// Keep the cycle's own spectrum when it stalls on a reachable colour or cannot reach one
    /// (by default bounded least squares finishes it, and `spectrum_from` says so).
    #[arg(long)]
    pub no_fallback: bool,
    /// Which ȳ sets reflectance mode's scale k = 1/∫I·ȳ (white has Y = 1): auto (an observer's
    /// own ȳ for a set labelled x_bar,y_bar,z_bar, CIE 1931's for any other set), cie1931, or
    /// channel:NAME (a channel of the response set, by label or 0-based index: a camera whose
    /// white should read 1 on it). The JSON `settings` record the rule resolved.
    #[arg(long, value_name = "RULE", default_value = "auto")]
    pub luminance: String,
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
    /// A file of targets, solved in parallel: a CSV, one `r,g,b` row each (optional header line,
    /// `#` comments), or a NumPy `.npy` array of shape (N, 3) (float64 or float32).
    #[arg(long, value_name = "FILE")]
    pub rgb_file: Option<PathBuf>,
    /// Write the results to FILE instead of standard output, in the format its extension names:
    /// `.npz` (every field as NumPy arrays: the format for large batches), `.npy` (the spectra
    /// alone, N × L), `.json`/`.jsonl` (the JSON lines) or `.csv`. Written whole or not at all.
    #[arg(long, value_name = "FILE", conflicts_with = "format")]
    pub out: Option<PathBuf>,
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
    /// Also this colour under a second viewing: one spectrum with --rgb under the settings'
    /// viewing and this under the second (a 6-channel target solved by the cycle; a pair no
    /// allowed spectrum has reads `infeasible` with its distance). The --rgb-space reading applies
    /// to --rgb only: this is a colour in the second viewing's response space.
    #[arg(
        long,
        value_name = "R,G,B",
        allow_hyphen_values = true,
        requires = "rgb",
        conflicts_with_all = ["rgb_file", "method", "out"]
    )]
    pub second_rgb: Option<String>,
    /// The second viewing's illuminant (reflectance mode): a built-in name or a CSV file.
    #[arg(long, value_name = "NAME|FILE.csv", requires = "second_rgb")]
    pub second_illuminant: Option<String>,
    /// The second viewing's response set (default: the first's).
    #[arg(long, value_name = "NAME|FILE.csv", requires = "second_rgb")]
    pub second_response: Option<String>,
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

/// The subcommands' names, as clap knows them (for messages that list them).
pub fn subcommand_names() -> Vec<String> {
    use clap::CommandFactory;
    Cli::command()
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .collect()
}

/// The subcommands with their one-line descriptions, as clap knows them (for `metamer curves`).
pub fn subcommand_summaries() -> Vec<(String, String)> {
    use clap::CommandFactory;
    Cli::command()
        .get_subcommands()
        .map(|c| {
            let about = c.get_about().map(|a| a.to_string()).unwrap_or_default();
            let first = about
                .split(". ")
                .next()
                .unwrap_or_default()
                .trim_end_matches('.');
            (c.get_name().to_string(), first.to_string())
        })
        .collect()
}

/// The views the explorer can start on (`--view`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum View {
    /// The picked pixel's spectrum and its convergence.
    Explore,
    /// Monochromatic slices of the image.
    Slices,
    /// The reference methods on the picked colour.
    Compare,
    /// Metamer mismatch under a second illuminant and observer.
    Mismatch,
    /// The xy chromaticity diagram.
    Xy,
    /// A and B side by side.
    Ab,
    /// The pick's metamer mismatch body in 3-D.
    Body,
    /// A spectral image's error against its truth, per pixel.
    ErrorMap,
}

/// Whole numbers separated by commas, exactly `n` of them (clap names the flag in its message).
fn parse_numbers(text: &str, n: usize) -> Result<Vec<usize>, String> {
    let v: Vec<usize> = text
        .split(',')
        .map(|p| p.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected {n} whole numbers separated by commas"))?;
    if v.len() != n {
        return Err(format!("expected {n} numbers, found {}", v.len()));
    }
    Ok(v)
}

/// `X,Y`: a pixel.
pub fn parse_pixel(text: &str) -> Result<(usize, usize), String> {
    let v = parse_numbers(text, 2)?;
    Ok((v[0], v[1]))
}

/// `X,Y,W,H`: a rectangle of pixels.
pub fn parse_rect(text: &str) -> Result<PixelRect, String> {
    let v = parse_numbers(text, 4)?;
    Ok(PixelRect {
        x: v[0],
        y: v[1],
        width: v[2],
        height: v[3],
    })
}

/// `START,END,STEP` in nm: a uniform wavelength grid.
pub fn parse_grid(spec: &str) -> Result<WavelengthGrid, String> {
    let bad = || format!("`{spec}` is not START,END,STEP in nm");
    let parts: Vec<f64> = spec
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    match parts.as_slice() {
        [start, end, step] => {
            WavelengthGrid::from_range(*start, *end, *step).map_err(|e| e.to_string())
        }
        _ => Err(bad()),
    }
}

/// A solver by name (`metamer curves` lists them).
fn parse_solver(name: &str) -> Result<SolverKind, String> {
    SolverKind::parse(name).map_err(|e| e.to_string())
}

/// A channel order by name.
fn parse_order(name: &str) -> Result<ChannelOrder, String> {
    ChannelOrder::parse(name).map_err(|e| e.to_string())
}
