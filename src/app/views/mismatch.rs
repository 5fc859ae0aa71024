//! The mismatch view, the lesson on metamerism in one picture: the pick's spectra (this
//! reconstruction, A, the reference methods, the envelope's extremes) all give its colour under
//! the settings' own viewing, and the swatches show how far apart they land under a second
//! illuminant and for a second observer or camera, with CIEDE2000 against the first spectrum.

use crate::app::state::command::Command;
use crate::app::state::session::{Selection, Session};
use crate::app::views::figure_plot::rgb;
use crate::core::figure::data::{Figure, Series};
use crate::core::metamers::mismatch::Viewing;
use crate::core::spectra::builtin::{ILLUMINANTS, RESPONSES};
use crate::core::spectra::space::Mode;
use egui::{Color32, RichText};

/// Distinct line colours for the spectra (the first is the reconstruction's white).
const PALETTE: [Color32; 8] = [
    Color32::from_rgb(250, 250, 250),
    Color32::from_rgb(255, 200, 80),
    Color32::from_rgb(255, 110, 110),
    Color32::from_rgb(110, 200, 255),
    Color32::from_rgb(190, 140, 255),
    Color32::from_rgb(120, 230, 140),
    Color32::from_rgb(255, 150, 220),
    Color32::from_rgb(180, 180, 120),
];

fn colour_of(k: usize, name: &str) -> Color32 {
    if name.starts_with("envelope: lowest") {
        Color32::from_rgb(90, 140, 255)
    } else if name.starts_with("envelope: highest") {
        Color32::from_rgb(255, 120, 60)
    } else {
        PALETTE[k % PALETTE.len()]
    }
}

/// The spectra as a figure (drawn, and saved by "💾 plot").
pub fn figure(session: &Session) -> Option<Figure> {
    let shown = session.mismatch.shown.as_ref()?;
    let m = &shown.metamers;
    let wl = m.grid.wavelengths_nm();
    let mut fig = Figure::new(
        "Metamers of the pick",
        "wavelength (nm)",
        session.setup.as_ref().map_or("value", |s| {
            if s.settings.mode == "emission" {
                "spectral power"
            } else {
                "reflectance"
            }
        }),
    );
    for (k, (name, s)) in m.names.iter().zip(&m.spectra).enumerate() {
        let pts = wl.iter().zip(s).map(|(x, y)| [*x, *y]).collect();
        let line = Series::line(name.clone(), rgb(colour_of(k, name)), pts).width(if k == 0 {
            2.5
        } else {
            1.5
        });
        fig = fig.with(if name.starts_with("envelope") {
            line.dashed()
        } else {
            line
        });
    }
    if let Some(nm) = m.extremes_at_nm {
        fig = fig.with(
            Series::vline(format!("extremes at {nm} nm"), [150, 150, 150], nm)
                .dashed()
                .hidden_from_legend(),
        );
    }
    Some(fig)
}

fn controls(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    let reflectance = session
        .setup
        .as_ref()
        .is_ok_and(|s| s.settings.mode != "emission");
    let view = &mut session.saved.view;
    egui::Grid::new("mismatch_controls").num_columns(2).show(ui, |ui| {
        ui.label("Second illuminant")
            .on_hover_text("Relight the reflectances under this light (reflectance mode only); CIELAB is then relative to its white");
        ui.horizontal(|ui| {
            ui.add_enabled_ui(reflectance, |ui| {
                egui::ComboBox::from_id_salt("mismatch_illuminant")
                    .selected_text(view.mismatch_illuminant.clone())
                    .show_ui(ui, |ui| {
                        for (name, what) in ILLUMINANTS {
                            ui.selectable_value(&mut view.mismatch_illuminant, name.to_string(), *name)
                                .on_hover_text(*what);
                        }
                    });
                crate::app::views::settings_panel::path_ui(
                    ui,
                    "mismatch_illuminant_csv",
                    &mut view.mismatch_illuminant,
                    "or a CSV file: wavelength_nm, relative_power",
                );
            });
        });
        ui.end_row();
        ui.label("Second observer")
            .on_hover_text("Another eye or a camera: the same spectra seen through its response curves (a camera's colour is expressed in XYZ through its fitted matrix)");
        ui.horizontal(|ui| {
            egui::ComboBox::from_id_salt("mismatch_observer")
                .selected_text(view.mismatch_observer.clone())
                .show_ui(ui, |ui| {
                    for (name, what) in RESPONSES {
                        ui.selectable_value(&mut view.mismatch_observer, name.to_string(), *name)
                            .on_hover_text(*what);
                    }
                });
            crate::app::views::settings_panel::path_ui(
                ui,
                "mismatch_observer_csv",
                &mut view.mismatch_observer,
                "or a CSV file of response curves",
            );
        });
        ui.end_row();
        ui.label("Envelope extremes at")
            .on_hover_text("The two spectra of the metamer set with the lowest and the highest value at this wavelength");
        ui.horizontal(|ui| {
            let mut widest = view.mismatch_wavelength.is_none();
            if ui.checkbox(&mut widest, "widest").on_hover_text("The wavelength where the envelope is widest").changed() {
                view.mismatch_wavelength = if widest { None } else { Some(550.0) };
            }
            if let Some(nm) = &mut view.mismatch_wavelength {
                ui.add(egui::Slider::new(nm, 380.0..=780.0).step_by(5.0).suffix(" nm"));
            }
        });
        ui.end_row();
    });
    if !reflectance {
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(
                Color32::from_rgb(255, 170, 120),
                "Emission mode: the spectra are lights, so nothing relights them; only the second observer applies.",
            );
            if ui
                .button("Read as reflectance under D65")
                .on_hover_text("Switch the settings to reflectance mode, so the spectra are surfaces a second light can fall on")
                .clicked()
            {
                out.push(Command::UseReflectance);
            }
        });
    }
}

fn swatch(ui: &mut egui::Ui, rgb8: [u8; 3], tip: String) {
    let colour = crate::app::views::figure_plot::colour(rgb8);
    crate::app::views::spectrum::swatch_sized(ui, colour, egui::vec2(44.0, 24.0), &tip);
}

/// A column heading: `reference`, `under ILLUMINANT` or the other observer's name.
fn short_label(reference: &Viewing, v: &Viewing) -> String {
    if v.response != reference.response {
        v.response.clone()
    } else if v.mode != reference.mode {
        match &v.mode {
            Mode::Reflectance { illuminant } => format!("under {illuminant}"),
            Mode::Emission => "emission".into(),
        }
    } else {
        "reference".into()
    }
}

/// The swatch table: a row per spectrum, a column per viewing, each swatch with its ΔE₀₀ against
/// the first row's under the same viewing.
fn table(ui: &mut egui::Ui, session: &Session) {
    let Some(shown) = &session.mismatch.shown else {
        return;
    };
    let names = &shown.metamers.names;
    ui.weak(
        "Each swatch: the spectrum's colour under that viewing, and ΔE₀₀ from the first row's.",
    );
    egui::Grid::new("mismatch_swatches")
        .num_columns(shown.rows.len() + 1)
        .spacing([12.0, 4.0])
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            for row in &shown.rows {
                ui.label(RichText::new(short_label(&shown.rows[0].viewing, &row.viewing)).strong())
                    .on_hover_text(&row.viewing.label);
            }
            ui.end_row();
            for (k, n) in names.iter().enumerate() {
                ui.label(RichText::new(n).color(colour_of(k, n)));
                for row in &shown.rows {
                    let sw = &row.swatches[k];
                    ui.horizontal(|ui| {
                        swatch(
                            ui,
                            sw.srgb8,
                            format!(
                                "{n}\n{}\nXYZ {:.4}, {:.4}, {:.4}\nL*a*b* {:.2}, {:.2}, {:.2}{}",
                                row.viewing.label,
                                sw.xyz.0[0],
                                sw.xyz.0[1],
                                sw.xyz.0[2],
                                sw.lab.0[0],
                                sw.lab.0[1],
                                sw.lab.0[2],
                                if sw.clipped {
                                    "\n(outside sRGB: shown clipped)"
                                } else {
                                    ""
                                }
                            ),
                        );
                        if k == 0 {
                            ui.weak("ref.");
                        } else {
                            let text = RichText::new(format!("{:.2}", sw.delta_e));
                            ui.label(if sw.delta_e >= 1.0 {
                                text.strong()
                            } else {
                                text
                            });
                        }
                    });
                }
                ui.end_row();
            }
        });
    if let Some(note) = &shown.relit_note {
        ui.weak(format!("No relit row: {note}"));
    }
    for l in &shown.metamers.left_out {
        ui.weak(format!("Not included: {l}"));
    }
    // The lesson in one sentence.
    let worst = |r: &crate::core::metamers::mismatch::ViewingRow| {
        r.swatches.iter().map(|s| s.delta_e).fold(0.0, f64::max)
    };
    if let Some(first) = shown.rows.first() {
        let mut text = format!(
            "Under {} these spectra differ by at most ΔE₀₀ {:.2}: they are metamers.",
            first.viewing.label,
            worst(first)
        );
        for r in &shown.rows[1..] {
            text += &format!(
                " Under {} they differ by up to {:.2}.",
                r.viewing.label,
                worst(r)
            );
        }
        ui.label(text);
    }
}

/// The view.
pub fn ui(ui: &mut egui::Ui, session: &mut Session, out: &mut Vec<Command>) {
    ui.horizontal(|ui| {
        ui.strong("Metamer mismatch");
        ui.weak("(the pick's metamers under another light and another observer)");
    });
    controls(ui, session, out);
    ui.separator();
    if !matches!(session.selection, Selection::Pixel { .. }) {
        ui.weak("Pick a pixel on the image.");
        return;
    }
    if session
        .live
        .as_ref()
        .is_some_and(|l| l.state.status.is_none())
    {
        ui.weak("Waiting for the reconstruction to finish…");
    }
    let compare = &session.compare;
    let running = match (&compare.prepare_job, &compare.job) {
        (Some(j), _) => Some((j.label.clone(), j.progress())),
        (None, Some(j)) => Some((j.label.clone(), j.progress())),
        _ => None,
    };
    if let Some((label, done)) = running {
        ui.horizontal(|ui| {
            ui.add(
                egui::ProgressBar::new(done)
                    .desired_width(200.0)
                    .text(format!("reference methods: {label} {:.0} %", 100.0 * done)),
            );
            if ui
                .button("Cancel")
                .on_hover_text("Compare without the reference methods")
                .clicked()
            {
                out.push(Command::CancelCompare);
            }
        });
    }
    if session.envelope.job.is_some() {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label("computing the metamer envelope…");
        });
    }
    if let Some(e) = &session.mismatch.error {
        ui.colored_label(Color32::from_rgb(255, 120, 120), format!("mismatch: {e}"));
    }
    if let Some(e) = &session.envelope.error {
        ui.colored_label(
            Color32::from_rgb(255, 170, 120),
            format!("no envelope extremes: {e}"),
        );
    }
    table(ui, session);
    if let Some(fig) = figure(session) {
        ui.horizontal(|ui| {
            ui.strong("The spectra");
            crate::app::views::figure_plot::export_menu(ui, &fig, out);
        });
        crate::app::views::figure_plot::spectra_plot("mismatch_spectra", &fig, 4)
            .height(360.0)
            .show(ui, |plot| crate::app::views::figure_plot::draw(plot, &fig));
    }
}
