//! Exports from the explorer: slice PNGs, spectral cubes (EXR, ENVI) and the selection's spectra
//! (CSV), each one background job at a time with progress and cancel, through the same core calls
//! as `metamer slices` and `metamer cube` (so a file from the explorer is the file the CLI writes
//! for the same settings).
//!
//! A button asks for a path ([`Command::Export`] opens the native dialog, or the typed-path
//! prompt of [`crate::app::state::dialogs`] when none can open) and then sends
//! [`Command::ExportTo`] with it; the UI tests send that second command directly.

use crate::app::jobs::job::{Exec, Job};
use crate::app::state::command::Command;
use crate::app::state::features::ExportKind;
use crate::app::state::session::{Selection, Session};
use crate::core::error::Error;
use crate::core::export::cube_export::{export_cube, region_spectra, write_spectra_csv};
use crate::core::export::slice_png::{write_slice_pngs, Depth};
use crate::core::image::pixel::PixelRect;
use std::path::PathBuf;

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
                    // The same status counts as `metamer slices` prints for these settings.
                    Ok(format!(
                        "wrote {} slice PNGs to {} (white = {:.4}): {} pixels, {}",
                        done.files.len(),
                        path.display(),
                        done.white,
                        done.counts.total(),
                        done.counts.summary()
                    ))
                }
                ExportKind::CubeExr | ExportKind::CubeEnvi => {
                    let done = export_cube(&setup, &image, &path, c)?;
                    Ok(format!(
                        "wrote {}: {} pixels, {}",
                        path.display(),
                        done.counts.total(),
                        done.counts.summary()
                    ))
                }
                ExportKind::SelectionCsv => {
                    let rect = rect.expect("checked above");
                    let (columns, counts) = region_spectra(&setup, &image, rect, c)?;
                    write_spectra_csv(&path, &setup.settings.grid.wavelengths_nm(), &columns)?;
                    Ok(format!(
                        "wrote {} spectra to {}: {}{}",
                        columns.len(),
                        path.display(),
                        counts.summary(),
                        invalid_note(counts.invalid)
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
