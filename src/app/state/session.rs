//! The one owner of the explorer's data: image, truth, settings, selection, results and jobs.
//! Panels borrow from it; only [`crate::app::explorer::Explorer::apply`] changes it, between frames.

use crate::app::jobs::job::Job;
use crate::app::jobs::live_run::LiveRun;
use crate::app::state::choices::Choices;
use crate::app::state::features::CompareState;
use crate::core::error::ImageError;
use crate::core::image::linear::LinearImage;
use crate::core::image::pixel::PixelRect;
use crate::core::image::region::RegionResult;
use crate::core::image::scene::Scene;
use crate::core::image::slices::Slices;
use crate::core::image::spectral_cube::SpectralCube;
use crate::core::solve::control::Cancelled;
use crate::core::solve::reconstruct::Setup;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The views of the central area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Tab {
    /// Image, pick, spectrum and convergence.
    Explore,
    /// Monochromatic slices (the paper's Fig. 2).
    Slices,
    /// Every reference method on the picked pixel.
    Compare,
    /// The pick's metamers under a second illuminant and a second observer.
    Mismatch,
    /// The CIE 1931 xy diagram: locus, gamut, picks, the region's cloud.
    Chromaticity,
    /// Two picks, or two settings for one pick, side by side.
    AB,
    /// The pick's metamer mismatch body under the second viewing, in 3-D.
    Body,
    /// A spectral image's error against its truth, pixel by pixel.
    ErrorMap,
}

/// How the region's spread is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Spread {
    /// Minimum to maximum per wavelength.
    MinMax,
    /// Mean ± one standard deviation.
    Sigma,
}

/// View options that persist between runs (fields missing from an older file take their defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ViewOptions {
    /// The central view.
    pub tab: Tab,
    /// Live-run speed in steps per second (infinity: as fast as possible).
    pub speed: f64,
    /// Overlay the response curves on the spectrum plot.
    pub show_response: bool,
    /// Overlay the true spectrum where the scene has one.
    pub show_truth: bool,
    /// Overlay the last correction k·Base_c.
    pub show_correction: bool,
    /// The convergence plot's x axis: time (true) or step.
    pub time_axis: bool,
    /// The region's band.
    pub spread: Spread,
    /// The wavelengths of the slice grid, nm.
    pub slice_wavelengths: Vec<f64>,
    /// The wavelength of the large slice, nm.
    pub slice_wavelength: f64,
    /// Tint slices with the wavelength's colour (else grey).
    pub slice_tint: bool,
    /// Shade the pick's metamer envelope behind its spectrum.
    pub show_envelope: bool,
    /// The envelope's window width, nm (0: single samples).
    pub envelope_window_nm: f64,
    /// The mismatch view's second illuminant (a built-in name or a CSV path).
    pub mismatch_illuminant: String,
    /// The mismatch view's second observer or camera (a built-in response name or a CSV path).
    pub mismatch_observer: String,
    /// The wavelength whose envelope extremes the mismatch view shows (None: the widest).
    pub mismatch_wavelength: Option<f64>,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            tab: Tab::Explore,
            speed: 30.0,
            show_response: false,
            show_truth: true,
            show_correction: true,
            time_axis: false,
            spread: Spread::MinMax,
            slice_wavelengths: (0..7).map(|i| 400.0 + 50.0 * i as f64).collect(),
            slice_wavelength: 550.0,
            slice_tint: true,
            show_envelope: true,
            envelope_window_nm: 0.0,
            mismatch_illuminant: "f11".into(),
            mismatch_observer: "sigma-sd-merrill".into(),
            mismatch_wavelength: None,
        }
    }
}

/// What is saved between runs (eframe persistence).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Saved {
    /// The settings.
    pub choices: Choices,
    /// The view options.
    pub view: ViewOptions,
}

/// What is selected on the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selection {
    /// Nothing.
    None,
    /// One pixel.
    Pixel {
        /// The pixel's column.
        x: usize,
        /// The pixel's row.
        y: usize,
    },
    /// A rectangle.
    Region(PixelRect),
}

/// Slices for one (settings, image, wavelengths) key: a preview, then full resolution.
#[derive(Default)]
pub struct SliceCache {
    /// What the slices were computed for: (settings generation, image generation, wavelengths).
    pub key: Option<(u64, u64, Vec<f64>)>,
    /// The best slices so far (a preview until the full resolution arrives).
    pub slices: Option<Arc<Slices>>,
    /// Bumped whenever `slices` changes (for texture caching).
    pub generation: u64,
    /// The computation under way.
    pub job: Option<Job<Result<Slices, Cancelled>>>,
    /// The stride of the job under way.
    pub job_stride: usize,
    /// True when the job under way is the quick preview (then the view's resolution follows).
    pub job_preview: bool,
}

/// A message in the status bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    /// The text.
    pub text: String,
    /// True for errors.
    pub error: bool,
}

/// A spectral image's picture drawn again, with its display form.
pub type DrawnPicture = (LinearImage, egui::ColorImage);

/// An image read in the background: the image, its display form, the file it came from and, for
/// a spectral image, its cube (the truth).
pub type LoadedImage = (
    LinearImage,
    egui::ColorImage,
    std::path::PathBuf,
    Option<Arc<SpectralCube>>,
);

/// Everything the explorer shows.
pub struct Session {
    /// Settings and view options (saved).
    pub saved: Saved,
    /// The image.
    pub image: Arc<LinearImage>,
    /// Its display form (8-bit sRGB, downsampled if larger than a texture may be), made off the UI thread.
    pub display: Arc<egui::ColorImage>,
    /// Bumped whenever `image` changes.
    pub image_generation: u64,
    /// The file the image came from (`None`: the built-in scene).
    pub image_path: Option<std::path::PathBuf>,
    /// The truth behind the image, when it is the built-in scene.
    pub scene: Option<Arc<Scene>>,
    /// The truth behind the image, when it is a spectral image (its picture is `image`).
    pub cube: Option<Arc<SpectralCube>>,
    /// The spectral image drawn again for new settings: (settings generation, job).
    pub cube_redraw: Option<(u64, Job<Result<DrawnPicture, String>>)>,
    /// What the spectral image's picture was drawn for ([`picture_key`]).
    pub cube_drawn_for: Option<String>,
    /// The error map of the spectral image, and the job computing it.
    pub error_map: crate::app::state::error_map_state::ErrorMapState,
    /// The problem the settings build, or why they build none.
    pub setup: Result<Arc<Setup>, String>,
    /// Bumped whenever `setup` changes.
    pub settings_generation: u64,
    /// The selection.
    pub selection: Selection,
    /// The live run of the picked pixel.
    pub live: Option<LiveRun>,
    /// The solved region.
    pub region: Option<Arc<RegionResult>>,
    /// Bumped whenever `region` changes.
    pub region_generation: u64,
    /// The region being solved.
    pub region_job: Option<Job<Result<RegionResult, Cancelled>>>,
    /// The grid of slices at the chosen wavelengths.
    pub slices: SliceCache,
    /// The large slice at the slider's wavelength.
    pub slice_single: SliceCache,
    /// The "Compare" view's methods and result.
    pub compare: CompareState,
    /// The export under way.
    pub export: crate::app::state::features::ExportState,
    /// The pick's metamer envelope.
    pub envelope: crate::app::state::features::EnvelopeState,
    /// The mismatch view's swatches.
    pub mismatch: crate::app::state::features::MismatchState,
    /// The mismatch body view's body and its picked metamer.
    pub body: crate::app::state::body_state::BodyState,
    /// Spectrum A of the A/B view.
    pub pinned: Option<Arc<crate::app::state::features::Pinned>>,
    /// A being solved again from a session file.
    pub pin_job: Option<Job<Result<crate::app::state::features::Pinned, String>>>,
    /// A plot being written to a file.
    pub plot_export: Option<Job<Result<std::path::PathBuf, String>>>,
    /// An image being loaded, with its display form.
    pub load_job: Option<Job<Result<LoadedImage, ImageError>>>,
    /// The latest message.
    pub notice: Option<Notice>,
    /// The pick solved at once, in the background, while the live run animates toward the same
    /// answer: the views that need the converged spectrum (A/B, Mismatch, pinning) use it
    /// without waiting for the animation. `None` until solved, and for the `newton` solver
    /// (whose live run is already one solve).
    pub answer: Option<Arc<crate::core::solve::Solution>>,
    /// That solve, while it runs.
    pub answer_job: Option<crate::app::jobs::job::Job<Option<crate::core::solve::Solution>>>,
    /// The typed path asked for when no file dialog could open.
    pub path_prompt: Option<crate::app::state::dialogs::PathPrompt>,
}

impl Session {
    /// A session on the built-in scene with `saved` settings.
    pub fn new(saved: Saved) -> Self {
        let scene = Arc::new(Scene::builtin());
        let setup = saved
            .choices
            .to_settings()
            .prepare()
            .map(Arc::new)
            .map_err(|e| e.to_string());
        let display = Arc::new(crate::app::state::display::display_image(
            &scene.image,
            2048,
        ));
        Self {
            saved,
            display,
            image: Arc::new(scene.image.clone()),
            image_generation: 1,
            image_path: None,
            scene: Some(scene),
            cube: None,
            cube_redraw: None,
            cube_drawn_for: None,
            error_map: Default::default(),
            setup,
            settings_generation: 1,
            selection: Selection::None,
            live: None,
            region: None,
            region_generation: 0,
            region_job: None,
            slices: SliceCache::default(),
            slice_single: SliceCache::default(),
            compare: CompareState::default(),
            export: Default::default(),
            envelope: Default::default(),
            mismatch: Default::default(),
            body: Default::default(),
            pinned: None,
            pin_job: None,
            plot_export: None,
            load_job: None,
            notice: None,
            answer: None,
            answer_job: None,
            path_prompt: None,
        }
    }

    /// Shows an error in the status bar.
    pub fn error(&mut self, text: impl Into<String>) {
        self.notice = Some(Notice {
            text: text.into(),
            error: true,
        });
    }

    /// Shows a message in the status bar.
    pub fn info(&mut self, text: impl Into<String>) {
        self.notice = Some(Notice {
            text: text.into(),
            error: false,
        });
    }

    /// True while any background work is under way.
    pub fn busy(&self) -> bool {
        self.region_job.is_some()
            || self.slices.job.is_some()
            || self.slice_single.job.is_some()
            || self.load_job.is_some()
            || self.compare.busy()
            || self.export.busy()
            || self.envelope.job.is_some()
            || self.mismatch.job.is_some()
            || self.body.busy()
            || self.plot_export.is_some()
            || self.pin_job.is_some()
            || self.error_map.job.is_some()
            || self.cube_redraw.is_some()
            || self.live.as_ref().is_some_and(|l| l.state.playing)
    }
}

/// What a spectral image's picture depends on: the response set, the mode and illuminant, the
/// grid and the luminance rule (not the basis, the constraints or the tolerance).
pub fn picture_key(setup: &Setup) -> String {
    let s = &setup.settings;
    format!("{:?}", (&s.response, &s.mode, s.grid, &s.luminance))
}
