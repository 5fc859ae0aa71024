//! The egui explorer (feature `gui`). It draws state and sends work to background jobs; it never
//! runs a long computation on the UI thread. One file per panel or view:
//!
//! - [`explorer`]: composes the panels and applies their [`command::Command`]s between frames;
//! - [`session`]: the one owner of the data; [`choices`]: the settings as chosen;
//! - [`image_view`], [`spectrum_view`], [`convergence_view`], [`slices_view`], [`settings_panel`],
//!   [`status_bar`]: the panels;
//! - [`live_run`]: the step-by-step run in the background; [`job`]: other background work;
//!   [`compare_jobs`], [`export_jobs`]: the comparison and the file exports as jobs;
//! - [`envelope_jobs`], [`mismatch_jobs`]: the metamer envelope and the mismatch swatches as jobs;
//!   [`mismatch_view`], [`chromaticity_view`], [`ab_view`]: the views of the metamer set;
//! - [`figure_plot`]: every plot drawn from a core figure, which [`plot_png`] and
//!   `core::figure::svg_file` save; [`session_file`]: sessions as JSON;
//! - [`screenshot`]: `--screenshot FILE`.

pub mod ab_view;
pub mod choices;
pub mod chromaticity_view;
pub mod command;
pub mod compare_jobs;
pub mod compare_view;
pub mod convergence_view;
pub mod envelope_jobs;
pub mod explorer;
pub mod export_jobs;
pub mod figure_plot;
pub mod image_view;
pub mod job;
pub mod live_run;
pub mod mismatch_jobs;
pub mod mismatch_view;
pub mod plot_png;
pub mod screenshot;
pub mod session;
pub mod session_file;
pub mod settings_panel;
pub mod slices_view;
pub mod spectrum_view;
pub mod status_bar;

pub use explorer::{Explorer, StartOptions};

/// Opens the explorer window and runs until it is closed.
pub fn run(start: StartOptions) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Metamer")
            .with_inner_size([1440.0, 900.0])
            .with_min_inner_size([960.0, 640.0])
            .with_drag_and_drop(true),
        // A screenshot run must not read or overwrite the user's saved settings.
        persist_window: start.screenshot.is_none(),
        ..Default::default()
    };
    let screenshot = start.screenshot.is_some();
    eframe::run_native(
        "metamer",
        options,
        Box::new(move |cc| {
            let saved = if screenshot {
                Default::default()
            } else {
                cc.storage
                    .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
                    .unwrap_or_default()
            };
            Ok(Box::new(Explorer::new(
                &cc.egui_ctx,
                saved,
                job::Exec::Threads,
                start,
            )))
        }),
    )
}
