//! The "Compare" view: the picked pixel's spectrum from every reference method, overlaid, with
//! each method's ΔE00, its spectral RMSE where the built-in scene knows the truth, and its time.
//! All methods work in the same frame (reflectance under D65, linear sRGB), whatever the settings
//! panel says, so that they answer the same question; the paper's method at the panel's own
//! settings joins them as `paper-settings` when those settings are in that frame and are not one
//! of the presets. The comparison comes from the session.

use crate::app::state::command::Command;
use crate::app::state::features::Shown;
use crate::app::state::session::Session;
use crate::app::views::figure_plot::rgb;
use crate::app::views::palette::{method_colour, TRUTH};
use crate::core::figure::data::{Figure, Series};
use egui::Color32;

/// A time in the most readable unit.
fn time_text(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.2} µs", s * 1e6)
    } else {
        format!("{:.2} ms", s * 1e3)
    }
}

/// The view: a header, progress while the methods are prepared, the plot and the table.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, cancel: &mut bool, out: &mut Vec<Command>) {
    ui.horizontal(|ui| {
        ui.strong("Compare methods");
        ui.weak("(click a legend entry to hide its curve)");
    });
    let state = &session.compare;
    for job in [
        state
            .prepare_job
            .as_ref()
            .map(|j| (j.label.clone(), j.progress())),
        state.job.as_ref().map(|j| (j.label.clone(), j.progress())),
    ]
    .into_iter()
    .flatten()
    {
        ui.horizontal(|ui| {
            ui.add(
                egui::ProgressBar::new(job.1)
                    .desired_width(200.0)
                    .text(format!("{} {:.0} %", job.0, 100.0 * job.1)),
            );
            if ui
                .button("Cancel")
                .on_hover_text("Stop (the Jakob table is built once, then cached on disk)")
                .clicked()
            {
                *cancel = true;
            }
        });
    }
    let Some(shown) = &state.shown else {
        if !state.busy() {
            ui.label("Pick a pixel on the image to compare every method on its colour.");
        }
        return;
    };
    let c = &shown.comparison;
    header_ui(ui, shown, &state.failures);
    // A grid row is as tall as its tallest widget plus the spacing between rows; the header and
    // a spare row keep the last method in view (the table scrolls when space runs out).
    let row_h = ui
        .spacing()
        .interact_size
        .y
        .max(ui.text_style_height(&egui::TextStyle::Body))
        + ui.spacing().item_spacing.y;
    let table_h = (c.rows.len() as f32 + 2.5) * row_h;
    let plot_h = (ui.available_height() - table_h).max(160.0);
    let fig = figure(c);
    crate::app::views::figure_plot::export_menu(ui, &fig, out);
    crate::app::views::figure_plot::spectra_plot("compare", &fig, 4)
        .height(plot_h)
        .include_y(1.0)
        .show(ui, |plot| crate::app::views::figure_plot::draw(plot, &fig));
    table_ui(ui, c);
}

/// The methods' spectra (and the truth) as a figure: drawn, and saved by "💾 plot".
pub fn figure(c: &crate::core::methods::compare::Comparison) -> Figure {
    let pts = |v: &[f64]| -> Vec<[f64; 2]> {
        c.wavelengths_nm
            .iter()
            .zip(v)
            .map(|(x, y)| [*x, *y])
            .collect()
    };
    let mut fig = Figure::new("Compare methods", "wavelength (nm)", "reflectance");
    if let Some(t) = &c.truth {
        fig = fig.with(
            Series::line("truth", rgb(TRUTH), pts(t))
                .width(2.5)
                .dashed(),
        );
    }
    for row in &c.rows {
        fig = fig.with(Series::line(
            row.method.clone(),
            rgb(method_colour(&row.method)),
            pts(&row.values),
        ));
    }
    fig
}

fn header_ui(ui: &mut egui::Ui, shown: &Shown, failures: &[(String, String)]) {
    let [r, g, b] = shown.comparison.rgb.0;
    ui.horizontal_wrapped(|ui| {
        let (x, y) = shown.pixel;
        ui.label(format!("pixel ({x}, {y})"));
        ui.label(format!("linear sRGB ({r:.4}, {g:.4}, {b:.4})"))
            .on_hover_text("Every method reconstructs a reflectance under D65 whose colour is this pixel (linear sRGB, CIE 1931 2°), whatever the settings panel's mode");
        match &shown.truth_name {
            Some(name) => ui.label(format!("truth: {name}")),
            None => ui.weak("no truth here (RMSE needs a reflectance patch of the built-in scene or a reflectance spectral image)"),
        };
    });
    if let Some(note) = &shown.settings_note {
        ui.weak(note);
    }
    for (name, why) in failures {
        ui.colored_label(Color32::LIGHT_RED, format!("{name}: {why}"));
    }
}

fn table_ui(ui: &mut egui::Ui, c: &crate::core::methods::compare::Comparison) {
    egui::ScrollArea::vertical().id_salt("compare_table").show(ui, |ui| {
        egui::Grid::new("compare_rows").striped(true).show(ui, |ui| {
            ui.strong("method");
            ui.strong("ΔE00").on_hover_text("CIEDE2000 between the pixel and the colour of the method's spectrum under D65");
            ui.strong("RMSE").on_hover_text("Root-mean-square difference from the true reflectance, over 380–780 nm");
            ui.strong("time").on_hover_text("Median of 5 runs of one recovery, on the UI's worker thread");
            ui.strong("range").on_hover_text("The smallest and largest value of the spectrum: a reflectance lies in [0, 1]");
            ui.strong("status");
            ui.end_row();
            for row in &c.rows {
                ui.colored_label(method_colour(&row.method), &row.method).on_hover_text(if row.settings.is_empty() {
                    "no parameters".to_string()
                } else {
                    row.settings.clone()
                });
                ui.monospace(format!("{:.2e}", row.de2000));
                ui.monospace(row.rmse.map_or("—".to_string(), |e| format!("{e:.4}")));
                ui.monospace(time_text(row.time_s));
                let (lo, hi) = row.range;
                let out = lo < -1e-9 || hi > 1.0 + 1e-9;
                let text = format!("{lo:.3} … {hi:.3}");
                if out {
                    ui.colored_label(Color32::from_rgb(255, 170, 60), text)
                        .on_hover_text("Leaves [0, 1]: not a physical reflectance");
                } else {
                    ui.monospace(text);
                }
                if !row.iterative {
                    ui.weak("closed form").on_hover_text(
                        "A closed-form method: it does not iterate toward an accuracy, so it has \
                         no convergence; its error is its ΔE00",
                    );
                } else if row.converged {
                    ui.label("converged");
                } else {
                    ui.colored_label(Color32::from_rgb(255, 170, 60), "not converged")
                        .on_hover_text("The method stopped short of its accuracy (a step cap, a stall, or an unreachable colour)");
                }
                ui.end_row();
            }
        });
    });
}
