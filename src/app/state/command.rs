//! What the panels ask for. A panel never changes shared state in the middle of a frame: it emits a
//! [`Command`], and [`crate::app::explorer::Explorer`] applies all of them in one place between frames.

use crate::core::image::pixel::PixelRect;
use std::path::PathBuf;

/// A request from the UI.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Open the native file dialog to choose an image.
    OpenDialog,
    /// Load the image at this path (dialog, drag-and-drop or command line).
    LoadImage(PathBuf),
    /// Go back to the built-in scene.
    LoadBuiltin,
    /// Pick one pixel and watch its reconstruction converge.
    Pick {
        /// The pixel's column.
        x: usize,
        /// The pixel's row.
        y: usize,
    },
    /// Solve every pixel of a rectangle.
    SelectRegion(PixelRect),
    /// A setting changed: rebuild the problem and re-run what is shown.
    SettingsChanged,
    /// Play the live run.
    Play,
    /// Pause it.
    Pause,
    /// One step of it.
    Step,
    /// Start it again from S = 0.
    Reset,
    /// The speed of play changed (steps per second; infinity for as fast as possible).
    Speed(f64),
    /// Stop solving the region.
    CancelRegion,
    /// Stop computing the slices.
    CancelSlices,
    /// Stop the method comparison.
    CancelCompare,
    /// Solve for the metamer whose colour under the second viewing is this point of the mismatch body.
    BodyPoint([f64; 3]),
    /// Ask for a path (native dialog), then export there.
    Export(crate::app::state::features::ExportKind),
    /// Export to this path.
    ExportTo(crate::app::state::features::ExportKind, PathBuf),
    /// Stop the export (nothing is left half-written).
    CancelExport,
    /// Ask for a path (native dialog), then save the plot there ("svg" or "png").
    ExportPlot(Box<crate::core::figure::data::Figure>, &'static str),
    /// Save the plot to this path (the format from its extension: .svg or .png).
    ExportPlotTo(Box<crate::core::figure::data::Figure>, PathBuf),
    /// Keep the current pick's spectrum and settings as A.
    PinA,
    /// Forget A.
    ClearA,
    /// Restore A's settings and pick A's pixel.
    RestoreA,
    /// Switch the settings to reflectance mode (the mismatch view's relit row needs it).
    UseReflectance,
    /// Ask for a path, then save the session there.
    SaveSession,
    /// Save the session (JSON) to this path.
    SaveSessionTo(PathBuf),
    /// Ask for a session file, then open it.
    OpenSession,
    /// Open this session file: its image, then its settings, view, selection and A.
    LoadSession(PathBuf),
    /// Apply a checked session file to the image now loaded.
    RestoreSession(Box<crate::app::state::session_file::SessionFile>),
    /// Use the path typed in the prompt shown when no file dialog could open.
    SubmitTypedPath,
    /// Close that prompt.
    CloseTypedPath,
    /// A file dialog could not open (e.g. a CSV field's "…"); say why.
    DialogUnavailable(String),
}
