//! The state of each feature's background work: what it is of (a key), its job while one runs, and
//! its last result. The jobs that fill them are in [`crate::app::jobs`]; the views read them.

use crate::app::jobs::job::Job;
use crate::app::state::choices::Choices;
use crate::core::error::Error;
use crate::core::metamers::envelope::Envelope;
use crate::core::metamers::mismatch::ViewingRow;
use crate::core::methods::compare::{Comparison, PreparedMethods};
use crate::core::methods::{Method, Preparation};
use crate::core::solve::cycle::Status;
use crate::core::solve::reconstruct::Settings;
use crate::core::spectra::colorimetry::Xyz;
use crate::core::spectra::grid::WavelengthGrid;
use crate::core::spectra::srgb::LinearSrgb;
use std::sync::Arc;

// The Compare view ([`crate::app::jobs::compare`]).

/// What a comparison is of: (image generation, x, y, settings generation).
pub type CompareKey = (u64, usize, usize, u64);

/// A finished comparison with what it is of, so the header always describes the plot below it.
#[derive(Debug, Clone)]
pub struct Shown {
    /// The pixel compared.
    pub pixel: (usize, usize),
    /// The name of the true reflectance, where the scene has one.
    pub truth_name: Option<String>,
    /// Why the paper's method at the panel's settings is not among the rows, if it is not.
    pub settings_note: Option<String>,
    /// The rows.
    pub comparison: Comparison,
}

/// The "Compare" view's data.
pub struct CompareState {
    /// The methods to compare (all by default; tests may shorten the list).
    pub methods: Vec<Method>,
    /// Where generated tables are cached (the user's cache directory; `None`: in memory only).
    pub cache_dir: Option<std::path::PathBuf>,
    /// The methods, once prepared.
    pub prepared: Option<Arc<PreparedMethods>>,
    /// Methods that could not be prepared, with why.
    pub failures: Vec<(String, String)>,
    /// The preparation under way (`None` inside: cancelled).
    pub prepare_job: Option<Job<Result<Option<PreparedMethods>, String>>>,
    /// A preparation was cancelled or failed: not retried until the user picks again.
    pub declined: bool,
    /// The pick the latest comparison (shown or under way) is of.
    pub key: Option<CompareKey>,
    /// The comparison under way (`None` inside: cancelled).
    pub job: Option<Job<Result<Option<Shown>, String>>>,
    /// The latest finished comparison.
    pub shown: Option<Arc<Shown>>,
}

impl Default for CompareState {
    fn default() -> Self {
        Self {
            methods: Method::all(),
            cache_dir: Preparation::default_cache_dir(),
            prepared: None,
            failures: Vec::new(),
            prepare_job: None,
            declined: false,
            key: None,
            job: None,
            shown: None,
        }
    }
}

impl CompareState {
    /// True while either job runs.
    pub fn busy(&self) -> bool {
        self.prepare_job.is_some() || self.job.is_some()
    }

    /// Asks both jobs to stop.
    pub fn cancel(&self) {
        if let Some(j) = &self.prepare_job {
            j.cancel();
        }
        if let Some(j) = &self.job {
            j.cancel();
        }
    }
}

// The envelope ([`crate::app::jobs::envelope`]).

/// What an envelope is of: settings generation, target (bit patterns) and window (bit pattern).
pub type EnvelopeKey = (u64, Vec<u64>, u64);

/// The envelope shown or under way.
#[derive(Default)]
pub struct EnvelopeState {
    /// What the latest envelope (shown or under way) is of.
    pub key: Option<EnvelopeKey>,
    /// The computation under way (`Err` inside: it failed or was cancelled, with why).
    pub job: Option<Job<Result<Envelope, String>>>,
    /// The latest finished envelope.
    pub shown: Option<Arc<Envelope>>,
    /// Why there is none, when the last computation failed.
    pub error: Option<String>,
    /// Bumped whenever `shown` changes.
    pub generation: u64,
}

// Exports ([`crate::app::jobs::export`]).

/// What to export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportKind {
    /// One greyscale PNG per wavelength of the Slices view, at this depth, into a folder.
    SlicesPng {
        /// 16 bits per sample rather than 8.
        sixteen: bool,
    },
    /// The whole image's spectra as spectral OpenEXR (Fichet et al. 2021 layout).
    CubeExr,
    /// The whole image's spectra as ENVI (.hdr + .raw, float32, BSQ).
    CubeEnvi,
    /// The picked pixel's or the region's spectra, one CSV column each.
    SelectionCsv,
}

impl ExportKind {
    /// The menu label.
    pub fn label(&self) -> &'static str {
        match self {
            Self::SlicesPng { sixteen: false } => "Slices as 8-bit PNGs…",
            Self::SlicesPng { sixteen: true } => "Slices as 16-bit PNGs…",
            Self::CubeExr => "Spectral cube as OpenEXR…",
            Self::CubeEnvi => "Spectral cube as ENVI…",
            Self::SelectionCsv => "Selection's spectra as CSV…",
        }
    }

    /// The tooltip.
    pub fn help(&self) -> &'static str {
        match self {
            Self::SlicesPng { .. } => "One greyscale PNG per wavelength of the Slices view, at full resolution, into a folder. Values are S(λ) / white, linear, with a common white (the 99th percentile); the wavelength and white are in each file's text chunks.",
            Self::CubeExr => "Every pixel's spectrum at every grid wavelength, in the spectral OpenEXR layout of Fichet et al. 2021 (channels S0.<λ>nm for emission, T.<λ>nm for reflectance, plus an RGB preview, and each pixel's status code and relative residual in the channels metamer.status and metamer.relative_residual). Written block by block; never held whole in memory.",
            Self::CubeEnvi => "Every pixel's spectrum as ENVI: a .hdr text header with the wavelength list and a .raw file of float32, band-sequential (BSQ); each pixel's status code and relative residual go to the side file .status.hdr + .status.raw.",
            Self::SelectionCsv => "The picked pixel's spectrum, or one column per pixel of the region: wavelength_nm, then x<X>_y<Y> columns.",
        }
    }

    /// The default file name offered by the dialog.
    pub fn default_name(&self) -> &'static str {
        match self {
            Self::SlicesPng { .. } => "slices",
            Self::CubeExr => "cube.exr",
            Self::CubeEnvi => "cube.hdr",
            Self::SelectionCsv => "spectra.csv",
        }
    }

    /// Every kind, in menu order.
    pub const ALL: [ExportKind; 5] = [
        Self::SlicesPng { sixteen: false },
        Self::SlicesPng { sixteen: true },
        Self::CubeExr,
        Self::CubeEnvi,
        Self::SelectionCsv,
    ];
}

/// The export under way, and what it is.
#[derive(Default)]
pub struct ExportState {
    /// The running export: its result is the line to show when it ends.
    pub job: Option<Job<Result<String, Error>>>,
    /// What it writes, for the status bar.
    pub what: String,
}

impl ExportState {
    /// True while an export runs.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }
}

// The mismatch view ([`crate::app::jobs::mismatch`]).

/// The spectra of one pick that the view compares.
#[derive(Debug, Clone, PartialEq)]
pub struct Metamers {
    /// A name per spectrum (the first is the reference of every ΔE).
    pub names: Vec<String>,
    /// The spectra, on `grid`.
    pub spectra: Vec<Vec<f64>>,
    /// Their grid.
    pub grid: WavelengthGrid,
    /// The wavelength whose envelope extremes are among them, if any.
    pub extremes_at_nm: Option<f64>,
    /// Spectra that could not join, with why (e.g. methods in another frame).
    pub left_out: Vec<String>,
}

/// The swatches of [`Metamers`] under each viewing.
#[derive(Debug, Clone)]
pub struct MismatchShown {
    /// What was compared.
    pub metamers: Metamers,
    /// One row per viewing.
    pub rows: Vec<ViewingRow>,
    /// Why the relit row is missing, if it is (emission mode).
    pub relit_note: Option<String>,
}

/// The view's computation.
#[derive(Default)]
pub struct MismatchState {
    /// A hash of what the shown (or running) result is of.
    pub key: Option<u64>,
    /// The computation under way.
    pub job: Option<Job<Result<MismatchShown, String>>>,
    /// The latest result.
    pub shown: Option<Arc<MismatchShown>>,
    /// Why the latest computation failed.
    pub error: Option<String>,
}

// A of the A/B view ([`crate::app::jobs::pin`]).

/// Spectrum A: a finished reconstruction and everything it was made from.
#[derive(Debug, Clone, PartialEq)]
pub struct Pinned {
    /// The pixel.
    pub pixel: (usize, usize),
    /// The image it was picked on.
    pub image: String,
    /// The settings panel's choices.
    pub choices: Choices,
    /// The core settings they built.
    pub settings: Settings,
    /// The spectrum.
    pub values: Vec<f64>,
    /// Its colour.
    pub achieved: Vec<f64>,
    /// The target in XYZ, through A's own response space (for the xy diagram: the current
    /// settings may read colours in another space, even with another channel count).
    pub target_xyz: Xyz,
    /// The achieved colour as linear sRGB, through A's own space (its swatch).
    pub achieved_linear_srgb: LinearSrgb,
    /// How the run ended.
    pub status: Status,
    /// ‖t − achieved‖.
    pub residual: f64,
    /// Steps taken.
    pub steps: usize,
    /// Solver time, s.
    pub elapsed_s: f64,
    /// How that time was taken: a live run is driven a step at a time and records a trace point
    /// per step, so its time is not comparable with one uninterrupted solve.
    pub timed: Timing,
}

/// Where a [`Pinned`] solver time comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Timing {
    /// The convergence view's step-by-step run, with its per-step trace.
    LiveRun,
    /// One uninterrupted solve by the core (an A restored from a session).
    OneSolve,
}

impl Timing {
    /// A short label for the table.
    pub fn label(self) -> &'static str {
        match self {
            Timing::LiveRun => "live run",
            Timing::OneSolve => "one solve",
        }
    }
}

impl Pinned {
    /// One line: the pixel and the settings that matter most.
    pub fn summary(&self) -> String {
        format!(
            "({}, {}) {} {}",
            self.pixel.0,
            self.pixel.1,
            self.settings.solver,
            self.settings.constraints.join(" ")
        )
    }
}
