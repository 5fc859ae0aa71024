//! Exports from the explorer: slice PNGs, spectral cubes (EXR, ENVI) and the selection's spectra
//! (CSV), each one background job at a time with progress and cancel, through the same core calls
//! as `metamer slices` and `metamer cube` (so a file from the explorer is the file the CLI writes
//! for the same settings).
//!
//! A button asks for a path ([`Command::Export`] opens the native dialog) and then sends
//! [`Command::ExportTo`] with it; the UI tests send that second command directly.

use super::command::Command;
use super::job::{Exec, Job};
use super::session::{Selection, Session};
use crate::core::error::Error;
use crate::core::export::cube_export::{export_cube, region_spectra, write_spectra_csv};
use crate::core::export::slice_png::{write_slice_pngs, Depth};
use crate::core::image::region::PixelRect;
use std::path::PathBuf;

/// What to export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportKind {
    /// One greyscale PNG per wavelength of the Slices view, at this depth, into a folder.
    SlicesPng { sixteen: bool },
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
            Self::CubeExr => "Every pixel's spectrum at every grid wavelength, in the spectral OpenEXR layout of Fichet et al. 2021 (channels S0.<λ>nm for emission, T.<λ>nm for reflectance, plus an RGB preview). Written block by block; never held whole in memory.",
            Self::CubeEnvi => "Every pixel's spectrum as ENVI: a .hdr text header with the wavelength list and a .raw file of float32, band-sequential (BSQ).",
            Self::SelectionCsv => "The picked pixel's spectrum, or one column per pixel of the region: wavelength_nm, then x<X>_y<Y> columns.",
        }
    }

    /// The default file name offered by the dialog.
    fn default_name(&self) -> &'static str {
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

/// Asks for a path with the native dialog, then exports there.
pub fn ask_path(kind: ExportKind) -> Option<PathBuf> {
    let (filter, ext) = match kind {
        ExportKind::SlicesPng { .. } => {
            return rfd::FileDialog::new()
                .set_file_name(kind.default_name())
                .pick_folder()
        }
        ExportKind::CubeExr => ("OpenEXR", "exr"),
        ExportKind::CubeEnvi => ("ENVI header", "hdr"),
        ExportKind::SelectionCsv => ("CSV", "csv"),
    };
    save_dialog(filter, ext, kind.default_name())
}

/// The native save dialog for one kind of file (`filter` names it, `ext` without the dot). A
/// name typed without its extension gets the one the format implies.
pub fn save_dialog(filter: &str, ext: &str, name: &str) -> Option<PathBuf> {
    let path = rfd::FileDialog::new()
        .set_file_name(name)
        .add_filter(filter, &[ext])
        .save_file()?;
    let has = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext));
    Some(if has { path } else { path.with_extension(ext) })
}

/// The rectangle the selection covers, if any.
fn selection_rect(selection: &Selection) -> Option<PixelRect> {
    match *selection {
        Selection::None => None,
        Selection::Pixel { x, y } => Some(PixelRect {
            x,
            y,
            width: 1,
            height: 1,
        }),
        Selection::Region(r) => Some(r),
    }
}

/// Starts an export of `kind` to `path`; a second export waits for the first (the button is
/// disabled), and a missing selection or setup is said at once.
pub fn start(
    session: &mut Session,
    kind: ExportKind,
    path: PathBuf,
    exec: Exec,
    ctx: &egui::Context,
) {
    if session.export.busy() {
        session.error("an export is already running: cancel it or wait");
        return;
    }
    let setup = match &session.setup {
        Ok(s) => s.clone(),
        Err(e) => {
            session.error(format!("cannot export: {e}"));
            return;
        }
    };
    let rect = selection_rect(&session.selection);
    if kind == ExportKind::SelectionCsv && rect.is_none() {
        session.error("pick a pixel or drag a region first: the CSV holds the selection's spectra");
        return;
    }
    let image = session.image.clone();
    let wavelengths = session.saved.view.slice_wavelengths.clone();
    session.export.what = format!("exporting {}", path.display());
    session.info(session.export.what.clone());
    session.export.job = Some(Job::start("export", exec, ctx, move |p| {
        p.with_control(|c| -> Result<String, Error> {
            match kind {
                ExportKind::SlicesPng { sixteen } => {
                    let depth = if sixteen {
                        Depth::Sixteen
                    } else {
                        Depth::Eight
                    };
                    let done =
                        write_slice_pngs(&setup, &image, &wavelengths, &path, depth, None, c)?;
                    Ok(format!(
                        "wrote {} slice PNGs to {} (white = {:.4}){}",
                        done.files.len(),
                        path.display(),
                        done.white,
                        invalid_note(done.counts[4])
                    ))
                }
                ExportKind::CubeExr | ExportKind::CubeEnvi => {
                    let done = export_cube(&setup, &image, &path, c)?;
                    Ok(format!(
                        "wrote {}{}",
                        path.display(),
                        invalid_note(done.counts[4])
                    ))
                }
                ExportKind::SelectionCsv => {
                    let rect = rect.expect("checked above");
                    let (columns, invalid) = region_spectra(&setup, &image, rect, c)?;
                    write_spectra_csv(&path, &setup.settings.grid.wavelengths_nm(), &columns)?;
                    Ok(format!(
                        "wrote {} spectra to {}{}",
                        columns.len(),
                        path.display(),
                        invalid_note(invalid)
                    ))
                }
            }
        })
    }));
    poll(session);
}

/// The note about pixels that could not be solved.
fn invalid_note(n: usize) -> String {
    if n == 0 {
        String::new()
    } else {
        format!("; {n} pixel(s) hold NaN or ±∞ and were written as 0 or left out")
    }
}

/// Takes a finished export and says how it went.
pub fn poll(session: &mut Session) {
    let Some(job) = session.export.job.as_mut() else {
        return;
    };
    let Some(result) = job.poll() else {
        if job.lost() {
            session.export.job = None;
            session.error("export failed: its worker stopped unexpectedly; nothing was written");
        }
        return;
    };
    session.export.job = None;
    match result {
        Ok(line) => session.info(line),
        Err(Error::Cancelled) => session.info("export cancelled: nothing was written"),
        Err(e) => session.error(format!("export failed: {e}")),
    }
}

/// The Export menu and, while one runs, its progress and a Cancel button.
pub fn ui(ui: &mut egui::Ui, session: &Session, out: &mut Vec<Command>) {
    let running = session.export.job.as_ref();
    ui.add_enabled_ui(running.is_none(), |ui| {
        ui.menu_button("💾 Export", |ui| {
            for kind in ExportKind::ALL {
                let enabled = kind != ExportKind::SelectionCsv
                    || selection_rect(&session.selection).is_some();
                if ui
                    .add_enabled(enabled, egui::Button::new(kind.label()))
                    .on_hover_text(kind.help())
                    .on_disabled_hover_text("Pick a pixel or drag a region first")
                    .clicked()
                {
                    out.push(Command::Export(kind));
                    ui.close();
                }
            }
        })
        .response
        .on_hover_text("Write slices, the spectral cube or the selection's spectra to files");
    });
    if let Some(job) = running {
        ui.add(
            egui::ProgressBar::new(job.progress())
                .desired_width(140.0)
                .show_percentage(),
        )
        .on_hover_text(session.export.what.clone());
        if ui.button("Cancel export").clicked() {
            out.push(Command::CancelExport);
        }
    }
}
