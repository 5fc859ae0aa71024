//! The mismatch view, the lesson on metamerism in one picture: the pick's spectra (this
//! reconstruction, A, the reference methods, the envelope's extremes) all give its colour under
//! the settings' own viewing, and the swatches show how far apart they land under a second
//! illuminant and for a second observer or camera, with CIEDE2000 against the first spectrum.

use crate::app::state::command::Command;
use crate::app::state::session::{Selection, Session};
use crate::app::views::figure_plot::rgb;
use crate::app::views::palette::spectrum_colour;
use crate::core::figure::data::{Figure, Series};
use crate::core::metamers::mismatch::Viewing;
use crate::core::spectra::builtin::{ILLUMINANTS, RESPONSES};
use crate::core::spectra::space::Mode;
use egui::{Color32, RichText};

/// A spectrum whose reference ΔE₀₀ from the first row is below this gives the pick's colour
/// (about one just-noticeable difference): a metamer of it. Above it, the row is not a metamer,
/// and the summary says so instead of counting it.
pub const MATCH_DELTA_E: f64 = 1.0;

/// Envelope spectra are drawn up to this multiple of the other spectra's peak, as the spectrum
/// view draws its band: with S ≥ 0 alone a reflectance's envelope can reach 10⁵ and would flatten
/// every other curve (the legend says where a curve is clipped, and the summary what it reaches).
pub use crate::app::views::spectrum::ENVELOPE_CLIP;

/// The largest value of `v` and its wavelength.
fn peak(wl: &[f64], v: &[f64]) -> (f64, f64) {
    wl.iter().zip(v).filter(|(_, y)| y.is_finite()).fold(
        (f64::NEG_INFINITY, f64::NAN),
        |(best, at), (x, y)| {
            if *y > best {
                (*y, *x)
            } else {
                (best, at)
            }
        },
    )
}

/// The spectra as a figure (drawn, and saved by "💾 plot"). An envelope spectrum above
/// [`ENVELOPE_CLIP`] × the other spectra's peak is drawn clipped there, and its legend entry
/// says what it reaches.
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
    let others = m
        .names
        .iter()
        .zip(&m.spectra)
        .filter(|(n, _)| !n.starts_with("envelope"))
        .map(|(_, s)| peak(&wl, s).0)
        .fold(0.0, f64::max);
    let clip = ENVELOPE_CLIP * others;
    for (k, (name, s)) in m.names.iter().zip(&m.spectra).enumerate() {
        let envelope = name.starts_with("envelope");
        let (top, at) = peak(&wl, s);
        let clipped = envelope && clip > 0.0 && top > clip;
        let label = if clipped {
            format!("{name} (clipped; peak {top:.2e} at {at:.0} nm)")
        } else {
            name.clone()
        };
        let pts = wl
            .iter()
            .zip(s)
            .map(|(x, y)| [*x, if clipped { y.min(clip) } else { *y }])
            .collect();
        let line = Series::line(label, rgb(spectrum_colour(name)), pts).width(if k == 0 {
            2.5
        } else {
            1.5
        });
        fig = fig.with(if envelope { line.dashed() } else { line });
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

fn swatch(ui: &mut egui::Ui, rgb8: [u8; 3], outside: bool, tip: String) {
    let colour = crate::app::views::figure_plot::colour(rgb8);
    crate::app::views::spectrum::swatch_marked(ui, (colour, outside), egui::vec2(44.0, 24.0), &tip);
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
                ui.label(RichText::new(n).color(spectrum_colour(n)));
                for (r, row) in shown.rows.iter().enumerate() {
                    let sw = &row.swatches[k];
                    ui.horizontal(|ui| {
                        swatch(
                            ui,
                            sw.srgb8,
                            sw.clipped,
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
                        } else if r == 0 && sw.delta_e >= MATCH_DELTA_E {
                            // Not the pick's colour even under the reference: not a metamer.
                            ui.colored_label(
                                Color32::from_rgb(255, 120, 120),
                                format!("{:.2} ≠", sw.delta_e),
                            )
                            .on_hover_text(format!(
                                "ΔE₀₀ ≥ {MATCH_DELTA_E} from the first row under the settings' own viewing: \
                                 this spectrum does not give the pick's colour, so it is not one of its metamers"
                            ));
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
    for line in summary(shown) {
        ui.label(line);
    }
}

/// How a viewing reads in a sentence: the settings' own, relit by a light, or another observer.
fn phrase(reference: &Viewing, v: &Viewing) -> String {
    let mode = |m: &Mode| match m {
        Mode::Reflectance { illuminant } => format!("under {illuminant}"),
        Mode::Emission => "as emission".into(),
    };
    if v.response != reference.response {
        format!("Seen by {} ({})", v.response, mode(&v.mode))
    } else if v.mode != reference.mode {
        format!("Relit {} (seen by {})", mode(&v.mode), v.response)
    } else {
        format!(
            "Under the settings' own viewing ({}, {})",
            v.response,
            v.mode.spec()
        )
    }
}

/// The lesson in plain sentences: which rows give the pick's colour under the reference viewing
/// (the metamers) and which do not, how far apart the metamers land under each other viewing, and
/// what an unbounded envelope extreme reaches.
pub fn summary(shown: &crate::app::state::features::MismatchShown) -> Vec<String> {
    let Some(first) = shown.rows.first() else {
        return Vec::new();
    };
    let names = &shown.metamers.names;
    let matching: Vec<usize> = (0..names.len())
        .filter(|&k| first.swatches[k].delta_e < MATCH_DELTA_E)
        .collect();
    let apart: Vec<String> = (0..names.len())
        .filter(|k| !matching.contains(k))
        .map(|k| format!("{} ({:.2})", names[k], first.swatches[k].delta_e))
        .collect();
    let worst_match = matching
        .iter()
        .map(|&k| first.swatches[k].delta_e)
        .fold(0.0, f64::max);
    let mut lines = vec![if apart.is_empty() {
        format!(
            "{}, all {} spectra give the pick's colour (ΔE₀₀ ≤ {worst_match:.2} from the first): they are metamers.",
            phrase(&first.viewing, &first.viewing),
            names.len()
        )
    } else {
        format!(
            "{}, {} of {} spectra give the pick's colour (ΔE₀₀ < {MATCH_DELTA_E}): they are metamers. {} {} not: {}.",
            phrase(&first.viewing, &first.viewing),
            matching.len(),
            names.len(),
            apart.len(),
            if apart.len() == 1 { "does" } else { "do" },
            apart.join(", ")
        )
    }];
    for row in &shown.rows[1..] {
        if matching.len() < 2 {
            lines.push(format!(
                "{}: no second metamer to compare with.",
                phrase(&first.viewing, &row.viewing)
            ));
            continue;
        }
        let widest = matching
            .iter()
            .map(|&k| (row.swatches[k].delta_e, k))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
        lines.push(format!(
            "{}, the metamers differ by up to ΔE₀₀ {:.2} ({}).",
            phrase(&first.viewing, &row.viewing),
            widest.0,
            names[widest.1]
        ));
    }
    let reflectance = matches!(first.viewing.mode, Mode::Reflectance { .. });
    let wl = shown.metamers.grid.wavelengths_nm();
    for (name, s) in names.iter().zip(&shown.metamers.spectra) {
        let (top, at) = peak(&wl, s);
        // (An extreme within a box bounded by 1 reaches 1 to the programmes' rounding, 1e-9:
        // only a true excess, beyond 1e-6, shows that the constraints do not bound it.)
        if reflectance && name.starts_with("envelope") && top > 1.0 + 1e-6 {
            lines.push(format!(
                "{name} reaches {top:.3e} at {at:.0} nm: the constraints do not bound a reflectance \
                 by 1, so this extreme is no physical surface (add box:0,1 to bound it)."
            ));
        }
    }
    lines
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
    if session.answer.is_none()
        && session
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
